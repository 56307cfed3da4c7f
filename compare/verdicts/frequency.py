"""Frequency-domain verdicts: Bode magnitude and phase, Bode-fit modes, broken-loop margins.

* :func:`band_rules` -- which lines of an estimate are compared (``[frequency]``: coherence,
  dynamic range, the integration-error and estimate-error shares of the tolerances);
* :func:`bode_checks` -- a channel's largest magnitude and phase error over its compared band
  (``[frequency] magnitude_db``, ``phase_deg``) and the modes its Bode fit finds (``fit_wn_pct``,
  ``fit_zeta_abs``, ``fit_tau_pct``);
* :func:`broken_loop_checks` -- a SAS loop's L(j omega), margins and crossovers (``[sas]``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..frequency.broken_loop import crossover_pairs, merge_close
from ..frequency.validation import BandRules
from .checks import Check, not_judged_check, within
from .tolerances import Tolerances

__all__ = ["band_rules", "bode_checks", "broken_loop_checks", "FIT_RULES"]

#: The Bode-fit mode rules: (quantity, error key of the fitted mode, tolerance of ``[frequency]``,
#: unit), for a complex pair and for a real root (errors already in % where relative).
FIT_RULES = {"pair": (("wn_rad_s", "wn_error_pct", "fit_wn_pct", "%"), ("zeta", "zeta_error", "fit_zeta_abs", "-")),
             "real": (("tau_s", "tau_error_pct", "fit_tau_pct", "%"),)}


def band_rules(tol: Tolerances, settings=None) -> BandRules:
    """The :class:`~rq4verify.compare.frequency.validation.BandRules` of ``[frequency]``; a
    :class:`~rq4verify.compare.frequency.validation.SweepSettings` may set its own
    ``coherence_min`` and ``coherence_band`` (``rq4-verify bode --coherence-min``)."""
    ft = tol.frequency
    lim_db, lim_deg = ft.integration_limits()
    est_db, est_deg = ft.estimate_limits()
    rules = BandRules(coherence_min=ft.coherence_min, coherence_band=ft.coherence_band,
                      dynamic_range_db=ft.dynamic_range_db, integration_limit_db=lim_db,
                      integration_limit_deg=lim_deg, estimate_limit_db=est_db, estimate_limit_deg=est_deg,
                      cancellation_rel=ft.fit_cancellation_rel)
    if settings is not None:
        rules = dataclasses.replace(rules, **{k: getattr(settings, k) for k in ("coherence_min", "coherence_band")
                                              if getattr(settings, k) is not None})
    return rules


def bode_checks(name: str, ch, tol: Tolerances) -> list[Check]:
    """Magnitude/phase over the coherent band and the fitted modes of one channel (``[frequency]``)."""
    ft = tol.frequency
    key = name.replace("/", "_")
    band = ch.band_rad_s
    where = (f"over {band[0]:.3g}-{band[1]:.3g} rad/s (gamma^2 >= {ft.coherence_band:g}, linear magnitude "
             f"within {ft.dynamic_range_db:g} dB of its peak) vs the "
             f"{ch.reference.replace('_', '-')} linear model") if band else "no coherent band"
    ie = ch.integration_error
    if ie and band:
        where += (f"; estimated integration error ({ie['integrators']} at "
                  f"{', '.join(f'1/{1 / dt:.0f}' for dt in ie['dt_s'])} s, companion model) "
                  f"<= {ie['max_mag_db']:.2g} dB, {ie['max_phase_deg']:.2g} deg over the band "
                  f"(largest at {ie['at_omega_rad_s']:.3g} rad/s; lines above "
                  f"{ie['limit_db']:g} dB or {ie['limit_deg']:g} deg dropped: {ie['n_dropped']})")
    ee = getattr(ch, "estimate_error", None)
    if ee and band:
        where += (f"; estimate random error (Bendat & Piersol) <= {ee['max_mag_db']:.2g} dB, "
                  f"{ee['max_phase_deg']:.2g} deg over the band (lines above {ee['limit_db']:g} dB or "
                  f"{ee['limit_deg']:g} deg dropped: {ee['n_dropped']})")
    no_band = ("no compared band: no run of lines with gamma^2 >= "
               f"{ft.coherence_band:g} within {ft.dynamic_range_db:g} dB of the channel's linear peak")
    checks = []
    for what, value, limit, unit in (("max_mag_error_db", ch.max_mag_error_db, ft.magnitude_db, "dB"),
                                     ("max_phase_error_deg", ch.max_phase_error_deg, ft.phase_deg, "deg")):
        if value is None:
            checks.append(not_judged_check(f"bode.{key}.{what}", "frequency", unit, no_band,
                                           tolerance=limit, note=where))
        else:
            checks.append(within(f"bode.{key}.{what}", "frequency", value, limit, unit, note=where))
    model_band = getattr(ch, "model_band_rad_s", None) or band
    for mode, d in ch.fitted_modes.items():
        if mode == "spiral" or d["fitted"].get("cancelled"):
            continue   # not a fitted-mode criterion; or cancelled by a zero in the model's structure
        # the phugoid is checked like the short period: the elevator fits take the altitude-coupled
        # structure (the height root held below the band), so the fit sees the phugoid the run flies
        lin = d["linear"]
        w_mode = lin.get("wn_rad_s") or (1.0 / abs(lin["tau_s"]) if lin.get("tau_s") else None)
        if model_band is None or w_mode is None or not model_band[0] <= w_mode <= model_band[1]:
            continue   # the model's own band (never the measured coherence) leaves it out: not planned
        note = (f"{name} Bode fit (CIFER-style cost {ch.fit.cost:.2f}, the "
                f"{ch.reference.replace('_', '-')} model's structure) vs its linear eigenvalue")
        rules = FIT_RULES["pair" if "wn_error_pct" in d else "real"]
        if band is None or d["fitted"].get("fixed") or not band[0] <= w_mode <= band[1]:
            why = (f"the mode at {w_mode:.3g} rad/s lies outside the compared band "
                   + (f"{band[0]:.3g}-{band[1]:.3g} rad/s" if band else "(none)")
                   + f" (gamma^2 >= {ft.coherence_band:g}): the fit holds it at the model's value")
            checks += [not_judged_check(f"bode_fit.{key}.{mode}.{q}", "frequency", unit, why,
                                        tolerance=getattr(ft, limit), note=note)
                       for q, _err, limit, unit in rules]
            continue
        for q, err, limit, unit in rules:
            checks.append(within(f"bode_fit.{key}.{mode}.{q}", "frequency", d[err], getattr(ft, limit), unit,
                                 reference=d["linear"][q], measured=d["fitted"][q], note=note))
    return checks


def broken_loop_checks(res, tol: Tolerances) -> list[Check]:
    """Frequency-response and margin checks of one loop
    (:class:`~rq4verify.compare.frequency.broken_loop.BrokenLoopResult`, ``[sas]`` tolerances)."""
    st = tol.sas
    stage = "sas_frequency"
    pre = f"sas.{res.loop}.loop"
    out = []
    sel = res.in_band
    if not sel.any():
        why = f"no line of the broken-loop estimate with gamma^2 >= {res.coherence_band:g}"
        return [not_judged_check(f"{pre}.magnitude_db", stage, "dB", why, tolerance=st.magnitude_db),
                not_judged_check(f"{pre}.phase_deg", stage, "deg", why, tolerance=st.phase_deg)]
    dm = float(np.max(np.abs(res.magnitude_error_db[sel])))
    dp = float(np.max(np.abs(res.phase_error_deg[sel])))
    band = f"{res.band_rad_s[0]:.3g}-{res.band_rad_s[1]:.3g} rad/s"
    out.append(within(f"{pre}.magnitude_db", stage, dm, st.magnitude_db, "dB",
                      note=f"max |measured/linear| over {int(sel.sum())} lines, {band} (gamma^2 >= "
                           f"{res.coherence_band:g}); loop delay {res.loop_delay_s * 1e3:.3g} ms"))
    out.append(within(f"{pre}.phase_deg", stage, dp, st.phase_deg, "deg",
                      note="max |phase(measured/linear)| over the same lines"))
    mm, ml = res.margins_measured, res.margins_linear_lines
    for kind, unit, tol_v, what in (("gain", "deg", st.phase_margin_deg, "phase margin"),
                                    ("phase", "dB", st.gain_margin_db, "gain margin")):
        a = merge_close([c for c in mm.crossovers if c.kind == kind], st.crossover_rel)
        b = merge_close([c for c in ml.crossovers if c.kind == kind], st.crossover_rel)
        pairs = crossover_pairs(a, b)
        name = f"{pre}.{'phase_margin' if kind == 'gain' else 'gain_margin'}"
        if pairs is None:
            out.append(Check(f"{name}.count", stage, float(len(a)), float(len(b)), "", False,
                             note=f"{len(a)} {kind} crossovers measured, {len(b)} in the linear loop "
                                  f"over {band}"))
            continue
        if not pairs:
            out.append(Check(f"{name}", stage, 0.0, tol_v, unit, True,
                             note=f"no {kind} crossover in {band} on either side ({what} not defined "
                                  f"there)"))
            continue
        for i, (cm, cl) in enumerate(pairs, start=1):
            out.append(within(f"{name}.{i}", stage, cm.margin - cl.margin, tol_v, unit, reference=cl.margin,
                              measured=cm.margin,
                              note=f"{what} at crossover {i} ({cl.omega_rad_s:.4g} rad/s linear, "
                                   f"{cm.omega_rad_s:.4g} measured), both from the lines"))
            out.append(within(f"{pre}.{kind}_crossover.{i}.omega", stage, cm.omega_rad_s / cl.omega_rad_s - 1.0,
                              st.crossover_rel, "%", scale=100.0, reference=cl.omega_rad_s,
                              measured=cm.omega_rad_s, note=f"{kind} crossover frequency [rad/s]"))
    return out
