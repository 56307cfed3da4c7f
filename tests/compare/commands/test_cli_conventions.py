"""One meaning per option and one exit rule, on every command (README, "Commands" and "Exit codes").

- ``--json``: the result as one JSON document on stdout, nothing else there;
- ``--out``: where the command's files go; commands whose product is what they print write
  ``<command>.json`` (the ``--json`` document) there;
- ``--quiet``: no progress bar, nothing else (the result is still printed);
- a command that prints FAIL exits 1, and exits 0 when it prints none (``audit`` and ``seed``
  report on the data source and print no FAIL; they exit 1 only with ``--fail-on``).

The tables below name every command the parser has: a new command fails
:func:`test_every_command_is_covered` until it is added.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys

import pytest

from rq4verify.compare.cli import build_parser
from rq4verify.compare.commands._common import JSON_HELP, QUIET_HELP
from test_faults import _main


def _subparsers() -> dict:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


SUBPARSERS = _subparsers()

#: argv of each command for the behaviour tests ("{out}" is replaced by a fresh folder or file)
#: FAST ones take a few seconds each; the others (run, bode, batch, and those that draw or
#: compute for more than ~5 s on 2 CPUs) are marked slow.
FAST = {
    "audit": [],
    "trim": ["--condition", "seed"],
    "linearize": ["--condition", "seed"],
    "sensitivity": ["--top", "2"],
    "export": ["--out", "{out}/model.json"],
    "xml": ["--out", "{out}/root"],
}
SLOW = {
    # the 737 trims and checks; its flight verification is not run (not judged): exit 3 without
    # --allow-not-judged
    "fleet": ["--models", "737", "--allow-not-judged", "--jobs", "1", "--out", "{out}/fleet"],
    "derive": ["--aircraft", "jsbsim:737", "--condition", "cruise_init", "--out", "{out}/737.toml"],
    "steps": ["--amplitude-deg", "0.1", "--jobs", "1"],   # 12 s on 2 CPUs
    "linear": ["--condition", "seed"],           # --out draws 16 figures
    "seed": [],
    "uncertainty": ["--samples", "20", "--jobs", "1"],
    "sweep": ["--altitude-m", "3000", "--speed-kt", "300", "--jobs", "1", "--out", "{out}/sweep"],
    "run": ["--jobs", "1", "--out", "{out}/results"],
    "bode": ["--surfaces", "aileron", "--jobs", "1"],
    "batch": ["{out}/batch.toml", "--jobs", "1", "--out", "{out}/batch"],
    "sas": ["--condition", "seed", "--loops", "yaw", "--out", "{out}/sas"],
}
BATCH_TOML = '[[case]]\nid = "seed"\ncondition = "seed"\ninput_set = "modes"\n'
#: Commands whose --out only writes <command>.json (their product is what they print).
JSON_ONLY_OUT = ("audit", "seed", "trim", "linearize", "sensitivity")


def test_every_command_is_covered():
    assert set(SUBPARSERS) == set(FAST) | set(SLOW)


def _options(name) -> dict:
    return {o: a for a in SUBPARSERS[name]._actions for o in a.option_strings}


@pytest.mark.parametrize("name", sorted(SUBPARSERS))
def test_json_out_quiet_on_every_command_with_one_meaning(name):
    opts = _options(name)
    assert {"--json", "--out", "--quiet"} <= set(opts), name
    assert opts["--json"].help == JSON_HELP and opts["--json"].nargs == 0
    assert opts["--quiet"].help == QUIET_HELP and opts["--quiet"].nargs == 0
    assert opts["--out"].metavar in ("DIR", "FILE")


@pytest.mark.parametrize("name", sorted(n for n in SUBPARSERS if "--condition" in _options(n)))
def test_condition_help_lists_what_the_parser_accepts(name):
    text = _options(name)["--condition"].help
    for known in ("mission", "seed", "reference"):
        assert known in text


def _argv(name, argv, tmp_path):
    (tmp_path / "batch.toml").write_text(BATCH_TOML, encoding="utf-8")
    return [name] + [a.replace("{out}", str(tmp_path)) for a in argv]


def _cli(argv, timeout=900):
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", *argv], capture_output=True,
                          text=True, timeout=timeout)


FAIL = re.compile(r"\bFAIL(ED)?\b")


def _check_conventions(name, argv, tmp_path, cli=None):
    """Text and --json runs: the exit rule, one JSON document, --out's <command>.json.

    ``cli`` runs one argv (default :func:`_cli`, a subprocess: the real entry point)."""
    cli = cli or _cli
    text_dir, json_dir = tmp_path / "text", tmp_path / "json"
    text_dir.mkdir()
    json_dir.mkdir()
    text = cli(_argv(name, argv, text_dir) + ["--quiet"])
    assert text.returncode in (0, 1), text.stderr
    printed_fail = bool(FAIL.search(text.stdout + text.stderr))
    assert (text.returncode == 1) == printed_fail, (name, text.returncode, text.stdout[-2000:])
    assert text.stdout.strip(), "--quiet must not hide the result"
    extra = [] if "--out" in argv else ["--out", str(json_dir / "out")]
    js = cli(_argv(name, argv, json_dir) + ["--json", "--quiet"] + extra)
    assert js.returncode == text.returncode, js.stderr
    doc = json.loads(js.stdout)          # the whole of stdout is one document
    assert doc
    if name in JSON_ONLY_OUT:
        assert json.loads((json_dir / "out" / f"{name}.json").read_text()) == doc


@pytest.mark.parametrize("name", sorted(FAST))
def test_conventions_fast_commands(name, tmp_path, capsys):
    """In this process (test_faults's ``_main``: two subprocesses per command were ~15 s of the
    fast suite each on a slow 2-core machine); the slow commands below run the real entry point."""
    _check_conventions(name, FAST[name], tmp_path, cli=lambda argv: _main(capsys, *argv))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW))
def test_conventions_slow_commands(name, tmp_path):
    _check_conventions(name, SLOW[name], tmp_path)


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_steps_that_print_fail_exit_1(tmp_path):
    """At 1 deg the altitude channel leaves its 3 % class (README, linearity envelope): FAIL rows, exit 1."""
    r = _cli(["steps", "--amplitude-deg", "1", "--jobs", "1", "--quiet"])
    assert r.returncode == 1, r.stderr
    assert "FAIL" in r.stdout


def test_audit_hide_ok_and_fail_on(tmp_path):
    r = _cli(["audit", "--hide-ok"])
    assert r.returncode == 0 and "ERROR" in r.stdout and "\nOK " not in r.stdout
    assert _cli(["audit", "--fail-on", "error"]).returncode == 1


@pytest.mark.slow
def test_seed_fail_on_mismatch():
    assert _cli(["seed", "--fail-on", "mismatch"]).returncode == 1   # 9 unexplained values (README)
    assert _cli(["seed"]).returncode == 0
