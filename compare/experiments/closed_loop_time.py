"""Closed-loop steps and doublets in JSBSim against the linear closed loop.

Every surface gets a step and a doublet of the pilot command with the design's loops
closed (the SAS aircraft as written); each run is compared channel by channel with the
linear closed loop at JSBSim's trim by :func:`rq4verify.compare.time.metrics.compare_run`,
unchanged: the closed-loop model offers the interface of a linear model (its outputs are
the airframe states, its inputs the pilot's surface commands), so the same windows, the
same one-frame input delay and the same NRMSE classes of ``tolerances.toml`` apply as
in the open loop. Elevator runs are compared with the altitude-coupled closed loop (the
density gradient acts on the phugoid, as in the open loop), aileron and rudder runs with
the lateral one.

Doublets, and steps whose amplitude :func:`run_amplitude_deg` reduced, are compared after
subtracting the run without input (FGTrim's residual drift is a sizeable part of the slow
channels' small net response); other steps as they are. Step amplitudes are reduced where
the linear closed loop's speed excursion would make the left-out nonlinear terms a visible
part of the NRMSE (:func:`run_amplitude_deg`). The
doublet's half-width is 2.33 / omega_m of the mode the surface's loop damps (the peak
of its energy spectrum; :data:`rq4verify.compare.experiments.closed_loop.DOUBLET_PEAK`), or of the
surface's own open-loop mode when the surface has no loop.
"""

from __future__ import annotations

import math

import numpy as np

from rq4verify.linear.errors import InputError
from rq4verify.linear.signals import SURFACES, InputSignal

from ..verdicts.checks import Check, not_judged_check
from ..time.metrics import compare_run
from ..time.simulation import linear_response
from ..time.windows import lateral_duration_s, longitudinal_window
from ..verdicts.tolerances import Tolerances
from .closed_loop import DOUBLET_PEAK

__all__ = ["KINDS", "doublet_width_s", "run_amplitude_deg", "excitation_ratios", "fly_closed_loop_runs", "time_checks"]

#: Input kinds flown on every surface.
KINDS = ("step", "doublet")
_SURFACE_MODE = {"elevator": "short_period", "aileron": "roll", "rudder": "dutch_roll"}


def doublet_width_s(cl, surface: str) -> float:
    """Doublet half-width [s] for ``surface`` (module docstring)."""
    mode = getattr(cl.modes, _SURFACE_MODE[surface])
    w = mode.wn_rad_s if mode.wn_rad_s is not None else abs(mode.eigenvalue.real)
    return DOUBLET_PEAK / w


#: Largest NRMSE [%] per percent of peak speed excursion Delta u/V measured on closed-loop
#: elevator steps (0.1 deg, issue 15): 747 FC3 3.63 % at 1.81 % (2.0), Navion 2.11 % at 2.16 %,
#: NT-33A 1.74 % at 2.13 %, RQ-4A mission 0.39 % at 0.35 % (1.1). The speed excursion is the
#: step's retrim: dynamic pressure goes as V^2 and thrust and drag with V, so the terms the
#: linear model leaves out grow as (Delta u/V)^2, their share of the response as Delta u/V.
NRMSE_PER_SPEED_EXCURSION = 2.0
#: Margin below the tolerance: the amplitude is chosen so that NRMSE_PER_SPEED_EXCURSION x
#: Delta u/V is a third of the channel's NRMSE tolerance (room for FGTrim's residual drift,
#: which grows as 1/amplitude, and for the other channels' own nonlinear terms).
SPEED_EXCURSION_SHARE = 1.0 / 3.0


def run_amplitude_deg(model, inp_unit: InputSignal, duration_s: float, dt_s: float,
                      requested_deg: float, tol_fraction: float) -> tuple[float, str]:
    """Amplitude [deg] of a closed-loop run: ``requested_deg`` unless the linear closed loop's
    speed excursion at it makes the nonlinear terms a visible part of the NRMSE.

    Delta u/V (the peak |u| of the linear closed-loop response to ``inp_unit``, the input at
    1 deg, over the run, over the trim speed) times :data:`NRMSE_PER_SPEED_EXCURSION` must stay
    within :data:`SPEED_EXCURSION_SHARE` of ``tol_fraction`` (the u channel's NRMSE tolerance
    [-]); else the amplitude is the largest that keeps it there (two significant digits),
    not below :data:`rq4verify.compare.constants.MIN_AMPLITUDE_DEG`. The open-loop runs fail
    on the same aircraft for the same reason (README, Published aircraft: the elevator NRMSE
    failures scale with the input).
    """
    from ..constants import MIN_AMPLITUDE_DEG

    if tol_fraction is None:
        return requested_deg, f"{requested_deg:g} deg (no u tolerance at this amplitude)"
    t = np.arange(0.0, duration_s + 1e-9, max(dt_s, 0.05))
    lin = linear_response(model, [inp_unit], t, dt_s)
    v_mps = model.condition.speed_mps
    per_deg = float(np.max(np.abs(lin["u_mps"].to_numpy()))) / v_mps if "u_mps" in lin else 0.0
    bound = SPEED_EXCURSION_SHARE * tol_fraction / NRMSE_PER_SPEED_EXCURSION
    what = f"Delta u/V {100 * per_deg:.3g} % per deg (bound {100 * bound:.3g} %)"
    if per_deg <= 0.0 or requested_deg * per_deg <= bound:
        return requested_deg, f"{requested_deg:g} deg: {what}"
    amp = min(requested_deg, max(MIN_AMPLITUDE_DEG, float(f"{bound / per_deg:.2g}")))
    return amp, (f"{amp:g} deg instead of {requested_deg:g}: the linear closed loop's {what}; "
                 f"{NRMSE_PER_SPEED_EXCURSION:g} x Delta u/V within {SPEED_EXCURSION_SHARE:.3g} of the "
                 f"{100 * tol_fraction:g} % u tolerance")


