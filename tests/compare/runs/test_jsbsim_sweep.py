"""``rq4-verify sweep --aircraft jsbsim:NAME`` (compare/runs/jsbsim_sweep.py): the extraction against
FGLinearization over a grid; a point the model cannot trim keeps FGTrim's reason."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.vocabulary import unit_of

pytestmark = pytest.mark.jsbsim
pytest.importorskip("rq4verify.nonlinear.jsbsim_model")


def test_sweep_of_the_737_over_two_speeds(tmp_path, capsys):
    """9000 m at 150 kt (below the 737's level-flight speed: FGTrim fails on wdot) and 450 kt
    (validated: every mode of the extraction within its tolerance of FGLinearization's)."""
    out = tmp_path / "sw"
    code = main(["sweep", "--aircraft", "jsbsim:737", "--altitude-m", "9000:9000:1000",
                 "--speed-kt", "150:450:300", "--out", str(out), "--json", "--quiet"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["aircraft"] == "jsbsim:737"
    assert d["counts"] == {"validated": 1, "mismatch": 0, "not_judged": 0, "no_trim": 1, "error": 0}
    slow, cruise = d["points"]
    assert slow["status"] == "no_trim" and "FGTrim" in slow["reason"] and slow["cause"]
    assert cruise["status"] == "validated" and cruise["n_checks"] >= 8 and cruise["n_failed"] == 0
    ext, fgl = cruise["modes"]["extraction"], cruise["modes"]["fglinearization"]
    for m, q in (("short_period", "wn_rad_s"), ("phugoid", "wn_rad_s"), ("dutch_roll", "wn_rad_s"),
                 ("roll", "tau_s"), ("spiral", "tau_s")):
        assert ext[m][q] == pytest.approx(fgl[m][q], rel=1e-3)
    assert 1.5 < ext["short_period"]["wn_rad_s"] < 2.0 and cruise["fcs_class"] == "pure-gain FCS"
    df = pd.read_csv(out / "sweep.csv")
    assert list(df["status"]) == ["no_trim", "validated"]
    for col in df.columns:
        unit_of(col)                                       # every column a vocabulary name
    assert df.loc[1, "extraction_dutch_roll_wn_rad_s"] == pytest.approx(ext["dutch_roll"]["wn_rad_s"])


def test_sweep_of_a_jsbsim_model_refuses_what_takes_a_data_file(tmp_path, capsys):
    for extra in (["--sas"], ["--verify-reused", "2"]):
        assert main(["sweep", "--aircraft", "jsbsim:737", "--out", str(tmp_path / "x"), *extra]) == EXIT_BAD_INPUT
        assert "takes a data file" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
