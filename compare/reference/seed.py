"""Re-computation of the seed report's Tables 4.1-5.16, value by value, with verdicts.

The seed report ("Analisis de Funciones de Transferencia en Open-Loop ... RPAS
Global Hawk", UPM ETSIAE, Grupo 04, 2021) prints the factored transfer
functions, modal Bode magnitudes, asymptotic Bode tables and step/ramp metrics
of eight functions. Its values are transcribed, as printed, in
``compare/data/seed_tables.toml``; :func:`seed_checks` recomputes each at the
seed condition (10,000 ft = 3048 m, 320 kt TAS, ISA density 0.9048 kg/m^3)
with :func:`rq4verify.linear.model.reference_model` (the report's construction: the
data's C_L, C_D and alpha_ref taken as the trim) and gives a verdict:

``match``
    within the printed precision: half a unit of the last printed significant
    digit (a trailing zero of an integer of four or more digits, "19730",
    "4210", is not taken as significant; "~" values are good to one unit).
``erratum``
    the report is wrong and the note gives the verified explanation with our
    number (``value`` is then our value of the quantity the table claims).
``mismatch``
    unexplained; the note records the investigation.

Conventions used in the comparison
----------------------------------
* Report units: outputs in deg, deg/s or m/s per degree of input.
* Real roots as (tau s + 1), tau = -1/root [s]. Table 4.1 prints the u/de
  right-half-plane zero as tau_u = -0.29 in that form (our tau_s < 0); Tables
  5.5 and 5.9 write (-tau s + 1) with tau > 0, so there the printed value is
  compared with -tau_s.
* Bode magnitudes are |G(j omega)| [dB] at our modal frequencies.
* Asymptotic Bode tables: the slope [dB/dec] and phase [deg] of the whole
  function just below / above each break (:func:`rq4verify.linear.frequency.asymptote_table`);
  phases are compared modulo 360 deg; the gain rows are 20 log10 |K| [dB].
* Steps are unit steps; the "ramp" is the report's unit ramp saturated at
  10 s. The report's "peak" of a response that approaches its steady value
  from the opposite side (non-minimum phase: r/da, beta/dr) is that initial
  opposite extreme. Settling time: last exit from the band 2 % of |y_st|
  (this reproduces all six longitudinal t_s with non-zero steady value).
"""

from __future__ import annotations

import dataclasses
import math

from rq4verify.linear import default_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.frequency import magnitude_db

from ..verdicts.tolerances import Tolerances, default_tolerances
from .asymptotes import check_asymptote
from .responses import check_response
from .tables import SeedEntry, load_seed_findings, load_seed_tables
from .verdicts import VERDICTS, SeedCheck, SeedContext, evalfr_db, printed_cell, sci, verdict

__all__ = ["SeedCheck", "seed_checks", "verdict_counts"]


def _zero_factors(f, kind):
    return [x for x in f.factors if x.role == "zero" and x.kind == kind]


