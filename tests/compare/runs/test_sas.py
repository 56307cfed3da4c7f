"""The SAS job (compare/runs/sas.py): the closed loop measured in JSBSim (modes and margins
against the linear loop), the command, the batch input set, the fixed-gain sweep, the
closed-loop step, delay and amplitude, the loop break's settling, the main job's SAS stage."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.sas import closed_loop_model
from rq4verify.linear.sas_design import design_sas


# --------------------------------------------------------------------------- measured in JSBSim
@pytest.fixture(scope="module")
def seed_job(rq4a, tmp_path_factory):
    from rq4verify.compare.runs.sas import run_sas
    return run_sas(rq4a, FlightCondition.named(rq4a, "seed"), work_dir=tmp_path_factory.mktemp("seedjob"),
                   stages=("modes", "identified", "frequency"))


@pytest.mark.slow   # the module's JSBSim SAS job (modes, doublets, broken-loop multisines): ~20 s of CPU
def test_seed_closed_loop_modes_in_jsbsim(seed_job):
    """JSBSim's linearization with the XML's FCS: every closed-loop mode within 0.5 % of the
    analytic closed loop (measured ~1e-6); ERA on JSBSim doublets within the identification classes."""
    modes = [c for c in seed_job.checks if c.stage == "sas_modes"]
    assert len(modes) >= 8 and all(c.passed for c in modes), [c for c in modes if not c.passed]
    assert max(c.value for c in modes if "spiral" not in c.name) < 1e-3     # percent
    ident = [c for c in seed_job.checks if c.stage == "sas_identified"]
    assert len(ident) == 4 and all(c.passed for c in ident)


@pytest.mark.slow   # the same JSBSim SAS job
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
    from rq4verify._io import OutputSet
    with OutputSet(tmp_path / "out", owned=("figures/*.png",), command="sas") as earlier:
        earlier.write_bytes("figures/yaw_nichols.png", b"old")       # an earlier (PNG-era) run's figure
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


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_fixed_gain_sweep_columns(rq4a):
    """Gains designed at the mission_model condition, held fixed: at the design condition the closed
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


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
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
    """run_amplitude_deg keeps 2 x Delta u/V within a third of the u tolerance: the RQ-4A's mission_model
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


def test_reachable_goals_stay_checks(mission_design):
    """The RQ-4A at mission_model reaches every goal: nothing is reported out of reach, the goals are checks."""
    from rq4verify.compare.verdicts.sas import design_checks as _design_checks
    assert mission_design.goals_not_reachable == ()
    names = [c.name for c in _design_checks(mission_design)]
    assert "sas.design.yaw.dutch_roll.zeta.min" in names and "sas.design.pitch.short_period.zeta.max" in names


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_loop_break_settling_from_the_slowest_root_the_return_sees():
    """747 FC9 pitch loop (altitude-coupled, as the measurement's reference): the closed-loop
    phugoid (tau ~ 482 s) must decay 60 dB before the analysed periods: ln(1000) tau / T
    rounded up, 2 periods; the height root (tau ~ 589 s) barely enters the return (|R/lambda|
    ~ 4e-5) and does not count. The RQ-4A at mission_model keeps one period on both loops (its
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
