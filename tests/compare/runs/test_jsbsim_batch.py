"""A JSBSim model as a batch case's aircraft (``aircraft = "jsbsim:NAME"``): run as
``run --aircraft jsbsim:NAME`` runs it, resumable under a key of the model's files; bad cases name
their field."""

from __future__ import annotations

import json

import pytest

from rq4verify.compare.cli import EXIT_BAD_INPUT, main

pytestmark = pytest.mark.jsbsim
pytest.importorskip("rq4verify.nonlinear.jsbsim_model")

CONFIG = '''
[[case]]
id = "b737"
aircraft = "jsbsim:737"
condition = "cruise_init"
input_set = "steps"

[[case]]
id = "rq4"
condition = "mission"
input_set = "modes"
'''


def test_a_jsbsim_model_and_a_data_file_in_one_batch(tmp_path, capsys):
    cfg = tmp_path / "b.toml"
    cfg.write_text(CONFIG)
    out = tmp_path / "out"
    assert main(["batch", str(cfg), "--out", str(out), "--json", "--quiet"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = {r["case"]["case_id"]: r for r in d["cases"]}
    b737 = rows["b737"]
    assert b737["status"] == "passed" and b737["case"]["aircraft_label"] == "jsbsim:737"
    assert b737["case"]["altitude_m"] == pytest.approx(9144.0, abs=1.0)       # cruise_init
    # the extraction against FGLinearization, then the 15 channels of the three designed steps
    assert b737["n_checks"] == 23 and b737["n_failed"] == 0
    summary = json.loads((out / "cases" / "b737" / "summary.json").read_text())
    assert summary["aircraft"] == "jsbsim:737" and summary["linearity_envelope"] == []   # steps: no envelope
    assert rows["rq4"]["status"] == "passed"
    # resumed: both reused, the verdicts derived again from their check values
    assert main(["batch", str(cfg), "--out", str(out), "--json", "--quiet"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["n_reused"] == 2 and [r["status"] for r in again["cases"]] == ["passed", "passed"]


@pytest.mark.parametrize("case, field, words", [
    ('aircraft = "jsbsim:7377"\ncondition = "cruise_init"', "case[1].aircraft", "737"),
    ('aircraft = "jsbsim:737"\ncondition = "nope"', "case[1].condition", "cruise_init"),
    ('aircraft = "jsbsim:737"\ncondition = "cruise_init"\nstages = ["trim"]', "case[1].stages", "data file"),
    ('aircraft = "jsbsim:737"\ncondition = "cruise_init"\ninput_set = "sweeps"', "case[1].input_set", "steps"),
    ('condition = "mission"\njsbsim_root = "x"', "case[1].jsbsim_root", "jsbsim:NAME"),
])
def test_bad_jsbsim_cases_name_their_field(tmp_path, capsys, case, field, words):
    cfg = tmp_path / "b.toml"
    cfg.write_text(f'[[case]]\nid = "c"\n{case}\n')
    assert main(["batch", str(cfg), "--out", str(tmp_path / "out")]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert field in err and words in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
