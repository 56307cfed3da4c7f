"""Pieces shared by the HTML pages (main-job report, sweep, batch).

Every page leads with its verdict (a banner) and a one-screen summary, then a table of contents
whose entries are the page's ``<h2>`` anchors; long tables collapse into ``<details>``; wide
tables sit in a scrollable container and sort by a click on a column head (a few lines of
JavaScript, no library). Static figures are embedded as base64 ``data:`` URLs in ``<img>``
elements (SVG, :data:`rq4verify.compare.report.style.FIGURE_FORMAT`); the main job's interactive
figures (:mod:`.interactive`) are Plotly specs in ``<script type="application/json">``, drawn by
:data:`PLOT_JS` with the ``plotly.min.js`` beside the page (offline: the only file a page loads).
Figures sit in captioned grids (the key figures, the gallery); ``static=True`` pages carry no
script at all.
"""

from __future__ import annotations

import base64
import math
import re

from rq4verify._text import html_text, md_unescape_split

__all__ = ["CSS", "SORT_JS", "LONG_TABLE_ROWS", "figures_html", "markdown_page", "slug", "toc_html",
           "banner_html", "verdict_css", "status_markdown", "table_html", "figure_html", "figure_mime", "short_text",
           "frame_table_html"]

#: The style sheet of every page. The text of the interactive figures is made selectable (Plotly
#: sets ``user-select: none`` on its SVG, which hides it from the page's search, ``window.find``).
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
.keyfigs{display:grid;grid-template-columns:repeat(auto-fit,minmax(520px,1fr));gap:12px;margin:.8em 0}
.keyfigs figure.wide{grid-column:1/-1}
.gallery{display:grid;grid-template-columns:repeat(auto-fill,minmax(560px,1fr));gap:14px;margin:.8em 0}
figure{margin:.5em 0}figcaption{font-size:88%;color:#444;margin-top:4px}
figure.fig{margin:0;border:1px solid #e3e3e3;border-radius:4px;padding:6px;background:#fff;min-width:0}
figure.fig img{width:100%;height:auto;display:block}
figure.fig .plot{width:100%}figure.fig .needs-js{color:#8a5a00;font-size:90%;padding:1em}
figure.big{position:fixed;top:2vh;left:2vw;right:2vw;bottom:2vh;z-index:10;overflow:auto;
box-shadow:0 0 0 100vmax rgba(0,0,0,.5)}
button.enlarge{font-size:85%;cursor:pointer;margin-right:.4em}
.js-plotly-plot .plotly svg text{-webkit-user-select:text;user-select:text}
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


#: A link to a file of the page's folder: a relative path (no scheme, no leading '/', no '..').
_FILE_LINK = r"(?!\.\.)[A-Za-z0-9_][A-Za-z0-9_./-]*(?:#[A-Za-z0-9_-]+)?"


def _inline(text: str) -> str:
    """Escaped text with **bold**, `code` and [text](#anchor) links.

    A Markdown backslash escape (data-file text, :func:`rq4verify._text.md_text`) becomes its
    character as a reference (``\\*`` -> ``&#42;``), which no pattern below matches: text from a
    data file makes no markup."""
    out = "".join(f"&#{ord(piece)};" if escaped else html_text(piece)
                  for escaped, piece in md_unescape_split(text))
    out = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", out)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\[([^\]]+)\]\((#[A-Za-z0-9_-]+|%s)\)" % _FILE_LINK, r"<a href='\2'>\1</a>", out)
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
    items = "".join(f"<li><a href='#{a}'>{html_text(t)}</a></li>" for a, t in entries)
    return f"<nav class='toc' id='contents'><b>Contents</b><ul>{items}</ul></nav>"


def table_html(header, rows, cell_classes=None, sortable=False, raw_cells=False, row_ids=None) -> str:
    """A table; ``rows`` of strings (escaped unless ``raw_cells``); ``cell_classes(row_i, col_i)``;
    ``row_ids``: one id per row (None: no id)."""
    cls = " class='sortable'" if sortable else ""
    out = [f"<table{cls}><thead><tr>" + "".join(f"<th>{html_text(h)}</th>" for h in header)
           + "</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        tds = []
        for j, c in enumerate(row):
            k = cell_classes(i, j) if cell_classes else ""
            k = f" class='{k}'" if k else ""
            tds.append(f"<td{k}>{c if raw_cells else html_text(str(c))}</td>")
        rid = row_ids[i] if row_ids else None
        out.append((f"<tr id='{html_text(rid)}'>" if rid else "<tr>") + "".join(tds) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def frame_table_html(df, long_text=("reason",), links=(), status="status") -> str:
    """A summary DataFrame as a scrollable table sorted by a click on a column head: numbers to 4
    significant figures ('-' when not finite), the columns of ``long_text`` shortened (whole on
    hover), those of ``links`` as a link named after the column, the ``status`` column's cells
    classed by their value (the page's CSS colours them)."""
    rows, classes = [], []
    for rec in df.to_dict("records"):
        cells, cls = [], []
        for k, v in rec.items():
            if isinstance(v, float):
                v = "-" if not math.isfinite(v) else f"{v:.4g}"
            v = str(v)
            if k in links and v:
                cells.append(f"<a href='{html_text(v)}'>{html_text(k)}</a>")
            elif k in long_text and v:
                cells.append(f"<span title='{html_text(v)}'>{html_text(short_text(v))}</span>")
            else:
                cells.append(html_text(v))
            cls.append(rec[status] if k == status else "reason" if k in long_text and v else "")
        rows.append(cells)
        classes.append(cls)
    return "<div class='scroll'>" + table_html(list(df.columns), rows, sortable=True, raw_cells=True,
                                               cell_classes=lambda i, j: classes[i][j]) + "</div>"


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
    return (f"<figure id='fig-{slug(name)}'><img alt='{html_text(name)}' src='{src}'>"
            f"<figcaption>{html_text(name)}</figcaption></figure>")


def figures_html(figures: dict) -> list[str]:
    """``<h2>Figures</h2>`` and one figure per ``{name: figure bytes}``, embedded as base64
    (self-contained pages); no lines when there is no figure."""
    if not figures:
        return []
    return ["<h2 id='figures'>Figures</h2>"] + [figure_html(n, data) for n, data in figures.items()]


_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)]*)\)$")
_DETAILS = re.compile(r"^<!-- details: (.*) -->$")
_FOLD = re.compile(r"^<!-- fold: (.*) -->$")
#: A figure line inside a key-figures or gallery block: ``![name](file)`` or ``[name ...](link)``.
_FIGURE_LINE = re.compile(r"^!?\[([A-Za-z0-9_]+)[^\]]*\]\([^)]*\)")
_BLOCKS = {"key-figures": "keyfigs", "gallery": "gallery"}     # marker -> CSS class of the grid


