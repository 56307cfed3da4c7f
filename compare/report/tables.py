"""Plain-text tables of comparison results (what the commands print)."""

from __future__ import annotations

import math
from typing import Sequence

from ..verdicts.checks import format_value

__all__ = ["format_table", "format_comparison"]


def format_table(comparisons: Sequence, worst_only: int | None = None,
                 unchecked_models: Sequence[str] = ()) -> str:
    """Plain-text table of per-channel metrics of :class:`~rq4verify.compare.time.metrics.RunComparison`
    objects (the ``worst_only`` worst channels, worst first, if given).

    Rows beyond their tolerance end in ``FAIL``; those of a comparison whose ``model_label`` is
    in ``unchecked_models`` (shown for comparison, not checked) in ``over tol (not checked)``;
    checked rows of a response beyond every NRMSE class (no tolerance) in ``NOT JUDGED``. NRMSE
    at the precision of its tolerance (:func:`~rq4verify.compare.verdicts.checks.format_value`).
    """
    lines = [f"{'case':<26} {'model':<17} {'channel':<10} {'NRMSE %':>8} {'tol %':>6} "
             f"{'peak lin':>10} {'peak nl':>10} {'dt_pk s':>8} {'steady err %':>12} "
             f"{'window s':>9} limited by"]
    rows = []
    for cmp_ in comparisons:
        chans = cmp_.worst(worst_only) if worst_only else cmp_.channels
        for c in chans:
            rows.append((cmp_, c))
    if worst_only:
        rows.sort(key=lambda rc: rc[1].nrmse / (rc[1].tolerance or 1.0), reverse=True)
        rows = rows[:worst_only]
    for cmp_, c in rows:
        checked = cmp_.model_label not in unchecked_models
        tol = "-" if c.tolerance is None else f"{100 * c.tolerance:.1f}"
        ss = "-" if c.steady_error_rel is None else f"{100 * c.steady_error_rel:+.2f}"
        if c.ok is None:
            flag = "  NOT JUDGED" if checked else ""
        else:
            flag = "" if c.ok else ("  FAIL" if checked else "  over tol (not checked)")
        nrmse = format_value(100 * c.nrmse, None if c.tolerance is None else 100 * c.tolerance)
        lines.append(f"{cmp_.label:<26} {cmp_.model_label:<17} {c.channel:<10} "
                     f"{nrmse:>8} {tol:>6} {c.peak_linear:>10.4g} "
                     f"{c.peak_nonlinear:>10.4g} {c.t_peak_error_s:>8.2f} {ss:>12} "
                     f"{c.window.end_s:>9.1f} {c.window.limited_by}{flag}")
    return "\n".join(lines)


def format_comparison(cmp) -> str:
    """A side-by-side text table of both eigen-sets of a
    :class:`~rq4verify.compare.linearization.LinearizationComparison`."""
    c, t = cmp.condition, cmp.jsbsim_trim
    lines = [f"condition {c.name}: {c.altitude_m:.0f} m (geometric), {c.speed_kt:.1f} kt TAS; "
             f"JSBSim rho {t.density_kg_m3:.6f} kg/m^3, g {t.gravity_mps2:.6f} m/s^2",
             f"trim (JSBSim / analytic): alpha {t.alpha_deg:.5f} / {cmp.analytic_trim.alpha_deg:.5f} deg, "
             f"elevator {t.elevator_deg:.4f} / {math.degrees(cmp.analytic_trim.elevator_rad):.4f} deg, "
             f"throttle {t.throttle:.5f} / {cmp.analytic_trim.throttle:.5f}",
             f"JSBSim linearization: {cmp.method}",
             "",
             f"{'mode':<14}{'quantity':<10}{'analytic':>14}{'JSBSim':>14}{'diff %':>10}{'tol %':>8}  verdict"]
    for label, diffs in (("4-state (constant density)", cmp.modes),
                         ("5-state (altitude-coupled)", cmp.modes_altitude)):
        lines.append(f"-- {label}")
        for m in diffs:
            a = "-" if m.analytic is None else f"{m.analytic:.6g}"
            j = "-" if m.jsbsim is None else f"{m.jsbsim:.6g}"
            r = "-" if m.rel_diff is None else f"{100 * m.rel_diff:+.4f}"
            lines.append(f"{m.mode:<14}{m.quantity:<10}{a:>14}{j:>14}{r:>10}{100 * m.rtol:>8.1f}  "
                         f"{'PASS' if m.ok else 'FAIL'}")
    lines.append("")
    lines.append("largest element ratios (JSBSim/analytic):")
    for e in cmp.worst_elements(6):
        lines.append(f"  {e.system}.{e.matrix}[{e.row},{e.column}]: analytic {e.analytic:.6g}, "
                     f"JSBSim {e.jsbsim:.6g}, ratio {e.ratio:.6f}")
    if not cmp.ok:   # a mode differs: name the derivative behind the worst elements
        lines.append("the derivative behind each of the worst elements:")
        lines += [f"  {c.describe()}" for c in cmp.element_causes(4)]
    return "\n".join(lines)
