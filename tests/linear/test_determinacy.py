"""Eigenvalue sensitivities and mode signs against the data's printed precision (linear.determinacy)."""

import json
import math
import numpy as np

import pytest

from rq4verify.compare.cli import main
from rq4verify.linear.determinacy import eigenvalue_sensitivities, mode_determinacy
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model


@pytest.fixture(scope="module")
def seed(rq4a):
    c = FlightCondition.named(rq4a, "seed")
    return c, mode_determinacy(rq4a, c)


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
@pytest.mark.parametrize("mode, derivative", [
    ("spiral", "Cn_beta"), ("spiral", "Cl_r"), ("spiral", "CL_alpha"), ("dutch_roll", "Cn_r"),
    ("dutch_roll", "Cl_p"), ("roll", "Cl_p"), ("short_period", "Cm_q"), ("phugoid", "CT_u"),
    ("phugoid", "CD_u")])
def test_sensitivity_equals_a_finite_difference_of_the_eigenvalue(rq4a, frame, mode, derivative):
    """w^H dA v / (w^H v) against (lambda(C + d) - lambda(C - d)) / 2d, mission (alpha 1.76 deg)."""
    ac = rq4a.with_derivative_frame(frame)
    c = FlightCondition.named(ac, "mission")
    s = next(r for r in eigenvalue_sensitivities(ac, c, derivatives=[derivative]).for_mode(mode))
    # the spiral root is strongly curved in C_nbeta (its 1e-4 central difference is 1.4e-4
    # off the tangent): a 1e-5 step keeps the O(d^2) error below 2e-6
    d = 1e-5
    v = ac.derivative_value(derivative)
    lam = [getattr(build_linear_model(ac.with_derivatives({derivative: v + k * d}), c).modes,
                   mode).eigenvalue for k in (1, -1)]
    fd = (lam[0] - lam[1]) / (2 * d)
    # 1e-5 relative (truncation), or 1e-8 1/s per unit C for derivatives that barely move a
    # mode (eigenvalue rounding ~1e-15 1/s over the 1e-5 step is 1e-10)
    assert abs(s.dlambda_dC - fd) <= 1e-5 * abs(fd) + 1e-8, (s.dlambda_dC, fd)


def test_seed_spiral_is_not_determined_by_the_data(seed):
    """Issue 10: the seed spiral's sign is finer than the data; C_nbeta flips it."""
    _, det = seed
    sp = det["spiral"]
    assert not sp.sign_determined
    assert "Cn_beta" in sp.flipped_by
    lo, hi = sp.inverse_tau_range_per_s
    assert lo < 0.0 < hi
    assert sp.eigenvalue.real < 0.0                   # nominally stable, tau ~ 1.97e4 s
    assert -1.0 / sp.eigenvalue.real == pytest.approx(19720.0, rel=1e-3)
    assert "sign not determined by the data" in sp.describe()
    for mode in ("short_period", "phugoid", "roll", "dutch_roll"):
        assert det[mode].sign_determined, det[mode]
        assert det[mode].flipped_by == ()


def test_cn_beta_half_unit_moves_the_seed_spiral_through_neutral(rq4a, seed):
    """C_nbeta = 0.007 +/- 0.0005 (half its last printed digit): tau_S -3485 s or +2316 s."""
    c, _ = seed
    assert rq4a.precision["derivatives.lateral.Cn_beta"] == 0.0005
    taus = [build_linear_model(rq4a.with_derivatives({"Cn_beta": 0.007 + d}), c).modes.spiral.tau_s
            for d in (0.0005, -0.0005)]
    assert taus[0] == pytest.approx(-3485.0, abs=1.0)
    assert taus[1] == pytest.approx(2316.0, abs=1.0)


def test_corners_are_exact_model_evaluations(rq4a, seed):
    """The corner towards neutral: every derivative at +/- h by the sign of d Re lambda/dC."""
    c, det = seed
    rows = [r for r in det.sensitivities.for_mode("spiral") if r.precision > 0.0 and r.dlambda_dC.real != 0.0]
    corner = rq4a.with_derivatives({r.derivative: r.value + math.copysign(r.precision, r.dlambda_dC.real)
                                    for r in rows})
    lam = build_linear_model(corner, c).modes.spiral.eigenvalue
    assert lam.real == pytest.approx(max(z.real for z in det["spiral"].corners[0]), rel=1e-9)
    assert det["spiral"].re_range_per_s[1] == pytest.approx(lam.real, rel=1e-9)


def test_mission_spiral_in_both_frames(rq4a):
    """Stability frame: stable nominally, not determined; body-fixed: unstable, and determined."""
    c = FlightCondition.named(rq4a, "mission")
    s = mode_determinacy(rq4a.with_derivative_frame("stability"), c)["spiral"]
    b = mode_determinacy(rq4a.with_derivative_frame("body_fixed"), c)["spiral"]
    assert -1.0 / s.eigenvalue.real == pytest.approx(2.00e4, rel=5e-3)
    assert not s.sign_determined and "Cn_beta" in s.flipped_by
    assert -1.0 / b.eigenvalue.real == pytest.approx(-604.0, abs=0.5)
    # the body-fixed frame's instability (Re lambda = 1.66e-3 1/s) exceeds the whole box's shift
    assert b.sign_determined and b.re_range_per_s[0] > 0.0
    assert b.first_order_shift_per_s < b.eigenvalue.real


