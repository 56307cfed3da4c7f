"""Broken-loop frequency responses of a SAS loop in JSBSim, against the linear loop.

Experiment (flight-test practice: the loop stays closed, the signal is injected at the
break): with every loop of the design closed, a multisine d is added at loop l's SAS
command (``fcs/sas-<loop>-inject-rad``); the break signal u = K f + d and the return
y = K f are logged every frame. For a linear system u = d - L u, so

    L(j omega) = -Y(j omega) / U(j omega)

estimated by H1 (:func:`rq4verify.compare.frequency.freqresp.estimate_h1`) of -y over u
at the multisine's lines. The loop is never opened, so an unstable open loop (the
mission spiral) does not matter.

Excitation (:func:`loop_excitation`), from the linear loop: the exact crossovers
(:func:`rq4verify.linear.margins.analytic_margins`) set the band (``[sas] band_factor``
below the lowest and above the highest) and the period (line spacing ``[sas]
line_spacing_fraction`` of the lowest crossover); lines are added at each crossover
and one spacing either side of it, so every crossover is bracketed by close lines. The
amplitude keeps the closed loop's predicted response inside the small-perturbation
limits of :data:`rq4verify.compare.frequency.excitation.RESPONSE_LIMITS`.

Margins are located on the lines by the same interpolation for the measurement and for
the linear loop at the same lines (:func:`rq4verify.linear.margins.loop_margins`), so the
comparison does not depend on the line density; the exact linear margins are reported
beside them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from rq4verify.linear.margins import LoopMargins, analytic_margins, loop_margins, wrap_deg
from rq4verify.linear.sas import LOOP_KINDS, ClosedLoopModel
from rq4verify.linear.errors import InputError

from ..verdicts.checks import Check, not_judged_check
from .excitation import BAND_CEILING_RAD_S, BAND_FLOOR_RAD_S, multisine, scale_to_limits
from .freqresp import estimate_h1
from ..verdicts.tolerances import Tolerances, sas_tolerance

__all__ = ["LoopExcitation", "BrokenLoopResult", "loop_excitation", "loop_output_rate_hz", "measure_broken_loop",
           "broken_loop_checks", "margin_search_band", "merge_close", "settle_periods"]

#: Multisine periods flown after the settling period(s) (the H1 averages).
N_PERIODS = 2


def margin_search_band(dt_s: float) -> tuple:
    """Band [rad/s] searched for crossovers of the linear loop: 1e-3 rad/s to a quarter of
    JSBSim's Nyquist frequency pi/dt (above it the frame rate, not the aircraft, shapes L)."""
    return (1e-3, 0.25 * math.pi / dt_s)


@dataclass(frozen=True, eq=False)
class LoopExcitation:
    """The loop-break multisine of one loop and where its numbers come from."""

    loop: str
    excitation: object
    crossovers_rad_s: tuple
    notes: tuple

    def to_dict(self) -> dict:
        return {"loop": self.loop, "excitation": self.excitation.to_dict(),
                "crossovers_rad_s": list(self.crossovers_rad_s), "notes": list(self.notes)}


