"""Record the check values of ``run``, ``sas`` and a small ``sweep`` on every shipped target, or
compare two recordings (refactorings that must not move a verdict).

Usage (from the repository root, with the package installed)::

    python tools/check_values.py record DIR [--jobs 2]   # fly every target, values into DIR
    python tools/check_values.py compare OLD NEW         # every check, side by side

``record`` writes ``DIR/<target>.<command>.json`` (the command's ``--json`` document) and
``DIR/checks.json``: ``{target.command: {check path: {value, tolerance, passed, reference,
measured}}}``, one entry per check. A sweep's checks are keyed by their point. ``compare``
prints every check whose value, tolerance, verdict, reference or measured value differs, and the
checks present on one side only; exit 0 when none does.

The targets are the shipped aircraft at their shipped conditions (the RQ-4A also in the
body-fixed derivative frame); the sweeps are 2 x 2 grids around each aircraft's condition.
Not a test: a recording takes tens of minutes (JSBSim runs).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

#: (target, arguments selecting the aircraft and the condition).
TARGETS = (
    ("rq4a_mission", ["--condition", "mission"]),
    ("rq4a_seed", ["--condition", "seed"]),
    ("rq4a_body_fixed", ["--condition", "mission", "--derivative-frame", "body_fixed"]),
    ("navion_sea_level", ["--aircraft", "navion", "--condition", "sea_level"]),
    ("navion_h500", ["--aircraft", "navion", "--condition", "h500"]),
    ("nt33a", ["--aircraft", "nt33a", "--condition", "sea_level"]),
    ("b747", ["--aircraft", "b747", "--condition", "fc9"]),
    ("b747_fc3", ["--aircraft", "b747_fc3", "--condition", "fc3"]),
)
#: Per aircraft: (the sweep's grid, extra arguments).
SWEEPS = (
    ("rq4a", ["--altitude-m", "9000:10000:1000", "--speed-kt", "300:320:20", "--sas"]),
    ("navion", ["--aircraft", "navion", "--altitude-m", "0:500:500", "--speed-kt", "100:110:10"]),
    ("nt33a", ["--aircraft", "nt33a", "--altitude-m", "0:500:500", "--speed-kt", "130:140:10"]),
    ("b747", ["--aircraft", "b747", "--altitude-m", "11000:12000:1000", "--speed-kt", "440:460:20"]),
    ("b747_fc3", ["--aircraft", "b747_fc3", "--altitude-m", "0:500:500", "--speed-kt", "290:300:10"]),
)
#: The fields of a check that must not move.
FIELDS = ("value", "tolerance", "passed", "reference", "measured", "unit", "status", "not_judged")


def _cli() -> list[str]:
    exe = Path(sys.executable).with_name("rq4-verify")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "rq4verify.compare.cli"]


def _checks(doc, path: str, out: dict) -> None:
    """Every check dict (name, value, tolerance, passed) under ``doc``, keyed by its path."""
    if isinstance(doc, dict):
        if {"name", "value", "tolerance", "passed"} <= set(doc):
            out[f"{path}/{doc['name']}"] = {k: doc.get(k) for k in FIELDS}
            return
        for k, v in doc.items():
            _checks(v, f"{path}/{k}" if k not in ("checks",) else path, out)
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            key = v.get("key") if isinstance(v, dict) and "key" in v else (
                f"{v['altitude_m']:g}m_{v['speed_kt']:g}kt" if isinstance(v, dict) and "altitude_m" in v
                and "speed_kt" in v else str(i))
            _checks(v, f"{path}[{key}]" if not (isinstance(v, dict) and {"name", "passed"} <= set(v))
                    else path, out)


def _flatten(doc, path: str, out: dict) -> None:
    """Every leaf of ``doc`` by its path (a sweep's points hold values, not check lists)."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            if k not in MEASURED:
                _flatten(v, f"{path}/{k}", out)
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            _flatten(v, f"{path}[{i}]", out)
    else:
        out[path] = {"value": doc}


#: What is measured rather than computed (masked): wall times, where it ran, file paths.
MEASURED = ("wall_time_s", "executor", "files", "timings_s", "versions", "n_reused", "n_computed")


def _sweep_values(doc: dict, work: Path) -> dict:
    """A sweep's document and every point of its resume cache, flattened."""
    out = {}
    _flatten(doc, "", out)
    for f in sorted((work / "out" / "points").glob("*.json")):
        point = json.loads(f.read_text())
        _flatten(point, f"/points[{point['altitude_m']:g}m_{point['speed_kt']:g}kt]", out)
    return out


def _run(argv: list[str], out_dir: Path, name: str) -> dict:
    work = out_dir / "work" / name
    work.mkdir(parents=True, exist_ok=True)
    proc = subprocess.run(_cli() + argv + ["--json", "--quiet", "--out", str(work / "out")],
                          capture_output=True, text=True, cwd=work)
    if proc.returncode not in (0, 1, 3):   # 3: no check failed, some not judged
        raise SystemExit(f"rq4-verify {' '.join(argv)} exited {proc.returncode}:\n{proc.stderr}")
    (out_dir / f"{name}.json").write_text(proc.stdout)
    print(f"{name}: exit {proc.returncode}", flush=True)
    return json.loads(proc.stdout)


def reextract(out_dir: Path) -> None:
    """Rebuild ``checks.json`` from the documents of a recording (the extraction changed)."""
    table = json.loads((out_dir / "checks.json").read_text())
    for aircraft, _ in SWEEPS:
        name = f"{aircraft}.sweep"
        table[name] = _sweep_values(json.loads((out_dir / f"{name}.json").read_text()), out_dir / "work" / name)
    (out_dir / "checks.json").write_text(json.dumps(table, indent=1, sort_keys=True))


def record(out_dir: Path, jobs: int) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    table = {}
    for target, args in TARGETS:
        for cmd, extra in (("run", ["--jobs", str(jobs)]), ("sas", [])):
            name = f"{target}.{cmd}"
            checks = {}
            _checks(_run([cmd] + args + extra, out_dir, name), "", checks)
            table[name] = checks
    for aircraft, args in SWEEPS:
        name = f"{aircraft}.sweep"
        doc = _run(["sweep"] + args + ["--jobs", str(jobs)], out_dir, name)
        table[name] = _sweep_values(doc, out_dir / "work" / name)
    (out_dir / "checks.json").write_text(json.dumps(table, indent=1, sort_keys=True))
    print(f"{sum(len(v) for v in table.values())} checks in {len(table)} documents")


def compare(old_dir: Path, new_dir: Path) -> int:
    old = json.loads((old_dir / "checks.json").read_text())
    new = json.loads((new_dir / "checks.json").read_text())
    n, problems = 0, []
    for doc in sorted(set(old) | set(new)):
        a, b = old.get(doc, {}), new.get(doc, {})
        for key in sorted(set(a) | set(b)):
            n += 1
            if key not in b:
                problems.append(f"{doc} {key}: only before")
            elif key not in a:
                problems.append(f"{doc} {key}: only after")
            elif a[key] != b[key]:
                diff = {f: (a[key].get(f), b[key].get(f)) for f in FIELDS if a[key].get(f) != b[key].get(f)}
                problems.append(f"{doc} {key}: {diff}")
    for line in problems:
        print(line)
    print(f"{n} checks in {len(set(old) | set(new))} documents: "
          f"{'all identical' if not problems else f'{len(problems)} differ'}")
    return 0 if not problems else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="action", required=True)
    r = sub.add_parser("record")
    r.add_argument("directory", type=Path)
    r.add_argument("--jobs", type=int, default=2)
    x = sub.add_parser("reextract")
    x.add_argument("directory", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("old", type=Path)
    c.add_argument("new", type=Path)
    args = parser.parse_args(argv)
    if args.action == "record":
        record(args.directory, args.jobs)
        return 0
    if args.action == "reextract":
        reextract(args.directory)
        return 0
    return compare(args.old, args.new)


if __name__ == "__main__":
    sys.exit(main())
