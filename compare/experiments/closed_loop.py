"""Closed-loop modes: analytic, from JSBSim's linearization with the XML's FCS, and identified.

Three closed loops of the same design at JSBSim's trim:

* **analytic**: the analytic airframe (:func:`rq4verify.compare.time.simulation.model_at_trim`)
  with the design's loops, actuators and the loop delay;
* **JSBSim linearization**: the airframe JSBSim flies, linearized by central differences
  with the loops open (:func:`rq4verify.nonlinear.sas.airframe_linearization`), closed
  with the SAS *read back from the XML* (:func:`rq4verify.aircraft_xml.fcs.read_sas`):
  checks the airframe and every number the XML carries;
* **identified**: ERA (:func:`rq4verify.compare.time.modefit.era_roots`) on the free
  response after a closed-loop doublet flown in JSBSim, which executes the FCS itself
  (wiring, gains and signs, switches, Tustin filters and actuators, the loop's place in
  the frame): the independent check.

Experiment of the identified mode of each loop (:func:`experiment_for`), all from the
analytic closed loop, nothing fixed per aircraft: a doublet of half-width
T = 2.33 / omega_m on the loop's surface (the doublet's energy spectrum
4 sin^2(omega T/2)/omega peaks at omega T = 2.33), omega_m the mode's frequency (1/tau for
the roll subsidence); the fit starts when every root more than three times faster than
the mode has decayed by e^-5 after the doublet, and lasts until the mode's envelope has
decayed to 1 % (at most six periods); the ERA order is the number of closed-loop roots
still above 1e-3 of their start at the fit's start, and the record is decimated to about
40 samples per period of the fastest of them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rq4verify.linear.modes import Mode, Modes
from rq4verify.linear.sas import LOOP_KINDS, ClosedLoopModel

from ..verdicts.checks import Check, not_judged_check, relative_check
from .design import DOUBLET_OMEGA_T
from ..time.modefit import ModeMatch, era_roots, match_mode
from ..verdicts.tolerances import Tolerances

__all__ = ["MODE_QUANTITIES", "closed_loop_mode_checks", "Experiment", "experiment_for",
           "identify_closed_loop_mode", "closed_loop_lambda_max", "closed_loop_step", "DOUBLET_PEAK"]

#: Quantities compared per mode.
MODE_QUANTITIES = {"short_period": ("wn_rad_s", "zeta"), "phugoid": ("wn_rad_s", "zeta"),
                   "dutch_roll": ("wn_rad_s", "zeta"), "roll": ("tau_s",), "spiral": ("tau_s",)}
#: omega T at the peak of a doublet's energy spectrum 4 sin^2(omega T / 2) / omega: the
#: open-loop design's constant (rq4verify.compare.experiments.design.DOUBLET_OMEGA_T), one value for both.
DOUBLET_PEAK = DOUBLET_OMEGA_T
#: Channels of each identified mode.
_CHANNELS = {"dutch_roll": ("beta_deg", "r_dps", "p_dps"), "short_period": ("alpha_deg", "q_dps"),
             "roll": ("p_dps", "r_dps", "beta_deg")}


def _value(mode: Mode | None, q: str):
    if mode is None:
        return None
    v = getattr(mode, q)
    return None if v is None or not math.isfinite(v) else float(v)


def closed_loop_mode_checks(reference: Modes, other: Modes, tol: Tolerances, stage: str, label: str,
                            rtol: float) -> list[Check]:
    """Every mode quantity of ``other`` against ``reference`` (relative, ``rtol``; the spiral at
    the open-loop linearization's spiral tolerance, a near-cancellation root)."""
    out = []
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


@dataclass(frozen=True)
class Experiment:
    """A closed-loop doublet and the ERA fit of one mode (module docstring).

    Attributes
    ----------
    mode, surface : str
    width_s : float
        Doublet half-width [s].
    fit_start_s, fit_end_s : float
        ERA window [s] from the doublet's start.
    order : int
        ERA model order.
    sample_hz : float
        Sampling of the fitted record [Hz].
    channels : tuple of str
    """

    mode: str
    surface: str
    width_s: float
    fit_start_s: float
    fit_end_s: float
    order: int
    sample_hz: float
    channels: tuple

    def describe(self, amplitude_deg: float) -> str:
        return (f"{self.surface} doublet 2 x {self.width_s:.3g} s, {amplitude_deg:g} deg, loops closed; ERA "
                f"order {self.order} on {', '.join(self.channels)}, {self.fit_start_s:.3g}-"
                f"{self.fit_end_s:.3g} s at {self.sample_hz:.3g} Hz")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def experiment_for(cl: ClosedLoopModel, loop: str) -> Experiment:
    """The identification experiment of loop ``loop``'s mode on closed loop ``cl``."""
    kind = LOOP_KINDS[loop]
    mode = getattr(cl.modes, kind.mode)
    lam = mode.eigenvalue
    w_m = mode.wn_rad_s if mode.wn_rad_s is not None else abs(lam.real)
    width = DOUBLET_PEAK / w_m
    roots = _subsystem_roots(cl, kind.subsystem)
    fast = roots[np.abs(roots) > 3.0 * abs(lam)]
    settle = 5.0 / min(abs(fast.real)) if fast.size else 0.0
    start = 2.0 * width + settle
    sigma = abs(lam.real)
    length = math.log(100.0) / sigma
    if mode.wn_rad_s is not None:
        length = min(length, 6.0 * 2.0 * math.pi / abs(lam.imag))
    alive = roots[np.exp(roots.real * (start - 2.0 * width)) > 1e-3]
    alive = alive[np.abs(alive) > 0.0]
    order = int(alive.size)
    fastest = max(abs(alive)) if alive.size else abs(lam)
    sample_hz = 40.0 * fastest / (2.0 * math.pi)
    return Experiment(mode=kind.mode, surface=kind.surface, width_s=width, fit_start_s=start,
                      fit_end_s=start + length, order=max(order, 2 if mode.wn_rad_s is not None else 1),
                      sample_hz=sample_hz, channels=_CHANNELS[kind.mode])


def _subsystem_roots(cl: ClosedLoopModel, sub: str) -> np.ndarray:
    """Closed-loop roots of subsystem ``sub``: its airframe modes and its FCS states' branches."""
    own = {"longitudinal": ("short_period", "phugoid", "height"),
           "lateral": ("dutch_roll", "roll", "spiral")}[sub]
    aug = cl.augmented[sub]
    fcs = set(aug.states[len(aug.airframe_states):])
    return np.array([z for k, z in cl.closed_loop_modes.roots.items()
                     if k.rstrip("+-") in own or k in fcs])


def closed_loop_lambda_max(cl: ClosedLoopModel) -> complex:
    """Largest-modulus root [1/s] of the closed loop ``cl`` (airframe, actuators, filters)."""
    eig = np.concatenate([np.linalg.eigvals(np.asarray(cl.longitudinal.A)),
                          np.linalg.eigvals(np.asarray(cl.lateral.A))])
    return complex(eig[np.argmax(np.abs(eig))])


def closed_loop_step(cl: ClosedLoopModel, omega_top_rad_s: float | None = None):
    """Integration step of the closed-loop JSBSim runs, a :class:`rq4verify.compare.experiments.design.Derived`
    [s]: :func:`rq4verify.compare.experiments.design.integration_step` on the closed loop's largest root
    (the actuators' 1/tau among them), and for a loop-break record also on the top of its band
    ``omega_top_rad_s`` -- the open-loop rule of the experiment design applied to the aircraft
    JSBSim flies, the SAS aircraft."""
    from .design import BAND_STEP_BOUND, BASE_RATE_HZ, ROOT_STEP_BOUND, Derived, integration_step

    lam = abs(closed_loop_lambda_max(cl))
    dt, k = integration_step(lam, omega_top_rad_s)
    top = ("" if omega_top_rad_s is None else
           f" and omega_top dt = {omega_top_rad_s * dt:.3f} <= {BAND_STEP_BOUND:g} (omega_top = "
           f"{omega_top_rad_s:.4g} rad/s)")
    return Derived(dt, "s", f"1/({BASE_RATE_HZ:g} x {k}): closed loop abs(lambda_max) dt = {lam * dt:.3f} "
                            f"<= {ROOT_STEP_BOUND:g} (abs(lambda_max) = {lam:.4g} 1/s){top}")


def identify_closed_loop_mode(history, experiment: Experiment, reference: Mode, dt_s: float,
                              amplitude_deg: float) -> ModeMatch:
    """ERA on the free response of ``history`` (a closed-loop doublet run) for ``experiment``'s mode."""
    t = history["t_s"].to_numpy()
    step = max(1, int(round(1.0 / (experiment.sample_hz * (t[1] - t[0])))))
    sel = np.nonzero((t >= experiment.fit_start_s - 1e-9) & (t <= experiment.fit_end_s + 1e-9))[0][::step]
    Y = np.vstack([history[c].to_numpy()[sel] for c in experiment.channels])
    roots = era_roots(t[sel], Y, experiment.order)
    return match_mode(experiment.mode, roots, reference, dt_s, experiment.describe(amplitude_deg))


def identified_checks(match: ModeMatch, tol: Tolerances, loop: str) -> list[Check]:
    """The identified mode against the analytic closed loop, with the open-loop identification
    classes (``[modes]`` omega_rel, zeta_abs, roll_tau_rel of ``tolerances.toml``)."""
    ident = tol.identification
    stage = "sas_identified"
    pre = f"sas.{loop}.identified.{match.name}"
    if match.omega_error_rel is not None:
        return [Check(f"{pre}.wn_rad_s", stage, 100 * abs(match.omega_error_rel), 100 * ident.omega_rel, "%",
                      abs(match.omega_error_rel) <= ident.omega_rel, reference=match.linear.wn_rad_s,
                      measured=match.identified.wn_rad_s, note=match.experiment),
                Check(f"{pre}.zeta", stage, abs(match.zeta_error), ident.zeta_abs, "",
                      abs(match.zeta_error) <= ident.zeta_abs, reference=match.linear.zeta,
                      measured=match.identified.zeta, note=match.experiment)]
    e = match.tau_error_rel
    return [Check(f"{pre}.tau_s", stage, 100 * abs(e), 100 * ident.roll_tau_rel, "%", abs(e) <= ident.roll_tau_rel,
                  reference=match.linear.tau_s, measured=match.identified.tau_s, note=match.experiment)]
