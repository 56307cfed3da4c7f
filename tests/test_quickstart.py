"""Issue 22, items 2 and 6: the README's two commands are what CI runs first, golden files never
depend on the last bit of a float, help texts name only paths that exist.

Findings reproduced first: ``python -m pytest -q`` after ``pip install -e '.[test]'`` failed on 5
Dask tests ("--scheduler needs dask.distributed") and on ``test_repo_copy_matches_generator``
(``60.117556251625984`` committed against ``60.11755625162595`` generated), while ``.ci/run``
installed ``.[test,dask]`` and so never ran the README's command; ``batch --help`` pointed to
``compare/batch.py``, which does not exist.
"""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from golden import GOLDEN_RTOL, text_difference

ROOT = Path(__file__).resolve().parent.parent


def readme_quickstart() -> list[str]:
    """The command lines of the README's Quickstart block."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Quickstart", 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def ci_commands() -> list[str]:
    """The command lines of .ci/run (no comments, no shell set-up)."""
    lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    return [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")
            and not ln.startswith(("set ", "cd ", "rm ", "start=", "echo ", "if ", "fi", "  "))]


def test_readme_quickstart_is_two_commands_that_ci_runs_verbatim_first():
    readme = readme_quickstart()
    assert len(readme) == 2
    assert "pip install -e '.[test]'" in readme[0] and "rq4-verify run" in readme[0]
    assert readme[1] == ".venv/bin/python -m pytest -q"
    ci = ci_commands()
    assert ci[:2] == readme, (ci[:4], readme)
    # only then the extras: the README's commands run with the 'test' extra alone
    assert all("dask" not in c for c in ci[:2])
    assert any("'.[test,dask]'" in c for c in ci[2:])
    assert any("-m slow" in c for c in ci[2:]) and any("-m \"dask and not slow\"" in c for c in ci[2:])


def test_readme_states_the_fast_suite_time_and_ci_prints_it():
    text = (ROOT / "README.md").read_text(encoding="utf-8").split("## Quickstart", 1)[1].split("\n## ", 1)[0]
    m = re.search(r"about (\d+) s on 2 idle cores: measured .* in (\d+) s of CPU", text, re.S)
    assert m, "the Quickstart states the measured time of the fast suite"
    assert float(m.group(1)) <= 180.0 and float(m.group(2)) / 2 <= 180.0
    assert "the fast suite) took" in (ROOT / ".ci" / "run").read_text()


def test_golden_comparison_ignores_the_last_bit_but_not_a_change():
    committed = '<run start="0.0" end="60.117556251625984" dt="0.008333333333333333">'
    generated = '<run start="0.0" end="60.11755625162595" dt="0.008333333333333333">'
    assert committed != generated and text_difference(committed, generated) is None
    assert text_difference(committed, committed.replace("60.1175562516", "60.1175562517"))
    assert text_difference(committed, committed.replace("start", "begin"))
    assert GOLDEN_RTOL == 1e-12


def _help_texts() -> dict:
    import os
    from rq4verify.compare.cli import build_parser
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "10000"     # no line wrapping (argparse breaks lines at hyphens)
    try:
        parser = build_parser()
        sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
        out = {"rq4-verify": parser.format_help()}
        for name, p in sub.choices.items():
            out[name] = p.format_help()
    finally:
        if saved is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = saved
    return out


PATH = re.compile(r"\b((?:[A-Za-z_][\w.-]*/)+[\w.-]*\w|[\w-]+\.(?:py|toml|md))\b")


def test_help_texts_name_only_paths_that_exist():
    """Finding: ``batch --help`` pointed to ``compare/batch.py``."""
    # what the commands write, or a placeholder of the user's (DIR/aircraft/NAME/NAME.xml)
    known_outputs = ("results", "sweep", "batch", "figures", "histories", "points", "cases", "aircraft",
                     "scripts", "engine")
    for cmd, text in _help_texts().items():
        text = " ".join(text.split())
        for path in PATH.findall(text):
            if (path.startswith(("tcp:", "http", "DIR/")) or "NAME" in path
                    or path.split("/")[0].split(".")[0] in known_outputs):
                continue        # what the command writes, or a scheduler address
            if "/" not in path and not path.endswith(".py"):
                continue        # a bare output name (report.md, sweep.csv, CONFIG.toml)
            if "/" not in path:
                hits = [p for p in ROOT.rglob(path) if ".venv" not in p.parts]
                assert hits or path in ("CONFIG.toml", "FILE.toml"), (cmd, path)
                continue
            top = {p.name for p in ROOT.iterdir()}
            if path.split("/")[0] not in top and not re.search(r"\.(py|toml|md|xml)$", path):
                continue        # not a repository path (Bode/Nichols, steps/ramps)
            assert (ROOT / path).exists(), (cmd, path)


@pytest.mark.parametrize("command", ["run", "steps", "sweep", "batch", "linearize", "sas"])
def test_judging_commands_document_exit_3_and_allow_it(command):
    text = " ".join(_help_texts()[command].split())
    assert "--allow-not-judged" in text
    assert "3" in text.split("exit", 1)[1] if "exit" in text else True


def test_cli_reference_exit_code_table_has_not_judged():
    """The exit codes moved with the Commands section to the command-line page (docs/cli.md)."""
    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8").split("### Exit codes", 1)[1].split("\n## ", 1)[0]
    assert re.search(r"^\| 3 \| .*could not be judged.*--allow-not-judged", text, re.M), text[:2000]


def test_ci_builds_the_docs_with_warnings_as_errors_and_runs_their_doctests_after_the_quickstart():
    """Issue 24, item 4: the documentation is built in CI (``-W``) and its examples run as doctests,
    from the ``docs`` extra, after the README's two commands; nothing is fetched (no intersphinx)."""
    ci = ci_commands()
    docs = [i for i, c in enumerate(ci) if "-m sphinx" in c]
    assert len(docs) == 2 and min(docs) >= 2, ci
    assert all(" -W " in ci[i] for i in docs)
    assert {ci[i].split(" -b ")[1].split()[0] for i in docs} == {"html", "doctest"}
    install = next(i for i, c in enumerate(ci) if "docs]'" in c)
    assert 2 <= install < min(docs)
    conf = (ROOT / "docs" / "conf.py").read_text(encoding="utf-8")
    assert "intersphinx" not in conf
    assert "docs = [" in (ROOT / "pyproject.toml").read_text(encoding="utf-8")


def test_readme_is_short_and_links_every_docs_page_that_exists():
    """Issue 24, item 4: the README stays at most 250 lines; the rest lives on the docs pages, and
    the README links each of them (every relative link it has points to a file that exists)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    links = set(re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text))
    local = {link for link in links if not link.startswith(("http://", "https://"))}
    assert all((ROOT / link).exists() for link in local), sorted(l for l in local if not (ROOT / l).exists())
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md") if p.stem not in ("index", "contributing")}
    assert pages <= local, sorted(pages - local)
    assert "CONTRIBUTING.md" in local and (ROOT / "CONTRIBUTING.md").is_file()
