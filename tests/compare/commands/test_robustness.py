"""Bad input ends with exit code 2, one line on stderr, no traceback and no half-written file.

Every case runs the command line's ``main`` in this process (test_faults's ``_main``): a
subprocess costs an interpreter and the numerical imports, about 5 s a case on a slow 2-core
machine, and these cases were a sixth of the fast suite. The real entry point (``python -m
rq4verify.compare.cli``, exit code and stderr of a process) is run once per command by
tests/compare/commands/test_cli_errors.py, which also covers malformed data files for every
``--aircraft`` command (sweep included), and by the slow diverging-run case below.
"""

from __future__ import annotations

import copy
import os
import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

import pytest

from test_aircraft_data_writer import dumps
from test_faults import _main

CLI = [sys.executable, "-m", "rq4verify.compare.cli"]
RQ4A_DOC = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"))


def _run(*argv, timeout=180) -> subprocess.CompletedProcess:
    return subprocess.run(CLI + [str(a) for a in argv], capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "CI": "1"})


def _assert_bad_input(proc, command: str, *expected: str) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"rq4-verify {command}: error: "), lines[0]
    for e in expected:
        assert e in lines[0], (e, lines[0])
    assert proc.stdout == ""
    return lines[0]


def _files(d: Path) -> list[Path]:
    return [p for p in d.rglob("*") if p.is_file()] if d.exists() else []


# --- trim failures --------------------------------------------------------------

def test_run_at_a_condition_that_cannot_trim_exits_2(tmp_path, capsys):
    out = tmp_path / "out"
    proc = _main(capsys, "run", "--altitude-m", 15000, "--speed-kt", 150, "--out", out)
    _assert_bad_input(proc, "run", "no level trim at 15000 m, 150.0 kt TAS", "outside -5..20 deg")
    assert _files(out) == []


def test_run_beyond_full_thrust_exits_2(tmp_path, capsys):
    proc = _main(capsys, "run", "--altitude-m", 3000, "--speed-kt", 420, "--out", tmp_path / "out")
    _assert_bad_input(proc, "run", "no level trim at 3000 m, 420.0 kt TAS: needs thrust")


def test_trim_command_at_impossible_condition(tmp_path, capsys):
    proc = _main(capsys, "trim", "--altitude-m", 15000, "--speed-kt", 200)
    _assert_bad_input(proc, "trim", "no level trim", "15000 m, 200.0 kt TAS")


# --- non-physical values and aircraft files --------------------------------------

def _write_doc(tmp_path, name, edit) -> Path:
    doc = copy.deepcopy(RQ4A_DOC)
    edit(doc)
    p = tmp_path / name
    p.write_text(dumps(doc), encoding="utf-8")
    return p


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_non_physical_mass_exits_2(tmp_path, command, capsys):
    bad = _write_doc(tmp_path, "zero_mass.toml",
                     lambda d: d["mass"]["mass_kg"].__setitem__("value", 0.0))
    out = tmp_path / "out"
    proc = _main(capsys, command, "--aircraft", bad, "--out", out)
    _assert_bad_input(proc, command, str(bad), "mass.mass_kg")
    assert _files(out) == []


def test_incomplete_data_file_exits_2(tmp_path, capsys):
    bad = _write_doc(tmp_path, "no_lateral.toml", lambda d: d["derivatives"].pop("lateral"))
    proc = _main(capsys, "sweep", "--aircraft", bad, "--out", tmp_path / "out")
    _assert_bad_input(proc, "sweep", str(bad), "derivatives.lateral")


def test_unknown_aircraft_file_exits_2(tmp_path, capsys):
    proc = _main(capsys, "sweep", "--aircraft", tmp_path / "nope.toml", "--out", tmp_path / "out")
    _assert_bad_input(proc, "sweep", "nope.toml", "file not found")


