"""A bad ``--aircraft`` file: exit code 2, one line on stderr naming the field, no traceback.

Runs the real command line in a subprocess (``python -m compare.cli``, the
same entry point as the ``rq4-verify`` script), and its ``main`` in-process, for every
subcommand that takes ``--aircraft``, so a new subcommand is covered as soon as it exists.
"""

from __future__ import annotations

import argparse
import copy
import json
import subprocess
import sys
import tomllib
from importlib import resources

import pytest

from rq4verify.compare.cli import EXIT_BAD_INPUT, build_parser, main
from test_aircraft_data_writer import dumps

RQ4A_DOC = tomllib.loads(
    resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"))


def _subcommands_with_aircraft() -> list[str]:
    """Subcommands that accept --aircraft and need no other required argument."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    names = []
    for name, p in sorted(sub.choices.items()):
        opts = {o for a in p._actions for o in a.option_strings}
        required = [a for a in p._actions
                    if (a.required or not a.option_strings) and "--aircraft" not in a.option_strings]
        if "--aircraft" in opts and not required:
            names.append(name)
    return names


COMMANDS = _subcommands_with_aircraft()


def _bad_files(tmp_path):
    """(file, field or text the message must name) for several kinds of bad file."""
    doc = copy.deepcopy(RQ4A_DOC)
    doc["mass"]["Ixx_kg_m2"]["value"] = -5.0
    neg = tmp_path / "negative_ixx.toml"
    neg.write_text(dumps(doc), encoding="utf-8")

    doc = copy.deepcopy(RQ4A_DOC)
    doc["derivatives"]["lateral"]["Cn_betta"] = 0.007
    typo = tmp_path / "typo.toml"
    typo.write_text(dumps(doc), encoding="utf-8")

    doc = copy.deepcopy(RQ4A_DOC)
    doc["geometry"]["span_m"]["value"] = float("nan")
    nan = tmp_path / "nan.toml"
    nan.write_text(dumps(doc), encoding="utf-8")

    broken = tmp_path / "broken.toml"
    broken.write_text("schema_version = = 1\n", encoding="utf-8")
    return [
        (neg, "field 'mass.Ixx_kg_m2': must be positive"),
        (typo, "field 'derivatives.lateral.Cn_betta': unknown field; did you mean 'Cn_beta'?"),
        (nan, "field 'geometry.span_m': must be finite"),
        (broken, "not valid TOML"),
        (tmp_path / "missing.toml", "file not found"),
    ]


def _run(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", *argv], capture_output=True,
                          text=True, timeout=120)


def test_audit_is_discovered():
    assert "audit" in COMMANDS


def _assert_one_bad_file_line(command, path, expected, code, out, err):
    assert code == EXIT_BAD_INPUT, (command, path.name, err)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"rq4-verify {command}: error: {path}"), lines[0]
    assert expected in lines[0], (expected, lines[0])
    assert out == "", out


@pytest.mark.parametrize("command", COMMANDS)
def test_bad_aircraft_file_exits_2_with_one_line(tmp_path, command, capsys):
    """Every kind of bad file through ``main`` in this process (issue 22: a subprocess costs an
    interpreter and the numerical imports, 2-5 s a command on 2 cores; the real entry point is
    :func:`test_bad_aircraft_file_through_the_entry_point`)."""
    for path, expected in _bad_files(tmp_path):
        code = main([command, "--aircraft", str(path)])
        out, err = capsys.readouterr()
        _assert_one_bad_file_line(command, path, expected, code, out, err)


@pytest.mark.slow   # one interpreter per command: > 3 s of CPU each
@pytest.mark.parametrize("command", COMMANDS)
def test_bad_aircraft_file_through_the_entry_point(tmp_path, command):
    """The first kind of bad file through the real entry point (a subprocess per command)."""
    path, expected = _bad_files(tmp_path)[0]
    proc = _run(command, "--aircraft", str(path))
    _assert_one_bad_file_line(command, path, expected, proc.returncode, proc.stdout, proc.stderr)


def test_audit_json_with_bad_file_prints_nothing_on_stdout(tmp_path):
    path, expected = _bad_files(tmp_path)[0]
    proc = _run("audit", "--aircraft", str(path), "--json")
    assert proc.returncode == 2 and proc.stdout == ""
    assert expected in proc.stderr


def test_in_process_main_returns_2(tmp_path, capsys):
    path, expected = _bad_files(tmp_path)[1]
    assert main(["audit", "--aircraft", str(path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err


def test_good_file_exits_0_and_prints_json(tmp_path):
    path = tmp_path / "rq4a.toml"
    path.write_text(dumps(RQ4A_DOC), encoding="utf-8")
    proc = _run("audit", "--aircraft", str(path), "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["source"] == str(path)
    assert out["summary"]["error"] >= 1     # the 10,000 m / 10,000 ft inconsistency


def test_version_prints_the_installed_version_and_exits_0():
    from importlib import metadata
    proc = _run("--version")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"rq4-verify {metadata.version('rq4-verify')}\n"


def test_console_exit_keeps_code_output_and_exit_handlers(tmp_path):
    """``console_main`` ends with ``os._exit`` (no interpreter teardown): the exit code, every line
    of the buffered (piped) output and the ``atexit`` handlers are those of the ordinary exit."""
    marker = tmp_path / "atexit.txt"
    runs = {}
    for entry in ("import sys; from rq4verify.compare.cli import main; sys.exit(main())",
                  "from rq4verify.compare.cli import console_main; console_main()"):
        code = (f"import atexit, sys; atexit.register(lambda: open({str(marker)!r}, 'a').write('ran\\n')); "
                f"sys.argv = ['rq4-verify', 'audit']; {entry}")
        runs[entry] = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                     timeout=120)
    plain, fast = runs.values()
    assert fast.returncode == plain.returncode
    assert fast.stdout == plain.stdout and fast.stdout.rstrip().splitlines()[-1].startswith("summary:")
    assert fast.stderr == plain.stderr
    assert marker.read_text().splitlines() == ["ran", "ran"]
