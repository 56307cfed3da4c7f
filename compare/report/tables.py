"""Plain-text tables of comparison results (what the commands print)."""

from __future__ import annotations

import math
from typing import Sequence

from ..verdicts.checks import format_value
from ..verdicts.modes import mode_checks
from ..verdicts.time import channel_tolerance
from ..verdicts.tolerances import Tolerances

__all__ = ["format_table", "format_comparison", "tolerances_text", "mode_summary_cell",
           "step_metrics_markdown"]


def mode_summary_cell(m) -> str:
    """A mode in one table cell: omega and zeta of an oscillatory one, tau of a real one, "-" for none."""
    if m is None:
        return "-"
    if m.wn_rad_s is not None:
        return f"ωn {m.wn_rad_s:.4g} rad/s, ζ {m.zeta:.4g}"
    return f"τ {m.tau_s:.5g} s"

#: How a table row states a check's status.
_STATUS_WORD = {"passed": "PASS", "failed": "FAIL", "not_judged": "NOT JUDGED"}


def format_table(comparisons: Sequence, tol: Tolerances, worst_only: int | None = None,
                 unchecked_models: Sequence[str] = ()) -> str:
    """Plain-text table of per-channel metrics of :class:`~rq4verify.compare.time.metrics.RunComparison`
    objects (the ``worst_only`` worst channels, worst first by NRMSE / tolerance, if given), with
    each channel's NRMSE tolerance in ``tol``.

    Rows beyond their tolerance end in ``FAIL``; those of a comparison whose ``model_label`` is
    in ``unchecked_models`` (shown for comparison, not checked) in ``over tol (not checked)``;
    checked rows of a response beyond every NRMSE class (no tolerance) in ``NOT JUDGED``. NRMSE
    at the precision of its tolerance (:func:`~rq4verify.compare.verdicts.checks.format_value`).
    """
    # the columns as wide as their longest entry (a JSBSim model's "(measured surfaces)" labels)
    cw = max([26] + [len(c.label) for c in comparisons])
    mw = max([17] + [len(c.model_label) for c in comparisons])
    lines = [f"{'case':<{cw}} {'model':<{mw}} {'channel':<10} {'NRMSE %':>8} {'tol %':>6} "
             f"{'peak lin':>10} {'peak nl':>10} {'dt_pk s':>8} {'steady err %':>12} "
             f"{'window s':>9} limited by"]
    rows = [(cmp_, c, channel_tolerance(tol, cmp_.size_class, c.channel))
            for cmp_ in comparisons for c in cmp_.channels]
    if worst_only:
        rows.sort(key=lambda r: r[1].nrmse / (r[2] or 1.0), reverse=True)
        rows = rows[:worst_only]
    for cmp_, c, t in rows:
        checked = cmp_.model_label not in unchecked_models
        shown = "-" if t is None else f"{100 * t:.1f}"
        ss = "-" if c.steady_error_rel is None else f"{100 * c.steady_error_rel:+.2f}"
        if t is None:
            flag = "  NOT JUDGED" if checked else ""
        else:
            flag = "" if c.nrmse <= t else ("  FAIL" if checked else "  over tol (not checked)")
        nrmse = format_value(100 * c.nrmse, None if t is None else 100 * t)
        lines.append(f"{cmp_.label:<{cw}} {cmp_.model_label:<{mw}} {c.channel:<10} "
                     f"{nrmse:>8} {shown:>6} {c.peak_linear:>10.4g} "
                     f"{c.peak_nonlinear:>10.4g} {c.t_peak_error_s:>8.2f} {ss:>12} "
                     f"{c.window.end_s:>9.1f} {c.window.limited_by}{flag}")
    return "\n".join(lines)


