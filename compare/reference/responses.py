"""The report's step and ramp tables recomputed exactly: peaks, overshoots, settling times.

Steps are unit steps; the "ramp" is the report's unit ramp saturated at 10 s.
Responses are evaluated exactly (partial fractions, :func:`response_at`), so a
printed (t_p, y_p) can be tested as a point of our response: a report that read
its extremes off a coarse time grid is told from one with a different model.
The report's "peak" of a response that approaches its steady value from the
opposite side (non-minimum phase: r/da, beta/dr) is that initial opposite
extreme. Settling time: last exit from the band 2 % of |y_st|.
"""

from __future__ import annotations

import dataclasses

import control as ct
import numpy as np

from rq4verify.linear.responses import response_metrics

from ..constants import REPORT_RAMP_TIME_S
from .tables import SeedEntry, load_seed_findings
from .verdicts import SeedCheck, SeedContext, close_printed, fmt, verdict

__all__ = ["response_at", "check_response"]


def _residues(tf: ct.TransferFunction):
    """Poles p, residues r of G(s)/s at p, and the feedthrough d (distinct poles)."""
    num = np.asarray(tf.num[0][0], float)
    den = np.asarray(tf.den[0][0], float)
    p = np.roots(den)
    r = np.polyval(num, p) / (p * np.polyval(np.polyder(den), p))
    d = num[0] / den[0] if len(num) == len(den) else 0.0
    return p, r, d


def response_at(tf: ct.TransferFunction, t_s, kind: str = "step",
                ramp_time_s: float = REPORT_RAMP_TIME_S) -> np.ndarray:
    """Exact unit-step or saturated-ramp response of ``tf`` at arbitrary times [s].

    Partial fractions, y = d + sum r_i (exp(p_i t) - 1), written with expm1 so
    that the cancellation between the spiral term and the static gain at small
    t (r/da: 4211 (1 - exp(-t/19 730 s))) keeps full precision. The ramp is
    (I(t) - I(t - T)) / T with I the integral of the step response.
    """
    p, r, d = _residues(tf)
    t = np.atleast_1d(np.asarray(t_s, float))
    if kind == "step":
        return d + np.real(np.expm1(np.outer(t, p)) @ r)

    def integral(tt):
        tt = np.maximum(tt, 0.0)
        return d * tt + np.real((np.expm1(np.outer(tt, p)) / p - tt[:, None]) @ r)

    return (integral(t) - integral(t - ramp_time_s)) / ramp_time_s


def _on_curve(ctx, e_peak: SeedEntry, e_time: SeedEntry, kind, extra=None):
    """Is the printed (t_p, y_p) a point of our response?

    Searches t within half a unit of the printed t_p for y(t) equal to the printed
    peak to its precision (and, if given, a further condition on y). Returns the
    time found, or None.
    """
    tf = ctx.tf(e_peak.function)
    h = max(e_time.tolerance, 1e-6)
    t = np.linspace(e_time.value - h, e_time.value + h, 2001)
    y = response_at(tf, t, kind)
    ok = np.abs(y - e_peak.value) <= e_peak.tolerance
    if extra is not None:
        ok &= extra(y)
    return float(t[np.argmax(ok)]) if ok.any() else None


def _report_peak(m):
    """The report's 'peak': the overshoot extreme, or the initial opposite extreme of a
    non-minimum-phase response that never overshoots (r/da, beta/dr)."""
    if m.t_peak_s is None and m.opposite_extreme is not None:
        return m.opposite_extreme, m.t_opposite_extreme_s, "initial opposite extreme (non-minimum phase)"
    return m.peak, m.t_peak_s, ("largest |y| (zero steady value)" if m.steady == 0.0
                                else "overshoot extreme")


def check_response(ctx: SeedContext, e: SeedEntry, entries) -> SeedCheck:
    m = ctx.metrics(e.function, e.kind)
    tf = ctx.tf(e.function)
    tab = {x.quantity: x for x in entries if x.table == e.table}
    q = e.quantity
    kind = e.kind
    if q == "steady":
        return verdict(ctx, e, m.steady, "static gain x final input")
    if q == "t_settle_s":
        return _check_settling(ctx, e, m)
    peak, t_peak, what = _report_peak(m)
    if q == "Mp_pct":
        ours = m.overshoot_pct if m.overshoot_pct is not None else 0.0
        res = verdict(ctx, e, ours, "(y_p - y_st)/y_st x 100 (eq. 4.2) with the extreme of the response")
        if res.verdict == "match":
            return res
        ep, et = tab["peak"], tab["t_peak_s"]
        yst = m.steady
        t_found = _on_curve(ctx, ep, et, kind,
                            extra=lambda y: np.abs((y - yst) / yst * 100 - e.value) <= e.tolerance)
        if t_found is not None:
            y = float(response_at(tf, [t_found], kind)[0])
            return SeedCheck(e.table, q, e.printed, ours, e.unit, "erratum",
                             f"ERRATUM: computed from the sampled peak of Table {e.table} (see "
                             f"'peak'): at t = {t_found:.3f} s our y = {y:.4g} gives "
                             f"Mp = {(y - yst) / yst * 100:.1f} %; the true extreme gives {ours:.2f} %")
        return res
    if q in ("peak", "t_peak_s"):
        ours = peak if q == "peak" else t_peak
        note = f"{what}: {fmt(peak, 5)} at {fmt(t_peak, 4)} s"
        res = verdict(ctx, e, ours, note)
        ep, et = tab["peak"], tab["t_peak_s"]
        t_found = _on_curve(ctx, ep, et, kind)
        y_at = float(response_at(tf, [et.value], kind)[0])
        if res.verdict == "match":
            if not close_printed(ours, e):
                extra = ("; the printed (t_p, y_p) is a point of our response (coarse time grid)"
                         if t_found is not None else
                         f"; not a point of our response: y({et.printed} s) = {y_at:.4g}")
                res = dataclasses.replace(res, note=res.note + extra)
            return res
        if t_found is not None:
            miss = ""
            if e.function == "p/aileron" and kind == "step":
                miss = (f"; here the grid missed the whole early transient (our maximum "
                        f"{peak:.3f} deg/s at {t_peak:.2f} s): after it p decays on the spiral "
                        f"time constant, p ~ K_phi/tau_S exp(-t/tau_S) = "
                        f"{ctx.factored('p/aileron').gain / ctx.lateral_tau_S_s:.3f} deg/s at t = 0+, "
                        f"so the largest sample of a grid of step ~{et.printed} s is its first, at "
                        f"{et.printed} s")
            return SeedCheck(e.table, q, e.printed, ours, e.unit, "erratum",
                             f"ERRATUM: the printed (t_p, y_p) = ({et.printed} s, {ep.printed}) is a "
                             f"point of our response (y({t_found:.4g} s) = "
                             f"{float(response_at(tf, [t_found], kind)[0]):.4g}), not its extreme "
                             f"({note}): the report took the extreme of a coarse time grid{miss}")
        return SeedCheck(e.table, q, e.printed, ours, e.unit, "mismatch",
                         _peak_investigation(ctx, e, ep, et, peak, t_peak, y_at, what))
    raise KeyError(q)


