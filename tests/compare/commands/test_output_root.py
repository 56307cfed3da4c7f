"""One output-root guard, one command per folder, no skeletons, temporaries cleaned (issue 23,
findings 2, 10, 13c and 7)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from test_faults import _main, _one_line
from hardening_cases import _snapshot, SWEEP_ONE, _validation, TEMP_PREFIX, _temporaries


# --- findings 2, 10, 13c: one output-root guard, one command per folder, no skeletons -------

def test_f02_a_points_link_out_of_the_sweep_folder_is_refused(tmp_path, capsys):
    """With --out/points a symlink to another folder, point files were written there and a
    `.keep.tmp` file there was deleted (PointStore globbed `.*.tmp` and never checked inside())."""
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / ".keep.tmp").write_text("keep", encoding="utf-8")
    (elsewhere / ".rq4verify-tmp-keep.tmp").write_text("keep", encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "points").symlink_to(elsewhere)
    proc = _main(capsys, "sweep", "--altitude-m", 10000, "--speed-kt", 320, "--jobs", 1, "--quiet", "--out", out)
    _one_line(proc, "sweep", f"resolves to '{elsewhere}', outside the output folder '{out}'")
    assert sorted(p.name for p in elsewhere.iterdir()) == [".keep.tmp", ".rq4verify-tmp-keep.tmp"]
    assert sorted(p.name for p in out.iterdir()) == ["points"]


def _run_folder(tmp_path: Path, out: Path) -> dict:
    """A main-job folder (audit and linear stages: its report, summary and figures)."""
    from rq4verify.compare.report.run_report import write_report
    from rq4verify.linear import default_aircraft
    write_report(_validation(default_aircraft(), tmp_path), out)
    return _snapshot(out)


def test_f10_a_sweep_into_a_run_folder_is_refused_and_the_run_stays_whole(tmp_path, capsys):
    """`sweep --out` into a run's folder deleted the run's figures and kept its report.md: 25
    dead links. A folder holds one command's results: the sweep is refused (exit 2) and the
    run's files stay as they were; likewise a run into a sweep's folder."""
    out = tmp_path / "results"
    before = _run_folder(tmp_path, out)
    assert any(k.startswith("figures/") for k in before)
    proc = _main(capsys, "sweep", "--altitude-m", 10000, "--speed-kt", 320, "--jobs", 1, "--quiet", "--out", out)
    _one_line(proc, "sweep", f"'{out}' holds the results of 'rq4-verify run'", "give another --out")
    assert _snapshot(out) == before
    legacy = tmp_path / "legacy"                  # a run folder of a version before the manifest
    legacy.mkdir()
    for name in ("report.md", "summary.json"):
        (legacy / name).write_text("x", encoding="utf-8")
    proc = _main(capsys, "sweep", "--altitude-m", 10000, "--speed-kt", 320, "--jobs", 1, "--quiet", "--out", legacy)
    _one_line(proc, "sweep", "holds the results of 'rq4-verify run'")
    sweep = tmp_path / "sweep"
    assert _main(capsys, "sweep", "--altitude-m", 10000, "--speed-kt", 320, "--jobs", 1, "--quiet",
                 "--out", sweep).returncode == 0
    proc = _main(capsys, "linear", "--out", sweep)
    _one_line(proc, "linear", "holds the results of 'rq4-verify sweep'")


def test_f13c_a_full_disk_leaves_no_empty_folder_skeleton(tmp_path, monkeypatch):
    """After a full disk, empty folder skeletons (figures/, histories/) stayed in --out, so the
    --out the command had created stayed too."""
    import errno

    from rq4verify._io import output_folder
    from rq4verify.compare.report.run_report import write_report
    from rq4verify.linear import default_aircraft
    from rq4verify.linear.errors import InputError

    result = _validation(default_aircraft(), tmp_path)
    real, calls = os.fsync, []

    def full(fd):
        calls.append(fd)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)
    monkeypatch.setattr(os, "fsync", full)
    out = tmp_path / "a" / "out"
    with pytest.raises(InputError, match="No space left on device"):
        with output_folder(out):
            write_report(result, out)
    assert not (tmp_path / "a").exists(), sorted(str(p) for p in (tmp_path / "a").rglob("*"))


def test_f07_a_killed_commands_temporaries_go_when_the_next_command_takes_the_folder(tmp_path, capsys):
    """kill -9 while outputs were staged left hidden temporaries forever (up to 42 files, 8 MB, in
    run, sweep and batch folders; only the sweep's points/ cleaned its own). What a killed command
    leaves -- temporary files at every level, a case folder's staging -- goes when the next one
    takes the folder; a hidden file of another name stays. (The kills themselves: the slow test.)"""
    stamp = time.time() - 60.0

    def plant(out, rels):
        for rel in rels:
            p = out / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            if rel.endswith("/"):
                p.mkdir()
                (p / "report.html").write_text("half", encoding="utf-8")
            else:
                p.write_bytes(b"x" * 1000)
            os.utime(p, (stamp, stamp))
        (out / ".mine.tmp").write_text("mine", encoding="utf-8")

    sweep = tmp_path / "sweep"
    assert _main(capsys, *SWEEP_ONE, "--out", sweep).returncode == 0
    plant(sweep, [f"{TEMP_PREFIX}sweep.html.0123456789abcdef.tmp",
                  f"figures/{TEMP_PREFIX}mode_maps.svg.0123456789abcdef.tmp",
                  f"points/{TEMP_PREFIX}h10000_v320_x.json.0123456789abcdef.tmp"])
    assert _main(capsys, *SWEEP_ONE, "--out", sweep).returncode == 0
    assert _temporaries(sweep) == [".mine.tmp"]
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "low"\naltitude_m = 15000\nspeed_kt = 150\ninput_set = "modes"\n',
                   encoding="utf-8")
    batch = tmp_path / "batch"
    assert _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", batch).returncode == 1
    plant(batch, [f"{TEMP_PREFIX}batch.csv.0123456789abcdef.tmp", f"cases/{TEMP_PREFIX}m.0123456789abcdef.new/"])
    assert _main(capsys, "batch", cfg, "--jobs", 1, "--quiet", "--out", batch).returncode == 1
    assert _temporaries(batch) == [".mine.tmp"]
    from rq4verify._io import TEMP_PREFIX as prefix
    assert prefix == TEMP_PREFIX

