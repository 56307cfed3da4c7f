"""Linearizations of the JSBSim model at a level trim, reduced to the project's states.

Two independent Jacobians of JSBSim's equations of motion are computed at the
trim of :func:`rq4verify.nonlinear.trim.trim_fdm`:

* ``fglinearization`` -- JSBSim's own ``FGLinearization`` (4th-order central
  differences, h = 1e-4 in native units: ft/s, rad, rad/s, ft, normalized
  commands; ``src/initialization/FGLinearization.cpp``). Its states are
  ``Vt Alpha Theta Q Beta Phi P Psi R Latitude Longitude Alt`` and inputs
  ``ThtlCmd DaCmd DeCmd DrCmd``. Each evaluation re-runs the model with
  integration suspended only until the *state* sum stops changing, so the
  alpha-dot loop (alpha-dot is computed from the previous pass'
  accelerations) is cut after one pass: the alpha and q rows miss the
  CL_alphadot and Cm_alphadot feedback. :func:`fglinearization` therefore
  also returns the rows corrected with the generated model's alpha-dot
  derivatives (see :func:`_alphadot_correction`).
* ``central_difference`` -- our own central differences of JSBSim's
  accelerations: each perturbed state is set through the initial condition
  (Euler angles, body velocities, rates, altitude), the model is run with
  integration suspended until every acceleration (and so alpha-dot) has
  converged, and the state derivatives are formed from u', v', w', p', q',
  r' and JSBSim's Euler rates and h-dot.

Both are converted to SI (m/s, m, rad) and to surface deflections [rad]
(normalized command times the surface limit), and returned as
python-control StateSpace objects named as in :mod:`rq4verify.linear.conventions`.
After FGLinearization the integration step is restored (JSBSim issue #989:
the simulation otherwise silently stays frozen at dt = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control as ct
import jsbsim
import numpy as np

from rq4verify.linear import conventions as cv
from rq4verify.linear import units
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import TrimError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.vocabulary import model_name

from .fdm import LoadedModel, load_model
from .trim import TrimResult, trim_fdm

#: JSBSim state names -> (our name, factor native -> SI).
_NATIVE_STATES = {
    "Vt": ("V", units.M_PER_FT), "Alpha": ("alpha", 1.0), "Theta": ("theta", 1.0),
    "Q": ("q", 1.0), "Beta": ("beta", 1.0), "Phi": ("phi", 1.0), "P": ("p", 1.0),
    "Psi": ("psi", 1.0), "R": ("r", 1.0), "Alt": ("h", units.M_PER_FT),
}
_NATIVE_INPUTS = {"DeCmd": "elevator", "DaCmd": "aileron", "DrCmd": "rudder", "ThtlCmd": "throttle"}
_CMD_PROPERTY = {"elevator": "fcs/elevator-cmd-norm", "aileron": "fcs/aileron-cmd-norm",
                 "rudder": "fcs/rudder-cmd-norm", "throttle": "fcs/throttle-cmd-norm"}

#: Our full state (SI) for the central-difference linearization.
FULL_STATES = ("V", "alpha", "theta", "q", "h", "beta", "p", "r", "phi", "psi")
FULL_INPUTS = ("elevator", "aileron", "rudder", "throttle")
#: Central-difference steps in SI: small enough that the O(h^2) truncation is
#: below 1e-7 relative for this nearly linear model, large enough that
#: double-precision round-off (1e-16 of ~10 m/s^2) stays below 1e-10 in A.
DEFAULT_STEPS = {"V": 0.05, "alpha": 1e-4, "theta": 1e-4, "q": 1e-4, "h": 1.0, "beta": 1e-4,
                 "p": 1e-4, "r": 1e-4, "phi": 1e-4, "psi": 1e-4,
                 "elevator": 1e-4, "aileron": 1e-4, "rudder": 1e-4, "throttle": 1e-4}


@dataclass(frozen=True, eq=False)
class Linearization:
    """A JSBSim linearization reduced to the project's state sets (SI, rad).

    Attributes
    ----------
    trim : TrimResult
        The trim it was taken at.
    method : str
        ``"central_difference"``, ``"fglinearization"`` (raw) or
        ``"fglinearization+alphadot"`` (alpha-dot loop restored).
    longitudinal : control.StateSpace
        States (V, alpha, theta, q) [m/s, rad, rad, rad/s], input elevator [rad].
    longitudinal_altitude : control.StateSpace
        States (V, alpha, theta, q, h) [.., m], input elevator [rad].
    lateral : control.StateSpace
        States (beta, p, r, phi, psi), inputs (aileron, rudder) [rad].
    full : control.StateSpace
        Every state of :data:`FULL_STATES` and input of :data:`FULL_INPUTS`
        (throttle normalized) in SI.
    longitudinal_throttle : control.StateSpace
        States (V, alpha, theta, q), inputs elevator [rad] and throttle [-].
    """

    trim: TrimResult
    method: str
    longitudinal: ct.StateSpace
    longitudinal_altitude: ct.StateSpace
    lateral: ct.StateSpace
    full: ct.StateSpace
    notes: tuple[str, ...] = field(default_factory=tuple)
    longitudinal_throttle: ct.StateSpace | None = None

    def modes(self, altitude_coupled: bool = False):
        """Modes of the reduced models (:func:`rq4verify.linear.modes.identify_modes`)."""
        from rq4verify.linear.modes import identify_modes
        lon = self.longitudinal_altitude if altitude_coupled else self.longitudinal
        return identify_modes(lon, self.lateral)

    def to_dict(self) -> dict:
        def sysd(s):
            return {"states": list(s.state_labels), "inputs": list(s.input_labels),
                    "A": np.asarray(s.A).tolist(), "B": np.asarray(s.B).tolist()}
        return {"method": self.method, "trim": self.trim.to_dict(),
                "longitudinal": sysd(self.longitudinal),
                "longitudinal_altitude": sysd(self.longitudinal_altitude),
                "lateral": sysd(self.lateral), "notes": list(self.notes)}


def _input_factor(aircraft: AircraftData, name: str) -> float:
    """Surface [rad] per normalized command (1 for throttle)."""
    c = aircraft.controls
    return {"elevator": c.elevator_limit_rad, "aileron": c.aileron_limit_rad,
            "rudder": c.rudder_limit_rad, "throttle": 1.0}[name]


def _subsystem(A: np.ndarray, B: np.ndarray, states, inputs, keep_states, keep_inputs,
               name: str) -> ct.StateSpace:
    si = [states.index(s) for s in keep_states]
    ui = [inputs.index(u) for u in keep_inputs]
    a = A[np.ix_(si, si)]
    b = B[np.ix_(si, ui)]
    n = len(si)
    names = [model_name(x) for x in keep_states]            # the vocabulary's names, unit in each
    return ct.ss(a, b, np.eye(n), np.zeros((n, len(ui))), states=names,
                 outputs=names, inputs=[model_name(x) for x in keep_inputs], name=name)


def _reduce(A: np.ndarray, B: np.ndarray, states, inputs) -> dict[str, ct.StateSpace]:
    lon = cv.LONGITUDINAL_STATES
    return {
        "longitudinal": _subsystem(A, B, states, inputs, lon, cv.LONGITUDINAL_INPUTS, "longitudinal"),
        "longitudinal_altitude": _subsystem(A, B, states, inputs, (*lon, cv.ALTITUDE_STATE[0]),
                                            cv.LONGITUDINAL_INPUTS, "longitudinal_altitude"),
        "lateral": _subsystem(A, B, states, inputs, cv.LATERAL_STATES, cv.LATERAL_INPUTS, "lateral"),
        "longitudinal_throttle": _subsystem(A, B, states, inputs, lon,
                                            (*cv.LONGITUDINAL_INPUTS, cv.THROTTLE_INPUT),
                                            "longitudinal"),
        "full": _subsystem(A, B, states, inputs, FULL_STATES, FULL_INPUTS, "full"),
    }


# --- FGLinearization ------------------------------------------------------------
def fglinearization_raw(fdm: jsbsim.FGFDMExec, aircraft: AircraftData, dt_s: float):
    """JSBSim's FGLinearization at the current (trimmed) state, converted to SI.

    Returns
    -------
    A, B : ndarray
        Over :data:`FULL_STATES` and :data:`FULL_INPUTS` (SI, rad).
    """
    lin = jsbsim.FGLinearization(fdm)
    fdm.set_dt(dt_s)                      # issue #989: FGLinearization leaves dt = 0
    x_names, u_names = list(lin.x_names), list(lin.u_names)
    A_n, B_n = np.asarray(lin.system_matrix), np.asarray(lin.input_matrix)
    x_idx, x_fac = [], []
    for s in FULL_STATES:
        native = next(k for k, (ours, _) in _NATIVE_STATES.items() if ours == s)
        x_idx.append(x_names.index(native))
        x_fac.append(_NATIVE_STATES[native][1])
    u_idx, u_fac = [], []
    for u in FULL_INPUTS:
        native = next(k for k, ours in _NATIVE_INPUTS.items() if ours == u)
        u_idx.append(u_names.index(native))
        u_fac.append(_input_factor(aircraft, u))
    S = np.diag(x_fac)                    # x_SI = S x_native
    A = S @ A_n[np.ix_(x_idx, x_idx)] @ np.linalg.inv(S)
    B = S @ B_n[np.ix_(x_idx, u_idx)] @ np.diag(1.0 / np.asarray(u_fac))
    # Latitude/Longitude are dropped: on the non-rotating 1000 R_E planet their
    # couplings are O(V/R) ~ 3e-8 1/s.
    return A, B, {"x_names": x_names, "u_names": u_names, "x_units": list(lin.x_units),
                  "u_units": list(lin.u_units)}


def _alphadot_correction(A: np.ndarray, B: np.ndarray, aircraft: AircraftData,
                         trim: TrimResult) -> tuple[np.ndarray, np.ndarray]:
    """Restore the alpha-dot loop that FGLinearization cuts.

    In each FGLinearization evaluation the aerodynamics sees the alpha-dot
    of the previous model pass, which was computed without the CL_alphadot
    lift: alpha'_0 = f_alpha(x). The converged value solves
    (m V + Z_ad) alpha' = m V alpha'_0, Z_ad = q S CL_alphadot cbar/(2V)
    [N s], i.e. alpha' = alpha'_0 / (1 + k), k = Z_ad / (m V) (the factor of
    Stevens & Lewis eq. 3.4-1 with the alpha-dot term moved left). The q row
    already contains M_ad alpha'_0 (M_ad = q S cbar Cm_alphadot cbar/(2V) / Iy
    [1/s]); it needs M_ad alpha', so it is corrected by
    -M_ad (alpha'_0 - alpha') = -M_ad k/(1+k) alpha'_0. Uses the data's
    CL_alphadot and Cm_alphadot, which the generated XML implements.
    """
    ia, iq = FULL_STATES.index("alpha"), FULL_STATES.index("q")
    lon = aircraft.longitudinal
    V = trim.speed_mps
    qS = 0.5 * trim.density_kg_m3 * V**2 * aircraft.geometry.wing_area_m2
    c = aircraft.geometry.chord_m
    k = qS * lon.CL_alphadot * c / (2.0 * V) / (aircraft.mass.mass_kg * V)
    M_ad = qS * c * lon.Cm_alphadot * c / (2.0 * V) / aircraft.mass.Iyy_kg_m2
    A, B = A.copy(), B.copy()
    a0, b0 = A[ia].copy(), B[ia].copy()
    A[ia] = a0 / (1.0 + k)
    B[ia] = b0 / (1.0 + k)
    A[iq] -= M_ad * k / (1.0 + k) * a0
    B[iq] -= M_ad * k / (1.0 + k) * b0
    return A, B


def fglinearization(model: LoadedModel, trim: TrimResult, correct_alphadot: bool = True,
                    dt_s: float | None = None) -> Linearization:
    """JSBSim's FGLinearization at ``trim`` reduced to our states (see module docstring)."""
    dt = dt_s if dt_s is not None else model.fdm.get_delta_t() or 1.0 / 120.0
    A, B, meta = fglinearization_raw(model.fdm, model.aircraft, dt)
    method = "fglinearization"
    notes = [f"native states {meta['x_names']} [{', '.join(meta['x_units'])}]; "
             f"inputs {meta['u_names']} [{', '.join(meta['u_units'])}]"]
    if correct_alphadot:
        A, B = _alphadot_correction(A, B, model.aircraft, trim)
        method = "fglinearization+alphadot"
        notes.append("alpha and q rows corrected for the alpha-dot loop with the data's "
                     "CL_alphadot, Cm_alphadot")
    return Linearization(trim=trim, method=method, notes=tuple(notes), **_reduce(A, B, FULL_STATES,
                                                                               FULL_INPUTS))