def loop_excitation(cl: ClosedLoopModel, loop: str, dt_s: float, tol: Tolerances) -> LoopExcitation:
    """The multisine for loop ``loop`` of ``cl`` (module docstring)."""
    st = sas_tolerance(tol)
    kind = LOOP_KINDS[loop]
    lo_s, hi_s = margin_search_band(dt_s)
    m = analytic_margins(lambda w: cl.loop_frequency_response(loop, w), lo_s, hi_s)
    cross = tuple(sorted(c.omega_rad_s for c in m.crossovers))
    notes = []
    if cross:
        w_lo_c, w_hi_c = cross[0], cross[-1]
        notes.append(f"linear crossovers at {', '.join(f'{w:.4g}' for w in cross)} rad/s")
    else:
        mode = getattr(cl.modes, kind.mode)
        w_m = mode.wn_rad_s if mode.wn_rad_s is not None else abs(1.0 / mode.tau_s)
        w_lo_c = w_hi_c = w_m
        notes.append(f"no crossover in {lo_s:g}-{hi_s:.4g} rad/s: band around the {kind.mode} "
                     f"({w_m:.4g} rad/s)")
    lo = max(BAND_FLOOR_RAD_S, w_lo_c / st.band_factor)
    # band_factor above the highest crossover, within the ceiling unless the crossover needs more
    hi = min(hi_s, max(min(w_hi_c * st.band_factor, BAND_CEILING_RAD_S), 1.5 * w_hi_c))
    spacing = st.line_spacing_fraction * w_lo_c
    period = max(2.0 * math.pi / spacing, 2.0 * math.pi / lo)
    extra = []
    for w in cross:
        extra += [w - spacing, w, w + spacing]
    ex = multisine(kind.surface, lo, hi, math.radians(0.1), n_lines=60, n_periods=N_PERIODS,
                   settle_periods=1, period_s=period, dt_s=dt_s, extra_omega_rad_s=extra)
    n_settle, settle_note = settle_periods(cl, loop, ex.segment_s, ex.omega_rad_s, st.settle_decay_db)
    if n_settle > 1:
        ex = multisine(kind.surface, lo, hi, math.radians(0.1), n_lines=60, n_periods=N_PERIODS,
                       settle_periods=n_settle, period_s=period, dt_s=dt_s, extra_omega_rad_s=extra)
    ex = scale_to_limits(ex, cl)
    notes.append(f"band {lo:.4g}-{hi:.4g} rad/s ({st.band_factor:g} x beyond the crossovers, within "
                 f"{BAND_FLOOR_RAD_S:g}-{BAND_CEILING_RAD_S:g} rad/s); period {ex.segment_s:.0f} s "
                 f"(line spacing {2 * math.pi / ex.segment_s:.4g} rad/s, {st.line_spacing_fraction:g} of "
                 f"the lowest crossover); lines at and beside every crossover; peak "
                 f"{math.degrees(ex.peak_rad):.3g} deg (closed-loop response within the small-"
                 f"perturbation limits); {n_settle} settling + {N_PERIODS} analysed periods ({settle_note})")
    return LoopExcitation(loop=loop, excitation=ex, crossovers_rad_s=cross, notes=tuple(notes))


def settle_periods(cl: ClosedLoopModel, loop: str, period_s: float, omega_rad_s, decay_db: float) -> tuple:
    """Multisine periods flown before the analysed ones, and why (``[sas] settle_decay_db``).

    The transient of the record's start decays with the closed-loop roots lambda_i of the
    loop's subsystem (every loop closed); in the return y = K f it enters with the residue
    R_i of y/d (d the injection). A root counts if its transient's weight |R_i / lambda_i|
    (its share of y/d at s = 0) lies within ``decay_db`` of the largest |y/d| at the lines,
    and if it is faster than the analysed record (a slower one is a drift over the record,
    which :func:`rq4verify.compare.frequency.freqresp.remove_drift` takes out). The settling
    lasts until the slowest counted root has decayed by ``decay_db``:
    t >= tau ln(10^(decay_db/20)), in whole periods, at least one.
    """
    kind = LOOP_KINDS[loop]
    aug = cl.augmented[kind.subsystem]
    A = aug.a_matrix()
    b = np.asarray(aug.b[loop], dtype=float)
    c = aug.gains[loop] * np.asarray(aug.g[loop], dtype=float)
    lam, V = np.linalg.eig(A)
    res = (c @ V) * np.linalg.solve(V, b)
    w = np.asarray(omega_rad_s, dtype=float)
    eye = np.eye(A.shape[0])
    peak = max(abs(c @ np.linalg.solve(1j * wi * eye - A, b)) for wi in w)
    floor = peak * 10.0 ** (-decay_db / 20.0)
    record_s = N_PERIODS * period_s
    counted = [(-1.0 / z.real, z) for z, r in zip(lam, res)
               if z.real < 0.0 and abs(r / z) >= floor and -1.0 / z.real <= record_s]
    if not counted:
        return 1, "no closed-loop root slower than a period within the settling rule"
    tau, z = max(counted, key=lambda p: p[0])
    need_s = tau * math.log(10.0 ** (decay_db / 20.0))
    n = max(1, math.ceil(need_s / period_s - 1e-9))
    root = f"{z.real:.3g}{'' if z.imag == 0 else f'{z.imag:+.3g}j'}"
    return n, (f"slowest closed-loop root the return sees {root} 1/s, tau {tau:.4g} s: {decay_db:g} dB "
               f"decay takes {need_s:.4g} s")


