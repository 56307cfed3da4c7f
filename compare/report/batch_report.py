"""The batch's summary: ``batch.csv``, ``batch.json`` and ``batch.html`` (each case's report is its own folder)."""

from __future__ import annotations

import html as _html
import json
import math
from pathlib import Path

from rq4verify._io import OutputSet

from ..io import to_jsonable
from ..runs.batch import BatchResult
from .html import CSS, SORT_JS, banner_html, short_text, table_html, toc_html, verdict_css

__all__ = ["write_batch"]


def write_batch(result: BatchResult, out_dir: str | Path) -> dict:
    """Write ``batch.csv``, ``batch.json`` and ``batch.html``, all or none; ``{kind: path}``."""
    df = result.to_pandas()
    texts = {"csv": ("batch.csv", df.to_csv(index=False, lineterminator="\n")),
             "json": ("batch.json", json.dumps(to_jsonable(result.to_dict()), indent=2, allow_nan=False) + "\n")}
    texts["html"] = ("batch.html", batch_html(result, df))
    with OutputSet(out_dir) as out:
        return {kind: out.write_text(name, text) for kind, (name, text) in texts.items()}


def batch_html(result: BatchResult, df) -> str:
    """The batch page: verdict and the cases that did not pass first, then the whole table
    (scrollable, sortable by a click on a column head; reasons shortened, whole on hover)."""
    c = result.counts()
    v = result.verdict
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>rq4-verify batch</title>"
           f"<style>{CSS}td.passed{{color:#176617;font-weight:bold}}td.failed,td.error{{color:#b00;"
           "font-weight:bold}td.no_trim{color:#777}td.not_judged,td.outside_data_envelope{color:#8a5a00;"
           "font-weight:bold}</style></head><body>",
           f"<h1>rq4-verify batch: {_html.escape(result.config.path)}</h1>",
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
    out.append(f"<p>{result.wall_time_s:.1f} s on {_html.escape(result.executor.describe())}; "
               f"computed {len(result.results) - result.n_reused}, reused {result.n_reused}.</p>")
    out.append(toc_html([("cases", "Cases (table)")]))
    rows, classes = [], []
    for rec in df.to_dict("records"):
        cells, cls = [], []
        for k, v in rec.items():
            if k == "report" and v:
                cells.append(f"<a href='{_html.escape(v)}'>report</a>")
                cls.append("")
                continue
            if isinstance(v, float):
                v = "-" if not math.isfinite(v) else f"{v:.4g}"
            if k == "reason" and v:
                cells.append(f"<span title='{_html.escape(str(v), quote=True)}'>{_html.escape(short_text(v))}</span>")
                cls.append("reason")
                continue
            cells.append(_html.escape(str(v)))
            cls.append(rec["status"] if k == "status" else "")
        rows.append(cells)
        classes.append(cls)
    out.append("<h2 id='cases'>Cases (table)</h2>")
    out.append("<p>Click a column head to sort; hover a reason for the whole text.</p>")
    out.append("<div class='scroll'>" + table_html(list(df.columns), rows, sortable=True, raw_cells=True,
                                                   cell_classes=lambda i, j: classes[i][j]) + "</div>")
    out += [SORT_JS, "</body></html>"]
    return "\n".join(out) + "\n"
