"""Shared pieces of the hardening tests (issue 23): the packaged RQ-4A document and edited copies
of it, and the temporary-folder predicates of the signal and output-root tests."""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path

from test_aircraft_data_writer import dumps

RQ4A_DOC = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"))


def _doc(edit=None) -> dict:
    doc = copy.deepcopy(RQ4A_DOC)
    if edit is not None:
        edit(doc)
    return doc


def _data_file(tmp_path: Path, name: str, edit) -> Path:
    p = tmp_path / name
    p.write_text(dumps(_doc(edit)), encoding="utf-8")
    return p


def _set_title(title):
    return lambda d: d["aircraft"].__setitem__("title", title)


#: One sweep point at the mission condition, in one process.
SWEEP_ONE = ["sweep", "--altitude-m", 10000, "--speed-kt", 320, "--jobs", 1, "--quiet"]


def _validation(aircraft, tmp_path):
    """The main job's result without JSBSim (audit and linear stages): a real report's input."""
    from rq4verify.compare.runs.pipeline import run_validation
    from rq4verify.linear.flight_condition import FlightCondition

    return run_validation(aircraft, FlightCondition.named(aircraft, "mission"), tmp_path / "work",
                          stages=("audit", "linear"))


def _snapshot(d: Path) -> dict:
    return {str(p.relative_to(d)): (p.read_bytes() if p.is_file() else None) for p in d.rglob("*")}


TEMP_PREFIX = ".rq4verify-tmp-"


def _temporaries(out: Path) -> list[str]:
    """Temporary files and staging folders under ``out``: this tool's prefix, and (what versions
    before it left) any hidden ``*.tmp`` file or ``.<id>.new-<pid>`` / ``.old-<pid>`` folder."""
    return sorted(str(p.relative_to(out)) for p in out.rglob("*")
                  if p.name.startswith(TEMP_PREFIX) or (p.name.startswith(".") and (
                      p.name.endswith(".tmp") or ".new-" in p.name or ".old-" in p.name)))


def _whole(out: Path, only: bool = True) -> bool:
    """Every file the folder's manifest lists is there (a complete set, old or new), and with
    ``only`` nothing else is (a run's folder; a sweep's points and a batch's cases are not listed)."""
    from rq4verify._io import MANIFEST, read_manifest
    listed = set(read_manifest(out).files)
    there = {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file() and p.name != MANIFEST}
    return listed == there if only else listed <= there
