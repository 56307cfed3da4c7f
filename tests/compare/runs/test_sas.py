"""Stability augmentation: margins in closed form, the design and its targets, the FCS XML in
JSBSim (loads cleanly, switches, injects, reads back), the loop delay, and the closed loop
measured in JSBSim (modes and margins against the linear loop)."""

from __future__ import annotations

import copy
import dataclasses
import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from rq4verify.aircraft_xml import aircraft_files, write_aircraft
from rq4verify.aircraft_xml.fcs import read_sas, sas_properties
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

from test_aircraft_data import RQ4A_DOC, set_value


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
@pytest.fixture(scope="module")
def mission(rq4a):
    return build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))


@pytest.fixture(scope="module")
def mission_design(mission):
    return design_sas(mission)


def test_zero_gains_give_the_open_loop(mission):
    """With every gain 0 the closed loop's airframe modes are the open loop's (the actuators
    and the washout only add their own roots)."""
    d = SasDesign(loops=(SasLoop("yaw", 0.0, 8.0), SasLoop("pitch", 0.0)), actuator_time_constant_s=0.05)
    cl = closed_loop_model(mission.longitudinal, mission.lateral, d)
    for name, m in mission.modes.items():
        assert abs(getattr(cl.modes, name).eigenvalue - m.eigenvalue) < 1e-12 * abs(m.eigenvalue) + 1e-15
    r = cl.closed_loop_modes.roots
    assert r["actuator_rudder"] == pytest.approx(-20.0, abs=1e-12)
    assert r["washout_yaw"] == pytest.approx(-1.0 / 8.0, abs=1e-12)


def test_damping_signs_derived_from_the_model(mission):
    """Cn_dr > 0 (positive rudder yaws nose right): b_r > 0, the yaw damper feeds -|K| r;
    Cm_de < 0: b_q < 0, the pitch damper feeds +|K| q; Cl_da > 0: the roll damper -|K| p."""
    lat, lon = mission.lateral, mission.longitudinal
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
    MIL-F-8785C Level 1 closed loop (the mission short period is Level 3 open loop)."""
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


def test_design_gain_is_the_centre_of_the_feasible_interval(mission, mission_design):
    """K = sqrt(K_lo K_hi); just inside the interval the targets hold, just outside they do not."""
    for name in ("yaw", "pitch"):
        lp = mission_design.design.loop(name)
        lo, hi = lp.gain_interval_rad_per_rad_s
        assert lp.gain_rad_per_rad_s ** 2 == pytest.approx(lo * hi, rel=1e-12)
        for k, inside in ((lo * 1.001, True), (lo * 0.999, False), (hi * 0.999, True), (hi * 1.001, False)):
            d = mission_design.design.with_loop(dataclasses.replace(lp, gain_rad_per_rad_s=k))
            cl = closed_loop_model(mission.longitudinal, mission.lateral, d, mission.aircraft, mission.trim)
            from rq4verify.linear.sas_design import target_checks
            checks = [c for c in target_checks(cl, mission_design.targets, "B",
                                               mission_design.aircraft_class) if c.loop == name]
            assert all(c.met for c in checks) == inside, (name, k, [c for c in checks if not c.met])


def test_washout_from_the_dutch_roll(mission, mission_design):
    """tau_w = 5 / wn_d: phase lead atan(1/5) at wn_d; the corner 75 x above the mission spiral."""
    tw = mission_design.design.loop("yaw").washout_time_constant_s
    assert tw == pytest.approx(5.0 / mission.modes.dutch_roll.wn_rad_s, rel=1e-12)
    assert (1.0 / tw) / abs(mission.modes.spiral.eigenvalue.real) > 5.0


def test_targets_against_level1():
    """The default targets are inside Level 1 in every Category for Class II-L; a zeta wn
    target of 0.2 rad/s is not, in Category A (Table VI: 0.35 rad/s)."""
    for cat in "ABC":
        assert all(c.inside_level1 for c in level1_check(SasTargets(), "II-L", cat))
    low = level1_check(SasTargets(dutch_roll_zeta_wn_min_rad_s=0.2), "II-L", "A")
    bad = [c for c in low if not c.inside_level1]
    assert [c.quantity for c in bad] == ["dutch_roll.zeta_wn_rad_s"] and bad[0].level1_bound == 0.35


def test_bad_loops_and_targets(mission):
    with pytest.raises(InputError, match="unknown SAS loop"):
        design_sas(mission, loops=("yaw", "spin"))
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


def test_delay_lowers_the_phase(mission, mission_design):
    """A loop delay T moves the loop's phase by exactly -omega T (exact in frequency)."""
    d = dataclasses.replace(mission_design.design, frame_delay_s=1.0 / 240.0)
    a = closed_loop_model(mission.longitudinal, mission.lateral, mission_design.design)
    b = closed_loop_model(mission.longitudinal, mission.lateral, d)
    w = np.array([0.5, 2.0, 7.0])
    ratio = b.loop_frequency_response("pitch", w) / a.loop_frequency_response("pitch", w)
    np.testing.assert_allclose(np.angle(ratio), -w / 240.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(ratio), 1.0, atol=1e-12)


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


