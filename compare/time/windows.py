"""Comparison windows of the time-domain runs, from the physics.

* Longitudinal: ``phugoid_periods`` damped phugoid periods of the linear model.
* Lateral: at most ``dutch_roll_periods`` Dutch-roll periods, and ended when the
  linear |phi| or |beta| first exceeds a_max = sqrt(2 f tol), f the
  ``small_angle_fraction``, tol the NRMSE tolerance of the run's amplitude
  class: the largest dropped term, 1 - cos a ~ a^2/2, then stays below f tol.
  The near-neutral spiral makes the lateral steady state (gains 1e3-1e5)
  unreachable, so the window ends while the motion is still small.

The numbers are ``[window]`` of ``compare/data/tolerances.toml``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from rq4verify.linear.errors import InputError
from rq4verify.linear.model import LinearModel

from rq4verify.linear.signals import SUBSYSTEM_OF_SURFACE

from ..verdicts.tolerances import Tolerances
from .simulation import linear_response

__all__ = ["Window", "longitudinal_window", "lateral_window", "lateral_duration_s", "input_window"]


@dataclass(frozen=True)
class Window:
    """A comparison window [s] and why it ends there."""

    start_s: float
    end_s: float
    limited_by: str
    detail: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def longitudinal_window(model: LinearModel, tol: Tolerances) -> Window:
    """``phugoid_periods`` damped phugoid periods of ``model``."""
    ph = model.modes.phugoid
    n = tol.get("window", "phugoid_periods")
    if ph is None or ph.period_s is None:
        raise InputError("the longitudinal model has no oscillatory phugoid to size the window")
    return Window(0.0, n * ph.period_s, "phugoid_periods",
                  f"{n:g} phugoid periods of {ph.period_s:.1f} s (omega {ph.wn_rad_s:.4f} rad/s)")


def lateral_window(model: LinearModel, linear: pd.DataFrame, nrmse_tolerance: float,
                   tol: Tolerances) -> Window:
    """Dutch-roll periods, cut where the linear |phi| or |beta| exceeds a_max (module doc)."""
    dr = model.modes.dutch_roll
    n = tol.get("window", "dutch_roll_periods")
    if dr is None or dr.period_s is None:
        raise InputError("the lateral model has no Dutch roll to size the window")
    end, by = n * dr.period_s, "dutch_roll_periods"
    detail = f"{n:g} Dutch-roll periods of {dr.period_s:.2f} s"
    a_max = tol.small_angle_bound_rad(nrmse_tolerance)
    t = linear["t_s"].to_numpy()
    for col in ("phi_deg", "beta_deg"):
        over = np.nonzero(np.abs(np.radians(linear[col].to_numpy())) > a_max)[0]
        if over.size and t[over[0]] < end:
            end, by = float(t[over[0]]), f"small_angle_{col.split('_')[0]}"
            detail = (f"linear |{col.split('_')[0]}| reaches {math.degrees(a_max):.2f} deg = "
                      f"sqrt(2 x {tol.get('window', 'small_angle_fraction'):g} x "
                      f"{nrmse_tolerance:g}) rad (1 - cos a = a^2/2 stays below that fraction "
                      f"of the tolerance)")
    return Window(0.0, end, by, detail)


def lateral_duration_s(model: LinearModel, tol: Tolerances) -> float:
    """Longest lateral window: ``dutch_roll_periods`` periods [s]."""
    return tol.get("window", "dutch_roll_periods") * model.modes.dutch_roll.period_s


def input_window(model: LinearModel, inp, nrmse_tolerance: float, tol: Tolerances, dt_s: float,
                 output_rate_hz: float, hold: str = "foh") -> Window:
    """The window of one input: :func:`longitudinal_window` for the elevator, else the
    :func:`lateral_window` of its linear response sampled at ``output_rate_hz`` [Hz]
    (JSBSim step ``dt_s`` [s], input samples joined by ``hold``, the simulator's
    :attr:`~rq4verify.nonlinear.integration.IntegratorSet.input_hold`) with the NRMSE
    tolerance ``nrmse_tolerance`` [-]."""
    if SUBSYSTEM_OF_SURFACE[inp.surface] == "longitudinal":
        return longitudinal_window(model, tol)
    t = np.arange(0.0, lateral_duration_s(model, tol) + 1e-9, 1.0 / output_rate_hz)
    return lateral_window(model, linear_response(model, [inp], t, dt_s, hold=hold), nrmse_tolerance, tol)
