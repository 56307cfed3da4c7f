"""The verdicts on aircraft nobody here has seen: seeded variants of the shipped files (tools/variants.py).

Twenty variants (mass and inertias +-30 %, Cm_alpha, Cn_beta, Cl_beta +-20 %, Cm_q, Cl_p, Cn_r
+-30 %, the condition moved) were run through ``rq4-verify run``; three pipeline assumptions that
held on the shipped set broke on them, each fixed in general and tested here:

* rq4a:2 (roll tau 0.106 s): the default-integrator bias check matched the ERA root nearest the
  *linear* roll root, a spurious one between it and the Euler-shifted root the run shows;
* b747:2: a q/de line with gamma^2 0.958 over 3 periods (random error 0.72 dB / 4.9 deg) was in
  the compared band and failed 0.5 dB / 3 deg on its own noise;
* rq4a:2 sas: the loop-break output rate divided the frame rate but not the multisine period.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tools"))
import variants  # noqa: E402  (tools/variants.py, the generator)

from rq4verify.linear import load_aircraft  # noqa: E402
from rq4verify.linear.audit import audit_aircraft, summarize  # noqa: E402
from rq4verify.linear.flight_condition import FlightCondition  # noqa: E402
from rq4verify.linear.model import build_linear_model  # noqa: E402


def _variant_file(tmp_path, base, seed):
    return variants.make_variant(base, seed).write(tmp_path)


@pytest.mark.parametrize("base", variants.BASES)
def test_variant_is_reproducible_valid_and_audit_clean(base, tmp_path):
    a, b = variants.make_variant(base, 7), variants.make_variant(base, 7)
    assert a.text == b.text and a.text != variants.make_variant(base, 8).text
    ac = load_aircraft(a.write(tmp_path))
    assert summarize(audit_aircraft(ac))["worst"] in ("ok", "info")
    shipped = load_aircraft(base)
    m = ac.mass
    # the planar second moments keep the triangle inequalities and Cauchy-Schwarz for Ixz
    A, B, C = ((m.Iyy_kg_m2 + m.Izz_kg_m2 - m.Ixx_kg_m2) / 2, (m.Ixx_kg_m2 + m.Izz_kg_m2 - m.Iyy_kg_m2) / 2,
               (m.Ixx_kg_m2 + m.Iyy_kg_m2 - m.Izz_kg_m2) / 2)
    assert min(A, B, C) > 0 and m.Ixz_kg_m2 ** 2 <= A * C
    assert 0.7 <= m.mass_kg / shipped.mass.mass_kg <= 1.3
    for group, k in (g.split(".") for g in variants.CG_DERIVATIVES + variants.DAMPING_DERIVATIVES):
        new, old = (getattr(getattr(x, group), k) for x in (ac, shipped))
        assert new * old > 0 and 0.7 <= new / old <= 1.3   # the sign (static stability) kept
    # the printed precision of the shipped file, not the digits of the scaled value
    assert ac.precision == pytest.approx(shipped.precision)
    # C_L = W/(q S) still holds at the reference: the speed moved with sqrt(mass)
    assert ac.reference.speed_mps / shipped.reference.speed_mps == pytest.approx(
        math.sqrt(m.mass_kg / shipped.mass.mass_kg))


def test_bias_check_matches_the_root_the_run_shows():
    """rq4a:2's default-integrator roll record (JSBSim, Euler at 1/120 s, lambda dt = 0.079): the
    ERA fit of order 5 over 0.73 s held the Euler-shifted roll root -9.822 1/s (the companion
    model's -9.822) and a spurious -9.338 1/s; the linear root -9.431 selected the spurious one
    (5.19 % off the prediction, the FAIL), the predicted root selects the mode (0.001 %)."""
    from rq4verify.compare.time.companion import predicted_modes
    from rq4verify.compare.time.modefit import match_mode
    from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS

    ac = variants.make_variant("rq4a", 2)
    aircraft = _load_text(ac.text)
    lm = build_linear_model(aircraft, FlightCondition.named(aircraft, "mission"), altitude_coupled=True)
    lin = lm.modes.roll
    pred = predicted_modes(lm, JSBSIM_DEFAULTS, 1 / 120)["roll"]
    assert lin.eigenvalue.real == pytest.approx(-9.431, abs=1e-3)
    assert pred.tau_s / lin.tau_s - 1 == pytest.approx(-0.0398, abs=2e-4)   # ln(1 + lambda dt)/dt
    roots = np.array([-0.141 + 0.9339j, -0.141 - 0.9339j, -15.0028, -9.8222, -9.3376])   # JSBSim's fit
    naive = match_mode("roll", roots, lin, 1 / 120, "roll")
    assert abs(naive.identified.tau_s / pred.tau_s - 1) > 0.05
    m = match_mode("roll", roots, lin, 1 / 120, "roll", expected=pred.eigenvalue)
    assert abs(m.identified.tau_s / pred.tau_s - 1) < 1e-4
    assert m.tau_error_rel == pytest.approx(m.identified.tau_s / lin.tau_s - 1)   # errors vs linear


def _load_text(text):
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "v.toml"
        p.write_text(text, encoding="utf-8")
        return load_aircraft(p)


def test_estimate_random_error_bounds_the_compared_band():
    """A line is compared only while its estimate's random error (Bendat & Piersol) leaves the
    half of the 0.5 dB / 3 deg budget: eps <= sin(1.5 deg) = 0.0262. b747:2's q/de lines: gamma^2
    0.9577 over 3 periods (eps 0.086: 0.72 dB, 4.9 deg) out; 0.9989 (eps 0.014) in."""
    from rq4verify.compare.frequency import freqresp as fr
    from rq4verify.compare.frequency.validation import compared_band, estimate_limited
    from rq4verify.compare.verdicts.tolerances import default_tolerances

    w = np.array([0.00999, 0.0200, 0.0300, 0.0400, 0.0499])
    coh = np.array([0.9577, 0.99568, 0.9989, 0.9995, 0.9997])
    eps = fr.random_error(coh, 3)
    assert eps[0] == pytest.approx(0.0859, abs=5e-4) and eps[2] == pytest.approx(0.0137, abs=5e-4)
    est = fr.FrequencyResponseEstimate("q", "elevator", w, np.ones(5, complex), coh, eps, 3, "synthetic", 0.8)
    r = estimate_limited(est, *default_tolerances().frequency.estimate_limits())
    assert r["limit_db"] == pytest.approx(0.25) and r["limit_deg"] == pytest.approx(1.5)
    assert r["mag_db"][0] == pytest.approx(0.716, abs=5e-3) and r["phase_deg"][0] == pytest.approx(4.93, abs=0.02)
    assert list(r["keep"]) == [False, False, True, True, True]
    # the coherence rule alone (gamma^2 >= 0.9) kept all five
    dr = default_tolerances().frequency.dynamic_range_db
    assert compared_band(est, np.ones(5), 0.9, dr)[1] == [w[0], w[-1]]
    assert compared_band(est, np.ones(5), 0.9, dr, keep=r["keep"])[1] == [w[2], w[-1]]


def test_loop_break_output_rate_puts_whole_samples_in_the_period():
    """rq4a:2's loop break at 1/240 s: a wanted 25 Hz gave 240/9 = 26.67 Hz (453.3 samples in
    17 s); the rate must also divide the period. At 1/120 s the shipped rates are unchanged."""
    from rq4verify.compare.frequency.broken_loop import loop_output_rate_hz

    for dt, wanted, period in ((1 / 240, 25.0, 17.0), (1 / 240, 25.0, 16.0), (1 / 360, 41.0, 23.0),
                               (1 / 120, 20.0, 17.0), (1 / 120, 20.0, 31.0)):
        rate = loop_output_rate_hz(dt, wanted, period)
        assert rate >= wanted - 1e-9
        assert (1 / dt) / rate == pytest.approx(round((1 / dt) / rate))            # divides the frame rate
        assert period * rate == pytest.approx(round(period * rate), abs=1e-6)       # whole samples
    assert loop_output_rate_hz(1 / 240, 25.0, 17.0) == pytest.approx(30.0)
    assert loop_output_rate_hz(1 / 120, 20.0, 17.0) == pytest.approx(20.0)


# --- the runs (slow): the real outcome on the most informative variants -----------------------

def _run(tmp_path, base, seed, command=("run",)):
    path = _variant_file(tmp_path, base, seed)
    out = tmp_path / "out"
    # the variant's moved condition is 'mission' (the default is the file's reference condition)
    args = [sys.executable, "-m", "rq4verify.compare.cli", *command, "--aircraft", str(path), "--quiet",
            "--json", "--condition", "mission"]
    if command == ("run",):
        args += ["--jobs", "2", "--out", str(out)]
    p = subprocess.run(args, capture_output=True, text=True, timeout=900)
    return p, (json.loads(p.stdout) if p.stdout.strip() else None)


@pytest.mark.slow
def test_run_passes_on_the_fast_rolling_rq4a_variant(tmp_path):
    """rq4a:2 (mass x1.29, Ixx x0.77, 5616 m, 364 kt: roll tau 0.106 s, lambda dt 0.079 with
    Euler): every check passes; the default integrators' roll bias is identified as predicted."""
    p, d = _run(tmp_path, "rq4a", 2)
    failed = [(c["name"], c["value"], c["tolerance"]) for c in d["checks"] if not c["passed"]]
    assert p.returncode == 0 and d["passed"], failed
    bias = next(c for c in d["checks"] if c["name"] == "integrator_bias.roll.tau_s")
    assert bias["reference"] / 0.10603 - 1 == pytest.approx(-0.0398, abs=5e-4) and bias["value"] < 0.02


