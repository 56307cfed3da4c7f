"""Three linear models of a JSBSim model at one trim, compared mode by mode, differences attributed.

At the FGTrim trim of a JSBSim model (:func:`rq4verify.nonlinear.jsbsim_model.trim_jsbsim`):

1. **extraction**: the analytic model (:mod:`rq4verify.linear.model`) of the data file extracted
   from the model (:func:`rq4verify.nonlinear.extract.extract_derivatives`), built at JSBSim's
   trim with JSBSim's density and the trim's specific force as gravity (on JSBSim's rotating
   Earth level flight balances gravitation less the centrifugal term), with the FCS's
   instantaneous feedback closed around it (``A + B K``, K = d(surface)/d(state) measured with
   the FCS free) and the thrust's speed dependence of the data's thrust law: the model as JSBSim
   applies it. ``extraction_bare``: the same with the surfaces held (the bare airframe).
2. **fglinearization**: JSBSim's FGLinearization (:mod:`rq4verify.nonlinear.jsbsim_linearization`)
   with its extra states named (one rpm per propeller engine);
3. its **reduced rigid-body form** (latitude, longitude, altitude out; rpm states dropped: their
   columns are zero, FGLinearization re-settles the engines at every evaluation), which
   the modes come from.

The modes (short period, phugoid, Dutch roll, roll, spiral) of the extraction are compared with
those of the reduced FGLinearization (:class:`ModeAgreement`: measurements; their verdict is
:func:`rq4verify.compare.verdicts.modes.jsbsim_linearization_checks` with ``[jsbsim_linearization]``
of ``tolerances.toml``). Every difference is attributed to a measured cause by switching one thing
at a time (:class:`Attribution`):

* the FCS's instantaneous feedback (bare airframe against +FCS) and the thrust's speed term
  (n = 0 against the measured n): how much each moves the modes;
* terms the data file cannot hold, measured on the complete six-degree-of-freedom linearization of
  the extracted force Jacobian (:mod:`rq4verify.linear.rigid_body`): products of inertia Ixy, Iyz,
  drag with pitch rate and alpha-dot, beta-dot terms, propulsive forces off the thrust line,
  an FCS that feeds the attitude back;
* what is left between that complete model and FGLinearization: JSBSim's Earth rotation
  (the specific force against plain gravitation), the alpha-dot loop (FGLinearization compared with
  the converged and the one-pass rate loop), an FCS with state (its response changes when an
  evaluation is repeated), the engines' re-initialization (thrust before and after).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from rq4verify.linear.model import LinearModel, build_linear_model, trim_point_at
from rq4verify.linear.modes import Modes, identify_modes
from rq4verify.linear.rigid_body import RIGID_BODY_STATES, rigid_body_statespace
from rq4verify.vocabulary import MODES, OSCILLATORY_MODES
from rq4verify.vocabulary import short_names

__all__ = ["rigid_body_modes", "ModeAgreement", "Attribution", "JsbsimLinearizationComparison",
           "compare_jsbsim_linearization", "MODES", "DYNAMIC_FCS_SHARE"]

#: A repeated evaluation that moves a surface by more than this share of its response is an FCS
#: with state (below it: round-off of a pure gain).
DYNAMIC_FCS_SHARE = 1e-6

_LON = ("V", "alpha", "theta", "q")
_LAT = ("beta", "p", "r", "phi", "psi")


@dataclass(frozen=True)
class ModeAgreement:
    """One modal quantity of the extraction against FGLinearization.

    ``error``: relative (omega, tau) or absolute (zeta) difference extraction - FGLinearization.
    """

    mode: str
    quantity: str
    extraction: float | None
    fglinearization: float | None
    error: float | None
    #: What the measured causes account for: the error is -(outside-schema terms) + (the complete
    #: model minus FGLinearization), the latter partly FGLinearization's own rate-loop form; the
    #: largest of them and what is left when they are taken out (``unexplained``).
    cause: str = ""
    unexplained: float | None = None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Attribution:
    """A measured cause: what switching it moves, per mode and quantity (same measure as the errors)."""

    cause: str
    description: str
    effect: dict
    measured: dict

    def largest(self) -> float:
        vals = [abs(v) for q in self.effect.values() for v in q.values() if v is not None]
        return max(vals, default=0.0)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def rigid_body_modes(A: np.ndarray, states=RIGID_BODY_STATES) -> Modes:
    """Modes of the longitudinal and lateral blocks of a rigid-body A (:data:`RIGID_BODY_STATES`)."""
    st = list(states)
    lon = [st.index(s) for s in _LON]
    lat = [st.index(s) for s in _LAT]
    L = ct.ss(A[np.ix_(lon, lon)], np.zeros((4, 1)), np.eye(4), np.zeros((4, 1)), states=list(_LON))
    La = ct.ss(A[np.ix_(lat, lat)], np.zeros((5, 1)), np.eye(5), np.zeros((5, 1)), states=list(_LAT))
    return identify_modes(L, La)


def _quantities(mode) -> dict:
    if mode is None:
        return {}
    if mode.wn_rad_s is not None:
        return {"wn_rad_s": mode.wn_rad_s, "zeta": mode.zeta}
    return {"tau_s": mode.tau_s}


def _difference(a: Modes, b: Modes) -> dict:
    """mode -> quantity -> a - b (relative for omega and tau, absolute for zeta)."""
    out = {}
    for m in MODES:
        qa, qb = _quantities(getattr(a, m)), _quantities(getattr(b, m))
        d = {}
        for q in set(qa) | set(qb):
            x, y = qa.get(q), qb.get(q)
            if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
                d[q] = None
            elif q == "zeta":
                d[q] = x - y
            else:
                d[q] = x / y - 1.0 if y != 0.0 else None
        out[m] = d
    return out


def _modes_dict(modes: Modes) -> dict:
    return {m: (None if getattr(modes, m) is None else getattr(modes, m).to_dict()) for m in MODES}


def with_fcs_feedback(lm: LinearModel, gains: dict) -> tuple[np.ndarray, np.ndarray]:
    """A of the longitudinal and lateral models with u = K x closed (``gains[surface][state]``)."""
    lon = np.asarray(lm.longitudinal.A).copy()
    Blon = np.asarray(lm.longitudinal.B)
    for j, s in enumerate(short_names(lm.longitudinal.state_labels)):
        lon[:, j] += Blon[:, 0] * gains["elevator"].get(s, 0.0)
    lat = np.asarray(lm.lateral.A).copy()
    Blat = np.asarray(lm.lateral.B)
    for j, s in enumerate(short_names(lm.lateral.state_labels)):
        lat[:, j] += Blat[:, 0] * gains["aileron"].get(s, 0.0) + Blat[:, 1] * gains["rudder"].get(s, 0.0)
    return lon, lat


def _as_rigid(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    A = np.zeros((9, 9))
    st = list(RIGID_BODY_STATES)
    li = [st.index(s) for s in _LON]
    ai = [st.index(s) for s in _LAT]
    A[np.ix_(li, li)] = lon
    A[np.ix_(ai, ai)] = lat
    return A


@dataclass(frozen=True, eq=False)
class JsbsimLinearizationComparison:
    """The three models at one trim, their modes, the agreement and the attributed causes.

    Attributes
    ----------
    model : str
    trim : JsbsimTrim
    extraction : Extraction
    fglinearization : JsbsimLinearization
    modes : dict
        ``extraction`` (+FCS), ``extraction_bare``, ``rigid_body`` (complete Jacobian, FCS free),
        ``rigid_body_bare``, ``fglinearization`` (reduced rigid-body form) -> Modes.
    agreement : tuple of ModeAgreement
    attributions : tuple of Attribution
    tolerance_class : str
        ``"pure-gain FCS"`` or ``"FCS with state"`` (a repeated evaluation moves a surface by more
        than :data:`DYNAMIC_FCS_SHARE`): which ``[jsbsim_linearization]`` tolerances judge it.
    analytic : LinearModel
        The extraction's bare-airframe analytic model (its A, B per surface radian).
    """

    model: str
    trim: object
    extraction: object
    fglinearization: object
    modes: dict
    agreement: tuple
    attributions: tuple
    tolerance_class: str
    analytic: LinearModel
    fcs_gains: dict

    @property
    def dynamic_fcs(self) -> bool:
        """The FCS has state in the loop (the verdict takes the looser tolerances)."""
        return self.tolerance_class != "pure-gain FCS"

    def causes_for(self, mode: str, quantity: str, n: int = 3) -> list[tuple[str, float]]:
        """The attributed causes that move ``mode``'s ``quantity`` most, largest first."""
        out = []
        for at in self.attributions:
            v = at.effect.get(mode, {}).get(quantity)
            if v is not None:
                out.append((at.cause, v))
        return sorted(out, key=lambda c: -abs(c[1]))[:n]

    def to_dict(self) -> dict:
        return {"model": self.model, "trim": self.trim.to_dict(),
                "tolerance_class": self.tolerance_class,
                "modes": {k: _modes_dict(v) for k, v in self.modes.items()},
                "agreement": [a.to_dict() for a in self.agreement],
                "attributions": [a.to_dict() for a in self.attributions],
                "fcs_gains": self.fcs_gains,
                "fglinearization": self.fglinearization.to_dict(),
                "extraction": {"derivatives": {k: v.to_dict() for k, v in
                                               self.extraction.derivatives.items()},
                               "breakpoints": list(self.extraction.breakpoints),
                               "fcs_dynamic": dict(self.extraction.fcs_dynamic),
                               "outside_schema": dict(self.extraction.outside_schema)}}


