"""The user's layout: one import namespace, and the layering rules of the four folders.

* ``rq4verify`` is the only top-level import name installed: the repository's
  ``linear/``, ``nonlinear/``, ``compare/`` and ``aircraft_xml/`` folders are its
  subpackages, and nothing generic is importable from site-packages.
* Only ``nonlinear`` talks to JSBSim: every other module (``linear``, ``aircraft_xml``,
  ``compare`` with its CLI and report layer, the root package) imports without it.
"""

import subprocess
import sys

import pytest

#: Lists every module of rq4verify (the four layout folders included) except the JSBSim side
#: (rq4verify.nonlinear), and the one JSBSim-free module of that side (the integrator table
#: the discrete companion model reads): all of them must import without JSBSim.
_WALK = """
import importlib, pkgutil, rq4verify, rq4verify.linear, rq4verify.compare, rq4verify.aircraft_xml
names = set()
for pkg in (rq4verify, rq4verify.linear, rq4verify.compare, rq4verify.aircraft_xml):
    names.add(pkg.__name__)
    names.update(m.name for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."))
names = sorted(n for n in names if not n.startswith("rq4verify.nonlinear"))
names.append("rq4verify.nonlinear.integration")
"""


def _python(code: str, cwd) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter from ``cwd`` (not the repository root)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd)


def test_every_module_but_the_jsbsim_side_imports_without_jsbsim(tmp_path):
    """linear/, aircraft_xml/, compare/ (CLI and report layer included) and the root package:
    each module imported in turn in one fresh interpreter; the first after whose import jsbsim
    appears in sys.modules is the one that pulls it in."""
    code = (_WALK + "import sys\n"
            "for m in names:\n"
            "    importlib.import_module(m)\n"
            "    if 'jsbsim' in sys.modules:\n"
            "        print('PULLS', m); break\n"
            "print('checked', len(names))\n")
    out = _python(code, tmp_path)
    assert out.returncode == 0, out.stderr
    assert "PULLS" not in out.stdout, out.stdout
    assert int(out.stdout.split()[-1]) >= 80        # the walk found the whole analysis layer


