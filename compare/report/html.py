"""Pieces shared by the HTML pages (main-job report, sweep, batch).

Every page leads with its verdict (a banner) and a one-screen summary, then a table of contents
whose entries are the page's ``<h2>`` anchors; long tables collapse into ``<details>``; wide
tables sit in a scrollable container and sort by a click on a column head (a few lines of
JavaScript, no library). The pages are self-contained: figures are embedded as base64 ``data:``
URLs in ``<img>`` elements (SVG, :data:`rq4verify.compare.report.style.FIGURE_FORMAT`).
"""

from __future__ import annotations

import base64
import html
import re

__all__ = ["CSS", "SORT_JS", "LONG_TABLE_ROWS", "figures_html", "markdown_page", "slug", "toc_html",
           "banner_html", "verdict_css", "status_markdown", "table_html", "figure_html", "figure_mime", "short_text"]

#: The style sheet of every page.
CSS = """body{font-family:system-ui,sans-serif;max-width:1300px;margin:1em auto;padding:0 1em;color:#222;
line-height:1.35}
h1{font-size:1.5em;margin:.3em 0}h2{border-bottom:1px solid #ddd;padding-bottom:2px;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0;font-size:88%}td,th{border:1px solid #ccc;padding:2px 7px;
vertical-align:top}th{background:#f0f0f0;text-align:left}
.pass{color:#176617;font-weight:bold}.fail{color:#b00;font-weight:bold}.not_judged{color:#8a5a00;font-weight:bold}
.banner{padding:.5em .9em;border-radius:4px;margin:.4em 0 .8em;font-size:105%}
.banner.pass{background:#e5f4e5;border:1px solid #176617;color:#123}
.banner.fail{background:#fbe3e3;border:1px solid #b00;color:#300}
.banner.not_judged{background:#fdf1d8;border:1px solid #8a5a00;color:#320}
.banner.pass,.banner.fail,.banner.not_judged{font-weight:normal}.banner b:first-child{font-size:125%}
nav.toc{background:#fafafa;border:1px solid #e3e3e3;padding:.3em 1em;margin:1em 0;font-size:92%}
nav.toc ul{margin:.2em 0;padding-left:1.2em;columns:3}
details{margin:.4em 0}summary{cursor:pointer;color:#245;font-weight:600}
.keyfigs{display:flex;flex-wrap:wrap;gap:8px}.keyfigs figure{flex:1 1 30%;margin:0;min-width:300px}
figure{margin:.5em 0}figcaption{font-size:85%;color:#555}
img{max-width:100%}code{background:#f6f6f6}
.scroll{overflow:auto;max-height:70vh;border:1px solid #ddd}
.scroll table{margin:0}.scroll td{white-space:nowrap}.scroll th{position:sticky;top:0;cursor:pointer;white-space:nowrap}
td.reason{max-width:28em;overflow:hidden;text-overflow:ellipsis;white-space:nowrap}"""

#: Sort a table by a click on its column head (numbers as numbers, '-' last).
SORT_JS = """<script>
document.querySelectorAll('table.sortable').forEach(function(t){
  t.querySelectorAll('th').forEach(function(th,i){
    th.title='sort by this column';
    th.addEventListener('click',function(){
      var b=t.tBodies[0],rows=Array.from(b.rows),asc=th.dataset.asc!=='1';th.dataset.asc=asc?'1':'0';
      function v(r){var s=r.cells[i].textContent.trim(),x=parseFloat(s);return isNaN(x)?s:x;}
      rows.sort(function(a,c){var x=v(a),y=v(c);
        if(typeof x!==typeof y){return typeof x==='number'?-1:1;}
        return (x<y?-1:x>y?1:0)*(asc?1:-1);});
      rows.forEach(function(r){b.appendChild(r);});});});});
</script>"""

#: Characters of a reason shown in a wide table (the whole reason is the cell's tooltip).
SHORT_REASON_CHARS = 70


