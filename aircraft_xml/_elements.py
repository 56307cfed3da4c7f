"""XML elements of the generated JSBSim files: deterministic number text, escaped text.

The one place :mod:`rq4verify.aircraft_xml.writer`, ``fcs`` and ``flight`` build elements from
(no module of the room imports another's private helpers both ways).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from rq4verify._text import xml_text

__all__: list[str] = []


def _num(x: float) -> str:
    """Shortest round-trip text of a float (deterministic across runs)."""
    x = float(x)
    if x == 0.0:
        return "0.0"
    return repr(x)


def _sub(parent: ET.Element, tag: str, text=None, **attrib) -> ET.Element:
    """A child element; text and attribute values through :func:`rq4verify._text.xml_text` (the
    data file's title reaches descriptions): ElementTree escapes them, ``xml_text`` keeps out the
    characters XML does not allow."""
    el = ET.SubElement(parent, tag, {k: xml_text(str(v)) for k, v in attrib.items()})
    if text is not None:
        el.text = xml_text(text) if isinstance(text, str) else _num(text)
    return el
