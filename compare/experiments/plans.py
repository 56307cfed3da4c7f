"""The record planners: every JSBSim record of a job, as a :class:`~rq4verify.compare.flying.records.RecordSpec`.

A plan says what to fly (inputs, duration, step, integrators, output rate) and which analysis
runs where the record is flown (``analyse``: a function of :mod:`rq4verify.compare.time` or
:mod:`rq4verify.compare.frequency`; ``prepare``: the excitation scaled in the worker), with the
plain numbers it needs in ``params`` (size classes and windows, coherence limits): the workers
measure, the jobs judge.

* :func:`step_records` -- the report's steps and ramps on every surface (``run``, ``steps``);
* :func:`mode_record` -- one identification experiment (:mod:`.experiment`);
* :func:`time_domain_records` -- the main job's time-domain stage: the steps and ramps, the
  identification experiments and the default-integrator bias experiments;
* :func:`frequency_records` -- multisines (and sinestreams) of every surface (``run``, ``bode``).
"""

from __future__ import annotations

import math

import numpy as np

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.signals import SURFACES, InputSignal, divisor_output_rate_hz
from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS

from ..constants import REPORT_RAMP_TIME_S
from ..flying.records import RecordSpec
from ..frequency import excitation as ex
from ..frequency.validation import CHANNELS, SweepSettings, estimate_record, modal_targets
from ..time.modefit import analyse_mode_record
from ..time.steps import STEP_KINDS, analyse_step_record, models_at_trim
from ..time.windows import lateral_duration_s, longitudinal_window
from ..verdicts.frequency import band_rules
from ..verdicts.time import size_classes, window_rules
from ..verdicts.tolerances import Tolerances
from .amplitudes import check_amplitude_deg
from .experiment import Experiment
from .rules import Derived, frequency_record_step, largest_eigenvalue_rad_s, record_output_rate_hz

__all__ = ["step_records", "mode_record", "time_domain_records", "frequency_records", "plan_records",
           "record_step", "settle_time_s", "prepare_excitation_record", "BIAS_MODES"]

#: Modes whose identified bias under JSBSim's default integrators is checked against the
#: prediction: the fast ones, where Euler's error shows (the slow ones move by < 1e-4).
BIAS_MODES = ("short_period", "roll")


def step_records(aircraft: AircraftData, condition: FlightCondition, amplitude_deg: float | None, trim,
                 design, tol: Tolerances, output_rate_hz: float = 40.0) -> list:
    """The :class:`~rq4verify.compare.flying.records.RecordSpec` of every surface x {step, ramp}.

    ``amplitude_deg`` [deg] on every surface, or None: the design's per-surface amplitude
    (:attr:`~rq4verify.compare.experiments.design.ExperimentDesign.amplitude_deg`).

    Durations: the longitudinal window of both models (``[window] phugoid_periods``) and the
    lateral one (``[window] dutch_roll_periods``, small-angle bound), from the models at
    JSBSim's ``trim``; each record is compared with the models in its worker, with the
    response-size classes and windows of ``tol``.
    """
    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg, tol)
    classes, rules = size_classes(tol), window_rules(tol)
    models = models_at_trim(aircraft, condition, trim)
    out = []
    for surf in SURFACES:
        amp = design.amplitude_of(surf) if amplitude_deg is None else amplitude_deg
        for kind in STEP_KINDS:
            inp = InputSignal.from_degrees(surf, kind, amp, ramp_time_s=REPORT_RAMP_TIME_S)
            if surf == "elevator":
                windows = [longitudinal_window(m, rules) for m in models.values()]
                duration = max(w.end_s for w in windows)
                why = (f"the longer longitudinal window of the two models at JSBSim's trim: "
                       f"{max(windows, key=lambda w: w.end_s).detail} ([window] phugoid_periods)")
            else:
                duration = lateral_duration_s(models["4-state"], rules)
                why = (f"{rules.dutch_roll_periods:g} damped Dutch-roll periods "
                       f"([window] dutch_roll_periods); the window ends earlier where the linear "
                       f"abs(phi) or abs(beta) leaves small angles")
            out.append(RecordSpec(key=f"time/{surf}_{kind}", duration_s=duration, dt_s=design.dt_s,
                                  output_rate_hz=output_rate_hz, integrators=design.integrators,
                                  inputs=(inp,), analyse=analyse_step_record,
                                  params={"classes": classes, "windows": rules, "length_reason": why},
                                  shorten_on_divergence=True,
                                  subtract_baseline=True))   # the trim residual (rq4verify.compare.time.steps)
    return out


