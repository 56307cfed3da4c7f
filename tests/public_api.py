"""The public names of rq4-verify and the numpydoc sections their docstrings must hold.

Not a test module: :mod:`tests.test_docstrings` uses it, ``docs/conf.py`` builds the API
reference from :func:`public_names`, and ``python tests/public_api.py`` prints the count and
every name that lacks a section.

**Public** (stated in docs/api/index.md): what a user imports by the package's own word.

1. every function and class named in the ``__all__`` of ``rq4verify`` or of one of its
   subpackages (``rq4verify.linear``, ``rq4verify.aircraft_xml``, ...: a package's
   ``__init__``), and of :mod:`rq4verify.testing`, the assertion helpers that ``rq4verify``'s
   docstring offers for users' own suites;
2. every method of a class of 1 whose name does not start with ``_`` and that the class's
   own body defines (plain, ``classmethod`` or ``staticmethod``; a ``property`` is an attribute,
   documented by its one line).

A module's own ``__all__`` (``rq4verify.linear.model``) states what ``from module import *``
takes, inside the house: its names are documented, not promised (their docstrings are read on
the room pages but are not held to the sections).

Each object counts once, under the module that defines it.

**The sections** (numpydoc; read with :func:`sections`, a small parser of the numpydoc layout, so
the test needs no Sphinx):

* a function or method: ``Parameters`` naming every parameter of its signature but ``self`` and
  ``cls`` (``*args`` and ``**kwargs`` with their stars), none it does not have, each with a type
  and a description; unless it returns nothing (no ``return value`` in its body, or annotated
  ``-> None``), ``Returns`` (``Yields`` for a generator), each entry with a description;
* a class: ``Parameters`` naming every parameter of its constructor (a dataclass's fields), each
  with a type and a description, unless the constructor takes none or is a built-in's (an
  exception's message).
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from import_graph import modules  # noqa: E402

#: The numpydoc sections this project reads (numpydoc's own list).
SECTION_TITLES = ("Parameters", "Other Parameters", "Returns", "Yields", "Receives", "Raises", "Warns",
                  "Warnings", "See Also", "Notes", "References", "Examples", "Attributes", "Methods")


@dataclass(frozen=True)
class PublicName:
    """One public object.

    Parameters
    ----------
    name : str
        Its dotted path under the module that defines it (``rq4verify.linear.model.LinearModel``,
        ``rq4verify.linear.model.LinearModel.to_dict``).
    kind : str
        ``"function"``, ``"class"`` or ``"method"``.
    obj : object
        The function, class or (unwrapped) method.
    owner : type or None
        The class of a method, else None.
    """

    name: str
    kind: str
    obj: object
    owner: type | None = None


#: Modules that are public although they are not packages (rule 1 of the module docstring).
PUBLIC_MODULES = ("rq4verify.testing",)


def _public_modules() -> list[str]:
    """The packages of rq4verify none of whose dotted parts starts with ``_``, and :data:`PUBLIC_MODULES`."""
    return sorted(name for name, file in modules().items()
                  if not any(p.startswith("_") for p in name.split("."))
                  and (name in PUBLIC_MODULES or file.name == "__init__.py"))


def public_names() -> list[PublicName]:
    """Every public function, class and method (the rules of this module's docstring), sorted.

    Returns
    -------
    list of PublicName
        Each object once, named under the module that defines it.
    """
    found: dict = {}

    def add(obj):
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            return
        key = f"{obj.__module__}.{obj.__qualname__}"
        if key not in found:
            found[key] = PublicName(key, "class" if inspect.isclass(obj) else "function", obj)

    for modname in _public_modules():
        module = importlib.import_module(modname)
        for n in getattr(module, "__all__", ()):
            add(getattr(module, n))
    for cls in [p.obj for p in found.values() if p.kind == "class"]:
        for attr, value in vars(cls).items():
            if attr.startswith("_"):
                continue
            func = value.__func__ if isinstance(value, (classmethod, staticmethod)) else value
            if inspect.isfunction(func):
                key = f"{cls.__module__}.{cls.__qualname__}.{attr}"
                found.setdefault(key, PublicName(key, "method", func, cls))
    return sorted(found.values(), key=lambda p: p.name)


def missing_all_entries() -> list[str]:
    """Names listed in a public module's ``__all__`` that the module does not define.

    Returns
    -------
    list of str
        ``module.name`` of each.
    """
    out = []
    for modname in _public_modules():
        module = importlib.import_module(modname)
        out += [f"{modname}.{n}" for n in getattr(module, "__all__", ()) if not hasattr(module, n)]
    return out


# --- the numpydoc layout ------------------------------------------------------------------------

@dataclass(frozen=True)
class Entry:
    """One entry of a Parameters/Returns-like section.

    Parameters
    ----------
    names : tuple of str
        The names the entry documents (``x1, x2 : float`` documents two; a Returns entry
        without a name has its type here).
    type : str
        The text after the colon ('' when there is none).
    description : str
        The indented text below it, joined.
    """

    names: tuple
    type: str
    description: str


def sections(doc: str | None) -> dict:
    """The sections of a numpydoc docstring.

    Parameters
    ----------
    doc : str or None
        The docstring (``inspect.getdoc``'s, or raw: it is dedented here).

    Returns
    -------
    dict
        ``{title: [Entry, ...]}`` for every section of :data:`SECTION_TITLES` found (a title
        followed by a line of dashes as long as it); the entries of sections other than
        Parameters-like ones are parsed the same way and may be meaningless.
    """
    if not doc:
        return {}
    lines = inspect.cleandoc(doc).splitlines()
    starts = []
    for i in range(len(lines) - 1):
        title, rule = lines[i].strip(), lines[i + 1].strip()
        if title in SECTION_TITLES and rule and set(rule) == {"-"} and len(rule) >= len(title) - 1 \
                and lines[i] == lines[i].lstrip():
            starts.append((i, title))
    out = {}
    for k, (i, title) in enumerate(starts):
        end = starts[k + 1][0] if k + 1 < len(starts) else len(lines)
        body = lines[i + 2:end]
        entries, current = [], None
        for line in body:
            if line and not line[0].isspace():
                if current:
                    entries.append(current)
                head, _, typ = line.partition(" : ") if " : " in line else (line.rstrip(":"), "", "")
                names = tuple(n.strip() for n in head.split(",") if n.strip())
                current = [names, typ.strip(), []]
            elif current is not None and line.strip():
                current[2].append(line.strip())
        if current:
            entries.append(current)
        out[title] = [Entry(n, t, " ".join(d)) for n, t, d in entries]
    return out


# --- what each public name must hold ------------------------------------------------------------

def _returns_something(func) -> bool:
    """True when ``func``'s own body returns a value (or yields), ignoring nested functions."""
    hints = getattr(func, "__annotations__", {})
    if "return" in hints and hints["return"] in (None, "None"):
        return False
    try:
        source = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return True
    tree = ast.parse(source)
    node = tree.body[0]

    def walk(n):
        for child in ast.iter_child_nodes(n):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
                continue
            if isinstance(child, (ast.Yield, ast.YieldFrom)):
                return True
            if isinstance(child, ast.Return) and child.value is not None and not (
                    isinstance(child.value, ast.Constant) and child.value.value is None):
                return True
            if walk(child):
                return True
        return False
    return walk(node)


def _is_generator(func) -> bool:
    return inspect.isgeneratorfunction(func)


def _parameters(p: PublicName) -> list[str]:
    """The parameter names the docstring must document (``*args``, ``**kwargs`` with stars)."""
    target = p.obj
    if p.kind == "class":
        init = None
        for klass in p.obj.__mro__:
            if "__init__" in vars(klass):
                init = vars(klass)["__init__"]
                break
        if init is None or not inspect.isfunction(init):
            return []                   # object's or a built-in's constructor (an exception's message)
        target = init
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return []
    out = []
    for i, (name, par) in enumerate(sig.parameters.items()):
        if i == 0 and name in ("self", "cls") and (p.kind != "function"):
            continue
        if p.kind == "method" and i == 0 and isinstance(vars(p.owner).get(p.name.rsplit(".", 1)[1]),
                                                       (classmethod,)):
            continue
        stars = {inspect.Parameter.VAR_POSITIONAL: "*", inspect.Parameter.VAR_KEYWORD: "**"}.get(par.kind, "")
        out.append(stars + name)
    return out


def problems(p: PublicName) -> list[str]:
    """What ``p``'s docstring lacks (empty when it holds every section it must).

    Parameters
    ----------
    p : PublicName
        The public name.

    Returns
    -------
    list of str
        One line per problem: a missing section, an undocumented or unknown parameter, an entry
        without a type or a description.
    """
    doc = p.obj.__doc__
    if p.kind == "class" and dataclasses.is_dataclass(p.obj) and doc and doc.startswith(p.obj.__name__ + "("):
        doc = None                       # the docstring dataclasses writes when there is none
    if not doc or not doc.strip():
        return ["no docstring"]
    secs = sections(doc)
    out = []
    wanted = _parameters(p)
    if wanted:
        params = secs.get("Parameters", []) + secs.get("Other Parameters", [])
        if "Parameters" not in secs:
            out.append("no Parameters section")
        else:
            documented = [n for e in params for n in e.names]
            missing = [w for w in wanted if w not in documented and w.lstrip("*") not in documented]
            extra = [d for d in documented if d not in wanted and "*" + d not in wanted
                     and "**" + d not in wanted]
            if missing:
                out.append(f"parameters not documented: {', '.join(missing)}")
            if extra:
                out.append(f"documented but not in the signature: {', '.join(extra)}")
            for e in params:
                if not e.type:
                    out.append(f"parameter {', '.join(e.names)}: no type")
                if not e.description:
                    out.append(f"parameter {', '.join(e.names)}: no description")
    if p.kind != "class" and _returns_something(p.obj):
        title = "Yields" if _is_generator(p.obj) else "Returns"
        if title not in secs:
            out.append(f"no {title} section")
        else:
            for e in secs[title]:
                if not e.description:
                    out.append(f"{title} entry {', '.join(e.names) or e.type}: no description")
    return out


def main() -> int:
    names = public_names()
    bad = {p.name: problems(p) for p in names}
    bad = {k: v for k, v in bad.items() if v}
    kinds = {k: sum(p.kind == k for p in names) for k in ("function", "class", "method")}
    print(f"{len(names)} public names ({kinds['function']} functions, {kinds['class']} classes, "
          f"{kinds['method']} methods); {len(names) - len(bad)} with their numpydoc sections")
    for name, why in bad.items():
        print(f"  {name}: {'; '.join(why)}")
    for name in missing_all_entries():
        print(f"  __all__ names what the module does not define: {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