@dataclass(frozen=True, eq=False)
class BrokenLoopResult:
    """L(j omega) of one loop measured in JSBSim and from the linear closed loop.

    Attributes
    ----------
    loop : str
    omega_rad_s : ndarray
        Multisine lines [rad/s].
    measured, linear : ndarray of complex
        L at the lines: JSBSim's H1 estimate, the linear loop at JSBSim's trim.
    coherence : ndarray
        gamma^2 of the estimate.
    band_rad_s : tuple or None
        The coherent band (gamma^2 >= [frequency] coherence_band) the checks use.
    magnitude_error_db, phase_error_deg : ndarray
        measured/linear at the lines [dB], [deg].
    margins_measured, margins_linear_lines : LoopMargins
        From the lines in the band, the same interpolation for both.
    margins_linear : LoopMargins
        The exact linear margins over :func:`margin_search_band`.
    curve_omega_rad_s, curve_linear : ndarray
        The linear loop on a dense grid over the band (Nichols plot).
    excitation : LoopExcitation
    loop_delay_s : float
        The loop delay of the linear reference [s].
    """

    loop: str
    omega_rad_s: np.ndarray = field(repr=False)
    measured: np.ndarray = field(repr=False)
    linear: np.ndarray = field(repr=False)
    coherence: np.ndarray = field(repr=False)
    band_rad_s: tuple | None
    margins_measured: LoopMargins
    margins_linear_lines: LoopMargins
    margins_linear: LoopMargins
    curve_omega_rad_s: np.ndarray = field(repr=False)
    curve_linear: np.ndarray = field(repr=False)
    excitation: LoopExcitation
    loop_delay_s: float = 0.0

    @property
    def in_band(self) -> np.ndarray:
        if self.band_rad_s is None:
            return np.zeros(self.omega_rad_s.size, dtype=bool)
        lo, hi = self.band_rad_s
        return (self.omega_rad_s >= lo * (1 - 1e-12)) & (self.omega_rad_s <= hi * (1 + 1e-12))

    @property
    def magnitude_error_db(self) -> np.ndarray:
        return 20.0 * np.log10(np.abs(self.measured / self.linear))

    @property
    def phase_error_deg(self) -> np.ndarray:
        return wrap_deg(np.degrees(np.angle(self.measured / self.linear)))

    def to_dict(self) -> dict:
        sel = self.in_band
        return {"loop": self.loop, "band_rad_s": None if self.band_rad_s is None else list(self.band_rad_s),
                "loop_delay_s": self.loop_delay_s,
                "max_magnitude_error_db": float(np.max(np.abs(self.magnitude_error_db[sel]))) if sel.any() else None,
                "max_phase_error_deg": float(np.max(np.abs(self.phase_error_deg[sel]))) if sel.any() else None,
                "margins": {"jsbsim": self.margins_measured.to_dict(),
                            "linear_at_lines": self.margins_linear_lines.to_dict(),
                            "linear": self.margins_linear.to_dict()},
                "excitation": self.excitation.to_dict(),
                "lines": {"omega_rad_s": self.omega_rad_s.tolist(),
                          "jsbsim_magnitude_db": (20 * np.log10(np.abs(self.measured))).tolist(),
                          "jsbsim_phase_deg": np.degrees(np.unwrap(np.angle(self.measured))).tolist(),
                          "linear_magnitude_db": (20 * np.log10(np.abs(self.linear))).tolist(),
                          "linear_phase_deg": np.degrees(np.unwrap(np.angle(self.linear))).tolist(),
                          "coherence": self.coherence.tolist()}}


