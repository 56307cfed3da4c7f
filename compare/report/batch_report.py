"""The batch's summary: ``batch.csv``, ``batch.json`` and ``batch.html`` (each case's report is its own folder)."""

from __future__ import annotations

import html as _html
import json
import math
from pathlib import Path

from rq4verify._io import OutputSet

from ..io import to_jsonable
from ..runs.batch import BatchResult
from .html import CSS

__all__ = ["write_batch"]


def write_batch(result: BatchResult, out_dir: str | Path) -> dict:
    """Write ``batch.csv``, ``batch.json`` and ``batch.html``, all or none; ``{kind: path}``."""
    df = result.to_pandas()
    texts = {"csv": ("batch.csv", df.to_csv(index=False, lineterminator="\n")),
             "json": ("batch.json", json.dumps(to_jsonable(result.to_dict()), indent=2, allow_nan=False) + "\n")}
    c = result.counts()
    rows = ["<!doctype html><html><head><meta charset='utf-8'><title>rq4-verify batch</title>"
            f"<style>{CSS}td.passed{{color:#176617;font-weight:bold}}td.failed,td.error{{color:#b00;"
            "font-weight:bold}td.no_trim{color:#777}</style></head><body>",
            f"<h1>rq4-verify batch: {_html.escape(result.config.path)}</h1>",
            f"<p><b>{'PASS' if result.passed else 'FAIL'}</b>: {len(result.results)} cases — "
            f"{c['passed']} passed, {c['failed']} failed, {c['no_trim']} no trim, {c['error']} error "
            f"({result.wall_time_s:.1f} s on {_html.escape(result.executor.describe())}).</p>",
            "<table><tr>" + "".join(f"<th>{_html.escape(k)}</th>" for k in df.columns) + "</tr>"]
    for rec in df.to_dict("records"):
        cells = []
        for k, v in rec.items():
            if k == "report" and v:
                cells.append(f"<td><a href='{_html.escape(v)}'>report</a></td>")
                continue
            if isinstance(v, float):
                v = "-" if not math.isfinite(v) else f"{v:.4g}"
            cls = f" class='{rec['status']}'" if k == "status" else ""
            cells.append(f"<td{cls}>{_html.escape(str(v))}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    rows.append("</table></body></html>")
    texts["html"] = ("batch.html", "\n".join(rows) + "\n")
    with OutputSet(out_dir) as out:
        return {kind: out.write_text(name, text) for kind, (name, text) in texts.items()}
