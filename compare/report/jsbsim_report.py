"""The report of a JSBSim model's run (:func:`rq4verify.compare.runs.jsbsim_run.run_jsbsim_validation`).

``report.md``, ``report.html`` (the same Markdown as a page) and ``summary.json`` (the result's
``summary()``), written together or not at all (:class:`rq4verify._io.OutputSet`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from rq4verify._io import OutputSet

from ..io import to_jsonable
from ..verdicts.checks import format_value
from .html import markdown_page, status_markdown
from .run_report import REPORT_FILES
from .tables import mode_summary_cell

__all__ = ["markdown_report", "write_jsbsim_report", "JSBSIM_REPORT_FILES"]

#: The files a JSBSim model's report owns in its folder: those of the data-file job's report (the same
#: command, ``run``), so that a data-file report's figures and histories do not stay beside it.
JSBSIM_REPORT_FILES = REPORT_FILES


def _amp(a) -> str:
    return "-" if a is None else f"{a:g}"


def markdown_report(result) -> str:
    """The report's Markdown."""
    v = result.verdict
    c = result.condition
    t = result.trim
    lines = [f"# rq4-verify: {result.model}", "",
             f"{v.line(where=f'at {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS (Mach {t.mach:.3f})')}", "",
             "## Summary", "",
             f"- condition: {result.condition_source or c.name}; trim alpha {math.degrees(t.alpha_rad):.3f} deg, "
             f"theta {math.degrees(t.theta_rad):.3f} deg, thrust {t.thrust_N:.0f} N",
             f"- feedback inside the model: {result.feedback['mode']}",
             "- loops the FCS closes (measured d(surface)/d(state), rad per SI unit): "
             + ("; ".join(f"{k}: " + ", ".join(f"{s} {g:+.4g}" for s, g in v2.items())
                          for k, v2 in result.feedback["loops"].items()) or "none"),
             f"- FCS with state: {'yes' if result.feedback['fcs_with_state'] else 'no'}",
             "- every run flies at the trim's mass (fuel burn frozen)",
             *(f"- not run: {k}: {r}" for k, r in result.not_run.items()),
             *(f"- {n}" for n in result.notes),
             f"- wall time [s]: " + ", ".join(f"{k} {s:.1f}" for k, s in result.timings_s.items()), ""]
    modes = result.linearization.modes
    lines += ["## Modes: extraction against FGLinearization", "",
              "| mode | bare airframe | extraction +FCS | FGLinearization |", "|---|---|---|---|"]
    for m in ("short_period", "phugoid", "dutch_roll", "roll", "spiral"):
        lines.append(f"| {m} | {mode_summary_cell(getattr(modes['extraction_bare'], m))} | "
                     f"{mode_summary_cell(getattr(modes['extraction'], m))} | {mode_summary_cell(getattr(modes['fglinearization'], m))} |")
    lines += ["", "## Checks", "", "| check | status | value | tolerance | note |", "|---|---|---|---|---|"]
    for k in result.checks:
        val = "-" if k.value is None else f"{format_value(k.value, k.tolerance)} {k.unit}"
        tol = "-" if k.tolerance is None else f"{format_value(k.tolerance, k.tolerance)} {k.unit}"
        note = (k.not_judged + "; " if k.not_judged else "") + k.note
        lines.append(f"| {k.name} | {status_markdown(k)} | {val} | {tol} | {note.replace('|', '/')} |")
    if result.causes:
        lines += ["", "## Measured causes of the failed checks", ""]
        for name, cs in result.causes.items():
            lines.append(f"- {name}: " + "; ".join(x.text for x in cs))
    lines += ["", "## Linearity envelope", "",
              "The largest step amplitude [deg] at which each channel's NRMSE stays within the 1 % "
              "([nrmse.small]) and 3 % ([nrmse.one_degree]) classes (windows fixed at the designed "
              "step's; amplitudes of [envelope] amplitudes_deg).", "",
              "| surface | channel | 1 % class | 3 % class | flown [deg] | NRMSE [%] | stopped |",
              "|---|---|---|---|---|---|---|"]
    for e in result.envelope:
        lines.append(f"| {e.surface} | {e.channel} | {_amp(e.limits_deg['1%'])} | {_amp(e.limits_deg['3%'])} | "
                     f"{', '.join(f'{a:g}' for a in e.amplitudes_deg)} | "
                     f"{', '.join(f'{100 * x:.2f}' for x in e.nrmse)} | {e.stopped.replace('|', '/')} |")
    return "\n".join(lines) + "\n"


def write_jsbsim_report(result, out_dir: str | Path) -> dict:
    """Write ``report.md``, ``report.html`` and ``summary.json``; ``{kind: path}``."""
    md = markdown_report(result)
    written = {}
    with OutputSet(out_dir, owned=JSBSIM_REPORT_FILES, command="run") as out:
        written["summary"] = out.write_text(
            "summary.json", json.dumps(to_jsonable(result.summary()), indent=2, allow_nan=False) + "\n")
        written["markdown"] = out.write_text("report.md", md)
        written["html"] = out.write_text("report.html", markdown_page(md, f"rq4-verify {result.model}", {},
                                                                      result.verdict.word))
    return written