#: Groups of complete-Jacobian terms the data file cannot hold (quantity, variable) -> description.
_OUTSIDE_GROUPS = {
    "products_of_inertia": ((("Ixy", ""), ("Iyz", "")),
                            "products of inertia Ixy, Iyz (the schema holds Ixz only)"),
    "drag_rate_terms": ((("CD", "q"), ("CD", "alphadot"), ("CY", "alphadot"), ("Cl", "alphadot"),
                         ("Cn", "alphadot")),
                        "drag (and lateral forces) with pitch rate and alpha-dot"),
    "beta_dot_terms": ((("CY", "betadot"), ("Cl", "betadot"), ("Cn", "betadot"), ("CL", "betadot"),
                        ("CD", "betadot"), ("Cm", "betadot")), "beta-dot terms"),
    "propulsive_off_line": ((("Xp", "alpha"), ("Zp", "alpha"), ("Xp", "q"), ("Zp", "q"),
                             ("Zp", "V"), ("Xp", "beta"), ("Zp", "beta")),
                            "propulsive forces with alpha, q and V off the thrust-line law"),
    "fcs_attitude_feedback": (tuple((c, v) for c in ("CL", "CD", "CY", "Cl", "Cm", "Cn", "Xp", "Yp",
                                                     "Zp", "Lp", "Mp", "Np") for v in ("theta", "phi")),
                              "an FCS that feeds pitch or bank attitude back"),
}


