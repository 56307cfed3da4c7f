"""Caches that cannot lie (issue 23, findings 3, 4, 8): a cache key hashes the bytes that were
parsed, a reused point or case is re-judged from its values (never its stored word),
``--verify-reused`` recomputes a sample, and a batch keeps a summary row per case."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from test_aircraft_data_writer import dumps
from test_faults import _main
from hardening_cases import SWEEP_ONE, _doc


# --- findings 3, 4: caches that cannot lie ------------------------------------------------------

def test_f03_a_cache_key_hashes_the_bytes_that_were_parsed(tmp_path, monkeypatch):
    """AircraftSource.load parsed the file, then read it again to hash it: replaced in between,
    a result was stored under the other version's key (6 of 14 sweep points poisoned with the file
    toggled every 2 ms; with the file then stable a rerun said "reused 1" and short-period zeta
    0.2655 instead of 0.2986)."""
    import hashlib

    from rq4verify.compare.runs.source import AircraftSource
    from rq4verify.compare.runs.sweep import run_sweep
    from rq4verify.linear import aircraft_data

    text_a = dumps(_doc())
    text_b = dumps(_doc(lambda d: d["derivatives"]["longitudinal"]["Cm_q"].__setitem__(
        "value", 1.5 * d["derivatives"]["longitudinal"]["Cm_q"]["value"])))
    f = tmp_path / "toggled.toml"
    f.write_text(text_a, encoding="utf-8")
    real = aircraft_data.parse_aircraft

    def parse_then_replace(doc, path="<dict>"):        # the file changes right after the parse
        parsed = real(doc, path)
        f.write_text(text_b, encoding="utf-8")
        return parsed
    monkeypatch.setattr(aircraft_data, "parse_aircraft", parse_then_replace)
    source = AircraftSource.load(f)
    monkeypatch.undo()
    assert source.sha256 == hashlib.sha256(text_a.encode("utf-8")).hexdigest()
    first = run_sweep(source, [10000.0], [320.0], tmp_path / "out")
    stable = run_sweep(AircraftSource.load(f), [10000.0], [320.0], tmp_path / "out")   # now b, stable
    assert (stable.n_computed, stable.n_reused) == (1, 0)
    fresh = run_sweep(AircraftSource.load(f), [10000.0], [320.0], tmp_path / "fresh")
    zeta = stable.points[0].analytic_modes.short_period_zeta
    assert zeta == fresh.points[0].analytic_modes.short_period_zeta
    assert zeta != first.points[0].analytic_modes.short_period_zeta




def _edit_point(out: Path, edit, reseal: bool) -> Path:
    from rq4verify._cache import seal
    f = next((out / "points").glob("*.json"))
    d = json.loads(f.read_text())
    edit(d)
    f.write_text(json.dumps(seal(d) if reseal else d, indent=1), encoding="utf-8")
    return f


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_f04a_a_point_file_edited_to_pass_is_not_taken_for_its_word(tmp_path, capsys):
    """A point file edited to JSBSim alpha 42 deg (analytic 0.33 deg) was reused as "validated"
    and the sweep passed. Now: the edit breaks the point's content digest (a miss: computed
    again); an edit that also writes a matching digest is reused, but its verdict is derived from
    its values against the current tolerances: mismatch, FAIL."""
    import math

    out = tmp_path / "out"
    assert _main(capsys, *SWEEP_ONE, "--out", out).returncode == 0
    first = json.loads(next((out / "points").glob("*.json")).read_text())

    def alpha_42(d):
        d["jsbsim_trim"]["alpha_rad"] = math.radians(42.0)
    _edit_point(out, alpha_42, reseal=False)
    proc = _main(capsys, *SWEEP_ONE, "--out", out, "--json")
    assert proc.returncode == 0 and json.loads(proc.stdout)["n_computed"] == 1     # recomputed
    again = json.loads(next((out / "points").glob("*.json")).read_text())
    drop = ("wall_time_s", "digest")
    assert {k: v for k, v in again.items() if k not in drop} == {k: v for k, v in first.items() if k not in drop}
    _edit_point(out, alpha_42, reseal=True)                                         # a careful planter
    proc = _main(capsys, *SWEEP_ONE, "--out", out)
    assert proc.returncode == 1 and "1 mismatch" in proc.stdout and "computed 0, reused 1" in proc.stdout
    assert "MISMATCH 10000 m, 320 kt: trim.alpha_deg: 40.2393 deg > 0.0100 deg" in proc.stderr   # 42 - 1.76


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_f04c_verify_reused_catches_a_planted_point_whose_values_pass(tmp_path, capsys):
    """The trust model's last line: a re-sealed point with plausible values that pass its checks
    is reused; --verify-reused N computes N reused points again and fails on any difference."""
    out = tmp_path / "out"
    assert _main(capsys, *SWEEP_ONE, "--out", out).returncode == 0

    def nudge(d):                             # both sides 0.1 % off: every check still passes
        for side in ("analytic_modes", "jsbsim_modes", "compared_modes"):
            d[side]["dutch_roll_zeta"] *= 1.001
    _edit_point(out, nudge, reseal=True)
    proc = _main(capsys, *SWEEP_ONE, "--out", out, "--json")
    assert proc.returncode == 0 and json.loads(proc.stdout)["n_reused"] == 1      # undetectable alone
    proc = _main(capsys, *SWEEP_ONE, "--out", out, "--verify-reused", 5)
    assert proc.returncode == 1
    assert "1 reused computed again: 1 DIFFER" in proc.stdout
    assert "REUSED DIFFERS 10000 m, 320 kt: stored point differs from its recomputation in analytic_modes, " \
           "jsbsim_modes, compared_modes" in proc.stderr
    proc = _main(capsys, *SWEEP_ONE, "--out", out, "--verify-reused", 5)          # the truth was stored
    assert proc.returncode == 0 and "1 reused computed again: all the same" in proc.stdout


def _edit_record(out: Path, case_id: str, edit, reseal: bool) -> None:
    from rq4verify._cache import seal
    f = out / "cases" / case_id / "case.json"
    d = json.loads(f.read_text())
    edit(d)
    f.write_text(json.dumps(seal(d) if reseal else d, indent=1), encoding="utf-8")


def test_f04b_a_no_trim_case_record_edited_to_passed_does_not_pass_the_batch(tmp_path, capsys):
    """A no-trim case.json edited to status "passed" made `batch` exit 0. Now the edit breaks the
    record's digest (computed again); re-sealed, a verdict without checks is not taken either."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "low"\naltitude_m = 15000\nspeed_kt = 150\ninput_set = "modes"\n',
                   encoding="utf-8")
    out = tmp_path / "out"
    assert _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", out).returncode == 1
    for reseal in (False, True):
        _edit_record(out, "low", lambda d: d.update(status="passed", passed=True), reseal)
        proc = _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", out)
        assert proc.returncode == 1, proc.stdout
        assert "1 no trim, 0 error; computed 1, reused 0" in proc.stdout


