"""The data-consistency audit, on the RQ-4A file and on edited copies.

The RQ-4A numbers are recomputed here from the data file's own values
(m = 9375 kg, S = 48.68 m^2, U = 320 kt, C_L = 0.154) and checked against
shared/notes/seed-findings.md: implied density 0.905 kg/m^3 = ISA at
~10,000 ft, level flight at 10,000 m needs C_L = 0.337, roll tau 0.131 s at
the implied density (report Table 5.1: 0.131 s).
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
import tomllib
from importlib import resources

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rq4verify.linear.audit import (
    SEVERITIES, AuditFinding, audit_aircraft, find, implied_density_kg_m3, level_flight_CL,
    roll_time_constant_s, summarize)
from rq4verify.linear import units
from rq4verify.linear.aircraft_data import DataFileError, parse_aircraft
from test_aircraft_data_writer import dumps

RQ4A_DOC = tomllib.loads(
    resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"))

U_MPS = 320.0 * 1852.0 / 3600.0          # 164.622 m/s
W_N = 9375.0 * 9.80665
S_M2 = 48.68


def edited(**values) -> "AircraftData":  # noqa: F821
    """The RQ-4A with values replaced: edited(**{"derivatives.lateral.CY_beta": 0.296})."""
    doc = copy.deepcopy(RQ4A_DOC)
    for dotted, value in values.items():
        *parents, key = dotted.split(".")
        table = doc
        for p in parents:
            table = table[p]
        if isinstance(table.get(key), dict):
            table[key]["value"] = value
        else:
            table[key] = value
    return parse_aircraft(doc, "edited.toml")


@pytest.fixture(scope="module")
def findings(rq4a):
    return audit_aircraft(rq4a)


# --- RQ-4A: the 10,000 m vs 10,000 ft inconsistency, found by the audit itself ----------

def test_implied_density(findings):
    f = find(findings, "implied_density")
    rho = 2.0 * W_N / (U_MPS**2 * S_M2 * 0.154)    # W = (1/2) rho U^2 S C_L
    assert f.value == pytest.approx(rho, rel=1e-12)
    assert f.value == pytest.approx(0.9051, abs=5e-5)
    # ISA at 10,000 ft is 0.9046: the implied density agrees to 0.06 % (C_L printed to 0.3 %)
    assert f.value == pytest.approx(units.isa_density_kg_m3(3048.0), rel=3e-3)
    assert f.expected == pytest.approx(0.41351, abs=1e-5)   # ISA at the stated 10,000 m
    assert f.severity == "error" and f.unit == "kg/m^3"
    assert "contradicts itself" in f.message


def test_implied_altitude_is_ten_thousand_feet(findings):
    f = find(findings, "implied_altitude")
    assert f.value == pytest.approx(3045.0, abs=3.0)
    # 10,000 ft = 3048 m; the 3 m gap is C_L's printing precision (dh = drho/rho / sigma)
    assert f.value == pytest.approx(10000.0 * units.M_PER_FT, rel=2e-3)
    assert f.value * units.FT_PER_M == pytest.approx(9990.0, abs=10.0)
    assert f.expected == 10000.0 and f.unit == "m" and f.severity == "error"
    assert "looks like feet" in f.message


def test_level_flight_CL_at_stated_altitude(findings):
    f = find(findings, "level_flight_CL")
    CL = W_N / (0.5 * units.isa_density_kg_m3(10000.0) * U_MPS**2 * S_M2)
    assert f.value == pytest.approx(CL, rel=1e-12)
    assert f.value == pytest.approx(0.337, abs=5e-4)
    assert f.expected == 0.154 and f.severity == "error"


def test_condition_CL(findings, rq4a):
    assert find(findings, "condition_CL.seed").value == pytest.approx(0.1540, abs=1e-4)
    assert find(findings, "condition_CL.mission").value == pytest.approx(0.3371, abs=1e-4)
    assert level_flight_CL(rq4a, 3048.0, U_MPS) == pytest.approx(0.15405, abs=1e-5)
    assert find(findings, "anchor_CL").value == pytest.approx(0.15405, abs=1e-5)


def test_consistent_reference_passes():
    """With the reference at 10,000 ft the same data are consistent."""
    out = audit_aircraft(edited(**{"reference.altitude_m": 3048.0}))
    for check in ("implied_density", "implied_altitude", "level_flight_CL"):
        assert find(out, check).severity == "ok", find(out, check)
    assert "feet" not in find(out, "implied_altitude").message
    assert summarize(out)["error"] == 0


def test_moderate_mismatch_is_a_warning_without_feet_hint():
    # C_L 5 % low at 10,000 ft: implied density 5 % high, not a feet/metres confusion
    out = audit_aircraft(edited(**{"reference.altitude_m": 3048.0, "reference.CL": 0.1467,
                                   "reference.anchor_condition": ""}))
    f = find(out, "implied_density")
    assert f.severity == "warning"
    assert f.value / f.expected - 1.0 == pytest.approx(0.0507, abs=2e-3)
    assert "feet" not in find(out, "implied_altitude").message


# --- thrust -------------------------------------------------------------------------------

def test_thrust_is_speed_independent(findings):
    assert find(findings, "thrust_coefficient").value == pytest.approx(0.026, rel=1e-12)
    f = find(findings, "CT_u_speed_independent")
    assert (f.value, f.expected) == (-0.051, pytest.approx(-0.052, rel=1e-12))
    assert f.severity == "ok"
    assert "n = C_Tu/C_Ts + 2 = 0.0385" in f.message
    m = find(findings, "CmT_u_consistent")
    # C_mTs = -0.0224 (thrust line 1.277 m above the CG); (n - 2) C_mTs = 0.044
    assert m.expected == pytest.approx(0.044, rel=1e-9)
    assert m.severity == "ok" and "C_mTs = -0.0224" in m.message and "1.277 m" in m.message


def test_speed_dependent_thrust_is_info():
    f = find(audit_aircraft(edited(**{"derivatives.longitudinal.CT_u": -0.078})),
             "CT_u_speed_independent")
    assert f.severity == "info" and "n = C_Tu/C_Ts + 2 = -1.0000" in f.message


def test_explicit_offset_disagreeing_with_CmT_u_is_a_warning():
    f = find(audit_aircraft(edited(**{"propulsion.thrust_offset_m": -1.0})), "CmT_u_consistent")
    # (n - 2) C_mTs = (1/26 - 2) (1.0 * 0.026 / 1.48) = -0.0345, not +0.044
    assert f.expected == pytest.approx((1 / 26 - 2) * 0.026 / 1.48, rel=1e-9)
    assert f.severity == "warning"


def test_thrust_margin(findings):
    f = find(findings, "thrust_margin")
    drag = 0.5 * units.isa_density_kg_m3(10000.0) * U_MPS**2 * S_M2 * 0.026
    t_max = 33800.0 * (units.isa_density_kg_m3(10000.0) / units.isa_density_kg_m3(0.0)) ** 0.7
    assert f.value == pytest.approx(t_max / drag, rel=1e-9)
    assert f.value == pytest.approx(2.23, abs=0.01) and f.severity == "ok"
    low = find(audit_aircraft(edited(**{"propulsion.max_thrust_sl_N": 10000.0})), "thrust_margin")
    assert low.severity == "warning" and low.value < 1.0


# --- signs --------------------------------------------------------------------------------

def test_rq4a_signs_all_usual(findings):
    signs = [f for f in findings if f.check.startswith("sign.")]
    assert len(signs) == 20
    assert [f.check for f in signs if f.severity != "ok"] == []
    # the corrected C_Ybeta (printed +0.296) carries its source into the message
    assert "printed +0.296" in find(findings, "sign.CY_beta").message


@pytest.mark.parametrize("field, value, check, severity", [
    ("derivatives.lateral.CY_beta", 0.296, "sign.CY_beta", "warning"),   # as printed
    ("derivatives.longitudinal.Cm_alpha", 0.5, "sign.Cm_alpha", "warning"),
    ("derivatives.lateral.Cl_p", 0.567, "sign.Cl_p", "warning"),
    ("derivatives.lateral.Cn_r", 0.018, "sign.Cn_r", "warning"),
    ("derivatives.lateral.Cl_beta", 0.022, "sign.Cl_beta", "warning"),
    ("derivatives.lateral.Cn_beta", -0.007, "sign.Cn_beta", "warning"),
    ("derivatives.longitudinal.Cm_q", 13.777, "sign.Cm_q", "warning"),
    ("derivatives.longitudinal.CD_alpha", -0.036, "sign.CD_alpha", "warning"),
    ("derivatives.longitudinal.Cm_de", 0.661, "sign.Cm_de", "warning"),
    ("derivatives.longitudinal.CL_de", -0.161, "sign.CL_de", "warning"),
    ("derivatives.lateral.Cl_da", -0.262, "sign.Cl_da", "warning"),
    ("derivatives.lateral.Cn_dr", -0.020, "sign.Cn_dr", "warning"),
    ("derivatives.lateral.CY_dr", 0.117, "sign.CY_dr", "warning"),
    ("derivatives.lateral.Cl_r", -0.056, "sign.Cl_r", "info"),
    ("derivatives.lateral.Cn_p", 0.022, "sign.Cn_p", "info"),
    ("derivatives.lateral.CY_r", -0.088, "sign.CY_r", "info"),
    ("derivatives.longitudinal.CL_q", -9.031, "sign.CL_q", "info"),
    ("derivatives.lateral.Cn_beta", 0.0, "sign.Cn_beta", "info"),
])
def test_unusual_sign_is_flagged(field, value, check, severity):
    f = find(audit_aircraft(edited(**{field: value})), check)
    assert f.severity == severity, f
    assert f.value == value
    assert "check the sign" in f.message


def test_rudder_side_force_and_moment_same_sign():
    out = audit_aircraft(edited(**{"derivatives.lateral.CY_dr": 0.117}))
    f = find(out, "sign.CY_dr_vs_Cn_dr")
    assert f.severity == "warning" and f.value == pytest.approx(0.117 * 0.020, rel=1e-12)


# --- static margin, Mach, roll mode, geometry ----------------------------------------------

def test_static_margin(findings):
    f = find(findings, "static_margin")
    assert f.value == pytest.approx(2.701 / 6.578, rel=1e-12)
    assert f.value == pytest.approx(0.411, abs=5e-4)
    assert f.unit == "c" and f.severity == "info" and "large" in f.message
    assert "0.608 m" in f.message                  # 0.4106 x 1.48 m


@pytest.mark.parametrize("Cm_alpha, severity", [(0.3, "warning"), (-0.2, "info"),
                                                (-1.0, "ok"), (-5.0, "warning")])
def test_static_margin_ranges(Cm_alpha, severity):
    f = find(audit_aircraft(edited(**{"derivatives.longitudinal.Cm_alpha": Cm_alpha})),
             "static_margin")
    assert f.value == pytest.approx(-Cm_alpha / 6.578, rel=1e-12)
    assert f.severity == severity


def test_mach(findings):
    f = find(findings, "mach")
    # a(10,000 m) = sqrt(1.4 R T), T = 288.15 - 6.5 * 9.984 = 223.25 K -> 299.5 m/s
    assert f.value == pytest.approx(U_MPS / math.sqrt(1.4 * 287.05287 * 223.2521), rel=1e-4)
    assert f.value == pytest.approx(0.5496, abs=5e-4)
    assert f.severity == "ok"
    fast = find(audit_aircraft(edited(**{"reference.speed_kt": 560.0,
                                         "reference.anchor_condition": ""})), "mach")
    assert fast.value == pytest.approx(0.962, abs=1e-3) and fast.severity == "warning"


def test_roll_time_constant(findings, rq4a):
    stated = find(findings, "roll_time_constant.stated_altitude")
    implied = find(findings, "roll_time_constant.implied_density")
    # tau_R = -4 Ixx / (rho U S b^2 C_lp)
    for f, rho in ((stated, units.isa_density_kg_m3(10000.0)),
                   (implied, implied_density_kg_m3(rq4a))):
        assert f.value == pytest.approx(-4 * 168907.0 / (rho * U_MPS * S_M2 * 35.42**2 * -0.567),
                                        rel=1e-12)
    assert implied.value == pytest.approx(0.131, abs=1e-3)     # report Table 5.1: 0.131 s
    assert stated.value == pytest.approx(0.287, abs=1e-3)      # seed-findings: 0.287 s at 10 km
    assert roll_time_constant_s(rq4a, 0.9046) == pytest.approx(0.131, abs=1e-3)
    assert stated.severity == implied.severity == "ok"


def test_no_roll_subsidence_with_positive_Cl_p():
    f = find(audit_aircraft(edited(**{"derivatives.lateral.Cl_p": 0.1})),
             "roll_time_constant.implied_density")
    assert f.value is None and f.severity == "warning"


def test_geometry_checks(findings):
    f = find(findings, "wing_area_vs_span_chord")
    assert f.value == pytest.approx(48.68 / (35.42 * 1.48), rel=1e-12)
    assert f.severity == "ok"
    g = find(findings, "CL_alpha_vs_lifting_line")
    A = 35.42**2 / 48.68                                   # 25.77
    assert g.expected == pytest.approx(2 * math.pi * A / (2 + math.sqrt(A**2 + 4)), rel=1e-12)
    assert g.expected == pytest.approx(5.814, abs=1e-3) and g.severity == "ok"
    # chord given in feet: S/(b c) = 0.28
    bad = find(audit_aircraft(edited(**{"geometry.chord_m": 4.86})), "wing_area_vs_span_chord")
    assert bad.severity == "warning"


# --- result objects ----------------------------------------------------------------------

def test_findings_are_frozen_dataclasses_with_to_dict(findings):
    f = findings[0]
    with pytest.raises(AttributeError):
        f.value = 1.0
    d = f.to_dict()
    assert set(d) == {"check", "severity", "value", "expected", "unit", "message"}
    assert len({f.check for f in findings}) == len(findings)      # check names unique
    assert all(f.severity in SEVERITIES for f in findings)
    with pytest.raises(ValueError):
        AuditFinding("x", "fatal", 1.0, None, "-", "")


def test_summary(findings):
    s = summarize(findings)
    assert sum(s[k] for k in SEVERITIES) == len(findings)
    assert s["error"] == 3 and s["warning"] == 0 and s["worst"] == "error"
    assert summarize([])["worst"] == "ok"


def test_find_unknown_check_lists_checks(findings):
    with pytest.raises(KeyError, match="implied_density"):
        find(findings, "nope")


# --- command line ------------------------------------------------------------------------

def _run(*argv):
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", "audit", *argv],
                          capture_output=True, text=True, timeout=120)


def test_cli_json():
    proc = _run("--json")
    assert proc.returncode == 0, proc.stderr          # a report: exit 0 despite errors
    out = json.loads(proc.stdout)
    assert out["aircraft"] == "rq4a"
    assert out["summary"]["error"] == 3
    by_check = {f["check"]: f for f in out["findings"]}
    assert by_check["implied_density"]["value"] == pytest.approx(0.9051, abs=5e-5)
    assert by_check["implied_altitude"]["value"] == pytest.approx(3045.0, abs=3.0)
    assert by_check["level_flight_CL"]["value"] == pytest.approx(0.3371, abs=1e-4)


def test_cli_text_and_fail_on(tmp_path, capsys):
    from rq4verify.compare.cli import main

    def run(*argv):   # in-process (the console script's main): test_cli_json runs the subprocess
        capsys.readouterr()
        code = main(["audit", *argv])
        return code, capsys.readouterr().out

    code, out = run()
    assert code == 0
    lines = out.splitlines()
    assert any(line.startswith("ERROR") and "implied_altitude" in line for line in lines)
    assert lines[-1].startswith("summary: ") and "3 error" in lines[-1]
    assert "OK " not in run("--hide-ok")[1]
    assert run("--fail-on", "error")[0] == 1
    assert run("--fail-on", "warning")[0] == 1
    doc = copy.deepcopy(RQ4A_DOC)
    doc["reference"]["altitude_m"]["value"] = 3048.0
    path = tmp_path / "consistent.toml"
    path.write_text(dumps(doc), encoding="utf-8")
    assert run("--aircraft", str(path), "--fail-on", "error")[0] == 0


# --- property: the audit never fails on a file the loader accepts ------------------------

_NUMERIC = [("derivatives", g, k) for g in ("longitudinal", "lateral")
            for k in RQ4A_DOC["derivatives"][g]] + [
    ("reference", "CL"), ("reference", "CD"), ("reference", "altitude_m"),
    ("reference", "speed_kt"), ("mass", "Ixz_kg_m2"), ("geometry", "chord_m"),
    ("geometry", "span_m"), ("geometry", "wing_area_m2"), ("mass", "mass_kg"),
    ("propulsion", "thrust_angle_deg")]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(_NUMERIC),
                          st.one_of(st.floats(-1e4, 1e4, allow_nan=False),
                                    st.sampled_from([1e-300, 1e-200, 1e300, 5e-324]))),
                min_size=1, max_size=5))
def test_audit_never_raises_on_loadable_files(edits):
    doc = copy.deepcopy(RQ4A_DOC)
    doc["reference"].pop("anchor_condition")
    for path, value in edits:
        table = doc
        for p in path[:-1]:
            table = table[p]
        table[path[-1]]["value"] = value
    try:
        ac = parse_aircraft(doc)
    except DataFileError:
        return
    out = audit_aircraft(ac)
    assert all(isinstance(f, AuditFinding) for f in out)
    json.dumps([f.to_dict() for f in out])
