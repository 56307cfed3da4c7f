"""Stability augmentation on the analytic model: margins in closed form, the closed loop, the
design and its targets, goals out of reach reported (linear/sas.py, linear/sas_design.py,
linear/margins.py)."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from rq4verify.linear.aircraft_data import DataFileError, parse_aircraft
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.flying_qualities import flying_qualities
from rq4verify.linear.margins import analytic_margins, loop_margins, wrap_deg
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.sas import (DEFAULT_ACTUATOR_TIME_CONSTANT_S, LOOP_KINDS, SasDesign, SasLoop,
                                  closed_loop_model, damping_sign, rate_effectiveness)
from rq4verify.linear.sas_design import (SasTargets, closed_loop_flying_qualities, design_sas,
                                         level1_check)

from data_file_edits import RQ4A_DOC  # tests/linear/data_file_edits.py


# --------------------------------------------------------------------------- margins, closed form
def test_margins_second_order_integrator():
    """L = 1/(s (s + 1)): |L| = 1 at w = sqrt((sqrt(5) - 1)/2) = 0.78615, PM = 90 - atan(w) = 51.827 deg;
    the phase never reaches -180 deg: no gain margin."""
    L = lambda w: 1.0 / ((1j * w) * (1j * w + 1.0))  # noqa: E731
    m = analytic_margins(L, 1e-3, 1e3)
    wc = math.sqrt((math.sqrt(5.0) - 1.0) / 2.0)
    assert m.crossover_omega_rad_s == pytest.approx(wc, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(90.0 - math.degrees(math.atan(wc)), abs=1e-7)
    assert m.gain_margin_db is None


@pytest.mark.parametrize("k", [1.0, 2.0, 4.0])
def test_margins_third_order_lag(k):
    """L = k/(s + 1)^3: arg L = -180 deg at w = sqrt(3) where |L| = k/8: GM = 20 log10(8/k) dB."""
    L = lambda w: k / (1j * w + 1.0) ** 3  # noqa: E731
    m = analytic_margins(L, 1e-3, 1e3)
    assert m.gain_margin_omega_rad_s == pytest.approx(math.sqrt(3.0), rel=1e-9)
    assert m.gain_margin_db == pytest.approx(20.0 * math.log10(8.0 / k), abs=1e-8)


def test_margins_from_samples_interpolate():
    """The sampled version (no refinement) brackets the exact crossover between lines."""
    L = lambda w: 1.0 / ((1j * w) * (1j * w + 1.0))  # noqa: E731
    w = np.geomspace(0.1, 10, 60)
    m = loop_margins(w, L(w))
    exact = analytic_margins(L, 0.1, 10)
    assert m.crossover_omega_rad_s == pytest.approx(exact.crossover_omega_rad_s, rel=2e-3)
    assert m.phase_margin_deg == pytest.approx(exact.phase_margin_deg, abs=0.2)


def test_wrap_deg():
    np.testing.assert_allclose(wrap_deg([-180.0, 180.0, 190.0, -190.0, 540.0]), [180, 180, -170, 170, 180])


# --------------------------------------------------------------------------- closed loop, analytic
def test_zero_gains_give_the_open_loop(mission_model):
    """With every gain 0 the closed loop's airframe modes are the open loop's (the actuators
    and the washout only add their own roots)."""
    d = SasDesign(loops=(SasLoop("yaw", 0.0, 8.0), SasLoop("pitch", 0.0)), actuator_time_constant_s=0.05)
    cl = closed_loop_model(mission_model.longitudinal, mission_model.lateral, d)
    for name, m in mission_model.modes.items():
        assert abs(getattr(cl.modes, name).eigenvalue - m.eigenvalue) < 1e-12 * abs(m.eigenvalue) + 1e-15
    r = cl.closed_loop_modes.roots
    assert r["actuator_rudder"] == pytest.approx(-20.0, abs=1e-12)
    assert r["washout_yaw"] == pytest.approx(-1.0 / 8.0, abs=1e-12)


def test_damping_signs_derived_from_the_model(mission_model):
    """Cn_dr > 0 (positive rudder yaws nose right): b_r > 0, the yaw damper feeds -|K| r;
    Cm_de < 0: b_q < 0, the pitch damper feeds +|K| q; Cl_da > 0: the roll damper -|K| p."""
    lat, lon = mission_model.lateral, mission_model.longitudinal
    assert rate_effectiveness(lat, LOOP_KINDS["yaw"]) > 0 and damping_sign(lat, LOOP_KINDS["yaw"]) == -1
    assert rate_effectiveness(lon, LOOP_KINDS["pitch"]) < 0 and damping_sign(lon, LOOP_KINDS["pitch"]) == 1
    assert damping_sign(lat, LOOP_KINDS["roll"]) == -1


def test_flipped_rudder_convention_flips_the_gain(rq4a):
    """The same aircraft with the rudder's sign reversed (Cn_dr, Cl_dr, CY_dr negated) gets the
    opposite yaw gain and the same closed loop: the sign comes from the model, not a rule."""
    lat = dataclasses.replace(rq4a.lateral, Cn_dr=-rq4a.lateral.Cn_dr, Cl_dr=-rq4a.lateral.Cl_dr,
                              CY_dr=-rq4a.lateral.CY_dr)
    flipped = dataclasses.replace(rq4a, lateral=lat)
    cond = FlightCondition.named(rq4a, "seed")
    a = design_sas(build_linear_model(rq4a, cond), loops=("yaw",))
    b = design_sas(build_linear_model(flipped, cond), loops=("yaw",))
    ka, kb = a.design.loop("yaw").gain_rad_per_rad_s, b.design.loop("yaw").gain_rad_per_rad_s
    assert ka < 0 < kb
    assert kb == pytest.approx(-ka, rel=1e-9)
    assert b.closed_loop.modes.dutch_roll.zeta == pytest.approx(a.closed_loop.modes.dutch_roll.zeta, rel=1e-9)


@pytest.mark.parametrize("condition", ["mission", "seed"])
def test_design_meets_its_targets(rq4a, condition):
    """Dutch roll zeta >= 0.4 and zeta wn >= 0.35 rad/s, short period 0.5 <= zeta <= 0.8, both at
    MIL-F-8785C Level 1 closed loop (the mission_model short period is Level 3 open loop)."""
    lm = build_linear_model(rq4a, FlightCondition.named(rq4a, condition))
    res = design_sas(lm)
    assert res.targets_met, [c for c in res.checks if not c.met]
    dr, sp = res.closed_loop.modes.dutch_roll, res.closed_loop.modes.short_period
    assert dr.zeta >= 0.4 and dr.zeta * dr.wn_rad_s >= 0.35
    assert 0.5 <= sp.zeta <= 0.8
    fq = closed_loop_flying_qualities(res.closed_loop)
    assert fq.mode("dutch_roll").level == 1 and fq.mode("short_period").level == 1
    before = flying_qualities(lm)
    if condition == "mission":
        assert before.mode("short_period").level == 3 and before.mode("dutch_roll").level == 2


def test_design_gain_is_the_centre_of_the_feasible_interval(mission_model, mission_design):
    """K = sqrt(K_lo K_hi); just inside the interval the targets hold, just outside they do not."""
    for name in ("yaw", "pitch"):
        lp = mission_design.design.loop(name)
        lo, hi = lp.gain_interval_rad_per_rad_s
        assert lp.gain_rad_per_rad_s ** 2 == pytest.approx(lo * hi, rel=1e-12)
        for k, inside in ((lo * 1.001, True), (lo * 0.999, False), (hi * 0.999, True), (hi * 1.001, False)):
            d = mission_design.design.with_loop(dataclasses.replace(lp, gain_rad_per_rad_s=k))
            cl = closed_loop_model(mission_model.longitudinal, mission_model.lateral, d, mission_model.aircraft, mission_model.trim)
            from rq4verify.linear.sas_design import target_checks
            checks = [c for c in target_checks(cl, mission_design.targets, "B",
                                               mission_design.aircraft_class) if c.loop == name]
            assert all(c.met for c in checks) == inside, (name, k, [c for c in checks if not c.met])


def test_washout_from_the_dutch_roll(mission_model, mission_design):
    """tau_w = 5 / wn_d: phase lead atan(1/5) at wn_d; the corner 75 x above the mission_model spiral."""
    tw = mission_design.design.loop("yaw").washout_time_constant_s
    assert tw == pytest.approx(5.0 / mission_model.modes.dutch_roll.wn_rad_s, rel=1e-12)
    assert (1.0 / tw) / abs(mission_model.modes.spiral.eigenvalue.real) > 5.0


def test_targets_against_level1():
    """The default targets are inside Level 1 in every Category for Class II-L; a zeta wn
    target of 0.2 rad/s is not, in Category A (Table VI: 0.35 rad/s)."""
    for cat in "ABC":
        assert all(c.inside_level1 for c in level1_check(SasTargets(), "II-L", cat))
    low = level1_check(SasTargets(dutch_roll_zeta_wn_min_rad_s=0.2), "II-L", "A")
    bad = [c for c in low if not c.inside_level1]
    assert [c.quantity for c in bad] == ["dutch_roll.zeta_wn_rad_s"] and bad[0].level1_bound == 0.35


def test_bad_loops_and_targets(mission_model):
    with pytest.raises(InputError, match="unknown SAS loop"):
        design_sas(mission_model, loops=("yaw", "spin"))
    with pytest.raises(InputError, match="short_period_zeta_min"):
        SasTargets(short_period_zeta_min=0.9)


def test_actuator_time_constant_in_the_data_file(rq4a):
    doc = copy.deepcopy(RQ4A_DOC)
    doc["controls"]["actuator_time_constant_s"] = 0.08
    ac = parse_aircraft(doc)
    assert ac.controls.actuator_time_constant_s == 0.08
    assert rq4a.controls.actuator_time_constant_s is None
    lm = build_linear_model(ac, FlightCondition.named(ac, "seed"))
    assert design_sas(lm, loops=("pitch",)).design.actuator_time_constant_s == 0.08
    assert design_sas(build_linear_model(rq4a, FlightCondition.named(rq4a, "seed")),
                      loops=("pitch",)).design.actuator_time_constant_s == DEFAULT_ACTUATOR_TIME_CONSTANT_S
    for bad in (-0.1, 0.0, 12.0):
        d = copy.deepcopy(RQ4A_DOC)
        d["controls"]["actuator_time_constant_s"] = bad
        with pytest.raises(DataFileError, match="controls.actuator_time_constant_s"):
            parse_aircraft(d)


def test_delay_lowers_the_phase(mission_model, mission_design):
    """A loop delay T moves the loop's phase by exactly -omega T (exact in frequency)."""
    d = dataclasses.replace(mission_design.design, frame_delay_s=1.0 / 240.0)
    a = closed_loop_model(mission_model.longitudinal, mission_model.lateral, mission_design.design)
    b = closed_loop_model(mission_model.longitudinal, mission_model.lateral, d)
    w = np.array([0.5, 2.0, 7.0])
    ratio = b.loop_frequency_response("pitch", w) / a.loop_frequency_response("pitch", w)
    np.testing.assert_allclose(np.angle(ratio), -w / 240.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(ratio), 1.0, atol=1e-12)


