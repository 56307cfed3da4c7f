"""The report's asymptotic Bode tables (4.3, 4.8, 4.12, 4.17) against the whole-function asymptotes.

Slopes [dB/dec] and phases [deg] of the whole function just below / above each
break (:func:`rq4verify.linear.frequency.asymptote_table`); phases compared
modulo 360 deg; the gain rows are 20 log10 |K| [dB]. Where the report's rows do
not follow from the factors, the note says which rule it broke (a factor's own
slope, the report's own wrong factors, or an inconsistent table).
"""

from __future__ import annotations

import math

import numpy as np

from rq4verify.linear.frequency import asymptote_table
from rq4verify.linear.transfer import Factor, FactoredTF

from .tables import SeedEntry, load_seed_findings
from .verdicts import SeedCheck, SeedContext, printed_cell, verdict

__all__ = ["check_asymptote"]


def _report_factored(entries, function):
    """The report's own factored TF, from its printed Table 4.x factors (for error diagnosis)."""
    modes = {e.quantity: e.value for e in entries if e.table == "4.1" and e.kind == "mode"}
    fac = []
    if function in ("theta/elevator", "q/elevator"):
        t4 = {e.quantity: e.value for e in entries if e.table == "4.11"}
        gain = t4["K"]
        for key in ("tau_theta1", "tau_theta2"):
            fac.append(Factor("zero", "real", complex(-1 / t4[key]), tau_s=t4[key]))
        origin = 1 if function == "q/elevator" else 0
    else:
        tab = {"u/elevator": "4.1", "alpha/elevator": "4.6"}[function]
        t = {e.quantity: e.value for e in entries if e.table == tab}
        suffix = "u" if tab == "4.1" else "alpha"
        gain = t["K"]
        tau = t[f"tau_{suffix}"]
        fac.append(Factor("zero", "real", complex(-1 / tau), tau_s=tau, nonminimum_phase=tau < 0))
        wn, z = t[f"omega_{suffix}"], t[f"zeta_{suffix}"]
        fac.append(Factor("zero", "complex", complex(-z * wn, wn * math.sqrt(1 - z * z)),
                          wn_rad_s=wn, zeta=z))
        origin = 0
    for wn, z in ((modes["omega_P"], modes["zeta_P"]), (modes["omega_SP"], modes["zeta_SP"])):
        fac.append(Factor("pole", "complex", complex(-z * wn, wn * math.sqrt(1 - z * z)),
                          wn_rad_s=wn, zeta=z))
    origin_f = [Factor("zero", "origin", 0j)] * origin
    return FactoredTF(function, gain, "", origin, np.array([]), np.array([]), tuple(origin_f + fac))


def _row_for(rows, f, key):
    """Our asymptote row for the report's row key (factor identity, not position)."""
    def pick(role, kind, order=0):
        sel = sorted((x for x in f.factors if x.role == role and x.kind == kind),
                     key=lambda x: x.break_frequency_rad_s)
        return sel[order] if order < len(sel) else None
    x = {"phugoid": lambda: pick("pole", "complex", 0), "short_period": lambda: pick("pole", "complex", 1),
         "zero_pair": lambda: pick("zero", "complex"), "zero_real": lambda: pick("zero", "real"),
         "zero_real_1": lambda: pick("zero", "real", 0), "zero_real_2": lambda: pick("zero", "real", 1)}[key]()
    for r in rows:
        if abs(r.break_rad_s - x.break_frequency_rad_s) <= 1e-9 * x.break_frequency_rad_s \
                and r.factor.startswith(x.role):
            return r, x
    raise LookupError(key)


def _phase_equal(a: float, b: float) -> bool:
    return abs(((a - b) + 180.0) % 360.0 - 180.0) < 1e-6