def loop_output_rate_hz(dt_s: float, wanted_hz: float, period_s: float) -> float:
    """Output rate [Hz] of a loop-break record: the lowest >= ``wanted_hz`` (at least 8 samples per
    period of the highest line, and 20 Hz) that divides the frame rate 1/``dt_s`` *and* puts a
    whole number of samples in the multisine period ``period_s`` [s] (the H1 estimate reads the
    lines off whole periods). The frame rate's divisors alone are not enough: at 1/240 s a wanted
    25 Hz gave 240/9 = 26.67 Hz, 453.3 samples in a 17 s period (an RQ-4A variant,
    tests/variants.py rq4a:2), and the estimate refused the record.
    """
    frames = int(round(period_s / dt_s))
    if abs(frames * dt_s - period_s) > 1e-6 * dt_s:
        raise InputError(f"the multisine period {period_s:g} s is not a whole number of frames of "
                         f"{dt_s:.6g} s")
    n = max(1, int(math.floor(1.0 / (dt_s * wanted_hz) + 1e-9)))
    while frames % n:
        n -= 1
    return 1.0 / (n * dt_s)


def measure_broken_loop(model, condition, reference, loop: str, closed, tol: Tolerances,
                        excitation: LoopExcitation | None = None) -> BrokenLoopResult:
    """Fly the loop-break multisine of ``loop`` in the freshly loaded SAS aircraft ``model``; estimate L.

    ``reference(trim)`` gives the linear closed loop at a JSBSim trim (with the loop delay
    of ``model``): called with ``None`` to design the excitation before the run (the
    condition's analytic trim), then with the run's trim for the comparison. ``closed``:
    the loops closed during the run.
    """
    from rq4verify.nonlinear.sas import fly_loop_injection   # JSBSim side

    dt = float(model.fdm.get_delta_t())
    exc = excitation or loop_excitation(reference(None), loop, dt, tol)
    ex = exc.excitation
    rate = loop_output_rate_hz(dt, max(20.0, 8.0 * float(np.max(ex.omega_rad_s)) / (2.0 * math.pi)),
                               ex.segment_s)
    run = fly_loop_injection(model, condition, loop, ex.values_rad, closed,
                             output_every=int(round(1.0 / (rate * dt))))
    cl_at_trim = reference(run.trim)
    h = run.history
    kind = LOOP_KINDS[loop]
    est = estimate_h1(h["t_s"].to_numpy(), h["command_rad"].to_numpy(), -h["return_rad"].to_numpy(), ex,
                      output=f"sas_{loop}_return", input=kind.surface)
    w = est.omega_rad_s
    lin = cl_at_trim.loop_frequency_response(loop, w)
    band = est.band_rad_s(tol.frequency.coherence_band)
    sel = np.ones(w.size, dtype=bool) if band is None else (w >= band[0]) & (w <= band[1])
    ws, ms, ls = w[sel], est.response[sel], lin[sel]
    if ws.size >= 2:
        m_meas = loop_margins(ws, ms)
        m_lin_lines = loop_margins(ws, ls)
    else:
        m_meas = m_lin_lines = LoopMargins(None, None, None, None)
    lo_s, hi_s = margin_search_band(dt)
    m_lin = analytic_margins(lambda om: cl_at_trim.loop_frequency_response(loop, om), lo_s, hi_s)
    lo, hi = (w.min(), w.max()) if band is None else band
    cw = np.geomspace(lo / 1.5, hi * 1.5, 600)
    return BrokenLoopResult(loop=loop, omega_rad_s=w, measured=est.response, linear=lin,
                            coherence=est.coherence, band_rad_s=None if band is None else tuple(band),
                            margins_measured=m_meas, margins_linear_lines=m_lin_lines, margins_linear=m_lin,
                            curve_omega_rad_s=cw, curve_linear=cl_at_trim.loop_frequency_response(loop, cw),
                            excitation=exc, loop_delay_s=cl_at_trim.design.frame_delay_s)