# --------------------------------------------------------------------------- goals out of reach
@pytest.mark.parametrize("name, zeta_best, zwn_best, zwn_no_washout_reaches", [
    ("nt33a", 0.3422, 0.3040, True),     # a washout longer than the spiral allows would reach it
    ("b747", 0.3302, 0.2425, False),     # r -> rudder alone cannot: 0.333 rad/s even with no washout
])
def test_dutch_roll_goals_out_of_reach_are_reported_not_failed(name, zeta_best, zwn_best,
                                                              zwn_no_washout_reaches):
    """NT-33A and 747 FC9: no yaw-damper gain reaches zeta_d >= 0.4 or zeta_d wn_d >= 0.35 rad/s
    with the requirements met. The design says so (best value on the locus, its gain, the
    bounds with the longest washout the spiral allows and with none), keeps Level 1 and
    the structural conditions, and the job leaves exactly those two goals out of its checks."""
    from rq4verify.compare.verdicts.sas import design_checks as _design_checks
    from rq4verify.linear.aircraft_data import load_aircraft
    ac = load_aircraft(name)
    lm = build_linear_model(ac, FlightCondition.named(ac, ac.default_condition))
    res = design_sas(lm, ("yaw",))
    ld = res.loops["yaw"]
    assert not ld.targets_met and ld.requirements_met
    short = {(g.quantity, g.kind): g for g in ld.goal_shortfalls}
    assert set(short) == {("dutch_roll.zeta", "min"), ("dutch_roll.zeta_wn_rad_s", "min")}
    # the best values are the locus's own maxima (grid, refined between grid points) and short of the goal
    br = ld.branch[1:]
    z_grid = np.max(-br.real / np.abs(br))
    zwn_grid = np.max(-br.real)
    gz, gw = short[("dutch_roll.zeta", "min")], short[("dutch_roll.zeta_wn_rad_s", "min")]
    assert gz.best.value == pytest.approx(zeta_best, abs=5e-5) and z_grid <= gz.best.value + 1e-12
    assert gw.best.value == pytest.approx(zwn_best, abs=5e-5) and zwn_grid <= gw.best.value + 1e-12
    assert gz.best.value < 0.4 and gw.best.value < 0.35
    assert gw.shortfall == pytest.approx(1.0 - gw.best.value / 0.35, rel=1e-12)
    labels = [b.washout_time_constant_s for b in gw.other_bounds]
    assert labels[-1] is None                               # pure rate feedback is the last bound
    assert (gw.other_bounds[-1].value >= 0.35) == zwn_no_washout_reaches
    # the spiral-separation washout (corner 5 |lambda_s|) does not reach it on either aircraft
    assert gw.other_bounds[0].washout_time_constant_s == pytest.approx(
        1.0 / (5.0 * abs(lm.modes.spiral.eigenvalue.real)), rel=1e-9)
    assert gw.other_bounds[0].value < 0.35
    # the design gain: the refined optimum of the worst goal, not a grid point such as K_ref
    assert ld.loop.gain_rad_per_rad_s != ld.reference_gain_rad_per_rad_s
    # level 1 and the structural checks stay checks and pass; the two goals are not checks
    names = {c.name: c for c in _design_checks(res)}
    assert "sas.design.yaw.dutch_roll.zeta.min" not in names
    assert "sas.design.yaw.dutch_roll.zeta_wn_rad_s.min" not in names
    assert names["sas.design.yaw.dutch_roll.level.max"].passed
    assert names["sas.design.yaw.dutch_roll.airframe_participation.min"].passed
    assert all(c.passed for c in names.values())
    assert res.to_dict()["goals_not_reachable"][0]["best"]["value"] == gz.best.value
