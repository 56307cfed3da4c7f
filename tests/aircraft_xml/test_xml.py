"""The generated JSBSim aircraft: up to date, well formed, loads cleanly, implements the data."""

import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from rq4verify.aircraft_xml import aircraft_files, jsbsim_directory_files, packaged_root, write_aircraft
from rq4verify.compare.constants import DEFAULT_AMPLITUDE_DEG
from rq4verify.aircraft_xml.writer import PLANET_GM_M3_S2, PLANET_RADIUS_M
from rq4verify.linear import units
from rq4verify.linear.flight_condition import FlightCondition

from golden import text_difference  # tests/golden.py: golden files at a stated precision


def test_repo_copy_matches_generator(rq4a):
    """aircraft_xml/rq4a is what the generator writes now (regenerate: rq4-verify xml --out aircraft_xml/rq4a):
    the aircraft, the mission initialization file and the doublet script."""
    root = packaged_root()
    expected = jsbsim_directory_files(rq4a, FlightCondition.named(rq4a, "mission"), DEFAULT_AMPLITUDE_DEG)
    on_disk = {str(p.relative_to(root)): p.read_text(encoding="utf-8")
               for p in root.rglob("*") if p.is_file()}
    assert sorted(on_disk) == sorted(expected)
    for rel, text in expected.items():   # numbers at golden.GOLDEN_RTOL, never on their last bit
        diff = text_difference(on_disk[rel], text)
        assert diff is None, f"{rel} is stale ({diff}): run 'rq4-verify xml --out aircraft_xml/rq4a'"


def test_write_layout_and_determinism(rq4a, tmp_path):
    p = write_aircraft(rq4a, tmp_path / "a")
    assert p == tmp_path / "a" / "aircraft" / "rq4a" / "rq4a.xml"
    write_aircraft(rq4a, tmp_path / "b")
    for f in (tmp_path / "a").rglob("*.xml"):
        assert f.read_bytes() == (tmp_path / "b" / f.relative_to(tmp_path / "a")).read_bytes()


def test_xml_values_are_the_data(rq4a):
    root = ET.fromstring(aircraft_files(rq4a)["aircraft/rq4a/rq4a.xml"].split("\n", 1)[1])
    mb = root.find("mass_balance")
    assert mb.get("negated_crossproduct_inertia") == "false"
    k = units.SLUGFT2_PER_KGM2
    assert float(mb.find("ixz").text) == pytest.approx(rq4a.mass.Ixz_kg_m2 * k, rel=1e-15)
    assert float(mb.find("ixx").text) == pytest.approx(rq4a.mass.Ixx_kg_m2 * 0.7375621492772656, rel=1e-12)
    assert float(mb.find("emptywt").text) == pytest.approx(9375.0 / 0.45359237, rel=1e-15)
    m = root.find("metrics")
    assert float(m.find("wingarea").text) * 0.3048**2 == pytest.approx(48.68, rel=1e-14)
    names = [f.get("name") for f in root.iter("function") if f.get("name") is not None]
    assert len(names) == len(set(names))
    # every derivative of the data is one named function
    for d in ("CL_alpha", "CL_alphadot", "CL_q", "Cm_alphadot", "Cm_q", "CY_beta", "Cl_p", "Cn_r",
              "Cl_da", "Cn_dr"):
        assert f"aero/coefficient/{d}" in names
    axes = [a.get("name") for a in root.find("aerodynamics").findall("axis")]
    assert axes == ["DRAG", "SIDE", "LIFT", "ROLL", "PITCH", "YAW"]
    # thrust line above the CG (structural z up)
    z = float(root.find("propulsion/engine/thruster/location/z").text)
    assert z == pytest.approx(rq4a.propulsion.thrust_offset_m) and z > 0


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
def test_moment_axes_follow_the_derivative_frame(rq4a, frame):
    """stability: ROLL/PITCH/YAW frame="STABILITY" with stability-axis rates; body_fixed: body axes."""
    ac = rq4a.with_derivative_frame(frame)
    root = ET.fromstring(aircraft_files(ac)["aircraft/rq4a/rq4a.xml"].split("\n", 1)[1])
    aero = root.find("aerodynamics")
    frames = {a.get("name"): a.get("frame") for a in aero.findall("axis")}
    moment = "STABILITY" if frame == "stability" else None
    assert frames == {"DRAG": None, "SIDE": None, "LIFT": None, "ROLL": moment, "PITCH": moment,
                      "YAW": moment}
    pre = [f.get("name") for f in aero.findall("function")]     # evaluated before the axes
    functions = {f.get("name"): f for f in root.iter("function")}
    rate_props = {p.text for name in ("CY_p", "Cl_p", "Cn_p", "CY_r", "Cl_r", "Cn_r")
                  for p in functions[f"aero/coefficient/{name}"].iter("property")
                  if p.text.endswith("-rad_sec")}
    if frame == "stability":
        assert pre == ["aero/ps-aero-rad_sec", "aero/rs-aero-rad_sec"]
        assert rate_props == {"aero/ps-aero-rad_sec", "aero/rs-aero-rad_sec"}
    else:
        assert pre == []
        assert rate_props == {"velocities/p-aero-rad_sec", "velocities/r-aero-rad_sec"}


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
def test_stability_rates_are_evaluated_from_alpha(rq4a, tmp_path, frame):
    """In a sideslipping, rolling state JSBSim's p_s, r_s and rolling moment follow the statement."""
    from rq4verify.nonlinear.fdm import load_model
    ac = rq4a.with_derivative_frame(frame)
    fdm = load_model(ac, tmp_path).fdm
    fdm["ic/h-sl-ft"] = 10000.0
    fdm["ic/vt-kts"] = 320.0
    fdm["ic/alpha-deg"] = 5.0
    fdm["ic/beta-deg"] = 1.0
    fdm["ic/p-rad_sec"] = 0.02
    fdm["ic/r-rad_sec"] = -0.01
    fdm.run_ic()
    a, p, r = fdm["aero/alpha-rad"], fdm["velocities/p-aero-rad_sec"], fdm["velocities/r-aero-rad_sec"]
    if frame == "stability":
        assert fdm["aero/ps-aero-rad_sec"] == pytest.approx(p * math.cos(a) + r * math.sin(a), rel=1e-12)
        assert fdm["aero/rs-aero-rad_sec"] == pytest.approx(r * math.cos(a) - p * math.sin(a), rel=1e-12)
    # body rolling moment: L_b = L_s cos a - N_s sin a of the axis sums (stability), L_s (body)
    roll = sum(fdm[f"aero/coefficient/{n}"] for n in ("Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dr"))
    yaw = sum(fdm[f"aero/coefficient/{n}"] for n in ("Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dr"))
    expected = roll * math.cos(a) - yaw * math.sin(a) if frame == "stability" else roll
    assert fdm["moments/l-aero-lbsft"] == pytest.approx(expected, rel=1e-9)


