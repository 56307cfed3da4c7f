"""MIL-F-8785C flying-qualities levels (linear/flying_qualities.py) against hand-computed criteria.

Every expected level is worked out here from the model's own modes with the boundary
arithmetic of the specification written out (Table IV, Figure 2, Table VI, ...), so the
tests hold whichever derivative frame the model uses; the issue's levels (mission: short
period Level 3, Dutch roll Level 2; seed: Level 2 and Level 1, Class II, Category B) are
asserted on top.
"""

import dataclasses
import json
import math

import numpy as np
import pytest

from rq4verify.compare.cli import main
from rq4verify.linear.aircraft_data import parse_aircraft
from rq4verify.linear.errors import DataFileError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.flying_qualities import (WORSE_THAN_LEVEL_3, AircraftClass, FlyingQualityInputs,
                                               assess, default_criteria, dutch_roll_phi_beta,
                                               flying_qualities, model_inputs, n_alpha_g_per_rad,
                                               resolve_class)
from rq4verify.linear.model import build_linear_model, dimensional_derivatives

G0 = 9.80665
CLASS_II = AircraftClass("II-L", "test", "")


@pytest.fixture(scope="module")
def models(rq4a):
    return {name: build_linear_model(rq4a, FlightCondition.named(rq4a, name)) for name in ("mission", "seed")}


# --- hand-written boundary arithmetic, Category B ---------------------------------------------


def table_iv_level_category_b(zeta):
    """8785C Table IV, Category B: L1 0.30..2.00, L2 0.20..2.00, L3 >= 0.15."""
    if 0.30 <= zeta <= 2.00:
        return 1
    if 0.20 <= zeta <= 2.00:
        return 2
    return 3 if zeta >= 0.15 else 4


def figure_2_level(cap):
    """8785C Figure 2 (Category B): L1 0.085..3.6, L2 0.038..10, L3 >= 0.038 [1/(g s^2)]."""
    if 0.085 <= cap <= 3.6:
        return 1
    if 0.038 <= cap <= 10.0:
        return 2
    return 3 if cap >= 0.038 else 4


def table_vi_level_category_b(zeta, wn):
    """8785C Table VI, Category B, any class but III, wn^2 |phi/beta| <= 20:
    L1 zeta >= max(0.08, 0.15/wn), wn >= 0.4; L2 zeta >= max(0.02, 0.05/wn), wn >= 0.4;
    L3 zeta >= 0, wn >= 0.4 (the larger zeta governs)."""
    if wn >= 0.4 and zeta >= max(0.08, 0.15 / wn):
        return 1
    if wn >= 0.4 and zeta >= max(0.02, 0.05 / wn):
        return 2
    return 3 if wn >= 0.4 and zeta >= 0.0 else 4


def n_alpha_by_hand(aircraft, lm):
    """8785C 6.2.5 n/alpha of the constant-speed (alpha, q) equations, solved by hand.

    Steady state of the alpha and q rows of linear.model (Stevens & Lewis eq. 2.5-19 at
    constant V, level flight) after an elevator step:
        0 = -(T cos(alpha+eps) + L_alpha) alpha + (m V - L_q) q - L_de de
        0 = M_alpha alpha + M_q q + M_de de
    eliminating de = -(M_alpha alpha + M_q q)/M_de:
        q/alpha = [T cos + L_alpha - L_de M_alpha/M_de] / [m V - L_q + L_de M_q/M_de]
    and n/alpha = (V/g) q/alpha (n_z = V (q - alpha')/g, alpha' = 0).
    """
    t, c = lm.trim, lm.condition
    d = dimensional_derivatives(aircraft, t).values
    m, V, g = aircraft.mass.mass_kg, c.speed_mps, c.gravity_mps2
    tc = t.thrust_N * math.cos(t.alpha_rad + aircraft.propulsion.thrust_angle_rad)
    num = tc + d["L_alpha"] - d["L_de"] * d["M_alpha"] / d["M_de"]
    den = m * V - d["L_q"] + d["L_de"] * d["M_q"] / d["M_de"]
    return V / g * num / den


