"""The SAS in the generated JSBSim FCS: the XML without and with loops, read back, loaded without
warnings, its switches and injections, the actuators in trim and linearization, the filter
step, the loop delay (aircraft_xml/fcs.py and the JSBSim side)."""

from __future__ import annotations

import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from rq4verify.aircraft_xml import aircraft_files, write_aircraft
from rq4verify.aircraft_xml.fcs import read_sas, sas_properties
from rq4verify.linear.flight_condition import FlightCondition


# --------------------------------------------------------------------------- the FCS XML
def test_xml_without_sas_is_unchanged(rq4a):
    """The SAS hook leaves the default aircraft byte for byte as before (no <actuator>, no SAS channel)."""
    text = aircraft_files(rq4a)["aircraft/rq4a/rq4a.xml"]
    assert "sas-" not in text and "<actuator" not in text


def test_xml_components_and_read_back(rq4a, mission_design, tmp_path):
    p = write_aircraft(rq4a, tmp_path, sas=mission_design.design)
    root = ET.parse(p).getroot()
    fcs = root.find("flight_control")
    names = [c.get("name") for c in fcs.findall("channel")]
    assert names == ["SAS yaw", "SAS pitch", "Pitch", "Roll", "Yaw", "Throttle"]
    yaw = fcs.findall("channel")[0]
    assert [c.tag for c in yaw] == ["washout_filter", "pure_gain", "pure_gain", "summer", "pure_gain"]
    assert len(list(fcs.iter("actuator"))) == 3
    back = read_sas(p)
    for lp in mission_design.design.loops:
        b = back.loop(lp.name)
        assert b.gain_rad_per_rad_s == lp.gain_rad_per_rad_s
        assert b.washout_time_constant_s == pytest.approx(lp.washout_time_constant_s, rel=1e-15) \
            if lp.washout_time_constant_s else b.washout_time_constant_s is None
    assert back.actuator_time_constant_s == pytest.approx(mission_design.design.actuator_time_constant_s,
                                                          rel=1e-15)


_LOAD_SCRIPT = r"""
import sys, jsbsim
fdm = jsbsim.FGFDMExec(sys.argv[1])
fdm.set_debug_level(1)
ok = fdm.load_model("rq4a")
fdm["ic/h-sl-ft"] = 10000.0
fdm["ic/vt-kts"] = 320.0
fdm.run_ic()
fdm.run()
print("LOADED", ok, fdm["fcs/sas-yaw-on"], fdm["fcs/sas-pitch-on"], flush=True)
"""


def test_sas_aircraft_loads_without_warnings(rq4a, mission_design, tmp_path):
    """In a fresh process at debug level 1: no line says 'warning'; the switches are declared, 1."""
    write_aircraft(rq4a, tmp_path, sas=mission_design.design)
    script = tmp_path / "load.py"
    script.write_text(_LOAD_SCRIPT)
    proc = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True,
                          timeout=120, env={"JSBSIM_DEBUG": "1", "PATH": ""})
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-2000:]
    assert "LOADED True 1.0 1.0" in out
    assert "SAS yaw" in out           # debug level 1 printed the FCS channels
    assert not [line for line in out.splitlines() if "warning" in line.lower()]


@pytest.fixture(scope="module")
def sas_root(tmp_path_factory, rq4a, mission_design):
    root = tmp_path_factory.mktemp("sas")
    write_aircraft(rq4a, root, sas=mission_design.design)
    return root


def test_switch_and_injection(rq4a, sas_root, mission_design):
    """fcs/sas-yaw-on = 0 opens the loop (the return is 0, the feedback is not); the injection
    moves the rudder by exactly its value once the actuator settles."""
    from rq4verify.nonlinear.sas import load_sas_model
    from rq4verify.nonlinear.trim import trim_fdm
    cond = FlightCondition.named(rq4a, "mission")
    pr = sas_properties("yaw")
    runs = {}
    for on in (1.0, 0.0):
        m = load_sas_model(rq4a, None, sas_root)
        fdm = m.fdm
        fdm[pr.on] = on
        trim_fdm(m, cond)
        fdm.set_dt(1.0 / 120.0)
        fdm["fcs/rudder-cmd-norm"] = fdm["fcs/rudder-cmd-norm"] + 0.01
        r, ret, fb = [], [], []
        for _ in range(600):
            fdm.run()
            r.append(fdm["velocities/r-rad_sec"])
            ret.append(fdm[pr.return_rad])
            fb.append(fdm[pr.feedback_rad])
        runs[on] = (np.array(r), np.array(ret), np.array(fb))
    r1, ret1, _ = runs[1.0]
    r0, ret0, fb0 = runs[0.0]
    assert np.all(ret0 == 0.0) and np.max(np.abs(fb0)) > 0
    assert np.max(np.abs(ret1)) > 0
    # the damper opposes the yaw rate: less r with the loop closed after the Dutch roll's first swing
    assert np.max(np.abs(r1)) < 0.8 * np.max(np.abs(r0))
    # injection: with the loop open, 0.01 rad at the break moves the rudder by 0.01 rad
    m = load_sas_model(rq4a, None, sas_root)
    fdm = m.fdm
    fdm[pr.on] = 0.0
    trim_fdm(m, cond)
    fdm.set_dt(1.0 / 120.0)
    before = fdm["fcs/rudder-pos-rad"]
    fdm[pr.inject_rad] = 0.01
    for _ in range(120):          # 1 s = 20 actuator time constants
        fdm.run()
    assert fdm["fcs/rudder-pos-rad"] - before == pytest.approx(0.01, rel=1e-6)


