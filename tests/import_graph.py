"""The package's import graph, read from the source with :mod:`ast`, and its layering rules.

Not a test module: :mod:`tests.test_layout` uses it, and ``python tests/import_graph.py``
prints the numbers (floors, upward imports, circles, imports inside functions).

Modules are found through pyproject's ``[tool.setuptools.package-dir]`` mapping (the repository's
``linear/`` is ``rq4verify.linear``, ...); every ``import`` and ``from ... import`` of an
``rq4verify`` module is an edge, at module level or inside a function (a function-level import
is a dependency all the same; it only runs later). ``if TYPE_CHECKING:`` imports are edges too.

The floors (:data:`FLOORS`, bottom first): a module may import its own room and the floors
below, never a floor above; no module may take part in a circle of imports. The rooms of
``compare/`` are its subpackages and its root modules (docs/architecture.md).
"""

from __future__ import annotations

import ast
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: The floors, bottom first: each a tuple of rooms (a room is a module or a package prefix).
#: Rooms on one floor may not import each other.
FLOORS = (
    ("rq4verify", "rq4verify.errors", "rq4verify.vocabulary"),
    ("rq4verify._names", "rq4verify._tempdirs", "rq4verify._text", "rq4verify._cache"),
    ("rq4verify._shutdown", "rq4verify._display"),
    ("rq4verify._io",),
    ("rq4verify.linear",),
    ("rq4verify.aircraft_xml",),
    ("rq4verify.nonlinear",),
    ("rq4verify.compare", "rq4verify.compare.io", "rq4verify.compare.constants"),
    ("rq4verify.compare.time",),
    ("rq4verify.compare.frequency",),
    ("rq4verify.compare.linearization", "rq4verify.compare.jsbsim_linearization"),
    ("rq4verify.compare.flying",),
    ("rq4verify.compare.verdicts",),
    ("rq4verify.compare.reference",),
    ("rq4verify.compare.experiments",),
    ("rq4verify.compare.runs",),
    ("rq4verify.compare.report",),
    ("rq4verify.compare.commands",),
    ("rq4verify.compare.cli",),
    ("rq4verify.testing", "rq4verify.pytest_plugin"),
)
#: The analysis rooms: measurements only (histories and models in, numbers out).
ANALYSIS = ("rq4verify.compare.time", "rq4verify.compare.frequency", "rq4verify.compare.linearization",
            "rq4verify.compare.jsbsim_linearization")
#: Circles outside ``compare/`` known and left (each an import inside a function that dodges it).
KNOWN_CIRCLES = (("rq4verify.linear.aero", "rq4verify.linear.aircraft_data", "rq4verify.linear.envelope",
                  "rq4verify.linear.model"),)

#: Where an import inside a function is allowed, and the words its comment must hold (on its
#: line, or on the comment lines just above its block of imports): the command line's modules
#: (``--help`` imports nothing numerical), the pytest plugin (pytest loads it in every session
#: of every project that has rq4-verify installed), and the JSBSim side from anywhere (every
#: module outside ``nonlinear`` imports without JSBSim).
LAZY_ROOMS = {"rq4verify.compare.commands": "--help", "rq4verify.compare.cli": "--help",
              "rq4verify.compare.constants": "--help", "rq4verify.pytest_plugin": "every pytest session"}
LAZY_TARGETS = {"rq4verify.nonlinear": "jsbsim side"}


@dataclass(frozen=True)
class Edge:
    """One import: ``source`` imports ``target`` at line ``line``; ``lazy``: inside a function."""

    source: str
    target: str
    line: int
    lazy: bool
    comment: str


def package_dirs(repo: Path = REPO) -> dict:
    """``{package: folder}`` of pyproject's package-dir mapping."""
    pp = tomllib.loads((repo / "pyproject.toml").read_text(encoding="utf-8"))
    return {pkg: repo / d for pkg, d in pp["tool"]["setuptools"]["package-dir"].items()}