# --- the levels -------------------------------------------------------------------


@pytest.mark.parametrize("name, sp_level, dr_level", [("mission", 3, 2), ("seed", 2, 1)])
def test_levels_at_the_two_conditions(rq4a, models, name, sp_level, dr_level):
    lm = models[name]
    fq = flying_qualities(lm, "B")
    assert fq.aircraft_class.name == "II-L" and fq.category == "B"
    sp, dr = lm.modes.short_period, lm.modes.dutch_roll
    # short period: the worse of Table IV (zeta) and Figure 2 (CAP)
    n_alpha = n_alpha_by_hand(rq4a, lm)
    cap = sp.wn_rad_s ** 2 / n_alpha
    expected_sp = max(table_iv_level_category_b(sp.zeta), figure_2_level(cap))
    # Dutch roll: Table VI; the |phi/beta| rule must not apply (checked here)
    phi_beta = dutch_roll_phi_beta(lm.lateral, dr.eigenvalue)
    assert dr.wn_rad_s ** 2 * phi_beta < 20.0
    expected_dr = table_vi_level_category_b(dr.zeta, dr.wn_rad_s)
    levels = fq.levels()
    assert (levels["short_period"], levels["dutch_roll"]) == (expected_sp, expected_dr)
    assert (expected_sp, expected_dr) == (sp_level, dr_level)   # the levels
    m = fq.mode("short_period")
    assert m.values()["cap_per_g_s2"] == pytest.approx(cap, rel=1e-10)
    assert m.values()["n_alpha_g_per_rad"] == pytest.approx(n_alpha, rel=1e-10)
    assert m.paragraph == "3.2.2.1.2"   # the damping ratio decides, CAP is Level 1
    assert figure_2_level(cap) == 1
    d = fq.mode("dutch_roll")
    assert d.values()["zeta_wn_rad_s"] == pytest.approx(dr.zeta * dr.wn_rad_s, rel=1e-12)
    assert d.boundaries()["level1"]["zeta_required"] == pytest.approx(max(0.08, 0.15 / dr.wn_rad_s))
    assert d.paragraph == "3.3.1.1"


def test_mission_dutch_roll_is_level_2_by_zeta_wn(models):
    """The issue: mission zeta wn about 0.07 < 0.15 (Level 1) but >= 0.05 (Level 2)."""
    dr = models["mission"].modes.dutch_roll
    assert 0.05 <= dr.zeta * dr.wn_rad_s < 0.15
    assert dr.zeta < 0.15 / dr.wn_rad_s   # the zeta wn term governs, not zeta_min = 0.08
    gov = flying_qualities(models["mission"]).mode("dutch_roll").governing
    assert gov.startswith("Level 1 needs zeta >= ")


def test_mission_short_period_is_level_3_by_zeta(models):
    """The issue: mission zeta_sp 0.18, between the Level 3 (0.15) and Level 2 (0.20) minima."""
    sp = models["mission"].modes.short_period
    assert 0.15 <= sp.zeta < 0.20
    fq = flying_qualities(models["mission"])
    assert fq.mode("short_period").governing == f"Level 2 needs zeta >= 0.2 (zeta = {sp.zeta:.4g})"
    # 10,000 m is above 20,000 ft: Table IV's footnote (Level 3 minimum may be reduced) is noted
    notes = fq.mode("short_period").criterion("damping").notes
    assert any("20,000 feet" in n for n in notes)


@pytest.mark.parametrize("name", ["mission", "seed"])
def test_other_modes_by_hand(models, name):
    lm = models[name]
    fq = flying_qualities(lm, "B")
    ph, roll, spiral = lm.modes.phugoid, lm.modes.roll, lm.modes.spiral
    # 3.2.1.2: zeta_p >= 0.04 Level 1
    assert fq.levels()["phugoid"] == (1 if ph.zeta >= 0.04 else 2 if ph.zeta >= 0 else None)
    # Table VII, Category B: tau_R <= 1.4 s Level 1
    assert fq.levels()["roll"] == (1 if 0 < roll.tau_s <= 1.4 else 2 if 0 < roll.tau_s <= 3.0 else None)
    # Table VIII, Category B: convergent, or T2 = ln 2 |tau| >= 20 s, Level 1
    t2 = math.inf if spiral.tau_s > 0 else math.log(2) * abs(spiral.tau_s)
    assert fq.levels()["spiral"] == (1 if t2 >= 20.0 else None)