def _md_cells(line: str) -> list[str]:
    """The cells of a Markdown table row: split at every ``|`` that is not backslash-escaped."""
    cells, cell, i = [], [], 0
    text = line.strip()
    text = text[1:] if text.startswith("|") else text
    while i < len(text):
        c = text[i]
        if c == "\\" and i + 1 < len(text):
            cell.append(text[i:i + 2])
            i += 2
            continue
        if c == "|":
            cells.append("".join(cell).strip())
            cell = []
        else:
            cell.append(c)
        i += 1
    if "".join(cell).strip():
        cells.append("".join(cell).strip())
    return cells


def _md_table(lines: list[str], details: str | None, fold: bool = True) -> str:
    """A Markdown table as HTML; the rows of a checks table (first column 'check', a 'verdict'
    column) get the ids of their checks (``check-<name>``); longer than
    :data:`LONG_TABLE_ROWS` (and ``fold``): collapsed under ``details``."""
    rows = [_md_cells(ln) for ln in lines]
    rows = [r for r in rows if not set("".join(r)) <= set("-")]
    header, body = rows[0], rows[1:]
    ids = (["check-" + slug(r[0]) for r in body] if header[0] == "check" and "verdict" in header else None)

    def cls(i, j):
        c = body[i][j]
        return "pass" if c == "PASS" else ("fail" if c == "**FAIL**" else "")
    text = table_html(header, [[_inline(c.replace("**FAIL**", "FAIL")) for c in r] for r in body],
                      cell_classes=cls, raw_cells=True, row_ids=ids)
    if fold and len(body) > LONG_TABLE_ROWS:   # collapsed, under the summary line the Markdown gave it
        return f"<details><summary>{html_text(details or f'{len(body)} rows')}</summary>{text}</details>"
    return text