# --- our own central differences --------------------------------------------------
@dataclass
class _Evaluator:
    """Sets a state and inputs on the FDM and returns JSBSim's state derivatives (SI)."""

    fdm: jsbsim.FGFDMExec
    aircraft: AircraftData
    x0: dict
    u0: dict
    max_passes: int = 50
    passes_used: int = 0

    def derivatives(self, x: dict, u: dict) -> np.ndarray:
        fdm = self.fdm
        for name, value in u.items():
            fdm[_CMD_PROPERTY[name]] = value / _input_factor(self.aircraft, name)
        V, a, b = x["V"], x["alpha"], x["beta"]
        # body velocity from V, alpha, beta (conventions: alpha = atan(w/u), beta = asin(v/V))
        u_b = V * math.cos(a) * math.cos(b)
        v_b = V * math.sin(b)
        w_b = V * math.sin(a) * math.cos(b)
        fdm["ic/phi-rad"] = x["phi"]
        fdm["ic/theta-rad"] = x["theta"]
        fdm["ic/psi-true-rad"] = x["psi"]
        fdm["ic/h-sl-ft"] = x["h"] * units.FT_PER_M
        fdm["ic/u-fps"] = u_b * units.FT_PER_M
        fdm["ic/v-fps"] = v_b * units.FT_PER_M
        fdm["ic/w-fps"] = w_b * units.FT_PER_M
        fdm["ic/p-rad_sec"] = x["p"]
        fdm["ic/q-rad_sec"] = x["q"]
        fdm["ic/r-rad_sec"] = x["r"]
        fdm.run_ic()
        prev = None
        fdm.set_trim_status(True)
        try:
            for i in range(self.max_passes):
                fdm.suspend_integration()
                fdm.run()
                fdm.resume_integration()
                cur = self._read()
                if prev is not None and np.all(np.abs(cur - prev) <= 1e-13 * (1.0 + np.abs(cur))):
                    break
                prev = cur
            else:
                raise TrimError(f"JSBSim accelerations did not settle in {self.max_passes} "
                                f"passes with integration suspended (alpha-dot loop)")
        finally:
            fdm.set_trim_status(False)
        self.passes_used = max(self.passes_used, i + 1)
        return cur

    def _read(self) -> np.ndarray:
        fdm = self.fdm
        ft = units.M_PER_FT
        u, v, w = (fdm[f"velocities/{c}-fps"] * ft for c in "uvw")
        ud, vd, wd = (fdm[f"accelerations/{c}dot-ft_sec2"] * ft for c in "uvw")
        V = math.sqrt(u * u + v * v + w * w)
        Vd = (u * ud + v * vd + w * wd) / V
        uw2 = u * u + w * w
        ad = (u * wd - w * ud) / uw2
        bd = (vd * V - v * Vd) / (V * math.sqrt(uw2))
        d = {
            "V": Vd, "alpha": ad, "beta": bd,
            "p": fdm["accelerations/pdot-rad_sec2"], "q": fdm["accelerations/qdot-rad_sec2"],
            "r": fdm["accelerations/rdot-rad_sec2"],
            "phi": fdm["velocities/phidot-rad_sec"], "theta": fdm["velocities/thetadot-rad_sec"],
            "psi": fdm["velocities/psidot-rad_sec"], "h": fdm["velocities/h-dot-fps"] * ft,
        }
        return np.array([d[s] for s in FULL_STATES])