def short_text(text: str, n: int = SHORT_REASON_CHARS) -> str:
    """``text`` on one line, cut to ``n`` characters with an ellipsis."""
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[: n - 1] + "…"


#: Tables with more rows than this collapse into <details> (the summary says how many rows).
LONG_TABLE_ROWS = 12


def slug(text: str) -> str:
    """The anchor of a heading: lower case, runs of other characters as '-'."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def _inline(text: str) -> str:
    """Escaped text with **bold**, `code` and [text](#anchor) links."""
    out = html.escape(text, quote=False)
    out = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", out)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\[([^\]]+)\]\((#[A-Za-z0-9_-]+)\)", r"<a href='\2'>\1</a>", out)
    return out


def verdict_css(verdict) -> str:
    """The CSS class of a :class:`~rq4verify.compare.verdicts.checks.Verdict`: 'pass', 'fail' or 'not_judged'."""
    return "fail" if verdict.n_failed else "not_judged" if verdict.n_not_judged else "pass"


def status_markdown(check) -> str:
    """A check's verdict cell: PASS, **FAIL**, or **NOT JUDGED** with its reason."""
    if check.status == "not_judged":
        return f"**NOT JUDGED**: {check.not_judged}"
    return "PASS" if check.passed else "**FAIL**"


def banner_html(verdict: str, inner_html: str) -> str:
    """The verdict banner: ``verdict`` 'pass', 'fail' or 'not_judged' colours it."""
    return f"<div class='banner {verdict}' id='verdict'>{inner_html}</div>"


def toc_html(entries) -> str:
    """``<nav>`` of ``[(anchor, title), ...]``."""
    items = "".join(f"<li><a href='#{a}'>{html.escape(t)}</a></li>" for a, t in entries)
    return f"<nav class='toc' id='contents'><b>Contents</b><ul>{items}</ul></nav>"


def table_html(header, rows, cell_classes=None, sortable=False, raw_cells=False) -> str:
    """A table; ``rows`` of strings (escaped unless ``raw_cells``); ``cell_classes(row_i, col_i)``."""
    cls = " class='sortable'" if sortable else ""
    out = [f"<table{cls}><thead><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header)
           + "</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        tds = []
        for j, c in enumerate(row):
            k = cell_classes(i, j) if cell_classes else ""
            k = f" class='{k}'" if k else ""
            tds.append(f"<td{k}>{c if raw_cells else html.escape(str(c))}</td>")
        out.append("<tr>" + "".join(tds) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def figure_mime(data: bytes) -> str:
    """The MIME type of figure bytes, read from the bytes: SVG or PNG (ValueError otherwise)."""
    if data.startswith(b"\x89PNG\r\n\x1a\n"):
        return "image/png"
    head = data[:512].lstrip()
    if head.startswith((b"<?xml", b"<svg", b"<!DOCTYPE svg")) and b"<svg" in data[:4096]:
        return "image/svg+xml"
    raise ValueError("figure bytes are neither SVG nor PNG")


def figure_html(name: str, data: bytes | None, src: str | None = None) -> str:
    """One figure with its anchor ``fig-<name>``: embedded when ``data`` (the figure's bytes,
    :func:`rq4verify.compare.report.style.figure_bytes`) is given, else linked to ``src``.

    Embedded as ``<img src="data:image/svg+xml;base64,...">`` rather than inline ``<svg>``: each
    figure keeps its own document (matplotlib names the elements of every figure alike,
    ``axes_1``, ``line2d_1``, and inline they would repeat in one page), the page keeps one
    ``<img alt=...>`` per figure, and the browser opens or saves a figure as a file.
    """
    if data is not None:
        src = f"data:{figure_mime(data)};base64," + base64.b64encode(data).decode("ascii")
    return (f"<figure id='fig-{slug(name)}'><img alt='{html.escape(name)}' src='{src}'>"
            f"<figcaption>{html.escape(name)}</figcaption></figure>")


def figures_html(figures: dict) -> list[str]:
    """``<h2>Figures</h2>`` and one figure per ``{name: figure bytes}``, embedded as base64
    (self-contained pages); no lines when there is no figure."""
    if not figures:
        return []
    return ["<h2 id='figures'>Figures</h2>"] + [figure_html(n, data) for n, data in figures.items()]


_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)]*)\)$")
_DETAILS = re.compile(r"^<!-- details: (.*) -->$")


