"""Static gains of the linear models against long nonlinear runs (or why none can be reached)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rq4verify.linear import units
from rq4verify.linear.model import LinearModel
from rq4verify.linear.signals import STATE_COLUMNS, InputSignal, divisor_output_rate_hz

from ..verdicts.tolerances import Tolerances
from .metrics import settle_time_s
from .simulation import linear_response, steady_value

__all__ = ["GainCheck", "longitudinal_gains", "lateral_gains_unreachable"]


@dataclass(frozen=True)
class GainCheck:
    """Static gain of ``output/elevator`` against a long nonlinear run, or why it cannot be checked.

    Attributes
    ----------
    channel : str
    gain_4state, gain_altitude_coupled : float or None
        Linear static gains [column unit per deg of input].
    nonlinear_end : float or None
        Nonlinear end value per deg after ``duration_s`` [column unit / deg].
    nonlinear_at_4state_settling : float or None
        Nonlinear value per deg at the 4-state model's settling time.
    error_rel_altitude_coupled : float or None
        (nonlinear_end - gain_altitude_coupled) / |gain_altitude_coupled|.
    reachable : bool
    reason : str
    """

    channel: str
    input: str
    gain_4state: float | None
    gain_altitude_coupled: float | None
    nonlinear_end: float | None
    nonlinear_at_4state_settling: float | None
    error_rel_altitude_coupled: float | None
    duration_s: float | None
    reachable: bool
    reason: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _gain(sys, state, input_name):
    s = steady_value(sys, state, input_name, 1.0)
    return None if s is None else s * STATE_COLUMNS[state][1] * units.RAD_PER_DEG


def longitudinal_gains(sim, model4: LinearModel, model_h: LinearModel, tol: Tolerances,
                       amplitude_deg: float = 0.1) -> tuple[GainCheck, ...]:
    """u, alpha, theta per elevator: linear static gains vs a run of 6 height-mode time constants.

    The 4-state gains are the constant-density steady state: the aircraft
    then descends steadily (gamma = theta - alpha != 0), which in the real
    atmosphere carries it into denser air, so the nonlinear run drifts on
    along the height mode (tau 640-760 s) to the altitude-coupled steady
    state: level flight lower down, at a lower TAS (u changes sign). Only that
    one is reachable; the nonlinear value at the 4-state settling time is
    reported next to the 4-state gain to show the drift.
    """
    n_tau = tol.get("gains", "height_time_constants")
    tau_h = model_h.modes.height.tau_s
    duration = n_tau * tau_h
    inp = InputSignal.from_degrees("elevator", "step", amplitude_deg)
    run = sim.run([inp], duration, output_rate_hz=divisor_output_rate_hz(sim.dt_s, 1.0))
    h = run.history
    t = h["t_s"].to_numpy()
    tail = t >= duration - model_h.modes.phugoid.period_s
    out = []
    for state in ("V", "alpha", "theta"):
        col = STATE_COLUMNS[state][0]
        g4 = _gain(model4.longitudinal, state, "elevator")
        gh = _gain(model_h.longitudinal, state, "elevator")
        y = h[col].to_numpy() / amplitude_deg
        end = float(np.mean(y[tail]))
        lin4 = linear_response(model4, [inp], t, sim.dt_s,
                               hold=sim.integrators.input_hold)[col].to_numpy() / amplitude_deg
        t_set = settle_time_s(t, lin4, g4, t[-1]) if g4 else None
        at4 = float(np.interp(t_set, t, y)) if t_set is not None else None
        out.append(GainCheck(
            channel=col, input="elevator", gain_4state=g4, gain_altitude_coupled=gh,
            nonlinear_end=end, nonlinear_at_4state_settling=at4,
            error_rel_altitude_coupled=(end - gh) / abs(gh) if gh else None,
            duration_s=duration, reachable=True,
            reason=(f"{n_tau:g} height-mode time constants ({tau_h:.0f} s) at {amplitude_deg:g} deg: "
                    f"residual e^-{n_tau:g}; the 4-state gain is not a steady state of the "
                    f"nonlinear run (density gradient), value at its settling time "
                    f"{'-' if t_set is None else f'{t_set:.0f} s'} shown")))
    return tuple(out)


def lateral_gains_unreachable(model: LinearModel) -> tuple[GainCheck, ...]:
    """Lateral static gains: why no nonlinear run can reach them."""
    sp = model.modes.spiral
    out = []
    for inp in ("aileron", "rudder"):
        for state in ("beta", "p", "r", "phi"):
            g = _gain(model.lateral, state, inp)
            if sp.tau_s < 0:
                why = (f"spiral unstable (tau {sp.tau_s:.0f} s): no static gain exists; the "
                       f"response diverges")
            else:
                why = (f"spiral tau {sp.tau_s:.3g} s: the steady state needs ~{4 * sp.tau_s:.2g} s "
                       f"and is {'-' if g is None else f'{g:.3g}'} per deg, far outside small "
                       f"perturbations (bank and sideslip of 10^2-10^5 deg)")
            out.append(GainCheck(channel=STATE_COLUMNS[state][0], input=inp, gain_4state=g,
                                 gain_altitude_coupled=g, nonlinear_end=None,
                                 nonlinear_at_4state_settling=None, error_rel_altitude_coupled=None,
                                 duration_s=None, reachable=False, reason=why))
    return tuple(out)
