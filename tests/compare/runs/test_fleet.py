"""The fleet table on a few models: rows, reasons, files, resuming, bad input.

The whole installed fleet runs in the benchmark (bench/run_bench.py, case ``fleet``); here a JSBSim
root of three models copied from the installed package: the 737 (an airborne initialization file,
trims, extracts, flies), SGS (a glider: no engine) and blank (JSBSim does not load it).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from rq4verify._cache import seal
from rq4verify.compare.flying.executor import ExecutorSpec
from rq4verify.compare.report.fleet_report import write_fleet
from rq4verify.compare.runs import fleet as fl
from rq4verify.compare.verdicts.tolerances import Tolerances, default_tolerances
from rq4verify.nonlinear.jsbsim_model import installed_root, jsbsim_version

from test_faults import _main   # the command line in this process

CLI = [sys.executable, "-m", "rq4verify.compare.cli"]
MODELS = ("737", "SGS", "blank")


@pytest.fixture(scope="module")
def root(tmp_path_factory) -> Path:
    """A JSBSim root of its own: three models of the installed fleet, its engines and systems."""
    src, dst = installed_root(), tmp_path_factory.mktemp("jsbsim_root")
    for sub in ("engine", "systems"):
        shutil.copytree(src / sub, dst / sub)
    for name in MODELS:
        shutil.copytree(src / "aircraft" / name, dst / "aircraft" / name)
    return dst


@pytest.fixture(scope="module")
def first(root, tmp_path_factory):
    """The fleet of ``root`` run once (one process), its folder."""
    out = tmp_path_factory.mktemp("fleet")
    res = fl.run_fleet(fl.fleet_models(root), out)
    write_fleet(res, out)
    return res, out


def test_every_model_has_a_row_with_its_status_and_reason(first):
    res, _ = first
    rows = {r.model.name: r for r in res.results}
    assert list(rows) == sorted(MODELS, key=str)
    assert rows["SGS"].status == "no_engine" and rows["SGS"].cause == "no engine"
    assert rows["blank"].status == "not_loaded" and "JSBSim could not load" in rows["blank"].reason
    b737 = rows["737"]
    # its own airborne initialization file, not the cruise rule
    assert b737.condition.source == "initialization file cruise_init" and len(b737.attempts) == 1
    assert b737.condition.altitude_m == pytest.approx(9144.0, abs=1.0)
    # the extraction against FGLinearization: short period, phugoid, Dutch roll (omega, zeta), roll
    # and spiral (tau), each within the pure-gain class (0.1 % / 0.005)
    modal = [c for c in b737.checks if c.stage == "jsbsim_linearization"]
    assert len(modal) == 8 and all(c.passed for c in modal), [c.describe() for c in modal if not c.passed]
    worst, _ = b737.worst_mode()
    assert worst.value <= worst.tolerance
    # the flight verification: the designed step on each surface, 15 channels, each within 1 %
    flight = [c for c in b737.checks if c.stage == "time_domain"]
    assert len(flight) == 15 and all(c.passed for c in flight), [c.describe() for c in flight if not c.passed]
    assert {c.name.split(".")[1] for c in flight} == {"elevator_step", "aileron_step", "rudder_step"}
    assert b737.flight == "run: 15 passed, 0 failed, 0 not judged of 15"
    # the linearity envelope per surface: the largest flown step within 1 % and 3 % on every channel
    assert [p.split(" 1 % to ")[0] for p in b737.envelope.split("; ")] == ["elevator", "aileron", "rudder"]
    assert b737.status == "passed" and len(b737.checks) == 23
    assert res.verdict.n_passed == 1 and res.verdict.n_failed == 0 and res.verdict.n_not_judged == 2


def test_table_files_and_the_short_table(first):
    res, out = first
    df = pd.read_csv(out / "fleet.csv")
    assert list(df.columns) == list(fl.FLEET_COLUMNS)
    assert list(df["model"]) == list(MODELS) and list(df["status"]) == ["passed", "no_engine", "not_loaded"]
    r737 = df[df["model"] == "737"].iloc[0]
    assert r737["n_checks"] == r737["n_passed"] == 23 and r737["n_not_judged"] == 0
    assert r737["flight"].startswith("run: 15 passed") and r737["envelope"].startswith("elevator 1 % to ")
    doc = json.loads((out / "fleet.json").read_text())
    assert doc["jsbsim_version"] == jsbsim_version() and doc["counts"]["no_engine"] == 1
    assert {h["reason"]: h["models"] for h in doc["reasons"]} == {
        "every check passed": ["737"], "no engine": ["SGS"], "JSBSim does not load it": ["blank"]}
    md = (out / "fleet.md").read_text()
    assert res.date in md and f"JSBSim {jsbsim_version()}" in md and "3 computed, 0 reused" in md
    assert "| not loaded | JSBSim does not load it | 1 | blank |" in md
    page = (out / "fleet.html").read_text()
    assert "NOT JUDGED" in page and "no engine" in page and "<table class='sortable'>" in page


@pytest.mark.slow   # recomputes the 737 with its flights (11 s each): the fast suite stays within 3 min
def test_rerun_reuses_what_is_unchanged_and_recomputes_what_changed(first, root, tmp_path):
    res, out = first
    work = tmp_path / "fleet"
    shutil.copytree(out, work)
    again = fl.run_fleet(fl.fleet_models(root), work)
    assert again.n_reused == 3 and all(r.reused for r in again.results)
    pd.testing.assert_frame_equal(again.to_pandas(timing=False), res.to_pandas(timing=False))
    # the same models at another root are other inputs (the root is part of the key)
    own = tmp_path / "root"
    shutil.copytree(root, own)
    assert fl.run_fleet(fl.fleet_models(own), work).n_reused == 0
    # a model's file edited: that model alone is computed again
    xml = own / "aircraft" / "SGS" / "SGS.xml"
    xml.write_text(xml.read_text() + "\n<!-- edited -->\n")
    again = fl.run_fleet(fl.fleet_models(own), work)
    assert [r.model.name for r in again.results if not r.reused] == ["SGS"]
    # other tolerances: every model's key changes
    over = tmp_path / "tol.toml"
    over.write_text("[jsbsim_linearization]\nwn_rel = 2e-3\n")
    other = Tolerances.load_overrides(over)
    assert other.sha256 != default_tolerances().sha256
    fresh = tmp_path / "fresh"
    shutil.copytree(out, fresh)
    assert fl.run_fleet(fl.fleet_models(root), fresh, tolerances=other).n_reused == 0


@pytest.mark.slow   # recomputes the 737 with its flights (11 s each): the fast suite stays within 3 min
def test_a_damaged_or_edited_record_is_computed_again(first, root, tmp_path):
    _, out = first
    work = tmp_path / "fleet"
    shutil.copytree(out, work)
    rec_sgs = work / "models" / "SGS" / "model.json"
    rec_sgs.write_text(rec_sgs.read_text()[:40])                  # torn
    rec = work / "models" / "737" / "model.json"
    doc = json.loads(rec.read_text())
    worst = next(c for c in doc["checks"] if c["stage"] == "jsbsim_linearization")
    worst["value"] = 10 * worst["tolerance"]                      # a stored value beyond tolerance
    rec.write_text(json.dumps(doc))                               # its digest no longer matches
    again = fl.run_fleet(fl.fleet_models(root), work)
    rows = {r.model.name: r for r in again.results}
    assert not rows["SGS"].reused and rows["SGS"].status == "no_engine"
    assert not rows["737"].reused and rows["737"].status == "passed"
    # sealed again (whoever can write the folder can write a matching digest): reused, and the
    # verdict derived from the stored values, never taken from the record
    doc = json.loads(rec.read_text())
    next(c for c in doc["checks"] if c["stage"] == "jsbsim_linearization")["value"] = 10 * worst["tolerance"]
    rec.write_text(json.dumps(seal(doc)))
    third = fl.run_fleet(fl.fleet_models(root), work)
    row = next(r for r in third.results if r.model.name == "737")
    assert row.reused and row.status == "failed"
    # --verify-reused computes it again and fails the fleet on the difference
    fourth = fl.run_fleet(fl.fleet_models(root), work, verify_reused=3)
    assert fourth.n_verified == 3 and len(fourth.verification_failures) == 1
    assert fourth.verification_failures[0].startswith("737: stored model differs from its recomputation in")
    assert fourth.verdict.n_failed == 1


@pytest.mark.slow   # recomputes the 737 with its flights (11 s each): the fast suite stays within 3 min
def test_verify_reused_finds_nothing_on_an_untouched_folder(first, root, tmp_path):
    _, out = first
    work = tmp_path / "fleet"
    shutil.copytree(out, work)
    res = fl.run_fleet(fl.fleet_models(root), work, verify_reused=3)
    assert res.n_reused == 3 and res.n_verified == 3 and res.verification_failures == ()


@pytest.mark.slow   # recomputes the 737 with its flights (11 s each): the fast suite stays within 3 min
def test_two_processes_give_the_same_table(first, root, tmp_path):
    res, _ = first
    two = fl.run_fleet(fl.fleet_models(root), tmp_path / "fleet", executor=ExecutorSpec(jobs=2))
    pd.testing.assert_frame_equal(two.to_pandas(timing=False), res.to_pandas(timing=False))


def test_reason_histogram_counts_models_by_status_and_cause():
    m = lambda n: fl.FleetModel(n, "/r", False, "0" * 64)   # noqa: E731
    rows = [fl.FleetModelResult(m("a"), "no_trim", cause="engine not running"),
            fl.FleetModelResult(m("b"), "no_engine", cause="no engine"),
            fl.FleetModelResult(m("c"), "no_trim", cause="engine not running"),
            fl.FleetModelResult(m("d"), "no_trim", cause="udot doesn't appear to be trimmable")]
    hist = fl.reason_histogram(rows)
    assert [(h.status, h.reason, h.models) for h in hist] == [
        ("no_trim", "engine not running", ("a", "c")),
        ("no_trim", "udot doesn't appear to be trimmable", ("d",)),
        ("no_engine", "no engine", ("b",))]


def test_cli_unknown_model_exits_2_with_the_closest_names(tmp_path, capsys):
    out = tmp_path / "fleet"
    p = _main(capsys, "fleet", "--models", "737,c172", "--out", out)     # in this process: no interpreter
    assert p.returncode == 2, p.stderr
    assert "no JSBSim model 'c172'" in p.stderr and "closest: c172x" in p.stderr
    assert "Traceback" not in p.stderr and not out.exists()      # nothing written


def test_cli_root_that_is_not_a_directory_exits_2(tmp_path, capsys):
    p = _main(capsys, "fleet", "--jsbsim-root", tmp_path / "nowhere", "--out", tmp_path / "o")
    assert p.returncode == 2 and "is not a directory" in p.stderr and not (tmp_path / "o").exists()


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_cli_writes_the_table_and_exits_3_when_models_are_not_verified(root, tmp_path):
    out = tmp_path / "fleet"
    p = subprocess.run(CLI + ["fleet", "--jsbsim-root", str(root), "--models", "SGS,blank", "--jobs", "2",
                              "--out", str(out), "--quiet"], capture_output=True, text=True)
    assert p.returncode == 3, p.stderr
    assert "2 models: 1 no engine, 1 not loaded" in p.stdout
    assert {f.name for f in out.iterdir()} >= {"fleet.csv", "fleet.html", "fleet.json", "fleet.md", "models"}
    again = subprocess.run(CLI + ["fleet", "--jsbsim-root", str(root), "--models", "SGS,blank", "--json",
                                  "--out", str(out)], capture_output=True, text=True)
    doc = json.loads(again.stdout)
    assert again.returncode == 3 and doc["n_reused"] == 2


def test_a_subset_run_keeps_the_other_models_records(first, root, tmp_path):
    res, out = first
    work = tmp_path / "fleet"
    shutil.copytree(out, work)
    sub = fl.run_fleet(fl.fleet_models(root, ["SGS"]), work)
    assert [r.model.name for r in sub.results] == ["SGS"] and sub.n_reused == 1
    assert fl.run_fleet(fl.fleet_models(root), work).n_reused == 3    # the 737 and blank were kept


def test_flight_text_counts_the_failed_checks_that_carry_a_cause():
    from rq4verify.compare.verdicts.causes import Cause
    from rq4verify.compare.verdicts.checks import Check
    ok = Check("time.elevator_step.q_dps.nrmse", "time_domain", 0.4, 1.0, "%", True)
    bad = Check("time.elevator_step.h_m.nrmse", "time_domain", 3.7, 1.0, "%", False)
    worse = Check("time.rudder_step.p_dps.nrmse", "time_domain", 1.9, 0.5, "%", False)
    causes = {bad.name: (Cause("amplitude", 0.02, "x"), Cause("altitude_model", 0.015, "y"), Cause("amplitude", 0.01, "z"))}
    text = fl._flight_text([ok, bad, worse], causes)
    # the worst by its ratio to the tolerance (3.8 against 3.7), without a cause
    assert text == ("run: 1 passed, 2 failed, 0 not judged of 3; 1 of 2 failed with a measured cause; worst "
                    "time.rudder_step.p_dps.nrmse: 1.900 % > 0.500 % (no measured cause)")
    assert fl._flight_text([ok, bad], causes).endswith("1 of 1 failed with a measured cause; worst "
                                                      "time.elevator_step.h_m.nrmse: 3.70 % > 1.00 % (amplitude, altitude_model)")
    assert fl._flight_text([ok], {}) == "run: 1 passed, 0 failed, 0 not judged of 1"


def test_envelope_text_is_the_smallest_limit_over_a_surfaces_channels():
    from rq4verify.compare.runs.jsbsim_run import EnvelopeEntry
    e = lambda s, ch, l1, l3: EnvelopeEntry(s, ch, (0.1, 0.3, 1.0), (0.0, 0.0, 0.0), {"1%": l1, "3%": l3}, {})  # noqa: E731
    entries = [e("elevator", "q_dps", 0.3, 1.0), e("elevator", "h_m", 0.1, 0.3), e("aileron", "p_dps", None, 0.1)]
    assert fl._envelope_text(entries) == "elevator 1 % to 0.1 deg, 3 % to 0.3 deg; aileron 1 % to -, 3 % to 0.1 deg"
    assert fl._envelope_text(()).startswith("not flown")
