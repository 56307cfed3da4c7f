"""Writes the main job's output folder: report.html, report.md, summary.json, CSV, SVG figures
and, for the default interactive page, plotly.min.js.

The figures are made here, from the data of the
:class:`~rq4verify.compare.runs.pipeline.ValidationResult`: drawn as SVG
(:func:`validation_figures`), or, the time, Bode, Nichols and margins figures of the default
page, as Plotly specs the browser draws (:func:`interactive_figures`); ``write_report(...,
static=True)`` draws them all as SVG. Every file is
written atomically (temporary file + rename), so an interrupted run never
leaves a half-written report.
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path

from rq4verify._io import MANIFEST, OutputSet
from rq4verify._text import figure_text, json_text, md_text

from rq4verify.linear.envelope import OUTSIDE_ENVELOPE

from ..verdicts.checks import Verdict, check_margin, format_value
from ..experiments.amplitudes import FORCED_AMPLITUDE_REASON
from .bode_plots import bode_figure, nichols_figure
from .figures import margins_figure, mode_map_figure, time_comparison_figure
from .gallery import MARGINS_FIGURE, check_data_file, check_figure, data_section_lines, figure_caption, margin_rows
from .interactive import (PLOTLY_JS, bode_spec, margins_spec, nichols_spec, plotly_js_bytes, spec_json,
                          time_comparison_spec, transient_window_s)
from .fq_plots import cap_zeta_figure, dutch_roll_figure
from .sas_report import sas_figures, sas_markdown
from .style import FIGURE_FORMAT, render_figures
from .html import LONG_TABLE_ROWS, markdown_page, slug, status_markdown, verdict_css  # noqa: F401 - LONG_TABLE_ROWS named in a docstring
from .tables import mode_summary_cell, step_metrics_markdown, tolerances_text

__all__ = ["markdown_report", "html_report", "write_report", "interactive_figures", "validation_figures"]


def _fmt(x, nd=5):
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        if not math.isfinite(x):
            return "-"
        return f"{x:.{nd}g}"
    return str(x)


def _mode_rows(result):
    a = result.linear_model.modes
    j = result.jsbsim_modes
    det = result.determinacy
    rows = []
    for name, m in a.items():
        jm = getattr(j, name, None) if j is not None else None
        sign = "-" if det is None or name not in det.modes else (
            "determined" if det[name].sign_determined else "**not determined by the data**")
        if m.wn_rad_s is not None:
            rows.append((name, "wn [rad/s]", m.wn_rad_s, jm.wn_rad_s if jm else None, sign))
            rows.append((name, "zeta [-]", m.zeta, jm.zeta if jm else None, sign))
        else:
            rows.append((name, "tau [s]", m.tau_s, jm.tau_s if jm else None, sign))
    return rows


#: Criterion values shown per mode in the flying-qualities table: (key, label, digits).
_FQ_VALUES = {
    "short_period": (("zeta", "ζ", 3), ("cap_per_g_s2", "CAP [1/(g s²)]", 3), ("n_alpha_g_per_rad",
                                                                             "n/α [g/rad]", 4)),
    "phugoid": (("zeta", "ζ", 3), ("time_to_double_s", "T2 [s]", 4)),
    "dutch_roll": (("zeta", "ζ", 3), ("zeta_wn_rad_s", "ζωn [rad/s]", 3), ("wn_rad_s", "ωn [rad/s]", 4)),
    "roll": (("tau_s", "τ_R [s]", 4),),
    "spiral": (("tau_s", "τ [s]", 5), ("time_to_double_s", "T2 [s]", 4)),
}


def _fq_values(mode, values) -> str:
    out = []
    for key, label, nd in _FQ_VALUES.get(mode, ()):
        v = values.get(key)
        if v is None:
            continue
        out.append(f"{label} {'never' if v == math.inf else _fmt(v, nd)}")
    return ", ".join(out)


def flying_qualities_markdown(result) -> list[str]:
    """The report's flying-qualities section (MIL-F-8785C levels, analytic and JSBSim-identified)."""
    fq, fi = result.flying_qualities, result.identified_flying_qualities
    if fq is None:
        return []
    cls = fq.aircraft_class
    lines = ["", f"## Flying qualities ({fq.standard}, Class {cls.name}, Category {fq.category})", "",
             f"Class {cls.name} ({md_text(cls.source)}: {md_text(cls.reason)}). n/α per 8785C 6.2.5: the steady "
             f"normal acceleration per unit α after an elevator step at constant speed "
             f"(V q_ss / (g α_ss) of the (α, q) model), "
             f"{_fmt(fq.inputs.n_alpha_g_per_rad, 4)} g/rad; the approximation q S C_Lα / W gives "
             f"{_fmt(fq.inputs.n_alpha_lift_slope_g_per_rad, 4)} g/rad (information). The JSBSim column "
             f"judges the modes identified in the JSBSim runs (ERA; spiral not identified: the "
             f"model's), with the model's n/α and |φ/β|.", "",
             "| mode | level (analytic) | criterion values (analytic) | level (JSBSim-identified) | "
             "criterion values (identified) | requirement | governing (analytic) |",
             "|---|---|---|---|---|---|---|"]
    for m in fq.modes:
        mi = fi.mode(m.mode) if fi is not None else None
        lines.append(f"| {m.mode} | {m.level_text} | {_fq_values(m.mode, m.values())} | "
                     f"{mi.level_text if mi else '-'} | {_fq_values(m.mode, mi.values()) if mi else '-'} | "
                     f"8785C {m.paragraph} | {m.governing} |")
    notes = [n for m in fq.modes for c in m.criteria for n in c.notes if "20,000 feet" in n or
             "phi/beta" in n or "not applied" in n]
    lines += [""] + [f"- {n}" for n in notes + list(fq.notes)]
    return lines