#: Draws the interactive figures of a page once ``plotly.min.js`` has loaded: each
#: ``<div class='plot' data-spec=ID>`` from the JSON of ``<script type='application/json' id=ID>``,
#: when it comes within a screen of the view (drawing all 23 of the main job's at load took
#: 13 s in a loaded headless Chromium, against 2 s for the static page); ``window.rq4Draw(div)``
#: draws one now (a promise), ``window.rq4DrawAll()`` all of them; the library is loaded with
#: ``defer``, so this runs at DOMContentLoaded, once it has run. The "enlarge" buttons
#: toggle a figure full-window (Escape closes). Without the library the notes stay.
PLOT_JS = """<script>
document.addEventListener('DOMContentLoaded', function () {
  if (!window.Plotly) return;
  var plots = Array.from(document.querySelectorAll('div.plot[data-spec]'));
  function draw(d) {
    if (!d._rq4) {
      var s = JSON.parse(document.getElementById(d.dataset.spec).textContent);
      d.innerHTML = ''; d._rq4 = Plotly.newPlot(d, s.data, s.layout, s.config);
    }
    return d._rq4;
  }
  window.rq4Draw = draw;
  window.rq4DrawAll = function () { return Promise.all(plots.map(draw)); };
  var near = 'IntersectionObserver' in window ? new IntersectionObserver(function (es) {
    es.forEach(function (e) { if (e.isIntersecting) { near.unobserve(e.target); draw(e.target); } });
  }, {rootMargin: '100% 0px'}) : null;
  plots.forEach(function (d) { if (near) near.observe(d); else draw(d); });
  document.querySelectorAll('button.enlarge').forEach(function (b) {
    b.addEventListener('click', function () {
      var f = b.closest('figure'), big = f.classList.toggle('big');
      b.textContent = big ? 'close \u2715' : 'enlarge \u2922';
      var p = f.querySelector('div.plot');
      if (p) draw(p).then(function () { Plotly.Plots.resize(p); });
    });
  });
  document.addEventListener('keydown', function (e) {
    if (e.key !== 'Escape') return;
    document.querySelectorAll('figure.big button.enlarge').forEach(function (b) { b.click(); });
  });
});
</script>"""


def plot_figure_html(name: str, spec_json: str, height_px: int, caption_html: str, wide: bool = False) -> str:
    """An interactive figure: a placeholder ``<div>`` PLOT_JS draws from the spec's JSON beside it."""
    a = slug(name)
    return (f"<figure class='fig{' wide' if wide else ''}' id='fig-{a}'>"
            f"<div class='plot' data-spec='spec-{a}' style='height:{int(height_px)}px'>"
            f"<p class='needs-js'>Interactive figure {html_text(name)}: it needs JavaScript and the "
            f"plotly.min.js beside this page (or open the --static page).</p></div>"
            f"<script type='application/json' id='spec-{a}'>{spec_json}</script>"
            f"<figcaption><button type='button' class='enlarge'>enlarge \u2922</button>"
            f"<b>{html_text(name)}</b> — {caption_html}</figcaption></figure>")


def image_figure_html(name: str, data: bytes, href: str | None, caption_html: str, wide: bool = False) -> str:
    """A figure embedded as base64 (:func:`figure_html`) with a caption; a click on it opens
    ``href`` (the figure's own file, at full size) when given."""
    src = f"data:{figure_mime(data)};base64," + base64.b64encode(data).decode("ascii")
    img = f"<img alt='{html_text(name)}' src='{src}'>"
    if href:
        img = f"<a href='{html_text(href)}' title='open the figure full size'>{img}</a>"
    return (f"<figure class='fig{' wide' if wide else ''}' id='fig-{slug(name)}'>{img}"
            f"<figcaption><b>{html_text(name)}</b> — {caption_html}</figcaption></figure>")


