"""Text from data files: what a text field may hold, and how it goes into each output format.

Strings of a data file (the aircraft title, every ``source`` and ``note`` of a value
table) and other text a user chooses (a data file's path, a batch file's path) reach
generated Python modules, Markdown and HTML reports, JSBSim XML, JSON, MATLAB files
and figure titles. Each of them is *data* in every output, never code or markup:

* :func:`text_problem` is the input rule (:class:`~rq4verify.linear.aircraft_data.AircraftData`
  applies it to every string of a data file, the batch loader to its strings): no
  character of the Unicode categories Cc (control characters, the line feed among
  them), Cf (format characters: the bidirectional overrides U+202A-U+202E and
  U+2066-U+2069, the zero-width space U+200B, the byte-order mark U+FEFF, ...), Zl (the
  line separator U+2028) or Zp (the paragraph separator U+2029), nor the
  non-characters U+FFFE and U+FFFF. Such characters break one-line messages and tables,
  make XML malformed, or make a text display otherwise than it reads.
* one escaping function per output format, used by every writer of that format:

  ========  ========================  ===================================================
  format    function                  what it guarantees
  ========  ========================  ===================================================
  ``.py``   :func:`py_text`           the text inside a ``"..."`` or ``\"\"\"...\"\"\"``
                                      string literal (docstrings included) reads back as
                                      itself: backslashes and quotes escaped, anything not
                                      printable written as ``\\uXXXX``
  ``.md``   :func:`md_text`           inline text: Markdown punctuation and ``|`` backslash-
                                      escaped (CommonMark), so no emphasis, link, raw HTML,
                                      table cell or math is made; one line
  ``.html`` :func:`html_text`         character data or a quoted attribute value:
                                      ``& < > " '`` as references
  ``.xml``  :func:`xml_text`          character data or an attribute value handed to
                                      ElementTree (which escapes ``& < >``): characters
                                      XML 1.0 does not allow replaced by U+FFFD; with
                                      ``comment=True`` the content of ``<!-- -->`` (no
                                      ``--``, no trailing ``-``)
  ``.json`` :func:`json_text`         a whole document: ``json.dumps`` of the plain data
                                      (:func:`rq4verify._io.to_jsonable`), ASCII only, no
                                      NaN
  ``.mat``  :func:`mat_text`          a MATLAB char array: one UTF-16 unit per character
                                      (characters beyond U+FFFF replaced by U+FFFD)
  figures   :func:`figure_text`       a Matplotlib text (titles): ``$`` escaped, so no
                                      mathtext is parsed
  ========  ========================  ===================================================

The Markdown of the reports is also the source of their HTML pages
(:func:`rq4verify.compare.report.html.markdown_page`), which reads the escapes of
:func:`md_text` back (:func:`md_unescape_split`). ``tests/compare/commands/test_hostile_text.py`` drives
hostile titles and notes through every format and parses the result.

Numpy-free: the command line's parser imports this module.
"""

from __future__ import annotations

import html
import json
import math
import re
import unicodedata

__all__ = ["REJECTED_CATEGORIES", "text_problem", "py_text", "md_text", "md_unescape_split",
           "html_text", "xml_text", "json_text", "mat_text", "figure_text"]

#: Unicode categories a text field may not hold (see the module docstring).
REJECTED_CATEGORIES = {"Cc": "a control character", "Cf": "an invisible format character",
                       "Zl": "a line separator", "Zp": "a paragraph separator"}
_NONCHARACTERS = "\ufffe\uffff"


def text_problem(value: str) -> str | None:
    """Why ``value`` may not be a text field (None if it may), naming the first bad character.

    >>> text_problem("RQ-4A Global Hawk") is None
    True
    >>> text_problem("RQ-4A\\u202e")
    'contains U+202E (an invisible format character, RIGHT-TO-LEFT OVERRIDE); remove it: text fields must be visible text on one line (no character of the Unicode categories Cc, Cf, Zl, Zp)'
    """
    for c in value:
        cat = unicodedata.category(c)
        if cat in REJECTED_CATEGORIES or c in _NONCHARACTERS:
            kind = REJECTED_CATEGORIES.get(cat, "not a character")
            name = unicodedata.name(c, "")
            return (f"contains U+{ord(c):04X} ({kind}{', ' + name if name else ''}); remove it: text "
                    f"fields must be visible text on one line (no character of the Unicode "
                    f"categories {', '.join(REJECTED_CATEGORIES)})")
    return None


# --- Python ---------------------------------------------------------------------------------