def format_comparison(cmp, tol: Tolerances) -> str:
    """A side-by-side text table of both eigen-sets of a
    :class:`~rq4verify.compare.linearization.LinearizationComparison`, judged with ``tol``
    (:func:`rq4verify.compare.verdicts.modes.mode_checks`)."""
    c, t = cmp.condition, cmp.jsbsim_trim
    lines = [f"condition {c.name}: {c.altitude_m:.0f} m (geometric), {c.speed_kt:.1f} kt TAS; "
             f"JSBSim rho {t.density_kg_m3:.6f} kg/m^3, g {t.gravity_mps2:.6f} m/s^2",
             f"trim (JSBSim / analytic): alpha {t.alpha_deg:.5f} / {cmp.analytic_trim.alpha_deg:.5f} deg, "
             f"elevator {t.elevator_deg:.4f} / {math.degrees(cmp.analytic_trim.elevator_rad):.4f} deg, "
             f"throttle {t.throttle:.5f} / {cmp.analytic_trim.throttle:.5f}",
             f"JSBSim linearization: {cmp.method}",
             "",
             f"{'mode':<14}{'quantity':<10}{'analytic':>14}{'JSBSim':>14}{'diff %':>10}{'tol %':>8}  verdict"]
    failed = False
    for label, analytic, jsbsim in (("4-state (constant density)", cmp.analytic_modes, cmp.jsbsim_modes),
                                    ("5-state (altitude-coupled)", cmp.analytic_modes_altitude,
                                     cmp.jsbsim_modes_altitude)):
        lines.append(f"-- {label}")
        checks = mode_checks(analytic, jsbsim, tol)
        failed = failed or any(k.status == "failed" for k in checks)
        for k in checks:
            mode, q = k.name.split(".")[1:3]
            a = "-" if k.reference is None else f"{k.reference:.6g}"
            j = "-" if k.measured is None else f"{k.measured:.6g}"
            r = "-" if k.value is None else f"{100 * (k.measured / k.reference - 1.0):+.4f}"
            lines.append(f"{mode:<14}{q:<10}{a:>14}{j:>14}{r:>10}{k.tolerance:>8.1f}  "
                         f"{_STATUS_WORD[k.status]}")
    lines.append("")
    lines.append("largest element ratios (JSBSim/analytic):")
    for e in cmp.worst_elements(6):
        lines.append(f"  {e.system}.{e.matrix}[{e.row},{e.column}]: analytic {e.analytic:.6g}, "
                     f"JSBSim {e.jsbsim:.6g}, ratio {e.ratio:.6f}")
    if failed:   # a mode differs: name the derivative behind the worst elements
        lines.append("the derivative behind each of the worst elements:")
        lines += [f"  {c.describe()}" for c in cmp.element_causes(4)]
    return "\n".join(lines)


def tolerances_text(tol) -> str:
    """Which tolerances a result used and where they came from, in one sentence (the reports)."""
    if tol is None:
        return "Tolerances: not recorded."
    p = tol.provenance()
    over = p["overrides"]
    text = (f"Tolerances: {p['source']} (file SHA-256 {p['file_sha256'][:12]}, in force "
            f"{p['sha256'][:12]})")
    if over:
        text += "; set by the file: " + ", ".join(f"{k} = {v}" for k, v in over.items())
    return text + "."


def _cell(lin, nl, digits: int = 4) -> str:
    fmt = lambda v: "-" if v is None else f"{v:.{digits}g}"   # noqa: E731
    return f"{fmt(lin)} / {fmt(nl)}"


def step_metrics_markdown(metrics: Sequence) -> list[str]:
    """The report's step-metric section: one row per step and channel of
    :class:`~rq4verify.compare.time.stepinfo.StepMetrics`, linear / nonlinear in each cell
    (python-control ``step_info``; angles in deg, rates in deg/s); empty without steps."""
    if not metrics:
        return []
    lines = ["", "## Step metrics (linear / nonlinear)", "",
             "python-control `step_info` (MATLAB `stepinfo`) of each step's linear and nonlinear response "
             "over the channel's small-perturbation window: rise time 10-90 %, settling time into 2 % of "
             "the final value (the last sample of the window), overshoot in % of it, peak the largest |y|. "
             "Measured, not checked (the time checks judge the NRMSE).", "",
             "| step | model | channel | rise time [s] | settling time [s] | overshoot [%] | peak | "
             "peak time [s] | final value | window [s] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for m in metrics:
        a, b = m.linear, m.nonlinear
        lines.append(f"| {m.record} | {m.model} | {m.channel} | {_cell(a.rise_time_s, b.rise_time_s)} | "
                     f"{_cell(a.settling_time_s, b.settling_time_s)} | "
                     f"{_cell(a.overshoot_pct, b.overshoot_pct, 3)} | {_cell(a.peak, b.peak)} [{m.unit}] | "
                     f"{_cell(a.peak_time_s, b.peak_time_s)} | {_cell(a.steady_state, b.steady_state)} | "
                     f"{m.window_end_s:.1f} |")
    return lines
