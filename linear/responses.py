"""Unit-step and saturated-ramp responses of transfer functions, with the report's metrics.

Time grid (how it is chosen): the responses of these models span seven
decades of time (short period 0.1 s, spiral 2e4 s), so a single uniform grid
is either too coarse for the early peaks or too long to compute. The grid is
a chain of uniform segments, each ``SEGMENT_STEPS`` long with a step ten times
the previous one; the first step is 1/(40 w_max) (at most 0.01 s) so the
fastest mode gets 40 samples per radian, and the ramp's end (10 s) is a grid
point. python-control's ``forced_response`` propagates each segment exactly
(matrix exponential, input linear between samples), so every sample is exact
whatever the step; only the location of an extremum between samples is
uncertain, and each extremum is refined by re-simulating the two intervals
around it on a 400x finer grid, twice (time error < 1e-5 of the local step).
Settling times are interpolated between samples of their segment.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np
import pandas as pd

SEGMENT_STEPS = 4000
#: Default settling band: 2 % of the steady value (or of the largest excursion
#: when the steady value is zero).
SETTLING_BAND = 0.02


@dataclass(frozen=True)
class ResponseMetrics:
    """Characteristic values of a step or saturated-ramp response (output units).

    Attributes
    ----------
    kind : str
        ``step`` or ``ramp``.
    steady : float or None
        Final value (DC gain times final input); None if the system is unstable
        or has a pole at the origin.
    peak, t_peak_s : float, float or None
        Largest excursion in the direction of the steady value (of |y| when
        the steady value is zero or None) and its time [s]; for a response
        that approaches its steady value without overshoot, the steady value
        and None.
    overshoot_pct : float or None
        The report's eq. 4.2, (y_p - y_st) / y_st * 100; None when y_st = 0.
    opposite_extreme, t_opposite_extreme_s : float or None
        Largest excursion opposite to the steady value (non-minimum-phase
        undershoot) and its time [s]; None if there is none.
    initial_extreme, t_initial_extreme_s : float or None
        First local extremum after t = 0 and its time [s].
    settling_time_s : float or None
        Last time |y - y_st| exceeds ``settling_band`` |y_st| (or the band of the
        largest excursion when y_st = 0) [s].
    settling_band : float
    t_final_s : float
        Length of the simulated record [s].
    """

    kind: str
    steady: float | None
    peak: float
    t_peak_s: float | None
    overshoot_pct: float | None
    opposite_extreme: float | None
    t_opposite_extreme_s: float | None
    initial_extreme: float | None
    t_initial_extreme_s: float | None
    settling_time_s: float | None
    settling_band: float
    t_final_s: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _input(kind: str, t: np.ndarray, ramp_time_s: float) -> np.ndarray:
    if kind == "step":
        return np.ones_like(t)
    if kind == "ramp":
        return np.clip(t / ramp_time_s, 0.0, 1.0)
    raise ValueError("kind must be 'step' or 'ramp'")


def _time_scales(sys) -> tuple[float, float]:
    """(fastest |pole|, slowest non-zero decay rate) [1/s]."""
    poles = np.asarray(sys.poles())
    nonzero = poles[np.abs(poles) > 1e-12]
    fastest = float(np.max(np.abs(nonzero))) if nonzero.size else 1.0
    rates = np.abs(nonzero.real)
    rates = rates[rates > 0]
    slowest = float(np.min(rates)) if rates.size else fastest
    return fastest, slowest


def default_final_time_s(sys) -> float:
    """Ten times the slowest time constant (at least 60 s) [s]."""
    _, slowest = _time_scales(sys)
    return max(60.0, 10.0 / slowest)


def _grid(sys, t_final_s: float, ramp_time_s: float) -> list[np.ndarray]:
    fastest, _ = _time_scales(sys)
    dt = min(0.01, 1.0 / (40.0 * fastest))
    dt = ramp_time_s / math.ceil(ramp_time_s / dt)   # the ramp end on the grid
    segments, t0 = [], 0.0
    while t0 < t_final_s:
        t1 = min(t0 + SEGMENT_STEPS * dt, t_final_s)
        if t0 < ramp_time_s < t1 and abs((ramp_time_s - t0) / dt - round((ramp_time_s - t0) / dt)) > 1e-9:
            t1 = ramp_time_s          # end the segment at the ramp's corner
        n = max(2, int(round((t1 - t0) / dt)) + 1)
        segments.append(np.linspace(t0, t1, n))
        t0, dt = t1, dt * 10.0
    return segments


def _simulate_segments(ss, kind, segments, ramp_time_s):
    """Exact samples on the chained grid: (t, y, x) with x the state at each sample."""
    ts, ys, xs = [], [], []
    x0 = np.zeros(ss.nstates)
    for seg in segments:
        u = _input(kind, seg, ramp_time_s)
        r = ct.forced_response(ss, T=seg, U=u, X0=x0, return_x=True)
        ts.append(seg)
        ys.append(np.asarray(r.outputs).reshape(-1))
        xs.append(np.asarray(r.states).reshape(ss.nstates, -1))
        x0 = xs[-1][:, -1]
    return ts, ys, xs


def _refine(ss, kind, ramp_time_s, t, y, x, i, sense):
    """Refine the extremum of sense*y near sample i of one segment: (t*, y*)."""
    for _ in range(2):
        lo, hi = max(i - 1, 0), min(i + 1, len(t) - 1)
        if hi == lo:
            return t[i], y[i]
        fine = np.linspace(t[lo], t[hi], 401)
        r = ct.forced_response(ss, T=fine, U=_input(kind, fine, ramp_time_s), X0=x[:, lo],
                               return_x=True)
        t, y, x = fine, np.asarray(r.outputs).reshape(-1), np.asarray(r.states).reshape(ss.nstates, -1)
        i = int(np.argmax(sense * y))
    return float(t[i]), float(y[i])


def simulate(sys, kind: str = "step", ramp_time_s: float = 10.0, t_final_s: float | None = None,
             amplitude: float = 1.0) -> pd.DataFrame:
    """Response on the chained grid as a DataFrame with columns ``t_s``, ``input``, ``output``.

    ``sys`` is a SISO TransferFunction or StateSpace; ``amplitude`` scales the
    input (step height, or ramp plateau reached at ``ramp_time_s``).
    """
    ss = ct.ss(sys)
    t_final_s = t_final_s or default_final_time_s(ss)
    ts, ys, _ = _simulate_segments(ss, kind, _grid(ss, t_final_s, ramp_time_s), ramp_time_s)
    t = np.concatenate([seg if k == 0 else seg[1:] for k, seg in enumerate(ts)])
    y = np.concatenate([v if k == 0 else v[1:] for k, v in enumerate(ys)])
    return pd.DataFrame({"t_s": t, "input": amplitude * _input(kind, t, ramp_time_s),
                         "output": amplitude * y})


def response_metrics(sys, kind: str = "step", ramp_time_s: float = 10.0,
                     t_final_s: float | None = None,
                     settling_band: float = SETTLING_BAND) -> ResponseMetrics:
    """The report's characteristic values of a unit step or saturated ramp (0 -> 1 over ``ramp_time_s``).

    Parameters
    ----------
    sys : control.TransferFunction or StateSpace (SISO)
    kind : {"step", "ramp"}
    t_final_s : float, optional
        Record length [s]; default ten slowest time constants.
    """
    ss = ct.ss(sys)
    t_final_s = t_final_s or default_final_time_s(ss)
    segments = _grid(ss, t_final_s, ramp_time_s)
    ts, ys, xs = _simulate_segments(ss, kind, segments, ramp_time_s)
    poles = np.asarray(ss.poles())
    stable = bool(np.all(poles.real < 0.0))
    steady = float(np.real(ct.dcgain(ss))) if stable else None
    t_all = np.concatenate(ts)
    y_all = np.concatenate(ys)
    sense = 1.0 if steady is None or steady == 0.0 else math.copysign(1.0, steady)

    def extreme(sign):
        k = int(np.argmax(sign * y_all))
        seg = np.searchsorted(np.cumsum([len(s) for s in ts]), k, side="right")
        i = k - sum(len(s) for s in ts[:seg])
        return _refine(ss, kind, ramp_time_s, ts[seg], ys[seg], xs[seg], i, sign)

    if steady is None or abs(steady) < 1e-12 * max(np.max(np.abs(y_all)), 1e-300):
        steady_zero = steady is not None
        sense = 1.0 if np.max(y_all) >= -np.min(y_all) else -1.0
        t_pk, y_pk = extreme(sense)
        overshoot = None
        opp = None
        if steady_zero:
            steady = 0.0
    else:
        steady_zero = False
        t_pk, y_pk = extreme(sense)
        if sense * (y_pk - steady) <= 0.0:   # monotone approach: no overshoot peak
            t_pk, y_pk = None, steady
        overshoot = (y_pk - steady) / steady * 100.0
        opp = extreme(-sense) if np.min(sense * y_all) < 0.0 else None
        if opp is not None and sense * opp[1] >= 0.0:
            opp = None
    # first local extremum
    dy = np.diff(y_all)
    turn = np.nonzero(np.sign(dy[1:]) * np.sign(dy[:-1]) < 0)[0]
    init = None
    if turn.size:
        k = int(turn[0] + 1)
        seg = np.searchsorted(np.cumsum([len(s) for s in ts]), k, side="right")
        i = k - sum(len(s) for s in ts[:seg])
        init = _refine(ss, kind, ramp_time_s, ts[seg], ys[seg], xs[seg], i,
                       1.0 if dy[k - 1] > 0 else -1.0)
    settle = None
    if steady is not None:
        band = settling_band * (abs(steady) if not steady_zero else np.max(np.abs(y_all)))
        outside = np.nonzero(np.abs(y_all - steady) > band)[0]
        if outside.size == 0:
            settle = 0.0
        elif outside[-1] < len(y_all) - 1:
            j = outside[-1]
            e0, e1 = abs(y_all[j] - steady) - band, abs(y_all[j + 1] - steady) - band
            settle = float(t_all[j] + (t_all[j + 1] - t_all[j]) * e0 / (e0 - e1))
    return ResponseMetrics(kind=kind, steady=steady, peak=y_pk, t_peak_s=t_pk,
                           overshoot_pct=overshoot,
                           opposite_extreme=None if opp is None else opp[1],
                           t_opposite_extreme_s=None if opp is None else opp[0],
                           initial_extreme=None if init is None else init[1],
                           t_initial_extreme_s=None if init is None else init[0],
                           settling_time_s=settle, settling_band=settling_band, t_final_s=t_final_s)
