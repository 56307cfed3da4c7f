"""Record every command's output, or check a tree against a recorded set (refactorings).

Usage (from the repository root, with the package installed)::

    python tools/output_regression.py record DIR    # run the commands, outputs into DIR
    python tools/output_regression.py check DIR     # run them again, diff against DIR

The commands are those of :data:`COMMANDS` (the main job, the seed tables, the
linear model at two conditions, the JSBSim linearization, a 6 x 6 sweep, the
report's steps at the seed condition, the frequency sweeps, the seed sensitivities
and a 500-draw uncertainty Monte Carlo with 3 JSBSim draws). ``check``
compares JSON documents, CSV tables, histories and figures byte for byte;
only what is measured rather than computed is masked: wall times
(``timings_s``, ``wall_time_s``, the records' ``wall_s``/``started_at``/``pid``,
the "Stage timings" table and the "... s)." of the sweep page), where the
records flew (``executor``, "flown on N process(es)") and the ``versions`` block. Exit code 0 when
everything is identical, 1 otherwise (each differing file is named).

Not a pytest module (the name does not start with ``test_``): a full run takes
about a minute and a half, and the reference outputs live outside the
repository.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

#: (name, arguments of rq4-verify, kind): kind "stdout" writes stdout to ``name``;
#: "dir" runs the command with ``--out name`` and writes its exit code to ``name.txt``.
COMMANDS = (
    ("run", ["run", "--quiet"], "dir"),
    ("seed.json", ["seed", "--json"], "stdout"),
    ("linear_mission.json", ["linear", "--json"], "stdout"),
    ("linear_seed.json", ["linear", "--condition", "seed", "--json"], "stdout"),
    ("linearize.json", ["linearize", "--json"], "stdout"),
    ("sweep", ["sweep", "--altitude-m", "3000:15000:2400", "--speed-kt", "200:400:40", "--quiet"], "dir"),
    ("steps_seed.json", ["steps", "--condition", "seed", "--amplitude-deg", "0.1", "--json"], "stdout"),
    ("bode.json", ["bode", "--json"], "stdout"),
    ("sensitivity_seed.json", ["sensitivity", "--condition", "seed", "--json", "--top", "0"], "stdout"),
    ("uncertainty", ["uncertainty", "--condition", "seed", "--samples", "500", "--seed", "1", "--jsbsim", "3",
                     "--jobs", "1", "--quiet"], "dir"),
)


def _cli() -> list[str]:
    exe = Path(sys.executable).with_name("rq4-verify")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "rq4verify.compare.cli"]


def _run_one(spec, out_dir: Path) -> None:
    name, argv, kind = spec
    if kind == "dir":
        proc = subprocess.run(_cli() + argv + ["--out", name], cwd=out_dir, capture_output=True)
        (out_dir / f"{name}.txt").write_text(f"rc={proc.returncode}\n")
    else:
        proc = subprocess.run(_cli() + argv, cwd=out_dir, capture_output=True)
        (out_dir / name).write_bytes(proc.stdout)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"rq4-verify {' '.join(argv)} exited {proc.returncode}: "
                         f"{proc.stderr.decode(errors='replace')}")


def record(out_dir: Path, jobs: int = 2) -> None:
    """Run every command of :data:`COMMANDS` with its outputs in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    with cf.ThreadPoolExecutor(jobs) as pool:
        for fut in [pool.submit(_run_one, spec, out_dir) for spec in COMMANDS]:
            fut.result()


# --------------------------------------------------------------------------- masking
def _mask_json(path: Path) -> str:
    def drop(obj):
        if isinstance(obj, dict):
            return {k: drop(v) for k, v in obj.items()
                    if k not in ("timings_s", "wall_time_s", "versions", "wall_s", "started_at", "pid",
                                 "executor")}
        if isinstance(obj, list):
            return [drop(v) for v in obj]
        return obj
    return json.dumps(drop(json.loads(path.read_text(encoding="utf-8"))), indent=1)


def _mask_text(path: Path) -> str:
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"flown on \d+ process\(es\)", "flown on <masked> process(es)", text)
    if path.name == "report.md":
        text = re.sub(r"^Versions: .*$", "Versions: <masked>", text, flags=re.M)
        text = re.sub(r"## Stage timings\n.*", "## Stage timings <masked>", text, flags=re.S)
    elif path.name == "report.html":
        text = re.sub(r"^<p>Versions: .*$", "<p>Versions: <masked>", text, flags=re.M)
        text = re.sub(r"<h2 id='stage-timings'>Stage timings</h2>\n<table>.*?</table>", "<masked timings>", text, flags=re.S)
    elif path.name == "sweep.html":
        text = re.sub(r", [0-9.]+ s\)\.</p>", ", <masked> s).</p>", text)
    return text


def _same(a: Path, b: Path) -> bool:
    if a.suffix == ".txt" and not a.read_bytes():   # a reference that recorded no exit code
        return True
    if a.suffix == ".json" and a.parent.name in ("run", "sweep", "points", "uncertainty"):
        return _mask_json(a) == _mask_json(b)
    if a.suffix in (".md", ".html"):
        return _mask_text(a) == _mask_text(b)
    return a.read_bytes() == b.read_bytes()


def compare(reference: Path, candidate: Path) -> list[str]:
    """Relative paths that differ (or exist on one side only); empty when identical."""
    ref = {p.relative_to(reference) for p in reference.rglob("*") if p.is_file()}
    new = {p.relative_to(candidate) for p in candidate.rglob("*") if p.is_file()}
    skip = {Path("README.txt")}
    problems = [f"only in reference: {p}" for p in sorted(ref - new - skip)]
    problems += [f"only in new output: {p}" for p in sorted(new - ref)]
    for p in sorted(ref & new):
        if not _same(reference / p, candidate / p):
            problems.append(f"differs: {p}")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("action", choices=("record", "check"))
    parser.add_argument("directory", type=Path)
    parser.add_argument("--jobs", type=int, default=2, help="commands run at once (default 2)")
    parser.add_argument("--keep", type=Path, default=None, help="check: keep the new outputs here")
    args = parser.parse_args(argv)
    if args.action == "record":
        record(args.directory, args.jobs)
        return 0
    tmp = Path(tempfile.mkdtemp(prefix="rq4verify-regression-"))
    try:
        record(tmp, args.jobs)
        problems = compare(args.directory, tmp)
        n = sum(1 for p in args.directory.rglob("*") if p.is_file())
        if args.keep:
            shutil.copytree(tmp, args.keep, dirs_exist_ok=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for line in problems:
        print(line)
    print(f"{n} reference files: {'all identical' if not problems else f'{len(problems)} differ'} "
          f"(timings and versions masked)")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
