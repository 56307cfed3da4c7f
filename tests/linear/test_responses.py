"""Step/ramp metrics and frequency data against closed-form cases."""

import math

import control as ct
import numpy as np
import pytest

from rq4verify.linear.frequency import asymptote_table, bode_data, magnitude_db
from rq4verify.linear.responses import response_metrics, simulate
from rq4verify.linear.transfer import factor


def test_first_order_lag_step_settles_at_tau_ln50():
    tau = 2.0
    m = response_metrics(ct.tf([1.0], [tau, 1.0]), "step")
    assert m.steady == pytest.approx(1.0)
    assert m.overshoot_pct == 0.0 and m.t_peak_s is None     # monotone: no peak
    # 2 % band: exp(-t/tau) = 0.02; interpolation error on the 1/80 s grid is second order
    assert m.settling_time_s == pytest.approx(tau * math.log(50.0), abs=1e-4)


def test_first_order_lag_saturated_ramp_value_at_corner():
    tau, tr = 2.0, 10.0
    df = simulate(ct.tf([1.0], [tau, 1.0]), "ramp", ramp_time_s=tr, t_final_s=40.0)
    y_tr = df.loc[np.isclose(df.t_s, tr), "output"].item()
    # ramp response of a lag: t/tr - tau/tr (1 - exp(-t/tau))
    assert y_tr == pytest.approx(1.0 - tau / tr * (1.0 - math.exp(-tr / tau)), rel=1e-9)


@pytest.mark.parametrize("zeta", [0.1, 0.26, 0.5])
def test_second_order_overshoot_and_peak_time(zeta):
    wn = 7.39
    m = response_metrics(ct.tf([wn**2], [1.0, 2 * zeta * wn, wn**2]), "step")
    wd = wn * math.sqrt(1 - zeta**2)
    assert m.overshoot_pct == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)),
                                            rel=1e-6)
    assert m.t_peak_s == pytest.approx(math.pi / wd, abs=1e-5)   # refined to dt/1.6e5


def test_nonminimum_phase_undershoot_is_reported():
    # (1 - s) / (s + 1)^2: starts opposite to its steady value +1
    m = response_metrics(ct.tf([-1.0, 1.0], [1.0, 2.0, 1.0]), "step")
    assert m.steady == pytest.approx(1.0)
    assert m.opposite_extreme < 0.0
    # y = 1 - (1 + 2t) e^-t ... minimum at t = 0.5: 1 - 2 e^-0.5
    assert m.t_opposite_extreme_s == pytest.approx(0.5, abs=1e-5)
    assert m.opposite_extreme == pytest.approx(1.0 - 2.0 * math.exp(-0.5), abs=1e-9)


def test_first_order_lag_is_minus_3db_at_its_corner():
    assert magnitude_db(ct.tf([1.0], [0.5, 1.0]), 2.0) == pytest.approx(-10 * math.log10(2), abs=1e-12)


def test_bode_data_phase_of_integrator():
    df = bode_data(ct.tf([1.0], [1.0, 0.0]), np.logspace(-2, 2, 50))
    np.testing.assert_allclose(df.phase_deg, -90.0, atol=1e-9)
    np.testing.assert_allclose(df.magnitude_db, -20 * np.log10(df.omega_rad_s), atol=1e-9)


def test_asymptote_table_of_a_lead_lag():
    # 10 (s/1 + 1) / (s (s/100 + 1)): 20 dB, integrator, zero at 1, pole at 100
    f = factor(ct.tf([10.0, 10.0], [0.01, 1.0, 0.0]), "q", "elevator")
    gain_db, rows = asymptote_table(f)
    assert gain_db == pytest.approx(20.0)
    assert [(r.break_rad_s, r.slope_below_db_dec, r.slope_above_db_dec) for r in rows] == [
        (pytest.approx(1.0), -20.0, 0.0), (pytest.approx(100.0), 0.0, -20.0)]
    assert rows[0].phase_below_deg == -90.0 and rows[1].phase_above_deg == -90.0