def _check_factor(ctx: SeedContext, e: SeedEntry) -> SeedCheck:
    f = ctx.factored(e.function)
    q = e.quantity
    real = sorted(_zero_factors(f, "real"), key=lambda x: -abs(x.tau_s))
    pair = _zero_factors(f, "complex")
    note = ""
    if q == "K":
        ours, note = f.gain, f"static gain of {f.name}" + (
            " without its origin zero (= phi/da static gain)" if f.origin_order else "")
    elif q.startswith("tau"):
        idx = {"tau_theta2": 1, "tau_r2": 1, "tau_beta2": 1, "tau_r3": 2, "tau_beta3": 2}.get(q, 0)
        x = real[idx]
        ours = x.tau_s
        if x.nonminimum_phase and e.value > 0:
            # (-tau s + 1) form of eqs. 5.2/5.3: compare tau with -tau_s
            ours = -x.tau_s
            note = (f"right-half-plane zero at s = +{1 / abs(x.tau_s):.4g} 1/s, printed in the "
                    f"(-tau s + 1) form; compared with -tau_s")
        elif x.nonminimum_phase:
            note = (f"right-half-plane zero at s = +{1 / abs(x.tau_s):.4g} 1/s, printed negative "
                    f"in the (tau s + 1) form, as our tau_s")
    elif q.startswith("omega") or q.startswith("zeta"):
        ours = pair[0].wn_rad_s if q.startswith("omega") else pair[0].zeta
    else:
        raise KeyError(q)
    if e.table == "4.1" and q in ("omega_u", "zeta_u"):
        other = magnitude_db(ctx.tf(e.function), ctx.modes.short_period.wn_rad_s)
        w_u, z_u = printed_cell("4.1", "omega_u"), printed_cell("4.1", "zeta_u")
        g_sp = printed_cell("4.2", "mag_at_omega_SP_dB", e.function)
        return SeedCheck(e.table, q, e.printed, ours, e.unit, "erratum",
                         f"ERRATUM: the u/de numerator complex pair is omega_u = {pair[0].wn_rad_s:.3f} "
                         f"rad/s, xi_u = {pair[0].zeta:.3f}, not {w_u} / {z_u}; Table 4.2 was computed with "
                         f"the correct pair (our |G(j omega_SP)| = {other:.2f} dB, printed {g_sp} dB; "
                         f"a pair at {w_u} rad/s, xi {z_u} would put a notch near {w_u} rad/s instead).")
    res = verdict(ctx, e, ours, note)
    if res.verdict == "mismatch" and q == "tau_alpha":
        found = load_seed_findings()["tau_alpha"]
        res = dataclasses.replace(res, note=res.note + (
            f"; the print needs the zero at {1 / e.value:.0f} rad/s, ours is at {1 / ours:.1f} "
            f"rad/s. Dropping C_Lq from the model gives tau_alpha = {found['without_CLq_s']} s "
            f"(omega_alpha, xi_alpha and theta/de unchanged at printed precision), so the report may "
            f"have left C_Zq out of the alpha numerator; truncating {sci(ours, 4)} to {e.printed} "
            f"also fits, but the report rounds elsewhere (xi_DR {ctx.modes.dutch_roll.zeta:.4f} -> "
            f"{printed_cell('5.1', 'zeta_DR')}). Unconfirmed"))
    return res


def _check_mode(ctx: SeedContext, e: SeedEntry) -> SeedCheck:
    m = ctx.modes
    ours = {"omega_SP": m.short_period.wn_rad_s, "zeta_SP": m.short_period.zeta,
            "omega_P": m.phugoid.wn_rad_s, "zeta_P": m.phugoid.zeta,
            "tau_S": m.spiral.tau_s, "tau_R": m.roll.tau_s,
            "omega_DR": m.dutch_roll.wn_rad_s, "zeta_DR": m.dutch_roll.zeta}[e.quantity]
    note = ""
    if e.quantity == "tau_S":
        # Physics: lambda_S ~ (Cl_beta Cn_r - Cn_beta Cl_r), a small difference of two
        # products of 3-decimal data, so tau_S carries no more than the digits the data
        # fix; the printed 4 digits are compared anyway.
        lat = ctx.aircraft.lateral
        a, b = lat.Cl_beta * lat.Cn_r, lat.Cn_beta * lat.Cl_r
        note = (f"spiral: lambda ~ Cl_beta Cn_r - Cn_beta Cl_r = {sci(a, 3)} - {sci(b, 3)}, a "
                f"{100 * abs(a - b) / abs(a):.0f} % difference, so tau_S is very sensitive to the "
                f"model's details")
    return verdict(ctx, e, ours, note)


