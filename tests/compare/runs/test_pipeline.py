"""The main job: pipeline checks, report files, exit codes."""

import json
import subprocess
import sys

import pytest

from rq4verify.compare.runs.pipeline import run_validation
from rq4verify.compare.report.run_report import write_report
from rq4verify.linear.flight_condition import FlightCondition


@pytest.fixture(scope="module")
def mission_result(rq4a, tmp_path_factory):
    work = tmp_path_factory.mktemp("work")
    return run_validation(rq4a, FlightCondition.named(rq4a, "mission"), work,
                          stages=("audit", "linear", "xml", "trim", "linearization"))


def test_figures_are_embedded_with_the_mime_type_of_their_bytes():
    from rq4verify.compare.report.html import figure_html, figure_mime

    svg = b'<?xml version="1.0"?>\n<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "x">\n<svg></svg>'
    assert figure_mime(svg) == "image/svg+xml"
    assert figure_mime(b"\x89PNG\r\n\x1a\n....") == "image/png"
    with pytest.raises(ValueError, match="neither SVG nor PNG"):
        figure_mime(b"name,value\n")
    page = figure_html("bode theta/elevator", svg)
    assert page.startswith("<figure id='fig-")
    assert "<img alt='bode theta/elevator' src='data:image/svg+xml;base64," in page
    assert figure_html("a", None, "figures/a.svg").count("src='figures/a.svg'") == 1


def test_linearization_checks_pass_at_mission(mission_result):
    names = {c.name for c in mission_result.checks}
    for mode in ("short_period.wn_rad_s", "short_period.zeta", "phugoid.wn_rad_s", "phugoid.zeta",
                 "dutch_roll.wn_rad_s", "dutch_roll.zeta", "roll.tau_s", "spiral.tau_s"):
        assert f"modes.{mode}" in names
        assert f"modes_altitude_coupled.{mode}" in names
    worst = max(mission_result.checks, key=lambda c: (c.value or 0) / (c.tolerance or 1))
    assert mission_result.passed, f"worst check {worst}"


def test_audit_flags_the_altitude_confusion(mission_result):
    errors = {f.check for f in mission_result.audit if f.severity == "error"}
    assert {"implied_density", "implied_altitude", "level_flight_CL"} <= errors


