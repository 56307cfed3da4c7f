"""Verdicts on trims and modes: JSBSim's trim and linearization, identified modes, integrator bias.

Each rule is a row of a table: which measured error is checked, against which tolerance of
``tolerances.toml``, in which unit.

* :func:`trim_checks` -- JSBSim's FGTrim against the analytic trim (``[trim]``);
* :func:`mode_checks` / :func:`linearization_checks` -- JSBSim's linearization against the
  analytic model at the same trim (``[linearization] mode_rtol``);
* :func:`closed_loop_mode_checks` -- a closed loop against the analytic one (``[sas]
  closed_loop_mode_rtol``, the spiral at its open-loop tolerance);
* :func:`identified_checks` -- modes identified (ERA) in JSBSim runs, open or closed loop
  (``[modes]`` omega_rel, zeta_abs, roll_tau_rel);
* :func:`bias_checks` -- the identified bias of JSBSim's default integrators against the
  companion model's prediction (``[modes]`` euler_prediction_*);
* :func:`jsbsim_linearization_checks` -- a JSBSim model's extracted modes against its own
  FGLinearization (``[jsbsim_linearization]``).
"""

from __future__ import annotations

import math

from rq4verify.vocabulary import MODE_QUANTITIES

from ..linearization import compare_modes
from .checks import Check, absolute_check, not_judged_check, relative_check, within
from .tolerances import Tolerances

__all__ = ["trim_checks", "mode_checks", "linearization_checks", "closed_loop_mode_checks",
           "identified_checks", "bias_checks", "jsbsim_linearization_checks", "IDENTIFIED_RULES",
           "JSBSIM_LINEARIZATION_UNITS"]

#: The identified-mode rules: (quantity, error of the ModeMatch, tolerance of ``[modes]``, unit,
#: scale), for a complex pair and for a real root. Relative errors are shown in %.
IDENTIFIED_RULES = {
    "pair": (("wn_rad_s", "omega_error_rel", "omega_rel", "%", 100.0),
             ("zeta", "zeta_error", "zeta_abs", "-", 1.0)),
    "real": (("tau_s", "tau_error_rel", "roll_tau_rel", "%", 100.0),),
}


#: Per modal quantity of :func:`jsbsim_linearization_checks`: (unit, scale) of the record (relative
#: differences in %).
JSBSIM_LINEARIZATION_UNITS = {"wn_rad_s": ("%", 100.0), "zeta": ("-", 1.0), "tau_s": ("%", 100.0)}


def trim_checks(analytic_trim, jsbsim_trim, tol: Tolerances, stage: str = "trim") -> list[Check]:
    """JSBSim's FGTrim against the analytic level trim: alpha, elevator [deg], thrust [%] (``[trim]``)."""
    a, j = analytic_trim, jsbsim_trim
    t = tol.trim
    note = "JSBSim FGTrim vs analytic level trim"
    return [
        absolute_check("trim.alpha_deg", stage, j.alpha_deg, a.alpha_deg, t.angle_deg, "deg", note),
        absolute_check("trim.elevator_deg", stage, j.elevator_deg, a.elevator_deg, t.angle_deg,
                       "deg", note),
        relative_check("trim.thrust_N", stage, j.thrust_N, a.thrust_N, t.thrust_pct, note),
    ]


def mode_checks(analytic, jsbsim, tol: Tolerances, stage: str = "linearization", label: str = "") -> list[Check]:
    """Mode-by-mode relative checks of two :class:`rq4verify.linear.modes.Modes`
    (``[linearization] mode_rtol``, in its order). A quantity missing on both sides is not judged
    (nothing to compare: neither model has such a mode); on one side, it fails."""
    rtol = tol.linearization.mode_rtol
    checks = []
    for d in compare_modes(analytic, jsbsim, list(rtol)):
        r = rtol[d.mode, d.quantity]
        name = f"modes{label}.{d.mode}.{d.quantity}"
        note = "JSBSim linearization vs analytic model at the same trim"
        if d.analytic is None and d.jsbsim is None:
            checks.append(not_judged_check(
                name, stage, "%", f"neither model has a {d.mode.replace('_', ' ')} mode with a "
                f"{d.quantity} at this condition (its roots are of another kind): nothing to compare",
                tolerance=r * 100.0, note=note))
            continue
        if d.rel_diff is None:
            checks.append(Check(name=name, stage=stage, value=None, tolerance=r * 100.0, unit="%",
                                passed=False, reference=d.analytic, measured=d.jsbsim, note=note))
            continue
        checks.append(Check(name=name, stage=stage, value=abs(d.rel_diff) * 100.0, tolerance=r * 100.0, unit="%",
                            passed=bool(abs(d.rel_diff) <= r), reference=d.analytic, measured=d.jsbsim,
                            note=note))
    return checks


