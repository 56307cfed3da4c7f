"""The HTML pages in a real headless browser (Chromium from the OS packages; skipped without it).

At 1400 x 900 the verdict banner and the summary's tables of ``report.html`` and ``sweep.html``
are in the first screen, and every in-page link (the table of contents, the summary's links)
resolves to an element of the page. No browser driver: the page is copied with a small script
that measures the layout after load and appends it as JSON, and ``chromium --headless
--dump-dom`` prints the resulting DOM.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess

import pytest

from rq4verify.linear.flight_condition import FlightCondition

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
BROWSER = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(BROWSER is None, reason="no Chromium (apt-get install chromium)")]

#: The first screen of the issue's target display [px].
WIDTH_PX, HEIGHT_PX = 1400, 900

PROBE = """<script>
window.addEventListener('load', function () {
  function box(e) { if (!e) return null; var b = e.getBoundingClientRect();
    return {top: b.top + scrollY, bottom: b.bottom + scrollY}; }
  var summary = document.getElementById('summary'), tables = [], figs = null, e = summary;
  while (e && (e = e.nextElementSibling) && e.tagName !== 'H2' && e.tagName !== 'NAV') {
    if (e.tagName === 'TABLE') tables.push(box(e));
    if (e.classList.contains('keyfigs') && !figs) figs = box(e);
  }
  var links = Array.from(document.querySelectorAll("a[href^='#']")).map(function (a) {
    var id = a.getAttribute('href').slice(1); return [id, !!document.getElementById(id)]; });
  var out = {viewport: [innerWidth, innerHeight], verdict: box(document.getElementById('verdict')),
             summary: box(summary), summary_tables: tables, key_figures: figs, links: links,
             toc: document.querySelectorAll('nav.toc a').length,
             images: Array.from(document.images).map(function (i) {
               return [i.alt, i.naturalWidth, i.naturalHeight]; })};
  var pre = document.createElement('pre'); pre.id = 'layout-probe';
  pre.textContent = JSON.stringify(out); document.body.appendChild(pre);
});
</script>"""


def _layout(page, tmp_path) -> dict:
    probe = tmp_path / f"probe_{page.name}"
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"), encoding="utf-8")
    r = subprocess.run([BROWSER, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                        f"--window-size={WIDTH_PX},{HEIGHT_PX}", "--virtual-time-budget=5000",
                        "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    m = re.search(r"<pre id=\"layout-probe\">(.*?)</pre>", r.stdout, flags=re.S)
    assert m, "the probe did not run: " + r.stdout[-500:]
    return json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))


def _screenshot(page, path) -> None:
    subprocess.run([BROWSER, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    f"--window-size={WIDTH_PX},{HEIGHT_PX}", f"--screenshot={path}", page.as_uri()],
                   capture_output=True, timeout=120)


def _assert_first_screen(layout, n_tables):
    # the fold: the page's viewport in a 1400 x 900 window (less than 900 px when the headless
    # window keeps room for its frame)
    width, fold = layout["viewport"]
    assert width == WIDTH_PX and 700 <= fold <= HEIGHT_PX
    assert layout["verdict"] is not None and layout["verdict"]["bottom"] < fold
    assert len(layout["summary_tables"]) == n_tables
    for t in layout["summary_tables"]:     # every summary table wholly in the first screen
        assert t["bottom"] <= fold, layout
    broken = [i for i, ok in layout["links"] if not ok]
    assert not broken, f"links to no element: {broken}"
    # every embedded figure (SVG) decoded by the browser: a broken image has no natural size,
    # an SVG's is its size in points (the report's figures are at least 7 x 4 in, 670 x 380 px)
    assert layout["images"], "no figure on the page"
    bad = [(alt, w, h) for alt, w, h in layout["images"] if not (w >= 300 and h >= 150)]
    assert not bad, f"figures the browser did not decode: {bad}"


def test_run_report_leads_with_verdict_and_summary(rq4a, tmp_path):
    from rq4verify.compare.report.run_report import write_report
    from rq4verify.compare.runs.pipeline import run_validation

    res = run_validation(rq4a, FlightCondition.named(rq4a, "mission"), tmp_path / "work",
                         stages=("audit", "linear", "xml", "trim", "linearization"))
    write_report(res, tmp_path / "out")
    page = tmp_path / "out" / "report.html"
    layout = _layout(page, tmp_path)
    _assert_first_screen(layout, n_tables=2)       # the mode table and the worst check of each stage
    assert layout["key_figures"] is not None and layout["key_figures"]["top"] < layout["viewport"][1]
    assert layout["toc"] >= 8
    text = page.read_text(encoding="utf-8")
    for anchor in ("summary", "checks", "audit-of-the-data-file", "trim", "figures"):
        assert f"id='{anchor}'" in text and f"href='#{anchor}'" in text
    _screenshot(page, tmp_path / "report.png")
    assert (tmp_path / "report.png").stat().st_size > 20_000


def test_sweep_page_leads_with_verdict_and_status_map(tmp_path):
    from rq4verify.compare.report.sweep_report import write_sweep
    from rq4verify.compare.flying.executor import ExecutorSpec
    from rq4verify.compare.runs.source import AircraftSource
    from rq4verify.compare.runs.sweep import run_sweep

    source = AircraftSource.load(None, None)
    result = run_sweep(source, [3000.0, 9000.0, 15000.0], [200.0, 300.0, 400.0], tmp_path / "sweep",
                       executor=ExecutorSpec(jobs=1))
    write_sweep(result, tmp_path / "sweep")
    page = tmp_path / "sweep" / "sweep.html"
    layout = _assert_sweep(page, tmp_path)
    assert layout["toc"] == 5     # the four figures and the table


def _assert_sweep(page, tmp_path):
    layout = _layout(page, tmp_path)
    _assert_first_screen(layout, n_tables=1)       # the status map of the grid
    text = page.read_text(encoding="utf-8")
    assert "class='sortable'" in text and "<div class='scroll'>" in text
    return layout


# --- the main job's interactive and static pages (issue 25) -----------------------------------------

#: The axis labels (tick labels, axis titles) of the key figures at 1400 px [px]: the issue's floor.
MIN_LABEL_PX = 11.0

INTERACTIVE_PROBE = """<script>
window.addEventListener('load', function () {
  function done(out) { var pre = document.createElement('pre'); pre.id = 'layout-probe';
    pre.textContent = JSON.stringify(out); document.body.appendChild(pre); }
  var out = {viewport: [innerWidth, innerHeight], scripts: document.scripts.length};
  out.rows = Array.from(document.querySelectorAll("tr[id^='check-']")).map(function (r) {
    var hrefs = Array.from(r.querySelectorAll('a')).map(function (a) { return a.getAttribute('href'); });
    var figs = hrefs.filter(function (h) { return h.indexOf('#fig-') === 0; });
    return {id: r.id, figure: figs.length === 1 && !!document.getElementById(figs[0].slice(1)),
            files: hrefs.filter(function (h) { return h[0] !== '#'; })}; });
  out.images = Array.from(document.querySelectorAll('.keyfigs img')).map(function (i) {
    return [i.alt, i.getBoundingClientRect().width]; });
  function find() {      // the page's search, from the top
    var found = window.find(FIND_TEXT, true);
    var sel = window.getSelection();
    var at = found && sel.anchorNode ? (sel.anchorNode.parentElement || sel.anchorNode) : null;
    out.find = {found: found, figure: at && at.closest('figure') ? at.closest('figure').id : null,
                in_svg: !!(at && at.closest('svg'))};
  }
  if (!window.rq4Draw) { find(); done(out); return; }
  var keys = Array.from(document.querySelectorAll('.keyfigs div.plot'));
  Promise.all(keys.map(window.rq4Draw)).then(function () {
    find();
    out.labels = keys.map(function (d) {
      return {figure: d.closest('figure').id, texts: Array.from(d.querySelectorAll(
        '.xtitle, .ytitle, .xtick text, .ytick text, .y2tick text, .y3tick text, [class*="ytitle"]'))
        .map(function (t) { return [t.textContent, parseFloat(getComputedStyle(t).fontSize)]; })}; });
    var d = document.querySelector('#fig-time-elevator-step div.plot'), ev = null;
    var before = d.layout.xaxis.range.slice();
    d.on('plotly_relayout', function (e) { ev = e; });
    Plotly.relayout(d, {'xaxis.range': [0.5, 1.5]}).then(function () {
      out.zoom = {before: before, after: d.layout.xaxis.range, event: ev,
                  ticks: Array.from(d.querySelectorAll('.xtick text')).map(function (t) { return t.textContent; })};
      done(out);
    });
  });
});
</script>"""


def _probe(page, tmp_path, find_text: str) -> dict:
    probe = tmp_path / f"probe_{page.parent.name}_{page.name}"
    text = page.read_text(encoding="utf-8").replace(
        "</body>", INTERACTIVE_PROBE.replace("FIND_TEXT", json.dumps(find_text)) + "</body>")
    probe = page.parent / f"probe_{page.name}"      # beside the page: its relative links resolve
    probe.write_text(text, encoding="utf-8")
    r = subprocess.run([BROWSER, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                        f"--window-size={WIDTH_PX},{HEIGHT_PX}", "--virtual-time-budget=30000",
                        "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=300)
    probe.unlink()
    assert r.returncode == 0, r.stderr[-2000:]
    m = re.search(r"<pre id=\"layout-probe\">(.*?)</pre>", r.stdout, flags=re.S)
    assert m, "the probe did not run: " + r.stdout[-500:]
    return json.loads(html.unescape(m.group(1)))


def _svg_tick_px(svg: bytes, shown_width_px: float) -> float:
    """The smallest tick-label and axis-title font of a matplotlib SVG as shown [px]."""
    import xml.etree.ElementTree as ET
    root = ET.fromstring(svg)
    scale = shown_width_px / float(root.get("viewBox").split()[2])
    sizes = []
    for g in root.iter("{http://www.w3.org/2000/svg}g"):
        if re.match(r"^(xtick|ytick)_\d+$", g.get("id") or ""):
            for t in g.iter("{http://www.w3.org/2000/svg}text"):
                sizes.append(float(re.search(r"font-size: ([\d.]+)px", t.get("style")).group(1)))
    return min(sizes) * scale


@pytest.fixture(scope="module")
def main_pages(rq4a, tmp_path_factory):
    """The main job at the mission condition, written as the default (interactive) and the --static page."""
    from rq4verify.compare.report.run_report import write_report
    from rq4verify.compare.runs.pipeline import run_validation

    root = tmp_path_factory.mktemp("pages")
    res = run_validation(rq4a, FlightCondition.named(rq4a, "mission"), root / "work")
    return res, write_report(res, root / "interactive"), write_report(res, root / "static", static=True)


def test_every_interactive_figure_is_a_valid_plotly_figure(main_pages):
    """Plotly's own schema (the Python package validates every property) accepts each spec;
    Plotly.js would ignore a misspelt one silently."""
    go = pytest.importorskip("plotly.graph_objects")
    from rq4verify.compare.report.run_report import interactive_figures
    specs = interactive_figures(main_pages[0])
    assert len(specs) == 6 + 8 + 8 + 1
    for name, spec in specs.items():
        go.Figure(spec)


def _nrmse_text(res) -> str:
    c = res.time_comparisons[0].channels[0]
    return f"NRMSE {100 * c.nrmse:.2f} %"        # as the figure prints it


def test_interactive_page(main_pages, tmp_path):
    res, written, _ = main_pages
    page = written["html"]
    text = _nrmse_text(res)
    out = _probe(page, tmp_path, text)
    # every check row links to a figure of the page and to a data file that exists
    assert len(out["rows"]) == len(res.checks)
    assert all(r["figure"] for r in out["rows"]), [r["id"] for r in out["rows"] if not r["figure"]]
    for r in out["rows"]:
        assert r["files"] and all((page.parent / f).is_file() for f in r["files"]), r
    # a text of a figure is found in the page, in the drawn figure itself (SVG text of Plotly)
    assert out["find"] == {"found": True, "figure": "fig-time-elevator-step", "in_svg": True}
    # the key figures' labels: Plotly's text at its own size, the SVG ones scaled to their width
    sizes = [px for f in out["labels"] for _, px in f["texts"]]
    assert len(out["labels"]) == 2 and len(sizes) > 20
    assert min(sizes) >= MIN_LABEL_PX, out["labels"]
    for alt, width in out["images"]:
        assert _svg_tick_px(written[f"figure:{alt}"].read_bytes(), width) >= MIN_LABEL_PX, (alt, width)
    # the time figure opens on the transient and responds to a zoom (relayout)
    z = out["zoom"]
    assert z["before"][1] < 10.0 < res.time_comparisons[0].nonlinear["t_s"].iloc[-1]
    assert z["after"] == [0.5, 1.5] and z["event"] == {"xaxis.range": [0.5, 1.5]}
    ticks = [float(t.replace("\u2212", "-")) for t in z["ticks"] if t]
    assert ticks and 0.5 <= min(ticks) and max(ticks) <= 1.5, z["ticks"]
    # one copy of the library beside the page; the page loads it from there
    assert (page.parent / "plotly.min.js").stat().st_size > 1_000_000
    print(f"\ninteractive page: report.html {page.stat().st_size / 1e6:.2f} MB + plotly.min.js "
          f"{(page.parent / 'plotly.min.js').stat().st_size / 1e6:.2f} MB; key-figure labels >= {min(sizes):.1f} px")


def test_static_page(main_pages, tmp_path):
    res, _, written = main_pages
    page = written["html"]
    assert "<script" not in page.read_text(encoding="utf-8")
    assert not (page.parent / "plotly.min.js").exists()
    out = _probe(page, tmp_path, _nrmse_text(res))
    assert out["scripts"] == 1          # the probe's own
    assert all(r["figure"] for r in out["rows"]) and len(out["rows"]) == len(res.checks)
    for r in out["rows"]:
        assert r["files"] and all((page.parent / f).is_file() for f in r["files"]), r
    assert out["find"]["found"]         # in the figure's caption (an <img>'s text is not searchable)
    px = {alt: _svg_tick_px(written[f"figure:{alt}"].read_bytes(), w) for alt, w in out["images"]}
    assert set(px) == {"modes", "time_elevator_step", "bode_theta_elevator"}
    assert min(px.values()) >= MIN_LABEL_PX, px
    print(f"\nstatic page: report.html {page.stat().st_size / 1e6:.2f} MB; key-figure tick labels {px}")