@pytest.mark.slow
def test_run_passes_on_the_747_variant_with_a_noisy_low_line(tmp_path):
    """b747:2: every check passes; the two lowest q/de lines leave the band by their random error."""
    p, d = _run(tmp_path, "b747", 2)
    failed = [(c["name"], c["value"], c["tolerance"]) for c in d["checks"] if not c["passed"]]
    assert p.returncode == 0 and d["passed"], failed
    q = next(c for c in d["checks"] if c["name"] == "bode.q_elevator.max_mag_error_db")
    assert "dropped: 2)" in q["note"] and q["value"] < 0.25


def test_sas_gain_kept_off_the_requirement_boundary(tmp_path):
    """rq4a:2's pitch damper reaches no gain with zeta_sp >= 0.5: the gain closest to that goal lies
    on the Level-1 CAP boundary (CAP 3.59999997 against 3.6 1/(g s^2), where JSBSim's closed loop,
    3e-7 away, was Level 2). With a 0.5 % gain margin the design moves inside by it: the
    requirements hold at K (1 +- 0.005), and the goal still falls short (reported, not checked)."""
    from rq4verify.linear.sas_design import design_sas

    ac = load_aircraft(_variant_file(tmp_path, "rq4a", 2))
    lm = build_linear_model(ac, FlightCondition.named(ac, "mission"))
    on_edge = design_sas(lm, ("pitch",))
    kept = design_sas(lm, ("pitch",), gain_margin=0.005)
    k0, k1 = (r.loops["pitch"].loop.gain_rad_per_rad_s for r in (on_edge, kept))
    assert k1 < k0 and k0 / k1 == pytest.approx(1.0 + 0.005, rel=0.01)
    assert any("moved" in n for n in kept.loops["pitch"].loop.notes)
    for res in (on_edge, kept):
        assert res.loops["pitch"].requirements_met
        assert [g.quantity for g in res.goals_not_reachable] == ["short_period.zeta"]


@pytest.mark.slow
def test_sas_on_the_fast_rolling_rq4a_variant(tmp_path):
    """rq4a:2's SAS job: its loop break at 1/240 s flew a 26.67 Hz record before the fix (exit 2);
    the pitch-damper gain, refined onto the Level-1 CAP bound before the gain margin, put JSBSim's
    closed loop (3e-7 away) on Level 2. Now every check passes."""
    p, d = _run(tmp_path, "rq4a", 2, command=("sas",))
    failed = [c["name"] for c in d["checks"] if not c["passed"]]
    assert p.returncode == 0 and not failed, (failed, p.stderr[-500:])