def compare_jsbsim_linearization(model, trim, extraction, linearization, *,
                                 mode_tolerances: dict) -> JsbsimLinearizationComparison:
    """Build the three models at ``trim`` and compare them (see the module docstring).

    ``model`` is the trimmed :class:`~rq4verify.nonlinear.jsbsim_model.JsbsimAircraft` (only its
    label is read here), ``extraction`` its :class:`~rq4verify.nonlinear.extract.Extraction`,
    ``linearization`` its :class:`~rq4verify.nonlinear.jsbsim_linearization.JsbsimLinearization`.
    ``mode_tolerances``: ``{"wn_rad_s", "zeta", "tau_s"}`` of a pure-gain FCS (``[jsbsim_linearization]``,
    :meth:`~rq4verify.compare.verdicts.tolerances.JsbsimLinearizationTolerance.mode_tolerances`):
    the scale of the cause attribution (a remainder above half of it that no measured term
    explains is put on an FCS with state); the verdict is not made here.
    """
    ac = extraction.aircraft
    cond = trim.effective_condition()
    at = trim_point_at(ac, cond, trim.alpha_rad, trim.theta_rad, 0.0, trim.thrust_N)
    lm = build_linear_model(ac, cond, trim=at)
    gains = {k: dict(extraction.controls[k].fcs_gain) for k in ("elevator", "aileron", "rudder")}
    lon_k, lat_k = with_fcs_feedback(lm, gains)
    m_ext = rigid_body_modes(_as_rigid(lon_k, lat_k))
    m_bare = lm.modes
    A_fgl, _ = linearization.rigid_body()
    m_fgl = rigid_body_modes(A_fgl)
    rb = np.asarray(rigid_body_statespace(extraction.jacobian_fcs).A)
    m_rb = rigid_body_modes(rb)
    m_rb_bare = rigid_body_modes(np.asarray(rigid_body_statespace(extraction.jacobian).A))
    dyn = max(extraction.fcs_dynamic.values(), default=0.0)
    dynamic = dyn > DYNAMIC_FCS_SHARE
    agreement = []
    diff = _difference(m_ext, m_fgl)
    for mname in MODES:
        qe, qf = _quantities(getattr(m_ext, mname)), _quantities(getattr(m_fgl, mname))
        for q in ("wn_rad_s", "zeta", "tau_s"):
            if q not in qe and q not in qf:
                continue
            e = diff[mname].get(q)
            if q == "tau_s" and mname in OSCILLATORY_MODES:
                continue      # an oscillatory mode is compared in omega and zeta
            agreement.append(ModeAgreement(mname, q, qe.get(q), qf.get(q), e))
    attributions = _attributions(ac, cond, at, lm, gains, lon_k, lat_k, m_ext, m_bare, rb, m_rb,
                                 m_fgl, A_fgl, extraction, linearization, trim, dyn)
    m_ext_h, m_fgl_h = _altitude_coupled(ac, cond, at, gains, lm, linearization)
    attributions.append(Attribution(
        "altitude_coupling", "information, not a verdict: the altitude-coupled longitudinal models "
        "(h as a state: the data model's ISA density gradient on forces and thrust against "
        "FGLinearization's Alt column, which also carries gravity's gradient and the coefficients' "
        "Mach change with the temperature lapse at constant true airspeed), extraction minus "
        "FGLinearization", _difference(m_ext_h, m_fgl_h),
        {"extraction_phugoid": _quantities(m_ext_h.phugoid),
         "fglinearization_phugoid": _quantities(m_fgl_h.phugoid),
         "extraction_height_tau_s": None if m_ext_h.height is None else m_ext_h.height.tau_s,
         "fglinearization_height_tau_s": None if m_fgl_h.height is None else m_fgl_h.height.tau_s}))
    agreement = [_explain(a, attributions, mode_tolerances) for a in agreement]
    return JsbsimLinearizationComparison(
        model=getattr(getattr(model, "spec", None), "label", str(model)), trim=trim,
        extraction=extraction, fglinearization=linearization,
        modes={"extraction": m_ext, "extraction_bare": m_bare, "rigid_body": m_rb,
               "rigid_body_bare": m_rb_bare, "fglinearization": m_fgl,
               "extraction_altitude_coupled": m_ext_h, "fglinearization_altitude_coupled": m_fgl_h},
        agreement=tuple(agreement), attributions=tuple(attributions),
        tolerance_class="FCS with state" if dynamic else "pure-gain FCS", analytic=lm,
        fcs_gains=gains)


