"""Writes the main job's output folder: report.html, report.md, summary.json, CSV, PNG.

The figures are drawn here, from the data of the
:class:`~rq4verify.compare.runs.pipeline.ValidationResult`
(:func:`rq4verify.compare.report.figures.validation_figures`). Every file is
written atomically (temporary file + rename), so an interrupted run never
leaves a half-written report.
"""

from __future__ import annotations

import html
import json
import math
from functools import partial
from pathlib import Path

from rq4verify._io import OutputSet

from ..io import to_jsonable
from .figures import render_pngs, validation_figures
from .html import CSS, figures_html

__all__ = ["markdown_report", "html_report", "write_report"]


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
             f"Class {cls.name} ({cls.source}: {cls.reason}). n/α per 8785C 6.2.5: the steady "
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


def markdown_report(result, figure_files: dict) -> str:
    c = result.condition
    s = result.summary()
    lines = [f"# rq4-verify validation report: {result.aircraft.title}", "",
             f"Condition **{c.name}**: {c.altitude_m:.0f} m geometric altitude, {c.speed_kt:.1f} kt TAS, "
             f"ISA density {c.density_kg_m3:.5f} kg/m³, Mach {c.mach:.3f}.", "",
             f"Derivative frame **{result.aircraft.derivative_frame}**: "
             f"{_FRAME_TEXT[result.aircraft.derivative_frame]}.", "",
             f"**Verdict: {'PASS' if result.passed else 'FAIL'}** — {s['n_checks'] - s['n_failed']} of "
             f"{s['n_checks']} checks passed.", "",
             "Versions: " + ", ".join(f"{k} {v}" for k, v in result.versions.items()), ""]
    lines += ["## Audit of the data file", "", "| check | severity | value | expected | unit | finding |",
              "|---|---|---|---|---|---|"]
    for f in result.audit:
        lines.append(f"| {f.check} | {f.severity} | {_fmt(f.value)} | {_fmt(f.expected)} | {f.unit} | "
                     f"{f.message} |")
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
    lines += flying_qualities_markdown(result)
    if getattr(result, "sas", None) is not None:      # the optional sas stage
        from .sas_report import sas_markdown
        lines += [""] + sas_markdown(result.sas)
    lines += sensitivity_markdown(result)
    lines += _design_lines(result)
    lines += experiment_choice_lines(result)
    lines += ["", "## Checks", "", "| check | stage | value | tolerance | unit | passed | note |",
              "|---|---|---|---|---|---|---|"]
    for k in result.checks:
        lines.append(f"| {k.name} | {k.stage} | {_fmt(k.value, 3)} | {_fmt(k.tolerance, 3)} | {k.unit} | "
                     f"{'PASS' if k.passed else '**FAIL**'} | {k.note} |")
    if result.notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in result.notes]
    if figure_files:
        lines += ["", "## Figures", ""]
        for name, fname in figure_files.items():
            lines.append(f"![{name}]({fname})")
    lines += ["", "## Stage timings", "", "| stage | wall time [s] |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in result.timings_s.items()]
    return "\n".join(lines) + "\n"


def html_report(result, figures_png: dict) -> str:
    """Self-contained HTML (figures embedded as base64 PNG)."""
    md = markdown_report(result, {})
    out = ["<!doctype html><html><head><meta charset='utf-8'>",
           f"<title>rq4-verify: {html.escape(result.aircraft.title)}</title><style>{CSS}</style></head><body>"]
    table_open = False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            if not table_open:
                out.append("<table>")
                table_open = True
                out.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
                continue
            tds = []
            for c in cells:
                cls = " class='pass'" if c == "PASS" else (" class='fail'" if c == "**FAIL**" else "")
                tds.append(f"<td{cls}>{html.escape(c.replace('**', ''))}</td>")
            out.append("<tr>" + "".join(tds) + "</tr>")
            continue
        if table_open:
            out.append("</table>")
            table_open = False
        if line.startswith("# "):
            out.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            out.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("- "):
            out.append(f"<li>{html.escape(line[2:])}</li>")
        elif line.strip():
            text = html.escape(line).replace("**", "")
            out.append(f"<p>{text}</p>")
    if table_open:
        out.append("</table>")
    out += figures_html(figures_png)
    out.append("</body></html>")
    return "\n".join(out) + "\n"


#: The files a report folder holds (glob patterns): on a re-run, those this run does not
#: write again (figures of stages not run this time, ...) are removed.
REPORT_FILES = ("report.html", "report.md", "summary.json", "figures/*.png", "histories/*.csv")


def _history_csv(df) -> str:
    return df.to_csv(index=False)


def write_report(result, out_dir: str | Path, executor=None, quiet: bool = True) -> dict:
    """Draw the figures of ``result`` and write the output folder; ``{kind: path}`` of what was written.

    ``executor``: where the figures are drawn and the history CSVs formatted, side by side
    (:func:`rq4verify.compare.report.figures.render_pngs`; default this process); the workers
    return bytes and text, this process writes every file. ``quiet``: no progress bar (one per
    figure or table otherwise, on a terminal only).

    All files or none (:class:`rq4verify._io.OutputSet`): a failure while
    writing leaves the previous report as it was; files of :data:`REPORT_FILES`
    that an earlier run wrote and this one does not are removed.
    """
    written = {}
    jobs = dict(validation_figures(result))
    csv_names = {f"csv:{name}": name for name in result.histories}
    jobs.update({key: partial(_history_csv, result.histories[name]) for key, name in csv_names.items()})
    made = render_pngs(jobs, executor, quiet=quiet, desc="rq4-verify report")
    pngs = {k: v for k, v in made.items() if k not in csv_names}
    figure_files = {}
    with OutputSet(out_dir, owned=REPORT_FILES) as out:
        for name, png in pngs.items():
            p = out.write_bytes(f"figures/{name}.png", png)
            figure_files[name] = f"figures/{p.name}"
            written[f"figure:{name}"] = p
        for key, name in csv_names.items():
            written[f"history:{name}"] = out.write_text(f"histories/{name}.csv", made[key])
        written["summary"] = out.write_text(
            "summary.json", json.dumps(to_jsonable(result.summary()), indent=2, allow_nan=False) + "\n")
        written["markdown"] = out.write_text("report.md", markdown_report(result, figure_files))
        written["html"] = out.write_text("report.html", html_report(result, pngs))
    return written
