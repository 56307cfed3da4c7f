"""The experiment design of the nonlinear runs: every constant derived from the aircraft, with its reason.

One :class:`ExperimentDesign` per aircraft and condition (:func:`design_experiments`) holds
what the JSBSim records are flown with: the integrator set, the integration steps
(:mod:`.rules`), where the mode-identification fits start, the identification experiments
(:mod:`.experiment`), the input amplitudes (:mod:`.amplitudes`) and how long each record is.
Each value is a :class:`~rq4verify.compare.experiments.rules.Derived` (value, unit, the reason
it is what it is); the design is written into ``summary.json`` and the report. Nothing here is
a constant of the RQ-4A.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from rq4verify.errors import InputError
from rq4verify.linear.signals import SURFACES
from rq4verify.nonlinear.integration import (JSBSIM_DEFAULTS, VALIDATION_INTEGRATORS,
                                             VALIDATION_INTEGRATORS_REASON, IntegratorSet)

from ..frequency.excitation import channel_band
from ..verdicts.tolerances import Tolerances
from .amplitudes import MAX_DESIGN_AMPLITUDE_DEG, input_amplitudes
from .experiment import identification_experiments
from .rules import (BASE_RATE_HZ, PARASITIC_DECAY, ROOT_STEP_BOUND, Derived, eigenvalues, frequency_record_step,
                    integration_step, largest_eigenvalue_rad_s, settle_frames)

__all__ = ["ExperimentDesign", "design_experiments", "fit_starts"]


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
        """The designed input amplitude [deg] of ``surface`` (:func:`input_amplitudes`).

        Raises
        ------
        InputError
            The model left the surface's amplitude undesigned (its value None: a lateral model
            without an oscillatory Dutch roll has no window to size it), with the reason."""
        d = self.amplitude_deg.get(surface)
        if d is not None and d.value is None:
            raise InputError(f"the {surface} amplitude is not designed: {d.reason}")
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


def fit_starts(settle: int, dt_s: float, experiments: dict) -> dict:
    """``{mode: Derived}``: fit start after each doublet [s], the later of the experiment's
    physics start and ``settle`` frames of ``dt_s``, rounded up to the fitted samples' grid."""
    out = {}
    for mode, e in experiments.items():
        rate = e.logged_fit_rate_hz(dt_s)
        frames_s = settle * dt_s
        start = math.ceil(max(e.physics_start_s, frames_s) * rate - 1e-9) / rate
        if e.physics_start_s >= frames_s:
            why = f"{e.physics_start_reason} (later than the integrator's {settle} frames)"
        else:
            why = (f"{settle} frames of {dt_s:.5g} s: the integrator's start-up after the doublet "
                   f"(settle_frames)")
        out[mode] = Derived(float(start), "s", why)
    return out


def design_experiments(linear_model, tol: Tolerances, *, integrators: IntegratorSet = VALIDATION_INTEGRATORS,
                       omega_top_rad_s: float | None = None, record_lengths: dict | None = None,
                       fixed_dt_s: float | None = None,
                       amplitude_deg: float | None = None) -> ExperimentDesign:
    """The :class:`ExperimentDesign` of ``linear_model``'s aircraft at its condition.

    Parameters
    ----------
    linear_model : LinearModel
        The model at the condition (the altitude-coupled one has the same fast roots).
    tol : Tolerances
        The response-size classes and windows the input amplitudes respect
        (:func:`~rq4verify.compare.experiments.amplitudes.input_amplitudes`).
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
    lam = largest_eigenvalue_rad_s(linear_model)
    if omega_top_rad_s is None:
        tops = []
        for surface in SURFACES:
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
    eig = eigenvalues(linear_model)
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
        amplitude_deg=input_amplitudes(linear_model, tol, forced_deg=amplitude_deg))
