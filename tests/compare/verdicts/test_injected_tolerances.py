"""Tolerances injected everywhere (issue 24): the jobs' ``tolerances=``, the command line's
``--tolerances FILE``, the pytest plugin's ``rq4_tolerances``; and the results say which were used.

A partial file merged over the packaged tolerances changes a verdict, and only the keys it
names; a bad file is exit 2 naming the key, before anything runs.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import rq4verify as rq
from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.linear.flight_condition import FlightCondition

#: Tighter than FGTrim's own residual (1e-5 deg of alpha): the trim checks must fail.
TIGHT_TRIM = "[trim]\nangle_deg = 1e-9\n"


def _cli(*argv, cwd):
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", *argv], capture_output=True, text=True,
                          cwd=cwd)


@pytest.mark.jsbsim
def test_run_validation_with_tolerances_changes_the_verdict(rq4a, tmp_path):
    """The same trim stage, judged with the packaged and with a partial file's tolerances."""
    cond = FlightCondition.named(rq4a, "mission")
    mine = tmp_path / "mine.toml"
    mine.write_text(TIGHT_TRIM)
    default = rq.run_validation(rq4a, cond, tmp_path / "a", stages=("trim",))
    tight = rq.run_validation(rq4a, cond, tmp_path / "b", stages=("trim",),
                              tolerances=rq.Tolerances.load_overrides(mine))
    d, t = ({c.name: c for c in r.checks} for r in (default, tight))
    assert default.passed and not tight.passed
    assert d["trim.alpha_deg"].passed and not t["trim.alpha_deg"].passed
    assert t["trim.alpha_deg"].tolerance == 1e-9
    assert d["trim.alpha_deg"].value == t["trim.alpha_deg"].value          # the same measurement
    assert t["trim.thrust_N"].passed                                         # a key it does not name
    summary = tight.summary()["tolerances"]
    assert summary["source"] == f"{mine} over compare/data/tolerances.toml"
    assert summary["overrides"] == {"trim.angle_deg": 1e-9} and len(summary["sha256"]) == 64
    assert default.summary()["tolerances"]["source"] == "compare/data/tolerances.toml"


def test_cli_refuses_an_unknown_key_before_running(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[frequency]\nmagnitude = 0.3\n")
    for argv in (["run"], ["sas"], ["sweep"], ["steps"], ["bode"], ["linearize"], ["uncertainty"]):
        assert main(argv + ["--tolerances", str(bad), "--out", str(tmp_path / "out")]) == EXIT_BAD_INPUT, argv
        err = capsys.readouterr().err
        assert "field 'frequency.magnitude'" in err and str(bad) in err and err.count("\n") == 1, err
        assert not (tmp_path / "out").exists()


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
@pytest.mark.jsbsim
def test_cli_linearize_with_tolerances_changes_the_exit_code(tmp_path):
    mine = tmp_path / "mine.toml"
    mine.write_text("[linearization.mode_rtol]\nshort_period = { wn_rad_s = 1e-12 }\n")
    default = _cli("linearize", "--json", cwd=tmp_path)
    tight = _cli("linearize", "--json", "--tolerances", str(mine), cwd=tmp_path)
    assert default.returncode == 0, default.stderr
    assert tight.returncode == 1, tight.stderr
    d, t = json.loads(default.stdout), json.loads(tight.stdout)
    assert d["passed"] and not t["passed"]
    failed = [c["name"] for c in t["checks"] if not c["passed"]]
    assert failed == ["modes.short_period.wn_rad_s", "modes_altitude_coupled.short_period.wn_rad_s"]
    assert t["tolerances"]["overrides"] == {"linearization.mode_rtol.short_period.wn_rad_s": 1e-12}


@pytest.mark.slow
def test_cli_run_with_tolerances_changes_the_verdict(tmp_path):
    """``rq4-verify run --tolerances my.toml``: exit 1 where the packaged tolerances give 0, and
    summary.json and the report say which tolerances were used."""
    mine = tmp_path / "my.toml"
    mine.write_text(TIGHT_TRIM)
    out = _cli("run", "--quiet", "--tolerances", str(mine), "--out", "tight", cwd=tmp_path)
    assert out.returncode == 1, out.stderr
    assert "FAILED trim.alpha_deg" in out.stderr
    summary = json.loads((tmp_path / "tight" / "summary.json").read_text())
    assert summary["tolerances"]["source"] == f"{mine} over compare/data/tolerances.toml"
    failed = {c["name"] for c in summary["checks"] if not c["passed"]}
    assert failed == {"trim.alpha_deg", "trim.elevator_deg"}
    assert f"Tolerances: {mine} over compare/data/tolerances.toml" in (tmp_path / "tight" / "report.md").read_text()


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_pytest_plugin_takes_the_tolerances_from_the_ini_file(tmp_path):
    (tmp_path / "mine.toml").write_text("[frequency]\nphase_deg = 2.0\n")
    (tmp_path / "pytest.ini").write_text("[pytest]\nrq4_tolerances = mine.toml\n")
    (tmp_path / "test_t.py").write_text(
        "def test_it(rq4_tolerances):\n"
        "    assert rq4_tolerances.frequency.phase_deg == 2.0\n"
        "    assert rq4_tolerances.frequency.magnitude_db == 0.5\n")
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=tmp_path,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--rq4-tolerances",
                          str(tmp_path / "missing.toml")], cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode != 0 and "missing.toml" in out.stdout + out.stderr