def linearization_checks(comparison, tol: Tolerances, stage: str = "linearization") -> list[Check]:
    """:func:`mode_checks` of a linearization comparison, both model pairs.

    Parameters
    ----------
    comparison : LinearizationComparison
        JSBSim's linearization against the analytic model at JSBSim's trim
        (:func:`~rq4verify.compare.linearization.compare_linearization`).
    tol : Tolerances
        ``[linearization] mode_rtol`` and the mode rules.
    stage : str
        The stage the checks are filed under.

    Returns
    -------
    list of Check
        The constant-density models' checks, then the altitude-coupled ones
        (``modes_altitude_coupled.*``); every planned check, judged or not.
    """
    return (mode_checks(comparison.analytic_modes, comparison.jsbsim_modes, tol, stage)
            + mode_checks(comparison.analytic_modes_altitude, comparison.jsbsim_modes_altitude, tol, stage,
                          label="_altitude_coupled"))


def _value(mode, q: str):
    if mode is None:
        return None
    v = getattr(mode, q)
    return None if v is None or not math.isfinite(v) else float(v)


def closed_loop_mode_checks(reference, other, tol: Tolerances, stage: str, label: str) -> list[Check]:
    """Every mode quantity of ``other`` against ``reference`` (relative, ``[sas]
    closed_loop_mode_rtol``; the spiral at the open-loop linearization's spiral tolerance, a
    near-cancellation root)."""
    out = []
    rtol = tol.sas.closed_loop_mode_rtol
    spiral_rtol = tol.linearization.mode_rtol.get(("spiral", "tau_s"), rtol)
    for mode, qs in MODE_QUANTITIES.items():
        r, o = getattr(reference, mode), getattr(other, mode)
        for q in qs:
            name = f"sas.{label}.{mode}.{q}"
            vr, vo = _value(r, q), _value(o, q)
            t = spiral_rtol if mode == "spiral" else rtol
            if vr is None and vo is None:
                out.append(not_judged_check(
                    name, stage, "%", f"neither closed loop has a {mode.replace('_', ' ')} mode with "
                    f"a {q} (its roots are of another kind): nothing to compare", tolerance=100 * t))
                continue
            if vr is None or vo is None:
                out.append(Check(name, stage, None, 100 * t, "%", False, reference=vr, measured=vo,
                                 note=f"{mode} is {'oscillatory' if q != 'tau_s' else 'real'} on one side only"))
                continue
            out.append(relative_check(name, stage, vo, vr, 100 * t,
                                      note=f"{label} vs the analytic closed loop"
                                           + (" (spiral: the open-loop spiral tolerance)" if mode == "spiral"
                                              else "")))
    return out


def identified_checks(matches: dict, tol: Tolerances, *, prefix: str = "identified", stage: str = "time_domain",
                      note=None) -> list[Check]:
    """Checks of ERA-identified modes against their reference eigenvalues (:data:`IDENTIFIED_RULES`).

    ``matches``: ``{name: ModeMatch}``; checks are named ``<prefix>.<mode>.<quantity>``;
    ``note(match)`` says what was flown (default: the experiment and the step).
    """
    ti = tol.identification
    checks = []
    for m in matches.values():
        why = (note(m) if note is not None else
               f"ERA fit of the free response after the {m.experiment}; JSBSim dt {m.dt_s:.5f} s; "
               f"vs the linear eigenvalue")
        kind = "pair" if m.omega_error_rel is not None else "real" if m.tau_error_rel is not None else None
        for q, err, limit, unit, scale in IDENTIFIED_RULES.get(kind, ()):
            checks.append(within(f"{prefix}.{m.name}.{q}", stage, getattr(m, err), getattr(ti, limit), unit,
                                 scale=scale, reference=getattr(m.linear, q), measured=getattr(m.identified, q),
                                 note=why))
    return checks