def current_state(fdm: jsbsim.FGFDMExec) -> tuple[dict, dict]:
    """The FDM's state over :data:`FULL_STATES` and inputs [SI, rad]."""
    x = {"V": fdm["velocities/vt-fps"] * units.M_PER_FT, "alpha": fdm["aero/alpha-rad"],
         "beta": fdm["aero/beta-rad"], "theta": fdm["attitude/theta-rad"],
         "phi": fdm["attitude/phi-rad"], "psi": fdm["attitude/psi-rad"],
         "p": fdm["velocities/p-rad_sec"], "q": fdm["velocities/q-rad_sec"],
         "r": fdm["velocities/r-rad_sec"], "h": fdm["position/h-sl-ft"] * units.M_PER_FT}
    return x, {}


def central_difference_raw(model: LoadedModel, steps: dict | None = None):
    """Central-difference A, B over :data:`FULL_STATES`, :data:`FULL_INPUTS` at the current state.

    The FDM's IC and commands are restored to the starting state afterwards.
    """
    fdm, ac = model.fdm, model.aircraft
    steps = {**DEFAULT_STEPS, **(steps or {})}
    x0, _ = current_state(fdm)
    u0 = {n: fdm[_CMD_PROPERTY[n]] * _input_factor(ac, n) for n in FULL_INPUTS}
    ev = _Evaluator(fdm, ac, x0, u0)
    n, m = len(FULL_STATES), len(FULL_INPUTS)
    A = np.zeros((n, n))
    B = np.zeros((n, m))
    try:
        f0 = ev.derivatives(x0, u0)
        for j, s in enumerate(FULL_STATES):
            h = steps[s]
            fp = ev.derivatives({**x0, s: x0[s] + h}, u0)
            fm = ev.derivatives({**x0, s: x0[s] - h}, u0)
            A[:, j] = (fp - fm) / (2.0 * h)
        for j, name in enumerate(FULL_INPUTS):
            h = steps[name]
            fp = ev.derivatives(x0, {**u0, name: u0[name] + h})
            fm = ev.derivatives(x0, {**u0, name: u0[name] - h})
            B[:, j] = (fp - fm) / (2.0 * h)
    finally:
        ev.derivatives(x0, u0)          # leave the FDM at the trim
    return A, B, f0, ev.passes_used


