"""Step metrics of a step's comparison: python-control's step_info on closed-form responses."""

import math
from types import SimpleNamespace

import control as ct
import numpy as np
import pandas as pd
import pytest

from rq4verify.compare.time.stepinfo import step_info_of, step_metrics, step_metrics_table
from rq4verify.compare.time.windows import Window
from rq4verify.vocabulary import unit_of

DT_S = 0.001   # the grid; times are found to one sample


def _comparison(t, linear: dict, nonlinear: dict, kind="step", end_s=None):
    end_s = float(t[-1]) if end_s is None else end_s
    chans = tuple(SimpleNamespace(channel=c, window=Window(0.0, end_s, "test", "the test record")) for c in linear)
    return SimpleNamespace(kind=kind, surface="elevator", label="elevator step 1 deg", model_label="test",
                           channels=chans, linear=pd.DataFrame({"t_s": t, **linear}),
                           nonlinear=pd.DataFrame({"t_s": t, **nonlinear}))


def test_first_order_lag_closed_form():
    # y = K (1 - exp(-t/tau)): 10-90 % rise tau ln 9, 2 % settling tau ln 50, no overshoot
    tau, K = 2.0, -3.0
    t = np.arange(0.0, 40.0 + DT_S / 2, DT_S)
    y = K * (1.0 - np.exp(-t / tau))
    info = step_info_of(t, y)
    assert info.rise_time_s == pytest.approx(tau * math.log(9.0), abs=2 * DT_S)
    assert info.settling_time_s == pytest.approx(tau * math.log(50.0), abs=2 * DT_S)
    assert info.overshoot_pct == 0.0 and info.steady_state == pytest.approx(y[-1], rel=1e-15)
    assert info.peak == pytest.approx(abs(y[-1]), rel=1e-12)   # step_info's Peak: the largest |y|


def test_second_order_overshoot_and_peak_time_closed_form():
    # wn^2 / (s^2 + 2 zeta wn s + wn^2): Mp = exp(-pi zeta / sqrt(1 - zeta^2)), t_p = pi / wd
    zeta, wn = 0.3, 1.5
    t = np.arange(0.0, 60.0 + DT_S / 2, DT_S)
    _, y = ct.step_response(ct.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2]), T=t)
    info = step_info_of(t, y)
    wd = wn * math.sqrt(1 - zeta ** 2)
    assert info.overshoot_pct == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)),
                                               rel=1e-4)
    assert info.peak_time_s == pytest.approx(math.pi / wd, abs=DT_S)
    # the numbers are python-control's own (not a rewrite)
    ref = ct.step_info(y, T=t)
    assert (info.rise_time_s, info.settling_time_s, info.peak) == (ref["RiseTime"], ref["SettlingTime"],
                                                                  ref["Peak"])


def test_every_channel_of_a_step_linear_against_nonlinear_inside_its_window():
    t = np.arange(0.0, 30.0 + DT_S / 2, DT_S)
    lin = {"q_dps": 1.0 - np.exp(-t), "alpha_deg": -(1.0 - np.exp(-t / 3.0))}
    nl = {"q_dps": 1.1 * (1.0 - np.exp(-t)), "alpha_deg": -(1.0 - np.exp(-t / 3.0))}
    got = step_metrics(_comparison(t, lin, nl, end_s=20.0))
    assert [m.channel for m in got] == ["q_dps", "alpha_deg"]
    q = got[0]
    assert q.unit == "deg/s" and q.record == "elevator_step" and q.window_end_s == 20.0
    assert q.nonlinear.steady_state == pytest.approx(1.1 * q.linear.steady_state, rel=1e-12)
    assert q.nonlinear.rise_time_s == pytest.approx(q.linear.rise_time_s, abs=DT_S)
    # the window's end is the final value: alpha (tau 3 s) is measured to 20 s, not 30 s
    assert got[1].linear.steady_state == pytest.approx(-(1.0 - math.exp(-20.0 / 3.0)), rel=1e-9)
    df = step_metrics_table(got)
    assert list(df["channel"]) == ["q_dps", "alpha_deg"]
    for c in df.columns:      # every column a name of the vocabulary
        unit_of(c)
    assert df.loc[0, "rise_time_s_linear"] == q.linear.rise_time_s


def test_ramps_have_no_step_metrics_and_a_zero_final_value_none():
    t = np.arange(0.0, 5.0, 0.01)
    assert step_metrics(_comparison(t, {"q_dps": t}, {"q_dps": t}, kind="ramp")) == ()
    info = step_info_of(t, np.sin(np.pi * t / 5.0) * (t < 5.0 - 0.01))   # ends at 0: no final value
    assert info.rise_time_s is None and info.overshoot_pct is None and info.peak == pytest.approx(1.0, abs=1e-3)
