"""Batch configurations: expansion, validation errors naming the field, runs and the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from rq4verify.compare.report.batch_report import write_batch
from rq4verify.compare.report.run_report import write_report
from rq4verify.compare.runs.batch import INPUT_SETS, BatchConfigError, load_batch_config, run_batch

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "batch.toml"
CLI = [sys.executable, "-m", "rq4verify.compare.cli"]


def _cfg(tmp_path, text: str) -> Path:
    p = tmp_path / "batch.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_example_config_expands():
    cfg = load_batch_config(EXAMPLE)
    ids = [c.case_id for c in cfg.cases]
    assert ids == ["mission", "seed-amplitude_deg=0.1", "seed-amplitude_deg=0.3",
                   "envelope-altitude_m=5000-speed_kt=300", "envelope-altitude_m=5000-speed_kt=360",
                   "envelope-altitude_m=12000-speed_kt=300", "envelope-altitude_m=12000-speed_kt=360"]
    mission = cfg.cases[0]
    assert (mission.altitude_m, mission.speed_kt, mission.condition_name) == (10000.0, 320.0, "mission")
    assert mission.stages == INPUT_SETS["all"] and mission.amplitude_deg == 0.1
    assert cfg.cases[2].amplitude_deg == 0.3 and cfg.cases[2].altitude_m == 3048.0
    assert cfg.cases[3].stages == INPUT_SETS["modes"] and cfg.cases[3].condition_name == "custom"


def test_derivative_frame_list_expands_into_both_frames(tmp_path):
    cfg = load_batch_config(_cfg(tmp_path, '[[case]]\nid = "m"\ncondition = "mission"\n'
                                           'derivative_frame = ["stability", "body_fixed"]\n'
                                           '[[case]]\nid = "d"\ncondition = "mission"\n'))
    assert [(c.case_id, c.derivative_frame) for c in cfg.cases] == [
        ("m-derivative_frame=stability", "stability"), ("m-derivative_frame=body_fixed", "body_fixed"),
        ("d", "stability")]     # the RQ-4A file's own frame


def test_stages_replace_input_set_and_relative_aircraft_path(tmp_path):
    from importlib import resources
    (tmp_path / "ac").mkdir()
    (tmp_path / "ac" / "copy.toml").write_text(
        resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"), encoding="utf-8")
    cfg = load_batch_config(_cfg(tmp_path, '[defaults]\ninput_set = "steps"\naircraft = "ac/copy.toml"\n'
                                           '[[case]]\nid = "a"\ncondition = "seed"\nstages = ["trim", "linear"]\n'
                                           '[[case]]\nid = "b"\ncondition = "seed"\n'))
    a, b = cfg.cases
    assert a.stages == ("linear", "trim") and a.input_set == "custom"
    assert b.stages == INPUT_SETS["steps"]
    assert a.aircraft_label == str(tmp_path / "ac" / "copy.toml")


@pytest.mark.parametrize("text, field, message", [
    ('[[case]]\ncondition = "mission"\n', "case[1].id", "missing; every case needs an id"),
    ('[[case]]\nid = "a b"\ncondition = "mission"\n', "case[1].id", "'a b' is not a safe name"),
    ('[[case]]\nid = "../esc"\ncondition = "mission"\n', "case[1].id", "'../esc' is not a safe name"),
    ('[[case]]\nid = "/abs"\ncondition = "mission"\n', "case[1].id", "is not a safe name"),
    ('[[case]]\nid = ".."\ncondition = "mission"\n', "case[1].id", "is not a safe name"),
    ('[[case]]\nid = "a\\u0000b"\ncondition = "mission"\n', "case[1].id", "'a\\x00b' is not a safe name"),
    ('[[case]]\nid = "a\\u001bb"\ncondition = "mission"\n', "case[1].id", "is not a safe name"),
    ('[[case]]\nid = "%s"\ncondition = "mission"\n' % ("x" * 5000), "case[1].id",
     "is 5000 characters long, more than 120"),
    ('[[case]]\nid = "%s"\naltitude_m = [3000, 5000]\nspeed_kt = 300\n' % ("x" * 110), "case[1].id",
     "the expanded id is 126 characters long, more than 120"),
    ('[[case]]\nid = "a"\ncondition = "mission"\nstages = ["audit", "xml"]\n', "case[1].stages",
     "runs no check: include at least one of trim, linearization, time_domain, frequency"),
    ('[[case]]\nid = "a"\naltitude_m = [%s]\nspeed_kt = [%s]\ninput_set = "modes"\n'
     % (", ".join(["3000"] * 10000), ", ".join(["300"] * 10000)), "case[1]",
     "expands to 100,000,000 cases (10000 x 10000), 0 before it: more than 10,000 in all"),
    ('[[case]]\nid = "a"\ncondition = "mission"\namplitude = 2\n', "case[1].amplitude",
     "unknown field; expected one of id, aircraft"),
    ('[[case]]\nid = "a"\n', "case[1].condition", "missing; give condition"),
    ('[[case]]\nid = "a"\ncondition = "cruise"\n', "case[1].condition",
     "'cruise' is not a condition of rq4a (embedded) (known: mission, reference, seed)"),
    ('[[case]]\nid = "a"\ncondition = "mission"\naltitude_m = 1000\n', "case[1].condition",
     "either condition or altitude_m and speed_kt"),
    ('[[case]]\nid = "a"\naltitude_m = 1000\n', "case[1].speed_kt", "give both altitude_m and speed_kt"),
    ('[[case]]\nid = "a"\naltitude_m = 1000\nspeed_kt = "fast"\n', "case[1].speed_kt", "finite number"),
    ('[[case]]\nid = "a"\naltitude_m = 1000\nspeed_kt = 2500\n', "case[1].speed_kt", "below 2000 kt"),
    ('[[case]]\nid = "a"\naltitude_m = 99000\nspeed_kt = 300\n', "case[1].altitude_m", "outside -500 .. 30000 m"),
    ('[[case]]\nid = "a"\ncondition = "mission"\namplitude_deg = 0\n', "case[1].amplitude_deg",
     "must be at least 0.001 deg (below, FGTrim's residual drift dominates) and at most 10 deg"),
    ('[[case]]\nid = "a"\ncondition = "mission"\namplitude_deg = 45\n', "case[1].amplitude_deg",
     "must be at least 0.001 deg (below, FGTrim's residual drift dominates) and at most 10 deg"),
    ('[[case]]\nid = "a"\ncondition = "mission"\ninput_set = "chirps"\n', "case[1].input_set",
     "unknown input set 'chirps'; expected one of modes, steps, sweeps, all"),
    ('[[case]]\nid = "a"\ncondition = "mission"\nstages = ["trim", "flutter"]\n', "case[1].stages",
     "unknown stage 'flutter'"),
    ('[[case]]\nid = "a"\ncondition = "mission"\namplitude_deg = []\n', "case[1].amplitude_deg", "empty list"),
    ('[[case]]\nid = "a"\ncondition = "mission"\naircraft = "nope.toml"\n', "case[1].aircraft", "not found"),
    ('[[case]]\nid = "a"\ncondition = "mission"\n[[case]]\nid = "a"\ncondition = "seed"\n', "case.id",
     "duplicate case id 'a'"),
    ('[defaults]\nid = "x"\n[[case]]\nid = "a"\ncondition = "mission"\n', "defaults.id", "unknown field"),
    ('[run]\nx = 1\n', "run", "unknown top-level field"),
    ('[defaults]\namplitude_deg = 1\n', "case", "no cases"),
    ('[[case]]\nid = "a"\ncondition = "mission"\nderivative_frame = "wind"\n', "case[1].derivative_frame",
     "must be one of stability, body_fixed"),
])
def test_config_errors_name_the_field(tmp_path, text, field, message):
    path = _cfg(tmp_path, text)
    with pytest.raises(BatchConfigError) as info:
        load_batch_config(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: field '{field}': "), msg
    assert message in msg, msg


@pytest.mark.parametrize("text, message", [
    ("id = = 1\n", "not valid TOML"),
])
def test_config_not_toml(tmp_path, text, message):
    with pytest.raises(BatchConfigError, match=message):
        load_batch_config(_cfg(tmp_path, text))


def test_missing_config_file(tmp_path):
    with pytest.raises(BatchConfigError, match="file not found"):
        load_batch_config(tmp_path / "absent.toml")


def test_config_that_is_a_directory(tmp_path):
    with pytest.raises(BatchConfigError, match="is a directory"):
        load_batch_config(tmp_path)


def test_config_with_a_byte_order_mark(tmp_path):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + b'[[case]]\nid = "a"\ncondition = "mission"\n')
    assert [c.case_id for c in load_batch_config(p).cases] == ["a"]


def test_bad_aircraft_file_in_config_is_a_data_file_error(tmp_path):
    from rq4verify.linear.errors import DataFileError
    (tmp_path / "bad.toml").write_text("schema_version = = 1\n", encoding="utf-8")
    with pytest.raises(DataFileError, match="bad.toml: not valid TOML"):
        load_batch_config(_cfg(tmp_path, '[[case]]\nid = "a"\ncondition = "mission"\naircraft = "bad.toml"\n'))


def test_run_batch_rows_and_reports(tmp_path):
    cfg = load_batch_config(_cfg(tmp_path, '[defaults]\ninput_set = "modes"\n'
                                           '[[case]]\nid = "seed"\ncondition = "seed"\n'
                                           '[[case]]\nid = "stall"\naltitude_m = 15000\nspeed_kt = 150\n'))
    out = tmp_path / "out"
    res = run_batch(cfg, out, report=write_report)
    written = write_batch(res, out)
    df = pd.read_csv(written["csv"])
    assert list(df["case_id"]) == ["seed", "stall"]
    assert list(df["status"]) == ["passed", "no_trim"]
    seed = df.iloc[0]
    assert seed["n_checks"] == 19 and seed["n_failed"] == 0 and bool(seed["passed"])
    assert seed["worst_value"] <= seed["worst_tolerance"]
    assert seed["report"] == "cases/seed/report.html" and seed["wall_time_s"] > 0
    assert "no level trim at 15000 m, 150.0 kt TAS" in df.iloc[1]["reason"]
    summary = json.loads((out / "cases" / "seed" / "summary.json").read_text())
    assert summary["passed"] and summary["condition"]["name"] == "seed"
    # a case that does not trim has no report, only its record (so a re-run reuses it)
    assert sorted(p.name for p in (out / "cases" / "stall").iterdir()) == ["case.json"]
    assert (out / "batch.html").read_text().rstrip().endswith("</html>")
    assert not res.passed and res.counts() == {"passed": 1, "failed": 0, "no_trim": 1, "error": 0,
                                               "not_judged": 0, "outside_data_envelope": 0}
    assert res.n_reused == 0

    again = run_batch(cfg, out, report=write_report)   # same configuration, data file and version: nothing runs
    assert again.n_reused == 2 and all(r.reused for r in again.results)
    assert again.to_pandas().to_csv(index=False) == res.to_pandas().to_csv(index=False)


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_batch_cli(tmp_path):
    cfg = _cfg(tmp_path, '[[case]]\nid = "mission"\ncondition = "mission"\ninput_set = "modes"\n')
    proc = subprocess.run(CLI + ["batch", str(cfg), "--out", str(tmp_path / "out"), "--jobs", "1"],
                          capture_output=True, text=True, timeout=180, env={**os.environ, "CI": "1"})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("PASS: 1 cases: 1 passed")
    assert (tmp_path / "out" / "cases" / "mission" / "report.html").is_file()
    figures = list((tmp_path / "out" / "cases" / "mission" / "figures").iterdir())
    assert figures and all(f.suffix == ".svg" for f in figures)
