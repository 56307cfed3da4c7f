"""The sweep's output folder: ``sweep.csv``, ``sweep.json``, ``sweep.html`` and its figures."""

from __future__ import annotations

import math
from pathlib import Path

from rq4verify._io import OutputSet
from rq4verify._text import html_text, json_text

from ..runs.points import (STATUS_ERROR, STATUS_MISMATCH, STATUS_NO_TRIM, STATUS_NOT_JUDGED,
                           STATUS_OUTSIDE_ENVELOPE, STATUS_VALIDATED, package_version)
from ..runs.sweep import SweepResult, sweep_csv
from .style import FIGURE_FORMAT, render_figures
from .html import CSS, SORT_JS, banner_html, figure_html, short_text, slug, table_html, toc_html, verdict_css
from .sweep_plots import sweep_figures

__all__ = ["write_sweep", "sweep_html"]


#: The files of a sweep folder besides ``points/`` (glob patterns): on a re-run, those this
#: run does not write again are removed (``points/`` is the resume cache and stays).
#: ``figures/*.png``: the figures of versions that wrote PNG.
SWEEP_FILES = ("sweep.csv", "sweep.json", "sweep.html", f"figures/*.{FIGURE_FORMAT}", "figures/*.png")


#: Relative drawing cost of the sweep's figures (CPU seconds of each, 6 x 6 grid, 2 shared vCPUs:
#: mode maps 0.84, level maps 0.66 -> 0.32 since its fixed margins, root locus 0.45, trim curves
#: 0.22): the order in which they are handed to the workers, most expensive first. Only the order
#: depends on it, never a figure.
FIGURE_COSTS = {"mode_maps": 0.84, "level_maps": 0.32, "root_locus": 0.45, "trim_curves": 0.22}


def write_sweep(result: SweepResult, out_dir: str | Path, *, figures: bool = True, executor=None) -> dict:
    """Write ``sweep.csv``, ``sweep.json``, ``sweep.html`` and ``figures/*.svg``, all or none.

    Parameters
    ----------
    result : SweepResult
        The finished sweep (:func:`rq4verify.compare.runs.sweep.run_sweep`).
    out_dir : str or Path
        The sweep folder (its ``points/`` stay).
    figures : bool
        Draw the figures (False: the table and the page only).
    executor : ExecutorSpec, optional
        Local processes to draw the figures on (default this process).

    Returns
    -------
    dict
        ``{kind: path}`` of what was written.
    """
    drawn = {}
    if figures:
        drawn = render_figures(sweep_figures(result), executor, costs=FIGURE_COSTS)
    with OutputSet(out_dir, owned=SWEEP_FILES, command="sweep") as out:   # all or none; stale figures removed
        written = {"csv": out.write_text("sweep.csv", sweep_csv(result)),
                   "json": out.write_text("sweep.json", json_text(result.to_dict()))}
        for name, data in drawn.items():
            written[f"figure:{name}"] = out.write_bytes(f"figures/{name}.{FIGURE_FORMAT}", data)
        written["html"] = out.write_text("sweep.html", sweep_html(result, drawn, CSS))
    return written


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.5g}"
    return html_text(str(v))


_STATUS_MARK = {STATUS_VALIDATED: "✓", STATUS_MISMATCH: "✗", STATUS_NO_TRIM: "·", STATUS_ERROR: "!",
                STATUS_NOT_JUDGED: "?", STATUS_OUTSIDE_ENVELOPE: "○"}


def _status_grid(result: SweepResult) -> str:
    """Altitude rows x speed columns of status marks (the first-screen map of the envelope)."""
    n_v = len(result.speeds_kt)
    header = ["altitude [m] \\ speed [kt]"] + [f"{v:g}" for v in result.speeds_kt]
    rows, classes = [], []
    for i, h in reversed(list(enumerate(result.altitudes_m))):
        pts = result.points[i * n_v:(i + 1) * n_v]
        rows.append([f"{h:g}"] + [f"<span title='{html_text(p.status + (': ' + p.reason if p.reason else ''))}'>"
                                  f"{_STATUS_MARK.get(p.status, '?')}</span>" for p in pts])
        classes.append([""] + [p.status for p in pts])
    return table_html(header, rows, cell_classes=lambda i, j: classes[i][j], raw_cells=True)