# --- n/alpha -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["mission", "seed"])
def test_n_alpha_is_the_constant_speed_steady_state(rq4a, models, name):
    lm = models[name]
    c = lm.condition
    got = n_alpha_g_per_rad(lm.longitudinal, c.speed_mps, c.gravity_mps2)
    assert got == pytest.approx(n_alpha_by_hand(rq4a, lm), rel=1e-10)
    # the usual approximation q S C_Lalpha / W neglects the elevator's own (down) lift, which
    # subtracts from the steady pull-up: it is larger than the 6.2.5 value
    approx = c.dynamic_pressure_Pa * rq4a.geometry.wing_area_m2 * rq4a.longitudinal.CL_alpha / (
        rq4a.mass.mass_kg * c.gravity_mps2)
    inp = model_inputs(lm)
    assert inp.n_alpha_lift_slope_g_per_rad == pytest.approx(approx, rel=1e-12)
    assert rq4a.longitudinal.CL_de > 0 and approx > got


def test_n_alpha_of_a_textbook_two_state_model():
    """Closed form: alpha' = Z_a alpha + q + Z_d de, q' = M_a alpha + M_q q + M_d de.

    Steady state: q/alpha = -Z_a + Z_d M_a / M_d ... solved here by hand, n/alpha = V/g q/alpha.
    """
    import control as ct
    Za, Zd, Ma, Mq, Md, V = -1.2, -0.1, -8.0, -2.0, -12.0, 100.0
    A = np.array([[Za, 1.0], [Ma, Mq]])
    B = np.array([[Zd], [Md]])
    sys = ct.ss(A, B, np.eye(2), np.zeros((2, 1)), states=["alpha", "q"], inputs=["elevator"],
                outputs=["alpha", "q"])
    # 0 = Za a + q + Zd d, 0 = Ma a + Mq q + Md d -> d = -(Ma a + Mq q)/Md
    # 0 = Za a + q - Zd (Ma a + Mq q)/Md -> q (1 - Zd Mq/Md) = -(Za - Zd Ma/Md) a
    q_per_alpha = -(Za - Zd * Ma / Md) / (1.0 - Zd * Mq / Md)
    assert n_alpha_g_per_rad(sys, V, G0) == pytest.approx(V / G0 * q_per_alpha, rel=1e-12)


# --- boundaries on synthetic inputs --------------------------------------------------------


def _inputs(**kw):
    base = dict(altitude_m=3000.0, speed_mps=150.0, gravity_mps2=G0, short_period_wn_rad_s=3.0,
                short_period_zeta=0.5, n_alpha_g_per_rad=20.0, phugoid_wn_rad_s=0.1, phugoid_zeta=0.1,
                dutch_roll_wn_rad_s=1.0, dutch_roll_zeta=0.3, dutch_roll_phi_beta=1.0, roll_tau_s=0.5,
                spiral_tau_s=100.0)
    base.update(kw)
    return FlyingQualityInputs(**base)


def _level(mode, category="B", cls="II-L", **kw):
    return assess(_inputs(**kw), AircraftClass(cls, "test", ""), category).mode(mode).level


@pytest.mark.parametrize("zeta, level", [(0.30, 1), (0.2999, 2), (2.0, 1), (2.01, 3), (0.20, 2),
                                         (0.1999, 3), (0.15, 3), (0.1499, 4), (-0.1, 4)])
def test_short_period_damping_boundaries_category_b(zeta, level):
    # wn 3, n/alpha 20: CAP 0.45, Level 1 of Figure 2: the damping decides
    assert _level("short_period", short_period_zeta=zeta) == level


