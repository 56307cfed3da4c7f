"""The batch's summary: ``batch.csv``, ``batch.json`` and ``batch.html`` (each case's report is its own folder)."""

from __future__ import annotations

from functools import partial
from pathlib import Path

from rq4verify._io import OutputSet
from rq4verify._text import html_text, json_text

from ..runs.batch import BatchResult, case_dir_name
from ..runs.jsbsim_run import JsbsimRunResult
from .html import CSS, SORT_JS, banner_html, frame_table_html, short_text, table_html, toc_html, verdict_css
from .interactive import PLOTLY_JS, plotly_js_bytes
from .jsbsim_report import write_jsbsim_report
from .run_report import write_report

__all__ = ["write_batch", "case_report_writer", "CASE_PLOTLY_SRC"]

#: Where a case's report page (``cases/<id>/report.html``) finds the batch's one ``plotly.min.js``.
CASE_PLOTLY_SRC = "../" * (case_dir_name("x").count("/") + 1) + PLOTLY_JS


def case_report_writer(static: bool = False):
    """The ``report`` of :func:`rq4verify.compare.runs.batch.run_batch`: each case's report
    folder, interactive pages sharing the batch folder's ``plotly.min.js`` (written by
    :func:`write_batch`), or ``static`` pages (picklable: it runs in the workers)."""
    return partial(_write_case_report, static=static, plotly_src=None if static else CASE_PLOTLY_SRC)


def _write_case_report(result, folder, static: bool = False, plotly_src=None):
    """One case's report folder: a data file's run (:func:`write_report`) or a JSBSim model's
    (:func:`~rq4verify.compare.report.jsbsim_report.write_jsbsim_report`, a text page: its figures are
    ``run --out``'s)."""
    if isinstance(result, JsbsimRunResult):
        return write_jsbsim_report(result, folder)
    return write_report(result, folder, static=static, plotly_src=plotly_src)


def _pages_need_plotly(out_dir: Path, result: BatchResult) -> bool:
    """Whether a case page of the folder loads the batch's ``plotly.min.js`` (read from the pages:
    a reused case keeps the page an earlier run wrote)."""
    for r in result.results:
        page = out_dir / case_dir_name(r.case.case_id) / "report.html"
        if page.is_file() and f"src='{CASE_PLOTLY_SRC}'" in page.read_text(encoding="utf-8"):
            return True
    return False


def write_batch(result: BatchResult, out_dir: str | Path) -> dict:
    """Write ``batch.csv``, ``batch.json``, ``batch.html`` and, when a case page needs it, the one
    ``plotly.min.js`` the case pages share; all or none.

    Parameters
    ----------
    result : BatchResult
        The finished batch (:func:`rq4verify.compare.runs.batch.run_batch`).
    out_dir : str or Path
        The batch folder (the cases' folders are already there).

    Returns
    -------
    dict
        ``{"csv" | "json" | "html" | "plotly": path}`` of what was written.
    """
    df = result.to_pandas()
    texts = {"csv": ("batch.csv", df.to_csv(index=False, lineterminator="\n")),
             "json": ("batch.json", json_text(result.to_dict()))}
    texts["html"] = ("batch.html", batch_html(result, df))
    with OutputSet(out_dir, command="batch", owned=(PLOTLY_JS,)) as out:
        written = {kind: out.write_text(name, text) for kind, (name, text) in texts.items()}
        if _pages_need_plotly(Path(out_dir), result):
            written["plotly"] = out.write_bytes(PLOTLY_JS, plotly_js_bytes())
        return written


def batch_html(result: BatchResult, df) -> str:
    """The batch page: verdict and the cases that did not pass first, then the whole table
    (scrollable, sortable by a click on a column head; reasons shortened, whole on hover)."""
    c = result.counts()
    v = result.verdict
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>rq4-verify batch</title>"
           f"<style>{CSS}td.passed{{color:#176617;font-weight:bold}}td.failed,td.error{{color:#b00;"
           "font-weight:bold}td.no_trim{color:#777}td.not_judged,td.outside_data_envelope{color:#8a5a00;"
           "font-weight:bold}</style></head><body>",
           f"<h1>rq4-verify batch: {html_text(result.config.path)}</h1>",
           banner_html(verdict_css(v), f"<b>{v.word}</b> — {len(result.results)} cases: "
                                       f"{c['passed']} passed, {c['failed']} failed, {c['not_judged']} not "
                                       f"judged, {c['outside_data_envelope']} outside the data's envelope, "
                                       f"{c['no_trim']} no trim, {c['error']} error"),
           "<h2 id='summary'>Summary</h2>"]
    bad = [r for r in result.results if not r.passed]
    if bad:
        out.append(table_html(["case", "status", "worst check", "reason"],
                              [[r.case.case_id, r.status, r.worst_check or "-", short_text(r.reason or "")]
                               for r in bad], cell_classes=lambda i, j: bad[i].status if j == 1 else ""))
    else:
        out.append("<p>Every case passed.</p>")
    out.append(f"<p>{result.wall_time_s:.1f} s on {html_text(result.executor.describe())}; "
               f"computed {len(result.results) - result.n_reused}, reused {result.n_reused}.</p>")
    out.append(toc_html([("cases", "Cases (table)")]))
    out.append("<h2 id='cases'>Cases (table)</h2>")
    out.append("<p>Click a column head to sort; hover a reason for the whole text.</p>")
    out.append(frame_table_html(df, long_text=("reason",), links=("report",)))
    out += [SORT_JS, "</body></html>"]
    return "\n".join(out) + "\n"