def mode_record(experiment: Experiment, amplitude_deg: float, dt_s: float, integrators, fit_start_s: float | None,
                key: str | None = None) -> RecordSpec:
    """The :class:`RecordSpec` of one identification experiment (ERA in the worker:
    :func:`rq4verify.compare.time.modefit.analyse_mode_record`); ``fit_start_s`` after the
    doublet's end (None: the experiment's physics start)."""
    e = experiment
    inp = InputSignal.from_degrees(e.surface, "doublet", amplitude_deg, width_s=e.width_s)
    t0, t1 = e.fit_window_s(fit_start_s)
    return RecordSpec(key=key or f"modes/{e.mode}", duration_s=e.duration_s, dt_s=dt_s,
                      output_rate_hz=divisor_output_rate_hz(dt_s, e.output_rate_hz),
                      integrators=integrators, inputs=(inp,), analyse=analyse_mode_record,
                      params={"mode": e.mode, "channels": e.channels, "order": e.order, "fit_from_s": t0,
                              "fit_to_s": t1, "fit_rate_hz": e.fit_rate_hz, "amplitude_deg": amplitude_deg,
                              "description": e.describe(amplitude_deg, fit_start_s, integrators),
                              "length_reason": f"the doublet, then the fit start and its "
                                               f"{e.fit_length_s:.4g} s of free response "
                                               f"(experiment.identification_experiments)"})


def time_domain_records(aircraft, condition, design, trim, amplitude_deg: float | None, tol: Tolerances) -> list:
    """The time-domain stage's records: steps and ramps, the identification experiments
    (design step and integrators) and the default-integrator bias experiments (JSBSim's
    defaults at its default 1/120 s)."""
    specs = step_records(aircraft, condition, amplitude_deg, trim, design, tol, output_rate_hz=20.0)
    experiments = design.experiments

    def amp(mode):
        return design.amplitude_of(experiments[mode].surface) if amplitude_deg is None else amplitude_deg

    specs += [mode_record(e, amp(m), design.dt_s, design.integrators, design.fit_start_s[m].value)
              for m, e in experiments.items()]
    specs += [mode_record(experiments[m], amp(m), design.bias_dt.value, JSBSIM_DEFAULTS,
                          design.bias_fit_start_s[m].value, key=f"bias/{m}") for m in BIAS_MODES if m in experiments]
    return specs


def settle_time_s(linear_model, surface: str, omega_lo_rad_s: float,
                  time_constants: float = 5.0) -> float:
    """Settling time [s] of a record starting at ``omega_lo_rad_s``.

    ``time_constants`` times the slowest decay time 1/(zeta wn) or tau of the
    modes at or above the record's low end that the surface drives (the
    spiral excluded: it does not decay): e.g. the Dutch roll's 13.3 s at the
    mission condition sets 67 s for the lateral high record; with only two
    13 s periods its ringing leaves gamma^2 ~ 0.93 and 1-2 dB of scatter.
    """
    m = linear_model.modes
    modes = ([m.phugoid, m.short_period] if surface == "elevator"
             else [m.dutch_roll, m.roll])
    taus = [abs(x.tau_s) for x in modes
            if x is not None and (x.wn_rad_s or abs(1.0 / x.tau_s)) >= omega_lo_rad_s]
    return time_constants * max(taus) if taus else 0.0


def _design_step(linear_model):
    """The design's frequency-record step rule at ``linear_model``'s largest root."""
    lam = abs(largest_eigenvalue_rad_s(linear_model))
    return lambda omega_top_rad_s, coarser=True: frequency_record_step(lam, omega_top_rad_s, coarser=coarser)


def record_step(settings: SweepSettings, omega_top_rad_s: float, design_step) -> Derived:
    """The :class:`~rq4verify.compare.experiments.rules.Derived` step [s] of a record exciting up to
    ``omega_top_rad_s`` [rad/s]: ``settings.coarse_dt_s`` below the split and ``fine_dt_s`` from
    it when set, else ``design_step(omega_top_rad_s, coarser=...)`` (the design's rule; coarser
    than JSBSim's 1/120 s only for a record at or below the split)."""
    low = omega_top_rad_s <= settings.split_rad_s * (1 + 1e-12)
    fixed = settings.coarse_dt_s if low else settings.fine_dt_s
    if fixed is not None:
        return Derived(float(fixed), "s", "fixed by the sweep settings")
    return design_step(omega_top_rad_s, coarser=low)


def plan_records(linear_model, surface: str, settings: SweepSettings, speed_rel: float | None = None,
                 design_step=None):
    """The multisine records for ``surface``: list of (Excitation, (lo, hi) range [rad/s],
    Derived integration step [s]).

    ``speed_rel`` [-]: scale each to the response limits (:func:`excitation.scale_to_limits`,
    the small class's speed bound); None leaves that to the worker that flies it
    (:func:`frequency_records`). ``design_step``:
    omega_top [rad/s] -> Derived step (:meth:`ExperimentDesign.frequency_step`; default the
    rule at ``linear_model``'s largest root) for the steps ``settings`` leave unset.
    """
    design_step = design_step or _design_step(linear_model)
    band = ex.channel_band(linear_model, surface)
    lo, hi, split = band.omega_lo_rad_s, band.omega_hi_rad_s, settings.split_rad_s
    parts = [(lo, hi)] if split <= lo or split >= hi else [(lo, split), (split, hi)]
    out = []
    for a, b in parts:
        step = record_step(settings, b, design_step)
        dt = step.value
        period = 2.0 * math.pi / a
        # fade-in, then settling at full amplitude. A record above the channel's
        # lowest band has slow modes below it that a quick fade-in would ring
        # (phugoid under the elevator high record): fade over three periods.
        fade = 3 if a > lo else 1
        settle = fade + max(settings.settle_periods - 1,
                            math.ceil(settle_time_s(linear_model, surface, a) / period - 1e-9))
        sig = ex.multisine(surface, a, b, math.radians(0.1), n_lines=settings.n_lines,
                           n_periods=settings.n_periods, settle_periods=settle,
                           fade_periods=fade, dt_s=dt)
        if speed_rel is not None:
            sig = ex.scale_to_limits(sig, linear_model, speed_rel)
        # the period is rounded up to whole seconds, so the fundamental may sit a
        # hair below the band: the lowest record keeps everything below its top
        out.append((sig, (0.0 if a == lo else a, np.inf if b == hi else b), step))
    return band, out