def merge_close(crossovers, rel: float) -> list:
    """Crossovers of one kind with the ones closer than ``rel`` (relative frequency) merged,
    the smallest |margin| kept: at -70 dB a measured phase jitters around -180 deg between
    adjacent lines and one crossing becomes several within a fraction of a percent (the
    B747's pitch loop: 222.23, 222.27, 226.5 rad/s, GM 73.79-74.11 dB); crossings closer
    than the crossover-frequency tolerance are not distinct at the precision checked."""
    out = []
    for c in sorted(crossovers, key=lambda c: c.omega_rad_s):
        if out and c.omega_rad_s <= out[-1][0].omega_rad_s * (1.0 + rel):
            out[-1].append(c)
        else:
            out.append([c])
    return [min(group, key=lambda c: abs(c.margin)) for group in out]


def _pairs(a, b):
    """Crossovers of ``a`` and ``b`` of one kind matched in frequency order (None if counts differ)."""
    if len(a) != len(b):
        return None
    return list(zip(sorted(a, key=lambda c: c.omega_rad_s), sorted(b, key=lambda c: c.omega_rad_s)))


def broken_loop_checks(res: BrokenLoopResult, tol: Tolerances, condition_name: str = "") -> list[Check]:
    """Frequency-response and margin checks of one loop (``[sas]`` tolerances)."""
    st = sas_tolerance(tol)
    stage = "sas_frequency"
    pre = f"sas.{res.loop}.loop"
    out = []
    sel = res.in_band
    if not sel.any():
        why = f"no line of the broken-loop estimate with gamma^2 >= {tol.frequency.coherence_band:g}"
        return [not_judged_check(f"{pre}.magnitude_db", stage, "dB", why, tolerance=st.magnitude_db),
                not_judged_check(f"{pre}.phase_deg", stage, "deg", why, tolerance=st.phase_deg)]
    dm = float(np.max(np.abs(res.magnitude_error_db[sel])))
    dp = float(np.max(np.abs(res.phase_error_deg[sel])))
    band = f"{res.band_rad_s[0]:.3g}-{res.band_rad_s[1]:.3g} rad/s"
    out.append(Check(f"{pre}.magnitude_db", stage, dm, st.magnitude_db, "dB", dm <= st.magnitude_db,
                     note=f"max |measured/linear| over {int(sel.sum())} lines, {band} (gamma^2 >= "
                          f"{tol.frequency.coherence_band:g}); loop delay {res.loop_delay_s * 1e3:.3g} ms"))
    out.append(Check(f"{pre}.phase_deg", stage, dp, st.phase_deg, "deg", dp <= st.phase_deg,
                     note=f"max |phase(measured/linear)| over the same lines"))
    mm, ml = res.margins_measured, res.margins_linear_lines
    for kind, unit, tol_v, what in (("gain", "deg", st.phase_margin_deg, "phase margin"),
                                    ("phase", "dB", st.gain_margin_db, "gain margin")):
        a = merge_close([c for c in mm.crossovers if c.kind == kind], st.crossover_rel)
        b = merge_close([c for c in ml.crossovers if c.kind == kind], st.crossover_rel)
        pairs = _pairs(a, b)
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
            d = cm.margin - cl.margin
            out.append(Check(f"{name}.{i}", stage, abs(d), tol_v, unit, abs(d) <= tol_v,
                             reference=cl.margin, measured=cm.margin,
                             note=f"{what} at crossover {i} ({cl.omega_rad_s:.4g} rad/s linear, "
                                  f"{cm.omega_rad_s:.4g} measured), both from the lines"))
            dw = abs(cm.omega_rad_s / cl.omega_rad_s - 1.0)
            out.append(Check(f"{pre}.{kind}_crossover.{i}.omega", stage, 100 * dw, 100 * st.crossover_rel,
                             "%", dw <= st.crossover_rel, reference=cl.omega_rad_s,
                             measured=cm.omega_rad_s, note=f"{kind} crossover frequency [rad/s]"))
    return out
