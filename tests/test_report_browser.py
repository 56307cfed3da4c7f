"""The HTML pages in a real headless browser (Chromium from the OS packages; skipped without it).

At 1400 x 900 the verdict banner and the summary's tables of ``report.html`` and ``sweep.html``
are in the first screen, and every in-page link (the table of contents, the summary's links)
resolves to an element of the page. No browser driver: the page is copied with a small script
that measures the layout after load and appends it as JSON, and ``chromium --headless
--dump-dom`` prints the resulting DOM.
"""

from __future__ import annotations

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