def _peak_investigation(ctx, e, ep, et, peak, t_peak, y_at, what) -> str:
    """Why the printed early lateral peak is not a grid artefact (r/da, beta/dr steps)."""
    txt = (f"printed ({ep.printed} at {et.printed} s); ours: {what} {peak:.4g} at {t_peak:.3f} s "
           f"(exact response, fine grid). Not a coarse-grid sample: our y({et.printed} s) = "
           f"{y_at:.4g}")
    if abs(ep.value) > abs(peak) + ep.tolerance:
        txt += f", and |{ep.printed}| exceeds the true extreme |{peak:.4g}|, which no sampling can do"
    if e.function not in ("r/aileron", "beta/rudder"):
        return txt + "; unexplained"
    found = load_seed_findings()["lateral_early_extremes"]
    txt += (f". Not the printed factored TF either (rebuilt from Tables 5.1 and 5.5 / 5.9: "
            f"{found['printed_factored_tf']}), nor the {found['variants']} variants (trimmed model: "
            f"{found['variant_results']}), nor any other lateral step or ramp "
            f"({found['other_responses']}). The ramp tables 5.8 and 5.12, which match, "
            "make a model difference unlikely; unexplained")
    return txt


def _check_settling(ctx: SeedContext, e: SeedEntry, m) -> SeedCheck:
    tf = ctx.tf(e.function)
    ours = m.settling_time_s
    if m.steady != 0.0:
        res = verdict(ctx, e, ours, "last exit from the 2 % |y_st| band (the criterion that reproduces "
                                "Tables 4.4, 4.5, 4.9, 4.10, 4.14, 4.15)")
        if res.verdict == "match":
            return res
        band = _band_for(tf, e.kind, m.steady, e.value)
        found = load_seed_findings()["lateral_settling"]
        return dataclasses.replace(res, note=(
            f"ours {fmt(ours, 4)} s (2 % of |y_st| band, which gives {found['others_s']} s for every other "
            f"lateral step and ramp); printed {e.printed} s corresponds to a band of "
            f"{100 * band:.2f} % of |y_st|, and 5 % gives "
            f"{fmt(response_metrics(tf, kind=e.kind, settling_band=0.05).settling_time_s, 3)} s. "
            f"A coarse sampling of the last exit (grid step >= {found['grid_step_s']} s) could round "
            f"{fmt(ours, 3)} up to {e.printed} s, but the report's grid is unknown; unexplained"))
    # zero steady value (q/de, p/da): 2 % of what?
    peak = abs(m.peak)
    band_rel = _band_for(tf, e.kind, 0.0, e.value) / peak
    horizon = ""
    if e.function == "p/aileron":
        horizon = (f" (6 tau_S = {6 * ctx.lateral_tau_S_s:.3g} s, the order of an automatic step "
                   f"horizon for a {fmt(ctx.lateral_tau_S_s, 1)}-s spiral, rounds to the printed "
                   f"{e.printed} s)")
    return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "mismatch",
                     f"zero steady value, so no '2 % of y_st' band exists; 2 % of the largest "
                     f"|y| ({peak:.3g}) gives {fmt(ours, 4)} s. The printed {e.printed} s needs a "
                     f"band of {100 * band_rel:.3f} % of the largest |y|; no 2 %/5 % criterion (of "
                     f"y_st, of the peak, of the peak error) gives it. Probably the end of the "
                     f"report's record: a band of 2 % of y_st = 0 has zero width, so the last "
                     f"sample outside it is the last sample{horizon}; not reproducible "
                     f"without the report's time vectors")


def _band_for(tf, kind, steady, t_s) -> float:
    """Band (relative to |steady|, or absolute if steady = 0) whose last exit is at t_s."""
    t = np.linspace(t_s, 4.0 * t_s, 200001)
    err = np.abs(response_at(tf, t, kind) - steady).max()
    return err / abs(steady) if steady else err
