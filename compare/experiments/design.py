"""The experiment design of the nonlinear runs: every constant derived from the aircraft, with its reason.

One :class:`ExperimentDesign` per aircraft and condition (:func:`design_experiments`) holds
what the JSBSim records are flown with: the integrator set, the integration steps, where the
mode-identification fits start, and how long each record is. Each value is a
:class:`Derived` (value, unit, the reason it is what it is); the design is written into
``summary.json`` and the report. Nothing here is a constant of the RQ-4A: the steps come from
the largest eigenvalue of the linear model, the fit starts from the integrator's start-up
transient at that eigenvalue, the record lengths from the modes (issue 11 extends this module
with input amplitudes, comparison windows and bands).

Integration step (:func:`integration_step`, :func:`frequency_record_step`)
-------------------------------------------------------------------------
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
from dataclasses import dataclass, field

import numpy as np

from rq4verify.linear.errors import InputError
from rq4verify.nonlinear.integration import (JSBSIM_DEFAULTS, SCHEMES, VALIDATION_INTEGRATORS,
                                             VALIDATION_INTEGRATORS_REASON, IntegratorSet)

__all__ = ["Derived", "FORCED_AMPLITUDE_REASON", "ExperimentDesign", "design_experiments", "integration_step",
           "frequency_record_step",
           "identification_experiments", "input_amplitudes", "MAX_DESIGN_AMPLITUDE_DEG",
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
#: Largest designed input [deg]: the amplitude at which the small class of ``tolerances.toml``
#: was measured ([nrmse.small], the RQ-4A at both conditions); the response bounds only lower it
#: (a larger input would leave FGTrim's residual drift smaller but nothing above it is measured
#: at the small class's numbers). ``--amplitude-deg`` can still ask for any amplitude.
MAX_DESIGN_AMPLITUDE_DEG = 0.1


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
    from ..time.companion import parasitic_radius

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
        Integration step [s] of a frequency record exciting up to the top of the highest channel
        band (the finest frequency-record step; each record's own: :meth:`frequency_step`).
    lambda_max_rad_s : complex
        Largest-modulus eigenvalue of the linear model [1/s].
    settle_frames : Derived
        Frames after the last input change before an identification fit starts [-].
    fit_start_s : dict of Derived
        Per identification experiment: the fit start after the doublet ends [s].
    record_length_s : dict of Derived
        Per record: its duration [s] and why.
    frequency_record_dt : dict of Derived
        Per frequency record: its integration step [s] and why (:meth:`frequency_step` of its
        band top, filled in when the records are planned).
    fixed_dt_s : float or None
        The step every record flies when the caller fixed it (``design_experiments(fixed_dt_s=)``).
    bias_dt : Derived
        Step of the default-integrator bias experiment (JSBSim's default 1/120 s) [s].
    bias_settle_frames : Derived
        :attr:`settle_frames` for JSBSim's default integrators at :attr:`bias_dt` [-].
    bias_fit_start_s : dict of Derived
        :attr:`fit_start_s` of the default-integrator bias experiments [s].
    experiments : dict
        ``{mode: Experiment}``: the identification experiments
        (:func:`identification_experiments`).
    experiment_reasons : dict
        ``{mode: {quantity: Derived}}``: why each experiment is what it is.
    amplitude_deg : dict
        ``{surface: Derived}``: input amplitude [deg] (:func:`input_amplitudes`).
    """

    integrators: IntegratorSet
    integrators_reason: str
    dt: Derived
    frequency_dt: Derived
    lambda_max_rad_s: complex
    settle_frames: Derived
    fit_start_s: dict = field(default_factory=dict)
    record_length_s: dict = field(default_factory=dict)
    frequency_record_dt: dict = field(default_factory=dict)
    fixed_dt_s: float | None = None
    bias_dt: Derived | None = None
    bias_settle_frames: Derived | None = None
    bias_fit_start_s: dict = field(default_factory=dict)
    experiments: dict = field(default_factory=dict)
    experiment_reasons: dict = field(default_factory=dict)
    amplitude_deg: dict = field(default_factory=dict)

    def amplitude_of(self, surface: str, default: float = MAX_DESIGN_AMPLITUDE_DEG) -> float:
        """The designed input amplitude [deg] of ``surface`` (:func:`input_amplitudes`)."""
        d = self.amplitude_deg.get(surface)
        return default if d is None else d.value

    @property
    def dt_s(self) -> float:
        return self.dt.value

    @property
    def frequency_dt_s(self) -> float:
        return self.frequency_dt.value

    def frequency_step(self, omega_top_rad_s: float, coarser: bool = True) -> Derived:
        """The integration step [s] of a frequency record exciting up to ``omega_top_rad_s``
        [rad/s]: :func:`frequency_record_step` at this design's lambda_max (or the fixed step);
        ``coarser`` False: never coarser than JSBSim's default."""
        if self.fixed_dt_s is not None:
            return Derived(self.fixed_dt_s, "s", f"fixed by the caller (abs(lambda_max) dt = "
                                                 f"{abs(self.lambda_max_rad_s) * self.fixed_dt_s:.3f})")
        return frequency_record_step(abs(self.lambda_max_rad_s), omega_top_rad_s, coarser=coarser)

    def to_dict(self) -> dict:
        return {"integrators": self.integrators.to_dict(), "integrators_reason": self.integrators_reason,
                "dt_s": self.dt.to_dict(), "frequency_dt_s": self.frequency_dt.to_dict(),
                "lambda_max_rad_s": [self.lambda_max_rad_s.real, self.lambda_max_rad_s.imag],
                "settle_frames": self.settle_frames.to_dict(),
                "fit_start_s": {k: v.to_dict() for k, v in self.fit_start_s.items()},
                "record_length_s": {k: v.to_dict() for k, v in self.record_length_s.items()},
                "frequency_record_dt_s": {k: v.to_dict() for k, v in self.frequency_record_dt.items()},
                "bias_dt_s": None if self.bias_dt is None else self.bias_dt.to_dict(),
                "bias_settle_frames": (None if self.bias_settle_frames is None
                                       else self.bias_settle_frames.to_dict()),
                "bias_fit_start_s": {k: v.to_dict() for k, v in self.bias_fit_start_s.items()},
                "amplitude_deg": {k: v.to_dict() for k, v in self.amplitude_deg.items()},
                "identification": {m: {q: d.to_dict() for q, d in r.items()}
                                   for m, r in self.experiment_reasons.items()}}