def sweep_html(result: SweepResult, figures: dict, css: str = "") -> str:
    """Self-contained HTML page of the sweep: verdict, summary and status map first, then the
    figures (``{name: figure bytes}``, embedded), then the full table (scrollable, sortable by a
    click on a column head)."""
    c = result.counts()
    src = result.source
    df = result.to_pandas().drop(columns=["key"])
    v = result.verdict
    worst = [p for p in result.points if p.max_mode_discrepancy_pct is not None]
    worst = max(worst, key=lambda p: p.max_mode_discrepancy_pct) if worst else None
    sections = [("summary", "Summary"), ("contents", "Contents")]
    sections += [(f"fig-{slug(n)}", n.replace("_", " ")) for n in figures]
    sections += [("points", "Points (table)")]
    out = ["<!doctype html><html><head><meta charset='utf-8'>",
           f"<title>rq4-verify sweep: {html_text(src.aircraft.title)}</title><style>{css}"
           "td.validated{color:#176617}td.mismatch,td.error{color:#b00;font-weight:bold}"
           "td.no_trim{color:#999}td.not_judged,td.outside_data_envelope{color:#8a5a00;font-weight:bold}"
           "</style></head><body>",
           f"<h1>Trim sweep: {html_text(src.aircraft.title)}</h1>",
           banner_html(verdict_css(v),
                       f"<b>{v.word}</b> — {len(result.points)} points: "
                       f"{c[STATUS_VALIDATED]} validated, {c[STATUS_MISMATCH]} mismatch, "
                       f"{c[STATUS_NOT_JUDGED]} not judged, {c[STATUS_OUTSIDE_ENVELOPE]} outside the "
                       f"data's envelope, {c[STATUS_NO_TRIM]} no trim, {c[STATUS_ERROR]} error · aircraft "
                       f"<b>{html_text(src.aircraft.name)}</b> · derivative frame "
                       f"<b>{html_text(src.aircraft.derivative_frame)}</b> · "
                       f"{min(result.altitudes_m):g}–{max(result.altitudes_m):g} m × "
                       f"{min(result.speeds_kt):g}–{max(result.speeds_kt):g} kt TAS (ISA, level flight)"),
           "<h2 id='summary'>Summary</h2>",
           "<p>validated (✓): both trims exist and JSBSim's linearization agrees with the analytic "
           "model within the tolerances of <code>rq4-verify run</code> (modes, trim α, δe, thrust); "
           "no trim (·): neither trims (hover for the trim error); mismatch (✗): a check failed or only "
           "one side trims; error (!): the point could not be computed. PASS: no mismatch and no error "
           "(points outside the envelope are not failures).</p>",
           _status_grid(result)]
    if worst is not None:
        out.append(f"<p>Largest analytic vs JSBSim mode discrepancy: <b>{worst.max_mode_discrepancy_pct:.3g} %"
                   f"</b> at {worst.altitude_m:g} m, {worst.speed_kt:g} kt.</p>")
    out.append(f"<p>Data file {html_text(src.label)} (sha256 {src.sha256[:16]}…), rq4-verify "
               f"{html_text(package_version())} (this run computed {result.n_computed} points, reused "
               f"{result.n_reused}, on {html_text(result.executor.describe())}, "
               f"{result.wall_time_s:.1f} s).</p>")
    out.append(toc_html(sections[2:]))
    for name, data in figures.items():
        out.append(f"<h2 id='fig-{slug(name)}'>{html_text(name.replace('_', ' '))}</h2>")
        out.append(figure_html(name, data).replace(f" id='fig-{slug(name)}'", ""))
    cols = list(df.columns)
    rows, classes = [], []
    for row in df.to_dict("records"):
        cells, cls = [], []
        for k, v in row.items():
            if isinstance(v, float) and math.isnan(v):
                v = None
            if k == "reason" and v:
                cells.append(f"<span title='{html_text(str(v))}'>{html_text(short_text(v))}</span>")
                cls.append("reason")
                continue
            cells.append(_cell(v))
            cls.append(row["status"] if k == "status" else "")
        rows.append(cells)
        classes.append(cls)
    out.append("<h2 id='points'>Points (table)</h2>")
    out.append(f"<p>{len(rows)} points × {len(cols)} columns; click a column head to sort; hover a "
               f"reason for the whole text.</p>")
    out.append("<div class='scroll'>" + table_html(cols, rows, cell_classes=lambda i, j: classes[i][j],
                                                   sortable=True, raw_cells=True) + "</div>")
    out.append(SORT_JS)
    out.append("</body></html>")
    return "\n".join(out) + "\n"