@pytest.mark.parametrize("name", ["linear", "nonlinear", "compare", "aircraft_xml"])
def test_no_generic_top_level_package(name, tmp_path):
    """Outside the repository, only ``rq4verify`` is importable (issue 16)."""
    out = _python(f"import importlib.util; print(importlib.util.find_spec({name!r}) is None)", tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True", f"a top-level '{name}' is importable after install"


def test_subpackages_live_in_the_layout_folders(tmp_path):
    """``rq4verify.<folder>`` is the repository's ``<folder>/`` (the user's layout, one namespace)."""
    code = ("import pathlib, rq4verify.linear, rq4verify.nonlinear, rq4verify.compare, "
            "rq4verify.aircraft_xml\n"
            "for m in (rq4verify.linear, rq4verify.nonlinear, rq4verify.compare, rq4verify.aircraft_xml):\n"
            "    print(pathlib.Path(m.__file__).parent.name)")
    out = _python(code, tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["linear", "nonlinear", "compare", "aircraft_xml"]


def test_linear_model_and_xml_work_without_jsbsim(tmp_path):
    """With jsbsim made unimportable, the linear side and the XML writer still run."""
    code = ("import sys; sys.modules['jsbsim'] = None\n"
            "from rq4verify.linear import default_aircraft\n"
            "from rq4verify.linear.flight_condition import FlightCondition\n"
            "from rq4verify.linear.model import build_linear_model\n"
            "from rq4verify.aircraft_xml import write_aircraft\n"
            "a = default_aircraft()\n"
            "m = build_linear_model(a, FlightCondition.named(a, 'seed')).modes\n"
            f"write_aircraft(a, {str(tmp_path / 'x')!r})\n"
            "print(round(m.short_period.wn_rad_s, 3))")
    out = _python(code, tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "7.394"


def test_library_does_not_choose_a_matplotlib_backend(tmp_path):
    """Only the command line selects a backend (Agg); importing the report layer leaves it alone."""
    code = ("import os; os.environ.pop('MPLBACKEND', None)\n"
            "import matplotlib\n"
            "import rq4verify.compare.report.figures, rq4verify.compare.report.bode_plots\n"
            "import rq4verify.compare.report.sweep_plots, rq4verify.compare.report.run_report\n"
            "print(matplotlib.rcParams._get_backend_or_none())\n"
            "from rq4verify.compare.cli import use_file_backend\n"
            "use_file_backend(); print(matplotlib.get_backend(), os.environ['MPLBACKEND'])")
    out = _python(code, tmp_path)
    assert out.returncode == 0, out.stderr
    assert [w.lower() for w in out.stdout.split()] == ["none", "agg", "agg"]


#: What the command line's parser must not import (``rq4-verify --help`` stays instant; issue 12).
HEAVY = ("numpy", "scipy", "control", "matplotlib", "pandas", "jsbsim")


def test_help_of_every_command_imports_no_numerical_package(tmp_path):
    """``rq4-verify --help`` and ``rq4-verify <cmd> --help`` through ``main`` (the console
    script's entry) in a fresh interpreter: none of the numerical stack is imported. The
    timing (< 0.3 s) is the benchmark's (bench/run_bench.py), not a test's."""
    code = ("import contextlib, io, sys\n"
            "from rq4verify.compare.cli import build_parser, main\n"
            "names = sorted(build_parser()._subparsers._group_actions[0].choices)\n"
            "for argv in [['--help']] + [[n, '--help'] for n in names]:\n"
            "    with contextlib.redirect_stdout(io.StringIO()):\n"
            "        try:\n"
            "            main(argv)\n"
            "        except SystemExit as e:\n"
            "            assert e.code == 0, (argv, e.code)\n"
            f"print(len(names), sorted(m for m in {HEAVY!r} if m in sys.modules))\n")
    out = _python(code, tmp_path)
    assert out.returncode == 0, out.stderr
    n, loaded = out.stdout.strip().split(" ", 1)
    assert int(n) >= 11, out.stdout
    assert loaded == "[]", f"building the parser imports {loaded}"


#: The rooms of ``compare/`` (docs/architecture.md), and its few root modules. A new module
#: goes into the room of its job; a new room is added here, to pyproject's packages and to the
#: architecture page together.
COMPARE_ROOMS = {"flying", "time", "frequency", "reference", "experiments", "verdicts", "runs",
                 "report", "commands"}
COMPARE_ROOT_MODULES = {"__init__.py", "cli.py", "constants.py", "io.py", "linearization.py",
                        # JSBSim models' three linear models (issue 26), beside linearization.py
                        "jsbsim_linearization.py"}


def _repo():
    import pathlib
    return pathlib.Path(__file__).resolve().parents[1]


def test_compare_holds_its_rooms_and_nothing_else():
    compare = _repo() / "compare"
    rooms = {p.name for p in compare.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    loose = {p.name for p in compare.glob("*.py")}
    assert rooms == COMPARE_ROOMS, f"rooms of compare/: {sorted(rooms ^ COMPARE_ROOMS)} differ"
    assert loose == COMPARE_ROOT_MODULES, f"modules at compare/'s root: {sorted(loose ^ COMPARE_ROOT_MODULES)}"


def test_every_package_folder_is_installed():
    """pyproject's ``packages`` lists every folder with an ``__init__.py`` (a folder it misses is
    absent from a wheel, though an editable install hides that)."""
    import tomllib
    pp = tomllib.loads((_repo() / "pyproject.toml").read_text())
    listed = set(pp["tool"]["setuptools"]["packages"])
    found = set()
    for pkg, folder in pp["tool"]["setuptools"]["package-dir"].items():
        base = _repo() / folder
        for init in base.rglob("__init__.py"):
            rel = init.parent.relative_to(base).parts
            found.add(".".join((pkg,) + rel))
    assert found == listed, f"not listed: {sorted(found - listed)}; listed, not found: {sorted(listed - found)}"


# --------------------------------------------------------------------------- the floors of the house
# (tests/import_graph.py: an ast walk over the modules pyproject's package-dir maps)

def _graph():
    import import_graph as g   # tests/ is on sys.path (rootdir conftest)
    mods = g.modules()
    return g, mods, g.edges(mods)


def test_imports_run_only_downward():
    """Every module imports its own room and the floors below it, never a floor above
    (import_graph.FLOORS: compare/'s rooms from io/constants up to the command line)."""
    g, mods, es = _graph()
    bad = g.upward(es)
    assert not bad, "\n".join(f"{e.source}:{e.line} imports {e.target} (floor {g.room_of(e.target)[0]} >= "
                              f"{g.room_of(e.source)[0]})" for e in bad)
    assert all(g.room_of(m) is not None for m in mods), [m for m in mods if g.room_of(m) is None]


def test_no_circle_of_imports():
    g, mods, es = _graph()
    found = [tuple(c) for c in g.cycles(es)]
    assert set(found) <= set(g.KNOWN_CIRCLES), f"circles of imports: {found}"
    assert not [c for c in found if any(m.startswith("rq4verify.compare") for m in c)]


def test_a_deliberate_violation_fails(tmp_path):
    """An analysis module importing a job (upward), and two modules importing each other, are
    found: the rules above are not vacuous."""
    g, mods, _ = _graph()
    up = tmp_path / "bad_time.py"
    up.write_text("from ..runs.pipeline import run_validation\n")
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("def f():\n    from . import b_mod\n")
    b.write_text("from .a_mod import f\n")
    extra = {"rq4verify.compare.time.bad": up, "rq4verify.compare.report.a_mod": a,
             "rq4verify.compare.report.b_mod": b}
    es = g.edges({**mods, **extra})
    bad = g.upward(es)
    assert [(e.source, e.target) for e in bad] == [("rq4verify.compare.time.bad", "rq4verify.compare.runs.pipeline")]
    assert ["rq4verify.compare.report.a_mod", "rq4verify.compare.report.b_mod"] in g.cycles(es)
    lazy = g.lazy_problems(es)
    assert any(e.source == "rq4verify.compare.report.a_mod" for e in lazy)   # and its lazy import says nothing


def test_imports_inside_functions_say_why():
    """Inside compare/ and the root package an import sits in a function only in the command line's
    modules (keeps --help fast), the pytest plugin (every pytest session) or for the JSBSim side
    (compare/ imports without JSBSim), each with a comment saying so."""
    g, mods, es = _graph()
    bad = [e for e in g.lazy_problems(es)
           if e.source.startswith("rq4verify.compare") or (e.source.count(".") == 1
                                                           and e.source.split(".")[1] in ("testing", "pytest_plugin",
                                                                                          "_io", "_names", "errors",
                                                                                          "vocabulary"))]
    assert not bad, "\n".join(f"{e.source}:{e.line} -> {e.target}" for e in bad)


def test_analysis_rooms_measure_only():
    """time/, frequency/ and linearization import no tolerance, plan or verdict (the floors above
    them) and their results carry no verdict: no ``ok``/``passed`` field or property."""
    import ast

    g, mods, es = _graph()
    for e in es:
        if any(e.source.startswith(r) for r in g.ANALYSIS):
            assert not e.target.startswith(("rq4verify.compare.verdicts", "rq4verify.compare.experiments",
                                            "rq4verify.compare.flying", "rq4verify.compare.runs")), e
    for name, path in mods.items():
        if not any(name.startswith(r) for r in g.ANALYSIS):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    fname = (item.name if isinstance(item, ast.FunctionDef) else
                             item.target.id if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name)
                             else None)
                    assert fname not in ("ok", "passed"), f"{name}.{node.name}.{fname}: a verdict in an analysis room"


def test_tests_mirror_the_package():
    """Every folder of tests/ (but data/) is a folder of the package: tests/linear/ tests linear/,
    tests/compare/time/ tests compare/time/ (pvlib's layout)."""
    tests = _repo() / "tests"
    for d in sorted(p for p in tests.rglob("*") if p.is_dir() and "__pycache__" not in p.parts):
        rel = d.relative_to(tests)
        if rel.parts[0] == "data":
            continue
        assert (_repo() / rel).is_dir(), f"tests/{rel} mirrors no package folder"
        assert list(d.glob("test_*.py")) or any(c.is_dir() for c in d.iterdir()), f"tests/{rel} is empty"


#: Test files allowed above :data:`MAX_TEST_LINES`, and why (each to be split when it is free).
LONG_TEST_FILES = {
    "tests/compare/commands/test_faults.py": "issue 23 (hardening) edits it while the rooms move",
}
#: A test file holds one topic; past this many lines it is split by topic.
MAX_TEST_LINES = 500


def test_test_files_hold_one_topic():
    """No test file above 500 lines but the listed ones (split by topic: test_aircraft_data*.py,
    test_published_*.py, test_frequency_estimates.py and _validation.py, test_sas*.py)."""
    long = {p.relative_to(_repo()).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
            for p in (_repo() / "tests").rglob("*.py") if "__pycache__" not in p.parts}
    over = {k: n for k, n in long.items() if n > MAX_TEST_LINES}
    assert set(over) <= set(LONG_TEST_FILES), f"test files above {MAX_TEST_LINES} lines: {over}"
