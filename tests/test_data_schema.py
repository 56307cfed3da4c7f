"""One data schema: every CSV, JSON and .mat that ``run``, ``bode``, ``sweep`` and ``export`` write
names every column with the vocabulary's name and its unit (:func:`rq4verify.vocabulary.unit_of`);
``export --run`` of the main job loads in scipy.io.loadmat and equals its CSVs; the step metrics
of every step are in summary.json and the report.

Columns: a CSV's header; in JSON, every key holding a series (a list of numbers), the step
metrics' fields, and the columns/units of the export's tables and the models' names/units; in a
.mat, the same tables and the models' StateName/StateUnit, InputName/InputUnit,
OutputName/OutputUnit.
"""

import csv
import json

import numpy as np
import pytest
from scipy.io import loadmat

from rq4verify.compare.cli import main
from rq4verify.vocabulary import FREQUENCY_RESPONSE_COLUMNS, unit_of

pytestmark = [pytest.mark.slow, pytest.mark.jsbsim]


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """The files of run, bode, sweep (2 points), export (json, mat) and export --run (json, mat)."""
    root = tmp_path_factory.mktemp("schema")
    assert main(["run", "--out", str(root / "run"), "--quiet"]) == 0
    assert main(["bode", "--out", str(root / "bode")]) == 0
    assert main(["sweep", "--altitude-m", "9000:10000:1000", "--speed-kt", "320:320:20",
                 "--out", str(root / "sweep"), "--quiet"]) == 0
    for fmt in ("json", "mat"):
        assert main(["export", "--out", str(root / f"model.{fmt}")]) == 0
        assert main(["export", "--run", str(root / "run"), "--out", str(root / f"run.{fmt}")]) == 0
    return root


def _header(path):
    with open(path, newline="") as fh:
        return next(csv.reader(fh))


def _columns(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return {c: [r[i] for r in rows[1:]] for i, c in enumerate(rows[0])}


def _json_names(doc, where, out):
    """(name, unit or None, where) of every column of a JSON document (module docstring)."""
    if isinstance(doc, dict):
        if {"columns", "units", "data"} <= set(doc):
            out += [(c, doc["units"][c], where) for c in doc["columns"]]
        if {"states", "state_units", "inputs", "input_units"} <= set(doc):
            for kind in ("state", "input", "output"):
                out += [(n, u, where) for n, u in zip(doc[f"{kind}s"], doc[f"{kind}_units"])]
        if {"linear", "nonlinear", "channel", "unit"} <= set(doc):        # a step-metrics entry
            out.append((doc["channel"], doc["unit"], where))
            out += [(k, None, where) for side in ("linear", "nonlinear") for k in doc[side]]
        for k, v in doc.items():
            if isinstance(v, list) and v and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                 for x in v):
                out.append((k, None, f"{where}/{k}"))
            else:
                _json_names(v, f"{where}/{k}", out)
    elif isinstance(doc, list):
        for i, x in enumerate(doc):
            _json_names(x, f"{where}[{i}]", out)
    return out


def _cell(c):
    return str(np.asarray(c).ravel()[0]) if np.size(c) else ""


def _mat_names(S, out, where="S"):
    """(name, unit, where) of every table and model of a loadmat(..., simplify_cells=False) dict."""
    for k, v in S.items():
        if k.startswith("__") or not (isinstance(v, np.ndarray) and v.dtype.names):
            continue
        s = v[0, 0]
        names = set(s.dtype.names)
        if {"columns", "units", "data"} <= names:
            units = s["units"][0, 0]
            out += [(_cell(c), _cell(units[_cell(c)]), f"{where}.{k}") for c in s["columns"][:, 0]]
        elif {"StateName", "StateUnit"} <= names:
            for kind in ("State", "Input", "Output"):
                out += [(_cell(n), _cell(u), f"{where}.{k}")
                        for n, u in zip(s[f"{kind}Name"][:, 0], s[f"{kind}Unit"][:, 0])]
        else:
            _mat_names({f: s[f] for f in names}, out, f"{where}.{k}")
    return out