@pytest.mark.parametrize("cap, level", [(0.085, 1), (0.08, 2), (0.038, 2), (0.037, 4), (3.6, 1),
                                        (3.7, 2), (10.0, 2), (10.5, 3)])
def test_short_period_cap_boundaries_category_b(cap, level):
    wn = 3.0
    assert _level("short_period", n_alpha_g_per_rad=wn * wn / cap) == level


def test_short_period_category_a_frequency_floor():
    # Figure 1: Level 1 needs wn >= 1.0 rad/s besides CAP 0.28..3.6; wn 0.9 with CAP 0.81: Level 2
    assert _level("short_period", "A", short_period_wn_rad_s=0.9, n_alpha_g_per_rad=1.0) == 2
    # Table IV, Category A: zeta 0.32 is below the 0.35 minimum: Level 2 (Category B: Level 1)
    assert _level("short_period", "A", short_period_zeta=0.32) == 2
    assert _level("short_period", "B", short_period_zeta=0.32) == 1


def test_short_period_category_c_n_alpha_floor_depends_on_class():
    # Figure 3: Level 1 n/alpha floor 2.0 g/rad (II-L) vs 2.7 (II-C, figure-read); wn 1.5, n/alpha 2.4
    kw = dict(short_period_wn_rad_s=1.5, n_alpha_g_per_rad=2.4, short_period_zeta=0.5)
    assert _level("short_period", "C", "II-L", **kw) == 1
    assert _level("short_period", "C", "II-C", **kw) == 2


@pytest.mark.parametrize("zeta, level", [(0.04, 1), (0.039, 2), (0.0, 2), (-0.01, 3), (-0.2, 4)])
def test_phugoid_boundaries(zeta, level):
    # unstable: T2 = ln 2 / (-zeta wn): zeta -0.01, wn 0.1 -> 693 s >= 55 (Level 3);
    # zeta -0.2 -> 34.7 s < 55 (worse than Level 3)
    assert _level("phugoid", phugoid_zeta=zeta, phugoid_wn_rad_s=0.1) == level


def test_dutch_roll_larger_zeta_governs():
    # wn 0.5: Level 1 needs zeta >= max(0.08, 0.15/0.5 = 0.30)
    assert _level("dutch_roll", dutch_roll_wn_rad_s=0.5, dutch_roll_zeta=0.30) == 1
    assert _level("dutch_roll", dutch_roll_wn_rad_s=0.5, dutch_roll_zeta=0.29) == 2
    # wn 3: zeta_min 0.08 governs (0.15/3 = 0.05)
    assert _level("dutch_roll", dutch_roll_wn_rad_s=3.0, dutch_roll_zeta=0.08) == 1
    assert _level("dutch_roll", dutch_roll_wn_rad_s=3.0, dutch_roll_zeta=0.079) == 2
    # wn below 0.4 fails every level
    assert _level("dutch_roll", dutch_roll_wn_rad_s=0.39, dutch_roll_zeta=0.9) == WORSE_THAN_LEVEL_3
    # Level 3: zeta >= 0
    assert _level("dutch_roll", dutch_roll_wn_rad_s=1.0, dutch_roll_zeta=0.0) == 3
    assert _level("dutch_roll", dutch_roll_wn_rad_s=1.0, dutch_roll_zeta=-0.01) == WORSE_THAN_LEVEL_3


def test_dutch_roll_phi_beta_rule():
    # wn 1, |phi/beta| 30: wn^2 |phi/beta| = 30 > 20, so the zeta wn minima rise by
    # 0.014 x 10 = 0.14 (Level 1 -> 0.29) and 0.009 x 10 = 0.09 (Level 2 -> 0.14)
    kw = dict(dutch_roll_wn_rad_s=1.0, dutch_roll_phi_beta=30.0)
    # (the sums are not exact in binary: test either side of each boundary)
    assert _level("dutch_roll", dutch_roll_zeta=0.2901, **kw) == 1
    assert _level("dutch_roll", dutch_roll_zeta=0.2899, **kw) == 2
    assert _level("dutch_roll", dutch_roll_zeta=0.1401, **kw) == 2
    assert _level("dutch_roll", dutch_roll_zeta=0.1399, **kw) == 3
    b = assess(_inputs(dutch_roll_zeta=0.28, **kw), CLASS_II).mode("dutch_roll").boundaries()
    assert b["level1"]["zeta_wn_min_rad_s"] == pytest.approx(0.29)
    assert b["level3"]["zeta_required"] == pytest.approx(0.005 * 10.0)   # Level 3: 0 + 0.005 x 10