def test_actuator_transparent_in_trim_and_linearization(rq4a, sas_root):
    """<actuator> passes its input while JSBSim trims: the SAS aircraft (loops open) trims and
    linearizes exactly like the plain aircraft."""
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.linearize import central_difference
    from rq4verify.nonlinear.sas import airframe_linearization, load_sas_model
    from rq4verify.nonlinear.trim import trim_fdm
    cond = FlightCondition.named(rq4a, "seed")
    plain = load_model(rq4a, sas_root.parent / "plain-seed")
    tp = trim_fdm(plain, cond)
    lp = central_difference(plain, tp)
    sas = load_sas_model(rq4a, None, sas_root)
    ls = airframe_linearization(sas, cond, ("yaw", "pitch"))
    assert ls.trim.alpha_rad == tp.alpha_rad and ls.trim.elevator_rad == tp.elevator_rad
    np.testing.assert_allclose(np.asarray(ls.full.A), np.asarray(lp.full.A), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.asarray(ls.full.B), np.asarray(lp.full.B), rtol=0, atol=1e-12)


def test_filter_step_follows_the_integration_step(rq4a, sas_root):
    """The actuator's Tustin coefficients come from the step JSBSim has when the aircraft loads:
    load_model sets it first, so at 1/1200 s the lag reaches 1 - e^-1 after one time constant
    (set only after loading, it ran ten times fast: 0.99995)."""
    from rq4verify.nonlinear.sas import load_sas_model, set_loops
    from rq4verify.nonlinear.trim import trim_fdm
    tau = read_sas(sas_root / "aircraft" / "rq4a" / "rq4a.xml").actuator_time_constant_s
    dt = 1.0 / 1200.0
    m = load_sas_model(rq4a, None, sas_root, dt_s=dt)
    fdm = m.fdm
    set_loops(fdm, ("yaw", "pitch"), False)
    trim_fdm(m, FlightCondition.named(rq4a, "seed"))
    fdm.set_dt(dt)
    base = fdm["fcs/rudder-pos-rad"]
    fdm["fcs/rudder-cmd-norm"] = fdm["fcs/rudder-cmd-norm"] + 0.01
    n = int(round(tau / dt))
    for _ in range(n):
        fdm.run()
    frac = (fdm["fcs/rudder-pos-rad"] - base) / (0.01 * rq4a.controls.rudder_limit_rad)
    # Tustin step response at t = n dt: 1 - (1 + a)/2 ((2 - a)/(2 + a))^(n-1) ... ~ 1 - e^-(t - dt/2)/tau
    assert frac == pytest.approx(1.0 - math.exp(-(n - 0.5) * dt / tau), abs=2e-4)


def test_loop_delay_from_the_integrator(rq4a, sas_root):
    """dt (1/2 + sum j beta_j): Euler half a frame, trapezoidal one frame, AB2/AB3/AB4 none."""
    from rq4verify.nonlinear.sas import load_sas_model, loop_delay_s
    fdm = load_sas_model(rq4a, None, sas_root).fdm
    dt = fdm.get_delta_t()
    for code, frames in ((1, 0.5), (2, 1.0), (3, 0.0), (4, 0.0), (5, 0.0)):
        fdm["simulation/integrator/rate/rotational"] = float(code)
        assert loop_delay_s(fdm)[0] == pytest.approx(frames * dt, abs=1e-15)


def test_sas_simulator_runs_are_independent(rq4a, sas_root):
    """Two identical closed-loop rudder steps in a row give identical histories: each run starts
    from a freshly loaded aircraft, so the washout holds no state from the previous run."""
    from rq4verify.linear.signals import InputSignal
    from rq4verify.nonlinear.sas import SasSimulator
    sim = SasSimulator(rq4a, FlightCondition.named(rq4a, "mission"), sas_root)
    step = InputSignal.from_degrees("rudder", "step", 0.1)
    a = sim.run([step], 30.0, 10.0).history
    b = sim.run([step], 30.0, 10.0).history
    assert a.equals(b)
