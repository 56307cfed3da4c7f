"""The seed report's Tables 4.1-5.16 (UPM ETSIAE, Grupo 04, 2021) against our model.

Tests are named after the report's tables. Where the report is wrong the test
says so in an ``# ERRATA`` comment and asserts our number, so the erratum is
pinned with its explanation. The seed condition is 10,000 ft (3048 m), 320 kt
TAS, ISA: the only condition at which the report's C_Ls and tables hold.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from importlib import resources

import control as ct
import numpy as np
import pytest

from rq4verify.compare import cli
from rq4verify.compare.reference.tables import load_seed_tables, printed_tolerance
from rq4verify.compare.reference.responses import response_at
from rq4verify.compare.reference.seed import (SeedCheck,
                          seed_checks, verdict_counts)
from rq4verify.linear.aircraft_data import parse_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, reference_model
from rq4verify.linear.units import MPS_PER_KT, isa_density_kg_m3

SEED = FlightCondition.from_isa(3048.0, 320.0, name="seed")

#: The values no explanation was found for (each note records the investigation).
EXPECTED_MISMATCHES = {
    ("4.6", "tau_alpha"),        # 4.897e-3 s vs 4.8e-3 (C_Lq-less numerator? truncation?)
    ("4.18", "t_settle_s"),      # zero steady value: no band criterion gives 264 s
    ("4.19", "t_settle_s"),      # ... nor 376 s
    ("5.3", "t_settle_s"),       # ... nor 1.2e5 s (p/da)
    ("5.4", "t_settle_s"),
    ("5.7", "peak"),             # r/da step: -1.02 at 2.4 s is not on our curve
    ("5.7", "t_peak_s"),
    ("5.11", "t_peak_s"),        # beta/dr step: 3.8 s vs 3.457 s
    ("5.11", "t_settle_s"),      # 8.1e4 s vs 7.74e4 s (every other lateral t_s is 7.7e4)
}


@pytest.fixture(scope="module")
def checks() -> dict[tuple[str, str], SeedCheck]:
    return {(c.table, c.quantity): c for c in seed_checks()}


def _table(checks, table):
    return {q: c for (t, q), c in checks.items() if t == table}


# --------------------------------------------------------------------------- transcription
def test_transcription_has_every_cell_once():
    entries = load_seed_tables()
    keys = [(e.table, e.quantity) for e in entries]
    assert len(keys) == len(set(keys)), "duplicate (table, quantity)"
    tables = {e.table for e in entries}
    expected = {f"4.{i}" for i in range(1, 20)} | {f"5.{i}" for i in range(1, 17)}
    assert tables == expected
    kinds = {"tf_factor", "mode", "bode_magnitude", "bode_asymptote", "step", "ramp"}
    assert {e.kind for e in entries} <= kinds
    for e in entries:
        if e.given:
            float(e.printed.lstrip("~"))       # every given cell is a number
        else:
            assert e.printed == "-"
    # spot checks against the OCR text
    by_key = {(e.table, e.quantity): e.printed for e in entries}
    assert by_key[("4.1", "tau_u")] == "-0.29"
    assert by_key[("4.6", "tau_alpha")] == "4.8e-3"
    assert by_key[("5.1", "K")] == "7.27e4"
    assert by_key[("5.1", "tau_S")] == "19730"
    assert by_key[("4.3", "K.below.gain_dB")] == "14.55"
    assert by_key[("4.17", "origin_zero.below.gain_dB")] == "~-37"
    assert by_key[("5.14", "mag_at_inv_tau_R_dB")] == "-1.34"
    assert by_key[("5.11", "t_settle_s")] == "8.1e4"


def test_transcription_is_package_data():
    text = resources.files("rq4verify.compare").joinpath("data/seed_tables.toml").read_text(encoding="utf-8")
    assert len(tomllib.loads(text)["entry"]) == len(load_seed_tables())


@pytest.mark.parametrize("printed, tol", [("5.342", 0.0005), ("-0.29", 0.005), ("4.8e-3", 0.00005),
                                         ("196", 0.5), ("19730", 5.0), ("4210", 5.0), ("0", 0.5),
                                         ("10", 0.5), ("7.7e4", 500.0), ("~-37", 1.0)])
def test_printed_tolerance_is_half_a_unit_of_the_last_digit(printed, tol):
    assert printed_tolerance(printed) == pytest.approx(tol)


def test_response_at_first_order_lag_closed_form():
    # closed form: 1/(tau s + 1), step 1 - exp(-t/tau); ramp to 1 over T
    tau, T = 2.0, 10.0
    g = ct.tf([1.0], [tau, 1.0])
    t = np.array([0.0, 1.0, 5.0, 12.0])
    np.testing.assert_allclose(response_at(g, t, "step"), 1 - np.exp(-t / tau), atol=1e-12)
    ramp = lambda x: (x - tau * (1 - np.exp(-x / tau))) / T
    expected = np.where(t <= T, ramp(t), ramp(t) - ramp(t - T))
    np.testing.assert_allclose(response_at(g, t, "ramp", ramp_time_s=T), expected, atol=1e-12)


# --------------------------------------------------------------------------- verdicts overall
def test_every_given_value_has_a_check(checks):
    given = {(e.table, e.quantity) for e in load_seed_tables() if e.given}
    assert set(checks) == given
    assert all(c.verdict in ("match", "erratum", "mismatch") for c in checks.values())


def test_only_the_investigated_values_stay_mismatch(checks):
    mismatches = {k for k, c in checks.items() if c.verdict == "mismatch"}
    assert mismatches == EXPECTED_MISMATCHES
    for k in mismatches:
        assert len(checks[k].note) > 80, f"{k}: a mismatch must record its investigation"


def test_every_erratum_states_our_number(checks):
    for k, c in checks.items():
        if c.verdict == "erratum":
            assert c.note.startswith("ERRATUM") and any(ch.isdigit() for ch in c.note), k
            assert c.value is not None and math.isfinite(c.value), k


def test_verdict_counts(checks):
    counts = verdict_counts(list(checks.values()))
    assert counts == {"match": 140, "erratum": 58, "mismatch": 9}


# --------------------------------------------------------------------------- chapter 4
def test_table_4_1_u_elevator_factors(checks):
    t = _table(checks, "4.1")
    for q in ("K", "tau_u", "omega_SP", "zeta_SP", "omega_P", "zeta_P"):
        assert t[q].verdict == "match", (q, t[q].note)
    assert t["K"].value == pytest.approx(5.342, abs=5e-4)
    assert t["tau_u"].value == pytest.approx(-0.289, abs=1e-3)   # RHP zero, (tau s + 1) form
    # ERRATA: omega_u = 2.44, xi_u = 0.16 are not the u/de numerator pair; it is
    # 7.73 rad/s, zeta 0.50 (Table 4.2's -42.84 dB at omega_SP needs the correct pair).
    assert t["omega_u"].verdict == "erratum" and t["omega_u"].value == pytest.approx(7.73, abs=0.01)
    assert t["zeta_u"].verdict == "erratum" and t["zeta_u"].value == pytest.approx(0.50, abs=0.01)
    assert "7.726" in t["omega_u"].note and "-42.84" in t["omega_u"].note


@pytest.mark.parametrize("table, quantity, printed", [
    ("4.2", "mag_at_omega_P_dB", 24.94), ("4.2", "mag_at_omega_SP_dB", -42.84),
    ("4.7", "mag_at_omega_P_dB", -10.02), ("4.7", "mag_at_omega_SP_dB", -7.16),
    ("4.13", "mag_at_omega_P_dB", 23.21), ("4.13", "mag_at_omega_SP_dB", -6.67),
    ("4.16", "mag_at_omega_P_dB", 5.58), ("4.16", "mag_at_omega_SP_dB", 10.70),
    ("5.2", "mag_at_omega_DR_dB", 12.93), ("5.6", "mag_at_omega_DR_dB", 12.38),
    ("5.10", "mag_at_omega_DR_dB", 16.83), ("5.14", "mag_at_omega_DR_dB", 15.84)])
def test_tables_4_2_4_7_4_13_4_16_5_x_modal_bode_magnitudes(checks, table, quantity, printed):
    c = checks[(table, quantity)]
    assert c.verdict == "match"
    # 0.01 dB print; 0.006 dB allowed: the resonant peak at omega_P moves 0.005 dB
    # per 1e-5 rad/s of omega_P, which the report's 2-digit omega_P does not fix
    assert c.value == pytest.approx(printed, abs=0.006)


@pytest.mark.parametrize("table, function", [("4.4", "u"), ("4.5", "u"), ("4.9", "alpha"),
                                             ("4.10", "alpha"), ("4.14", "theta"), ("4.15", "theta")])
def test_tables_4_4_to_4_15_settling_time_is_the_2_percent_band_of_y_st(checks, table, function):
    # the criterion that reproduces all six: last exit from |y - y_st| <= 0.02 |y_st|
    c = checks[(table, "t_settle_s")]
    assert c.verdict == "match", c.note
    assert c.value == pytest.approx(float(c.seed_value), abs=0.5)


def test_table_4_4_u_step_peak_is_a_coarse_grid_sample(checks):
    t = _table(checks, "4.4")
    assert t["peak"].verdict == "match"                    # 8.648 vs 8.62, within 0.5 %
    # ERRATA: t_p = 25.5 s is a grid sample; the extreme is 8.648 m/s at 24.40 s,
    # and the report's Mp 61.3 % follows from the sampled 8.617 (ours 61.88 %).
    assert t["t_peak_s"].verdict == "erratum" and t["t_peak_s"].value == pytest.approx(24.40, abs=0.01)
    assert t["Mp_pct"].verdict == "erratum" and t["Mp_pct"].value == pytest.approx(61.88, abs=0.01)
    assert "61.3" in t["Mp_pct"].note
    assert t["steady"].verdict == "match"


@pytest.mark.parametrize("table, t_true", [("4.9", 0.4357), ("4.14", 13.423), ("4.18", 0.2270)])
def test_tables_4_9_4_14_4_18_peak_times_are_grid_samples(checks, table, t_true):
    # ERRATA: the printed (t_p, y_p) lies on our response, off its extreme
    c = checks[(table, "t_peak_s")]
    assert c.verdict == "erratum" and c.value == pytest.approx(t_true, abs=1e-3)
    assert "coarse time grid" in c.note


@pytest.mark.parametrize("table", ["4.5", "4.10", "4.15", "4.19"])
def test_longitudinal_ramp_tables_match_a_fine_grid(checks, table):
    for q, c in _table(checks, table).items():
        if q != "t_settle_s" or table != "4.19":
            assert c.verdict == "match", (q, c.note)


def test_table_4_6_alpha_factors(checks):
    t = _table(checks, "4.6")
    assert [t[q].verdict for q in ("K", "omega_alpha", "zeta_alpha")] == ["match"] * 3
    assert t["tau_alpha"].verdict == "mismatch"            # 4.897e-3 vs 4.8e-3, see note
    assert t["tau_alpha"].value == pytest.approx(4.9e-3, abs=5e-5)


def test_table_4_11_theta_factors(checks):
    t = _table(checks, "4.11")
    assert all(c.verdict == "match" for c in t.values())
    assert t["tau_theta1"].value == pytest.approx(20.35, abs=0.01)


# The asymptotic Bode tables: our whole-function slope/phase around each break.
ASYMPTOTE_ERRATA = {
    # ERRATA (4.3): built with the wrong omega_u = 2.44 and with element slopes in places;
    # true order: phugoid 0.131, RHP zero 3.46, short period 7.39, zero pair 7.73 rad/s,
    # slopes 0, -40, -20, -60, -20 dB/dec, phases 0, -180, -270, -450, -270 deg.
    "4.3": {"phugoid.below.slope_dB_per_dec", "zero_pair.below.slope_dB_per_dec",
            "zero_pair.below.phase_deg", "zero_pair.above.slope_dB_per_dec",
            "zero_pair.above.phase_deg", "zero_real.below.slope_dB_per_dec",
            "zero_real.above.slope_dB_per_dec", "short_period.below.slope_dB_per_dec",
            "short_period.below.phase_deg", "short_period.above.slope_dB_per_dec",
            "short_period.above.phase_deg"},
    # ERRATA (4.8): K < 0 printed with 0 deg; slopes 0, 40, 0, -40, -20 dB/dec.
    "4.8": {"K.below.phase_deg", "K.above.phase_deg", "zero_pair.below.slope_dB_per_dec",
            "zero_pair.above.phase_deg", "phugoid.below.phase_deg",
            "phugoid.above.slope_dB_per_dec", "short_period.below.slope_dB_per_dec",
            "zero_real.below.phase_deg", "zero_real.above.slope_dB_per_dec",
            "zero_real.above.phase_deg"},
}


@pytest.mark.parametrize("table", ["4.3", "4.8", "4.12", "4.17"])
def test_tables_4_3_4_8_4_12_4_17_asymptotes(checks, table):
    t = _table(checks, table)
    assert t, table
    errata = {q for q, c in t.items() if c.verdict == "erratum"}
    assert all(c.verdict in ("match", "erratum") for c in t.values())
    if table in ASYMPTOTE_ERRATA:
        assert errata == ASYMPTOTE_ERRATA[table]
    # the gain rows: 20 log10 |K|
    assert t["K.below.gain_dB"].value == pytest.approx(float(t["K.below.gain_dB"].seed_value), abs=0.01)
    # the first break's 'below' asymptote is the function's low-frequency one
    for q, c in t.items():
        if c.verdict == "erratum":
            assert f"printed {c.seed_value}" in c.note, q


def test_table_4_12_theta_asymptotes_true_sequence(checks):
    t = _table(checks, "4.12")
    # ours: 0 -> +20 (zero 0.049) -> -20 (phugoid) -> 0 (zero 2.29) -> -40 dB/dec (short period)
    assert t["zero_real_1.above.slope_dB_per_dec"].value == 20
    assert t["phugoid.above.slope_dB_per_dec"].value == -20
    assert t["zero_real_2.above.slope_dB_per_dec"].value == 0
    assert t["short_period.above.slope_dB_per_dec"].value == -40
    assert t["short_period.above.phase_deg"].value == -360


def test_table_4_17_q_origin_zero(checks):
    t = _table(checks, "4.17")
    assert t["origin_zero.below.gain_dB"].verdict == "match"   # "~ -37 dB" at 0.01 rad/s
    # ERRATA: an origin zero gives +20 dB/dec, printed 40
    assert t["origin_zero.above.slope_dB_per_dec"].verdict == "erratum"
    assert t["origin_zero.above.slope_dB_per_dec"].value == 20


# --------------------------------------------------------------------------- chapter 5
def test_table_5_1_lateral_modes_and_p_aileron_factors(checks):
    t = _table(checks, "5.1")
    assert all(c.verdict == "match" for c in t.values()), {q: c.note for q, c in t.items()}
    assert t["tau_R"].value == pytest.approx(0.131, abs=5e-4)
    assert t["omega_DR"].value == pytest.approx(0.913, abs=5e-4)
    assert t["zeta_DR"].value == pytest.approx(0.176, abs=5e-4)
    assert t["tau_S"].value == pytest.approx(19730, rel=0.005)


@pytest.mark.parametrize("table, printed", [("5.2", -55.59), ("5.6", -94.79),
                                            ("5.10", -112.77), ("5.14", -79.83)])
def test_tables_5_2_5_6_5_10_5_14_inv_tau_S_column_is_at_omega_tau_S(checks, rq4a, table, printed):
    # ERRATA: the "|G(1/tau_S)|" column is |G(j omega)| at omega = tau_S = 19 730 rad/s
    function = {"5.2": ("p", "aileron"), "5.6": ("r", "aileron"), "5.10": ("beta", "rudder"),
                "5.14": ("r", "rudder")}[table]
    g = reference_model(rq4a, SEED).transfer_function(*function, units="report")
    # 0.025 dB: 0.01 dB print; beta/dr's high-frequency gain is the least certain (-112.79 here)
    assert 20 * math.log10(abs(g(1j * 19730.0))) == pytest.approx(printed, abs=0.025)
    c = checks[(table, "mag_at_inv_tau_S_dB")]
    assert c.verdict == "erratum"
    assert c.value > 0.0                                 # the true |G(j/tau_S)| is large and positive


@pytest.mark.parametrize("table, function, printed", [
    ("5.2", ("p", "aileron"), 11.25), ("5.6", ("r", "aileron"), 1.49),
    ("5.10", ("beta", "rudder"), 6.81), ("5.14", ("r", "rudder"), -1.34)])
def test_tables_5_2_5_6_5_10_5_14_inv_tau_R_column_is_G_at_real_s_tau_R(checks, rq4a, table, function,
                                                                       printed):
    # ERRATA: the "|G(1/tau_R)|" column is |G(s)| at the real point s = tau_R = 0.131
    # (evalfr(G, tauR)): neither 1/tau_R nor the j omega axis. Independent check here:
    lm = reference_model(rq4a, SEED)
    g = lm.transfer_function(*function, units="report")
    tau_R = lm.modes.roll.tau_s                          # 0.13113 s
    # 0.015 dB: 0.01 dB print plus the r/da sensitivity to tau_R's 4th digit (0.1 dB per ms:
    # at the printed 0.131 s r/da gives 1.511 dB)
    assert 20 * math.log10(abs(g(tau_R))) == pytest.approx(printed, abs=0.015)
    c = checks[(table, "mag_at_inv_tau_R_dB")]
    assert c.verdict == "erratum"
    assert c.value != pytest.approx(printed, abs=1.0)     # |G(j/tau_R)| is something else


def test_table_5_3_p_step_peak_misses_the_early_transient(checks):
    t = _table(checks, "5.3")
    # ERRATA: "3.65 deg/s at 182 s" is p(182 s) on a coarse grid; the maximum is
    # 4.17 deg/s at 0.63 s (the ramp table 5.4, 3.72 at 15.55 s, matches).
    assert t["peak"].verdict == "erratum" and t["peak"].value == pytest.approx(4.17, abs=0.01)
    assert t["t_peak_s"].verdict == "erratum" and t["t_peak_s"].value == pytest.approx(0.63, abs=0.01)
    assert _table(checks, "5.4")["peak"].verdict == "match"


def test_tables_5_5_5_9_5_13_lateral_factors(checks):
    for table in ("5.5", "5.9", "5.13"):
        for q, c in _table(checks, table).items():
            assert c.verdict == "match", (table, q, c.note)
    # RHP zeros printed as (-tau s + 1) with tau > 0
    assert checks[("5.5", "tau_r1")].value == pytest.approx(2.923, abs=5e-4)
    assert checks[("5.9", "tau_beta1")].value == pytest.approx(184, abs=0.5)


def test_tables_5_7_5_11_nonminimum_phase_peak_is_the_initial_opposite_extreme(checks):
    assert checks[("5.8", "peak")].value == pytest.approx(-0.198, abs=1e-3)    # ramp: match
    assert checks[("5.8", "peak")].verdict == "match"
    assert checks[("5.12", "peak")].value == pytest.approx(-2.583, abs=1e-3)
    assert checks[("5.11", "peak")].verdict == "match"                          # -3.796 vs -3.78
    # unexplained: -1.02 at 2.4 s is not a point of our response (y(2.4 s) = -0.70)
    r = checks[("5.7", "peak")]
    assert r.verdict == "mismatch" and r.value == pytest.approx(-0.981, abs=1e-3)
    assert "-0.6996" in r.note


@pytest.mark.parametrize("table", ["5.7", "5.8", "5.12", "5.15", "5.16"])
def test_lateral_settling_times_are_the_spiral_2_percent_band(checks, table):
    # tau_S ln 50 = 7.72e4 s: the spiral mode sets every lateral t_s
    c = checks[(table, "t_settle_s")]
    assert c.verdict == "match" and c.value == pytest.approx(7.72e4, rel=0.005)


# --------------------------------------------------------------------------- verified facts
def _variant(**changes):
    doc = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"))
    doc = copy.deepcopy(doc)
    for path, value in changes.items():
        *sections, key = path.split(".")
        t = doc
        for s in sections:
            t = t[s]
        if isinstance(t[key], dict):
            t[key]["value"] = value
        else:
            t[key] = value
    return parse_aircraft(doc)


def test_density_at_10000_ft_reproduces_the_report_C_L(rq4a):
    rho = isa_density_kg_m3(3048.0)
    assert rho == pytest.approx(0.9046, abs=5e-4)
    v = 320.0 * MPS_PER_KT
    cl = rq4a.mass.mass_kg * 9.80665 / (0.5 * rho * v**2 * rq4a.geometry.wing_area_m2)
    assert cl == pytest.approx(0.154, abs=5e-4)          # Table 2.3's C_Ls


@pytest.mark.parametrize("cy_beta, zeta, omega", [(-0.296, 0.176, 0.913), (+0.296, 0.052, 0.885)])
def test_table_2_4_C_Ybeta_sign_fixes_the_dutch_roll(cy_beta, zeta, omega):
    # ERRATA: Table 2.4 prints C_Ybeta = +0.296; only -0.296 gives Table 5.1's Dutch roll
    lm = reference_model(_variant(**{"derivatives.lateral.CY_beta": cy_beta}), SEED)
    assert lm.modes.dutch_roll.zeta == pytest.approx(zeta, abs=1e-3)
    assert lm.modes.dutch_roll.wn_rad_s == pytest.approx(omega, abs=1e-3)


def test_at_10000_m_the_modes_are_very_different(rq4a):
    # ERRATA: Table 2.3's h_s = 10 000 m. With the same C_L = 0.154 the modes at
    # 10 000 m are nothing like Tables 4.1/5.1; level flight there needs C_L = 0.337.
    mission = FlightCondition.named(rq4a, "mission")
    m = reference_model(rq4a, mission).modes
    assert m.short_period.wn_rad_s == pytest.approx(4.94, abs=0.01)
    assert m.short_period.zeta == pytest.approx(0.181, abs=1e-3)
    assert m.roll.tau_s == pytest.approx(0.287, abs=1e-3)
    assert m.dutch_roll.wn_rad_s == pytest.approx(0.612, abs=2e-3)
    assert build_linear_model(rq4a, mission).trim.CL == pytest.approx(0.337, abs=2e-3)


# --------------------------------------------------------------------------- CLI
@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_cli_seed_json(capsys):
    assert cli.main(["seed", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 207
    assert set(rows[0]) == {"table", "quantity", "seed_value", "value", "unit", "verdict", "note"}
    assert {r["verdict"] for r in rows} == {"match", "erratum", "mismatch"}


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_cli_seed_table(capsys):
    assert cli.main(["seed", "--no-notes", "--verdict", "mismatch"]) == 0
    out = capsys.readouterr().out
    assert "tau_alpha" in out and "207 values: 140 match, 58 erratum, 9 mismatch" in out
