"""What the tests check of a written figure: an SVG document whose text is text.

Not a pytest module (the name does not start with ``test_``): imported by the tests that
write figures.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

SVG_NS = "{http://www.w3.org/2000/svg}"


def svg_texts(source) -> list[str]:
    """The texts of an SVG figure (a path or its bytes), after checking that it is one.

    The root element is ``<svg>`` with a size, the figure draws something (paths), and its
    text is kept as ``<text>`` elements (``svg.fonttype = "none"``), not as glyph outlines:
    no ``<defs>`` of glyph paths. Returns the non-empty texts, in document order.
    """
    data = Path(source).read_bytes() if isinstance(source, (str, Path)) else bytes(source)
    root = ET.fromstring(data)
    assert root.tag == f"{SVG_NS}svg", root.tag
    assert root.get("width", "").endswith("pt") and root.get("height", "").endswith("pt"), root.attrib
    assert len(root.findall(f".//{SVG_NS}path")) > 0, "an SVG that draws nothing"
    glyphs = [p for p in root.iter(f"{SVG_NS}path") if (p.get("id") or "").startswith("DejaVu")]
    assert not glyphs, "text drawn as glyph paths (svg.fonttype is not 'none')"
    texts = ["".join(t.itertext()).strip() for t in root.iter(f"{SVG_NS}text")]
    texts = [t for t in texts if t]
    assert texts, "an SVG figure without <text>"
    return texts