def modules(repo: Path = REPO, extra: dict | None = None) -> dict:
    """``{module name: file}`` of every module of the package (``extra``: more, for tests)."""
    out = {}
    for pkg, base in package_dirs(repo).items():
        for f in sorted(base.rglob("*.py")):
            if ".venv" in f.parts or "__pycache__" in f.parts:
                continue
            parts = list(f.relative_to(base).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            name = ".".join([pkg] + parts)
            if any(p.startswith(".") for p in parts):
                continue
            # the most specific mapping wins (rq4verify.linear lives in linear/, not rq4verify/linear)
            if name not in out or len(str(f)) < len(str(out[name])):
                out[name] = f
    out.update(extra or {})
    return out


def _resolve(current: str, is_package: bool, node, known) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = current.split(".") if is_package else current.split(".")[:-1]
    if node.level:
        base = base[:len(base) - (node.level - 1)]
        mod = ".".join(base + ([node.module] if node.module else []))
    else:
        mod = node.module or ""
    out = []
    for a in node.names:
        cand = f"{mod}.{a.name}"
        out.append(cand if cand in known else mod)
    return out


def _comment_above(lines, i: int) -> str:
    """The comment lines just above line ``i``'s block of imports (the block's other import lines
    and blank lines skipped)."""
    out = []
    j = i - 1
    while j >= 0:
        s = lines[j].strip()
        if s.startswith("#"):
            out.append(s)
        elif not (s.startswith(("from ", "import ")) or s.endswith((",", "(")) or s.endswith(")")):
            break
        j -= 1
    return " ".join(out)


def edges(mods: dict) -> list[Edge]:
    """Every import of an ``rq4verify`` module by a module of ``mods``."""
    out = []
    for name, path in mods.items():
        text = Path(path).read_text(encoding="utf-8")
        lines = text.splitlines()
        tree = ast.parse(text)
        is_pkg = Path(path).name == "__init__.py"

        def visit(node, lazy):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    comment = " ".join(lines[i] for i in range(child.lineno - 1, child.end_lineno)
                                       if "#" in lines[i]) + " " + _comment_above(lines, child.lineno - 1)
                    for target in _resolve(name, is_pkg, child, mods):
                        if target == "rq4verify" or target.startswith("rq4verify."):
                            out.append(Edge(name, target, child.lineno, lazy, comment))
                inner = lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
                visit(child, inner)
        visit(tree, False)
    return out


def room_of(module: str) -> tuple[int, str] | None:
    """(floor, room) of ``module``: the longest room prefix that names it."""
    best = None
    for i, floor in enumerate(FLOORS):
        for room in floor:
            if module == room or module.startswith(room + "."):
                if best is None or len(room) > len(best[1]):
                    best = (i, room)
    return best


def upward(all_edges) -> list[Edge]:
    """Edges to a higher floor, or across rooms of one floor."""
    bad = []
    for e in all_edges:
        s, t = room_of(e.source), room_of(e.target)
        if s is None or t is None or s[1] == t[1]:
            continue
        if t[0] >= s[0]:
            bad.append(e)
    return bad


def cycles(all_edges) -> list[list[str]]:
    """The module-level circles of imports (strongly connected components of more than one
    module, and self-imports), each as its sorted module names."""
    graph: dict = {}
    for e in all_edges:
        if e.source != e.target:
            graph.setdefault(e.source, set()).add(e.target)
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]
    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            strong(v)
    return out


def lazy_imports(all_edges) -> list[Edge]:
    """The imports inside functions."""
    return [e for e in all_edges if e.lazy]


def lazy_problems(all_edges) -> list[Edge]:
    """Imports inside functions that are neither in a room of :data:`LAZY_ROOMS` nor of a target of
    :data:`LAZY_TARGETS` with a comment saying why."""
    bad = []
    for e in lazy_imports(all_edges):
        words = [w for r, w in LAZY_ROOMS.items() if e.source == r or e.source.startswith(r + ".")]
        words += [w for r, w in LAZY_TARGETS.items() if e.target == r or e.target.startswith(r + ".")]
        if not any(w in e.comment.lower() for w in words):
            bad.append(e)
    return bad


def main() -> int:
    mods = modules()
    es = edges(mods)
    internal = [e for e in es if e.target in mods or room_of(e.target)]
    compare = [e for e in internal if e.source.startswith("rq4verify.compare")]
    print(f"{len(mods)} modules, {len(internal)} internal imports ({len(compare)} in compare/)")
    print(f"floors: {len(FLOORS)} ({sum(1 for f in FLOORS if any(r.startswith('rq4verify.compare') for r in f))} "
          f"in compare/)")
    up = upward(internal)
    print(f"upward or sideways imports: {len(up)}")
    for e in up:
        print(f"  {e.source}:{e.line} -> {e.target}")
    cyc = cycles(internal)
    print(f"circles: {len(cyc)}")
    for c in cyc:
        print("  " + " <-> ".join(c))
    lazy = lazy_imports(internal)
    print(f"imports inside functions: {len(lazy)} ({sum(e.source.startswith('rq4verify.compare') for e in lazy)} "
          f"in compare/); without an allowed reason: {len(lazy_problems(internal))}")
    for e in lazy_problems(internal):
        print(f"  {e.source}:{e.line} -> {e.target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