def excitation_ratios(cmp, model, dt_s: float) -> dict:
    """Per channel of a doublet comparison: its linear peak-to-peak over that of a step of
    the same amplitude on the same surface, in the same window [-].

    A doublet leaves the slow channels almost unmoved (the mission elevator doublet moves
    h by 1.4 cm where the step moves it 31 m): where the ratio is below the channel's
    NRMSE tolerance, the absolute error the tolerance would allow is below tol^2 of the
    channel's own scale at this amplitude, a precision the small-perturbation class does
    not claim; such channels are reported, not checked (:func:`time_checks`).
    """
    step = InputSignal.from_degrees(cmp.surface, "step", cmp.amplitude_deg)
    t = cmp.linear["t_s"].to_numpy()
    lin = linear_response(model, [step], t, dt_s)
    out = {}
    for c in cmp.channels:
        w = (t >= c.window.start_s - 1e-9) & (t <= c.window.end_s + 1e-9)
        ptp = float(np.ptp(lin[c.channel].to_numpy()[w]))
        out[c.channel] = c.peak_to_peak_linear / ptp if ptp > 0 else math.inf
    return out


def fly_closed_loop_runs(sim, models: dict, amplitude_deg: float, tol: Tolerances, condition_name: str,
                         output_rate_hz: float = 40.0) -> tuple:
    """Fly every surface x :data:`KINDS` in ``sim`` (a Simulator on the SAS aircraft, loops
    closed) and compare with ``models`` (``{"altitude-coupled": ..., "lateral": ...}``
    closed loops at ``sim``'s trim). Returns ``(comparisons, ratios)``: the RunComparisons
    and, per doublet comparison (by index), :func:`excitation_ratios`, and per run
    ``"surface.kind"`` its amplitude [deg] and why (:func:`run_amplitude_deg`)."""
    out = []
    ratios = {}
    amplitudes = {}
    lon, lat = models["altitude-coupled"], models["lateral"]
    for surf in SURFACES:
        model = lon if surf == "elevator" else lat
        label = "closed loop, altitude-coupled" if surf == "elevator" else "closed loop, lateral"
        for kind in KINDS:
            kw = {"width_s": doublet_width_s(model, surf)} if kind == "doublet" else {}
            if surf == "elevator":
                duration = longitudinal_window(model, tol).end_s
            else:
                duration = lateral_duration_s(model, tol)
            amp, why = run_amplitude_deg(model, InputSignal.from_degrees(surf, kind, 1.0, **kw), duration,
                                         sim.dt_s, amplitude_deg, tol.nrmse(tol.nrmse_classes()[0][0], "u_mps"))
            amplitudes[f"{surf}.{kind}"] = (amp, why)
            inp = InputSignal.from_degrees(surf, kind, amp, **kw)
            # a doublet leaves the slow channels (u, h) almost where they were, and a step brought
            # down to a few hundredths of a degree (run_amplitude_deg) moves them little: FGTrim's
            # residual drift (growing as 1/amplitude) would be a sizeable part of them, so the
            # no-input baseline is subtracted (measured: Navion closed-loop elevator step at
            # 0.0077 deg, h NRMSE 1.67 % with the drift)
            base = kind == "doublet" or amp < amplitude_deg
            try:
                run = sim.run([inp], duration, output_rate_hz, subtract_baseline=base)
            except InputError:   # diverged: keep the part before the divergence
                run = sim.run([inp], duration / 4.0, output_rate_hz, subtract_baseline=base)
            cmp = compare_run(run.history, sim.dt_s, [inp], model, label, tol, condition_name)
            if kind == "doublet":
                ratios[len(out)] = excitation_ratios(cmp, model, sim.dt_s)
            out.append(cmp)
    return tuple(out), ratios, amplitudes


def time_checks(comparisons, ratios: dict | None = None) -> tuple[list[Check], list[str]]:
    """One check per compared channel: NRMSE against its class tolerance. Doublet channels
    the doublet does not excite (:func:`excitation_ratios`) are not checks: returns
    ``(checks, notes on the channels left out)``."""
    out, skipped = [], []
    ratios = ratios or {}
    for i, cmp in enumerate(comparisons):
        for c in cmp.channels:
            name = f"sas.time.{cmp.surface}.{cmp.kind}.{c.channel}"
            note = (f"{cmp.label} vs {cmp.model_label}; window {c.window.end_s:.1f} s "
                    f"({c.window.limited_by})")
            if c.tolerance is None:
                out.append(not_judged_check(name, "sas_time_domain", "%", cmp.not_judged or
                                            "no NRMSE class holds for this response",
                                            value=100 * c.nrmse, note=note))
                continue
            r = ratios.get(i, {}).get(c.channel)
            if r is not None and r < c.tolerance:
                skipped.append(f"{cmp.surface} {cmp.kind} {c.channel}: moved {r:.2g} x a step's, NRMSE "
                               f"{100 * c.nrmse:.3g} %")
                continue
            out.append(Check(name=name, stage="sas_time_domain", value=100 * c.nrmse,
                             tolerance=100 * c.tolerance, unit="%", passed=bool(c.ok), note=note))
    return out, skipped
