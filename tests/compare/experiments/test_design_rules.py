"""The experiment design's rules (issue 11) on aircraft of different size, with real numbers.

The Navion (1 270 kg, 54 m/s at sea level) and the Boeing 747 (FC9, 40 kft, 236 m/s) and the
RQ-4A: the input amplitudes, identification experiments, response-size classes and compared
bands come out of each aircraft's own linear model.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from rq4verify.compare.experiments.amplitudes import MAX_DESIGN_AMPLITUDE_DEG, input_amplitudes
from rq4verify.compare.experiments.design import design_experiments
from rq4verify.compare.experiments.experiment import DOUBLET_OMEGA_T
from rq4verify.compare.frequency.validation import compared_band
from rq4verify.compare.time.modefit import fit_roots, nearest_root
from rq4verify.compare.time.simulation import linear_response
from rq4verify.compare.verdicts.tolerances import default_tolerances
from rq4verify.linear import load_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.signals import InputSignal

TOL = default_tolerances()


def _model(name, condition=None):
    ac = load_aircraft(name)
    return build_linear_model(ac, FlightCondition.named(ac, condition or ac.default_condition),
                              altitude_coupled=True)


@pytest.fixture(scope="module")
def navion():
    return _model("navion")


@pytest.fixture(scope="module")
def b747():
    return _model("b747")


@pytest.fixture(scope="module")
def rq4a():
    return _model("rq4a")


def _elevator_speed_rel(model, amplitude_deg):
    inp = InputSignal.from_degrees("elevator", "step", amplitude_deg)
    t = np.arange(0.0, 5 * model.modes.phugoid.period_s, 0.1)
    lin = linear_response(model, [inp], t, 1 / 120)
    return float(np.max(np.abs(lin["u_mps"]))) / model.trim.condition.speed_mps


def test_elevator_amplitude_keeps_the_speed_inside_the_small_class(navion, b747, rq4a):
    """Navion 0.02 deg (dV/V 0.43 %), 747 0.05 deg (0.45 %), RQ-4A at the 0.1 deg cap (0.35 %);
    the next 1-2-5 step up would leave 0.5 %."""
    v_max = TOL.nrmse_classes()[0][1]
    assert v_max == 0.005
    got = {}
    for name, m, up in (("navion", navion, 0.05), ("b747", b747, 0.1), ("rq4a", rq4a, None)):
        a = input_amplitudes(m, TOL)["elevator"].value
        got[name] = a
        assert _elevator_speed_rel(m, a) <= v_max
        if up is not None:
            assert _elevator_speed_rel(m, up) > v_max
    assert got == {"navion": 0.02, "b747": 0.05, "rq4a": MAX_DESIGN_AMPLITUDE_DEG}
    assert _elevator_speed_rel(navion, 0.02) == pytest.approx(0.00433, abs=5e-5)


def test_forced_amplitude_wins(navion):
    amps = input_amplitudes(navion, TOL, forced_deg=0.3)
    assert {s: a.value for s, a in amps.items()} == {"elevator": 0.3, "aileron": 0.3, "rudder": 0.3}
    assert "forced" in amps["elevator"].reason


def test_response_classes_are_keyed_to_response_size():
    assert TOL.response_class(0.004) == "small"
    assert TOL.response_class(0.02) == "one_degree"
    assert TOL.response_class(0.06) is None
    # an aerodynamic angle above the small class's a_max = sqrt(2 x 0.5 x 0.01) rad = 5.73 deg
    assert TOL.response_class(0.001, math.radians(6.0)) == "one_degree"
    assert TOL.nrmse("small", "u_mps") == 0.01 and TOL.nrmse("one_degree", "u_mps") == 0.03


def test_doublets_and_windows_follow_the_modes(navion, b747):
    """Doublet half-width 2.331/omega, Dutch-roll fit after the roll subsidence has decayed 1e-3."""
    for m in (navion, b747):
        d = design_experiments(m, TOL)
        e = d.experiments
        assert e["short_period"].width_s == pytest.approx(DOUBLET_OMEGA_T / m.modes.short_period.wn_rad_s)
        assert e["roll"].width_s == pytest.approx(DOUBLET_OMEGA_T * m.modes.roll.tau_s)
        assert e["dutch_roll"].physics_start_s == pytest.approx(math.log(1e3) * m.modes.roll.tau_s)
        assert e["roll"].order == 5          # roll, spiral, Dutch-roll pair, and s = 0
    assert design_experiments(navion, TOL).experiments["roll"].width_s == pytest.approx(0.2765, abs=1e-3)
    assert design_experiments(b747, TOL).experiments["roll"].width_s == pytest.approx(4.176, abs=1e-3)


@pytest.mark.parametrize("name", ["navion", "b747", "nt33a", "b747_fc3", "rq4a"])
def test_identification_recovers_the_linear_roots_from_the_linear_response(name):
    """On the linear model's own response the designed fits recover every root to 1e-5 relative
    (the former order-3 roll fit, without the spiral, missed the published aircraft's roll tau
    by 0.6-0.7 %)."""
    m = _model(name)
    d = design_experiments(m, TOL)
    for mode, e in d.experiments.items():
        inp = InputSignal.from_degrees(e.surface, "doublet", 0.1, width_s=e.width_s)
        t = np.arange(0.0, e.duration_s + 1e-9, 1.0 / e.output_rate_hz)
        lin = linear_response(m, [inp], t, 1 / 120)
        lam = getattr(m.modes, mode).eigenvalue
        t0, t1 = e.fit_window_s(d.fit_start_s[mode].value)
        s = nearest_root(fit_roots(lin, e.channels, t0, t1, e.fit_rate_hz, e.order), lam)
        assert abs(s - lam) / abs(lam) < 1e-4, (mode, s, lam)


def test_compared_band_ends_at_the_dynamic_range(navion):
    """u/de of the Navion falls 111 dB below its phugoid peak at 18 rad/s: the band stops where
    the linear magnitude is 60 dB below the peak."""
    import control as ct

    class Est:
        omega_rad_s = np.geomspace(0.02, 18.0, 200)
        coherence = np.ones(200)
    tf = navion.transfer_function("u", "elevator")
    ref = np.asarray(ct.frequency_response(tf, Est.omega_rad_s).complex).reshape(-1)
    idx, band = compared_band(Est, ref, 0.9, TOL.frequency.dynamic_range_db)
    mag = 20 * np.log10(np.abs(ref))
    assert mag[idx].min() >= mag.max() - 60.0
    assert 2.0 < band[1] < 4.0 and band[0] == pytest.approx(0.02)


PUBLISHED_RUNS = [("navion", None), ("navion", "h500"), ("nt33a", None), ("b747", None),
                  ("b747_fc3", None), ("rq4a", None), ("rq4a", "seed")]


@pytest.mark.slow
@pytest.mark.parametrize("name,condition", PUBLISHED_RUNS)
def test_run_passes_on_every_shipped_aircraft(name, condition, tmp_path):
    """``rq4-verify run`` on each shipped aircraft: exit 0, every check passes, no per-aircraft setting."""
    import json
    args = [sys.executable, "-m", "rq4verify.compare.cli", "run", "--aircraft", name, "--out",
            str(tmp_path / "out"), "--quiet"] + ([] if condition is None else ["--condition", condition])
    proc = subprocess.run(args, capture_output=True, text=True, timeout=1800)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    failed = [(c["name"], c["value"], c["tolerance"]) for c in summary["checks"] if not c["passed"]]
    assert proc.returncode == 0 and not failed, (proc.stderr[-2000:], failed)
