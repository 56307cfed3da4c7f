"""Comparison windows of the time-domain runs, from the physics.

* Longitudinal: ``phugoid_periods`` damped phugoid periods of the linear model.
* Lateral: at most ``dutch_roll_periods`` Dutch-roll periods, and ended when the
  linear |phi| or |beta| first exceeds the response-size class's angle bound a_max
  (:class:`SizeClass`; ``[window] small_angle_fraction`` of ``tolerances.toml`` sets it
  to sqrt(2 f tol), tol the class's NRMSE tolerance: the largest dropped term,
  1 - cos a ~ a^2/2, then stays below f tol). The near-neutral spiral makes the lateral
  steady state (gains 1e3-1e5) unreachable, so the window ends while the motion is still
  small.

The numbers come in as :class:`WindowRules` and :class:`SizeClass` (the verdicts room builds
them from ``[window]`` and ``[nrmse]``, :func:`rq4verify.compare.verdicts.time.window_rules`):
this module measures, it holds no tolerance.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from rq4verify.errors import InputError
from rq4verify.linear.model import LinearModel
from rq4verify.linear.signals import SUBSYSTEM_OF_SURFACE

from .simulation import linear_response

__all__ = ["Window", "WindowRules", "SizeClass", "longitudinal_window", "lateral_window",
           "lateral_duration_s", "input_window"]


@dataclass(frozen=True)
class Window:
    """A comparison window [s] and why it ends there."""

    start_s: float
    end_s: float
    limited_by: str
    detail: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class WindowRules:
    """How long the windows are: ``phugoid_periods``, ``dutch_roll_periods`` [-] (damped periods)."""

    phugoid_periods: float
    dutch_roll_periods: float


@dataclass(frozen=True)
class SizeClass:
    """A response-size class: a linear response belongs to it when its peak |dV/V| stays within
    ``speed_rel`` [-] and its peak |alpha|, |beta| within ``angle_rad`` [rad] over its window
    (the lateral window also ends where |phi| or |beta| first exceeds ``angle_rad``).

    ``name`` None: the class of a response above every class (only its angle bound is used,
    to end the lateral window). ``angle_reason``: how ``angle_rad`` follows from the class's
    tolerance (the window's detail).
    """

    name: str | None
    speed_rel: float
    angle_rad: float
    angle_reason: str = ""


def longitudinal_window(model: LinearModel, rules: WindowRules) -> Window:
    """``rules.phugoid_periods`` damped phugoid periods of ``model``."""
    ph = model.modes.phugoid
    n = rules.phugoid_periods
    if ph is None or ph.period_s is None:
        raise InputError("the longitudinal model has no oscillatory phugoid to size the window")
    return Window(0.0, n * ph.period_s, "phugoid_periods",
                  f"{n:g} phugoid periods of {ph.period_s:.1f} s (omega {ph.wn_rad_s:.4f} rad/s)")


def lateral_window(model: LinearModel, linear: pd.DataFrame, size: SizeClass, rules: WindowRules) -> Window:
    """Dutch-roll periods, cut where the linear |phi| or |beta| exceeds ``size.angle_rad`` (module doc)."""
    end, by = lateral_duration_s(model, rules), "dutch_roll_periods"
    detail = f"{rules.dutch_roll_periods:g} Dutch-roll periods of {model.modes.dutch_roll.period_s:.2f} s"
    a_max = size.angle_rad
    t = linear["t_s"].to_numpy()
    for col in ("phi_deg", "beta_deg"):
        over = np.nonzero(np.abs(np.radians(linear[col].to_numpy())) > a_max)[0]
        if over.size and t[over[0]] < end:
            end, by = float(t[over[0]]), f"small_angle_{col.split('_')[0]}"
            detail = f"linear |{col.split('_')[0]}| reaches {math.degrees(a_max):.2f} deg = {size.angle_reason}"
    return Window(0.0, end, by, detail)


def lateral_duration_s(model: LinearModel, rules: WindowRules) -> float:
    """Longest lateral window: ``rules.dutch_roll_periods`` periods [s]; InputError when the lateral
    model has no oscillatory Dutch roll (its two roots real: nothing sizes the window)."""
    dr = model.modes.dutch_roll
    if dr is None or dr.period_s is None:
        raise InputError("the lateral model has no Dutch roll to size the window (its two roots are "
                         "real at this trim)")
    return rules.dutch_roll_periods * dr.period_s


def input_window(model: LinearModel, inp, size: SizeClass, rules: WindowRules, dt_s: float,
                 output_rate_hz: float, hold: str = "foh") -> Window:
    """The window of one input: :func:`longitudinal_window` for the elevator, else the
    :func:`lateral_window` of its linear response sampled at ``output_rate_hz`` [Hz]
    (JSBSim step ``dt_s`` [s], input samples joined by ``hold``, the simulator's
    :attr:`~rq4verify.nonlinear.integration.IntegratorSet.input_hold`) with the angle bound
    of ``size``."""
    if SUBSYSTEM_OF_SURFACE[inp.surface] == "longitudinal":
        return longitudinal_window(model, rules)
    t = np.arange(0.0, lateral_duration_s(model, rules) + 1e-9, 1.0 / output_rate_hz)
    return lateral_window(model, linear_response(model, [inp], t, dt_s, hold=hold), size, rules)
