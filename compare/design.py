"""The experiment design of the nonlinear runs: every constant derived from the aircraft, with its reason.

One :class:`ExperimentDesign` per aircraft and condition (:func:`design_experiments`) holds
what the JSBSim records are flown with: the integrator set, the integration steps, where the
mode-identification fits start, and how long each record is. Each value is a
:class:`Derived` (value, unit, the reason it is what it is); the design is written into
``summary.json`` and the report. Nothing here is a constant of the RQ-4A: the steps come from
the largest eigenvalue of the linear model, the fit starts from the integrator's start-up
transient at that eigenvalue, the record lengths from the modes (issue 11 extends this module
with input amplitudes, comparison windows and bands).

Integration step (:func:`integration_step`)
-------------------------------------------
dt = 1/(120 k): k the smallest integer >= 1 with |lambda_max| dt <= :data:`ROOT_STEP_BOUND`
(lambda_max the largest-modulus eigenvalue of the linear model at the condition) and, for
frequency records, also omega_top dt <= :data:`BAND_STEP_BOUND` (omega_top the top of the
excited band). 120 Hz is JSBSim's default rate; its divisors keep the output rates
(60, 40, 20, 10 Hz) whole divisors of the integration rate.

Fit start (:func:`settle_frames`)
---------------------------------
An ERA fit of a free response must not see the integrator's own start-up: after the last
input change a k-step scheme takes 1 frame before the command reaches the derivatives (the
input acts one frame late), k - 1 frames until its derivative history holds no sample from
before the change, and N_par frames until its parasitic roots (radius rho at the model's
eigenvalues, :func:`rq4verify.compare.time.companion.parasitic_radius`) have decayed by
:data:`PARASITIC_DECAY`: N = 1 + (k - 1) + ceil(ln(decay)/ln(rho)). AB3 at |lambda| dt <= 0.1
has rho <= 0.27: N <= 9 frames. Measured (issue 12 study, section 1b): with the former fixed
0.02 s start, the AB3 roll tau came out -0.016 % (mission) / -0.094 % (seed) off; from 0.05 s,
-0.002 % / -0.009 %, the truncation error the companion model predicts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rq4verify.linear.errors import InputError
from rq4verify.nonlinear.integration import (JSBSIM_DEFAULTS, SCHEMES, VALIDATION_INTEGRATORS,
                                             VALIDATION_INTEGRATORS_REASON, IntegratorSet)

__all__ = ["Derived", "ExperimentDesign", "design_experiments", "integration_step",
           "largest_eigenvalue_rad_s", "settle_frames", "fit_starts", "record_output_rate_hz", "BASE_RATE_HZ",
           "OUTPUT_OVERSAMPLING", "ROOT_STEP_BOUND",
           "BAND_STEP_BOUND", "PARASITIC_DECAY", "JSBSIM_DEFAULTS"]

#: JSBSim's default integration rate [Hz]; steps are 1/(120 k).
BASE_RATE_HZ = 120.0
#: Largest |lambda_max| dt. AB3's relative root error is 3/8 (|lambda| dt)^3 to leading order
#: (its error constant, Hairer, Norsett & Wanner 1993, III.2): <= 4.2e-4 at 0.1, i.e. tau within
#: 0.04 % and zeta within ~4e-4 (1/25 of the 0.01 zeta and 1/50 of the 2 % tau acceptance); and
#: 5.4 times inside its real-axis stability limit 0.545 (5.8 for the oscillatory modes). Measured in
#: JSBSim (issue 12 study, section 3): the seed condition flown at 90 Hz, |lambda| dt = 0.085,
#: SP zeta +0.00039, roll tau -0.025 %.
ROOT_STEP_BOUND = 0.10
#: Largest omega_top dt of a frequency record: AB3 then errs by <= 0.006 dB and 0.17 deg per
#: integration in the chain (issue 12 study, freq_error), against the 0.5 dB / 3 deg checks.
BAND_STEP_BOUND = 0.20
#: Oversampling of a frequency record's output: pi x rate >= this x the highest frequency the
#: record excites (its top line) or rings at (the largest eigenvalue). The lines are read off
#: the DFT of whole multisine periods, exact for any content below the Nyquist frequency; the
#: factor keeps the top line and the fastest mode at a quarter of it or less, so that nothing
#: the aircraft does aliases onto a line.
OUTPUT_OVERSAMPLING = 4.0
#: Factor by which the integrator's parasitic start-up transients must have decayed when an
#: identification fit starts: a start-up transient is itself a fraction |lambda| dt of the
#: response to the input change, so 1e-3 of it leaves < 1e-4 of the response, below the
#: identification's own residuals (1e-5 in zeta).
PARASITIC_DECAY = 1e-3


@dataclass(frozen=True)
class Derived:
    """A design value, its unit and why it is what it is."""

    value: float
    unit: str
    reason: str

    def to_dict(self) -> dict:
        return {"value": self.value, "unit": self.unit, "reason": self.reason}


def largest_eigenvalue_rad_s(linear_model) -> complex:
    """The largest-modulus eigenvalue [1/s] of the longitudinal and lateral models."""
    eig = _eigenvalues(linear_model)
    return complex(eig[np.argmax(np.abs(eig))])


def integration_step(lambda_max_rad_s: float, omega_top_rad_s: float | None = None,
                     base_rate_hz: float = BASE_RATE_HZ) -> tuple[float, int]:
    """(dt [s], k): dt = 1/(base_rate k), the smallest k >= 1 meeting both step bounds."""
    need = abs(lambda_max_rad_s) / ROOT_STEP_BOUND
    if omega_top_rad_s is not None:
        need = max(need, omega_top_rad_s / BAND_STEP_BOUND)
    if not math.isfinite(need):
        raise InputError("the linear model has a non-finite eigenvalue: check the data file")
    k = max(1, math.ceil(need / base_rate_hz - 1e-12))
    return 1.0 / (base_rate_hz * k), k


def record_output_rate_hz(dt_s: float, omega_top_rad_s: float, lambda_max_rad_s: float) -> float:
    """Output rate [Hz] of a frequency record: the lowest whole number of Hz that divides the
    integration rate 1/dt_s with pi x rate >= :data:`OUTPUT_OVERSAMPLING` x max(omega_top,
    abs(lambda_max)) (whole Hz: every multisine period, a whole number of seconds, then holds a
    whole number of samples)."""
    rate = int(round(1.0 / dt_s))
    need = OUTPUT_OVERSAMPLING * max(omega_top_rad_s, abs(lambda_max_rad_s)) / math.pi
    return float(min(d for d in range(1, rate + 1) if rate % d == 0 and d >= need - 1e-9))


def settle_frames(integrators: IntegratorSet, eigenvalues, dt_s: float,
                  decay: float = PARASITIC_DECAY) -> int:
    """Frames after the last input change before a free response is the model's own.

    1 (input delay) + (k - 1) (derivative history) + N_par (parasitic decay), k and N_par the
    largest over the four schemes of ``integrators`` and the ``eigenvalues`` [1/s].
    """
    from .time.companion import parasitic_radius

    schemes = {SCHEMES[c] for c in integrators.codes}
    k = max(s.steps for s in schemes)
    rho = max((parasitic_radius(lam, dt_s, s) for s in schemes for lam in eigenvalues), default=0.0)
    if rho >= 1.0:
        raise InputError(f"{integrators.label} is unstable at dt = {dt_s:.5g} s for this aircraft "
                         f"(parasitic root {rho:.3f}); use a smaller step")
    n_par = 0 if rho <= 0.0 else math.ceil(math.log(decay) / math.log(rho) - 1e-9)
    return 1 + (k - 1) + n_par


@dataclass(frozen=True, eq=False)
class ExperimentDesign:
    """How the JSBSim records of one aircraft at one condition are flown and fitted.

    Attributes
    ----------
    integrators : IntegratorSet
        JSBSim's integration schemes of every validation run.
    integrators_reason : str
    dt : Derived
        Integration step of the time-domain and mode-identification runs [s].
    frequency_dt : Derived
        Integration step of the frequency records [s].
    lambda_max_rad_s : complex
        Largest-modulus eigenvalue of the linear model [1/s].
    settle_frames : Derived
        Frames after the last input change before an identification fit starts [-].
    fit_start_s : dict of Derived
        Per identification experiment: the fit start after the doublet ends [s].
    record_length_s : dict of Derived
        Per record: its duration [s] and why.
    bias_dt : Derived
        Step of the default-integrator bias experiment (JSBSim's default 1/120 s) [s].
    bias_settle_frames : Derived
        :attr:`settle_frames` for JSBSim's default integrators at :attr:`bias_dt` [-].
    bias_fit_start_s : dict of Derived
        :attr:`fit_start_s` of the default-integrator bias experiments [s].
    """

    integrators: IntegratorSet
    integrators_reason: str
    dt: Derived
    frequency_dt: Derived
    lambda_max_rad_s: complex
    settle_frames: Derived
    fit_start_s: dict = field(default_factory=dict)
    record_length_s: dict = field(default_factory=dict)
    bias_dt: Derived | None = None
    bias_settle_frames: Derived | None = None
    bias_fit_start_s: dict = field(default_factory=dict)

    @property
    def dt_s(self) -> float:
        return self.dt.value

    @property
    def frequency_dt_s(self) -> float:
        return self.frequency_dt.value

    def to_dict(self) -> dict:
        return {"integrators": self.integrators.to_dict(), "integrators_reason": self.integrators_reason,
                "dt_s": self.dt.to_dict(), "frequency_dt_s": self.frequency_dt.to_dict(),
                "lambda_max_rad_s": [self.lambda_max_rad_s.real, self.lambda_max_rad_s.imag],
                "settle_frames": self.settle_frames.to_dict(),
                "fit_start_s": {k: v.to_dict() for k, v in self.fit_start_s.items()},
                "record_length_s": {k: v.to_dict() for k, v in self.record_length_s.items()},
                "bias_dt_s": None if self.bias_dt is None else self.bias_dt.to_dict(),
                "bias_settle_frames": (None if self.bias_settle_frames is None
                                       else self.bias_settle_frames.to_dict()),
                "bias_fit_start_s": {k: v.to_dict() for k, v in self.bias_fit_start_s.items()}}


def _eigenvalues(linear_model) -> np.ndarray:
    return np.concatenate([np.linalg.eigvals(np.asarray(linear_model.longitudinal.A)),
                           np.linalg.eigvals(np.asarray(linear_model.lateral.A))])


def fit_starts(settle: int, dt_s: float) -> dict:
    """``{mode: Derived}``: fit start after each doublet [s], the later of the experiment's
    physics start and ``settle`` frames of ``dt_s``, rounded up to the fitted samples' grid
    (:data:`rq4verify.compare.time.modefit.EXPERIMENTS`)."""
    from rq4verify.linear.signals import divisor_output_rate_hz

    from .time.modefit import EXPERIMENTS

    out = {}
    for mode, e in EXPERIMENTS.items():
        rate = e.decimate_hz or divisor_output_rate_hz(dt_s, e.output_rate_hz)
        frames_s = settle * dt_s
        start = math.ceil(max(e.physics_start_s, frames_s) * rate - 1e-9) / rate
        if e.physics_start_s >= frames_s:
            why = f"{e.physics_start_reason} (later than the integrator's {settle} frames)"
        else:
            why = (f"{settle} frames of {dt_s:.5g} s: the integrator's start-up after the doublet "
                   f"(settle_frames)")
        out[mode] = Derived(float(start), "s", why)
    return out


def design_experiments(linear_model, integrators: IntegratorSet = VALIDATION_INTEGRATORS,
                       omega_top_rad_s: float | None = None, record_lengths: dict | None = None,
                       fixed_dt_s: float | None = None) -> ExperimentDesign:
    """The :class:`ExperimentDesign` of ``linear_model``'s aircraft at its condition.

    Parameters
    ----------
    linear_model : LinearModel
        The model at the condition (the altitude-coupled one has the same fast roots).
    integrators : IntegratorSet
    omega_top_rad_s : float, optional
        Top of the excited frequency band [rad/s] (default: the channel bands of
        :func:`rq4verify.compare.frequency.excitation.channel_band`).
    record_lengths : dict, optional
        ``{record: Derived}`` to include (the plan of records adds its own).
    fixed_dt_s : float, optional
        Fly every record at this step instead of the derived one (e.g. JSBSim's default
        1/120 s with its default integrators, to see their bias).
    """
    from .frequency.excitation import channel_band

    lam = largest_eigenvalue_rad_s(linear_model)
    if omega_top_rad_s is None:
        tops = []
        for surface in ("elevator", "aileron", "rudder"):
            try:
                tops.append(channel_band(linear_model, surface).omega_hi_rad_s)
            except InputError:   # no band without its modes: the frequency stage says so itself
                pass
        omega_top_rad_s = max(tops, default=None)
    if fixed_dt_s is None:
        dt, k = integration_step(abs(lam))
        fdt, fk = integration_step(abs(lam), omega_top_rad_s)
        dt_d = Derived(dt, "s", f"1/({BASE_RATE_HZ:g} x {k}): abs(lambda_max) dt = {abs(lam) * dt:.3f} "
                                f"<= {ROOT_STEP_BOUND:g} (abs(lambda_max) = {abs(lam):.4g} 1/s)")
        top = ("" if omega_top_rad_s is None else
               f" and omega_top dt = {omega_top_rad_s * fdt:.3f} <= {BAND_STEP_BOUND:g} (omega_top = "
               f"{omega_top_rad_s:.4g} rad/s)")
        fdt_d = Derived(fdt, "s", f"1/({BASE_RATE_HZ:g} x {fk}): abs(lambda_max) dt = "
                                  f"{abs(lam) * fdt:.3f} <= {ROOT_STEP_BOUND:g}{top}")
    else:
        dt = fdt = float(fixed_dt_s)
        dt_d = fdt_d = Derived(dt, "s", f"fixed by the caller (abs(lambda_max) dt = {abs(lam) * dt:.3f})")
    eig = _eigenvalues(linear_model)
    n = settle_frames(integrators, eig, dt)
    k_hist = max(s.steps for s in integrators.schemes)
    sf = Derived(float(n), "frames", f"1 frame input delay + {k_hist - 1} frames of derivative "
                                     f"history + parasitic roots decayed by {PARASITIC_DECAY:g} "
                                     f"({integrators.label} at abs(lambda) dt <= {abs(lam) * dt:.3f})")
    bias_dt = 1.0 / BASE_RATE_HZ
    nb = settle_frames(JSBSIM_DEFAULTS, eig, bias_dt)
    return ExperimentDesign(
        integrators=integrators,
        integrators_reason=(VALIDATION_INTEGRATORS_REASON if integrators == VALIDATION_INTEGRATORS
                            else f"{integrators.label}, chosen by the caller"),
        dt=dt_d, frequency_dt=fdt_d, lambda_max_rad_s=lam, settle_frames=sf,
        fit_start_s=fit_starts(n, dt), record_length_s=dict(record_lengths or {}),
        bias_dt=Derived(bias_dt, "s", "JSBSim's default step, with its default integrators "
                                      f"{JSBSIM_DEFAULTS.label}: what users fly"),
        bias_settle_frames=Derived(float(nb), "frames", f"settle_frames of {JSBSIM_DEFAULTS.label} "
                                                        f"at {bias_dt:.5g} s"),
        bias_fit_start_s=fit_starts(nb, bias_dt))