def _sinestream_excitation(linear_model, surface, w, mode, step):
    """A sinestream at omega = w (unscaled) at step ``step`` [s]: settle 5 time constants of the
    slowest mode it may ring."""
    tau = abs(mode.tau_s)
    if surface != "elevator":   # the Dutch roll rings whichever lateral line is driven
        tau = max(tau, abs(linear_model.modes.dutch_roll.tau_s))
    return ex.sinestream(surface, w, math.radians(0.1), settle_s=5.0 * tau, n_cycles=4, dt_s=step)


def _outputs_of(surface, channels):
    return tuple(o for o, s in channels if s == surface)


def frequency_records(linear_model, settings: SweepSettings, design, tol: Tolerances, surfaces=SURFACES,
                      channels=CHANNELS) -> tuple[dict, list]:
    """(bands by surface, RecordSpecs): the multisine (and sinestream) records of ``surfaces``.

    ``settings`` with unset steps fly each record at the design's step for its band top
    (:meth:`ExperimentDesign.frequency_step`; ``params["step"]`` holds it with its reason);
    every record flies the design's integrators. ``tol``: the small class's speed bound the
    excitations are scaled to, and the coherence below which a record's lines are marked
    (:func:`rq4verify.compare.verdicts.frequency.band_rules`).
    """
    rules = band_rules(tol, settings)
    speed_rel = size_classes(tol)[0].speed_rel
    bands, specs = {}, []
    for surface in surfaces:
        band, plan = plan_records(linear_model, surface, settings, design_step=design.frequency_step)
        bands[surface] = band
        outputs = _outputs_of(surface, channels)
        records = [(f"frequency/{surface}/{i}", sig, rng, step) for i, (sig, rng, step) in enumerate(plan)]
        if settings.sinestreams:
            for name, w, mode in modal_targets(linear_model, surface):
                step = record_step(settings, w, design.frequency_step)
                records.append((f"sinestream/{surface}/{name}",
                                _sinestream_excitation(linear_model, surface, w, mode, step.value),
                                (0.0, np.inf), step))
        for key, sig, rng, step in records:
            rate = settings.output_rate_hz or record_output_rate_hz(
                sig.dt_s, float(np.max(sig.omega_rad_s)), design.lambda_max_rad_s)
            periods = round(sig.duration_s / sig.segment_s)
            why = (f"{sig.n_segments} averaged + {periods - sig.n_segments} settling "
                   f"{'periods of the lowest line' if sig.kind == 'multisine' else 'cycles'}: "
                   f"2 pi / {2 * math.pi / sig.segment_s:.4g} rad/s = {sig.segment_s:.4g} s each"
                   + (f" (band {band.omega_lo_rad_s:.3g}-{band.omega_hi_rad_s:.3g} rad/s from the "
                      f"{band.slowest_mode} and {band.fastest_mode}; settling: fade-in, then 5 time "
                      f"constants of the slowest mode the record rings)"
                      if sig.kind == "multisine" else "")
                   + f"; flown at dt = 1/{1.0 / sig.dt_s:.4g} s (frequency_record_dt) and logged "
                     f"at {rate:g} Hz (rules.record_output_rate_hz)")
            specs.append(RecordSpec(
                key=key, duration_s=sig.duration_s, dt_s=sig.dt_s,
                output_rate_hz=rate, integrators=design.integrators,
                prepare=prepare_excitation_record, analyse=estimate_record,
                params={"excitation": sig, "range": rng, "outputs": outputs,
                        "coherence_min": rules.coherence_min, "speed_rel": speed_rel, "length_reason": why,
                        "step": step},
                subtract_baseline=settings.subtract_baseline and surface == "elevator"))
    return bands, specs


def prepare_excitation_record(source, spec):
    """Worker side of a frequency record: its excitation scaled to the response limits (the
    linear model at the condition, :func:`excitation.scale_to_limits`); returns (inputs, scaled
    excitation)."""
    lm = build_linear_model(source.aircraft, source.condition)
    sig = ex.scale_to_limits(spec.params["excitation"], lm, spec.params["speed_rel"],
                             sample_rate_hz=spec.output_rate_hz)
    return (sig.to_input_signal(),), sig