def test_planet_gravity_residual():
    """GM = g0 R^2 on R = 1000 R_E: g(h) = g0 (1 - 2h/R) to first order."""
    for h, rel in ((3048.0, 9.6e-7), (10000.0, 3.1e-6)):
        g = PLANET_GM_M3_S2 / (PLANET_RADIUS_M + h) ** 2
        assert 1.0 - g / units.G0_MPS2 == pytest.approx(2.0 * h / PLANET_RADIUS_M, rel=1e-5)
        assert 1.0 - g / units.G0_MPS2 == pytest.approx(rel, abs=0.05e-6)   # the docstring's numbers


_LOAD_SCRIPT = r"""
import sys, jsbsim
fdm = jsbsim.FGFDMExec(sys.argv[1])
fdm.set_debug_level(1)
ok = fdm.load_model("rq4a")
fdm["ic/h-sl-ft"] = 10000.0
fdm["ic/vt-kts"] = 320.0
fdm.run_ic()
print("LOADED", ok, flush=True)
"""


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
def test_loads_without_warnings_debug_level_1(rq4a, tmp_path, frame):
    """Load in a fresh process at debug level 1 (JSBSIM_DEBUG=1): no line says 'warning'."""
    write_aircraft(rq4a.with_derivative_frame(frame), tmp_path)
    script = tmp_path / "load.py"
    script.write_text(_LOAD_SCRIPT)
    proc = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                          text=True, timeout=120, env={"JSBSIM_DEBUG": "1", "PATH": ""})
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-2000:]
    assert "LOADED True" in out
    assert "Mass and Balance" in out      # debug level 1 really printed the configuration
    bad = [line for line in out.splitlines() if "warning" in line.lower()]
    assert not bad, bad


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
def test_loads_without_warning_records(rq4a, tmp_path, frame):
    """Same check through JSBSim's logger: no WARN/ERROR record with text."""
    from rq4verify.nonlinear.fdm import load_model
    m = load_model(rq4a.with_derivative_frame(frame), tmp_path, debug_level=1)
    from rq4verify.nonlinear.fdm import LogRecorder
    rec = LogRecorder()
    rec.records = m.log
    assert len(m.log) > 20
    assert rec.warnings() == []


@pytest.fixture(scope="module")
def seed_trimmed(tmp_path_factory, rq4a):
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.trim import trim_fdm
    model = load_model(rq4a, tmp_path_factory.mktemp("seed"))
    trim = trim_fdm(model, FlightCondition.named(rq4a, "seed"))
    return model, trim


def _pass(fdm):
    fdm.suspend_integration()
    for _ in range(3):
        fdm.run()
    fdm.resume_integration()


