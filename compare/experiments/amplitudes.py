"""Input amplitudes: one policy for every run, open and closed loop.

An amplitude is the largest that keeps the linear model's predicted response small enough
for the comparison's class: the policy (:func:`limited_amplitude_deg`) takes a cap and the
limits the response sets, each with its reason, and returns the smallest of them (a limit
rounded to a printable value, never below :data:`MIN_AMPLITUDE_DEG`, never above the cap).
Its two uses:

* :func:`input_amplitudes` -- the open-loop steps, ramps and doublets of the main job: per
  surface, capped at :data:`MAX_DESIGN_AMPLITUDE_DEG`, limited by the small class's speed and
  angle bounds (``[nrmse]``, ``[window] small_angle_fraction``), rounded down to 1-2-5;
* :func:`closed_loop_amplitude_deg` -- the closed-loop steps and doublets of the SAS job:
  capped at the requested amplitude, limited by the closed loop's speed excursion
  (``[sas] nrmse_per_speed_excursion``, ``speed_excursion_share``), two significant digits.

:func:`check_amplitude_deg` is the range any entry point accepts: at least
:data:`MIN_AMPLITUDE_DEG`, at most the top of the measured linearity envelope
(``[envelope] amplitudes_deg`` of ``tolerances.toml``).
"""

from __future__ import annotations

import math

import numpy as np

from rq4verify.errors import InputError
from rq4verify.linear.signals import SURFACES, InputSignal

from ..constants import DEFAULT_AMPLITUDE_DEG, MIN_AMPLITUDE_DEG, REPORT_RAMP_TIME_S
from ..time.metrics import response_size
from ..time.simulation import linear_response
from ..time.windows import lateral_duration_s, lateral_window, longitudinal_window
from ..verdicts.time import size_classes, window_rules
from ..verdicts.tolerances import Tolerances
from .rules import BASE_RATE_HZ, Derived

__all__ = ["MIN_AMPLITUDE_DEG", "DEFAULT_AMPLITUDE_DEG", "MAX_DESIGN_AMPLITUDE_DEG", "FORCED_AMPLITUDE_REASON",
           "amplitude_ok", "amplitude_rule", "check_amplitude_deg", "limited_amplitude_deg", "round_down_125",
           "input_amplitudes", "closed_loop_amplitude_deg"]

#: Largest designed input [deg]: the amplitude at which the small class of ``tolerances.toml``
#: was measured ([nrmse.small], the RQ-4A at both conditions); the response bounds only lower it
#: (a larger input would leave FGTrim's residual drift smaller but nothing above it is measured
#: at the small class's numbers). ``--amplitude-deg`` can still ask for any amplitude.
MAX_DESIGN_AMPLITUDE_DEG = DEFAULT_AMPLITUDE_DEG
#: Designed amplitudes are rounded down to 1, 2, 5 x 10^k deg: a printed amplitude is exact, and
#: a small change of the model does not move it.
_GRID = (1.0, 2.0, 5.0)
#: The reason of an amplitude the user forced (``--amplitude-deg``), on every surface.
FORCED_AMPLITUDE_REASON = "forced by --amplitude-deg"


def amplitude_ok(amplitude_deg: float, tol: Tolerances) -> bool:
    """Whether |amplitude| [deg] is within :data:`MIN_AMPLITUDE_DEG` .. the envelope's top."""
    return (math.isfinite(amplitude_deg)
            and MIN_AMPLITUDE_DEG <= abs(amplitude_deg) <= tol.envelope.max_amplitude_deg)


def amplitude_rule(tol: Tolerances) -> str:
    """The amplitude rule in words, for error messages."""
    return (f"must be at least {MIN_AMPLITUDE_DEG:g} deg (below, FGTrim's residual drift "
            f"dominates) and at most {tol.envelope.max_amplitude_deg:g} deg in magnitude (the top of the "
            f"measured linearity envelope, [envelope] amplitudes_deg)")


def check_amplitude_deg(amplitude_deg: float, tol: Tolerances) -> float:
    """``amplitude_deg`` if :func:`amplitude_ok`, else InputError naming --amplitude-deg."""
    if not amplitude_ok(amplitude_deg, tol):
        raise InputError(f"--amplitude-deg {amplitude_deg} {amplitude_rule(tol)}")
    return amplitude_deg


def round_down_125(x: float) -> float:
    """The largest 1, 2, 5 x 10^k <= x (x > 0)."""
    k = math.floor(math.log10(x))
    for m in reversed(_GRID):
        v = m * 10.0 ** k
        if v <= x * (1 + 1e-12):
            return float(f"{v:.12g}")
    return float(f"{10.0 ** (k - 1) * 5:.12g}")


def _two_digits(x: float) -> float:
    return float(f"{x:.2g}")


def limited_amplitude_deg(cap: tuple[float, str], limits: dict, rounding=round_down_125) -> tuple[float, str, str]:
    """The policy: (amplitude [deg], what binds, why).

    ``cap``: (largest amplitude [deg], its reason), taken as it is when nothing lower binds;
    ``limits``: ``{name: (amplitude [deg], reason)}`` the response allows, of which the
    smallest binds, ``rounding`` it to a printable value (never below
    :data:`MIN_AMPLITUDE_DEG`, never above the cap).
    """
    by, (amp, why) = min({"cap": cap, **limits}.items(), key=lambda kv: kv[1][0])
    if by == "cap":
        return cap[0], by, why
    return min(cap[0], max(MIN_AMPLITUDE_DEG, rounding(amp))), by, why


