"""Sphinx extension: a ``|`` in a docstring is text, not a reST substitution reference.

The docstrings are written for ``help()`` as much as for the web pages, in the notation of the
field: ``|dV/V| <= 0.5 %``, ``|lambda_max| dt``. reST reads ``|...|`` as a substitution, which
this project never uses; so, after numpydoc, every ``|`` outside inline literals, literal blocks
and doctest blocks is escaped.
"""

from __future__ import annotations

import re

_LITERAL = re.compile(r"(``.+?``|:[\w:]+:`[^`]*`|`[^`]+`_?)")


def escape_bars(lines: list[str]) -> None:
    """Escape, in place, the bars of ``lines`` that reST would read as substitutions."""
    block_indent = None            # the indentation a literal block must exceed
    in_doctest = False
    expect_block = False
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if not stripped:
            in_doctest = False
            continue
        if block_indent is not None:
            if indent > block_indent:
                continue
            block_indent = None
        if expect_block:
            expect_block = False
            if indent > expect_indent:
                block_indent = expect_indent
                continue
        if stripped.startswith(">>>") or in_doctest:
            in_doctest = True
            continue
        if stripped.endswith("::"):
            expect_block, expect_indent = True, indent
        if "|" in line:
            parts = _LITERAL.split(line)
            lines[i] = "".join(p if k % 2 else p.replace("|", r"\|") for k, p in enumerate(parts))


def _on_docstring(app, what, name, obj, options, lines):
    escape_bars(lines)


def setup(app):
    app.connect("autodoc-process-docstring", _on_docstring, priority=900)
    return {"version": "1", "parallel_read_safe": True}
