"""Linearity envelope: NRMSE against input amplitude, and where each channel leaves its class."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass


from rq4verify.linear.errors import InputError
from rq4verify.linear.model import LinearModel
from rq4verify.linear.signals import SUBSYSTEM_OF_SURFACE, InputSignal

from ..constants import REPORT_RAMP_TIME_S
from ..verdicts.tolerances import Tolerances
from .metrics import compare_run
from .windows import input_window

__all__ = ["EnvelopePoint", "EnvelopeLimit", "linearity_envelope"]


@dataclass(frozen=True)
class EnvelopePoint:
    """NRMSE of one channel at one amplitude (fixed windows)."""

    surface: str
    channel: str
    amplitude_deg: float
    nrmse: float
    window_end_s: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class EnvelopeLimit:
    """Amplitude [deg] at which a channel's NRMSE crosses ``tolerance`` (log-log interpolation)."""

    surface: str
    channel: str
    tolerance: float
    amplitude_limit_deg: float | None
    note: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def linearity_envelope(sim, model: LinearModel, tol: Tolerances, kind: str = "step",
                       surfaces=("elevator", "aileron", "rudder"), amplitudes_deg=None):
    """NRMSE vs input amplitude, windows fixed at those of the 1 deg input.

    Returns
    -------
    (tuple of EnvelopePoint, tuple of EnvelopeLimit)
    """
    amps = tuple(amplitudes_deg or tol.get("envelope", "amplitudes_deg"))
    limit_tol = tol.get("envelope", "nrmse")
    points, limits = [], []
    for surf in surfaces:
        ref = InputSignal.from_degrees(surf, kind, 1.0, ramp_time_s=REPORT_RAMP_TIME_S)
        sub = SUBSYSTEM_OF_SURFACE[surf]
        window = input_window(model, ref, limit_tol, tol, sim.dt_s, 40.0, hold=sim.integrators.input_hold)
        per_channel = {}
        for a in amps:
            inp = InputSignal.from_degrees(surf, kind, a, ramp_time_s=REPORT_RAMP_TIME_S)
            try:
                run = sim.run([inp], window.end_s, 40.0)
            except InputError:
                continue
            cmp_ = compare_run(run.history, sim.dt_s, [inp], model, "envelope", tol,
                               windows={sub: window}, input_hold=run.integrators.input_hold)
            for c in cmp_.channels:
                points.append(EnvelopePoint(surf, c.channel, a, c.nrmse, window.end_s))
                per_channel.setdefault(c.channel, []).append((a, c.nrmse))
        for ch, vals in per_channel.items():
            lim, note = None, f"NRMSE stays below {limit_tol:g} up to {vals[-1][0]:g} deg"
            for (a0, e0), (a1, e1) in zip(vals, vals[1:]):
                if e0 <= limit_tol < e1:
                    lim = math.exp(math.log(a0) + (math.log(limit_tol) - math.log(e0))
                                   * (math.log(a1) - math.log(a0)) / (math.log(e1) - math.log(e0)))
                    note = f"crosses {limit_tol:g} between {a0:g} and {a1:g} deg"
                    break
            if vals[0][1] > limit_tol:
                lim, note = vals[0][0], f"already above {limit_tol:g} at {vals[0][0]:g} deg"
            limits.append(EnvelopeLimit(surf, ch, limit_tol, lim, note))
    return tuple(points), tuple(limits)