def markdown_page(md: str, title: str, figures: dict, verdict: str, *, plots: dict | None = None,
                  captions: dict | None = None, links: dict | None = None, script_src: str | None = None,
                  wide: tuple = (), static: bool = False) -> str:
    """An HTML page from the report's Markdown (the subset :mod:`run_report` writes).

    The first paragraph after the title becomes the verdict banner; the table of contents
    (every ``## `` heading) follows the first section (the summary); tables longer than
    :data:`LONG_TABLE_ROWS` collapse, under the text of a ``<!-- details: text -->`` line before
    them if there is one; the lines between ``<!-- fold: text -->`` and ``<!-- /fold -->`` fold
    together (a table with its footnotes) when its table is that long;
    ``![name](path)`` embeds ``figures[name]`` (figure bytes). The figure lines between
    ``<!-- key-figures -->`` (or ``<!-- gallery -->``) and the matching ``<!-- /... -->`` form a
    grid of captioned figures (``captions[name]``, Markdown), each ``figures[name]`` (an image,
    a click opens ``links[name]``) or ``plots[name]`` (``(spec JSON, height px)``, drawn by
    Plotly.js from ``script_src``); names in ``wide`` span the grid's width.
    ``static``: no ``<script>`` at all (no sortable tables, no interactive figures).
    """
    plots, captions, links = plots or {}, captions or {}, links or {}
    lines = md.splitlines()
    body: list[str] = []
    toc: list[tuple[str, str]] = []
    sections: list[int] = []      # index in body where each h2 starts
    i, banner_done, details, in_list, block, fold = 0, False, None, False, None, None

    def figure_block(name: str) -> str:
        cap = _inline(captions.get(name, ""))
        if name in plots:
            spec, height = plots[name]
            return plot_figure_html(name, spec, height, cap, name in wide)
        if figures.get(name) is not None:
            return image_figure_html(name, figures[name], links.get(name), cap, name in wide)
        return ""

    while i < len(lines):
        line = lines[i]
        if in_list and not line.startswith("- "):
            body.append("</ul>")
            in_list = False
        if block is not None:
            if line == f"<!-- /{block} -->":       # the end of the block
                body.append("</div>")
                block = None
            elif _FIGURE_LINE.match(line):
                body.append(figure_block(_FIGURE_LINE.match(line).group(1)))
            i += 1
            continue
        if line.startswith("|"):
            j = i
            while j < len(lines) and lines[j].startswith("|"):
                j += 1
            body.append(_md_table(lines[i:j], details, fold=fold is None))
            details, i = None, j
            continue
        m, f = _DETAILS.match(line), _FOLD.match(line)
        if m:
            details = m.group(1)
        elif f:
            fold = len(body)
            body.append(f"<details><summary>{html_text(f.group(1))}</summary>")
        elif line == "<!-- /fold -->" and fold is not None:
            body.append("</details>")
            fold = None
        elif line.startswith("<!-- ") and line[5:-4] in _BLOCKS and line.endswith(" -->"):
            block = line[5:-4]
            body.append(f"<div class='{_BLOCKS[block]}'>")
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
    if block is not None:
        body.append("</div>")
    if fold is not None:
        body.append("</details>")
    if len(sections) > 1:
        body.insert(sections[1], toc_html(toc))
    scripts = ""
    if not static:
        scripts = SORT_JS
        if plots:
            # deferred: the text and tables show while the library (4.8 MB) loads
            scripts += f"\n<script defer src='{html_text(script_src or 'plotly.min.js')}'></script>\n{PLOT_JS}"
    return ("<!doctype html><html><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width'><title>{html_text(title)}</title>"
            f"<style>{CSS}</style></head><body>\n" + "\n".join(body) + "\n" + scripts
            + "\n</body></html>\n")