# --------------------------------------------------------------------------- measured in JSBSim
@pytest.fixture(scope="module")
def seed_job(rq4a, tmp_path_factory):
    from rq4verify.compare.runs.sas import run_sas
    return run_sas(rq4a, FlightCondition.named(rq4a, "seed"), work_dir=tmp_path_factory.mktemp("seedjob"),
                   stages=("modes", "identified", "frequency"))


def test_seed_closed_loop_modes_in_jsbsim(seed_job):
    """JSBSim's linearization with the XML's FCS: every closed-loop mode within 0.5 % of the
    analytic closed loop (measured ~1e-6); ERA on JSBSim doublets within the identification classes."""
    modes = [c for c in seed_job.checks if c.stage == "sas_modes"]
    assert len(modes) >= 8 and all(c.passed for c in modes), [c for c in modes if not c.passed]
    assert max(c.value for c in modes if "spiral" not in c.name) < 1e-3     # percent
    ident = [c for c in seed_job.checks if c.stage == "sas_identified"]
    assert len(ident) == 4 and all(c.passed for c in ident)


def test_seed_margins_linear_vs_jsbsim(seed_job):
    """Broken-loop multisines in JSBSim: L within 0.5 dB and 3 deg of the linear loop over the
    coherent band; every phase margin within 3 deg, gain margin within 0.5 dB, crossover within 2 %."""
    freq = [c for c in seed_job.checks if c.stage == "sas_frequency"]
    assert all(c.passed for c in freq), [c for c in freq if not c.passed]
    for loop in ("yaw", "pitch"):
        bl = seed_job.broken_loops[loop]
        assert bl.margins_measured.phase_margin_deg == pytest.approx(bl.margins_linear_lines.phase_margin_deg,
                                                                     abs=3.0)
        names = {c.name for c in freq if c.name.startswith(f"sas.{loop}.loop.")}
        assert f"sas.{loop}.loop.magnitude_db" in names and f"sas.{loop}.loop.phase_margin.1" in names
    assert seed_job.fq_closed.mode("short_period").level == 1
    assert seed_job.fq_closed_jsbsim.mode("dutch_roll").level == 1


@pytest.mark.slow
@pytest.mark.parametrize("condition", ["mission", "seed"])
def test_sas_command_json(condition, tmp_path):
    """``rq4-verify sas --condition ... --json`` passes: per loop the gain, analytic and JSBSim
    closed-loop modes, linear and JSBSim margins, the FQ level before/after (issue 15's done).
    Written over a folder with a PNG-era figure: the folder holds this run's files only."""
    import json
    (tmp_path / "out" / "figures").mkdir(parents=True)
    (tmp_path / "out" / "figures" / "yaw_nichols.png").write_bytes(b"old")
    proc = subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", "sas", "--condition", condition,
                           "--json", "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=1800)
    assert proc.returncode == 0, proc.stderr[-3000:]
    d = json.loads(proc.stdout)
    assert d["passed"] and d["n_failed"] == 0
    for loop in ("yaw", "pitch"):
        s = d["loops"][loop]
        a, j = s["analytic_closed_loop"], s["jsbsim_closed_loop"]
        assert j["wn_rad_s"] == pytest.approx(a["wn_rad_s"], rel=5e-3)
        assert j["zeta"] == pytest.approx(a["zeta"], rel=5e-3)
        m = s["margins"]
        assert abs(m["jsbsim"]["phase_margin_deg"] - m["linear_at_lines"]["phase_margin_deg"]) <= 3.0
        assert s["flying_qualities"]["after"] == 1 and s["flying_qualities"]["after_jsbsim"] == 1
    assert (tmp_path / "out" / "report.html").stat().st_size > 10000
    from figure_checks import svg_texts
    figures = sorted((tmp_path / "out" / "figures").iterdir())
    assert figures and all(f.suffix == ".svg" and svg_texts(f) for f in figures)
    page = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert page.count("src='data:image/svg+xml;base64,") == len(figures)