def py_text(text) -> str:
    """``text`` for the inside of a Python string literal delimited by ``"`` or ``\"\"\"``.

    Backslashes and double quotes are escaped (so no ``\"\"\"`` can end a docstring and no
    escape sequence is formed) and every character that is not printable is written as an
    escape; ``"\\"" + py_text(s) + "\\""`` evaluates to ``s``.
    """
    out = []
    for c in str(text):
        if c == "\\":
            out.append("\\\\")
        elif c == '"':
            out.append('\\"')
        elif c.isprintable() or c == " ":
            out.append(c)
        elif ord(c) <= 0xFFFF:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(f"\\U{ord(c):08x}")
    return "".join(out)


# --- Markdown -------------------------------------------------------------------------------

#: Characters with a meaning inside a Markdown line (CommonMark and GitHub's: emphasis,
#: code, links and images, raw HTML, entities, table cells, strikethrough, math, the
#: closing ``#`` of a heading).
_MD_INLINE = frozenset("\\`*_[]<>&|~$#")
#: ... and at the start of a line (lists, quotes, thematic breaks, setext underlines).
_MD_LINE_START = frozenset("-+=>!")
#: ASCII punctuation: what a CommonMark backslash escape may escape.
_MD_ESCAPE = re.compile(r"\\([!-/:-@\[-`{-~])")


def md_text(text) -> str:
    """``text`` as literal inline Markdown (on one line; nothing in it is markup).

    Every character of :data:`_MD_INLINE`, and one of :data:`_MD_LINE_START` at the start,
    gets a backslash; line breaks become spaces (text fields have none).
    """
    s = " ".join(str(text).splitlines())
    out = ["\\" + c if c in _MD_INLINE or (i == 0 and c in _MD_LINE_START) else c
           for i, c in enumerate(s)]
    return "".join(out)


def md_unescape_split(text: str) -> list[tuple[bool, str]]:
    """``text`` (Markdown) as ``[(escaped, piece), ...]``: a backslash escape gives
    ``(True, the character)``, everything between escapes ``(False, the text)``."""
    out, pos = [], 0
    for m in _MD_ESCAPE.finditer(text):
        if m.start() > pos:
            out.append((False, text[pos:m.start()]))
        out.append((True, m.group(1)))
        pos = m.end()
    if pos < len(text):
        out.append((False, text[pos:]))
    return out


# --- HTML, XML ------------------------------------------------------------------------------

def html_text(text) -> str:
    """``text`` as HTML character data or a quoted attribute value (``& < > " '`` escaped)."""
    return html.escape(str(text), quote=True)


#: Characters XML 1.0 does not allow (its Char production), control characters but tab,
#: line feed and carriage return included.
_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_text(text, comment: bool = False) -> str:
    """``text`` for an ElementTree element's text or attribute (ElementTree escapes ``& < >``
    and quotes): characters XML 1.0 does not allow become U+FFFD. ``comment=True``: the text
    of an XML comment, which nothing escapes: ``--`` becomes ``- -`` and a trailing ``-``
    gets a space (``<!-- ... -->`` cannot be ended early or made malformed)."""
    s = _XML_INVALID.sub("\ufffd", str(text))
    if comment:
        while "--" in s:
            s = s.replace("--", "- -")
        if s.endswith("-"):
            s += " "
    return s


# --- JSON, MATLAB, figures ------------------------------------------------------------------

def json_text(obj, indent: int | None = 2) -> str:
    """The JSON document of ``obj`` (plain data through :func:`rq4verify._io.to_jsonable`;
    strings escaped by ``json``, ASCII only; non-finite floats as null), ending in a newline."""
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False) + "\n"


def mat_text(text) -> str:
    """``text`` for a MATLAB char array: characters beyond U+FFFF (two UTF-16 units, which a
    MATLAB char cannot hold) and NUL become U+FFFD."""
    return "".join("\ufffd" if ord(c) > 0xFFFF or c == "\x00" else c for c in str(text))


def figure_text(text) -> str:
    """``text`` for a Matplotlib title or label: ``$`` escaped (no mathtext is parsed, so a
    title with ``$`` neither changes the figure nor fails to draw)."""
    return str(text).replace("$", r"\$")


def to_jsonable(obj):
    """Plain JSON data: complex as [re, im], numpy scalars/arrays as Python, non-finite floats
    as None, objects with ``to_dict()`` through it (for ``json.dumps(..., allow_nan=False)``).

    numpy is imported here, not at the top: the command line's parser imports this module
    (output folders) and must not load the numerical stack."""
    import numpy as np
    return _jsonable(obj, np)


def _jsonable(obj, np):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v, np) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v, np) for v in obj]
    if isinstance(obj, (complex, np.complexfloating)):
        return [_jsonable(float(obj.real), np), _jsonable(float(obj.imag), np)]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), np)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if hasattr(obj, "to_dict"):
        return _jsonable(obj.to_dict(), np)
    return obj
