"""``rq4-verify export --run DIR``: a run's time histories, frequency responses and step metrics as
.json and .mat, read back by independent readers (json, scipy.io.loadmat) equal to the CSVs."""

import json

import numpy as np
import pandas as pd
import pytest
from scipy.io import loadmat

from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.vocabulary import FREQUENCY_RESPONSE_COLUMNS, HISTORY_COLUMNS, unit_of


def _csv_text(path) -> dict:
    """``{column: [cell text]}``, read by the csv module (an independent reader)."""
    import csv
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return {c: [r[i] for r in rows[1:]] for i, c in enumerate(rows[0])}


@pytest.fixture
def run_dir(tmp_path):
    """A run folder as ``rq4-verify run`` writes it (the CSVs through pandas, as write_report does)."""
    d = tmp_path / "run"
    (d / "histories").mkdir(parents=True)
    rng = np.random.default_rng(25)
    t = np.arange(0.0, 3.0, 0.05)
    h = pd.DataFrame({c: (t if c == "t_s" else rng.normal(size=t.size) / 7.0) for c in HISTORY_COLUMNS})
    h["q_dps_linear"] = h["q_dps"] * (1 + 1e-3)
    h.to_csv(d / "histories" / "elevator_step.csv", index=False)
    w = np.geomspace(0.01, 10.0, 40)
    f = pd.DataFrame({"omega_rad_s": w, "magnitude_db": -20 * np.log10(w), "phase_deg": -np.degrees(np.arctan(w)),
                      "coherence": np.linspace(0.5, 1.0, w.size), "random_error": np.linspace(0.1, 0.0, w.size),
                      "usable": w > 0.1})
    f.to_csv(d / "histories" / "frequency_response_q_elevator.csv", index=False)
    info = {k: 0.1 for k in ("rise_time_s", "settling_time_s", "overshoot_pct", "undershoot_pct", "peak",
                             "peak_time_s", "steady_state")}
    summary = {"aircraft": "rq4a", "verdict": "PASS", "condition": {"name": "mission", "altitude_m": 10000.0},
               "step_metrics": [{"record": "elevator_step", "model": "altitude-coupled", "channel": "q_dps",
                                 "unit": "deg/s", "window_end_s": 3.0, "linear": info,
                                 "nonlinear": {**info, "overshoot_pct": None}}]}
    (d / "summary.json").write_text(json.dumps(summary))
    # a file that would leave a mark if anything in the folder were executed
    (d / "histories" / "evil.py").write_text(f"open({str(tmp_path / 'ran')!r}, 'w')\n")
    return d


def test_mat_loads_in_scipy_as_structs_with_names_units_and_the_csv_values(run_dir, tmp_path):
    out = tmp_path / "run.mat"
    assert main(["export", "--run", str(run_dir), "--out", str(out)]) == 0
    S = loadmat(out, simplify_cells=True)
    H = S["time_histories"]["elevator_step"]
    csv = pd.read_csv(run_dir / "histories" / "elevator_step.csv")
    assert list(H["columns"]) == list(csv.columns)
    text = _csv_text(run_dir / "histories" / "elevator_step.csv")
    for c in csv.columns:
        assert H["units"][c] == unit_of(c)
        np.testing.assert_array_equal(H["data"][c], [float(x) for x in text[c]], err_msg=c)   # bit for bit
    F = S["frequency_responses"]["q_elevator"]
    fcsv = pd.read_csv(run_dir / "histories" / "frequency_response_q_elevator.csv")
    assert list(F["columns"]) == list(FREQUENCY_RESPONSE_COLUMNS)
    for c in fcsv.columns:
        np.testing.assert_array_equal(F["data"][c], fcsv[c].to_numpy(dtype=float), err_msg=c)
    assert F["units"]["omega_rad_s"] == "rad/s" and F["units"]["phase_deg"] == "deg"
    M = S["step_metrics"]
    assert M["data"]["channel"] == "q_dps" and np.isnan(M["data"]["overshoot_pct"])   # None -> NaN
    assert M["data"]["overshoot_pct_linear"] == 0.1 and M["units"]["peak"] == "channel"
    assert S["info"]["aircraft"] == "rq4a" and "degrees" in S["info"]["units"]
    # as MATLAB sees it: every field name a MATLAB identifier of <= 31 characters
    raw = loadmat(out)
    names = []

    def walk(obj):
        if isinstance(obj, np.ndarray) and obj.dtype.names:
            for f in obj.dtype.names:
                names.append(f)
                walk(obj[0, 0][f])
    for k in ("time_histories", "frequency_responses", "step_metrics", "info"):
        walk(raw[k])
    assert names and all(n[0].isalpha() and len(n) <= 31 for n in names)
    assert not (tmp_path / "ran").exists()


def test_json_equals_the_csvs(run_dir, tmp_path):
    out = tmp_path / "run.json"
    assert main(["export", "--run", str(run_dir), "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    csv = pd.read_csv(run_dir / "histories" / "elevator_step.csv")
    H = d["time_histories"]["elevator_step"]
    assert H["columns"] == list(csv.columns)
    text = _csv_text(run_dir / "histories" / "elevator_step.csv")
    for c in csv.columns:
        assert H["data"][c] == [float(x) for x in text[c]] and H["units"][c] == unit_of(c)
    assert d["frequency_responses"]["q_elevator"]["data"]["usable"][0] is False
    assert d["step_metrics"]["data"]["overshoot_pct"] == [None]
    assert not (tmp_path / "ran").exists()


def test_bad_run_folders_and_formats_exit_2_and_write_nothing(run_dir, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    bad_col = tmp_path / "bad"
    (bad_col / "histories").mkdir(parents=True)
    (bad_col / "summary.json").write_text("{}")
    pd.DataFrame({"t_s": [0.0], "speed": [1.0]}).to_csv(bad_col / "histories" / "x_step.csv", index=False)
    for argv, said in ((["--run", str(run_dir), "--out", str(out / "r.py")], "not 'py'"),
                       (["--run", str(tmp_path), "--out", str(out / "r.mat")], "not the output folder"),
                       (["--run", str(bad_col), "--out", str(out / "r.mat")], "'speed' is not a name"),
                       (["--run", str(run_dir), "--condition", "seed", "--out", str(out / "r.mat")],
                        "drop --condition")):
        assert main(["export", *argv]) == EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert said in err and err.count("\n") == 1, err
    assert list(out.iterdir()) == []
