"""Writing an aircraft data file (the schema of ``docs/data-file.md``) from a document dict.

:func:`data_file_text` turns a dict laid out like a parsed data file (sections as dicts,
numbers bare or as value tables ``{value, source, note, precision}``) into TOML text that
:func:`rq4verify.linear.aircraft_data.load_aircraft` reads back to the same values: floats are
written with ``repr`` (shortest round-trip text), so a written value is the double it was. Used by
``rq4-verify derive`` (derivatives extracted from a JSBSim model, :mod:`rq4verify.nonlinear.extract`),
whose values carry their error estimate as ``precision`` (``repr`` digits say nothing about it).

Standard library only; never imports JSBSim.
"""

from __future__ import annotations

import math

__all__ = ["data_file_text", "toml_value", "toml_string"]


def toml_string(s: str) -> str:
    """A TOML basic string: quotes and backslashes escaped, control characters as \\uXXXX."""
    out = ['"']
    for ch in s:
        code = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _key(k: str) -> str:
    k = str(k)
    if k and all(c.isalnum() or c in "_-" for c in k) and k.isascii():
        return k
    return toml_string(k)


def toml_value(v) -> str:
    """One TOML value: bool, int, finite float (``repr``), string, list or inline table."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write the non-finite number {v!r} into a data file")
        text = repr(v)
        return text if any(c in text for c in ".eE") else text + ".0"
    if isinstance(v, str):
        return toml_string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} into a data file")


def _is_value_table(v) -> bool:
    return isinstance(v, dict) and "value" in v


def _section(lines: list[str], name: str, table: dict) -> None:
    plain = {k: v for k, v in table.items() if not (isinstance(v, dict) and not _is_value_table(v))}
    subs = {k: v for k, v in table.items() if k not in plain}
    if plain or not subs:
        lines.append(f"\n[{name}]")
        for k, v in plain.items():
            lines.append(f"{_key(k)} = {toml_value(v)}")
    for k, v in subs.items():
        _section(lines, f"{name}.{_key(k)}", v)


def data_file_text(doc: dict, header: str = "") -> str:
    """TOML text of a data-file document (top-level scalars first, then one table per section).

    ``header``: comment lines put at the top (each prefixed with ``# ``).
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    for k, v in doc.items():
        if not isinstance(v, dict) or _is_value_table(v):
            lines.append(f"{_key(k)} = {toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, dict) and not _is_value_table(v):
            _section(lines, _key(k), v)
    return "\n".join(lines).lstrip("\n") + "\n"