def test_dutch_roll_class_iii_cap():
    # wn 0.5, |phi/beta| 200: x = 50, Level 1 zeta wn min 0.15 + 0.014 x 30 = 0.57, /0.5 = 1.14,
    # but at most 0.7 for Class III; Level 2: (0.05 + 0.009 x 30)/0.5 = 0.64
    kw = dict(dutch_roll_wn_rad_s=0.5, dutch_roll_phi_beta=200.0, dutch_roll_zeta=0.75)
    assert _level("dutch_roll", cls="III", **kw) == 1
    assert _level("dutch_roll", cls="II-L", **kw) == 2


@pytest.mark.parametrize("category, cls, tau, level", [
    ("B", "II-L", 1.4, 1), ("B", "II-L", 1.41, 2), ("B", "II-L", 3.0, 2), ("B", "II-L", 10.0, 3),
    ("B", "II-L", 10.5, 4), ("C", "I", 1.2, 2), ("C", "II-L", 1.2, 1), ("A", "IV", 1.0, 1),
    ("A", "III", 1.5, 2), ("B", "II-L", -2.0, 4)])
def test_roll_mode_table_vii(category, cls, tau, level):
    assert _level("roll", category, cls, roll_tau_s=tau) == level


@pytest.mark.parametrize("category, tau, level", [
    ("B", 5000.0, 1), ("B", -20.0 / math.log(2), 1), ("B", -19.0 / math.log(2), 2),
    ("B", -10.0, 3), ("B", -5.0, 4), ("A", -12.0 / math.log(2), 1), ("C", -11.0 / math.log(2), 2)])
def test_spiral_table_viii(category, tau, level):
    # T2 = ln 2 |tau| for a divergent root: tau -10 s -> 6.93 s (Level 3 >= 4 s, Level 2 needs 8 s)
    assert _level("spiral", category, spiral_tau_s=tau) == level


def test_absent_mode_is_not_assessed():
    fq = assess(_inputs(short_period_wn_rad_s=None, short_period_zeta=None), CLASS_II)
    m = fq.mode("short_period")
    assert m.level is None and m.level_text == "not assessed"
    assert fq.to_dict()["modes"]["short_period"]["level"] is None


def test_identified_modes_replace_the_model_values(models):
    from rq4verify.linear.modes import Mode
    inp = model_inputs(models["mission"])
    lam = complex(-0.3 * 5.0, 5.0 * math.sqrt(1 - 0.09))
    ident = inp.with_modes({"short_period": Mode.from_eigenvalue("short_period", lam)}, "identified")
    assert ident.short_period_zeta == pytest.approx(0.3) and ident.source == "identified"
    assert ident.n_alpha_g_per_rad == inp.n_alpha_g_per_rad
    assert assess(ident, CLASS_II).levels()["short_period"] == 1


# --- class and data file -------------------------------------------------------------------


@pytest.mark.parametrize("mass_kg, name", [(9375.0, "II-L"), (5000.0, "I"), (5443.0, "I"),
                                           (5444.0, "II-L"), (50000.0, "III")])
def test_default_class_from_weight(rq4a, mass_kg, name):
    # 12,000 lb = 5,443.1 kg; 100,000 lb = 45,359.2 kg
    ac = dataclasses.replace(rq4a, flying_qualities_class=None,
                             mass=dataclasses.replace(rq4a.mass, mass_kg=mass_kg))
    cls = resolve_class(ac)
    assert cls.name == name and cls.source == "default from weight"
    assert "not in MIL-F-8785C" in cls.reason