def _eigenvalues(linear_model) -> np.ndarray:
    return np.concatenate([np.linalg.eigvals(np.asarray(linear_model.longitudinal.A)),
                           np.linalg.eigvals(np.asarray(linear_model.lateral.A))])


def fit_starts(settle: int, dt_s: float, experiments: dict | None = None) -> dict:
    """``{mode: Derived}``: fit start after each doublet [s], the later of the experiment's
    physics start and ``settle`` frames of ``dt_s``, rounded up to the fitted samples' grid
    (:data:`rq4verify.compare.time.modefit.EXPERIMENTS`)."""
    from rq4verify.linear.signals import divisor_output_rate_hz

    from ..time.modefit import EXPERIMENTS

    out = {}
    for mode, e in (EXPERIMENTS if experiments is None else experiments).items():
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
                       fixed_dt_s: float | None = None,
                       amplitude_deg: float | None = None) -> ExperimentDesign:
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
    amplitude_deg : float, optional
        The user's ``--amplitude-deg`` on every surface (default: :func:`input_amplitudes`).
    """
    from ..frequency.excitation import channel_band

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
        dt_d = Derived(dt, "s", f"1/({BASE_RATE_HZ:g} x {k}): abs(lambda_max) dt = {abs(lam) * dt:.3f} "
                                f"<= {ROOT_STEP_BOUND:g} (abs(lambda_max) = {abs(lam):.4g} 1/s); "
                                f"never coarser than JSBSim's default 1/{BASE_RATE_HZ:g} s, the step "
                                f"users fly and these checks were measured at")
        fdt_d = frequency_record_step(abs(lam), omega_top_rad_s, coarser=False)   # the high band's
        fdt_d = Derived(fdt_d.value, "s", fdt_d.reason + "; each frequency record at the step of its "
                                                          "own band top (frequency_record_dt)")
    else:
        dt = float(fixed_dt_s)
        dt_d = fdt_d = Derived(dt, "s", f"fixed by the caller (abs(lambda_max) dt = {abs(lam) * dt:.3f})")
    eig = _eigenvalues(linear_model)
    n = settle_frames(integrators, eig, dt)
    k_hist = max(s.steps for s in integrators.schemes)
    sf = Derived(float(n), "frames", f"1 frame input delay + {k_hist - 1} frames of derivative "
                                     f"history + parasitic roots decayed by {PARASITIC_DECAY:g} "
                                     f"({integrators.label} at abs(lambda) dt <= {abs(lam) * dt:.3f})")
    bias_dt = 1.0 / BASE_RATE_HZ
    nb = settle_frames(JSBSIM_DEFAULTS, eig, bias_dt)
    experiments, reasons = identification_experiments(linear_model, max(n * dt, nb * bias_dt))
    return ExperimentDesign(
        integrators=integrators,
        integrators_reason=(VALIDATION_INTEGRATORS_REASON if integrators == VALIDATION_INTEGRATORS
                            else f"{integrators.label}, chosen by the caller"),
        dt=dt_d, frequency_dt=fdt_d, lambda_max_rad_s=lam, settle_frames=sf,
        fixed_dt_s=None if fixed_dt_s is None else float(fixed_dt_s),
        fit_start_s=fit_starts(n, dt, experiments), record_length_s=dict(record_lengths or {}),
        bias_dt=Derived(bias_dt, "s", "JSBSim's default step, with its default integrators "
                                      f"{JSBSIM_DEFAULTS.label}: what users fly"),
        bias_settle_frames=Derived(float(nb), "frames", f"settle_frames of {JSBSIM_DEFAULTS.label} "
                                                        f"at {bias_dt:.5g} s"),
        bias_fit_start_s=fit_starts(nb, bias_dt, experiments),
        experiments=experiments, experiment_reasons=reasons,
        amplitude_deg=input_amplitudes(linear_model, forced_deg=amplitude_deg))


# ---------------------------------------------------------------------------------------------
# Mode-identification experiments (issue 11): doublet, fit window, sample rate and ERA order
# from the aircraft's own modes.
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

#: The modes of each subsystem (the heading integrator psi is not observable in beta, p, r).
_SUBSYSTEM_MODES = {"longitudinal": ("short_period", "phugoid", "height"),
                    "lateral": ("roll", "spiral", "dutch_roll")}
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
        ``{mode: Experiment}`` (:class:`rq4verify.compare.time.modefit.Experiment`) and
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
    from ..time.modefit import Experiment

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
        present = [getattr(modes, m) for m in _SUBSYSTEM_MODES[sub]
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
        exp = Experiment(name, surface, width, duration, channels, start, why, length, None, order, rate)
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
# Input amplitudes (issue 11): per surface, from the linear model's response size.
# ---------------------------------------------------------------------------------------------

#: Designed amplitudes are rounded down to 1, 2, 5 x 10^k deg: a printed amplitude is exact, and
#: a small change of the model does not move it.
_GRID = (1.0, 2.0, 5.0)
#: The reason of an amplitude the user forced (``--amplitude-deg``), on every surface.
FORCED_AMPLITUDE_REASON = "forced by --amplitude-deg"


def _round_down_125(x: float) -> float:
    """The largest 1, 2, 5 x 10^k <= x (x > 0)."""
    k = math.floor(math.log10(x))
    for m in reversed(_GRID):
        v = m * 10.0 ** k
        if v <= x * (1 + 1e-12):
            return float(f"{v:.12g}")
    return float(f"{10.0 ** (k - 1) * 5:.12g}")


def input_amplitudes(linear_model, tol=None, forced_deg: float | None = None) -> dict:
    """``{surface: Derived}``: the input amplitude [deg] of each surface's steps, ramps and doublets.

    The largest 1-2-5 amplitude <= :data:`MAX_DESIGN_AMPLITUDE_DEG` whose linear step and ramp
    responses (the model linear in the input: sizes scale with it) stay inside the small class of
    ``[nrmse]`` over their windows: peak |dV/V| <= speed_rel and peak |alpha|, |beta| <= a_max
    (:meth:`rq4verify.compare.verdicts.tolerances.Tolerances.response_class`); the attitude angles are
    bounded by the windows. ``forced_deg``: the user's ``--amplitude-deg`` on every surface.
    """
    from rq4verify.linear.signals import SURFACES, InputSignal

    from ..constants import MIN_AMPLITUDE_DEG, REPORT_RAMP_TIME_S
    from ..time.metrics import response_size
    from ..time.simulation import linear_response
    from ..time.windows import lateral_duration_s, lateral_window, longitudinal_window
    from ..verdicts.tolerances import default_tolerances

    tol = tol or default_tolerances()
    if forced_deg is not None:
        return {s: Derived(float(forced_deg), "deg", FORCED_AMPLITUDE_REASON) for s in SURFACES}
    name, v_max, t_min = tol.nrmse_classes()[0]
    a_max = tol.small_angle_bound_rad(t_min)
    dt = 1.0 / BASE_RATE_HZ
    out = {}
    for surf in SURFACES:
        sizes = []
        for kind in ("step", "ramp"):
            inp = InputSignal.from_degrees(surf, kind, 1.0, ramp_time_s=REPORT_RAMP_TIME_S)
            if surf == "elevator":
                window = longitudinal_window(linear_model, tol)
                t = np.arange(0.0, window.end_s + 1e-9, 0.1)
                lin = linear_response(linear_model, [inp], t, dt)
            else:
                t = np.arange(0.0, lateral_duration_s(linear_model, tol) + 1e-9, 0.05)
                lin = linear_response(linear_model, [inp], t, dt)
                # the window of the amplitude at the cap (beta and phi bound it themselves)
                small = lin.copy()
                cols = [c for c in small.columns if c != "t_s"]
                small[cols] = small[cols] * MAX_DESIGN_AMPLITUDE_DEG
                window = lateral_window(linear_model, small, t_min, tol)
            sizes.append(response_size(linear_model, lin, window))
        v1 = max(s["speed_rel"] for s in sizes)
        a1 = max(s["angle_rad"] for s in sizes)
        limits = {"cap": (MAX_DESIGN_AMPLITUDE_DEG,
                          f"the small class's measured amplitude {MAX_DESIGN_AMPLITUDE_DEG:g} deg")}
        if v1 > 0:
            limits["speed"] = (v_max / v1, f"peak abs(dV/V) {100 * v1:.3g} %/deg of the linear "
                                           f"step/ramp <= {100 * v_max:g} % ([nrmse.{name}] speed_rel)")
        if a1 > 0:
            limits["angle"] = (a_max / a1, f"peak abs(alpha), abs(beta) {math.degrees(a1):.3g} deg/deg "
                                           f"<= {math.degrees(a_max):.3g} deg (a_max of [nrmse.{name}])")
        by, (amp, why) = min(limits.items(), key=lambda kv: kv[1][0])
        chosen = max(_round_down_125(amp), MIN_AMPLITUDE_DEG)
        resp = (f"; response at {chosen:g} deg: abs(dV/V) {100 * v1 * chosen:.3g} %, abs(alpha/beta) "
                f"{math.degrees(a1) * chosen:.3g} deg")
        out[surf] = Derived(chosen, "deg", f"largest 1-2-5 amplitude within: {why}{resp}")
    return out
