"""nonlinear.runner: determinism, deviations from trim, baseline subtraction, divergence."""

import numpy as np
import pytest

from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.nonlinear.runner import InputSignal, Simulator

pytestmark = pytest.mark.jsbsim


@pytest.fixture(scope="module")
def sim(rq4a, tmp_path_factory):
    return Simulator(rq4a, FlightCondition.named(rq4a, "seed"),
                     root_dir=tmp_path_factory.mktemp("runner"))


def test_runs_are_deterministic(sim):
    inp = [InputSignal.from_degrees("rudder", "doublet", 0.5)]
    a = sim.run(inp, 20.0).history
    b = sim.run(inp, 20.0).history
    np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())


def test_deviation_is_zero_at_t0(sim):
    h = sim.run([InputSignal.from_degrees("elevator", "step", 1.0)], 2.0).history
    cols = [c for c in h.columns if c != "t_s"]
    np.testing.assert_array_equal(h.loc[0, cols].to_numpy(dtype=float), 0.0)
    assert h["elevator_deg"].iloc[-1] == pytest.approx(1.0, abs=1e-9)


def test_no_input_run_stays_near_trim(sim):
    h = sim.run([], 60.0).history
    assert h["h_m"].abs().max() < 1.0        # residual trim drift: below 1 m in a minute
    assert h["alpha_deg"].abs().max() < 1e-3


def test_baseline_subtraction_removes_the_no_input_drift(sim):
    inp = [InputSignal.from_degrees("elevator", "step", 0.1)]
    raw = sim.run(inp, 60.0).history
    base = sim.run([], 60.0).history
    sub = sim.run(inp, 60.0, subtract_baseline=True).history
    for col in ("h_m", "u_mps", "theta_deg"):
        np.testing.assert_allclose(sub[col], raw[col] - base[col], atol=1e-12)
    assert sim.run([], 30.0, subtract_baseline=True).history["h_m"].abs().max() == 0.0


def test_baseline_is_flown_once_per_length_and_reused(rq4a, tmp_path):
    """A second record of the same length reuses the no-input run: same numbers as a fresh
    Simulator's, and its JSBSim steps count only its own run."""
    cond = FlightCondition.named(rq4a, "seed")
    step = [InputSignal.from_degrees("elevator", "step", 0.1)]
    ramp = [InputSignal.from_degrees("elevator", "ramp", 0.1)]
    with Simulator(rq4a, cond, root_dir=tmp_path / "a") as s1, \
            Simulator(rq4a, cond, root_dir=tmp_path / "b") as s2:
        a = s1.run(step, 20.0, subtract_baseline=True)
        b = s1.run(ramp, 20.0, subtract_baseline=True)
        fresh = s2.run(ramp, 20.0, subtract_baseline=True)
    n = int(round(20.0 / a.dt_s))
    assert (a.n_steps, a.baseline_reused) == (2 * n, False)
    assert (b.n_steps, b.baseline_reused) == (n, True)
    np.testing.assert_array_equal(b.history.to_numpy(), fresh.history.to_numpy())
    assert abs(b.history["h_m"].iloc[-1]) > 0.0


def test_diverged_run_raises_and_the_simulator_recovers(sim):
    with pytest.raises(InputError, match="diverged"):
        sim.run([InputSignal.from_degrees("aileron", "step", 1.0)], 120.0)
    h = sim.run([InputSignal.from_degrees("aileron", "step", 1.0)], 2.0).history
    assert np.isfinite(h.to_numpy()).all()


def test_logged_columns_follow_the_schema():
    """The runner logs exactly the columns of linear.signals.HISTORY_COLUMNS, in order."""
    from rq4verify.linear.signals import HISTORY_COLUMNS
    from rq4verify.nonlinear.runner import LOGGED

    assert ("t_s",) + tuple(c for c, _, _ in LOGGED) == HISTORY_COLUMNS
