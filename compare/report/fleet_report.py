"""The fleet table: ``fleet.csv``, ``fleet.json``, ``fleet.html`` and ``fleet.md`` (the short table the
README shows).

Each model's row is :func:`rq4verify.compare.runs.fleet.fleet_table`'s; the page leads with the
fleet's verdict and the histogram of statuses and reasons (:func:`~rq4verify.compare.runs.fleet.reason_histogram`),
then the whole table, sortable.
"""

from __future__ import annotations

from pathlib import Path

from rq4verify._io import OutputSet
from rq4verify._text import html_text, json_text, md_text
from ..runs.fleet import FleetResult, reason_histogram
from .html import CSS, SORT_JS, banner_html, frame_table_html, table_html, toc_html, verdict_css

__all__ = ["write_fleet", "fleet_html", "fleet_markdown"]

#: The CSS of the status cells: a pass green, a failure red, not judged amber, the rest grey.
STATUS_CSS = ("td.passed{color:#176617;font-weight:bold}td.failed,td.error{color:#b00;font-weight:bold}"
              "td.not_judged{color:#8a5a00;font-weight:bold}td.no_trim,td.not_drivable,td.no_engine,"
              "td.not_loaded,td.not_extracted{color:#777}")


def write_fleet(result: FleetResult, out_dir: str | Path) -> dict:
    """Write ``fleet.csv``, ``fleet.json``, ``fleet.html`` and ``fleet.md``, all or none; ``{kind: path}``."""
    df = result.to_pandas()
    texts = {"csv": ("fleet.csv", df.to_csv(index=False, lineterminator="\n")),
             "json": ("fleet.json", json_text(result.to_dict())),
             "html": ("fleet.html", fleet_html(result, df)),
             "md": ("fleet.md", fleet_markdown(result))}
    with OutputSet(out_dir, command="fleet") as out:
        return {kind: out.write_text(name, text) for kind, (name, text) in texts.items()}


def _counts_text(result: FleetResult) -> str:
    c = result.counts()
    return ", ".join(f"{n} {s.replace('_', ' ')}" for s, n in c.items() if n)


def fleet_html(result: FleetResult, df) -> str:
    """The fleet page: the verdict, the statuses and reasons counted, then one row per model
    (sortable by a click on a column head; long texts shortened, whole on hover)."""
    v = result.verdict
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>rq4-verify fleet</title>"
           f"<style>{CSS}{STATUS_CSS}</style></head><body>",
           f"<h1>rq4-verify fleet: {html_text(result.root_dir)}</h1>",
           banner_html(verdict_css(v), f"<b>{v.word}</b> — {len(result.results)} models: "
                                       f"{html_text(_counts_text(result))}"),
           f"<p>JSBSim {html_text(result.jsbsim_version)}; {result.wall_time_s:.1f} s on "
           f"{html_text(result.executor.describe())}; computed {len(result.results) - result.n_reused}, "
           f"reused {result.n_reused}. A model that trims is verified: its status is its checks' "
           f"verdict. The flight verification and the linearity envelope read <i>not run</i> (with "
           f"the reason) where they did not run: never a pass.</p>",
           toc_html([("reasons", "Statuses and reasons"), ("models", "Models (table)")]),
           "<h2 id='reasons'>Statuses and reasons</h2>"]
    hist = reason_histogram(result.results)
    out.append(table_html(["status", "reason", "models", "names"],
                          [[h.status, h.reason, str(len(h.models)), " ".join(h.models)] for h in hist],
                          cell_classes=lambda i, j: hist[i].status if j == 0 else ""))
    out.append("<h2 id='models'>Models (table)</h2>")
    out.append("<p>Click a column head to sort; hover a shortened text for the whole of it.</p>")
    out.append(frame_table_html(df, long_text=("reason", "worst_mode_cause", "flight", "envelope")))
    out += [SORT_JS, "</body></html>"]
    return "\n".join(out) + "\n"


def fleet_markdown(result: FleetResult) -> str:
    """The short table the README shows: the date, the JSBSim version, the counts, and one row per
    status and reason with the models it holds (:func:`~rq4verify.compare.runs.fleet.reason_histogram`)."""
    computed = len(result.results) - result.n_reused
    lines = [f"Fleet table of {result.date}, JSBSim {result.jsbsim_version}, {len(result.results)} models: "
             f"{md_text(_counts_text(result))} (`rq4-verify fleet`: {computed} computed, {result.n_reused} "
             f"reused, {result.wall_time_s:.0f} s on {md_text(result.executor.describe())}).", "",
             "| status | reason | n | models |", "|---|---|---|---|"]
    for h in reason_histogram(result.results):
        lines.append(f"| {h.status.replace('_', ' ')} | {md_text(h.reason)} | {len(h.models)} | {md_text(', '.join(h.models))} |")
    return "\n".join(lines) + "\n"
