"""Stability and control derivatives extracted from a JSBSim model at its trim.

:func:`extract_derivatives` takes a model trimmed by :func:`rq4verify.nonlinear.jsbsim_model.trim_jsbsim`
and differentiates JSBSim's own aerodynamic and propulsive forces and moments there. Every
evaluation is JSBSim's own model at a state, integration suspended (``run_ic()``: dt = 0, the
rigid-body state does not move; the achieved state is read back), with the engines re-settled to
their steady state at that state (``FGPropulsion::GetSteadyState``, as FGLinearization does; the
operating point is not re-initialized), and the FCS either

* **held**: every writable property under ``fcs/`` is made read-only
  (``node.set_attribute(WRITE, False)``), so no FCS component can move a surface (the bare
  airframe; the derivatives of the data file), or
* **free**, with JSBSim's trim status set (actuators and kinematic components act at once, as in
  FGStateSpace's evaluations): the FCS's instantaneous feedback d(surface)/d(state) and the
  command-to-surface gearing d(surface)/d(command).

What is extracted (SI; the dimensionless derivatives of ``docs/data-file.md``):

* state derivatives of the aerodynamic coefficients: alpha, beta, p, q, r (body axes, body rates
  relative to the air, about the CG), u_hat = dV/V at constant altitude (so Mach moves with V and
  its effect is in every ``*_u``), and the alpha-dot and beta-dot terms. alpha-dot and beta-dot
  are read-only in JSBSim (from the previous pass' accelerations), so every evaluation reads the
  alpha-dot and beta-dot the aerodynamics saw and the raw differences are corrected with them.
  The terms themselves come from evaluations at bank angles +-30 and +-60 deg: at the trim only
  gravity (so alpha-dot, an even function of the bank angle, and beta-dot, an odd one) changes
  with bank; the even parts give the alpha-dot terms, the odd parts the beta-dot terms;
* control derivatives per FCS property the aerodynamics reads (every ``fcs/`` property whose
  perturbation moves an aerodynamic force, with surfaces held), the gearing of each to the three
  commands (``fcs/elevator-cmd-norm``, ``fcs/aileron-cmd-norm``, ``fcs/rudder-cmd-norm``, FCS
  free), and per command the data file's surface: the command's reference surface (the FGFCS
  standard position ``fcs/elevator-pos-rad``, ``fcs/left-aileron-pos-rad`` (or the right one),
  ``fcs/rudder-pos-rad`` when the command moves it; else the moved surface with the largest
  effect on the axis' primary moment), with every other surface the command moves geared to it
  (d_C/d_delta = sum_j d_C/d_pos_j G_j / G_ref). Its sign convention is what a positive
  deflection does (Cm, Cl, Cn of the reference surface), as the data file states it;
* propulsion: the thrust line (resultant force in the symmetry plane, its inclination and its
  offset above the CG: the line of action of the propulsive force), the speed exponent
  n = (V/T) dT/dV at constant throttle and altitude (engine at steady state), the density
  exponent from dT/dh at constant true airspeed, dT/d(throttle) (all engines together, as
  FGLinearization's ``ThtlCmd``), full-throttle thrust; propulsive moment derivatives with respect
  to the states (propeller normal force, P-factor) are added to the aerodynamic ones of the same
  axis (the linear model has one moment per axis) and the share is recorded; cross terms the
  schema cannot hold (a propeller's gyroscopic pitch-yaw coupling, lateral forces of an asymmetric
  trim with alpha and speed, propwash on the tail per throttle) are measured and kept in
  :attr:`Extraction.outside_schema`;
* mass, inertias (body axes; ``Ixz`` as +integral(x z dm): JSBSim's ``inertia/ixz-slugs_ft2`` is
  -integral(x z dm)) and reference geometry at the trim.

The step rule (:data:`STEPS`): central differences at h and h/2 with Richardson's extrapolation,
value (4 D(h/2) - D(h))/3 with the error estimate |D(h/2) - D(h)|/3 plus the round-off bound
(16 eps |f| / h) plus twice the scatter of the base point evaluated again after the others, per
unit step (what JSBSim's history leaves in a sample: the previous passes' rate terms, the
engines' steady-state tolerance). JSBSim's tables interpolate linearly, so inside one table segment a difference
is exact but for the smooth functions of the state (dynamic pressure, Mach, trigonometry). The
steps are small (1e-4 rad for angles, 1e-4 rad/s for rates, 1e-4 V for speed, 1e-4 of a surface's
unit) because fleet tables have breakpoints as close as 0.001-0.002 rad to a cruise trim: the whole
stencil (+-h) then stays in the trim's segment, as FGLinearization's (+-2e-4). A breakpoint inside
the stencil is flagged where the one-sided slopes at h/2 disagree by more than curvature explains
(their difference does not halve with the step: |J(h/2)| > 0.75 |J(h)|, J the slope jump); then
the value is the inner central difference (the mean of the two segments' slopes at the trim) and
the error estimate half the jump between them, and both one-sided slopes are kept
(:class:`Derivative`).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field

import jsbsim
import numpy as np

from rq4verify.linear import units
from rq4verify.linear.aircraft_data import AircraftData, parse_aircraft
from rq4verify.linear.data_file_writer import data_file_text
from rq4verify.linear.errors import DataFileError, InputError

from .jsbsim_model import JsbsimAircraft, JsbsimTrim, UndrivableModelError, jsbsim_version

__all__ = ["STEPS", "BANK_ANGLES_RAD", "Derivative", "ControlMap", "Extraction",
           "extract_derivatives", "COMMANDS", "OutsideSchemaError"]


class OutsideSchemaError(InputError):
    """The derivatives extracted from a model do not fit the data-file schema; ``field_name``
    names the field (``propulsion.speed_exponent``)."""

    def __init__(self, message: str, field_name: str | None = None):
        super().__init__(message)
        self.field_name = field_name

    def __reduce__(self):   # pickles back from a worker process
        return (type(self), (str(self), self.field_name))


#: Central-difference step h per state [SI]; ``V`` is relative (h = 1e-4 V). See the module docstring.
STEPS = {"V": 1e-4, "alpha": 1e-4, "beta": 1e-4, "p": 1e-4, "q": 1e-4, "r": 1e-4, "h": 10.0}
#: Step of an FCS property, per unit of its own (rad, deg converted, norm) and of a command [-].
SURFACE_STEP = 1e-4
COMMAND_STEP = 1e-3
THROTTLE_STEP = 1e-3
#: Bank angles of the alpha-dot / beta-dot isolation [rad].
BANK_ANGLES_RAD = (math.radians(30.0), math.radians(60.0))
#: The three surface commands (FGTrim's and FGLinearization's) and the primary moment of each.
COMMANDS = {"elevator": ("fcs/elevator-cmd-norm", "Cm"), "aileron": ("fcs/aileron-cmd-norm", "Cl"),
            "rudder": ("fcs/rudder-cmd-norm", "Cn")}
#: Preferred reference surface per command (FGFCS's standard position properties).
_REFERENCE_SURFACES = {"elevator": ("fcs/elevator-pos-rad",),
                       "aileron": ("fcs/left-aileron-pos-rad", "fcs/right-aileron-pos-rad",
                                   "fcs/aileron-pos-rad"),
                       "rudder": ("fcs/rudder-pos-rad",)}
#: The convention a positive reference deflection has, by the sign of its primary moment.
_CONVENTIONS = {"elevator": ("positive_nose_down", "positive_nose_up"),
                "aileron": ("positive_right_wing_down", "positive_right_wing_up"),
                "rudder": ("positive_nose_right", "positive_nose_left")}
#: Engine inputs under fcs/ (not surfaces): perturbed as the throttle, or not at all.
_ENGINE_INPUTS = ("throttle", "mixture", "advance", "feather", "condition", "propeller", "reverser",
                  "augmentation", "injection", "starter", "magneto", "ignition", "cutoff")
_COEFFS = ("CL", "CD", "CY", "Cl", "Cm", "Cn")
_PROP = ("Xp", "Yp", "Zp", "Lp", "Mp", "Np")
_EPS = np.finfo(float).eps


# --- one evaluation --------------------------------------------------------------------------
@dataclass
class _Sample:
    """What one evaluation reads: coefficients, propulsive forces [N, N m], the achieved state."""

    coeff: np.ndarray          # CL, CD, CY, Cl, Cm, Cn (wind-axis lift/drag, body the rest)
    prop: np.ndarray           # body X, Y, Z [N], L, M, N [N m] of propulsion about the CG
    alphadot: float            # what the aerodynamics saw [rad/s]
    betadot: float
    state: dict                # V [m/s], alpha, beta [rad], p, q, r (aero) [rad/s], h [m]
    qbar_Pa: float
    positions: dict            # values of the watched FCS properties

    def vector(self) -> np.ndarray:
        return np.concatenate([self.coeff, self.prop, [self.alphadot, self.betadot]])


class _Probe:
    """Sets a state (and FCS properties) on the trimmed model and reads one :class:`_Sample`."""

    def __init__(self, model: JsbsimAircraft):
        self.model = model
        fdm = self.fdm = model.fdm
        pm = fdm.get_property_manager()
        self.S_ft2, self.b_ft, self.c_ft = fdm["metrics/Sw-sqft"], fdm["metrics/bw-ft"], fdm["metrics/cbarw-ft"]
        self.x0 = {"V": fdm["velocities/vt-fps"] * units.M_PER_FT, "alpha": fdm["aero/alpha-rad"],
                   "beta": fdm["aero/beta-rad"], "theta": fdm["attitude/theta-rad"],
                   "phi": fdm["attitude/phi-rad"], "psi": fdm["attitude/psi-rad"],
                   "p": fdm["velocities/p-rad_sec"], "q": fdm["velocities/q-rad_sec"],
                   "r": fdm["velocities/r-rad_sec"], "h": fdm["position/h-sl-ft"] * units.M_PER_FT}
        self.fcs_nodes = {}
        for line in fdm.query_property_catalog("fcs/").splitlines():
            prop, _, access = line.strip().partition(" ")
            if prop.startswith("fcs/") and "W" in access and "R" in access:
                self.fcs_nodes[prop] = pm.get_node(prop, False)
        self.fcs0 = {p: n.get_double_value() for p, n in self.fcs_nodes.items()}
        self.watch: tuple[str, ...] = ()
        self.held = False
        self.held_only = None

    # holding the FCS -------------------------------------------------------------------------
    def hold(self, on: bool, only: tuple[str, ...] | None = None) -> None:
        """Make the FCS properties (all, or ``only`` these) read-only (``on``) or writable again."""
        for p, n in self.fcs_nodes.items():
            n.set_attribute(jsbsim.Attribute.WRITE, not (on and (only is None or p in only)))
        self.held = on
        self.held_only = only

    def write(self, prop: str, value: float) -> None:
        """Set an FCS property even while held."""
        n = self.fcs_nodes[prop]
        n.set_attribute(jsbsim.Attribute.WRITE, True)
        n.set_double_value(value)
        if self.held and (self.held_only is None or prop in self.held_only):
            n.set_attribute(jsbsim.Attribute.WRITE, False)

    def restore(self) -> None:
        """Every FCS property back to its trim value, the FCS free, the state at the trim."""
        self.hold(False)
        for p, v in self.fcs0.items():
            self.fcs_nodes[p].set_double_value(v)
        self.sample({})

    # one evaluation ----------------------------------------------------------------------------
    def _set_state(self, x: dict) -> None:
        fdm = self.fdm
        V, a, b = x["V"], x["alpha"], x["beta"]
        fdm["ic/phi-rad"] = x["phi"]
        fdm["ic/theta-rad"] = x["theta"]
        fdm["ic/psi-true-rad"] = x["psi"]
        fdm["ic/h-sl-ft"] = x["h"] * units.FT_PER_M
        fdm["ic/u-fps"] = V * math.cos(a) * math.cos(b) * units.FT_PER_M
        fdm["ic/v-fps"] = V * math.sin(b) * units.FT_PER_M
        fdm["ic/w-fps"] = V * math.sin(a) * math.cos(b) * units.FT_PER_M
        fdm["ic/p-rad_sec"] = x["p"]
        fdm["ic/q-rad_sec"] = x["q"]
        fdm["ic/r-rad_sec"] = x["r"]

    def sample(self, dx: dict, free: bool = False) -> _Sample:
        """The model at the trim state plus ``dx`` (FCS held unless ``free``)."""
        fdm = self.fdm
        self._set_state({**self.x0, **{k: self.x0[k] + v for k, v in dx.items()}})
        if free:
            fdm.set_trim_status(True)
        try:
            fdm.run_ic()
            fdm.get_propulsion().get_steady_state()
            fdm.run_ic()                  # the aerodynamics with the settled engines (dt = 0)
        finally:
            if free:
                fdm.set_trim_status(False)
        return self.read()

    def read(self) -> _Sample:
        fdm = self.fdm
        qbar_psf = fdm["aero/qbar-psf"]
        qS = qbar_psf * self.S_ft2
        a, b = fdm["aero/alpha-rad"], fdm["aero/beta-rad"]
        fx, fy, fz = (fdm[f"forces/fb{c}-aero-lbs"] for c in "xyz")
        ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        drag = -(fx * ca * cb + fy * sb + fz * sa * cb)
        lift = fx * sa - fz * ca
        coeff = np.array([lift / qS, drag / qS, fy / qS,
                          fdm["moments/l-aero-lbsft"] / (qS * self.b_ft),
                          fdm["moments/m-aero-lbsft"] / (qS * self.c_ft),
                          fdm["moments/n-aero-lbsft"] / (qS * self.b_ft)])
        n_per_lbf = 1.0 / units.LBF_PER_N
        nm_per_lbfft = n_per_lbf * units.M_PER_FT
        prop = np.array([fdm[f"forces/fb{c}-prop-lbs"] * n_per_lbf for c in "xyz"]
                        + [fdm[f"moments/{c}-prop-lbsft"] * nm_per_lbfft for c in "lmn"])
        state = {"V": fdm["velocities/vt-fps"] * units.M_PER_FT, "alpha": a, "beta": b,
                 "p": fdm["velocities/p-aero-rad_sec"], "q": fdm["velocities/q-aero-rad_sec"],
                 "r": fdm["velocities/r-aero-rad_sec"], "h": fdm["position/h-sl-ft"] * units.M_PER_FT}
        return _Sample(coeff, prop, fdm["aero/alphadot-rad_sec"], fdm["aero/betadot-rad_sec"], state,
                       qbar_psf / units.PSF_PER_PA, {p: fdm[p] for p in self.watch})


# --- differences ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Derivative:
    """One extracted derivative with its error estimate and its one-sided slopes.

    ``value``, ``error`` in the unit of the derivative (dimensionless per rad, per unit u_hat,
    per unit of a normalized rate, or SI for propulsion); ``step``: h in the unit of the variable;
    ``slope_minus``, ``slope_plus``: one-sided differences at h/2; ``breakpoint``: a table
    breakpoint lies inside the stencil (see the module docstring).
    """

    name: str
    value: float
    error: float
    step: float
    slope_minus: float
    slope_plus: float
    breakpoint: bool
    unit: str = "1/rad"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class _Diff:
    value: np.ndarray
    error: np.ndarray
    minus: np.ndarray
    plus: np.ndarray
    kink: np.ndarray
    step: float


def _difference(f, h: float, floor=0.0) -> _Diff:
    """Central differences of the vector function ``f(delta)`` at h and h/2 (module docstring).

    ``floor``: the magnitude of the terms each component is summed from (its round-off is eps
    times that, not times the component: a rolling moment of zero at the trim is a sum of
    moments of order one).
    """
    f0, fp, fm, fp2, fm2 = f(0.0), f(h), f(-h), f(h / 2), f(-h / 2)
    # the base point again, after the others: what JSBSim's history (the previous passes'
    # rate terms, the engines' steady-state tolerance) leaves in a sample, per unit step
    noise = np.abs(f(0.0) - f0) / h
    d1 = (fp - fm) / (2 * h)
    d2 = (fp2 - fm2) / h
    rich = (4 * d2 - d1) / 3
    plus, minus = (fp2 - f0) / (h / 2), (f0 - fm2) / (h / 2)
    j1, j2 = (fp - 2 * f0 + fm) / h, plus - minus
    scale = np.maximum.reduce([np.abs(f0), np.abs(fp), np.abs(fm), np.broadcast_to(floor, f0.shape)])
    roundoff = 16 * _EPS * scale / h
    # a slope jump counts only above the round-off and above 1e-8 per unit x (a table slope
    # that small changes no mode): noise on a derivative that is zero is not a breakpoint
    kink = ((np.abs(j2) > 0.75 * np.abs(j1))
            & (np.abs(j2) > 1e-6 * np.abs(d2) + 100 * roundoff + 8 * noise)
            & (np.abs(j2) > 1e-8))
    value = np.where(kink, d2, rich)
    error = np.where(kink, 0.5 * np.abs(j2), np.abs(d2 - d1) / 3) + roundoff + 2 * noise
    return _Diff(value, error, minus, plus, kink, h)


def _derivative(name: str, d: _Diff, i: int, scale: float = 1.0, unit: str = "1/rad",
                correction: float = 0.0, correction_error: float = 0.0) -> Derivative:
    return Derivative(name, float(scale * (d.value[i] - correction)),
                      float(abs(scale) * (d.error[i] + correction_error)), float(d.step),
                      float(scale * (d.minus[i] - correction)), float(scale * (d.plus[i] - correction)),
                      bool(d.kink[i]), unit)


# --- the result --------------------------------------------------------------------------------
@dataclass(frozen=True)
class ControlMap:
    """How one data-file control maps onto the model's FCS.

    ``delta_data = sign * delta_reference`` [rad] (``sign`` -1 when the reference surface's positive
    deflection is opposite to this project's convention: :mod:`rq4verify.linear.conventions`);
    ``gearing_rad``: d(reference surface)/d(command) at the trim [rad per unit command];
    ``surfaces``: every aerodynamic input the command moves with its gearing [its unit per unit
    command]; ``fcs_gain``: d(delta_data)/d(state) with the FCS free [rad per SI state unit]
    (the instantaneous feedback, e.g. a yaw damper).
    """

    control: str
    command: str
    reference: str
    reference_unit_rad: float
    sign: float
    convention: str
    gearing_rad: float
    surfaces: dict
    fcs_gain: dict
    trim_position: float
    passes_to_settle: int = 1

    @property
    def data_per_command(self) -> float:
        """d(delta_data)/d(command) [rad per unit command]: this project's deflection per command."""
        return self.sign * self.gearing_rad

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["data_per_command"] = self.data_per_command
        return d


@dataclass(frozen=True, eq=False)
class Extraction:
    """Derivatives extracted from a JSBSim model at its trim (see the module docstring).

    Attributes
    ----------
    aircraft : AircraftData
        The data file of the extraction, as :func:`rq4verify.linear.load_aircraft` reads it
        (built from :attr:`data_file_text`, so file and object are the same).
    data_file_text : str
        The data file (TOML, ``docs/data-file.md``) with provenance per value.
    trim : JsbsimTrim
    derivatives : dict
        name -> :class:`Derivative` of every data-file derivative (internal sign conventions).
    controls : dict
        ``elevator``/``aileron``/``rudder`` -> :class:`ControlMap`; ``throttle`` -> dict.
    surface_derivatives : dict
        FCS property -> {coefficient: Derivative} (per unit of that property, surfaces held).
    fcs_feedback : dict
        Coefficient derivatives with the FCS free, name -> :class:`Derivative` (the held ones plus
        what the FCS adds; compare with :attr:`derivatives`).
    propulsion : dict
        The thrust line and law as measured.
    outside_schema : dict
        Measured terms the data file cannot hold, name -> value (SI or dimensionless).
    breakpoints : tuple of str
        Derivatives whose stencil contains a table breakpoint.
    jacobian, jacobian_fcs : rq4verify.linear.rigid_body.ForceJacobian
        The complete force Jacobian at the trim (every coefficient and propulsive component by
        every state, the products of inertia, inputs elevator, aileron, rudder [rad, this
        project's signs] and throttle [-]) with the surfaces held, and with the FCS free (its
        instantaneous feedback included, as JSBSim applies it in FGLinearization).
    """

    aircraft: AircraftData
    data_file_text: str
    trim: JsbsimTrim
    derivatives: dict
    controls: dict
    surface_derivatives: dict
    fcs_feedback: dict
    propulsion: dict
    outside_schema: dict
    breakpoints: tuple
    mass: dict
    evaluations: int
    jacobian: object = None
    jacobian_fcs: object = None
    #: state -> change of the surfaces when an FCS-free evaluation is repeated, relative to their
    #: change from the trim (0 for a pure-gain FCS; see _dynamic_fcs).
    fcs_dynamic: dict = field(default_factory=dict)

    def control(self, name: str) -> ControlMap:
        return self.controls[name]

    def to_dict(self) -> dict:
        return {"model": self.trim.model, "jsbsim_version": jsbsim_version(),
                "trim": self.trim.to_dict(),
                "derivatives": {k: v.to_dict() for k, v in self.derivatives.items()},
                "controls": {k: (v.to_dict() if isinstance(v, ControlMap) else v)
                             for k, v in self.controls.items()},
                "surface_derivatives": {p: {c: d.to_dict() for c, d in v.items()}
                                        for p, v in self.surface_derivatives.items()},
                "fcs_feedback": {k: v.to_dict() for k, v in self.fcs_feedback.items()},
                "propulsion": self.propulsion, "outside_schema": self.outside_schema,
                "breakpoints": list(self.breakpoints), "mass": self.mass,
                "evaluations": self.evaluations, "fcs_dynamic": dict(self.fcs_dynamic),
                "jacobian": None if self.jacobian is None else self.jacobian.to_dict(),
                "jacobian_fcs": None if self.jacobian_fcs is None else self.jacobian_fcs.to_dict()}


# --- the extraction ----------------------------------------------------------------------------
def _unit_to_rad(prop: str) -> float:
    """Radians per unit of an FCS property, by its name (1 for rad, pi/180 for deg, NaN else)."""
    if prop.endswith("-rad"):
        return 1.0
    if prop.endswith("-deg"):
        return units.RAD_PER_DEG
    return math.nan


def _step_of(prop: str) -> float:
    return SURFACE_STEP / _unit_to_rad(prop) if prop.endswith(("-rad", "-deg")) else SURFACE_STEP


def extract_derivatives(model: JsbsimAircraft, trim: JsbsimTrim) -> Extraction:
    """Extract the derivatives of ``model`` at ``trim`` (the model must be at that trim).

    Raises
    ------
    InputError
        A control cannot be driven: the model has no command property, or its FCS moves no surface
        the aerodynamics reads (the message names the property).
    """
    probe = _Probe(model)
    count = [0]

    def evaluate(dx, free=False):
        count[0] += 1
        return probe.sample(dx, free)

    with model.logged():
        try:
            result = _extract(model, trim, probe, evaluate)
        finally:
            probe.restore()
    return dataclasses.replace(result, evaluations=count[0])


def _extract(model, trim, probe, evaluate) -> Extraction:
    x0 = probe.x0
    V0 = x0["V"]
    s0 = evaluate({})
    qbar = s0.qbar_Pa
    S = probe.S_ft2 / units.SQFT_PER_M2
    b = probe.b_ft * units.M_PER_FT
    c = probe.c_ft * units.M_PER_FT
    # surfaces: every FCS property the aerodynamics reads (found with the whole FCS held, so that
    # a perturbed property acts on the aerodynamics directly, not through the components after it)
    probe.hold(True)
    surf = _surface_inputs(probe, lambda dx: evaluate(dx).vector())
    # the surfaces held, the rest of the FCS (engine channels) free
    probe.hold(True, only=tuple(surf))
    # alpha-dot / beta-dot from bank angles, then every sample corrected for the alpha-dot and
    # beta-dot the aerodynamics saw (see _rate_correction)
    rates = _rate_terms(evaluate)
    corr = _rate_correction(rates, s0)
    probe.hold(True)
    floor = _term_scale(s0, probe)
    surf = _surface_inputs(probe, lambda dx: corr(evaluate(dx)), only=tuple(surf), floor=floor)
    probe.hold(True, only=tuple(surf))
    held = {}
    for s in ("V", "alpha", "beta", "p", "q", "r", "h"):
        h = STEPS[s] * (V0 if s == "V" else 1.0)
        held[s] = _difference(lambda d, s=s: corr(evaluate({s: d})), h, floor)
    probe.hold(False)
    free = {}
    probe.watch = tuple(surf)
    for s in ("V", "alpha", "beta", "p", "q", "r", "theta", "phi"):
        h = STEPS.get(s, STEPS["alpha"]) * (V0 if s == "V" else 1.0)
        free[s] = _difference(lambda d, s=s: _with_positions(evaluate({s: d}, free=True), surf, corr), h,
                              np.concatenate([floor, np.zeros(len(surf))]))
    dynamic = _dynamic_fcs(probe, evaluate, free, surf, V0)
    gearing = {}
    for ctl, (cmd, _) in COMMANDS.items():
        if not model.has(cmd):
            raise UndrivableModelError(f"{model.spec.label}: its FCS has no command property '{cmd}'; the "
                             f"{ctl} cannot be driven (FGTrim and FGLinearization use that property)")
        gearing[ctl] = _gearing(probe, evaluate, cmd, surf)
    thr = _throttle(model, probe, evaluate)
    probe.watch = ()
    nsurf = len(surf)
    ext = _assemble(model, trim, s0, held, free, rates, surf, gearing, thr, qbar, S, b, c, nsurf)
    return dataclasses.replace(ext, fcs_dynamic=dynamic)


def _dynamic_fcs(probe: _Probe, evaluate, free: dict, surf: dict, V0: float) -> dict:
    """Whether the FCS's response to a state is a pure gain: the same evaluation twice in a row.

    A component with state (a filter, an integrator, a PID) steps once per model pass even at
    dt = 0, so repeating an evaluation moves the surfaces again. Returns state -> the largest
    change of a surface on the repeat relative to its change from the trim (0: a pure gain).
    """
    out = {}
    props = tuple(surf)
    nvec = len(_COEFFS) + len(_PROP) + 2
    for s, d in free.items():
        h = STEPS.get(s, STEPS["alpha"]) * (V0 if s == "V" else 1.0)
        first = evaluate({s: h}, free=True).positions
        again = evaluate({s: h}, free=True).positions
        change = max((abs(d.value[nvec + k]) * h for k in range(len(props))), default=0.0)
        moved = max((abs(again[p] - first[p]) for p in props), default=0.0)
        out[s] = float(moved / change) if change > 1e-14 else (math.inf if moved > 1e-14 else 0.0)
    evaluate({}, free=True)
    return out


def _term_scale(s0: _Sample, probe: _Probe) -> np.ndarray:
    """Magnitude of the terms each sampled component is a sum of (see :func:`_difference`).

    Coefficients: 1 (aerodynamic coefficients are sums of terms of order 0.01-1); propulsive
    forces: the thrust; moments: the thrust times the larger reference length; alpha-dot,
    beta-dot: 1e-3 rad/s (the rate terms' accelerations at small perturbations).
    """
    T = float(np.max(np.abs(s0.prop[:3]))) or 1.0
    length = max(probe.b_ft, probe.c_ft) * units.M_PER_FT
    return np.concatenate([np.ones(len(_COEFFS)), [T, T, T, T * length, T * length, T * length],
                           [1e-3, 1e-3]])


def _with_positions(sample: _Sample, surf: dict, corr) -> np.ndarray:
    return np.concatenate([corr(sample), [sample.positions[p] for p in surf]])


def _rate_correction(rates: dict, s0: _Sample):
    """The sample vector with the alpha-dot and beta-dot terms the aerodynamics saw removed.

    alpha-dot and beta-dot are read-only in JSBSim and carry the previous pass' accelerations
    (and so the history of the evaluations before): every sample's coefficients are brought to
    the trim's rate terms, C - C_alphadot (alphadot V0/V - alphadot_0) - C_betadot (betadot V0/V
    - betadot_0). The terms are per unit alphadot c/(2V), betadot b/(2V) (their definition),
    hence V0/V; the trim's own residual alphadot_0, betadot_0 (FGTrim's tolerance, ~1e-6 rad/s)
    is kept at the trim and removed from the speed dependence, so that the derivatives are those
    of the exact trim. The alphadot, betadot entries stay as read.
    """
    Ca, _, _ = rates["alphadot"]
    Cb, _, _ = rates["betadot"]
    n = len(Ca)
    V0, ad0, bd0 = s0.state["V"], s0.alphadot, s0.betadot

    def corr(sample: _Sample) -> np.ndarray:
        v = sample.vector()
        k = V0 / sample.state["V"]
        v[:n] = v[:n] - Ca * (sample.alphadot * k - ad0) - Cb * (sample.betadot * k - bd0)
        return v
    return corr


def _rate_terms(evaluate) -> dict:
    """alpha-dot and beta-dot derivatives of every coefficient from the bank-angle evaluations."""
    base = evaluate({})
    even, odd = [], []
    for phi in BANK_ANGLES_RAD:
        sp, sm = evaluate({"phi": phi}), evaluate({"phi": -phi})
        dv_even = (sp.vector() + sm.vector()) / 2 - base.vector()
        dv_odd = (sp.vector() - sm.vector()) / 2
        even.append(dv_even)
        odd.append(dv_odd)
    n = len(_COEFFS) + len(_PROP)
    ia, ib = n, n + 1
    # the base point again: the scatter JSBSim's history leaves in a sample
    noise = np.abs(evaluate({}).vector() - base.vector())[:n]
    out = {}
    for kind, parts, idx in (("alphadot", even, ia), ("betadot", odd, ib)):
        slopes = [p[:n] / p[idx] if abs(p[idx]) > 1e-12 else np.zeros(n) for p in parts]
        # the smaller bank angle's slope; its difference to the larger one's, and the scatter
        # per unit of the rate change, are the error estimate
        spread = np.abs(slopes[0] - slopes[1])
        # (plus the round-off of coefficients that are sums of terms of order one)
        scatter = ((2 * noise + 16 * _EPS) / abs(parts[0][idx]) if abs(parts[0][idx]) > 1e-12
                   else 0.0 * noise)
        out[kind] = (slopes[0], spread + scatter, [float(p[idx]) for p in parts])
    # the even part of beta-dot and the odd part of alpha-dot cross-contaminate at second order:
    # estimate each term from its own part only (they are orthogonal by the bank symmetry)
    return out


def _surface_inputs(probe: _Probe, vector, only: tuple[str, ...] | None = None, floor=0.0) -> dict:
    """FCS property -> _Diff of ``vector(dx)`` per unit of it (surfaces held); ``only`` these."""
    out = {}
    n = len(_COEFFS)
    # radians first: FGFCS's -rad and -deg positions are one value (writing either sets both),
    # so a -deg property that moves an accepted -rad one is an alias and is left out
    order = sorted(probe.fcs0 if only is None else only, key=lambda p: (not p.endswith("-rad"), p))
    for prop in order:
        v0 = probe.fcs0[prop]
        leaf = prop.rsplit("/", 1)[-1]
        if any(k in leaf for k in _ENGINE_INPUTS) or "-cmd" in leaf or leaf.endswith("cmd-norm"):
            continue
        h = _step_of(prop)
        probe.write(prop, v0 + h)
        alias = any(probe.fcs_nodes[q].get_double_value() != probe.fcs0[q] for q in out)
        probe.write(prop, v0)
        if alias:
            continue

        def f(d, prop=prop, v0=v0):
            probe.write(prop, v0 + d)
            return vector({})
        try:
            d = _difference(f, h, floor)
        finally:
            probe.write(prop, v0)
        if only is not None or np.any(np.abs(d.value[:n]) > 1e-10):
            out[prop] = d
    vector({})
    return out


def _gearing(probe: _Probe, evaluate, cmd: str, surf: dict) -> dict:
    """d(property)/d(command) of every aerodynamic input, FCS free (trim status set)."""
    fdm = probe.fdm
    c0 = fdm[cmd]
    props = tuple(surf)

    def positions(d):
        fdm[cmd] = c0 + d
        s = evaluate({}, free=True)
        return np.array([s.positions[p] for p in props])
    probe.watch = props
    try:
        d = _difference(positions, COMMAND_STEP)
        # a dynamic element between command and surface keeps moving in further passes
        fdm[cmd] = c0 + COMMAND_STEP
        first = positions(COMMAND_STEP)
        fdm.set_trim_status(True)
        fdm.suspend_integration()
        fdm.run()
        fdm.resume_integration()
        fdm.set_trim_status(False)
        again = np.array([fdm[p] for p in props])
    finally:
        fdm[cmd] = c0
        evaluate({}, free=True)
    settles = bool(np.allclose(first, again, rtol=1e-9, atol=1e-12))
    return {"props": props, "diff": d, "settled_in_one_evaluation": settles}


def _throttle(model: JsbsimAircraft, probe: _Probe, evaluate) -> dict:
    """Propulsive forces per throttle command (all engines, FCS free) and at full throttle."""
    fdm = probe.fdm
    cmds = [f"fcs/throttle-cmd-norm[{e.index}]" for e in model.engines]
    t0 = [fdm[c] for c in cmds]
    h = THROTTLE_STEP if max(t0) + THROTTLE_STEP <= 1.0 and min(t0) - THROTTLE_STEP >= 0.0 else \
        0.5 * min(1.0 - max(t0), min(t0))

    def f(d):
        for cmd, v in zip(cmds, t0):
            fdm[cmd] = v + d
        return evaluate({}, free=True).vector()
    try:
        d = _difference(f, max(h, 1e-6))
        for cmd in cmds:
            fdm[cmd] = 1.0
        full = evaluate({}, free=True)
    finally:
        for cmd, v in zip(cmds, t0):
            fdm[cmd] = v
        evaluate({}, free=True)
    return {"diff": d, "full": full, "trim_throttle": t0}


def _assemble(model, trim, s0, held, free, rates, surf, gearing, thr, qbar, S, b, c, nsurf) -> Extraction:
    V = s0.state["V"]
    nC, nP = len(_COEFFS), len(_PROP)
    iA, iB = nC + nP, nC + nP + 1
    Ca, Ca_err, _ = rates["alphadot"]
    Cb, Cb_err, _ = rates["betadot"]

    def corrected(d: _Diff, i: int, speed: bool = False):
        """The error the rate terms' own error estimate adds (the samples are already corrected)."""
        err = abs(Ca_err[i] * d.value[iA]) + abs(Cb_err[i] * d.value[iB])
        return 0.0, err

    ch, bh = c / (2 * V), b / (2 * V)
    ic = {k: i for i, k in enumerate(_COEFFS)}
    ip = {k: nC + i for i, k in enumerate(_PROP)}
    # propulsion at the trim: the thrust line
    Fx, Fy, Fz, Lp, Mp, Np = s0.prop
    T = math.hypot(Fx, Fz)
    eps = math.atan2(-Fz, Fx)
    arm = -Mp / T                       # offset above the CG times cos(eps)
    offset = arm / math.cos(eps)
    e_T = np.array([math.cos(eps), -math.sin(eps)])   # thrust direction (x, z body)
    alpha = s0.state["alpha"]

    def thrust_along(d: _Diff) -> tuple[float, float]:
        v = d.value[ip["Xp"]] * e_T[0] + d.value[ip["Zp"]] * e_T[1]
        e = d.error[ip["Xp"]] * abs(e_T[0]) + d.error[ip["Zp"]] * abs(e_T[1])
        return float(v), float(e)

    def prop_coeff(d: _Diff, axis: str) -> tuple[float, float]:
        """Propulsive side force [N] or moment [N m] derivative as a coefficient derivative."""
        length = {"Mp": c, "Yp": 1.0}.get(axis, b)
        return (float(d.value[ip[axis]] / (qbar * S * length)),
                float(d.error[ip[axis]] / (qbar * S * length)))

    notes: dict[str, str] = {}
    deriv: dict[str, Derivative] = {}
    outside: dict[str, float] = {}

    def put(name, d, coeff, scale, prop_axis=None, unit="1/rad"):
        i = ic[coeff]
        corr, cerr = corrected(d, i, speed=(d is held["V"]))
        der = _derivative(name, d, i, scale, unit, corr, cerr)
        if prop_axis is not None:
            pv, pe = prop_coeff(d, prop_axis)
            pv, pe = pv * scale, pe * abs(scale)
            if pv != 0.0:
                notes[name] = f"includes the propulsive part {pv:.6g}"
            der = dataclasses.replace(der, value=der.value + pv, error=der.error + pe,
                                      slope_minus=der.slope_minus + pv, slope_plus=der.slope_plus + pv)
        deriv[name] = der

    # longitudinal (u: per unit u_hat = dV/V; q, alphadot per unit c/(2V))
    for coeff in ("CD", "CL", "Cm"):
        ax = "Mp" if coeff == "Cm" else None
        put(f"{coeff}_u", held["V"], coeff, V, None)
        put(f"{coeff}_alpha", held["alpha"], coeff, 1.0, ax)
    for coeff in ("CL", "Cm"):
        put(f"{coeff}_q", held["q"], coeff, 1.0 / ch, "Mp" if coeff == "Cm" else None)
        i = ic[coeff]
        deriv[f"{coeff}_alphadot"] = Derivative(f"{coeff}_alphadot", float(Ca[i] / ch),
                                                float(Ca_err[i] / ch), BANK_ANGLES_RAD[0], float(Ca[i] / ch),
                                                float(Ca[i] / ch), False, "per unit alphadot c/(2V)")
    # lateral (body axes, body rates; p, r per unit b/(2V))
    for coeff, axis in (("CY", "Yp"), ("Cl", "Lp"), ("Cn", "Np")):
        put(f"{coeff}_beta", held["beta"], coeff, 1.0, None if coeff == "Cn" else axis)
        put(f"{coeff}_p", held["p"], coeff, 1.0 / bh, axis)
        put(f"{coeff}_r", held["r"], coeff, 1.0 / bh, axis)
    pv, pe = prop_coeff(held["beta"], "Np")
    deriv["CnT_beta"] = Derivative("CnT_beta", pv, pe, STEPS["beta"], pv, pv, False)
    # propulsion law
    TV, TV_err = thrust_along(held["V"])
    n_exp = V * TV / T
    Th, Th_err = thrust_along(held["h"])
    from rq4verify.linear.units import isa_density_gradient_per_m
    sigma = isa_density_gradient_per_m(trim.altitude_m)
    x_rho = Th / (sigma * T)
    Tthr, Tthr_err = thrust_along(thr["diff"])
    full = thr["full"]
    T_full = float(full.prop[0] * e_T[0] + full.prop[2] * e_T[1])
    # propulsive moment from the speed change not along the thrust line: into Cm_u
    Mp_V_line = -arm * TV
    Mp_V = held["V"].value[ip["Mp"]]
    extra_CmV = (Mp_V - Mp_V_line) * V / (qbar * S * c)
    if abs(extra_CmV) > 0:
        d = deriv["Cm_u"]
        deriv["Cm_u"] = dataclasses.replace(d, value=d.value + extra_CmV,
                                            slope_minus=d.slope_minus + extra_CmV,
                                            slope_plus=d.slope_plus + extra_CmV)
        notes["Cm_u"] = (f"includes the propulsive pitching moment's speed change off the thrust line "
                         f"{extra_CmV:.6g}")
    # thrust lift/drag with alpha beyond the body-fixed line's rotation: into CL_alpha, CD_alpha
    Ta, Ta_err = thrust_along(held["alpha"])
    if Ta != 0.0:
        for coeff in ("CD", "CL"):
            # dT along the line adds dT cos(a+e) to the wind-x force (-dD) and dT sin(a+e) to the
            # upward one (the model's -T sin(a+e) - L in the alpha row: +dL)
            add = (-math.cos(alpha + eps) * Ta if coeff == "CD" else math.sin(alpha + eps) * Ta) / (qbar * S)
            d = deriv[f"{coeff}_alpha"]
            deriv[f"{coeff}_alpha"] = dataclasses.replace(d, value=d.value + add,
                                                          slope_minus=d.slope_minus + add,
                                                          slope_plus=d.slope_plus + add)
            notes[f"{coeff}_alpha"] = (notes.get(f"{coeff}_alpha", "") +
                                       f" includes the thrust's change with alpha {add:.6g}").strip()
    # controls
    controls = {}
    surface_derivs = {}
    for prop, d in surf.items():
        surface_derivs[prop] = {co: _derivative(co, d, ic[co], 1.0, f"per unit of {prop}",
                                                *corrected(d, ic[co])) for co in _COEFFS}
    for ctl, (cmd, primary) in COMMANDS.items():
        controls[ctl] = _control_map(model, ctl, cmd, primary, surf, gearing[ctl], free, s0)
    for ctl, cm in controls.items():
        ref_rad = cm.gearing_rad
        for coeff in _control_coeffs(ctl):
            i = ic[coeff]
            val, err = 0.0, 0.0
            for prop, g in cm.surfaces.items():
                sd = surface_derivs[prop][coeff]
                val += sd.value * g / ref_rad
                err += sd.error * abs(g / ref_rad)
            name = f"{coeff}_{_short(ctl)}"
            # internal convention: delta_data = sign * delta_reference
            deriv[name] = Derivative(name, cm.sign * val, err, SURFACE_STEP, cm.sign * val,
                                     cm.sign * val, any(bool(surf[p].kink[i]) for p in cm.surfaces))
    # outside the schema
    for s, d in held.items():
        if s == "h":
            continue
        for coeff in _COEFFS:
            used = _used(coeff, s)
            if not used:
                i = ic[coeff]
                corr, _ = corrected(d, i, speed=(s == "V"))
                scale = {"V": V, "q": 1.0 / ch, "p": 1.0 / bh, "r": 1.0 / bh}.get(s, 1.0)
                outside[f"{coeff}_{_short_state(s)}"] = float(scale * (d.value[i] - corr))
        for axis in ("Yp", "Lp", "Mp", "Np"):
            if (axis, s) in _PROP_USED:
                continue
            pv, _ = prop_coeff(d, axis)
            scale = {"V": V, "q": 1.0 / ch, "p": 1.0 / bh, "r": 1.0 / bh}.get(s, 1.0)
            outside[f"{_PROP_NAMES[axis]}T_{_short_state(s)}"] = float(pv * scale)
    for coeff in _COEFFS:
        i = ic[coeff]
        if coeff not in ("CL", "Cm"):
            outside[f"{coeff}_alphadot"] = float(Ca[i] / ch)
        outside[f"{coeff}_betadot"] = float(Cb[i] / bh)
    for coeff in _COEFFS:
        outside[f"{coeff}_throttle_aero"] = float(thr["diff"].value[ic[coeff]])
    outside["propulsive_pitching_moment_per_throttle_off_line_Nm"] = float(
        thr["diff"].value[ip["Mp"]] + arm * Tthr)
    # FCS free derivatives (the held ones plus the FCS's instantaneous feedback)
    fcs = {}
    for s, d in free.items():
        for coeff in _COEFFS:
            scale = {"V": V, "q": 1.0 / ch, "p": 1.0 / bh, "r": 1.0 / bh}.get(s, 1.0)
            i = ic[coeff]
            corr, cerr = corrected(d, i, speed=(s == "V"))
            name = f"{coeff}_{_short_state(s)}"
            fcs[name] = _derivative(name, d, i, scale, "1/rad", corr, cerr)
    breakpoints = tuple(sorted(k for k, v in deriv.items() if v.breakpoint))
    prop_info = {"thrust_N": T, "thrust_angle_rad": eps, "thrust_offset_m": offset,
                 "speed_exponent": n_exp, "dT_dV_N_per_mps": TV, "dT_dV_error": TV_err,
                 "density_exponent_measured": x_rho, "dT_dh_N_per_m": Th,
                 "thrust_per_throttle_N": Tthr, "thrust_per_throttle_error_N": Tthr_err,
                 "full_throttle_thrust_N": T_full, "side_force_N": Fy, "rolling_moment_Nm": Lp,
                 "yawing_moment_Nm": Np, "trim_throttle": thr["trim_throttle"]}
    fdm = model.fdm
    mass = {"mass_kg": fdm["inertia/mass-slugs"] / units.SLUG_PER_KG,
            "Ixx_kg_m2": fdm["inertia/ixx-slugs_ft2"] / units.SLUGFT2_PER_KGM2,
            "Iyy_kg_m2": fdm["inertia/iyy-slugs_ft2"] / units.SLUGFT2_PER_KGM2,
            "Izz_kg_m2": fdm["inertia/izz-slugs_ft2"] / units.SLUGFT2_PER_KGM2,
            # JSBSim's inertia/ixz-slugs_ft2 is the tensor element J13 = -integral(x z dm)
            "Ixz_kg_m2": -fdm["inertia/ixz-slugs_ft2"] / units.SLUGFT2_PER_KGM2,
            "Ixy_kg_m2": fdm["inertia/ixy-slugs_ft2"] / units.SLUGFT2_PER_KGM2,
            "Iyz_kg_m2": fdm["inertia/iyz-slugs_ft2"] / units.SLUGFT2_PER_KGM2,
            "wing_area_m2": S, "span_m": b, "chord_m": c}
    throttle = {"commands": [f"fcs/throttle-cmd-norm[{e.index}]" for e in model.engines],
                "thrust_per_throttle_N": Tthr, "error_N": Tthr_err}
    controls["throttle"] = throttle
    jac_held, jac_free = _jacobians(trim, s0, held, free, rates, surface_derivs, controls, thr, mass,
                                    qbar)
    ext = Extraction(aircraft=None, data_file_text="", trim=trim, derivatives=deriv, controls=controls,
                     surface_derivatives=surface_derivs, fcs_feedback=fcs, propulsion=prop_info,
                     outside_schema=outside, breakpoints=breakpoints, mass=mass, evaluations=0,
                     jacobian=jac_held, jacobian_fcs=jac_free)
    doc = _data_document(model, ext, s0, notes, x_rho)
    prop_info = ext.propulsion
    from .jsbsim_model import jsbsim_version as _v
    text = data_file_text(doc, header=(f"Derivatives extracted from the JSBSim model {model.spec.label} "
                                       f"(JSBSim {_v()}) by rq4-verify derive\n"
                                       f"at its FGTrim trim; schema: docs/data-file.md"))
    try:
        aircraft = parse_aircraft(tomllib.loads(text), f"{model.spec.label} (extracted)")
    except DataFileError as exc:
        # e.g. a trim with almost no thrust: n = (V/T) dT/dV leaves the thrust law's range
        raise OutsideSchemaError(f"the derivatives extracted from {model.spec.label} do not fit the data-file "
                             f"schema ({exc}); measured thrust {prop_info['thrust_N']:.1f} N, dT/dV "
                             f"{prop_info['dT_dV_N_per_mps']:.4g} N/(m/s)", exc.field_name) from None
    return dataclasses.replace(ext, aircraft=aircraft, data_file_text=text)


def _jacobians(trim, s0, held, free, rates, surface_derivs, controls, thr, mass, qbar):
    """The :class:`~rq4verify.linear.rigid_body.ForceJacobian` held and with the FCS free."""
    from rq4verify.linear.rigid_body import FORCE_VARIABLES, ForceJacobian
    nC, nP = len(_COEFFS), len(_PROP)
    Ca, _, _ = rates["alphadot"]
    Cb, _, _ = rates["betadot"]

    def matrices(sweeps):
        dc = np.zeros((nC, len(FORCE_VARIABLES)))
        dp = np.zeros((nP, len(FORCE_VARIABLES)))
        for k, v in enumerate(FORCE_VARIABLES):
            if v in sweeps:
                dc[:, k] = sweeps[v].value[:nC]
                dp[:, k] = sweeps[v].value[nC:nC + nP]
            elif v == "alphadot":
                dc[:, k], dp[:, k] = Ca[:nC], Ca[nC:nC + nP]
            elif v == "betadot":
                dc[:, k], dp[:, k] = Cb[:nC], Cb[nC:nC + nP]
        return dc, dp
    inputs = ("elevator", "aileron", "rudder", "throttle")
    du_c = np.zeros((nC, len(inputs)))
    du_p = np.zeros((nP, len(inputs)))
    for k, ctl in enumerate(inputs[:3]):
        cm = controls[ctl]
        for prop, g in cm.surfaces.items():
            for i, co in enumerate(_COEFFS):
                du_c[i, k] += cm.sign * surface_derivs[prop][co].value * g / cm.gearing_rad
    du_c[:, 3] = thr["diff"].value[:nC]
    du_p[:, 3] = thr["diff"].value[nC:nC + nP]
    m = mass
    J = np.array([[m["Ixx_kg_m2"], -m["Ixy_kg_m2"], -m["Ixz_kg_m2"]],
                  [-m["Ixy_kg_m2"], m["Iyy_kg_m2"], -m["Iyz_kg_m2"]],
                  [-m["Ixz_kg_m2"], -m["Iyz_kg_m2"], m["Izz_kg_m2"]]])
    common = dict(mass_kg=m["mass_kg"], inertia_kg_m2=J, gravity_mps2=trim.specific_force_mps2,
                  wing_area_m2=m["wing_area_m2"], span_m=m["span_m"], chord_m=m["chord_m"],
                  density_kg_m3=trim.density_kg_m3, speed_mps=s0.state["V"],
                  alpha_rad=s0.state["alpha"], beta_rad=s0.state["beta"], theta_rad=trim.theta_rad,
                  phi_rad=trim.phi_rad, coefficients=s0.coeff.copy(), propulsive=s0.prop.copy(),
                  inputs=inputs, d_coefficients_du=du_c, d_propulsive_du=du_p)
    dc, dp = matrices(held)
    held_j = ForceJacobian(d_coefficients=dc, d_propulsive=dp, **common)
    dc, dp = matrices(free)
    free_j = ForceJacobian(d_coefficients=dc, d_propulsive=dp, **common)
    return held_j, free_j


def _short(ctl: str) -> str:
    return {"elevator": "de", "aileron": "da", "rudder": "dr"}[ctl]


def _short_state(s: str) -> str:
    return {"V": "u"}.get(s, s)


def _control_coeffs(ctl: str) -> tuple[str, ...]:
    return ("CD", "CL", "Cm") if ctl == "elevator" else ("Cl", "CY", "Cn")


#: Which (coefficient, state) pairs the data file holds.
_USED = {("CD", "V"), ("CL", "V"), ("Cm", "V"), ("CD", "alpha"), ("CL", "alpha"), ("Cm", "alpha"),
         ("CL", "q"), ("Cm", "q"), ("CY", "beta"), ("Cl", "beta"), ("Cn", "beta"), ("CY", "p"),
         ("Cl", "p"), ("Cn", "p"), ("CY", "r"), ("Cl", "r"), ("Cn", "r")}


#: Propulsive (axis, state) derivatives that go into the data file (added to the aerodynamic ones
#: of the same axis, the speed ones through the thrust law, Cn_beta's into CnT_beta).
_PROP_USED = {("Mp", "V"), ("Mp", "alpha"), ("Mp", "q"), ("Yp", "beta"), ("Yp", "p"), ("Yp", "r"),
              ("Lp", "beta"), ("Lp", "p"), ("Lp", "r"), ("Np", "beta"), ("Np", "p"), ("Np", "r")}
_PROP_NAMES = {"Yp": "CY", "Lp": "Cl", "Mp": "Cm", "Np": "Cn"}


def _used(coeff: str, state: str) -> bool:
    return (coeff, state) in _USED


def _control_map(model, ctl, cmd, primary, surf, gear, free, s0) -> ControlMap:
    props = gear["props"]
    g = {p: float(gear["diff"].value[k]) for k, p in enumerate(props)}
    moved = {p: v for p, v in g.items() if abs(v) > 1e-9}
    if not moved:
        raise UndrivableModelError(f"{model.spec.label}: '{cmd}' moves no surface the aerodynamics reads (with the "
                         f"FCS at the trim and its trim status set): the {ctl} cannot be driven")
    ip = _COEFFS.index(primary)
    ref = next((p for p in _REFERENCE_SURFACES[ctl] if p in moved), None)
    if ref is None:
        rad_props = [p for p in moved if p.endswith(("-rad", "-deg"))] or list(moved)
        ref = max(rad_props, key=lambda p: abs(surf[p].value[ip] * moved[p]))
    unit = _unit_to_rad(ref)
    if not math.isfinite(unit):
        unit = 1.0
    gearing_rad = moved[ref] * unit
    effect = sum(surf[p].value[ip] * moved[p] for p in moved) / moved[ref]   # per unit of ref
    positive, negative = _CONVENTIONS[ctl]
    # this project's convention: elevator Cm < 0, aileron Cl > 0, rudder Cn > 0 per positive deflection
    ours = (effect / unit < 0) if ctl == "elevator" else (effect / unit > 0)
    sign = 1.0 if ours else -1.0
    convention = positive if ours else negative
    # instantaneous FCS feedback d(delta_data)/d(state)
    k_ref = list(props).index(ref)
    nvec = len(_COEFFS) + len(_PROP) + 2
    gains = {}
    for s, d in free.items():
        gains[s] = float(sign * d.value[nvec + k_ref] * unit)
    return ControlMap(control=ctl, command=cmd, reference=ref, reference_unit_rad=unit, sign=sign,
                      convention=convention, gearing_rad=gearing_rad, surfaces=moved, fcs_gain=gains,
                      trim_position=float(model.fdm[ref]) * unit,
                      passes_to_settle=1 if gear["settled_in_one_evaluation"] else 2)


def _vt(value: float, source: str, note: str = "", precision: float | None = None) -> dict:
    d = {"value": float(value), "source": source}
    if note:
        d["note"] = note
    if precision is not None:
        d["precision"] = float(precision)
    return d


def _data_document(model: JsbsimAircraft, ext: Extraction, s0: _Sample, notes: dict, x_rho: float) -> dict:
    from rq4verify.linear.aircraft_data import DENSITY_EXPONENT_RANGE
    trim = ext.trim
    src = f"JSBSim {jsbsim_version()} {model.spec.label}"
    m = ext.mass
    deriv = ext.derivatives
    cond_name = trim.condition.name if trim.condition.name != "custom" else "trim"
    rule = ("central differences at h and h/2, Richardson extrapolation; precision = error "
            "estimate |D(h/2) - D(h)|/3 + round-off")

    def d_entry(name):
        der = deriv[name]
        note = f"h = {der.step:.3g}" + (f"; {notes[name]}" if name in notes else "")
        if der.breakpoint:
            note += (f"; table breakpoint inside the stencil: one-sided slopes {der.slope_minus:.6g} "
                     f"and {der.slope_plus:.6g}, value their mean")
        return _vt(der.value, f"{src}: {rule}", note, max(der.error, 1e-15))

    lon_names = ("CD_u", "CD_alpha", "CL_u", "CL_alpha", "CL_alphadot", "CL_q", "Cm_u", "Cm_alpha",
                 "Cm_alphadot", "Cm_q", "CD_de", "CL_de", "Cm_de")
    lat_names = ("CY_beta", "CY_p", "CY_r", "Cl_beta", "Cl_p", "Cl_r", "Cn_beta", "Cn_p", "Cn_r",
                 "CnT_beta", "Cl_da", "Cl_dr", "CY_da", "CY_dr", "Cn_da", "Cn_dr")
    lo, hi = DENSITY_EXPONENT_RANGE
    x_file = min(max(x_rho, lo), hi)
    pr = ext.propulsion
    ctl = ext.controls
    conv = {k: ctl[k] for k in ("elevator", "aileron", "rudder")}

    def limit(k):
        return _vt(abs(math.degrees(conv[k].gearing_rad)),
                   f"{src}: d({conv[k].reference})/d({conv[k].command}) at the trim",
                   "the gearing of the command (deflection per unit of normalized command), not a "
                   "stop: the generated JSBSim model maps commands with the same slope")

    def file_sign(name, k):
        # the file gives derivatives in the reference surface's own sign (its convention says so)
        return conv[k].sign

    lon = {n: d_entry(n) for n in lon_names}
    lat = {n: d_entry(n) for n in lat_names}
    for n, k in (("CD_de", "elevator"), ("CL_de", "elevator"), ("Cm_de", "elevator"),
                 ("Cl_da", "aileron"), ("CY_da", "aileron"), ("Cn_da", "aileron"),
                 ("Cl_dr", "rudder"), ("CY_dr", "rudder"), ("Cn_dr", "rudder")):
        table = lon if n in lon else lat
        table[n]["value"] = table[n]["value"] * file_sign(n, k)
    doc = {
        "schema_version": 1,
        "aircraft": {"name": model.spec.name, "title": f"{model.title} (extracted from JSBSim "
                                                      f"{model.spec.name})",
                     "reference": f"{src}, FGTrim full trim at {trim.altitude_m:.1f} m, "
                                  f"{trim.speed_mps * units.KT_PER_MPS:.3f} kt TAS"},
        "geometry": {"wing_area_m2": _vt(m["wing_area_m2"], f"{src}: metrics/Sw-sqft"),
                     "chord_m": _vt(m["chord_m"], f"{src}: metrics/cbarw-ft"),
                     "span_m": _vt(m["span_m"], f"{src}: metrics/bw-ft")},
        "mass": {"mass_kg": _vt(m["mass_kg"], f"{src}: inertia/mass-slugs at the trim"),
                 "Ixx_kg_m2": _vt(m["Ixx_kg_m2"], f"{src}: inertia/ixx-slugs_ft2"),
                 "Iyy_kg_m2": _vt(m["Iyy_kg_m2"], f"{src}: inertia/iyy-slugs_ft2"),
                 "Izz_kg_m2": _vt(m["Izz_kg_m2"], f"{src}: inertia/izz-slugs_ft2"),
                 "Ixz_kg_m2": _vt(m["Ixz_kg_m2"], f"{src}: -inertia/ixz-slugs_ft2",
                                  "JSBSim's ixz property is the tensor element -integral(x z dm)"
                                  + (f"; Ixy {m['Ixy_kg_m2']:.6g}, Iyz {m['Iyz_kg_m2']:.6g} kg m^2 "
                                     f"are not in the schema" if m["Ixy_kg_m2"] or m["Iyz_kg_m2"] else "")),
                 "Ixz_convention": "integral_xz_dm",
                 **({} if _triangle_ok(m) else {"check_triangle_inequality": False})},
        "reference": {"altitude_m": _vt(trim.altitude_m, f"{src}: position/h-sl-ft at the trim"),
                      "speed_kt": _vt(trim.speed_mps * units.KT_PER_MPS, f"{src}: velocities/vt-fps"),
                      "alpha_deg": _vt(math.degrees(trim.alpha_rad), f"{src}: aero/alpha-rad"),
                      "CL": _vt(float(s0.coeff[0]), f"{src}: wind-axis aerodynamic lift / (q S)"),
                      "CD": _vt(float(s0.coeff[1]), f"{src}: wind-axis aerodynamic drag / (q S)"),
                      "flight_path_deg": _vt(0.0, "FGTrim level trim (gamma = 0)")},
        "conditions": {name: {"altitude_m": trim.altitude_m,
                              "speed_kt": trim.speed_mps * units.KT_PER_MPS,
                              "gravity_mps2": trim.specific_force_mps2,
                              "note": (f"the trim the derivatives were extracted at ({src}); gravity: "
                                       f"the specific force of JSBSim's level flight (gravitation "
                                       f"{trim.gravity_mps2:.6f} m/s^2 less the centrifugal term of "
                                       f"its rotating Earth)")}
                       for name in dict.fromkeys((cond_name, "mission"))},
        "derivatives": {"angle_unit": "per_rad", "axes": "body", "frame": "body_fixed",
                        "longitudinal_rate_length": "chord/2", "lateral_rate_length": "span/2",
                        "longitudinal": lon, "lateral": lat},
        "propulsion": {
            "speed_exponent": _vt(pr["speed_exponent"], f"{src}: (V/T) dT/dV, constant throttle and "
                                                        f"altitude, engines at steady state"),
            "thrust_offset_m": _vt(pr["thrust_offset_m"], f"{src}: line of action of the propulsive "
                                                          f"force in the symmetry plane"),
            "thrust_angle_deg": _vt(math.degrees(pr["thrust_angle_rad"]), f"{src}: inclination of the "
                                                                          f"propulsive force to x_b"),
            "max_thrust_sl_N": _vt(pr["full_throttle_thrust_N"] * (1.0 / (trim.density_kg_m3 /
                                   units.isa_density_kg_m3(0.0)) ** x_file),
                                   f"{src}: full-throttle thrust at the trim condition lapsed to sea "
                                   f"level with the density exponent",
                                   "only bounds the analytic trim envelope"),
            "density_exponent": _vt(x_file, f"{src}: dT/dh / (sigma T) at constant TAS",
                                    f"measured {x_rho:.6g}" + ("" if x_file == x_rho else
                                    f", limited to the schema's {lo}..{hi}")),
            "thrust_per_throttle_N": _vt(pr["thrust_per_throttle_N"], f"{src}: dT/d(throttle-cmd-norm) "
                                         f"of every engine together, engines at steady state"),
        },
        "controls": {"elevator_limit_deg": limit("elevator"), "aileron_limit_deg": limit("aileron"),
                     "rudder_limit_deg": limit("rudder"),
                     "elevator_convention": conv["elevator"].convention,
                     "aileron_convention": conv["aileron"].convention,
                     "rudder_convention": conv["rudder"].convention},
        "extraction": _extraction_table(model, ext),
    }
    return doc


def _triangle_ok(m: dict) -> bool:
    """Whether the principal moments satisfy the triangle inequality (a real mass distribution).

    Some JSBSim models do not (the global5000: Izz > Ixx + Iyy); their data file then says
    ``check_triangle_inequality = false`` and the loader checks positive definiteness only.
    """
    J = np.array([[m["Ixx_kg_m2"], -m["Ixy_kg_m2"], -m["Ixz_kg_m2"]],
                  [-m["Ixy_kg_m2"], m["Iyy_kg_m2"], -m["Iyz_kg_m2"]],
                  [-m["Ixz_kg_m2"], -m["Iyz_kg_m2"], m["Izz_kg_m2"]]])
    a, b, c = np.linalg.eigvalsh(J)
    return bool(a > 0 and c <= (a + b) * (1.0 + 1e-9))


def _extraction_table(model: JsbsimAircraft, ext: Extraction) -> dict:
    trim = ext.trim
    ctl = {k: v for k, v in ext.controls.items() if k != "throttle"}
    return {
        "model": model.spec.name, "root": model.spec.root_dir, "installed_fleet": model.spec.installed,
        "jsbsim_version": jsbsim_version(), "condition": trim.condition.name,
        "trim_alpha_deg": math.degrees(trim.alpha_rad), "trim_theta_deg": math.degrees(trim.theta_rad),
        "trim_phi_deg": math.degrees(trim.phi_rad), "trim_throttle": trim.throttle,
        "trim_mach": trim.mach, "density_kg_m3": trim.density_kg_m3,
        "gravity_mps2": trim.gravity_mps2, "specific_force_mps2": trim.specific_force_mps2,
        "step_rule": ("central differences at h and h/2 with Richardson extrapolation; error "
                      "|D(h/2) - D(h)|/3 + 16 eps |f|/h; a breakpoint inside the stencil gives the "
                      "inner difference and half the slope jump"),
        "steps": {k: v for k, v in STEPS.items()}, "bank_angles_deg": [math.degrees(a) for a in BANK_ANGLES_RAD],
        "configuration": list(trim.configuration),
        "controls": {k: {"command": v.command, "reference": v.reference, "sign": v.sign,
                         "gearing_rad_per_command": v.gearing_rad,
                         "trim_position_rad": v.trim_position,
                         "surfaces": {p: g for p, g in v.surfaces.items()},
                         "fcs_gain": dict(v.fcs_gain)} for k, v in ctl.items()},
        "breakpoints": list(ext.breakpoints),
        "outside_schema": {k: v for k, v in ext.outside_schema.items() if v != 0.0},
    }
