"""Broken-loop frequency responses of a SAS loop in JSBSim, against the linear loop.

Experiment (flight-test practice: the loop stays closed, the signal is injected at the
break): with every loop of the design closed, a multisine d is added at loop l's SAS
command (``fcs/sas-<loop>-inject-rad``); the break signal u = K f + d and the return
y = K f are logged every frame. For a linear system u = d - L u, so

    L(j omega) = -Y(j omega) / U(j omega)

estimated by H1 (:func:`rq4verify.compare.frequency.freqresp.estimate_h1`) of -y over u
at the multisine's lines. The loop is never opened, so an unstable open loop (the
mission spiral) does not matter.

Excitation (:func:`rq4verify.compare.experiments.closed_loop.loop_excitation`), from the linear loop: the exact crossovers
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

import math
from dataclasses import dataclass, field

import numpy as np

from rq4verify.errors import InputError
from rq4verify.linear.margins import LoopMargins, analytic_margins, loop_margins, wrap_deg
from rq4verify.linear.sas import LOOP_KINDS

from .freqresp import estimate_h1

__all__ = ["LoopExcitation", "BrokenLoopResult", "loop_output_rate_hz", "measure_broken_loop",
           "margin_search_band", "merge_close", "crossover_pairs"]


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
    coherence_band : float
        That gamma^2 [-].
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
    coherence_band: float = 0.0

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
    tools/variants.py rq4a:2), and the estimate refused the record.
    """
    frames = int(round(period_s / dt_s))
    if abs(frames * dt_s - period_s) > 1e-6 * dt_s:
        raise InputError(f"the multisine period {period_s:g} s is not a whole number of frames of "
                         f"{dt_s:.6g} s")
    n = max(1, int(math.floor(1.0 / (dt_s * wanted_hz) + 1e-9)))
    while frames % n:
        n -= 1
    return 1.0 / (n * dt_s)


def measure_broken_loop(model, condition, reference, loop: str, closed, excitation: LoopExcitation, *,
                        coherence_band: float, coherence_min: float) -> BrokenLoopResult:
    """Fly the loop-break multisine ``excitation`` of ``loop`` in the freshly loaded SAS aircraft
    ``model``; estimate L.

    ``reference(trim)`` gives the linear closed loop at the run's JSBSim trim (with the loop
    delay of ``model``), for the comparison. ``closed``: the loops closed during the run. The
    margins are read over the coherent band (gamma^2 >= ``coherence_band``); lines below
    ``coherence_min`` are marked in the estimate.
    """
    from rq4verify.nonlinear.sas import fly_loop_injection   # JSBSim side: compare/ imports without JSBSim

    dt = float(model.fdm.get_delta_t())
    exc = excitation
    ex = exc.excitation
    rate = loop_output_rate_hz(dt, max(20.0, 8.0 * float(np.max(ex.omega_rad_s)) / (2.0 * math.pi)),
                               ex.segment_s)
    run = fly_loop_injection(model, condition, loop, ex.values_rad, closed,
                             output_every=int(round(1.0 / (rate * dt))))
    cl_at_trim = reference(run.trim)
    h = run.history
    kind = LOOP_KINDS[loop]
    est = estimate_h1(h["t_s"].to_numpy(), h["command_rad"].to_numpy(), -h["return_rad"].to_numpy(), ex,
                      output=f"sas_{loop}_return", input=kind.surface, coherence_min=coherence_min)
    w = est.omega_rad_s
    lin = cl_at_trim.loop_frequency_response(loop, w)
    band = est.band_rad_s(coherence_band)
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
                            excitation=exc, loop_delay_s=cl_at_trim.design.frame_delay_s,
                            coherence_band=coherence_band)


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


def crossover_pairs(a, b):
    """Crossovers of ``a`` and ``b`` of one kind matched in frequency order (None if counts differ)."""
    if len(a) != len(b):
        return None
    return list(zip(sorted(a, key=lambda c: c.omega_rad_s), sorted(b, key=lambda c: c.omega_rad_s)))