def test_class_from_the_data_file(rq4a):
    cls = resolve_class(rq4a)
    assert cls.name == "II-L" and cls.source == "data file" and "1.3" in cls.reason


def _doc_with_class(value):
    import tomllib
    from importlib import resources
    doc = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text())
    doc["flying_qualities"] = {"class": value}
    return doc


def test_bare_class_ii_is_land_based():
    ac = parse_aircraft(_doc_with_class("II"))
    cls = resolve_class(ac)
    assert cls.name == "II-L" and "II-C" in cls.reason


@pytest.mark.parametrize("value", ["V", "ii", 2, {"value": "X"}])
def test_bad_class_names_the_field(value):
    with pytest.raises(DataFileError, match=r"flying_qualities\.class"):
        parse_aircraft(_doc_with_class(value))


# --- the criteria file -------------------------------------------------------------------


def test_criteria_file_rows_are_sourced_and_nested():
    crit = default_criteria()
    assert crit.standard == "MIL-F-8785C"
    for key, c in crit.criteria.items():
        assert c.paragraph.startswith("3.") and "8785C" in c.reference, key
        for row in c.rows:
            assert row.source, (key, row)
            # a level's minimum is never below the next level's, its maximum never above
            for lo, hi in ((1, 2), (2, 3)):
                a, b = row.levels.get(lo, {}), row.levels.get(hi, {})
                for k in set(a) & set(b):
                    if k.startswith(("zeta_min", "wn_min", "cap_min", "n_alpha_min", "time_to")):
                        assert a[k] >= b[k], (key, k)
                    else:
                        assert a[k] <= b[k], (key, k)


def test_every_category_and_class_has_a_complete_table():
    crit = default_criteria()
    for cat in "ABC":
        for cls in ("I", "II-L", "II-C", "III", "IV"):
            for key in ("short_period_damping", "short_period_frequency", "roll", "spiral", "phugoid"):
                rows = crit[key].rows_for(cat, cls)
                assert len(rows) == 1, (key, cat, cls)
                assert set(rows[0].levels) == {1, 2, 3}, (key, cat, cls)
            levels = {lvl for r in crit["dutch_roll"].rows_for(cat, cls) for lvl in r.levels}
            assert levels == {1, 2, 3}, ("dutch_roll", cat, cls)


# --- command line --------------------------------------------------------------------------


def test_linear_json_has_flying_qualities(capsys):
    assert main(["linear", "--condition", "mission", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    fq = doc["flying_qualities"]
    assert fq["class"] == "II-L" and fq["category"] == "B"
    for mode in ("short_period", "phugoid", "dutch_roll", "roll", "spiral"):
        m = fq["modes"][mode]
        assert m["level"] in (1, 2, 3, 4) and m["paragraph"] and m["values"] and m["boundaries"]
    assert fq["modes"]["short_period"]["level"] == 3 and fq["modes"]["dutch_roll"]["level"] == 2
    assert fq["modes"]["short_period"]["boundaries"]["level1"] == {
        "zeta_min": 0.30, "zeta_max": 2.0, "cap_min_per_g_s2": 0.085, "cap_max_per_g_s2": 3.6}


def test_linear_category_option(capsys):
    assert main(["linear", "--condition", "seed", "--category", "a", "--json"]) == 0
    fq = json.loads(capsys.readouterr().out)["flying_qualities"]
    # Category A, Class II: Dutch roll Level 1 needs zeta wn >= 0.35 (seed 0.16): Level 2
    assert fq["category"] == "A" and fq["modes"]["dutch_roll"]["level"] == 2
    with pytest.raises(SystemExit) as exc:
        main(["linear", "--category", "D"])
    assert exc.value.code == 2


def test_linear_text_table(capsys):
    assert main(["linear", "--condition", "seed"]) == 0
    out = capsys.readouterr().out
    assert "flying qualities (MIL-F-8785C, class II-L (data file), category B" in out
    assert "short_period  Level 2" in out and "dutch_roll    Level 1" in out