#: Leading drivers per mode in the report's sensitivity table.
REPORT_TOP_DRIVERS = 3


def _driver_cell(d) -> str:
    """One driver: name = value, its normalized sensitivity, and what its printed precision does."""
    if d.oscillatory:
        text = f"{d.name} = {d.value:.5g}: ωn {d.dln_wn_dln_C:+.3g}, ζ {d.dzeta_dln_C:+.3g}"
    else:
        text = f"{d.name} = {d.value:.5g}: {d.dln_inverse_tau_dln_C:+.4g}"
    shift = d.relative_shift_over_precision
    if shift is not None:
        text += f" (±{d.precision:.3g}: {100.0 * shift:.3g} % of λ)"
    return text


def sensitivity_markdown(result) -> list[str]:
    """The report's section on what drives each mode (:mod:`rq4verify.linear.sensitivity`)."""
    sens = result.sensitivities
    if sens is None:
        return []
    n = REPORT_TOP_DRIVERS
    lines = ["", "## What drives each mode (normalized sensitivities)", "",
             "S = (C/λ) ∂λ/∂C of the analytic model (eigenvector-based, with every derivative, the mass, "
             "the body-axis inertias and the reference C_L, C_D), ranked by |S|. Oscillatory modes: "
             "∂ln ωn/∂ln C and ∂ζ/∂ln C (a 1 % larger C changes ωn by that many %, ζ by a hundredth of "
             "it); real modes: ∂ln|1/τ|/∂ln C. In brackets: the eigenvalue's first-order change when "
             "the parameter moves by its printed precision.", "",
             "| mode | " + " | ".join(f"driver {k}" for k in range(1, n + 1)) + " |",
             "|---|" + "---|" * n]
    for mode, ms in sens.modes.items():
        head = (f"{mode} (ωn {ms.wn_rad_s:.4g} rad/s, ζ {ms.zeta:.3g})" if ms.oscillatory
                else f"{mode} (τ {ms.tau_s:.4g} s)")
        lines.append(f"| {head} | " + " | ".join(_driver_cell(d) for d in ms.top(n)) + " |")
    return lines


_FRAME_TEXT = {"stability": "lateral moment derivatives in the stability axes of the current α "
                            "(JSBSim frame=\"STABILITY\")",
               "body_fixed": "lateral moment derivatives fixed in the body axes"}


def _mode_cell(m, det) -> str:
    """A mode's headline numbers; the time constant replaced when the data do not fix its sign."""
    if m is None:
        return "-"
    if m.wn_rad_s is not None:
        text = f"ωn {m.wn_rad_s:.4g} rad/s, ζ {m.zeta:.4g}"
    else:
        text = f"τ {m.tau_s:.4g} s"
    if det is not None and not det.sign_determined:
        text += f"; sign not determined by the data (τ > {1.0 / det.inverse_tau_range_per_s[1]:.4g} s " \
                f"or τ < {1.0 / det.inverse_tau_range_per_s[0]:.4g} s; {', '.join(det.flipped_by)})"
    return text