def central_difference(model: LoadedModel, trim: TrimResult, steps: dict | None = None) -> Linearization:
    """Our own central-difference linearization of JSBSim at ``trim`` (see module docstring)."""
    A, B, f0, passes = central_difference_raw(model, steps)
    notes = (f"state derivative at the trim point: {dict(zip(FULL_STATES, f0.round(12)))}",
             f"alpha-dot loop converged in <= {passes} passes per evaluation")
    return Linearization(trim=trim, method="central_difference", notes=notes,
                         **_reduce(A, B, FULL_STATES, FULL_INPUTS))


def linearize(aircraft: AircraftData, condition: FlightCondition, root_dir=None,
              method: str = "central_difference", write: bool = True) -> Linearization:
    """Trim in JSBSim at ``condition`` and linearize there.

    Parameters
    ----------
    aircraft : AircraftData
        The data file the JSBSim aircraft is generated from (or, ``write=False``, whose
        name the model already in ``root_dir`` carries).
    condition : FlightCondition
        Geometric altitude [m] and true airspeed [m/s]; ISA density.
    root_dir : path, optional
        JSBSim root directory (a temporary one if None).
    method : {"central_difference", "fglinearization", "fglinearization_raw"}
        Our central differences (alpha-dot loop converged), FGLinearization
        with the alpha-dot loop restored, or FGLinearization as JSBSim gives it.
    write : bool
        Write the aircraft XML generated from the data file into ``root_dir``
        first (default). False loads the aircraft already there
        (``aircraft/<name>/<name>.xml``), e.g. a JSBSim model of one's own.

    Returns
    -------
    Linearization
        JSBSim's trim, the method, and its longitudinal and lateral state-space models
        (the analytic model's states, inputs and units).

    Raises
    ------
    TrimError
        FGTrim does not converge at ``condition``.
    ValueError
        An unknown ``method``.
    """
    if method not in ("central_difference", "fglinearization", "fglinearization_raw"):
        raise ValueError(f"unknown method {method!r}; use central_difference, fglinearization "
                         f"or fglinearization_raw")
    with load_model(aircraft, root_dir, write=write) as model:   # removes its temporary directory if it made one
        trim = trim_fdm(model, condition)
        if method == "central_difference":
            return central_difference(model, trim)
        return fglinearization(model, trim, correct_alphadot=(method == "fglinearization"))