@pytest.mark.parametrize("surface", ["rudder", "aileron"])
def test_ixz_sign_surface_step(seed_trimmed, rq4a, surface):
    """p_dot, r_dot after a surface step equal J^-1 M with Ixz = +integral(xz dm) = -1660 kg m^2."""
    model, _ = seed_trimmed
    fdm = model.fdm
    fdm[f"fcs/{surface}-cmd-norm"] = 0.2
    _pass(fdm)
    lbfft_to_Nm = 1.0 / (units.LBF_PER_N * units.FT_PER_M)
    L = fdm["moments/l-total-lbsft"] * lbfft_to_Nm
    N = fdm["moments/n-total-lbsft"] * lbfft_to_Nm
    pdot, rdot = fdm["accelerations/pdot-rad_sec2"], fdm["accelerations/rdot-rad_sec2"]
    fdm[f"fcs/{surface}-cmd-norm"] = 0.0
    _pass(fdm)
    mp = rq4a.mass
    J = np.array([[mp.Ixx_kg_m2, -mp.Ixz_kg_m2], [-mp.Ixz_kg_m2, mp.Izz_kg_m2]])
    expected = np.linalg.solve(J, [L, N])
    Jflip = np.array([[mp.Ixx_kg_m2, mp.Ixz_kg_m2], [mp.Ixz_kg_m2, mp.Izz_kg_m2]])
    flipped = np.linalg.solve(Jflip, [L, N])
    # rel 1e-6: exact unit factors; JSBSim's lbm->slug constant differs by 1.4e-8
    np.testing.assert_allclose([pdot, rdot], expected, rtol=1e-6, err_msg=f"{surface}: J^-1 M")
    # the flipped sign is distinguishable: the cross-coupled rate differs by far more than 1e-6
    small = 0 if surface == "rudder" else 1     # the rate driven only through Ixz and the small cross-derivative
    other = [pdot, rdot][small]
    assert abs(other - flipped[small]) > 1e-3 * abs(other)


def test_surface_signs_and_limits(seed_trimmed, rq4a):
    """+1 normalized command = +limit rad; +aileron rolls right, +rudder yaws right, +elevator pitches down."""
    model, _ = seed_trimmed
    fdm = model.fdm
    base = {k: fdm[f"accelerations/{k}dot-rad_sec2"] for k in "pqr"}
    for cmd, pos, limit, acc, sign in (
            ("elevator", "fcs/elevator-pos-rad", rq4a.controls.elevator_limit_rad, "q", -1),
            ("aileron", "fcs/aileron-pos-rad", rq4a.controls.aileron_limit_rad, "p", +1),
            ("rudder", "fcs/rudder-pos-rad", rq4a.controls.rudder_limit_rad, "r", +1)):
        before = fdm[pos]
        fdm[f"fcs/{cmd}-cmd-norm"] = 0.1
        _pass(fdm)
        assert fdm[pos] - before == pytest.approx(0.1 * limit, rel=1e-12)
        assert sign * (fdm[f"accelerations/{acc}dot-rad_sec2"] - base[acc]) > 0
        fdm[f"fcs/{cmd}-cmd-norm"] = 0.0
        _pass(fdm)


def test_thrust_law(rq4a, tmp_path):
    """Full throttle = max_thrust_sl_N (V/V_ref)^n_V (rho/rho_SL)^n_rho, as linear.aero.max_thrust_N."""
    from rq4verify.linear.aero import max_thrust_N
    from rq4verify.nonlinear.fdm import load_model
    fdm = load_model(rq4a, tmp_path).fdm
    for h_m, v_kt in ((0.0, 320.0), (10000.0, 320.0), (3048.0, 250.0)):
        fdm["ic/h-sl-ft"] = h_m * units.FT_PER_M
        fdm["ic/vt-fps"] = v_kt * units.MPS_PER_KT * units.FT_PER_M
        fdm["fcs/throttle-cmd-norm"] = 1.0
        fdm.run_ic()
        _pass(fdm)
        rho = fdm["atmosphere/rho-slugs_ft3"] * units.KGM3_PER_SLUGFT3
        T = fdm["propulsion/engine/thrust-lbs"] / units.LBF_PER_N
        # rel 1e-9: JSBSim's own rho enters both sides
        assert T == pytest.approx(max_thrust_N(rq4a, v_kt * units.MPS_PER_KT, rho), rel=1e-9)


@pytest.mark.parametrize("n", [-1.0, -0.02])
def test_negative_speed_exponent_trims_and_linearizes(rq4a, tmp_path, n):
    """Thrust falling with speed (n = -1, a propeller; -0.02, an RQ-4A with C_Tu drawn 3 % lower):
    JSBSim evaluates the speed factor at V = 0 when it loads the model, where 0^n is infinite; the
    floored V/V_ref keeps it finite, and the model trims and linearizes as the analytic one."""
    import dataclasses

    from rq4verify.compare.linearization import compare_linearization
    from rq4verify.linear.flight_condition import FlightCondition

    ac = dataclasses.replace(rq4a, propulsion=dataclasses.replace(rq4a.propulsion, speed_exponent=n,
                                                                  derived=()))
    c = FlightCondition.from_isa(3048.0, 280.0)       # off V_ref: the speed factor is not 1
    cmp = compare_linearization(ac, c, root_dir=tmp_path)
    from rq4verify.compare.verdicts.modes import mode_checks
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    checks = mode_checks(cmp.analytic_modes, cmp.jsbsim_modes, default_tolerances())
    assert all(k.passed for k in checks), [k for k in checks if not k.passed]
    assert cmp.jsbsim_trim.throttle == pytest.approx(cmp.analytic_trim.throttle, rel=1e-4)