def test_every_column_of_every_file_is_a_vocabulary_name_with_its_unit(outputs):
    files = {"csv": sorted(outputs.rglob("*.csv")), "json": sorted(outputs.rglob("*.json")),
             "mat": sorted(outputs.rglob("*.mat"))}
    # every command wrote its files: run's histories, bode's channels, the sweep table, the exports
    assert len([p for p in files["csv"] if p.parent.name == "histories"]) == 14
    assert len([p for p in files["csv"] if p.parent.name == "bode"]) == 8
    assert {"summary.json", "bode.json", "sweep.json", "model.json", "run.json"} <= {p.name for p in files["json"]}
    assert {p.name for p in files["mat"]} == {"model.mat", "run.mat"}
    names = []
    for p in files["csv"]:
        names += [(c, None, str(p.relative_to(outputs))) for c in _header(p)]
    for p in files["json"]:
        names += _json_names(json.loads(p.read_text()), str(p.relative_to(outputs)), [])
    for p in files["mat"]:
        names += _mat_names(loadmat(p), [], p.name)
    bad = {}
    for name, unit, where in names:
        try:
            got = unit_of(name)
        except KeyError as exc:
            bad.setdefault(name, f"{where}: {exc}")
            continue
        if unit is not None and got != unit:
            bad.setdefault(name, f"{where}: {name} says {got}, the file says {unit}")
    assert len(names) > 1000
    assert not bad, f"{len(bad)} names:\n" + "\n".join(bad[k] for k in sorted(bad))


def test_frequency_responses_of_run_and_bode_share_one_schema(outputs):
    run = sorted((outputs / "run" / "histories").glob("frequency_response_*.csv"))
    bode = sorted((outputs / "bode").glob("*.csv"))
    assert len(run) == len(bode) == 8
    assert {tuple(_header(p)) for p in run + bode} == {FREQUENCY_RESPONSE_COLUMNS}


def test_export_run_of_the_main_job_loads_in_scipy_and_equals_the_csvs(outputs):
    S = loadmat(outputs / "run.mat", simplify_cells=True)
    d = json.loads((outputs / "run.json").read_text())
    hist = outputs / "run" / "histories"
    for p in sorted(hist.glob("*.csv")):
        freq = p.stem.startswith("frequency_response_")
        group, key = ("frequency_responses", p.stem[len("frequency_response_"):]) if freq \
            else ("time_histories", p.stem)
        text = _columns(p)
        for c, cells in text.items():
            want = [float(x == "True") if c == "usable" else float(x) for x in cells]
            np.testing.assert_array_equal(np.asarray(S[group][key]["data"][c], dtype=float), want,
                                          err_msg=f"{p.name} {c} (.mat)")
            got = d[group][key]["data"][c]
            assert [float(x) for x in got] == want, f"{p.name} {c} (.json)"
    assert set(S["time_histories"]) == {"elevator_step", "elevator_ramp", "aileron_step", "aileron_ramp",
                                        "rudder_step", "rudder_ramp"}
    assert len(S["frequency_responses"]) == 8


def test_step_metrics_of_every_step_in_summary_and_report(outputs):
    summary = json.loads((outputs / "run" / "summary.json").read_text())
    steps = {m["record"] for m in summary["step_metrics"]}
    assert steps == {"elevator_step", "aileron_step", "rudder_step"}
    for m in summary["step_metrics"]:
        assert m["unit"] == unit_of(m["channel"])
        lin, nl = m["linear"], m["nonlinear"]
        assert lin["peak_time_s"] is not None and nl["peak_time_s"] is not None
        # the small-perturbation steps agree: peaks within 2 %, peak times within 1 s
        assert nl["peak"] == pytest.approx(lin["peak"], rel=0.02), m["channel"]
        assert nl["peak_time_s"] == pytest.approx(lin["peak_time_s"], abs=1.0), m["channel"]
    md = (outputs / "run" / "report.md").read_text()
    table = md.split("## Step metrics (linear / nonlinear)")[1].split("\n## ")[0]
    for m in summary["step_metrics"]:
        assert f"| {m['record']} | {m['model']} | {m['channel']} |" in table
