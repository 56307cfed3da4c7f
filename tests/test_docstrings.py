"""Issue 24, item 4: every public name carries its numpydoc sections.

What is public and what each must hold is defined once, in ``tests/public_api.py`` (the API
reference of the docs is generated from the same list). The checker is shown to catch a
missing section, a missing or unknown parameter and an entry without a description, on
functions written here, so that a test that passes means something.
"""

import inspect

import pytest

import public_api
from public_api import PublicName, problems, public_names, sections


@pytest.fixture(scope="module")
def names():
    return public_names()


def test_every_public_name_has_its_numpydoc_sections(names):
    bad = {p.name: problems(p) for p in names}
    bad = {k: v for k, v in bad.items() if v}
    assert not bad, "public names without their numpydoc sections (python tests/public_api.py):\n" + \
        "\n".join(f"  {k}: {'; '.join(v)}" for k, v in bad.items())


def test_the_public_names_are_the_packages_exports(names):
    import rq4verify
    import rq4verify.aircraft_xml
    import rq4verify.linear
    import rq4verify.testing

    got = {id(p.obj) for p in names if p.kind != "method"}
    for module in (rq4verify, rq4verify.linear, rq4verify.aircraft_xml, rq4verify.testing):
        exported = {n: getattr(module, n) for n in module.__all__
                    if inspect.isfunction(getattr(module, n)) or inspect.isclass(getattr(module, n))}
        missing = sorted(n for n, obj in exported.items() if id(obj) not in got)
        assert not missing, (module.__name__, missing)
    kinds = {k: sum(p.kind == k for p in names) for k in ("function", "class", "method")}
    assert kinds["function"] >= 40 and kinds["class"] >= 25 and kinds["method"] >= 50, kinds
    # a method of a public class counts, a private one does not
    assert "rq4verify.linear.model.LinearModel.transfer_function" in {p.name for p in names}
    assert not any(p.name.rsplit(".", 1)[1].startswith("_") for p in names)


def test_every_all_entry_exists():
    assert public_api.missing_all_entries() == []


def _documented(a: int, b: float = 1.0, *rest, flag: bool = False, **extra) -> float:
    """Sum.

    Parameters
    ----------
    a : int
        First.
    b : float
        Second [m].
    *rest : float
        More.
    flag : bool
        Unused.
    **extra : dict
        Ignored.

    Returns
    -------
    float
        The sum [m].
    """
    return a + b


def _no_returns(a):
    """Sum.

    Parameters
    ----------
    a : int
        First.
    """
    return a


def _wrong_parameters(a, c):
    """Nothing.

    Parameters
    ----------
    a : int
        First.
    b : int
        Not a parameter.
    c : int
    """


def _returns_none(a) -> None:
    """Nothing.

    Parameters
    ----------
    a : int
        First.
    """


def _check(func):
    return problems(PublicName(func.__qualname__, "function", func))


def test_the_checker_accepts_a_whole_docstring_and_names_what_is_missing():
    assert _check(_documented) == []
    assert _check(_returns_none) == []                      # annotated None: no Returns needed
    assert _check(_no_returns) == ["no Returns section"]
    got = _check(_wrong_parameters)
    assert "documented but not in the signature: b" in got
    assert "parameter c: no description" in got
    assert _check(lambda x: x) == ["no docstring"]


def test_the_parser_reads_the_numpydoc_layout():
    secs = sections(_documented.__doc__)
    assert list(secs) == ["Parameters", "Returns"]
    assert [e.names for e in secs["Parameters"]] == [("a",), ("b",), ("*rest",), ("flag",), ("**extra",)]
    assert secs["Parameters"][1].type == "float" and secs["Parameters"][1].description == "Second [m]."
    assert secs["Returns"][0].names == ("float",) and secs["Returns"][0].description == "The sum [m]."