# --------------------------------------------------------------------------- batch, sweep, main job
def test_batch_sas_input_set(tmp_path):
    from rq4verify.compare.runs.batch import INPUT_SETS, load_batch_config
    assert INPUT_SETS["sas"][-1] == "sas"
    p = tmp_path / "b.toml"
    p.write_text('[[case]]\nid = "a"\ncondition = "seed"\ninput_set = "sas"\n\n'
                 '[[case]]\nid = "b"\ncondition = "seed"\nstages = ["sas", "linear"]\n')
    cfg = load_batch_config(p)
    assert cfg.cases[0].stages == ("audit", "linear", "xml", "trim", "linearization", "sas")
    assert cfg.cases[1].stages == ("linear", "sas")


def test_fixed_gain_sweep_columns(rq4a):
    """Gains designed at the mission condition, held fixed: at the design condition the closed
    loop meets the targets; at 3000 m, 300 kt (about twice the design dynamic pressure) the same
    yaw gain overdamps the Dutch roll into two real roots and the targets fail."""
    from rq4verify.compare.runs.fixed_gain import COLUMNS, fixed_gain_sweep
    fx = fixed_gain_sweep(rq4a, [3000.0, 10000.0], [300.0, 320.0], FlightCondition.named(rq4a, "mission"))
    df = fx.columns()
    assert set(COLUMNS) <= set(df.columns) and len(df) == 4
    design_pt = df[(df.altitude_m == 10000.0) & (df.speed_kt == 320.0)].iloc[0]
    assert bool(design_pt.sas_targets_met)
    low = df[(df.altitude_m == 3000.0) & (df.speed_kt == 300.0)].iloc[0]
    assert not bool(low.sas_targets_met) and "dutch_roll.oscillatory" in low.sas_failed_targets
    assert fx.summary()["points_meeting_targets"] >= 1


def test_sweep_table_gets_the_sas_columns(rq4a, tmp_path):
    import dataclasses as dc
    from rq4verify.compare.runs.fixed_gain import fixed_gain_sweep
    from rq4verify.compare.runs.source import AircraftSource
    from rq4verify.compare.runs.sweep import run_sweep
    res = run_sweep(AircraftSource.load(None), [10000.0], [300.0, 340.0], tmp_path)
    res = dc.replace(res, sas=fixed_gain_sweep(rq4a, [10000.0], [300.0, 340.0],
                                               FlightCondition.named(rq4a, "mission")))
    df = res.to_pandas()
    assert "sas_dutch_roll_zeta" in df.columns and df["sas_targets_met"].notna().all()
    assert res.to_dict()["sas"]["design_condition"]["name"] == "mission"


# --------------------------------------------------------------------------- runs' step, delay, amplitude
def test_loop_delay_of_an_integrator_set():
    """The JSBSim-free delay rule: AB3 (what the project flies) none, Euler half a frame."""
    from rq4verify.nonlinear.integration import (JSBSIM_DEFAULTS, VALIDATION_INTEGRATORS, IntegratorSet,
                                                 loop_delay_s)
    dt = 1.0 / 240.0
    assert loop_delay_s(VALIDATION_INTEGRATORS, dt)[0] == 0.0
    assert loop_delay_s(JSBSIM_DEFAULTS, dt)[0] == pytest.approx(0.5 * dt, abs=1e-15)
    assert loop_delay_s(IntegratorSet(2, 4, 4, 4), dt)[0] == pytest.approx(dt, abs=1e-15)


def test_closed_loop_step_from_the_fastest_root(mission_design):
    """|lambda_max| dt <= 0.1 on the closed loop: the 20.2 1/s actuator needs 1/240 s (1/120 s
    gives 0.168); a loop-break band to 40 rad/s needs omega_top dt <= 0.2 as well: 1/240 s."""
    from rq4verify.compare.experiments.closed_loop import closed_loop_lambda_max, closed_loop_step
    cl = mission_design.closed_loop
    lam = abs(closed_loop_lambda_max(cl))
    assert lam == pytest.approx(1.0 / mission_design.design.actuator_time_constant_s, rel=1e-9)
    assert closed_loop_step(cl).value == pytest.approx(1.0 / 240.0)
    assert lam * closed_loop_step(cl).value <= 0.1
    assert closed_loop_step(cl, 60.0).value == pytest.approx(1.0 / 360.0)   # 60/0.2 = 300 Hz -> 360