def _altitude_coupled(ac, cond, at, gains, lm, lin) -> tuple[Modes, Modes]:
    """Modes with the altitude state: the analytic altitude-coupled model (+FCS) and FGL's block."""
    lon_h = build_linear_model(ac, cond, altitude_coupled=True, trim=at).longitudinal
    A = np.asarray(lon_h.A).copy()
    B = np.asarray(lon_h.B)
    for j, s in enumerate(short_names(lon_h.state_labels)):
        A[:, j] += B[:, 0] * gains["elevator"].get(s, 0.0)
    lat_k = with_fcs_feedback(lm, gains)[1]
    st = list(_LON) + ["h"]
    lat = ct.ss(lat_k, np.zeros((5, 1)), np.eye(5), np.zeros((5, 1)), states=list(_LAT))
    m_ext = identify_modes(ct.ss(A, np.zeros((5, 1)), np.eye(5), np.zeros((5, 1)), states=st), lat)
    idx = [lin.states.index(s) for s in st]
    A_f = lin.A[np.ix_(idx, idx)]
    A9, _ = lin.rigid_body()
    lat_i = [list(RIGID_BODY_STATES).index(s) for s in _LAT]
    m_fgl = identify_modes(ct.ss(A_f, np.zeros((5, 1)), np.eye(5), np.zeros((5, 1)), states=st),
                           ct.ss(A9[np.ix_(lat_i, lat_i)], np.zeros((5, 1)), np.eye(5),
                                 np.zeros((5, 1)), states=list(_LAT)))
    return m_ext, m_fgl


