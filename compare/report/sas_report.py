"""The SAS job's report: its own folder (``rq4-verify sas --out``) or a section of the main report.

:func:`sas_markdown` is the section (design, closed-loop modes three ways, margins linear
vs JSBSim, flying-qualities levels before/after, the checks); :func:`sas_figures` the
figures (Nichols chart and root locus of every loop, closed-loop roots, the closed-loop
time comparisons); :func:`write_sas_report` writes ``report.html`` (self-contained),
``report.md``, ``sas.json`` and ``figures/*.svg``, all files or none.
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path

from rq4verify._io import OutputSet
from rq4verify._text import json_text, md_text
from rq4verify.linear.flying_qualities import level_text
from rq4verify.linear.sas import LOOP_KINDS
from rq4verify.vocabulary import MODES

from .tables import tolerances_text
from .figures import time_comparison_figure
from .sas_plots import closed_loop_modes_figure, nichols_loop_figure, root_locus_figure
from .style import FIGURE_FORMAT, figure_bytes
from ..verdicts.checks import Verdict, format_value
from .html import markdown_page, status_markdown, verdict_css

__all__ = ["sas_markdown", "sas_figures", "write_sas_report", "format_sas_text"]


def _f(x, nd=4):
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "∞" if x > 0 else "-∞"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def _mode_cells(mode):
    if mode is None:
        return "-"
    if mode.wn_rad_s is not None:
        return f"ωn {mode.wn_rad_s:.4f} rad/s, ζ {mode.zeta:.4f}"
    return f"τ {mode.tau_s:.4g} s"


def sas_markdown(result, heading: str = "##") -> list[str]:
    """The report section of a :class:`rq4verify.compare.runs.sas.SasResult`."""
    r = result
    d = r.design.design
    h, hh = heading, heading + "#"
    v = Verdict.of(r.checks)
    lines = [f"{h} Stability augmentation: {', '.join(d.loop_names) or 'no loop'}", "",
             f"**Verdict: {v.word}**: {v.counts_text('SAS checks')}. {tolerances_text(r.tolerances)}", "",
             f"Designed on the analytic model at {r.condition.name} ({r.condition.altitude_m:.0f} m, "
             f"{r.condition.speed_kt:.0f} kt TAS), written into the JSBSim FCS (switches fcs/sas-<loop>-on, "
             f"injection fcs/sas-<loop>-inject-rad), verified in JSBSim. Actuators: first-order, "
             f"τ = {_f(d.actuator_time_constant_s)} s ({d.actuator_source}). Loop delay of the runs: "
             f"{r.loop_delay_note}.", "",
             f"{hh} Design", "",
             "| loop | sensor → surface | gain K [rad/(rad/s)] | washout τ_w [s] | gains meeting the targets | "
             "margin to the targets [dB] | how |", "|---|---|---|---|---|---|---|"]
    for name in d.loop_names:
        lp = d.loop(name)
        ld = r.design.loops[name]
        iv = lp.gain_interval_rad_per_rad_s
        lines.append(f"| {name} | {lp.kind.sensor} → {lp.kind.surface} | {lp.gain_rad_per_rad_s:.5g} | "
                     f"{_f(lp.washout_time_constant_s)} | "
                     f"{'-' if iv is None else f'{abs(iv[0]):.4g} to {abs(iv[1]):.4g}'} | "
                     f"{_f(ld.target_margin_db, 3)} | {'; '.join(lp.notes)} |")
    lines += ["", "Targets and MIL-F-8785C Level 1 (Class "
              f"{r.design.aircraft_class.name}, Category {r.category}):", "",
              "| loop | quantity | target | Level 1 bound | target inside Level 1 | reference |",
              "|---|---|---|---|---|---|"]
    for c in r.design.level1:
        lines.append(f"| {c.loop} | {c.quantity} | {c.kind} {_f(c.target)} | {_f(c.level1_bound)} | "
                     f"{'yes' if c.inside_level1 else 'no'} | {c.reference} |")
    if r.goals_not_reachable:
        lines += ["", "Design goals not reachable with these loops (not checks: the root locus proves no gain "
                  "reaches them with the requirements met; the requirements, Level 1 among them, are "
                  "checked):", "",
                  "| loop | goal | achieved at K | best on the locus (gain) | short by | why |",
                  "|---|---|---|---|---|---|"]
        for g in r.goals_not_reachable:
            lines.append(f"| {g.loop} | {g.quantity} {'≥' if g.kind == 'min' else '≤'} {_f(g.bound)} | "
                         f"{_f(g.achieved)} | {_f(g.best.value)} ({_f(g.best.gain_rad_per_rad_s)}) | "
                         f"{100 * g.shortfall:.1f} % | {g.reason} |")
    lines += ["", f"{hh} Closed-loop modes (at JSBSim's trim)", "",
              "| mode | open loop | closed loop, analytic | closed loop, JSBSim linearization + XML FCS | "
              "identified in JSBSim (ERA) |", "|---|---|---|---|---|"]
    for mode in MODES:
        ident = next((m.identified for m in r.identified.values() if m.name == mode), None)
        lines.append(f"| {mode} | {_mode_cells(getattr(r.analytic_closed_loop.open_loop_modes, mode))} | "
                     f"{_mode_cells(getattr(r.analytic_closed_loop.modes, mode))} | "
                     f"{_mode_cells(getattr(r.jsbsim_closed_loop.modes, mode))} | {_mode_cells(ident)} |")
    lines += ["", f"{hh} Loop margins (each loop broken at its SAS command, the others closed)", "",
              "| loop | source | phase margin [deg] at ω [rad/s] | gain margin [dB] at ω [rad/s] | "
              "max Δ|L| [dB], Δ∠L [deg] over the coherent band |", "|---|---|---|---|---|"]
    for name, bl in r.broken_loops.items():
        dd = bl.to_dict()
        for label, m in (("linear (exact)", bl.margins_linear), ("linear at the lines", bl.margins_linear_lines),
                         ("JSBSim (H1 lines)", bl.margins_measured)):
            err = (f"{_f(dd['max_magnitude_error_db'], 3)}, {_f(dd['max_phase_error_deg'], 3)}"
                   if label.startswith("JSBSim") else "")
            lines.append(f"| {name} | {label} | {_f(m.phase_margin_deg)} at {_f(m.crossover_omega_rad_s)} | "
                         f"{_f(m.gain_margin_db)} at {_f(m.gain_margin_omega_rad_s)} | {err} |")
    lines += ["", f"{hh} Flying qualities before and after (MIL-F-8785C, Class "
              f"{r.fq_open.aircraft_class.name}, Category {r.category})", "",
              "| mode | open loop | closed loop, analytic | closed loop, JSBSim linearization |",
              "|---|---|---|---|"]
    for m in r.fq_open.modes:
        lines.append(f"| {m.mode} | {m.level_text} | {level_text(r.fq_closed.mode(m.mode).level)} | "
                     f"{level_text(r.fq_closed_jsbsim.mode(m.mode).level)} |")
    lines += ["", f"{hh} SAS checks", "", "| check | stage | value | tolerance | unit | verdict | note |",
              "|---|---|---|---|---|---|---|"]
    for k in r.checks:
        lines.append(f"| {k.name} | {k.stage} | {format_value(k.value, k.tolerance)} | "
                     f"{format_value(k.tolerance, k.tolerance)} | {k.unit} | "
                     f"{status_markdown(k)} | {k.note} |")
    if r.notes:
        lines += [""] + [f"- {n}" for n in r.notes]
    return lines


def sas_figures(result) -> dict:
    """``{name: draw}`` of the SAS figures; ``draw()`` returns the Figure."""

    out = {}
    for name, bl in result.broken_loops.items():
        out[f"sas_nichols_{name}"] = partial(nichols_loop_figure, bl)
    for name, ld in result.design.loops.items():
        if ld.loop.gain_rad_per_rad_s:
            out[f"sas_root_locus_{name}"] = partial(root_locus_figure, ld, result.design.closed_loop)
    out["sas_closed_loop_roots"] = partial(closed_loop_modes_figure, result.analytic_closed_loop,
                                           result.jsbsim_closed_loop)
    for cmp in result.time_comparisons:
        out[f"sas_time_{cmp.surface}_{cmp.kind}"] = partial(time_comparison_figure, cmp)
    return out


def format_sas_text(result) -> str:
    """The terminal summary of ``rq4-verify sas``."""
    r = result
    lines = [Verdict.of(r.checks).line("SAS checks", f"at {r.condition.name} ({r.condition.altitude_m:.0f} m, "
                                                     f"{r.condition.speed_kt:.0f} kt TAS)")]
    for name in r.loops:
        s = r.loop_summary(name)
        kind = LOOP_KINDS[name]
        mode = kind.mode
        a, j = getattr(r.analytic_closed_loop.modes, mode), getattr(r.jsbsim_closed_loop.modes, mode)
        m = s["margins"]
        lines.append(f"  {name}: K = {s['gain_rad_per_rad_s']:.5g} rad/(rad/s) ({kind.sensor} -> {kind.surface})"
                     + (f", washout {s['washout_time_constant_s']:.4g} s" if s["washout_time_constant_s"] else ""))
        lines.append(f"    {mode}: analytic {_mode_cells(a)}; JSBSim {_mode_cells(j)}")
        if m:
            lines.append(f"    PM linear {_f(m['linear_at_lines']['phase_margin_deg'])} deg, JSBSim "
                         f"{_f(m['jsbsim']['phase_margin_deg'])} deg; GM linear "
                         f"{_f(m['linear_at_lines']['gain_margin_db'])} dB, JSBSim {_f(m['jsbsim']['gain_margin_db'])} dB")
        fq = s["flying_qualities"]
        lines.append(f"    MIL-F-8785C {mode}: {level_text(fq['before'])} -> {level_text(fq['after'])} "
                     f"(JSBSim: {level_text(fq['after_jsbsim'])})")
    for g in r.goals_not_reachable:
        lines.append(f"  design goal not reachable (not a check): {g.loop} {g.quantity} "
                     f"{'>=' if g.kind == 'min' else '<='} {g.bound:g}: achieved {g.achieved:.4g}, best "
                     f"{g.best.value:.4g} at K = {g.best.gain_rad_per_rad_s:.4g} ({100 * g.shortfall:.1f} % short)")
    return "\n".join(lines)   # the failed and not-judged checks: on stderr (commands._common)


#: What a SAS folder holds (:class:`rq4verify._io.OutputSet`); a re-run removes the figures it no longer draws.
SAS_FILES = ("report.html", "report.md", "sas.json", f"figures/*.{FIGURE_FORMAT}", "figures/*.png")


def write_sas_report(result, out_dir: str | Path) -> dict:
    """Draw the figures and write the SAS folder, all files or none (:class:`rq4verify._io.OutputSet`).

    Parameters
    ----------
    result : SasResult
        The SAS job's result (:func:`rq4verify.compare.runs.sas.run_sas`).
    out_dir : str or Path
        The output folder.

    Returns
    -------
    dict
        ``{kind: path}`` of what was written.
    """
    written = {}
    drawn = {name: figure_bytes(draw()) for name, draw in sas_figures(result).items()}
    files = {name: f"figures/{name}.{FIGURE_FORMAT}" for name in drawn}
    title = f"rq4-verify sas: {result.aircraft.title}"
    v = Verdict.of(result.checks)
    verdict = (f"**Verdict: {v.word}** — {v.counts_text('SAS checks')}; {result.condition.name}, "
               f"{result.condition.altitude_m:.0f} m, {result.condition.speed_kt:.1f} kt TAS.")
    md = [f"# rq4-verify sas: {md_text(result.aircraft.title)}", "", verdict, ""] + sas_markdown(result) + ["", "## Figures", ""]
    md += [f"![{n}]({f})" for n, f in files.items()]
    md += ["", "## Timings", "", "| step | wall time [s] |", "|---|---|"]
    md += [f"| {k} | {v:.2f} |" for k, v in result.timings_s.items()]
    text = "\n".join(md) + "\n"
    verdict_class = verdict_css(v)
    with OutputSet(out_dir, owned=SAS_FILES, command="sas") as out:   # all or none; stale figures removed
        for name, data in drawn.items():
            written[f"figure:{name}"] = out.write_bytes(files[name], data)
        written["json"] = out.write_text("sas.json", json_text(result.to_dict()))
        written["markdown"] = out.write_text("report.md", text)
        written["html"] = out.write_text("report.html", markdown_page(text, title, drawn, verdict_class))
    return written