def test_report_files_are_complete(mission_result, tmp_path):
    from rq4verify._io import OutputSet
    with OutputSet(tmp_path, owned=("figures/*.png",), command="run") as earlier:   # an earlier run's
        earlier.write_bytes("figures/modes.png", b"\x89PNG\r\n\x1a\n")                # (PNG-era) figure
    (tmp_path / "figures" / "mine.png").write_bytes(b"\x89PNG\r\n\x1a\n")    # not written by this tool
    written = write_report(mission_result, tmp_path)
    assert not (tmp_path / "figures" / "modes.png").exists()            # removed as stale (its manifest)
    assert (tmp_path / "figures" / "mine.png").exists()                 # never listed: stays
    (tmp_path / "figures" / "mine.png").unlink()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["passed"] is True and summary["n_failed"] == 0
    assert {"checks", "audit", "analytic", "jsbsim", "versions", "timings_s"} <= set(summary)
    assert summary["versions"]["jsbsim"] == "1.3.3"
    assert all({"name", "value", "tolerance", "unit", "passed"} <= set(c) for c in summary["checks"])
    html = (tmp_path / "report.html").read_text()
    assert "src='data:image/svg+xml;base64," in html and "PASS" in html    # self-contained
    assert (tmp_path / "report.md").read_text().startswith("# rq4-verify validation report")
    assert not list(tmp_path.rglob("*.tmp"))                       # nothing half-written
    assert written["figure:modes"].stat().st_size > 10_000
    from figure_checks import svg_texts
    figures = [k for k in written if k.startswith("figure:")]
    assert figures and all(written[k].suffix == ".svg" for k in figures)
    assert html.count("<img alt=") == len(figures)
    assert "longitudinal eigenvalues" in svg_texts(written["figure:modes"])
    md = (tmp_path / "report.md").read_text()
    assert all(f"](figures/{written[k].name})" in md for k in figures)     # report.md links each
    # flying qualities: the analytic levels (no time-domain stage: no identified modes)
    fq = summary["flying_qualities"]
    assert fq["analytic"]["modes"]["short_period"]["level"] == 3 and fq["jsbsim_identified"] is None
    assert written["figure:flying_qualities_cap_zeta"].stat().st_size > 10_000
    assert written["figure:flying_qualities_dutch_roll"].stat().st_size > 10_000
    assert "## Flying qualities (MIL-F-8785C, Class II-L, Category B)" in (tmp_path / "report.md").read_text()


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_flying_qualities_of_the_identified_modes(rq4a, tmp_path):
    """The time-domain stage identifies the modes in JSBSim runs; judged as the analytic ones.

    At the mission condition every identified mode lands on the analytic level (short period
    Level 3, Dutch roll Level 2): the identified zeta_sp and zeta_d are within the identification
    tolerance (0.01) of the model's, far from the nearest boundaries (0.15/0.20 and 0.080/0.241).
    """
    res = run_validation(rq4a, FlightCondition.named(rq4a, "mission"), tmp_path / "work",
                         stages=("linear", "time_domain"), category="B")
    fq, fi = res.flying_qualities, res.identified_flying_qualities
    assert fi is not None and set(res.identified_modes) == {"short_period", "phugoid", "dutch_roll", "roll"}
    assert fi.levels() == fq.levels()
    sp_id = res.identified_modes["short_period"].identified
    assert fi.mode("short_period").values()["zeta"] == sp_id.zeta
    assert fi.mode("short_period").values()["cap_per_g_s2"] == pytest.approx(
        sp_id.wn_rad_s ** 2 / fq.inputs.n_alpha_g_per_rad, rel=1e-12)
    written = write_report(res, tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    ident = summary["flying_qualities"]["jsbsim_identified"]["modes"]
    assert ident["dutch_roll"]["level"] == 2 and ident["short_period"]["level"] == 3
    assert "figure:flying_qualities_cap_zeta" in written
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| dutch_roll | Level 2 |" in md


def test_report_states_the_frame_and_the_spiral_determinacy(mission_result, tmp_path):
    write_report(mission_result, tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["derivative_frame"] == "stability"
    assert summary["determinacy"]["modes"]["spiral"]["sign_determined"] is False
    assert set(summary["frames"]) == {"stability", "body_fixed"}
    body = summary["frames"]["body_fixed"]
    assert body["modes"]["spiral"]["tau_s"] == pytest.approx(-604.0, abs=0.5)
    assert body["determinacy"]["modes"]["spiral"]["sign_determined"] is True
    md = (tmp_path / "report.md").read_text()
    assert "Derivative frame **stability**" in md
    assert "## Derivative frames (analytic model at this condition)" in md
    spiral = next(line for line in md.splitlines() if line.startswith("| spiral | tau"))
    assert "not determined by the data" in spiral


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


def test_run_command_at_a_condition_that_cannot_trim_exits_2(tmp_path, capsys):
    from test_faults import _main        # the command line in this process (no interpreter start-up)
    r = _main(capsys, "run", "--quiet", "--altitude-m", "10000", "--speed-kt", "60", "--out", tmp_path / "out")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "C_L" in r.stderr
    assert not (tmp_path / "out" / "summary.json").exists()


@pytest.mark.slow
def test_full_main_job_passes_at_mission(rq4a, tmp_path):
    """Every stage, as `rq4-verify run` does (about a minute)."""
    res = run_validation(rq4a, FlightCondition.named(rq4a, "mission"), tmp_path)
    stages = {c.stage for c in res.checks}
    assert {"trim", "linearization", "time_domain", "frequency"} <= stages
    failed = [c for c in res.checks if not c.passed]
    assert not failed, "\n".join(f"{c.name}: {c.value} > {c.tolerance} {c.unit}" for c in failed)


def _check_values(result_or_summary) -> list:
    checks = (result_or_summary["checks"] if isinstance(result_or_summary, dict)
              else [c.to_dict() for c in result_or_summary.checks])
    return [(c["name"], c["value"], c["reference"], c["measured"], c["passed"]) for c in checks]


@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_records_in_parallel_give_the_same_check_values(rq4a, tmp_path):
    """The time-domain stage's records on one process and on two: identical check values (each
    worker loads the written XML and re-trims before every run; the order does not matter)."""
    from rq4verify.compare.flying.executor import ExecutorSpec

    cond = FlightCondition.named(rq4a, "mission")
    stages = ("trim", "time_domain")
    one = run_validation(rq4a, cond, tmp_path / "one", stages=stages, executor=ExecutorSpec(jobs=1))
    two = run_validation(rq4a, cond, tmp_path / "two", stages=stages, executor=ExecutorSpec(jobs=2))
    assert len(one.checks) > 40 and one.passed
    assert _check_values(one) == _check_values(two)
    assert one.jsbsim_steps == sum(r["n_steps"] for r in one.records)
    assert two.jsbsim_steps == sum(r["n_steps"] for r in two.records)
    # each worker flies a record length's no-input baseline once (Simulator.run): two workers
    # fly each at most once more than one does
    extra = sum(r["n_steps"] for r in one.records if r["key"].startswith("time/"))
    assert one.jsbsim_steps <= two.jsbsim_steps <= one.jsbsim_steps + extra
    assert {r["key"] for r in two.records} >= {"time/elevator_step", "modes/phugoid", "bias/roll"}


@pytest.mark.slow
def test_run_jobs_1_and_2_write_identical_check_values(tmp_path):
    """``rq4-verify run --jobs 1`` and ``--jobs 2``: the same summary.json check values."""
    docs = {}
    for jobs in (1, 2):
        r = _cli("run", "--quiet", "--jobs", str(jobs), "--out", str(tmp_path / f"j{jobs}"), cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        docs[jobs] = json.loads((tmp_path / f"j{jobs}" / "summary.json").read_text())
    assert _check_values(docs[1]) == _check_values(docs[2])
    assert docs[1]["experiment_design"] == docs[2]["experiment_design"]
    assert docs[2]["executor"]["jobs"] == 2
    # the no-input baselines are flown once per worker (Simulator.run): two workers fly more
    assert docs[1]["jsbsim_steps"] <= docs[2]["jsbsim_steps"]