def _explain(a: ModeAgreement, attributions, mode_tolerances: dict) -> ModeAgreement:
    """Split the error into its measured causes (see :attr:`ModeAgreement.cause`).

    extraction - FGLinearization = -(complete model - extraction) + (complete model -
    FGLinearization); the second part is FGLinearization's rate-loop form when it matches the
    one-pass loop (then it is -(one-pass - converged)). The causes' shares are the mode changes
    they make (additive to first order).
    """
    if a.error is None:
        return a
    by = {at.cause: at for at in attributions}

    def share(cause: str) -> float:
        at = by.get(cause)
        v = None if at is None else at.effect.get(a.mode, {}).get(a.quantity)
        return 0.0 if v is None else v
    parts = {c: -share(c) for c in by if c.startswith("outside_schema.")}
    rate = by.get("alphadot_row")
    if rate is not None and rate.measured.get("fglinearization_matches") == "one_pass":
        parts["alphadot_row"] = -share("alphadot_row")
    total = sum(parts.values())
    unexplained = a.error - total
    cause = max(parts, key=lambda c: abs(parts[c]), default="")
    if cause and abs(parts[cause]) < 1e-12:
        cause = ""
    dyn = by.get("fcs_with_state")
    if (dyn is not None and dyn.measured.get("largest", 0.0) > DYNAMIC_FCS_SHARE
            and abs(unexplained) > max([0.5 * mode_tolerances[a.quantity]]
                                       + [abs(v) for v in parts.values()])):
        # what the measured terms leave is larger than any of them: the FCS's state, which has
        # no instantaneous gain (FGLinearization and the extraction see it after different passes)
        cause = "fcs_with_state" + ("; " + cause if cause else "")
    return dataclasses.replace(a, cause=cause, unexplained=unexplained)