def test_f04c_batch_verify_reused_catches_a_planted_case_whose_values_pass(tmp_path, capsys):
    """A re-sealed case record with a check value nudged within its tolerance is reused (its
    verdict, derived again, passes); --verify-reused computes it again and fails the batch."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "m"\ncondition = "mission"\ninput_set = "modes"\n', encoding="utf-8")
    out = tmp_path / "out"
    assert _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", out).returncode == 0

    def nudge(d):
        c = next(c for c in d["checks"] if c["name"] == "trim.alpha_deg")
        c["value"] = 0.5 * c["tolerance"]
    _edit_record(out, "m", nudge, reseal=True)
    proc = _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", out)
    assert proc.returncode == 0 and "computed 0, reused 1" in proc.stdout
    proc = _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", out, "--verify-reused", 3)
    assert proc.returncode == 1 and "1 reused computed again: 1 DIFFER" in proc.stdout
    assert "REUSED DIFFERS m: stored case differs from its recomputation in worst_check, worst_value, " \
           "checks" in proc.stderr
    proc = _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", out, "--verify-reused", 3)
    assert proc.returncode == 0 and "all the same" in proc.stdout


def _check_rule_holds(checks) -> None:
    """Every judged check's verdict is check_passes of its values (what a reused case is judged by)."""
    from rq4verify.compare.verdicts.checks import check_passes
    judged = [c for c in checks if not c.not_judged]
    assert judged
    wrong = [c for c in judged if c.passed != check_passes(c.value, c.tolerance)]
    assert not wrong, wrong


@pytest.mark.parametrize("name", ["rq4a", "nt33a"])
def test_every_judged_check_follows_the_rule_a_reused_case_is_judged_by(tmp_path, name):
    from rq4verify.compare.runs.pipeline import run_validation
    from rq4verify.linear import load_aircraft
    from rq4verify.linear.flight_condition import FlightCondition

    ac = load_aircraft(name)
    result = run_validation(ac, FlightCondition.named(ac, ac.default_condition), tmp_path / "work",
                            stages=("audit", "linear", "xml", "trim", "linearization"))
    _check_rule_holds(result.checks)


@pytest.mark.slow
def test_every_judged_check_of_the_main_job_follows_the_rule_a_reused_case_is_judged_by(tmp_path):
    from rq4verify.compare.runs.pipeline import run_validation
    from rq4verify.linear import default_aircraft
    from rq4verify.linear.flight_condition import FlightCondition

    ac = default_aircraft()
    _check_rule_holds(run_validation(ac, FlightCondition.named(ac, "mission"), tmp_path / "work").checks)


def test_f08_the_batch_keeps_a_summary_row_per_case_not_its_report(tmp_path, monkeypatch):
    """`batch` kept every case's report bytes in the parent until the end: parent RSS 77 -> 234 MB
    over 20 `all` cases. Each case is written as it arrives and only its row is kept: with cases of
    4 MB of report each, the memory the parent holds stays flat (tracemalloc, Python's own count)."""
    import tracemalloc

    from rq4verify.compare.runs import batch

    size = 4_000_000

    def fake_case(task):
        return batch.CaseResult(case=task.case, status="passed", n_checks=1,
                                report_files=("report.html",), files={"report.html": os.urandom(size)})
    monkeypatch.setattr(batch, "run_case", fake_case)
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "c"\ninput_set = "modes"\naltitude_m = 10000\n'
                   f'speed_kt = [{", ".join(str(250 + k) for k in range(20))}]\n', encoding="utf-8")
    config = batch.load_batch_config(cfg)
    held = []
    real_save = batch.CaseStore.save

    def save(self, res):
        out = real_save(self, res)
        held.append(tracemalloc.get_traced_memory()[0])
        return out
    monkeypatch.setattr(batch.CaseStore, "save", save)
    tracemalloc.start()
    try:
        result = batch.run_batch(config, tmp_path / "out")
    finally:
        tracemalloc.stop()
    assert result.passed and len(held) == 20
    assert held[-1] - held[1] < 2 * size, [round(h / 1e6, 1) for h in held]