def _frame_lines(result) -> list[str]:
    """Both derivative frames side by side (analytic model, this condition)."""
    if not result.frames:
        return []
    names = [f.frame + (" (used)" if i == 0 else "") for i, f in enumerate(result.frames)]
    lines = ["", "## Derivative frames (analytic model at this condition)", "",
             f"This run uses the **{result.frames[0].frame}** frame: {_FRAME_TEXT[result.frames[0].frame]}. "
             f"Both frames agree at α = α_ref; modes whose stability the data's printed precision "
             f"(half a unit of each derivative's last digit) cannot fix are marked.", "",
             "| mode | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for mode, _ in result.frames[0].modes.items():
        if mode == "height":
            continue
        cells = [_mode_cell(getattr(f.modes, mode), f.determinacy.modes.get(mode)) for f in result.frames]
        lines.append(f"| {mode} | " + " | ".join(cells) + " |")
    return lines


def _design_lines(result) -> list:
    """The experiment design: integrators, steps, fit starts, JSBSim steps flown, with the reasons."""
    d = result.design
    if d is None:
        return []
    lines = ["", "## Experiment design (JSBSim records)", "",
             f"JSBSim integrators **{d.integrators.label}** "
             f"({', '.join(f'{p} = {c}' for p, c in d.integrators.properties().items())}): "
             f"{d.integrators_reason}.", "",
             f"{len(result.records)} records, {result.jsbsim_steps:,} JSBSim steps, flown on "
             f"{result.executor.get('jobs', 1)} process(es).", "",
             "| quantity | value | unit | reason |", "|---|---|---|---|"]
    rows = [("integration step", d.dt), ("frequency-record step", d.frequency_dt),
            ("identification fit start after the input", d.settle_frames)]
    rows += [(f"fit start after the doublet: {m}", v) for m, v in d.fit_start_s.items()]
    rows += [("default-integrator bias: step", d.bias_dt)]
    rows += [(f"record length: {k}", v) for k, v in d.record_length_s.items()]
    for label, v in rows:
        if v is not None:
            lines.append(f"| {label} | {_fmt(v.value, 6)} | {v.unit} | {v.reason} |")
    return lines


def experiment_choice_lines(result) -> list:
    """The input amplitudes, identification experiments and compared bands the design chose, with
    the reasons (issue 11): a self-contained section of the report."""
    d = result.design
    if d is None or not (d.amplitude_deg or d.experiment_reasons):
        return []
    lines = ["", "## Experiment choices: amplitudes, identification windows, bands", "",
             "| experiment | quantity | value | unit | reason |", "|---|---|---|---|---|"]
    for surf, v in d.amplitude_deg.items():
        lines.append(f"| {surf} steps, ramps, doublets | amplitude | {_fmt(v.value, 4)} | {v.unit} | "
                     f"{v.reason} |")
    for mode, reasons in d.experiment_reasons.items():
        for q, v in reasons.items():
            lines.append(f"| {mode.replace('_', ' ')} identification | {q.replace('_', ' ')} | "
                         f"{_fmt(v.value, 5)} | {v.unit} | {v.reason} |")
    for c in result.checks:
        if c.name.startswith("bode.") and c.name.endswith("max_mag_error_db"):
            lines.append(f"| {c.name[5:-len('.max_mag_error_db')].replace('_', '/')} frequency response | "
                         f"compared band | - | rad/s | {c.note} |")
    return lines


#: Figures shown in the report's summary (the first screen), in this order, when drawn.
KEY_FIGURES = ("modes", "time_elevator_step", "bode_theta_elevator")

#: Stage names in the order the pipeline runs them (checks are grouped by stage in this order).
STAGE_TITLES = {"trim": "trim (JSBSim FGTrim vs the analytic level trim)",
                "linearization": "linearization (JSBSim vs the analytic model at the same trim)",
                "time_domain": "time domain (JSBSim steps, ramps and doublets vs the linear responses)",
                "frequency": "frequency domain (JSBSim sweeps vs the linear frequency responses)"}


def _pct_of_tol(k) -> str:
    m = check_margin(k)
    return "-" if not math.isfinite(m) else f"{100.0 * m:.3g} %"


def _verdict(k) -> str:
    return status_markdown(k)


def amplitude_text(result) -> str:
    """How the surface amplitudes of the records were chosen (the banner's last item)."""
    d = result.design
    amps = {} if d is None else dict(d.amplitude_deg)
    if not amps:
        flown = sorted({c.amplitude_deg for c in result.time_comparisons})
        return " / ".join(f"{a:g}°" for a in flown) + " steps and ramps" if flown else "no steps flown"
    text = ", ".join(f"{s} {v.value:g}°" for s, v in amps.items())
    forced = all(v.reason == FORCED_AMPLITUDE_REASON for v in amps.values())
    why = FORCED_AMPLITUDE_REASON if forced else \
        "from the linear response size, [experiment choices](#experiment-choices-amplitudes-identification-windows-bands)"
    return f"{text} ({why})"


def verdict_banner(result) -> list[str]:
    """The report's first lines: PASS/FAIL and the six things the verdict is about."""
    c, s = result.condition, result.summary()
    d = result.design
    integ = d.integrators.label if d is not None else "-"
    v = result.verdict
    outside = (f" · **{OUTSIDE_ENVELOPE}**: {c.outside_envelope}" if c.outside_envelope else "")
    return [f"**{v.word}** — {v.counts_text()} · condition **{c.name}** ({c.altitude_m:.0f} m, "
            f"{c.speed_kt:.1f} kt TAS, Mach {c.mach:.3f}){outside} · aircraft **{md_text(result.aircraft.name)}** · "
            f"derivative frame **{result.aircraft.derivative_frame}** · JSBSim integrators **{integ}** · "
            f"amplitude {amplitude_text(result)}"]


def summary_lines(result, figure_files: dict) -> list[str]:
    """The one-screen summary: modes on every side, the worst check of each stage, key figures."""
    fq, fi = result.flying_qualities, result.identified_flying_qualities
    det = result.determinacy
    lines = ["", "## Summary", "",
             "| mode | analytic | JSBSim linearization | identified in JSBSim runs | flying-qualities level "
             "(analytic / identified) |", "|---|---|---|---|---|"]
    for name, m in result.linear_model.modes.items():
        if m is None or name == "height":
            continue
        jm = getattr(result.jsbsim_modes, name, None) if result.jsbsim_modes is not None else None
        im = result.identified_modes.get(name)
        cell = mode_summary_cell(m)
        if det is not None and name in det.modes and not det[name].sign_determined:
            cell += " (sign not determined by the data)"
        lvl = "-"
        if fq is not None:
            try:
                lvl = fq.mode(name).level_text
                if fi is not None:
                    lvl += f" / {fi.mode(name).level_text}"
            except KeyError:
                pass
        ident = "-"
        if im is not None:
            ident = mode_summary_cell(im.identified)
            if abs(im.linear.eigenvalue - m.eigenvalue) > 1e-6 * abs(m.eigenvalue):
                ident += f" (checked against the altitude-coupled model's {mode_summary_cell(im.linear)})"
        lines.append(f"| {name} | {cell} | {mode_summary_cell(jm)} | {ident} | {lvl} |")
    lines += ["", "Worst check of each stage (|value| / tolerance; 100 % is the tolerance):", "",
              "| stage | check | value | tolerance | unit | of tolerance | verdict |",
              "|---|---|---|---|---|---|---|"]
    for stage, checks in _checks_by_stage(result.checks).items():
        k = max(checks, key=lambda c: (c.status == "failed", c.status == "not_judged", check_margin(c)))
        lines.append(f"| {stage} | {k.name} | {format_value(k.value, k.tolerance)} | "
                     f"{format_value(k.tolerance, k.tolerance)} | {k.unit} | "
                     f"{_pct_of_tol(k)} | {_verdict(k)} |")
    for status, title in (("failed", "Failed"), ("not_judged", "Not judged")):
        these = [k for k in result.checks if k.status == status]
        if these:
            lines += ["", f"{title}: " + "; ".join(k.describe(note=False) for k in these)]
    n_err = sum(f.severity == "error" for f in result.audit)
    if n_err:
        lines += ["", f"The data-file audit has {n_err} error finding(s): they concern the data source "
                      f"(its stated reference condition), not this run's checks; see "
                      f"[the audit](#audit-of-the-data-file)."]
    keys = [k for k in KEY_FIGURES if k in figure_files]
    if keys:
        lines += ["", "<!-- key-figures -->"] + [_figure_line(k, figure_files[k]) for k in keys]
        lines.append("<!-- /key-figures -->")
    return lines


def _figure_line(name: str, path) -> str:
    """A figure in report.md: its file, or (an interactive figure, ``path`` None) a link to it in report.html."""
    return f"![{name}]({path})" if path else f"[{name} (interactive)](report.html#fig-{slug(name)})"


def _checks_by_stage(checks) -> dict:
    out: dict = {}
    for k in checks:
        out.setdefault(k.stage, []).append(k)
    return out


def checks_lines(result, figures=(), files=()) -> list[str]:
    """Checks grouped by stage: value, tolerance, share of the tolerance, the figure and the data
    file behind it (:func:`.gallery.check_figure`, :func:`.gallery.check_data_file`; ``figures``
    the report's figure names, ``files`` its output files); each distinct note once, folded
    with its stage's table when that table folds."""
    lines = ["", "## Checks", "",
             f"{len(result.checks)} checks: |value| ≤ tolerance passes; 'of tolerance' is |value| / "
             f"tolerance. Each stage's notes are listed once and referred to as [n]; each check links "
             f"to the figure and the data file that show it."]
    for stage, checks in _checks_by_stage(result.checks).items():
        v = Verdict.of(checks)
        lines += ["", f"### Stage: {STAGE_TITLES.get(stage, stage)}", "",
                  (f"{v.counts_text()}." if not v.passed else f"{len(checks)} checks, all pass.")]
        notes: dict = {}
        for k in checks:
            if k.note:
                notes.setdefault(k.note, len(notes) + 1)
        fold = len(checks) > LONG_TABLE_ROWS
        lines += ["", f"<!-- fold: {stage}: {len(checks)} checks{' and their notes' if notes else ''} -->"
                  if fold else f"<!-- details: {stage}: {len(checks)} checks -->",
                  "| check | value | tolerance | unit | of tolerance | verdict | note | figure · data |",
                  "|---|---|---|---|---|---|---|---|"]
        for k in checks:
            fig, data = check_figure(k.name, figures), check_data_file(k.name, files)
            lines.append(f"| {k.name} | {format_value(k.value, k.tolerance)} | "
                         f"{format_value(k.tolerance, k.tolerance)} | {k.unit} | "
                         f"{_pct_of_tol(k)} | {_verdict(k)} | {f'[{notes[k.note]}]' if k.note else ''} | "
                         f"[{fig}](#fig-{slug(fig)}) · [{data.rsplit('/', 1)[-1]}]({data}) |")
        if notes:
            lines += [""] + [f"- [{n}] {note}" for note, n in notes.items()]
        if fold:
            lines.append("<!-- /fold -->")
    return lines


#: Audit findings that are about this run's condition rather than the data file alone.
def _audit_concerns(finding, condition) -> str:
    if finding.check == f"condition_CL.{condition.name}":
        return "this run's condition"
    return "the data source"


def audit_lines(result) -> list[str]:
    """The audit of the data file, saying which findings concern the source and which this run."""
    findings = list(result.audit)
    shown = [f for f in findings if f.severity != "ok"]
    ok = [f for f in findings if f.severity == "ok"]
    c = result.condition
    lines = ["", "## Audit of the data file", "",
             "The audit checks the data file against itself (its stated reference condition, C_L, "
             "thrust, signs, static margin) before anything is flown. Its findings are about the **data "
             "source**, not about this run: an error such as the implied density says the source's "
             "printed condition contradicts its own C_L, while this run's checks compare JSBSim with "
             f"the linear model at the condition above ({c.name}), built from the same data. "
             "The 'concerns' column says which findings bear on this run's condition.", "",
             "| check | severity | concerns | value | expected | unit | finding |",
             "|---|---|---|---|---|---|---|"]
    for f in shown:
        lines.append(f"| {f.check} | {f.severity} | {_audit_concerns(f, c)} | {_fmt(f.value)} | "
                     f"{_fmt(f.expected)} | {f.unit} | {md_text(f.message)} |")
    if ok:
        lines += ["", f"<!-- details: {len(ok)} findings with severity ok -->",
                  "| check | value | expected | unit | finding |", "|---|---|---|---|---|"]
        for f in ok:
            lines.append(f"| {f.check} | {_fmt(f.value)} | {_fmt(f.expected)} | {f.unit} | {md_text(f.message)} |")
    return lines


def interactive_figures(result) -> dict:
    """``{name: Plotly spec}`` (:mod:`.interactive`) of the figures the default page draws in
    the browser: ``time_<surface>_<kind>`` (opening on :func:`.interactive.transient_window_s`),
    ``bode_<channel>``, ``nichols_<channel>`` and ``check_margins``; the other figures of
    :func:`validation_figures` stay SVG."""
    out = {}
    modes = result.linear_model.modes
    for cmp in result.time_comparisons:
        end = float(cmp.nonlinear["t_s"].iloc[-1]) if len(cmp.nonlinear) else 0.0
        out[f"time_{cmp.surface}_{cmp.kind}"] = time_comparison_spec(cmp, transient_window_s(modes, cmp.surface, end))
    for key, curves in result.bode_curves.items():
        out[f"bode_{key}"] = bode_spec(curves)
        out[f"nichols_{key}"] = nichols_spec(curves)
    out[MARGINS_FIGURE] = margins_spec(margin_rows(result.checks))
    return out


def validation_figures(result, interactive: bool = False) -> dict:
    """``{name: draw}`` of every figure of a main-job result, in report order; ``draw()`` returns it.

    ``modes`` (the eigenvalue map, when the linearization ran), the flying-qualities charts
    ``flying_qualities_cap_zeta`` and ``flying_qualities_dutch_roll``, ``time_<surface>_<kind>``
    (each checked step and ramp), then ``bode_<channel>`` and ``nichols_<channel>``
    (each frequency-domain channel), ``check_margins`` (every check against its tolerance).
    ``interactive``: without the time, Bode, Nichols and margins figures, which the default page
    draws in the browser (:func:`interactive_figures`). Figures are drawn only when called, one at a
    time, so writing a report never holds them all; every ``draw`` pickles (a module-level
    function and plain data), so :func:`render_figures` can draw them in worker processes.
    """
    out = {}
    if result.linearization is not None:
        c = result.condition
        out["modes"] = partial(mode_map_figure, None, result.linearization,
                               title=f"{figure_text(result.aircraft.title)}: {c.altitude_m:.0f} m, {c.speed_kt:.0f} kt TAS")
    fq = result.flying_qualities
    if fq is not None:
        ident = result.identified_flying_qualities
        if fq.mode("short_period").level is not None and fq.inputs.cap_per_g_s2 is not None:
            out["flying_qualities_cap_zeta"] = partial(cap_zeta_figure, fq, ident)
        if fq.mode("dutch_roll").level is not None:
            out["flying_qualities_dutch_roll"] = partial(dutch_roll_figure, fq, ident)
    for cmp in result.time_comparisons:
        out[f"time_{cmp.surface}_{cmp.kind}"] = partial(time_comparison_figure, cmp)
    for key, curves in result.bode_curves.items():
        out[f"bode_{key}"] = partial(bode_figure, curves)
        out[f"nichols_{key}"] = partial(nichols_figure, curves)
    if getattr(result, "sas", None) is not None:      # the optional sas stage
        out.update(sas_figures(result.sas))
    if interactive:    # drawn in the browser instead (interactive_figures)
        out = {k: v for k, v in out.items() if not k.startswith(("time_", "bode_", "nichols_"))}
    else:
        out[MARGINS_FIGURE] = partial(margins_figure, margin_rows(result.checks))
    return out


def markdown_report(result, figure_files: dict, files: dict | None = None) -> str:
    """The report as Markdown: verdict banner and summary first, then the sections in detail.

    The HTML page (:func:`html_report`) is made from these lines: every ``"## "`` section gets an
    anchor and a table-of-contents entry, and tables longer than :data:`LONG_TABLE_ROWS` collapse
    (under the text of a ``<!-- details: ... -->`` line before them). A new section goes into the
    sequence below, as its own ``"## "`` heading.

    ``figure_files``: ``{name: relative path}`` of the figures (None: an interactive figure,
    in report.html only); ``files``: ``{relative path: text or bytes or None}`` of every output
    file, listed in the "Data" section with the columns read from them (None: no such section).
    """
    c = result.condition
    lines = [f"# rq4-verify validation report: {md_text(result.aircraft.title)}", ""]
    lines += verdict_banner(result)
    lines += summary_lines(result, figure_files)
    lines += ["", "## Condition and versions", "",
              f"Condition **{c.name}**: {c.altitude_m:.0f} m geometric altitude, {c.speed_kt:.1f} kt TAS, "
              f"ISA density {c.density_kg_m3:.5f} kg/m³, Mach {c.mach:.3f}."
              + (f" **This condition is {OUTSIDE_ENVELOPE}**: {c.outside_envelope}; the checks compare "
                 f"JSBSim with the linear model there, but the data do not describe the aircraft there."
                 if c.outside_envelope else "") + "", "",
              f"The data's envelope: {_envelope_text(result.aircraft.data_envelope)}.", "",
              f"Derivative frame **{result.aircraft.derivative_frame}**: "
              f"{_FRAME_TEXT[result.aircraft.derivative_frame]}.", "",
              f"**Verdict: {result.verdict.word}** — {result.verdict.counts_text()}.", "",
              "Versions: " + ", ".join(f"{k} {v}" for k, v in result.versions.items()), "",
              tolerances_text(result.tolerances)]
    lines += checks_lines(result, figure_files, files or {})
    t = result.linear_model.trim
    jt = result.jsbsim_trim
    lines += ["", "## Trim", "", "| quantity | analytic | JSBSim |", "|---|---|---|"]
    for label, a, j in (("alpha [deg]", t.alpha_deg, jt and jt.alpha_deg),
                        ("elevator [deg]", t.elevator_deg, jt and jt.elevator_deg),
                        ("thrust [N]", t.thrust_N, jt and jt.thrust_N),
                        ("throttle [-]", t.throttle, jt and jt.throttle),
                        ("C_L [-]", t.CL, jt and jt.CL), ("C_D [-]", t.CD, jt and jt.CD)):
        lines.append(f"| {label} | {_fmt(a, 6)} | {_fmt(j, 6)} |")
    lines += ["", "## Modes (analytic vs JSBSim linearization at the same trim)", "",
              "| mode | quantity | analytic | JSBSim | sign vs data precision |", "|---|---|---|---|---|"]
    for name, q, a, j, sign in _mode_rows(result):
        lines.append(f"| {name} | {q} | {_fmt(a, 6)} | {_fmt(j, 6)} | {sign} |")
    det = result.determinacy
    for name in (() if det is None else det.undetermined()):
        lines += ["", f"{name}: {det[name].describe()}."]
    lines += _frame_lines(result)
    lines += step_metrics_markdown(result.step_metrics)
    lines += flying_qualities_markdown(result)
    if getattr(result, "sas", None) is not None:      # the optional sas stage
        lines += [""] + sas_markdown(result.sas)
    lines += sensitivity_markdown(result)
    # the experiment design (how the records were flown) and, from other stages, their sections
    lines += _design_lines(result)
    lines += experiment_choice_lines(result)
    lines += audit_lines(result)
    if result.notes:
        lines += ["", "## Notes", ""] + [f"- {md_text(n)}" for n in result.notes]
    rest = {k: v for k, v in figure_files.items() if k not in KEY_FIGURES}
    if figure_files:
        lines += ["", "## Figures", ""]
        shown = [k for k in KEY_FIGURES if k in figure_files]
        if shown:
            lines += [f"In the [summary](#summary): {', '.join(shown)}.", ""]
        if any(v is None for v in figure_files.values()):
            lines += ["Interactive figures (time, frequency): drag to zoom, double-click to reset, hover "
                      "for values, click a legend entry to hide its trace; the time figures open on the "
                      "fast transient ('whole record' shows all of it). Other figures: a click opens the "
                      "figure's file full size.", ""]
        lines += ["<!-- gallery -->"] + [_figure_line(name, fname) for name, fname in rest.items()]
        lines.append("<!-- /gallery -->")
    if files is not None:
        lines += data_section_lines(files)
    lines += ["", "## Stage timings", "", "| stage | wall time [s] |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in result.timings_s.items()]
    return "\n".join(lines) + "\n"


def html_report(result, figures: dict, plots: dict | None = None, *, files: dict | None = None,
                script_src: str = PLOTLY_JS, static: bool = False) -> str:
    """Self-contained HTML (``{name: figure bytes}`` embedded as base64), from :func:`markdown_report`.

    ``plots``: ``{name: Plotly spec}`` of the interactive figures (:func:`interactive_figures`),
    drawn by the ``plotly.min.js`` at ``script_src`` (relative to the page); ``files``: the
    output files for the "Data" section; ``static``: a page without any script.
    """
    plots = plots or {}
    names = {name: f"figures/{name}.{FIGURE_FORMAT}" for name in figures}
    names.update({name: None for name in plots})
    names = {n: names[n] for n in _report_order(result, names)}
    md = markdown_report(result, names, files)
    captions = {n: figure_caption(n, result, result.checks, names) for n in names}
    return markdown_page(md, f"rq4-verify: {result.aircraft.title}", figures,
                         verdict=verdict_css(result.verdict), captions=captions,
                         plots={n: (spec_json(p), p["layout"]["height"]) for n, p in plots.items()},
                         links={n: v for n, v in names.items() if v}, script_src=script_src,
                         wide=("modes",), static=static)


def _envelope_text(env) -> str:
    """The envelope in one line: Mach, altitude and alpha ranges, each with where it comes from."""
    return (f"Mach {env.mach_range[0]:.3f} .. {env.mach_range[1]:.3f} ({env.reasons['mach']}); altitude "
            f"{env.altitude_range_m[0]:.0f} .. {env.altitude_range_m[1]:.0f} m ({env.reasons['altitude']}); "
            f"trim alpha {env.alpha_range_deg[0]:.1f} .. {env.alpha_range_deg[1]:.1f} deg "
            f"({env.reasons['alpha']})")


#: The files a report folder holds (glob patterns): on a re-run, those this run does not
#: write again (figures of stages not run this time, ...) are removed.
#: ``figures/*.png``: the figures of versions that wrote PNG, removed by a re-run over their folder.
REPORT_FILES = ("report.html", "report.md", "summary.json", f"figures/*.{FIGURE_FORMAT}", "figures/*.png",
                "histories/*.csv", PLOTLY_JS)


def _history_csv(df) -> str:
    return df.to_csv(index=False)


def write_report(result, out_dir: str | Path, *, executor=None, quiet: bool = True, static: bool = False,
                 plotly_src: str | None = None) -> dict:
    """Draw the figures of ``result`` and write the output folder.

    The page is interactive by default: the time, Bode, Nichols and margins figures are
    Plotly specs drawn in the browser (:func:`interactive_figures`) by ``plotly.min.js``, copied
    into the folder, or (``plotly_src``, a path relative to the page) one copy that
    pages share (a batch's); ``static``: every figure an SVG, a page without any script.

    All files or none (:class:`rq4verify._io.OutputSet`): a failure while
    writing leaves the previous report as it was; files of :data:`REPORT_FILES`
    that an earlier run wrote and this one does not are removed.

    Parameters
    ----------
    result : ValidationResult
        The main job's result (:func:`rq4verify.compare.runs.pipeline.run_validation`).
    out_dir : str or Path
        The output folder (``report.html``, ``report.md``, ``summary.json``, ``figures/``,
        the history CSVs).
    executor : ExecutorSpec, optional
        Where the figures are drawn and the history CSVs formatted, side by side
        (:func:`rq4verify.compare.report.style.render_figures`; default this process); the
        workers return bytes and text, this process writes every file.
    quiet : bool
        No progress bar (one per figure or table otherwise, on a terminal only).
    static : bool
        Every figure an SVG, no script in the page.
    plotly_src : str, optional
        Where the page loads ``plotly.min.js`` from, relative to it (a batch's one copy); None:
        the library is written into the folder.

    Returns
    -------
    dict
        ``{kind: path}`` of what was written.
    """
    written = {}
    jobs = dict(validation_figures(result, interactive=not static))
    csv_names = {f"csv:{name}": name for name in result.histories}
    jobs.update({key: partial(_history_csv, result.histories[name]) for key, name in csv_names.items()})
    made = render_figures(jobs, executor, quiet=quiet, desc="rq4-verify report")
    plots = {} if static else interactive_figures(result)
    figures = {k: v for k, v in made.items() if k not in csv_names}
    files: dict = {}
    for name, data in figures.items():
        files[f"figures/{name}.{FIGURE_FORMAT}"] = data
    for key, name in csv_names.items():
        files[f"histories/{name}.csv"] = made[key]
    files["summary.json"] = json_text(result.summary())
    if plots and plotly_src is None:
        files[PLOTLY_JS] = plotly_js_bytes()
    listed = {**files, "report.md": None, "report.html": None, MANIFEST: None}
    page = html_report(result, figures, plots, files=listed, script_src=plotly_src or PLOTLY_JS, static=static)
    with OutputSet(out_dir, owned=REPORT_FILES, command="run") as out:
        for path, data in files.items():
            p = out.write_bytes(path, data) if isinstance(data, bytes) else out.write_text(path, data)
            kind = ("figure:" + p.stem if path.startswith("figures/") else "history:" + p.stem
                    if path.startswith("histories/") else "summary" if path == "summary.json" else "plotly")
            written[kind] = p
        figure_files = {n: f"figures/{n}.{FIGURE_FORMAT}" for n in figures}
        figure_files.update({n: None for n in plots})
        names = {n: figure_files[n] for n in _report_order(result, figure_files)}
        written["markdown"] = out.write_text("report.md", markdown_report(result, names, listed))
        written["html"] = out.write_text("report.html", page)
    return written


def _report_order(result, names) -> list:
    """Figure names in the report's order (:func:`validation_figures`), then the margins figure."""
    order = list(validation_figures(result, interactive=False))
    return sorted(names, key=lambda n: order.index(n) if n in order else len(order))