def _attributions(ac, cond, at, lm, gains, lon_k, lat_k, m_ext, m_bare, rb, m_rb, m_fgl, A_fgl,
                  extraction, linearization, trim, dyn) -> list[Attribution]:
    out = []
    nonzero = {s: {k: v for k, v in g.items() if v != 0.0} for s, g in gains.items()}
    out.append(Attribution("fcs_feedback", "the FCS's instantaneous feedback d(surface)/d(state) "
                           "(+FCS minus the bare airframe)", _difference(m_ext, m_bare),
                           {"gains_rad_per_state_unit": nonzero}))
    n0 = dataclasses.replace(ac, propulsion=dataclasses.replace(ac.propulsion, speed_exponent=0.0))
    lm0 = build_linear_model(n0, cond, trim=at)
    lon0, lat0 = with_fcs_feedback(lm0, gains)
    out.append(Attribution("thrust_speed_dependence", "the thrust's speed term of the thrust law "
                           "(measured n minus n = 0)", _difference(m_ext, rigid_body_modes(_as_rigid(lon0, lat0))),
                           {"speed_exponent": ac.propulsion.speed_exponent}))
    out.append(Attribution("outside_schema", "every term the data file cannot hold (the complete "
                           "Jacobian's 6-DOF model minus the extraction)", _difference(m_rb, m_ext),
                           {"terms": {k: v for k, v in extraction.outside_schema.items() if v != 0.0}}))
    j = extraction.jacobian_fcs
    for name, (terms, text) in _OUTSIDE_GROUPS.items():
        reduced = rigid_body_modes(np.asarray(rigid_body_statespace(j.without(*terms)).A))
        att = Attribution(f"outside_schema.{name}", text, _difference(m_rb, reduced), {})
        if att.largest() > 0.0:
            out.append(att)
    out.append(Attribution("fglinearization_residual", "what is left between the complete model and "
                           "FGLinearization (JSBSim's rotating-Earth kinematics, its stencil, the "
                           "causes below)", _difference(m_rb, m_fgl), {}))
    grav = dataclasses.replace(j, gravity_mps2=trim.gravity_mps2)
    out.append(Attribution("earth_rotation_gravity", "plain gravitation instead of the trim's specific "
                           "force (what JSBSim's rotating Earth changes: the centrifugal term)",
                           _difference(rigid_body_modes(np.asarray(rigid_body_statespace(grav).A)), m_rb),
                           {"gravity_mps2": trim.gravity_mps2,
                            "specific_force_mps2": trim.specific_force_mps2}))
    one = rigid_body_modes(np.asarray(rigid_body_statespace(j, rate_loop="one_pass").A))
    err_conv = max((abs(v) for q in _difference(m_rb, m_fgl).values() for v in q.values()
                    if v is not None), default=0.0)
    err_one = max((abs(v) for q in _difference(one, m_fgl).values() for v in q.values()
                   if v is not None), default=0.0)
    out.append(Attribution("alphadot_row", "the alpha-dot/beta-dot loop: the one-pass form (rates "
                           "from the previous pass) minus the converged one",
                           _difference(one, m_rb),
                           {"fglinearization_matches": ("either (no rate terms)" if
                                                        abs(err_conv - err_one) <= 1e-9 * max(err_conv, 1e-12)
                                                        else "converged" if err_conv < err_one
                                                        else "one_pass"),
                            "largest_error_converged": err_conv, "largest_error_one_pass": err_one}))
    out.append(Attribution("fcs_with_state", "an FCS component with state (filter, integrator, PID) "
                           "steps once per model pass even at dt = 0: repeating an evaluation moves "
                           "the surfaces by this share of their response", {},
                           {"share_by_state": dict(extraction.fcs_dynamic), "largest": dyn}))
    lin = linearization
    out.append(Attribution("engine_reinitialization", "FGLinearization re-initializes every engine "
                           "(InitRunning) before each evaluation: the thrust before and after", {},
                           {"thrust_before_N": lin.thrust_before_N, "thrust_after_N": lin.thrust_after_N,
                            "relative_change": (lin.thrust_after_N / lin.thrust_before_N - 1.0
                                                if lin.thrust_before_N else None),
                            "rpm_states": list(lin.engine_states),
                            "largest_rpm_column": lin.engine_coupling}))
    return out
