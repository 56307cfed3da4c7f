"""A tiny TOML writer for the tests (``dumps``), and its round-trip tests.

Every table is written as dotted keys at the top level; a dict that is empty
or has a ``value`` key (a value table ``{value, source, note}``) is written
as an inline table, so the parsed document round-trips exactly.
"""

from __future__ import annotations

import datetime as _dt
import math


# strings are written as the data-file writer writes them (one escaping rule)
from rq4verify.linear.data_file_writer import toml_string as _string  # noqa: E402


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (_dt.datetime, _dt.date, _dt.time)):
        return v.isoformat()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_string(str(k))} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _lines(doc: dict, prefix: str):
    for key, v in doc.items():
        name = f"{prefix}{_string(str(key))}"
        if isinstance(v, dict) and v and "value" not in v:
            yield from _lines(v, name + ".")
        else:
            yield f"{name} = {_value(v)}"


def dumps(doc: dict) -> str:
    """TOML text of ``doc`` (str keys; values: bool, int, float incl. nan/inf, str,
    dates, lists, dicts)."""
    return "\n".join(_lines(doc, "")) + "\n"


# --- the writer's own round-trip test (this module doubles as a test helper) ----------

def test_writer_round_trips_the_rq4a_file():
    import tomllib
    from importlib import resources

    text = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
    doc = tomllib.loads(text)
    assert tomllib.loads(dumps(doc)) == doc


def test_writer_round_trips_special_values():
    import tomllib

    doc = {"a": {"b": {"value": float("inf"), "note": 'q"\\\x7f\n'}, "c": -0.0, "e": {}},
           "n": [1, 2.5, "x", True], "huge": 10**30}
    back = tomllib.loads(dumps(doc))
    assert back["a"]["b"]["value"] == float("inf")
    assert back["a"]["b"]["note"] == 'q"\\\x7f\n'
    assert math.isnan(tomllib.loads(dumps({"x": float("nan")}))["x"])
    assert back["n"] == [1, 2.5, "x", True] and back["huge"] == 10**30 and back["a"]["e"] == {}
