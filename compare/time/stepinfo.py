"""Step metrics (MATLAB ``stepinfo``): rise time, settling time, overshoot, peak, of the linear
and the nonlinear response of every step, channel by channel.

The numbers are python-control's :func:`control.step_info` on the recorded samples (not a
re-implementation): rise time 10-90 % of the final value, settling time the first time after
which ``|y/y_final - 1|`` stays below 2 %, overshoot and undershoot in percent of the final
value, peak the largest ``|y|`` and its time. The final value of each response is its last
sample inside the channel's small-perturbation window (:class:`~rq4verify.compare.time.windows.Window`):
the metrics are of the part of the record that the linear model is judged on, measured the
same way on both responses. Measured and reported, not checked: the time-domain verdict is the
NRMSE of :mod:`rq4verify.compare.verdicts.time`.

Names and units: :data:`rq4verify.vocabulary.STEP_INFO_NAMES` (``rise_time_s``,
``settling_time_s``, ``overshoot_pct``, ``undershoot_pct``, ``peak``, ``peak_time_s``,
``steady_state``); ``peak`` and ``steady_state`` are in the unit of the channel (its column
name: ``q_dps`` is deg/s).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from rq4verify.vocabulary import STEP_INFO_NAMES, TIME_COLUMN, unit_of

__all__ = ["StepInfo", "StepMetrics", "step_info_of", "step_metrics", "step_metrics_table"]


@dataclass(frozen=True)
class StepInfo:
    """:func:`control.step_info` of one response (None where it is undefined, e.g. no final value).

    Attributes
    ----------
    rise_time_s, settling_time_s : float or None
        10-90 % rise time and 2 % settling time [s].
    overshoot_pct, undershoot_pct : float or None
        In percent of the final value [%].
    peak : float or None
        Largest |y| (signed as y), in the channel's unit.
    peak_time_s : float or None
        Time of the peak [s].
    steady_state : float or None
        The final value the others refer to, in the channel's unit.
    """

    rise_time_s: float | None
    settling_time_s: float | None
    overshoot_pct: float | None
    undershoot_pct: float | None
    peak: float | None
    peak_time_s: float | None
    steady_state: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class StepMetrics:
    """The step metrics of one channel of one step, linear against nonlinear.

    Attributes
    ----------
    record : str
        The step's history name (``elevator_step``).
    label : str
        The comparison's label (``elevator step 0.1 deg``).
    model : str
        The linear model it is compared with (``altitude-coupled``, ...).
    channel : str
        Column name (unit in the suffix, :func:`rq4verify.vocabulary.unit_of`).
    unit : str
        Unit of ``peak`` and ``steady_state``.
    window_end_s : float
        The samples up to this time were measured [s].
    linear, nonlinear : StepInfo
    """

    record: str
    label: str
    model: str
    channel: str
    unit: str
    window_end_s: float
    linear: StepInfo
    nonlinear: StepInfo

    def to_dict(self) -> dict:
        return {"record": self.record, "label": self.label, "model": self.model, "channel": self.channel,
                "unit": self.unit, "window_end_s": self.window_end_s, "linear": self.linear.to_dict(),
                "nonlinear": self.nonlinear.to_dict()}


def _finite(v) -> float | None:
    v = float(np.real(v))
    return v if math.isfinite(v) else None


def step_info_of(t_s, y) -> StepInfo:
    """:func:`control.step_info` of samples ``y`` at times ``t_s`` [s] (the step at ``t_s[0]``),
    under this package's names."""
    import control as ct   # imported when used: python-control is slow to import

    t = np.asarray(t_s, dtype=float)
    y = np.asarray(y, dtype=float)
    if y[-1] == 0.0 or not np.all(np.isfinite(y)):
        # no final value to refer to (step_info's own rule: every metric undefined)
        return StepInfo(None, None, None, None, _finite(y[np.argmax(np.abs(y))]),
                        _finite(t[np.argmax(np.abs(y))]), None)
    info = ct.step_info(y, T=t - t[0])
    return StepInfo(**{STEP_INFO_NAMES[k]: _finite(info[k]) for k in
                       ("RiseTime", "SettlingTime", "Overshoot", "Undershoot", "Peak", "PeakTime",
                        "SteadyStateValue")})


def step_metrics(comparison, record: str | None = None) -> tuple[StepMetrics, ...]:
    """Step metrics of every channel of a step's :class:`~rq4verify.compare.time.metrics.RunComparison`
    (empty for a ramp), over each channel's window from the step on.

    The linear ``peak`` is signed as its response; ``peak`` is the largest ``|y|``, the same
    quantity as :attr:`~rq4verify.compare.time.metrics.ChannelAgreement.peak_linear` (over the
    window from t = 0 rather than from the window's start).
    """
    if comparison.kind != "step":
        return ()
    record = record or f"{comparison.surface}_{comparison.kind}"
    t_nl = comparison.nonlinear[TIME_COLUMN].to_numpy(dtype=float)
    t_lin = comparison.linear[TIME_COLUMN].to_numpy(dtype=float)
    out = []
    for ch in comparison.channels:
        end = ch.window.end_s + 1e-9
        nl, lin = t_nl <= end, t_lin <= end
        out.append(StepMetrics(
            record=record, label=comparison.label, model=comparison.model_label, channel=ch.channel,
            unit=unit_of(ch.channel), window_end_s=float(ch.window.end_s),
            linear=step_info_of(t_lin[lin], comparison.linear[ch.channel].to_numpy(dtype=float)[lin]),
            nonlinear=step_info_of(t_nl[nl], comparison.nonlinear[ch.channel].to_numpy(dtype=float)[nl])))
    return tuple(out)


def step_metrics_table(metrics) -> pd.DataFrame:
    """One row per (step, channel): every metric of the linear and the nonlinear response
    (``rise_time_s_linear`` beside ``rise_time_s``, the nonlinear one)."""
    rows = []
    for m in metrics:
        row = {"record": m.record, "model": m.model, "channel": m.channel, "unit": m.unit}
        for name, v in m.nonlinear.to_dict().items():
            row[name] = v
            row[name + "_linear"] = getattr(m.linear, name)
        rows.append(row)
    return pd.DataFrame(rows)
