"""Agreement of a nonlinear run with the linear model, channel by channel.

Metrics (:class:`ChannelAgreement`)
-----------------------------------
* NRMSE = RMS(y_nl - y_lin) / (max y_lin - min y_lin) over the channel's window.
* Peak: the largest |y| of each response in the window (signed) and its time;
  the error is relative to |linear peak|, the time error t_nl - t_lin [s].
* Steady value: only where the linear response has settled inside the window
  (last exit from its 2 % band before 90 % of the window); the nonlinear steady
  value is the mean over the settled part.

The run's response-size class (peak |dV/V|, |alpha|, |beta| of the linear response over
the window, :class:`~rq4verify.compare.time.windows.SizeClass`) is measured here; the NRMSE
tolerance of each class and channel (``[nrmse]`` of ``compare/data/tolerances.toml``) is
applied by :mod:`rq4verify.compare.verdicts.time`. Peak and steady values are measured and
reported, not checked (a peak is one sample of the error the NRMSE averages).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pandas as pd

from rq4verify.errors import InputError
from rq4verify.linear.model import LinearModel
from rq4verify.linear.signals import STATE_COLUMNS, SUBSYSTEM_OF_SURFACE, InputSignal
from rq4verify.vocabulary import short_names

from .simulation import linear_response, steady_value, subsystem
from .windows import SizeClass, Window, WindowRules, lateral_window, longitudinal_window

__all__ = ["ChannelAgreement", "RunComparison", "channel_agreement", "compare_run", "settle_time_s",
           "response_size", "size_class_of", "excitation_ratios", "SETTLING_BAND"]

#: Settling band: the last exit from |y - y_steady| <= 2 % |y_steady| (the report's criterion).
SETTLING_BAND = 0.02


@dataclass(frozen=True)
class ChannelAgreement:
    """Agreement of one channel over its window (values in the column's unit).

    Attributes
    ----------
    channel : str
        Column name (unit in the suffix).
    window : Window
    nrmse : float
        RMS(nonlinear - linear) / peak-to-peak(linear) over the window [-].
    rms_error, peak_to_peak_linear : float
    peak_linear, peak_nonlinear : float
        Largest-|y| value of each response in the window (signed).
    t_peak_linear_s, t_peak_nonlinear_s : float
    peak_error_rel : float
        (peak_nl - peak_lin) / |peak_lin| [-].
    t_peak_error_s : float
        t_peak_nl - t_peak_lin [s].
    steady_linear, steady_nonlinear, steady_error_rel : float or None
        Where the linear response settles inside the window.
    """

    channel: str
    window: Window
    nrmse: float
    rms_error: float
    peak_to_peak_linear: float
    peak_linear: float
    t_peak_linear_s: float
    peak_nonlinear: float
    t_peak_nonlinear_s: float
    peak_error_rel: float
    t_peak_error_s: float
    steady_linear: float | None = None
    steady_nonlinear: float | None = None
    steady_error_rel: float | None = None

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["window"] = self.window.to_dict()
        return d


def settle_time_s(t, y, steady: float, t_end: float) -> float | None:
    """Time after which y stays within the 2 % band of ``steady``, if before 0.9 t_end [s]."""
    out = np.nonzero(np.abs(y - steady) > SETTLING_BAND * abs(steady))[0]
    if not out.size:
        return float(t[0])
    if out[-1] + 1 >= len(t):
        return None
    t_set = float(t[out[-1] + 1])
    return t_set if t_set <= 0.9 * t_end else None


def channel_agreement(t_s, linear, nonlinear, channel: str, window: Window,
                      steady_linear: float | None = None) -> ChannelAgreement:
    """Metrics of one channel: arrays of the linear and nonlinear responses on times ``t_s`` [s].

    ``steady_linear`` is the linear model's final value (DC gain x final input)
    when it exists; the steady metrics are filled only if the linear response
    has settled to it inside the window.
    """
    t = np.asarray(t_s, dtype=float)
    w = (t >= window.start_s - 1e-9) & (t <= window.end_s + 1e-9)
    if w.sum() < 3:
        raise InputError(f"window {window.start_s:g}..{window.end_s:g} s holds fewer than 3 "
                         f"samples of {channel}")
    tw, yl, yn = t[w], np.asarray(linear, float)[w], np.asarray(nonlinear, float)[w]
    rms = float(np.sqrt(np.mean((yn - yl) ** 2)))
    ptp = float(np.ptp(yl))
    nrmse = rms / ptp if ptp > 0 else math.inf
    il, inl = int(np.argmax(np.abs(yl))), int(np.argmax(np.abs(yn)))
    pk_l, pk_n = float(yl[il]), float(yn[inl])
    kw = {}
    if steady_linear is not None and math.isfinite(steady_linear) and steady_linear != 0.0:
        t_set = settle_time_s(tw, yl, steady_linear, window.end_s)
        if t_set is not None:
            ss_n = float(np.mean(yn[tw >= t_set]))
            kw = dict(steady_linear=float(steady_linear), steady_nonlinear=ss_n,
                      steady_error_rel=(ss_n - steady_linear) / abs(steady_linear))
    return ChannelAgreement(channel=channel, window=window, nrmse=nrmse, rms_error=rms, peak_to_peak_linear=ptp, peak_linear=pk_l,
                            t_peak_linear_s=float(tw[il]), peak_nonlinear=pk_n,
                            t_peak_nonlinear_s=float(tw[inl]),
                            peak_error_rel=(pk_n - pk_l) / abs(pk_l) if pk_l else math.inf,
                            t_peak_error_s=float(tw[inl] - tw[il]), **kw)


# --------------------------------------------------------------------------- comparisons
@dataclass(frozen=True, eq=False)
class RunComparison:
    """One nonlinear run against one linear model, channel by channel.

    Parameters
    ----------
    label : str
        e.g. ``elevator step 0.1 deg``.
    model_label : str
        ``4-state``, ``altitude-coupled``, ``report`` ...
    condition_name : str
        The condition's name.
    surface : str
        The surface of the input (``elevator``, ``aileron``, ``rudder``).
    kind : str
        The input's kind (``step``, ``ramp``, ``doublet``).
    amplitude_deg : float
        The input's amplitude [deg] (the largest of several inputs).
    input_delay_steps : int
        Frames by which the input acts late in the linear reference.
    channels : tuple of ChannelAgreement
        One per output channel: NRMSE, peaks, steady values, window.
    linear, nonlinear : pandas.DataFrame
        The two histories (runner columns).
    input_hold : str
        ``foh`` or ``zoh``: how the linear response joins the input samples
        (:func:`rq4verify.compare.time.simulation.linear_response`).
    size_class : str or None
        The response-size class of the linear response (None: above every class).
    response_size : dict
        :func:`response_size` of the linear response over the window.
    """

    label: str
    model_label: str
    condition_name: str
    surface: str
    kind: str
    amplitude_deg: float
    input_delay_steps: int
    channels: tuple
    linear: pd.DataFrame = field(repr=False)
    nonlinear: pd.DataFrame = field(repr=False)
    input_hold: str = "foh"
    size_class: str | None = None
    response_size: dict = field(default_factory=dict)

    def channel(self, name: str) -> ChannelAgreement:
        """One channel's agreement.

        Parameters
        ----------
        name : str
            The history column (``"u_mps"``, ``"alpha_deg"``, ...).

        Returns
        -------
        ChannelAgreement
            Its NRMSE, peaks, steady values and window.

        Raises
        ------
        KeyError
            No such channel in this comparison.
        """
        for c in self.channels:
            if c.channel == name:
                return c
        raise KeyError(f"no channel '{name}' in {self.label} ({self.model_label})")

    def to_pandas(self) -> pd.DataFrame:
        """One row per channel.

        Returns
        -------
        pandas.DataFrame
            ``case``, ``model``, the channel's agreement fields, ``window_end_s`` [s] and
            ``window_limited_by``.
        """
        rows = []
        for c in self.channels:
            d = c.to_dict()
            win = d.pop("window")
            rows.append({"case": self.label, "model": self.model_label, **d,
                         "window_end_s": win["end_s"], "window_limited_by": win["limited_by"]})
        return pd.DataFrame(rows)

    def to_dict(self) -> dict:
        """The comparison without its histories, as plain data.

        Returns
        -------
        dict
            Labels, condition, input, class and size, and the channels' agreements.
        """
        return {"label": self.label, "model": self.model_label,
                "condition": self.condition_name, "surface": self.surface, "kind": self.kind,
                "amplitude_deg": self.amplitude_deg, "input_delay_steps": self.input_delay_steps,
                "input_hold": self.input_hold, "size_class": self.size_class,
                "response_size": dict(self.response_size), "channels": [c.to_dict() for c in self.channels]}


def compare_run(run_history: pd.DataFrame, dt_s: float, inputs: Sequence, model: LinearModel,
                model_label: str, classes: Sequence[SizeClass], rules: WindowRules, *,
                condition_name: str | None = None, input_delay_steps: int = 1, windows: dict | None = None,
                input_hold: str = "foh") -> RunComparison:
    """Compare a nonlinear history with ``model`` on the input's subsystem.

    Parameters
    ----------
    run_history : DataFrame
        ``NonlinearRun.history`` (deviations from trim).
    dt_s : float
        The run's integration step [s].
    inputs : sequence of InputSignal
        The run's inputs, all on one subsystem.
    model : LinearModel
        The linear model flown at the run's trim (:func:`~rq4verify.compare.time.simulation.model_at_trim`).
    model_label : str
        Its name in tables and check notes (``"4-state"``, ``"altitude-coupled"``, ``"lateral"``).
    classes : sequence of SizeClass
        The response-size classes, strictest first; an unnamed last one bounds the lateral
        window of a response above every class
        (:func:`rq4verify.compare.verdicts.time.size_classes`).
    rules : WindowRules
        The window lengths (:func:`rq4verify.compare.verdicts.time.window_rules`).
    condition_name : str
        The condition's name, for the record.
    input_delay_steps : int
        Frames by which the input acts late in JSBSim (1: a command is applied in the frame
        after it is set).
    windows : dict, optional
        {"longitudinal"|"lateral": Window} to use instead of the physics-chosen
        ones (the linearity envelope fixes them across amplitudes).
    input_hold : {"foh", "zoh"}
        Hold of the linear reference: ``run.integrators.input_hold`` of the run
        (first-order for the validation set, AB3; zero-order for JSBSim's Euler defaults).
    condition_name : str, optional
        Where the run flew, for titles; default the model's condition
        (:attr:`~rq4verify.linear.flight_condition.FlightCondition.label`: ``mission (10000 m,
        320 kt TAS)``).

    Returns
    -------
    RunComparison
        Both histories and, per output channel, the NRMSE over the window, peaks and steady
        values; no verdict (:func:`rq4verify.compare.verdicts.time.run_checks` judges it).
    """
    if not condition_name:
        condition_name = model.condition.label
    inputs = tuple(inputs)
    first = inputs[0]
    amp_deg = max(abs(math.degrees(i.amplitude_rad)) for i in inputs)
    sub = SUBSYSTEM_OF_SURFACE[first.surface]
    sys = subsystem(model, first.surface)
    t = run_history["t_s"].to_numpy()
    lin = linear_response(model, inputs, t, dt_s, input_delay_steps=input_delay_steps, hold=input_hold)
    cls, window = _class_and_window(model, lin, sub, classes, rules, (windows or {}).get(sub))
    final = {}
    for i in inputs:
        final[i.surface] = final.get(i.surface, 0.0) + float(i.value_rad(1e9))
    chans = []
    for state in short_names(sys.output_labels):
        col, f = STATE_COLUMNS[state]
        steady = None
        if len(final) == 1:
            (surf, u_end), = final.items()
            s = steady_value(sys, state, surf, u_end) if u_end != 0.0 else None
            steady = None if s is None else s * f
        chans.append(channel_agreement(t, lin[col].to_numpy(), run_history[col].to_numpy(), col,
                                       window, steady))
    label = f"{first.surface} {first.kind} {amp_deg:g} deg"
    size = response_size(model, lin, window)
    return RunComparison(label=label, model_label=model_label, condition_name=condition_name,
                         surface=first.surface, kind=first.kind, amplitude_deg=amp_deg,
                         input_delay_steps=input_delay_steps, channels=tuple(chans), linear=lin,
                         nonlinear=run_history, input_hold=input_hold, size_class=cls,
                         response_size=size)


def response_size(model: LinearModel, linear: pd.DataFrame, window: Window) -> dict:
    """Peak |dV/V| [-] and peak |alpha|, |beta| [rad] of a linear response over ``window``: the
    size that picks its response-size class (:func:`size_class_of`)."""
    t = linear["t_s"].to_numpy()
    # up to the window's end, without the sample that ends it (where a bound is first exceeded)
    w = (t >= window.start_s - 1e-9) & (t < window.end_s - 1e-9)
    if not w.any():
        w = t <= window.end_s + 1e-9
    v0 = model.trim.condition.speed_mps
    out = {"speed_rel": 0.0, "angle_rad": 0.0}
    if "u_mps" in linear:
        out["speed_rel"] = float(np.max(np.abs(linear["u_mps"].to_numpy()[w]))) / v0
    for col in ("alpha_deg", "beta_deg"):
        if col in linear:
            out["angle_rad"] = max(out["angle_rad"], math.radians(float(np.max(np.abs(
                linear[col].to_numpy()[w])))))
    return out


def size_class_of(size: dict, classes: Sequence[SizeClass]) -> SizeClass | None:
    """The first (strictest) named class whose bounds hold a response of ``size``
    (:func:`response_size`); None above every class."""
    for c in classes:
        if (c.name is not None and abs(size["speed_rel"]) <= c.speed_rel * (1 + 1e-9)
                and abs(size["angle_rad"]) <= c.angle_rad * (1 + 1e-9)):
            return c
    return None


def _class_and_window(model: LinearModel, lin: pd.DataFrame, sub: str, classes: Sequence[SizeClass],
                      rules: WindowRules, fixed: Window | None):
    """(size class name, window) of a linear response: the first class (strictest first) whose
    bounds hold over the window that class gives (the lateral window ends earlier the
    stricter the class: :func:`lateral_window`); ``fixed`` overrides the window."""
    named = [c for c in classes if c.name is not None]
    last = None
    for c in named:
        if fixed is not None:
            window = fixed
        elif sub == "longitudinal":
            window = longitudinal_window(model, rules)
        else:
            window = lateral_window(model, lin, c, rules)
        last = window
        if size_class_of(response_size(model, lin, window), named) is c:
            return c.name, window
    beyond = next((c for c in classes if c.name is None), None)
    if fixed is None and sub == "lateral" and beyond is not None:
        last = lateral_window(model, lin, beyond, rules)
    return None, last


def excitation_ratios(cmp, model, dt_s: float) -> dict:
    """Per channel of a doublet comparison: its linear peak-to-peak over that of a step of
    the same amplitude on the same surface, in the same window [-].

    A doublet leaves the slow channels almost unmoved (the mission elevator doublet moves
    h by 1.4 cm where the step moves it 31 m): where the ratio is below the channel's
    NRMSE tolerance, the absolute error the tolerance would allow is below tol^2 of the
    channel's own scale at this amplitude, a precision the small-perturbation class does
    not claim; such channels are reported, not checked
    (:func:`rq4verify.compare.verdicts.time.closed_loop_checks`).
    """
    step = InputSignal.from_degrees(cmp.surface, "step", cmp.amplitude_deg)
    t = cmp.linear["t_s"].to_numpy()
    lin = linear_response(model, [step], t, dt_s)
    out = {}
    for c in cmp.channels:
        w = (t >= c.window.start_s - 1e-9) & (t <= c.window.end_s + 1e-9)
        ptp = float(np.ptp(lin[c.channel].to_numpy()[w]))
        out[c.channel] = c.peak_to_peak_linear / ptp if ptp > 0 else math.inf
    return out