def input_amplitudes(linear_model, tol: Tolerances, forced_deg: float | None = None) -> dict:
    """``{surface: Derived}``: the input amplitude [deg] of each surface's steps, ramps and doublets.

    The largest 1-2-5 amplitude <= :data:`MAX_DESIGN_AMPLITUDE_DEG` whose linear step and ramp
    responses (the model linear in the input: sizes scale with it) stay inside the small class of
    ``[nrmse]`` over their windows: peak |dV/V| <= speed_rel and peak |alpha|, |beta| <= a_max
    (:meth:`rq4verify.compare.verdicts.tolerances.Tolerances.response_class`); the attitude angles are
    bounded by the windows. ``forced_deg``: the user's ``--amplitude-deg`` on every surface.
    """
    if forced_deg is not None:
        return {s: Derived(float(forced_deg), "deg", FORCED_AMPLITUDE_REASON) for s in SURFACES}
    small = size_classes(tol)[0]
    rules = window_rules(tol)
    out = {}
    for surf in SURFACES:
        try:
            out[surf] = _surface_amplitude(linear_model, surf, small, rules)
        except InputError as exc:     # nothing sizes the window: left undesigned, with the reason
            out[surf] = Derived(None, "deg", str(exc))
    return out


def _surface_amplitude(linear_model, surf: str, small, rules) -> Derived:
    """:func:`input_amplitudes` of one surface."""
    name, v_max, a_max = small.name, small.speed_rel, small.angle_rad
    dt = 1.0 / BASE_RATE_HZ
    sizes = []
    for kind in ("step", "ramp"):
        inp = InputSignal.from_degrees(surf, kind, 1.0, ramp_time_s=REPORT_RAMP_TIME_S)
        if surf == "elevator":
            window = longitudinal_window(linear_model, rules)
            t = np.arange(0.0, window.end_s + 1e-9, 0.1)
            lin = linear_response(linear_model, [inp], t, dt)
        else:
            t = np.arange(0.0, lateral_duration_s(linear_model, rules) + 1e-9, 0.05)
            lin = linear_response(linear_model, [inp], t, dt)
            # the window of the amplitude at the cap (beta and phi bound it themselves)
            at_cap = lin.copy()
            cols = [c for c in at_cap.columns if c != "t_s"]
            at_cap[cols] = at_cap[cols] * MAX_DESIGN_AMPLITUDE_DEG
            window = lateral_window(linear_model, at_cap, small, rules)
        sizes.append(response_size(linear_model, lin, window))
    v1 = max(s["speed_rel"] for s in sizes)
    a1 = max(s["angle_rad"] for s in sizes)
    cap = (MAX_DESIGN_AMPLITUDE_DEG, f"the small class's measured amplitude {MAX_DESIGN_AMPLITUDE_DEG:g} deg")
    limits = {}
    if v1 > 0:
        limits["speed"] = (v_max / v1, f"peak abs(dV/V) {100 * v1:.3g} %/deg of the linear "
                                       f"step/ramp <= {100 * v_max:g} % ([nrmse.{name}] speed_rel)")
    if a1 > 0:
        limits["angle"] = (a_max / a1, f"peak abs(alpha), abs(beta) {math.degrees(a1):.3g} deg/deg "
                                       f"<= {math.degrees(a_max):.3g} deg (a_max of [nrmse.{name}])")
    chosen, _, why = limited_amplitude_deg(cap, limits, round_down_125)
    resp = (f"; response at {chosen:g} deg: abs(dV/V) {100 * v1 * chosen:.3g} %, abs(alpha/beta) "
            f"{math.degrees(a1) * chosen:.3g} deg")
    return Derived(chosen, "deg", f"largest 1-2-5 amplitude within: {why}{resp}")


def closed_loop_amplitude_deg(model, inp_unit: InputSignal, duration_s: float, dt_s: float,
                              requested_deg: float, u_tolerance: float | None,
                              tol: Tolerances) -> tuple[float, str]:
    """Amplitude [deg] of a closed-loop run: ``requested_deg`` unless the linear closed loop's
    speed excursion at it makes the nonlinear terms a visible part of the NRMSE.

    Delta u/V (the peak |u| of the linear closed-loop response to ``inp_unit``, the input at
    1 deg, over the run, over the trim speed) times ``[sas] nrmse_per_speed_excursion`` must stay
    within ``[sas] speed_excursion_share`` of ``u_tolerance`` (the u channel's NRMSE tolerance
    [-]); else the amplitude is the largest that keeps it there (two significant digits),
    not below :data:`MIN_AMPLITUDE_DEG` (:func:`limited_amplitude_deg`). The open-loop runs
    fail on the same aircraft for the same reason (README, Published aircraft: the elevator
    NRMSE failures scale with the input).
    """
    if u_tolerance is None:
        return requested_deg, f"{requested_deg:g} deg (no u tolerance at this amplitude)"
    st = tol.sas
    t = np.arange(0.0, duration_s + 1e-9, max(dt_s, 0.05))
    lin = linear_response(model, [inp_unit], t, dt_s)
    v_mps = model.condition.speed_mps
    per_deg = float(np.max(np.abs(lin["u_mps"].to_numpy()))) / v_mps if "u_mps" in lin else 0.0
    bound = st.speed_excursion_share * u_tolerance / st.nrmse_per_speed_excursion
    what = f"Delta u/V {100 * per_deg:.3g} % per deg (bound {100 * bound:.3g} %)"
    limits = {} if per_deg <= 0.0 else {"speed": (bound / per_deg, what)}
    amp, by, _ = limited_amplitude_deg((requested_deg, what), limits, _two_digits)
    if by == "cap":
        return requested_deg, f"{requested_deg:g} deg: {what}"
    return amp, (f"{amp:g} deg instead of {requested_deg:g}: the linear closed loop's {what}; "
                 f"{st.nrmse_per_speed_excursion:g} x Delta u/V within {st.speed_excursion_share:.3g} of the "
                 f"{100 * u_tolerance:g} % u tolerance")
