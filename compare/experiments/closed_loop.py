"""The closed-loop (SAS) runs' experiments: their integration step, doublets and loop-break excitation.

* :func:`closed_loop_step` -- the open-loop step rule (:mod:`.rules`) applied to the aircraft
  JSBSim flies, the SAS aircraft: its closed loop's largest root (the actuators' 1/tau among
  them) and, for a loop-break record, the top of its band;
* :func:`doublet_width_s` -- the closed-loop doublets' half-width: 2.33 / omega_m of the mode
  the surface's loop damps (the peak of its energy spectrum, :data:`.experiment.DOUBLET_OMEGA_T`),
  or of the surface's own open-loop mode when the surface has no loop;
* :func:`loop_excitation` -- the broken-loop multisine: from the linear loop's exact
  crossovers (:func:`rq4verify.linear.margins.analytic_margins`), the band (``[sas]
  band_factor`` below the lowest and above the highest) and the period (line spacing ``[sas]
  line_spacing_fraction`` of the lowest crossover); lines at each crossover and one spacing
  either side of it; the amplitude keeps the closed loop's predicted response inside the
  small-perturbation limits; the settling periods from ``[sas] settle_decay_db``.

The closed-loop identification experiments are :func:`.experiment.closed_loop_experiment`,
the step amplitudes :func:`.amplitudes.closed_loop_amplitude_deg`.
"""

from __future__ import annotations

import math

import numpy as np

from rq4verify.linear.margins import analytic_margins
from rq4verify.linear.sas import LOOP_KINDS, ClosedLoopModel

from ..frequency.broken_loop import LoopExcitation, margin_search_band
from ..frequency.excitation import BAND_CEILING_RAD_S, BAND_FLOOR_RAD_S, multisine, scale_to_limits
from ..verdicts.time import size_classes
from ..verdicts.tolerances import Tolerances
from .experiment import DOUBLET_OMEGA_T
from .rules import BAND_STEP_BOUND, BASE_RATE_HZ, ROOT_STEP_BOUND, Derived, integration_step

__all__ = ["KINDS", "N_PERIODS", "closed_loop_lambda_max", "closed_loop_step", "doublet_width_s",
           "loop_excitation", "settle_periods"]

#: Input kinds of the closed-loop time-domain runs, flown on every surface.
KINDS = ("step", "doublet")
#: Multisine periods of a loop-break record flown after the settling period(s) (the H1 averages).
N_PERIODS = 2
#: The mode each surface's doublet is sized on.
_SURFACE_MODE = {"elevator": "short_period", "aileron": "roll", "rudder": "dutch_roll"}


def closed_loop_lambda_max(cl: ClosedLoopModel) -> complex:
    """Largest-modulus root [1/s] of the closed loop ``cl`` (airframe, actuators, filters)."""
    eig = np.concatenate([np.linalg.eigvals(np.asarray(cl.longitudinal.A)),
                          np.linalg.eigvals(np.asarray(cl.lateral.A))])
    return complex(eig[np.argmax(np.abs(eig))])


def closed_loop_step(cl: ClosedLoopModel, omega_top_rad_s: float | None = None):
    """Integration step of the closed-loop JSBSim runs, a :class:`rq4verify.compare.experiments.rules.Derived`
    [s]: :func:`rq4verify.compare.experiments.rules.integration_step` on the closed loop's largest root
    (the actuators' 1/tau among them), and for a loop-break record also on the top of its band
    ``omega_top_rad_s`` -- the open-loop rule of the experiment design applied to the aircraft
    JSBSim flies, the SAS aircraft."""
    lam = abs(closed_loop_lambda_max(cl))
    dt, k = integration_step(lam, omega_top_rad_s)
    top = ("" if omega_top_rad_s is None else
           f" and omega_top dt = {omega_top_rad_s * dt:.3f} <= {BAND_STEP_BOUND:g} (omega_top = "
           f"{omega_top_rad_s:.4g} rad/s)")
    return Derived(dt, "s", f"1/({BASE_RATE_HZ:g} x {k}): closed loop abs(lambda_max) dt = {lam * dt:.3f} "
                            f"<= {ROOT_STEP_BOUND:g} (abs(lambda_max) = {lam:.4g} 1/s){top}")


def doublet_width_s(cl, surface: str) -> float:
    """Doublet half-width [s] for ``surface`` (module docstring)."""
    mode = getattr(cl.modes, _SURFACE_MODE[surface])
    w = mode.wn_rad_s if mode.wn_rad_s is not None else abs(mode.eigenvalue.real)
    return DOUBLET_OMEGA_T / w


def loop_excitation(cl: ClosedLoopModel, loop: str, dt_s: float, tol: Tolerances) -> LoopExcitation:
    """The loop-break multisine for loop ``loop`` of ``cl`` at step ``dt_s`` [s] (module docstring)."""
    st = tol.sas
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
    ex = scale_to_limits(ex, cl, size_classes(tol)[0].speed_rel)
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