def _check_magnitude(ctx: SeedContext, e: SeedEntry) -> SeedCheck:
    tf = ctx.tf(e.function)
    m = ctx.modes
    q = e.quantity
    if q in ("mag_at_omega_P_dB", "mag_at_omega_SP_dB", "mag_at_omega_DR_dB"):
        w = {"mag_at_omega_P_dB": m.phugoid.wn_rad_s, "mag_at_omega_SP_dB": m.short_period.wn_rad_s,
             "mag_at_omega_DR_dB": m.dutch_roll.wn_rad_s}[q]
        ours = magnitude_db(tf, w)
        return verdict(ctx, e, ours, f"|G(j omega)| at omega = {w:.4g} rad/s")
    tau_R, tau_S = ctx.lateral_tau_R_s, ctx.lateral_tau_S_s
    if q == "mag_at_inv_tau_S_dB":
        ours = magnitude_db(tf, 1.0 / tau_S)
        at_tau = magnitude_db(tf, tau_S)
        tau_S_printed = printed_cell("5.1", "tau_S")
        at_printed = magnitude_db(tf, float(tau_S_printed))
        s_real = evalfr_db(tf, tau_S)
        ok = (min(abs(at_tau - e.value), abs(at_printed - e.value))
              <= load_seed_findings()["magnitude_readings"]["tau_S_as_frequency_db"])
        why = (f"the printed value is |G| at omega = tau_S (as if tau_S [s] were a frequency), not "
               f"at 1/tau_S: our |G(j tau_S)| = {at_tau:.2f} dB at tau_S = {tau_S:.0f} s and "
               f"{at_printed:.2f} dB at the printed tau_S = {tau_S_printed} (printed {e.printed}; at the "
               f"real point s = tau_S, {s_real:.2f} dB: the same at this frequency). Our "
               f"|G(j/tau_S)| = {ours:.2f} dB.")
        if ok:
            return SeedCheck(e.table, q, e.printed, ours, e.unit, "erratum", f"ERRATUM: {why}")
        return SeedCheck(e.table, q, e.printed, ours, e.unit, "mismatch", why)
    if q == "mag_at_inv_tau_R_dB":
        ours = magnitude_db(tf, 1.0 / tau_R)
        cands = {
            "j/tau_R": ours, "j tau_R": magnitude_db(tf, tau_R),
            "j/(2 pi tau_R)": magnitude_db(tf, 1.0 / (2 * math.pi * tau_R)),
            "j 2pi/tau_R": magnitude_db(tf, 2 * math.pi / tau_R),
            "s = 1/tau_R (real)": evalfr_db(tf, 1.0 / tau_R),
        }
        s_real = evalfr_db(tf, tau_R)
        tau_R_printed = printed_cell("5.1", "tau_R")
        s_real_printed = evalfr_db(tf, float(tau_R_printed))
        tried = ", ".join(f"{k}: {v:.2f}" for k, v in cands.items())
        why = (f"the printed value is |G(s)| evaluated at the real point s = tau_R = {tau_R:.4f} "
               f"(as MATLAB evalfr(G, tauR) gives), neither at omega = 1/tau_R nor on the jw axis: "
               f"our |G(tau_R)| = {s_real:.3f} dB ({s_real_printed:.3f} dB at the printed "
               f"tau_R = {tau_R_printed} s), printed {e.printed}. Our |G(j/tau_R)| = {ours:.2f} dB. "
               f"Other readings tried [dB]: {tried}. The same slip explains the 1/tau_S column "
               f"(s = tau_S, where |G(s)| = |G(j tau_S)|).")
        # the explanation holds if either tau_R reproduces the print (seed_findings.toml)
        if (min(abs(s_real - e.value), abs(s_real_printed - e.value))
                <= load_seed_findings()["magnitude_readings"]["tau_R_real_point_db"]):
            return SeedCheck(e.table, q, e.printed, ours, e.unit, "erratum", f"ERRATUM: {why}")
        return SeedCheck(e.table, q, e.printed, ours, e.unit, "mismatch", why)
    raise KeyError(q)


def seed_checks(aircraft=None, condition: FlightCondition | None = None, model: str = "reference", *,
                tolerances: Tolerances | None = None) -> list[SeedCheck]:
    """Every value of Tables 4.1-5.16 recomputed at the seed condition, with a verdict.

    Parameters
    ----------
    aircraft : AircraftData, optional
        Default: the embedded RQ-4A.
    condition : FlightCondition, optional
        Default: the data file's ``seed`` condition (3048 m, 320 kt TAS, ISA).
    model : {"reference", "trim"}
        ``reference``: :func:`rq4verify.linear.model.reference_model` (the report's
        construction); ``trim``: :func:`rq4verify.linear.model.build_linear_model`.
    tolerances : Tolerances, optional
        ``[seed_report] value_rel`` of the match rule (default: the packaged tolerances).

    Returns
    -------
    list of SeedCheck
        In table order; cells printed "-" are skipped.
    """
    if model not in ("reference", "trim"):
        raise ValueError("model must be 'reference' or 'trim'")
    aircraft = aircraft or default_aircraft()
    condition = condition or FlightCondition.named(aircraft, "seed")
    ctx = SeedContext(aircraft, condition, model, tolerances or default_tolerances())
    entries = load_seed_tables()
    out = []
    for e in entries:
        if not e.given:
            continue
        if e.kind == "tf_factor":
            out.append(_check_factor(ctx, e))
        elif e.kind == "mode":
            out.append(_check_mode(ctx, e))
        elif e.kind == "bode_magnitude":
            out.append(_check_magnitude(ctx, e))
        elif e.kind == "bode_asymptote":
            out.append(check_asymptote(ctx, e, entries))
        elif e.kind in ("step", "ramp"):
            out.append(check_response(ctx, e, entries))
        else:
            raise ValueError(f"unknown kind {e.kind!r} in seed_tables.toml")
    return out


def verdict_counts(checks) -> dict[str, int]:
    """{verdict: count} over ``checks``."""
    return {v: sum(c.verdict == v for c in checks) for v in VERDICTS}