def bias_checks(bias: dict, tol: Tolerances) -> list[Check]:
    """The identified bias of JSBSim's default integrators against the companion model's prediction.

    ``bias``: ``{mode: (ModeMatch, predicted Mode, where)}`` (the match taken near the predicted
    root; ``where`` what was flown). A pair: identified zeta - predicted zeta within ``[modes]
    euler_prediction_zeta_abs``; a real root: identified tau / predicted tau - 1 within
    ``euler_prediction_tau_rel``.
    """
    ti = tol.identification
    checks = []
    for mode, (m, pred, where) in bias.items():
        lin = m.linear
        if lin.wn_rad_s is not None:
            checks.append(within(f"integrator_bias.{mode}.zeta", "time_domain", m.identified.zeta - pred.zeta,
                                 ti.euler_prediction_zeta_abs, "-", reference=pred.zeta, measured=m.identified.zeta,
                                 note=f"{where}; bias vs the linear zeta {lin.zeta:.4f}: identified "
                                      f"{m.identified.zeta - lin.zeta:+.5f}, predicted {pred.zeta - lin.zeta:+.5f}"))
        else:
            checks.append(within(f"integrator_bias.{mode}.tau_s", "time_domain", m.identified.tau_s / pred.tau_s - 1.0,
                                 ti.euler_prediction_tau_rel, "%", scale=100.0, reference=pred.tau_s,
                                 measured=m.identified.tau_s,
                                 note=f"{where}; bias vs the linear tau {lin.tau_s:.4f} s: identified "
                                      f"{100 * (m.identified.tau_s / lin.tau_s - 1):+.3f} %, predicted "
                                      f"{100 * (pred.tau_s / lin.tau_s - 1):+.3f} %"))
    return checks


def jsbsim_linearization_checks(comparison, tol: Tolerances) -> list[Check]:
    """The extraction's modes against FGLinearization, one check per planned modal quantity
    (:data:`~rq4verify.vocabulary.MODE_QUANTITIES`: omega and zeta of the oscillatory modes, tau of
    the real ones) of a :class:`~rq4verify.compare.jsbsim_linearization.JsbsimLinearizationComparison`:
    relative in omega and tau, absolute in zeta, within ``[jsbsim_linearization]`` (its
    ``dynamic_fcs_*`` values for an FCS with state). The plan depends on the mode names only: a
    quantity neither model has (e.g. the short period of a relaxed-stability airframe whose pitch
    roots are real) is not judged, with that reason, never passed; on one side only, it fails."""
    limits = tol.jsbsim_linearization.mode_tolerances(comparison.dynamic_fcs)
    by = {(a.mode, a.quantity): a for a in comparison.agreement}
    out = []
    for mode, quantities in MODE_QUANTITIES.items():
        for q in quantities:
            unit, scale = JSBSIM_LINEARIZATION_UNITS[q]
            name = f"jsbsim_linearization.{mode}.{q}"
            base = f"{comparison.model}: extraction (+FCS) vs FGLinearization ({comparison.tolerance_class})"
            a = by.get((mode, q))
            if a is None or (a.extraction is None and a.fglinearization is None):
                out.append(not_judged_check(
                    name, "jsbsim_linearization", unit,
                    f"neither model has a {mode.replace('_', ' ')} mode with a {q} at this trim (its roots "
                    f"are of another kind): nothing to compare", tolerance=scale * limits[q], note=base))
                continue
            note = base + (f"; measured cause: {a.cause}" if a.cause else "")
            out.append(within(name, "jsbsim_linearization", a.error, limits[q], unit, scale=scale,
                              reference=a.fglinearization, measured=a.extraction, note=note))
    return out