def check_asymptote(ctx: SeedContext, e: SeedEntry, entries) -> SeedCheck:
    f = ctx.factored(e.function)
    gain_db, rows = asymptote_table(f)
    key, *rest = e.quantity.split(".")
    what = rest[-1]
    side = rest[0] if len(rest) == 2 else None
    rep_gain_db, rep_rows = asymptote_table(_report_factored(entries, e.function))
    k_phase = 90.0 * f.origin_order + (-180.0 if f.gain < 0 else 0.0)
    if key in ("K", "origin_zero"):
        if what == "break_rad_s":
            return verdict(ctx, e, 0.0, "origin root")
        if what == "gain_dB" and key == "K":
            return verdict(ctx, e, gain_db, "20 log10 |K|")
        if what == "gain_dB":  # "~ -37 dB": the level of the K s branch on the plot's first decade
            w0 = load_seed_findings()["asymptote_origin_zero"]["omega_rad_s"]
            ours = gain_db + 20.0 * math.log10(w0)
            return verdict(ctx, e, ours, f"low-frequency asymptote 20 log10(|K| omega) at omega = {w0:g} rad/s "
                                     f"(the report gives no frequency; ours crosses {e.value:g} dB at "
                                     f"{10 ** ((e.value - gain_db) / 20):.4f} rad/s)")
        if what == "slope_dB_per_dec":   # origin zero, above its break 0: the initial slope
            ours = 20.0 * f.origin_order
            return _asymverdict(e, ours, f"the whole-function asymptote just above omega_b = 0 "
                                          f"(origin zero, up to the first break at "
                                          f"{rows[0].break_rad_s:.3g} rad/s)", own=20.0)
        ours = k_phase
        note = ("phase of K" + (" s" if f.origin_order else "") + f" (K = {f.gain:.3g}"
                + (", -180 deg for its sign" if f.gain < 0 else "") + ")")
        if _phase_equal(ours, e.value):
            return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "match", note)
        return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "erratum",
                         f"ERRATUM: K = {f.gain:.3g} < 0 contributes -180 deg: the function's "
                         f"low-frequency phase is {ours:.0f} deg, printed {e.printed} (the table's "
                         f"own next row starts from -180 deg)")
    row, x = _row_for(rows, f, key)
    try:
        rep_row, _ = _row_for(rep_rows, _report_factored(entries, e.function), key)
    except LookupError:
        rep_row = None
    if what == "slope_dB_per_dec":
        ours = row.slope_below_db_dec if side == "below" else row.slope_above_db_dec
        rep = None if rep_row is None else (rep_row.slope_below_db_dec if side == "below"
                                            else rep_row.slope_above_db_dec)
        own = (20.0 if x.kind == "real" else 40.0) * (1 if x.role == "zero" else -1)
    else:
        ours = row.phase_below_deg if side == "below" else row.phase_above_deg
        rep = None if rep_row is None else (rep_row.phase_below_deg if side == "below"
                                            else rep_row.phase_above_deg)
        own = None
    where = (f"whole-function asymptote just {side} omega_b = {row.break_rad_s:.4g} rad/s "
             f"({row.factor})")
    return _asymverdict(e, ours, where, own=own, report_own=rep, ordering=rows)


def _asymverdict(e, ours, where, own=None, report_own=None, ordering=None) -> SeedCheck:
    phase = e.unit == "deg"
    same = _phase_equal(ours, e.value) if phase else abs(ours - e.value) < 1e-9
    if same:
        extra = "" if ours == e.value else f" (= {ours:.0f} deg modulo 360)"
        return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "match", where + extra)
    if own is not None and abs(e.value - own) < 1e-9:
        why = f"the printed value is this factor's own slope ({own:+.0f} dB/dec), not the function's"
    elif report_own is not None and (_phase_equal(report_own, e.value) if phase
                                     else abs(report_own - e.value) < 1e-9):
        why = (f"the printed value follows from the report's own printed factors (Table 4.1's "
               f"wrong omega_u = {printed_cell('4.1', 'omega_u')} rad/s puts the zero pair below 1/tau_u "
               f"and omega_SP)")
    else:
        why = ("the table is internally inconsistent (a row's 'below' asymptote must equal the "
               "previous break's 'above' one)")
        if report_own is not None:
            why += f"; the report's own factors give {report_own:.0f}"
    order = ""
    if ordering:
        order = "; our breaks in order: " + ", ".join(f"{r.factor} {r.break_rad_s:.3g}" for r in ordering)
    return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "erratum",
                     f"ERRATUM: {where} is {ours:.0f} {e.unit}, printed {e.printed}: {why}{order}")
