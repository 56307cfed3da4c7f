"""The step and output-rate rules of the nonlinear runs: integration steps, output rates, fit starts.

Every value is a :class:`Derived` (value, unit, the reason it is what it is), from the
aircraft's own linear model: the steps come from its largest eigenvalue, the fit starts from
the integrator's start-up transient at that eigenvalue. :mod:`.design` assembles them, with
the identification experiments (:mod:`.experiment`) and the input amplitudes
(:mod:`.amplitudes`), into one :class:`~rq4verify.compare.experiments.design.ExperimentDesign`.

Integration step (:func:`integration_step`, :func:`frequency_record_step`)
--------------------------------------------------------------------------
Time-domain and identification records: dt = 1/(120 k), k the smallest integer >= 1 with
|lambda_max| dt <= :data:`ROOT_STEP_BOUND` (lambda_max the largest-modulus eigenvalue of the
linear model at the condition): never coarser than JSBSim's default 1/120 s, the step users fly
the model at and the one those checks were measured at.

Frequency records: each at the coarsest step its own band and the aircraft's roots allow,
dt = m/120 with m the largest divisor of 120 meeting |lambda_max| dt <= :data:`ROOT_STEP_BOUND`
and omega_top dt <= :data:`BAND_STEP_BOUND` (omega_top the top of the band the record excites),
or 1/(120 k) as above when even m = 1 is too coarse. The bounds are the accuracy argument
(AB3's root error at the fastest mode, its error at the top line); the records' errors are
checked all the same (the one-step input delay and the estimated integration error at each
record's own step, :mod:`rq4verify.compare.frequency.validation`). m divides 120 so that the
integration rate is a whole number of Hz: the whole-second multisine periods then hold whole
steps, and the output rates (whole Hz) divide it. 120 Hz is JSBSim's default rate.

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
from dataclasses import dataclass

import numpy as np

from rq4verify.errors import InputError
from rq4verify.nonlinear.integration import SCHEMES, IntegratorSet

from ..time.companion import parasitic_radius

__all__ = ["Derived", "integration_step", "frequency_record_step", "largest_eigenvalue_rad_s",
           "eigenvalues", "settle_frames", "record_output_rate_hz", "BASE_RATE_HZ", "OUTPUT_OVERSAMPLING",
           "ROOT_STEP_BOUND", "BAND_STEP_BOUND", "PARASITIC_DECAY"]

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
    eig = eigenvalues(linear_model)
    return complex(eig[np.argmax(np.abs(eig))])


def eigenvalues(linear_model) -> np.ndarray:
    """Every eigenvalue [1/s] of the longitudinal and lateral models."""
    return np.concatenate([np.linalg.eigvals(np.asarray(linear_model.longitudinal.A)),
                           np.linalg.eigvals(np.asarray(linear_model.lateral.A))])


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


def frequency_record_step(lambda_max_rad_s: float, omega_top_rad_s: float | None,
                          base_rate_hz: float = BASE_RATE_HZ, coarser: bool = True) -> Derived:
    """The step [s] of a frequency record exciting up to ``omega_top_rad_s`` [rad/s], with its reason.

    dt = m / base_rate, m the largest whole divisor of the base rate with abs(lambda_max) dt <=
    :data:`ROOT_STEP_BOUND` and omega_top dt <= :data:`BAND_STEP_BOUND` (the integration rate
    base_rate / m stays a whole number of Hz: whole-second multisine periods hold whole steps and
    whole-Hz output rates divide it); when m = 1 is already too coarse, 1/(base_rate k) as
    :func:`integration_step`. ``omega_top_rad_s`` None: the root bound alone.

    ``coarser`` False: never coarser than 1/base_rate (m = 1), for the records that carry the
    modes' resonances (above the sweep's split, :attr:`SweepSettings.split_rad_s`). Measured with
    m > 1 there too (NT-33A, 747 FC9 and FC3 high bands at omega_top dt up to 0.2): every check
    still passed, but the integration error the estimate predicts came into the checks (NT-33A
    theta/de phase +0.26 deg, 747 FC9 beta/dr +0.32 deg, its roll tau 1.91 -> 2.20 % of 3 %);
    below the split the band term is tiny (omega_top dt <= 0.05 at 10 Hz) and nothing moved by
    more than 1e-4 (RQ-4A mission).
    """
    lam = abs(lambda_max_rad_s)
    top = 0.0 if omega_top_rad_s is None else float(omega_top_rad_s)

    def why(dt: float) -> str:
        band = ("" if omega_top_rad_s is None else
                f" and omega_top dt = {top * dt:.3f} <= {BAND_STEP_BOUND:g} (omega_top = {top:.4g} "
                f"rad/s, the top of the record's band)")
        return (f"abs(lambda_max) dt = {lam * dt:.3f} <= {ROOT_STEP_BOUND:g} (abs(lambda_max) = "
                f"{lam:.4g} 1/s){band}")

    dt, k = integration_step(lam, omega_top_rad_s, base_rate_hz)
    if k > 1:
        return Derived(dt, "s", f"1/({base_rate_hz:g} x {k}): {why(dt)}")
    if not coarser:
        return Derived(dt, "s", f"1/{base_rate_hz:g}, JSBSim's default (a record above the split, "
                                f"through the modes' resonances, is never flown coarser): {why(dt)}")
    rate = int(round(base_rate_hz))
    m = max(d for d in range(1, rate + 1) if rate % d == 0
            and lam * d / base_rate_hz <= ROOT_STEP_BOUND * (1 + 1e-12)
            and top * d / base_rate_hz <= BAND_STEP_BOUND * (1 + 1e-12))
    dt = m / base_rate_hz
    return Derived(dt, "s", f"{m}/{base_rate_hz:g}, m the largest divisor of {rate} (a whole-Hz "
                            f"integration rate, {rate // m} Hz) with {why(dt)}")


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
    schemes = {SCHEMES[c] for c in integrators.codes}
    k = max(s.steps for s in schemes)
    rho = max((parasitic_radius(lam, dt_s, s) for s in schemes for lam in eigenvalues), default=0.0)
    if rho >= 1.0:
        raise InputError(f"{integrators.label} is unstable at dt = {dt_s:.5g} s for this aircraft "
                         f"(parasitic root {rho:.3f}); use a smaller step")
    n_par = 0 if rho <= 0.0 else math.ceil(math.log(decay) / math.log(rho) - 1e-9)
    return 1 + (k - 1) + n_par