def test_closed_loop_step_amplitude_bound(rq4a, mission_design):
    """run_amplitude_deg keeps 2 x Delta u/V within a third of the u tolerance: the RQ-4A's mission
    elevator step (Delta u/V 0.35 % at 0.1 deg, 0.17 % allowed at 1 %) is flown at 0.048 deg, the
    bound met; with a 10 % tolerance 0.1 deg is kept."""
    from rq4verify.compare.runs.sas import _closed
    from rq4verify.compare.experiments.amplitudes import closed_loop_amplitude_deg
    from rq4verify.compare.time.simulation import linear_response
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    tol = default_tolerances()

    def run_amplitude_deg(*args):
        return closed_loop_amplitude_deg(*args, tol)
    from rq4verify.linear.signals import InputSignal
    cl = _closed(build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"), altitude_coupled=True),
                 mission_design.design)
    unit = InputSignal.from_degrees("elevator", "step", 1.0)
    amp, why = run_amplitude_deg(cl, unit, 300.0, 1.0 / 240.0, 0.1, 0.01)
    t = np.arange(0.0, 300.0, 0.05)
    du_v = np.max(np.abs(linear_response(cl, [unit], t, 1.0 / 240.0)["u_mps"])) / cl.condition.speed_mps
    assert 2.0 * du_v * amp <= 0.01 / 3.0 * 1.01
    assert 2.0 * du_v * amp >= 0.01 / 3.0 * 0.9
    assert "instead of 0.1" in why
    assert run_amplitude_deg(cl, unit, 300.0, 1.0 / 240.0, 0.1, 0.1)[0] == 0.1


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


def test_reachable_goals_stay_checks(mission_design):
    """The RQ-4A at mission reaches every goal: nothing is reported out of reach, the goals are checks."""
    from rq4verify.compare.verdicts.sas import design_checks as _design_checks
    assert mission_design.goals_not_reachable == ()
    names = [c.name for c in _design_checks(mission_design)]
    assert "sas.design.yaw.dutch_roll.zeta.min" in names and "sas.design.pitch.short_period.zeta.max" in names


def test_loop_break_settling_from_the_slowest_root_the_return_sees():
    """747 FC9 pitch loop (altitude-coupled, as the measurement's reference): the closed-loop
    phugoid (tau ~ 482 s) must decay 60 dB before the analysed periods: ln(1000) tau / T
    rounded up, 2 periods; the height root (tau ~ 589 s) barely enters the return (|R/lambda|
    ~ 4e-5) and does not count. The RQ-4A at mission keeps one period on both loops (its
    spiral is slower than the record: a drift, removed with the polynomial)."""
    from rq4verify.compare.experiments.closed_loop import loop_excitation, settle_periods
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    from rq4verify.linear.aircraft_data import load_aircraft
    tol = default_tolerances()
    ac = load_aircraft("b747")
    cond = FlightCondition.named(ac, ac.default_condition)
    res = design_sas(build_linear_model(ac, cond))
    lm = build_linear_model(ac, cond, altitude_coupled=True)
    cl = closed_loop_model(lm.longitudinal, lm.lateral, res.design, ac, lm.trim, True)
    ex = loop_excitation(cl, "pitch", 1 / 240, tol).excitation
    ph = cl.modes.phugoid.eigenvalue
    need = math.log(1000.0) / abs(ph.real)
    assert ex.settle_s == pytest.approx(math.ceil(need / ex.segment_s) * ex.segment_s)
    assert ex.settle_s / ex.segment_s == 2
    n, note = settle_periods(cl, "pitch", ex.segment_s, ex.omega_rad_s, 60.0)
    assert n == 2 and f"tau {-1 / ph.real:.4g} s" in note
    rq = load_aircraft(None)
    mcond = FlightCondition.named(rq, "mission")
    mres = design_sas(build_linear_model(rq, mcond))
    for loop in ("yaw", "pitch"):
        e = loop_excitation(mres.closed_loop, loop, 1 / 240, tol).excitation
        assert e.settle_s == pytest.approx(e.segment_s)


@pytest.mark.slow
def test_run_with_the_sas_stage_and_no_amplitude_flies_the_sas_default(rq4a, tmp_path):
    """``rq4-verify run --sas`` without ``--amplitude-deg`` (and a batch case of input set ``sas``):
    the SAS stage flies its own default amplitude (it raised TypeError on None before)."""
    from rq4verify.compare.constants import DEFAULT_AMPLITUDE_DEG
    from rq4verify.compare.runs.pipeline import run_validation

    res = run_validation(rq4a, FlightCondition.named(rq4a, "mission"), tmp_path, stages=("sas",))
    assert res.sas is not None and res.sas.checks
    assert all(c.stage.startswith("sas") for c in res.checks)
    assert any(f"{DEFAULT_AMPLITUDE_DEG:g} deg" in c.note for c in res.sas.checks if c.stage == "sas_identified")