def _md_table(lines: list[str], details: str | None) -> str:
    rows = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines]
    rows = [r for r in rows if not set("".join(r)) <= set("-")]
    header, body = rows[0], rows[1:]

    def cls(i, j):
        c = body[i][j]
        return "pass" if c == "PASS" else ("fail" if c == "**FAIL**" else "")
    text = table_html(header, [[_inline(c.replace("**FAIL**", "FAIL")) for c in r] for r in body],
                      cell_classes=cls, raw_cells=True)
    if len(body) > LONG_TABLE_ROWS:   # collapsed, under the summary line the Markdown gave it
        return f"<details><summary>{html.escape(details or f'{len(body)} rows')}</summary>{text}</details>"
    return text


def markdown_page(md: str, title: str, figures: dict, verdict: str) -> str:
    """An HTML page from the report's Markdown (the subset :mod:`run_report` writes).

    The first paragraph after the title becomes the verdict banner; the table of contents
    (every ``## `` heading) follows the first section (the summary); tables longer than
    :data:`LONG_TABLE_ROWS` collapse, under the text of a ``<!-- details: text -->`` line before
    them if there is one;
    ``![name](path)`` embeds ``figures[name]`` (figure bytes); the images after
    ``<!-- key-figures -->`` sit side by side.
    """
    lines = md.splitlines()
    body: list[str] = []
    toc: list[tuple[str, str]] = []
    sections: list[int] = []      # index in body where each h2 starts
    i, banner_done, details, in_list, keyfigs = 0, False, None, False, False
    while i < len(lines):
        line = lines[i]
        if in_list and not line.startswith("- "):
            body.append("</ul>")
            in_list = False
        if keyfigs and not _IMAGE.match(line):
            body.append("</div>")
            keyfigs = False
        if line.startswith("|"):
            j = i
            while j < len(lines) and lines[j].startswith("|"):
                j += 1
            body.append(_md_table(lines[i:j], details))
            details, i = None, j
            continue
        m = _DETAILS.match(line)
        if m:
            details = m.group(1)
        elif line == "<!-- key-figures -->":
            body.append("<div class='keyfigs'>")
            keyfigs = True
        elif line.startswith("# "):
            body.append(f"<h1>{_inline(line[2:])}</h1>")
        elif line.startswith("## "):
            a = slug(line[3:])
            sections.append(len(body))
            toc.append((a, line[3:]))
            body.append(f"<h2 id='{a}'>{_inline(line[3:])}</h2>")
        elif line.startswith("### "):
            a = slug(line[4:])
            body.append(f"<h3 id='{a}'>{_inline(line[4:])}</h3>")
        elif line.startswith("- "):
            if not in_list:
                body.append("<ul>")
                in_list = True
            body.append(f"<li>{_inline(line[2:])}</li>")
        elif _IMAGE.match(line):
            name, src = _IMAGE.match(line).groups()
            body.append(figure_html(name, figures.get(name), src))
        elif line.strip():
            if not banner_done and body and body[-1].startswith("<h1>"):
                body.append(banner_html(verdict, _inline(line)))
                banner_done = True
            else:
                body.append(f"<p>{_inline(line)}</p>")
        i += 1
    if in_list:
        body.append("</ul>")
    if keyfigs:
        body.append("</div>")
    if len(sections) > 1:
        body.insert(sections[1], toc_html(toc))
    return ("<!doctype html><html><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width'><title>{html.escape(title)}</title>"
            f"<style>{CSS}</style></head><body>\n" + "\n".join(body) + "\n" + SORT_JS
            + "\n</body></html>\n")
