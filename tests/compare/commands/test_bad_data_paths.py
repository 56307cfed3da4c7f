"""Paths that are not data files, and data values that reach a division (issue 23, findings 13a,
13b and 9): a symlink loop, a dangling link, a folder or FIFO named as a batch aircraft, a zero
control power, any one derivative at zero. Each is named with its field, exit 2."""

from __future__ import annotations

import json
import os
import sys
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from test_aircraft_data_writer import dumps
from test_faults import _main, _one_line
from hardening_cases import RQ4A_DOC, _data_file


# --- finding 13 (a, b): what a path that is not a data file is -------------------------------

def test_f13a_a_symlink_loop_and_a_dangling_link_are_named(tmp_path, capsys):
    """A loop of symbolic links was reported as "file not found"."""
    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    _one_line(_main(capsys, "audit", "--aircraft", loop), "audit", str(loop), "is a loop of symbolic links")
    dangling = tmp_path / "dangling.toml"
    dangling.symlink_to(tmp_path / "gone.toml")
    _one_line(_main(capsys, "audit", "--aircraft", dangling), "audit",
              f"is a symbolic link to '{tmp_path / 'gone.toml'}', which does not exist")
    _one_line(_main(capsys, "audit", "--aircraft", tmp_path / "absent.toml"), "audit", "file not found")


@pytest.mark.parametrize("kind, says", [("directory", "is a directory"),
                                        ("fifo", "is not a regular file (a device, FIFO or socket)"),
                                        ("loop", "is a loop of symbolic links")])
def test_f13b_a_batch_aircraft_that_is_not_a_file_says_what_it_is(tmp_path, capsys, kind, says):
    """A batch aircraft that is a directory or a FIFO said "not found"."""
    target = tmp_path / "ac.toml"
    if kind == "directory":
        target.mkdir()
    elif kind == "fifo":
        os.mkfifo(target)
    else:
        target.symlink_to(target)
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "a"\ncondition = "mission"\naircraft = "ac.toml"\n', encoding="utf-8")
    proc = _main(capsys, "batch", cfg, "--out", tmp_path / "out")
    _one_line(proc, "batch", "field 'case[1].aircraft'", f"aircraft data file '{target}' {says}")
    assert not (tmp_path / "out").exists()


# --- finding 9: a zero control power; every data value that reaches a division ---------------

def test_f09_a_zero_elevator_power_is_named_not_an_internal_error(tmp_path, capsys):
    """``Cm_de = 0`` crashed the trim: "internal error: ZeroDivisionError" (nonlinear/trim.py:179);
    every sweep point became "error" and ``run`` suggested a smaller --amplitude-deg."""
    f = _data_file(tmp_path, "cmde0.toml",
                   lambda d: d["derivatives"]["longitudinal"]["Cm_de"].__setitem__("value", 0.0))
    proc = _main(capsys, "trim", "--aircraft", f)
    _one_line(proc, "trim", "field 'derivatives.longitudinal.Cm_de' is 0: the elevator makes no pitching "
                            "moment", "give the elevator's pitching-moment derivative")
    proc = _main(capsys, "run", "--aircraft", f, "--out", tmp_path / "out")   # the analytic trim first
    _one_line(proc, "run", "needs elevator 91.3 deg", "field 'derivatives.longitudinal.Cm_de' is 0")
    proc = _main(capsys, "sweep", "--aircraft", f, "--altitude-m", 10000, "--speed-kt", 320, "--jobs", 1,
                 "--quiet", "--out", tmp_path / "sweep")
    assert proc.returncode == 0, proc.stderr       # neither side trims: outside the envelope, named
    row = json.loads(next((tmp_path / "sweep" / "points").glob("*.json")).read_text())
    assert row["status"] == "no_trim", row
    assert row["reason"].count("field 'derivatives.longitudinal.Cm_de' is 0") == 2   # both sides'
    assert "internal error" not in row["reason"]


def _variant_doc(base: str, seed: int) -> dict:
    sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tools"))
    from variants import make_variant   # tools/variants.py, the generator
    return tomllib.loads(make_variant(base, seed).text)


def _derivative_names() -> list[tuple[str, str]]:
    d = RQ4A_DOC["derivatives"]
    return [(g, k) for g in ("longitudinal", "lateral") for k in sorted(d[g])]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(base=st.sampled_from(("rq4a", "navion", "nt33a", "b747", "b747_fc3")), seed=st.integers(0, 50),
       derivative=st.sampled_from(_derivative_names()))
@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_any_one_derivative_at_zero_gives_a_result_or_names_the_field(tmp_path, capsys, base, seed, derivative):
    """Audit-clean data files (tests/variants.py) with one derivative set to 0, through ``linear``
    and ``trim``: a result (exit 0 or 1), or exit 2 with one line that names the field; never an
    internal error (a division by the zero)."""
    group, name = derivative
    doc = _variant_doc(base, seed)
    if name not in doc["derivatives"][group]:
        return                                  # not in this file (e.g. a thrust derivative)
    entry = doc["derivatives"][group][name]
    if isinstance(entry, dict):
        entry["value"] = 0.0
    else:
        doc["derivatives"][group][name] = 0.0
    f = tmp_path / "zero.toml"
    f.write_text(dumps(doc), encoding="utf-8")
    for command in ("linear", "trim"):
        proc = _main(capsys, command, "--aircraft", f)
        assert "internal error" not in proc.stderr, proc.stderr
        if proc.returncode == 2:
            _one_line(proc, command, f"derivatives.{group}.{name}")
        else:
            assert proc.returncode in (0, 1), proc.stderr