def test_batch_with_bad_aircraft_file_exits_2(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text("[mass]\nmass_kg = 'heavy'\n", encoding="utf-8")
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "a"\ncondition = "mission"\naircraft = "bad.toml"\n', encoding="utf-8")
    out = tmp_path / "out"
    proc = _main(capsys, "batch", cfg, "--out", out)
    _assert_bad_input(proc, "batch", "bad.toml")
    assert _files(out) == []


# --- bad ranges and options --------------------------------------------------------

@pytest.mark.parametrize("args, expected", [
    (["--altitude-m", "3000:15000"], "--altitude-m '3000:15000': expected START:STOP:STEP"),
    (["--altitude-m", "15000:3000:1000"], "--altitude-m '15000:3000:1000': STOP 3000 is below START 15000"),
    (["--speed-kt", "200:400:0"], "--speed-kt '200:400:0': STEP must be positive"),
    (["--speed-kt", "200:410:20"], "--speed-kt '200:410:20': STOP 410 is not reached"),
    (["--speed-kt=-100:100:50"], "--speed-kt '-100:100:50': -100 kt is not strictly inside"),
    (["--altitude-m", "0:60000:10000"], "--altitude-m '0:60000:10000': 40000 m is outside"),
    (["--speed-kt", "fast"], "--speed-kt 'fast': not a number"),
    (["--jobs", "0"], "--jobs must be an integer from 1 to 256"),
])
def test_sweep_bad_ranges_exit_2_naming_the_option(tmp_path, args, expected, capsys):
    out = tmp_path / "out"
    proc = _main(capsys, "sweep", *args, "--out", out)
    _assert_bad_input(proc, "sweep", expected)
    assert not out.exists()


def test_batch_bad_config_exits_2_naming_the_field(tmp_path, capsys):
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "a"\naltitude_m = 10000\nspeed_kt = -3\n', encoding="utf-8")
    proc = _main(capsys, "batch", cfg, "--out", tmp_path / "out")
    _assert_bad_input(proc, "batch", f"{cfg}: field 'case[1].speed_kt'", "must be positive")


def test_batch_missing_config_exits_2(tmp_path, capsys):
    proc = _main(capsys, "batch", tmp_path / "absent.toml")
    _assert_bad_input(proc, "batch", "absent.toml", "file not found")


@pytest.mark.dask
def test_unreachable_scheduler_exits_2(tmp_path, capsys):
    proc = _main(capsys, "sweep", "--altitude-m", 10000, "--speed-kt", 320, "--scheduler", "tcp://127.0.0.1:9",
                "--out", tmp_path / "out")
    _assert_bad_input(proc, "sweep", "cannot connect to the Dask scheduler at 'tcp://127.0.0.1:9'")


# --- unwritable output ----------------------------------------------------------------

@pytest.mark.parametrize("command", ["run", "sweep", "batch"])
def test_out_in_proc_exits_2(tmp_path, command, capsys):
    extra = []
    if command == "batch":
        cfg = tmp_path / "batch.toml"
        cfg.write_text('[[case]]\nid = "a"\ncondition = "mission"\ninput_set = "modes"\n', encoding="utf-8")
        extra = [cfg]
    proc = _main(capsys, command, *extra, "--out", "/proc/x")
    _assert_bad_input(proc, command, "cannot create output directory '/proc/x'", "choose a writable --out")


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_out_below_a_file_exits_2(tmp_path, command, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory\n", encoding="utf-8")
    proc = _main(capsys, command, "--out", blocker / "sub")
    _assert_bad_input(proc, command, "cannot create output directory", "choose a writable --out")
    assert blocker.read_text() == "not a directory\n"


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                    reason="root writes into read-only directories")
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_read_only_out_exits_2(tmp_path, command, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        proc = _main(capsys, command, "--out", ro)
        _assert_bad_input(proc, command, "is not writable")
        assert _files(ro) == []
    finally:
        ro.chmod(0o755)


# --- large amplitude ---------------------------------------------------------------------

def test_amplitude_out_of_range_exits_2(tmp_path, capsys):
    proc = _main(capsys, "run", "--amplitude-deg", 30, "--out", tmp_path / "out")
    _assert_bad_input(proc, "run", "--amplitude-deg 30", "at most 10 deg")


def test_steps_takes_the_same_amplitude_limit_as_run(tmp_path, capsys):
    """One limit for every entry point (the top of [envelope] amplitudes_deg, 10 deg)."""
    proc = _main(capsys, "steps", "--amplitude-deg", 12, "--json")
    _assert_bad_input(proc, "steps", "--amplitude-deg 12.0", "at most 10 deg")


def test_amplitude_limit_is_the_top_of_the_measured_linearity_envelope(capsys):
    from rq4verify.compare.experiments.amplitudes import amplitude_ok
    from rq4verify.compare.verdicts.tolerances import Tolerances

    tol = Tolerances.load()
    top = max(tol.get("envelope", "amplitudes_deg"))
    assert tol.envelope.max_amplitude_deg == top == 10.0
    assert amplitude_ok(top, tol) and not amplitude_ok(top * 1.001, tol)


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_run_that_diverges_at_large_amplitude_exits_2(tmp_path):
    """Cm_alpha = +3 (statically unstable): a 10 deg step tumbles the aircraft, the linear
    response overflows; the run ends with one line naming the stage, exit 2 and no report."""
    unstable = _write_doc(tmp_path, "unstable.toml",
                          lambda d: d["derivatives"]["longitudinal"]["Cm_alpha"].__setitem__("value", 3.0))
    out = tmp_path / "out"
    proc = _run("run", "--aircraft", unstable, "--amplitude-deg", 10, "--out", out, timeout=600)
    _assert_bad_input(proc, "run", "stage 'time_domain' failed at 10000 m, 320.0 kt",
                      "may have diverged: try a smaller --amplitude-deg")
    assert _files(out) == []
