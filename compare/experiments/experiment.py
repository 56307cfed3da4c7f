"""Identification experiments: a doublet from trim, then an ERA fit of the free response.

One :class:`Experiment` type for the open loop (:func:`identification_experiments`: the four
experiments of the main job, from the airframe's modes) and the closed loop
(:func:`closed_loop_experiment`: the mode a SAS loop damps, from the closed loop's roots).
Everything comes from the aircraft's own linear model: the doublet's half-width puts the mode
at the doublet's spectral peak, the fit starts once the faster modes have decayed and lasts
until the mode has, the ERA order counts the roots still present, and the fitted samples are
as dense as the fastest of them needs. The fit itself is
:func:`rq4verify.compare.time.modefit.fit_roots` (analysis); the record that flies an
experiment is planned by :func:`rq4verify.compare.experiments.plans.mode_record`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rq4verify.linear.sas import LOOP_KINDS, ClosedLoopModel
from rq4verify.linear.signals import divisor_output_rate_hz
from rq4verify.vocabulary import SUBSYSTEM_MODES

from .rules import BASE_RATE_HZ, Derived

__all__ = ["Experiment", "identification_experiments", "closed_loop_experiment", "DOUBLET_OMEGA_T",
           "MODE_DECAY", "FIT_PERIODS", "SAMPLES_PER_PERIOD", "MIN_FIT_SAMPLES", "subsystem_roots"]


@dataclass(frozen=True)
class Experiment:
    """A mode-identification experiment: a doublet from trim, then an ERA fit of the free response.

    Attributes
    ----------
    mode, surface : str
    width_s : float
        Doublet half-width [s] (+amplitude for width_s, -amplitude for width_s).
    channels : tuple of str
        History columns fitted together.
    order : int
        ERA model order.
    physics_start_s : float
        Earliest fit start after the doublet ends [s], set by the aircraft's other modes
        (0: only the integrator's start-up bounds it, :func:`rq4verify.compare.experiments.rules.settle_frames`;
        the design takes the later of the two for the open loop).
    physics_start_reason : str
    fit_length_s : float
        Length of the fitted free response [s].
    fit_rate_hz : float
        Rate [Hz] of the fitted samples.
    output_rate_hz : float
        Logging rate asked of the record [Hz] (rounded up to a divisor of the integration rate).
    duration_s : float
        Record length [s].
    closed_loop : bool
        Flown with the SAS loops closed (:func:`closed_loop_experiment`).
    """

    mode: str
    surface: str
    width_s: float
    channels: tuple
    order: int
    physics_start_s: float
    fit_length_s: float
    fit_rate_hz: float
    output_rate_hz: float
    duration_s: float
    physics_start_reason: str = ""
    closed_loop: bool = False

    @property
    def doublet_end_s(self) -> float:
        return 2.0 * self.width_s

    def fit_window_s(self, fit_start_s: float | None = None) -> tuple[float, float]:
        """(start, end) [s] of the fit from the doublet's start; ``fit_start_s`` after the
        doublet's end (default: :attr:`physics_start_s`)."""
        t0 = self.doublet_end_s + (self.physics_start_s if fit_start_s is None else fit_start_s)
        return t0, t0 + self.fit_length_s

    def logged_fit_rate_hz(self, dt_s: float) -> float:
        """The grid [Hz] the fitted samples sit on in a record flown at ``dt_s`` [s]."""
        if self.fit_rate_hz == self.output_rate_hz:
            return divisor_output_rate_hz(dt_s, self.output_rate_hz)
        return self.fit_rate_hz

    def describe(self, amplitude_deg: float, fit_start_s: float | None = None, integrators=None) -> str:
        """What was flown and fitted, in words (the checks' note)."""
        t0, t1 = self.fit_window_s(fit_start_s)
        if self.closed_loop:
            return (f"{self.surface} doublet 2 x {self.width_s:.3g} s, {amplitude_deg:g} deg, loops closed; "
                    f"ERA order {self.order} on {', '.join(self.channels)}, {t0:.3g}-{t1:.3g} s at "
                    f"{self.fit_rate_hz:.3g} Hz")
        ints = "" if integrators is None else f", JSBSim integrators {integrators.label}"
        return (f"{self.surface} doublet 2x{self.width_s:.3g} s, {amplitude_deg:g} deg; ERA order {self.order} on "
                f"{', '.join(self.channels)} {t0:.4g}..{t1:.4g} s{ints}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


# ---------------------------------------------------------------------------------------------
# Open loop (issue 11): doublet, fit window, sample rate and ERA order from the aircraft's modes.
# ---------------------------------------------------------------------------------------------

#: A doublet of half-width T has the amplitude spectrum 4 A sin^2(omega T / 2) / omega, largest at
#: omega T = 2.331 (the root of tan(x/2) = x); the half-width that puts a mode's frequency at the
#: doublet's spectral peak is T = 2.331 / omega (Tischler & Remple, *Aircraft and Rotorcraft System
#: Identification*, 2nd ed. 2012, sec. 5.8, the doublet's "2.33/T" frequency). Real modes: omega = 1/tau.
DOUBLET_OMEGA_T = 2.331
#: A mode is gone from a free response once its envelope has decayed by this factor (the same
#: 1e-3 as :data:`PARASITIC_DECAY`: what is left is < 1e-3 of the response, below the identification's
#: residuals); a fit of a slower mode starts there, and a fit of a mode ends there.
MODE_DECAY = 1e-3
#: Longest fit of a lightly damped mode: this many damped periods (its decay to MODE_DECAY
#: may take thousands of seconds; ten periods pin the frequency to 1e-5 in a noise-free run).
FIT_PERIODS = 10.0
#: Samples per damped period of the fastest mode in the fitted samples (well inside Nyquist's 2).
SAMPLES_PER_PERIOD = 16.0
#: Fewest fitted samples: the ERA Hankel matrix then has >= 130 block rows.
MIN_FIT_SAMPLES = 400

#: Per experiment: (surface, fitted channels, the mode whose doublet it is, modes that must
#: have decayed before the fit starts).
_IDENTIFICATION = {
    "short_period": ("elevator", ("alpha_deg", "q_dps"), "short_period", ()),
    "phugoid": ("elevator", ("u_mps", "theta_deg", "h_m"), "short_period", ("short_period",)),
    "dutch_roll": ("rudder", ("beta_deg", "r_dps", "p_dps"), "dutch_roll", ("roll",)),
    "roll": ("aileron", ("p_dps", "r_dps", "beta_deg"), "roll", ()),
}


def _mode_omega(mode) -> float:
    """Frequency scale [rad/s] of a mode: omega_n of a pair, 1/|tau| of a real root."""
    return mode.wn_rad_s if mode.wn_rad_s is not None else abs(mode.eigenvalue.real)


def _decay_time_s(mode, decay: float = MODE_DECAY) -> float:
    """Time [s] for ``mode``'s envelope to decay by ``decay`` (inf for a neutral or unstable mode)."""
    sigma = -mode.eigenvalue.real
    return math.inf if sigma <= 0.0 else math.log(1.0 / decay) / sigma


def _fit_rate_hz(fastest_rad_s: float, length_s: float, base_rate_hz: float = BASE_RATE_HZ) -> float:
    """The lowest divisor of the base rate [Hz] giving SAMPLES_PER_PERIOD samples per period of
    ``fastest_rad_s`` and MIN_FIT_SAMPLES samples over ``length_s``."""
    need = max(SAMPLES_PER_PERIOD * fastest_rad_s / (2.0 * math.pi), MIN_FIT_SAMPLES / length_s)
    rate = int(round(base_rate_hz))
    return float(min((d for d in range(1, rate + 1) if rate % d == 0 and d >= need - 1e-9), default=rate))


def identification_experiments(linear_model, settle_s: float = 0.0) -> tuple[dict, dict]:
    """The four identification experiments of ``linear_model``'s aircraft, from its modes.

    ``settle_s`` [s]: the longest integrator start-up (:func:`settle_frames` x dt) of the runs
    that fly these experiments (the record covers it).

    Returns
    -------
    (experiments, reasons) : dict, dict
        ``{mode: Experiment}`` and
        ``{mode: {quantity: Derived}}`` (doublet half-width, physics fit start, fit length,
        sample rate, ERA order, record length), each with its reason.

    Rules
    -----
    * doublet half-width T = :data:`DOUBLET_OMEGA_T` / omega of the experiment's mode (the phugoid
      is excited by the short-period doublet: a doublet at its own frequency would take V out of
      small perturbations long before its fit);
    * the fit starts when the faster modes of the fitted channels have decayed by
      :data:`MODE_DECAY` (phugoid: the short period; Dutch roll: the roll subsidence), else as soon
      as the integrator allows (:func:`settle_frames`);
    * the fit ends when the mode has decayed by :data:`MODE_DECAY`, at most :data:`FIT_PERIODS`
      damped periods;
    * ERA order = the number of roots of the subsystem's modes still present at the fit start
      (a missing root biases the others: an order-3 roll fit without the spiral put the roll tau
      of the published aircraft 0.6-0.7 % off, on the linear model's own response), plus one at
      s = 0 for the steady state of the drift that FGTrim's residual accelerations start (without
      it the RQ-4A's order-3 phugoid fit picked a wrong root, 98 % off);
    * fitted samples at :func:`_fit_rate_hz` of the fastest mode present.
    """
    modes = linear_model.modes
    experiments, reasons = {}, {}
    for name, (surface, channels, doublet_mode, wait_for) in _IDENTIFICATION.items():
        mode = getattr(modes, name)
        dm = getattr(modes, doublet_mode)
        if mode is None or dm is None:
            continue
        sub = "longitudinal" if surface == "elevator" else "lateral"
        width = DOUBLET_OMEGA_T / _mode_omega(dm)
        width_d = Derived(width, "s", f"{DOUBLET_OMEGA_T:g} / omega of the {doublet_mode.replace('_', ' ')} "
                                      f"({_mode_omega(dm):.4g} rad/s): its frequency at the doublet's "
                                      f"spectral peak")
        start, why = 0.0, ""
        for w in wait_for:
            wm = getattr(modes, w)
            if wm is not None and _decay_time_s(wm) > start:
                start = _decay_time_s(wm)
                why = (f"the {w.replace('_', ' ')} decayed by {MODE_DECAY:g}: ln({1 / MODE_DECAY:g}) / "
                       f"{-wm.eigenvalue.real:.4g} 1/s")
        present = [getattr(modes, m) for m in SUBSYSTEM_MODES[sub]
                   if getattr(modes, m) is not None and m not in wait_for]
        order = sum(2 if m.wn_rad_s is not None else 1 for m in present) + 1
        if sub == "longitudinal" and modes.height is None:
            order += 1   # JSBSim flies through the density gradient: its height mode is there
        decay = _decay_time_s(mode)
        if mode.period_s is not None and FIT_PERIODS * mode.period_s < decay:
            length = FIT_PERIODS * mode.period_s
            len_why = f"{FIT_PERIODS:g} damped periods of {mode.period_s:.4g} s (it decays more slowly)"
        else:
            length = decay
            len_why = f"until the {name.replace('_', ' ')} has decayed by {MODE_DECAY:g}"
        fastest = max(abs(m.eigenvalue) for m in present)
        rate = _fit_rate_hz(fastest, length)
        duration = 2.0 * width + max(start, settle_s) + length
        exp = Experiment(mode=name, surface=surface, width_s=width, channels=channels, order=order,
                         physics_start_s=start, physics_start_reason=why, fit_length_s=length,
                         fit_rate_hz=rate, output_rate_hz=rate, duration_s=duration)
        experiments[name] = exp
        reasons[name] = {
            "doublet_half_width_s": width_d,
            "fit_start_s": Derived(start, "s", why or "no faster mode in the fitted channels: "
                                                      "only the integrator's start-up (settle_frames)"),
            "fit_length_s": Derived(length, "s", len_why),
            "order": Derived(float(order), "roots", "the roots of the modes still present at the fit "
                                                    "start (" + ", ".join(m.name for m in present) +
                                                    ") and one at s = 0: the steady state of the drift "
                                                    "FGTrim's residual accelerations start" +
                                                    ("; and the height mode, which JSBSim's run through "
                                                     "the density gradient has and this model lacks"
                                                     if sub == "longitudinal" and modes.height is None
                                                     else "")),
            "sample_rate_hz": Derived(rate, "Hz", f"{SAMPLES_PER_PERIOD:g} samples per period of the "
                                                  f"fastest mode present ({fastest:.4g} rad/s) and >= "
                                                  f"{MIN_FIT_SAMPLES} fitted samples"),
            "record_length_s": Derived(duration, "s", "the doublet, the fit start (or the integrator's "
                                                      "start-up frames if later) and the fit"),
        }
    return experiments, reasons


# ---------------------------------------------------------------------------------------------
# Closed loop: the mode a SAS loop damps, from the closed loop's roots.
# ---------------------------------------------------------------------------------------------

#: Channels of each identified closed-loop mode.
_CLOSED_LOOP_CHANNELS = {"dutch_roll": ("beta_deg", "r_dps", "p_dps"), "short_period": ("alpha_deg", "q_dps"),
                         "roll": ("p_dps", "r_dps", "beta_deg")}


def closed_loop_experiment(cl: ClosedLoopModel, loop: str) -> Experiment:
    """The identification experiment of loop ``loop``'s mode on closed loop ``cl``.

    All from the analytic closed loop, nothing fixed per aircraft: a doublet of half-width
    T = :data:`DOUBLET_OMEGA_T` / omega_m on the loop's surface, omega_m the mode's frequency
    (1/tau for the roll subsidence); the fit starts when every root more than three times
    faster than the mode has decayed by e^-5 after the doublet, and lasts until the mode's
    envelope has decayed to 1 % (at most six periods); the ERA order is the number of
    closed-loop roots still above 1e-3 of their start at the fit's start, and the record is
    decimated to about 40 samples per period of the fastest of them (logged at 10 Hz or more).
    """
    kind = LOOP_KINDS[loop]
    mode = getattr(cl.modes, kind.mode)
    lam = mode.eigenvalue
    w_m = mode.wn_rad_s if mode.wn_rad_s is not None else abs(lam.real)
    width = DOUBLET_OMEGA_T / w_m
    roots = subsystem_roots(cl, kind.subsystem)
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
    return Experiment(mode=kind.mode, surface=kind.surface, width_s=width, channels=_CLOSED_LOOP_CHANNELS[kind.mode],
                      order=max(order, 2 if mode.wn_rad_s is not None else 1), physics_start_s=settle,
                      fit_length_s=length, fit_rate_hz=sample_hz, output_rate_hz=max(sample_hz, 10.0),
                      duration_s=start + length + 1.0,
                      physics_start_reason="the roots three times faster than the mode decayed by e^-5",
                      closed_loop=True)


def subsystem_roots(cl: ClosedLoopModel, sub: str) -> np.ndarray:
    """Closed-loop roots of subsystem ``sub``: its airframe modes and its FCS states' branches."""
    own = SUBSYSTEM_MODES[sub]
    aug = cl.augmented[sub]
    fcs = set(aug.states[len(aug.airframe_states):])
    return np.array([z for k, z in cl.closed_loop_modes.roots.items()
                     if k.rstrip("+-") in own or k in fcs])