def test_zero_precision_determines_every_sign(rq4a, seed):
    c, _ = seed
    exact = __import__("dataclasses").replace(rq4a, precision={})
    det = mode_determinacy(exact, c)
    assert det.undetermined() == ()
    assert det["spiral"].re_range_per_s == (det["spiral"].eigenvalue.real,) * 2


def test_sensitivity_table(rq4a, seed):
    _, det = seed
    df = det.sensitivities.to_pandas()
    assert len(df) == 5 * 31          # five modes x every derivative of the file
    row = df[(df["mode"] == "roll") & (df["derivative"] == "Cl_p")].iloc[0]
    # the roll root is nearly -Cl_p qSb^2/(2 V Ix): normalized sensitivity close to 1
    assert row["normalized_re"] == pytest.approx(1.0, abs=0.05)


def test_linear_json_reports_the_sign_determinacy(capsys):
    assert main(["linear", "--condition", "seed", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["derivative_frame"] == "stability"
    modes = doc["modes"]
    assert modes["spiral"]["sign_determined"] is False
    assert "Cn_beta" in modes["spiral"]["sign_flipped_by"]
    for m in ("short_period", "phugoid", "roll", "dutch_roll"):
        assert modes[m]["sign_determined"] is True and modes[m]["sign_flipped_by"] == []
    assert doc["determinacy"]["modes"]["spiral"]["inverse_tau_range_per_s"][0] < 0.0


@pytest.mark.parametrize("frame, zeta, tau", [("stability", 0.112, 2.0e4), ("body_fixed", 0.1206, -604.0)])
def test_linear_mission_in_both_frames(capsys, frame, zeta, tau):
    assert main(["linear", "--condition", "mission", "--json", "--derivative-frame", frame]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["derivative_frame"] == frame
    assert doc["modes"]["dutch_roll"]["zeta"] == pytest.approx(zeta, abs=5e-4)
    assert doc["modes"]["spiral"]["tau_s"] == pytest.approx(tau, rel=5e-3)


def test_linear_text_says_not_determined(capsys):
    assert main(["linear", "--condition", "seed"]) == 0
    out = capsys.readouterr().out
    line = next(l for l in out.splitlines() if l.startswith("spiral"))
    assert "sign not determined by the data" in line
    assert "flipped by Cn_beta" in out


def test_a_corner_without_a_level_trim_falls_back_to_first_order(rq4a):
    """Elevator limit 1e-6 rad beyond the trim's need: the corners (C_mde moved by 0.0005, the
    elevator by ~1e-5 rad) cannot trim; their eigenvalues are the first-order estimate."""
    import dataclasses
    c = FlightCondition.named(rq4a, "mission")
    de = abs(build_linear_model(rq4a, c).trim.elevator_rad)
    tight = dataclasses.replace(rq4a, controls=dataclasses.replace(rq4a.controls,
                                                                   elevator_limit_rad=de + 1e-6))
    det = mode_determinacy(tight, c)
    sp = det["short_period"]
    assert not sp.corners_exact
    first_order = {sp.eigenvalue.real + k * sp.first_order_shift_per_s for k in (1, -1)}
    corner_re = [max(z.real for z in corner) for corner in sp.corners]
    assert any(min(abs(x - f) for f in first_order) < 1e-15 for x in corner_re), corner_re
    assert sp.sign_determined


@pytest.mark.parametrize("condition", ["seed", "mission"])
def test_sign_flipped_by_lists_every_derivative_that_flips_it_alone(rq4a, condition):
    """Issue 22: ``sign_flipped_by`` stopped at C_nbeta, while C_lbeta, C_nr and CnT_beta each flip
    the seed spiral alone too. Every derivative in the list, moved alone by its printed precision
    towards neutral, changes the sign of the spiral root (exact re-trim); no other does."""
    from rq4verify.linear.determinacy import _build, _mode_roots, _state_matrix

    c = FlightCondition.named(rq4a, condition)
    det = mode_determinacy(rq4a, c)
    sp = det["spiral"]
    assert set(sp.flipped_by) == {"Cn_beta", "Cl_beta", "Cn_r", "CnT_beta"}
    lam = sp.eigenvalue
    nominal = np.linalg.eigvals(_state_matrix(_build(rq4a, c, False), "lateral"))
    toward = 1.0 if lam.real < 0.0 else -1.0
    for row in det.sensitivities.for_mode("spiral"):
        if row.precision == 0.0 or row.dlambda_dC.real == 0.0:
            continue
        moved = rq4a.with_parameters({row.derivative: row.value + toward * math.copysign(
            row.precision, row.dlambda_dC.real)})
        roots = _mode_roots(lam, nominal, np.linalg.eigvals(_state_matrix(_build(moved, c, False), "lateral")))
        flips = max(z.real for z in roots) * lam.real <= 0.0
        assert flips == (row.name in sp.flipped_by), (row.name, roots, lam)


def test_a_neutral_range_reads_in_words():
    """Issue 22: Ixx = 1e300 printed '1/tau in [-0, -0] 1/s, i.e. ;' (the loader refuses such a file
    now; the text says what a neutral range is all the same)."""
    from rq4verify.linear.determinacy import ModeDeterminacy

    d = ModeDeterminacy("spiral", complex(-0.0, 0.0), False, (), 0.0, (-0.0, 0.0), ((0j,), (0j,)))
    text = d.describe()
    assert "i.e. neutral (1/tau = 0)" in text and "flipped by no single derivative" in text
    assert "i.e. ;" not in text
