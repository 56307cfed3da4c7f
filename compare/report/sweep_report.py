"""The sweep's output folder: ``sweep.csv``, ``sweep.json``, ``sweep.html`` and its figures."""

from __future__ import annotations

import html as _html
import json
import math
from pathlib import Path

from rq4verify._io import OutputSet

from ..io import to_jsonable
from ..runs.points import STATUS_ERROR, STATUS_MISMATCH, STATUS_NO_TRIM, STATUS_VALIDATED, package_version
from ..runs.sweep import SweepResult, sweep_csv
from .figures import render_pngs
from .html import CSS, figures_html
from .sweep_plots import sweep_figures

__all__ = ["write_sweep", "sweep_html"]


#: The files of a sweep folder besides ``points/`` (glob patterns): on a re-run, those this
#: run does not write again are removed (``points/`` is the resume cache and stays).
SWEEP_FILES = ("sweep.csv", "sweep.json", "sweep.html", "figures/*.png")


#: Relative drawing cost of the sweep's figures (CPU seconds of each, 6 x 6 grid, 2 shared vCPUs:
#: mode maps 0.84, level maps 0.66, root locus 0.45, trim curves 0.22): the order in which they are
#: handed to the workers, most expensive first (two workers: 1.06 and 1.11 s instead of 0.84 and
#: 1.33 s in report order). Only the order depends on it, never a figure.
FIGURE_COSTS = {"mode_maps": 0.84, "level_maps": 0.66, "root_locus": 0.45, "trim_curves": 0.22}


def write_sweep(result: SweepResult, out_dir: str | Path, figures: bool = True, executor=None) -> dict:
    """Write ``sweep.csv``, ``sweep.json``, ``sweep.html`` and ``figures/*.png``, all or none.

    ``executor``: local processes to draw the figures on (default this process).

    Returns
    -------
    dict
        ``{kind: path}`` of what was written.
    """
    pngs = {}
    if figures:
        pngs = render_pngs(sweep_figures(result), executor, costs=FIGURE_COSTS)
    with OutputSet(out_dir, owned=SWEEP_FILES) as out:   # all or none; stale figures removed
        written = {"csv": out.write_text("sweep.csv", sweep_csv(result)),
                   "json": out.write_text("sweep.json", json.dumps(to_jsonable(result.to_dict()), indent=2,
                                                                   allow_nan=False) + "\n")}
        for name, png in pngs.items():
            written[f"figure:{name}"] = out.write_bytes(f"figures/{name}.png", png)
        written["html"] = out.write_text("sweep.html", sweep_html(result, pngs, CSS))
    return written


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.5g}"
    return _html.escape(str(v))


def sweep_html(result: SweepResult, pngs: dict, css: str = "") -> str:
    """Self-contained HTML page of the sweep (figures embedded as PNG)."""
    c = result.counts()
    src = result.source
    df = result.to_pandas().drop(columns=["key"])
    out = ["<!doctype html><html><head><meta charset='utf-8'>",
           f"<title>rq4-verify sweep: {_html.escape(src.aircraft.title)}</title><style>{css}"
           "td.validated{color:#176617}td.mismatch,td.error{color:#b00;font-weight:bold}"
           "td.no_trim{color:#777}</style></head><body>",
           f"<h1>Trim sweep: {_html.escape(src.aircraft.title)}</h1>",
           f"<p>Data file {_html.escape(src.label)} (sha256 {src.sha256[:16]}…), derivative frame "
           f"<b>{_html.escape(src.aircraft.derivative_frame)}</b>, rq4-verify "
           f"{_html.escape(package_version())}. Grid: {len(result.altitudes_m)} altitudes "
           f"{min(result.altitudes_m):g}–{max(result.altitudes_m):g} m × {len(result.speeds_kt)} speeds "
           f"{min(result.speeds_kt):g}–{max(result.speeds_kt):g} kt TAS (ISA, level flight).</p>",
           f"<p><b>{c[STATUS_VALIDATED]}</b> validated, <b>{c[STATUS_MISMATCH]}</b> mismatch, "
           f"<b>{c[STATUS_NO_TRIM]}</b> no trim, <b>{c[STATUS_ERROR]}</b> error "
           f"({len(result.points)} points; this run computed {result.n_computed}, reused "
           f"{result.n_reused}, on {_html.escape(result.executor.describe())}, "
           f"{result.wall_time_s:.1f} s).</p>",
           "<p>validated: both trims exist and JSBSim's linearization agrees with the analytic "
           "model within the tolerances of <code>rq4-verify run</code> (modes, trim α, δe, thrust); "
           "no_trim: neither trims (the reason is the trim error); mismatch: a check failed or only "
           "one side trims.</p>"]
    out += figures_html(pngs)
    out.append("<h2>Points</h2><table><tr>" + "".join(f"<th>{_html.escape(k)}</th>" for k in df.columns)
               + "</tr>")
    for row in df.to_dict("records"):
        cells = []
        for k, v in row.items():
            if isinstance(v, float) and math.isnan(v):
                v = None
            cls = f" class='{row['status']}'" if k == "status" else ""
            cells.append(f"<td{cls}>{_cell(v)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table></body></html>")
    return "\n".join(out) + "\n"
