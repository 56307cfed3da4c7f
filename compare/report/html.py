"""Pieces shared by the HTML pages (main-job report, sweep, batch): the style sheet and embedded figures."""

from __future__ import annotations

import base64
import html

__all__ = ["CSS", "figures_html", "markdown_page"]

#: The style sheet of every page.
CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #ccc;padding:3px 8px}
th{background:#f0f0f0}.pass{color:#176617;font-weight:bold}.fail{color:#b00;font-weight:bold}
img{max-width:100%}code{background:#f6f6f6}"""


def figures_html(pngs: dict) -> list[str]:
    """``<h2>Figures</h2>`` and one ``<h3>``/``<img>`` per ``{name: PNG bytes}``, embedded as base64
    (self-contained pages); no lines when there is no figure."""
    if not pngs:
        return []
    out = ["<h2>Figures</h2>"]
    for name, png in pngs.items():
        b64 = base64.b64encode(png).decode("ascii")
        out.append(f"<h3>{html.escape(name)}</h3><img alt='{html.escape(name)}' "
                   f"src='data:image/png;base64,{b64}'>")
    return out


def markdown_page(markdown: str, title: str, figures_png: dict | None = None) -> str:
    """A self-contained HTML page from the project's report markdown (headings, paragraphs,
    bullet lines and pipe tables; ``PASS`` / ``**FAIL**`` cells coloured) and embedded figures."""
    out = ["<!doctype html><html><head><meta charset='utf-8'>",
           f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>"]
    table_open = False
    for line in markdown.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            if not table_open:
                out.append("<table>")
                table_open = True
                out.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
                continue
            tds = []
            for c in cells:
                cls = " class='pass'" if c == "PASS" else (" class='fail'" if c == "**FAIL**" else "")
                tds.append(f"<td{cls}>{html.escape(c.replace('**', ''))}</td>")
            out.append("<tr>" + "".join(tds) + "</tr>")
            continue
        if table_open:
            out.append("</table>")
            table_open = False
        if line.startswith("# "):
            out.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            out.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("### "):
            out.append(f"<h3>{html.escape(line[4:])}</h3>")
        elif line.startswith("- "):
            out.append(f"<li>{html.escape(line[2:])}</li>")
        elif line.strip():
            out.append(f"<p>{html.escape(line).replace('**', '')}</p>")
    if table_open:
        out.append("</table>")
    out += figures_html(figures_png or {})
    out.append("</body></html>")
    return "\n".join(out) + "\n"
