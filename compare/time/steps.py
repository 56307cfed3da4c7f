"""The report's steps and ramps flown in JSBSim on every surface, against the linear models.

Trim residual (issue 11): every record is compared after subtracting a no-input run from the
same trim (:meth:`rq4verify.nonlinear.runner.Simulator.run` ``subtract_baseline``; flown once
per record length and shared by the records of that length). FGTrim stops with residual
accelerations (|w'| < 1e-3 ft/s^2) that start a drift of the phugoid and height mode the size of
which does not scale with the input: at the small inputs the design chooses it is a large part of
the error, of either sign (it adds to the model's own error or cancels part of it), so a verdict
near its limit would depend on how well one trim converged. Measured (NRMSE of the worst
altitude-coupled elevator channel, h, without -> with the baseline; AB3, the design's amplitudes):
747 FC3 0.997 % -> 0.775 %, 747 FC9 0.424 % -> 0.359 %, Navion 500 m 0.658 % -> 0.498 %, sea level
0.533 % -> 0.535 %, NT-33A 0.393 % -> 0.521 %, RQ-4A mission 0.397 % -> 0.432 %, seed 0.606 % ->
0.636 %; the lateral channels are unchanged to four digits (a symmetric trim has no lateral
residual). What is left is the model's own error at the input. Subtracting the run, rather than
starting the linear reference from FGTrim's residual accelerations, removes the drift however it
is made up (u', w', q' residuals and their nonlinear growth) and needs no residual read back from
JSBSim; the closed-loop steps do the same (compare/experiments/closed_loop_time.py). Cost: one no-input run per
record length and worker (two elevator records share one, four lateral records another).
"""

from __future__ import annotations

from dataclasses import dataclass

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.signals import SURFACES, InputSignal

from ..constants import REPORT_RAMP_TIME_S, check_amplitude_deg
from ..verdicts.tolerances import Tolerances, default_tolerances
from .metrics import compare_run
from .simulation import model_at_trim
from .windows import lateral_duration_s, longitudinal_window

__all__ = ["StepsFlight", "fly_steps", "step_records", "analyse_step_record", "steps_flight",
           "models_at_trim", "STEP_KINDS"]

#: Input kinds of the report's step and ramp responses (flown on every surface).
STEP_KINDS = ("step", "ramp")


@dataclass(frozen=True, eq=False)
class StepsFlight:
    """Steps and ramps on every surface from one JSBSim trim, compared with the linear models.

    ``models``: ``{"4-state": ..., "altitude-coupled": ...}`` at JSBSim's trim;
    ``comparisons``: RunComparison per run and model (elevator runs against both
    longitudinal models, aileron/rudder runs against the lateral model, labelled
    ``lateral``).
    """

    trim: object
    models: dict
    comparisons: tuple


def models_at_trim(aircraft: AircraftData, condition: FlightCondition, trim) -> dict:
    """``{"4-state": ..., "altitude-coupled": ...}`` at JSBSim's trim density and gravity."""
    return {label: model_at_trim(aircraft, condition, trim.density_kg_m3, trim.gravity_mps2, coupled)
            for label, coupled in (("4-state", False), ("altitude-coupled", True))}


def step_records(aircraft: AircraftData, condition: FlightCondition, amplitude_deg: float | None, trim,
                 design, tol: Tolerances | None = None, output_rate_hz: float = 40.0) -> list:
    """The :class:`~rq4verify.compare.flying.records.RecordSpec` of every surface x {step, ramp}.

    ``amplitude_deg`` [deg] on every surface, or None: the design's per-surface amplitude
    (:attr:`~rq4verify.compare.experiments.design.ExperimentDesign.amplitude_deg`).

    Durations: the longitudinal window of both models (``[window] phugoid_periods``) and the
    lateral one (``[window] dutch_roll_periods``, small-angle bound), from the models at
    JSBSim's ``trim``; each record is compared with the models in its worker.
    """
    from ..flying.records import RecordSpec

    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg)
    tol = tol or default_tolerances()
    models = models_at_trim(aircraft, condition, trim)
    out = []
    for surf in SURFACES:
        amp = design.amplitude_of(surf) if amplitude_deg is None else amplitude_deg
        for kind in STEP_KINDS:
            inp = InputSignal.from_degrees(surf, kind, amp, ramp_time_s=REPORT_RAMP_TIME_S)
            if surf == "elevator":
                windows = [longitudinal_window(m, tol) for m in models.values()]
                duration = max(w.end_s for w in windows)
                why = (f"the longer longitudinal window of the two models at JSBSim's trim: "
                       f"{max(windows, key=lambda w: w.end_s).detail} ([window] phugoid_periods)")
            else:
                duration = lateral_duration_s(models["4-state"], tol)
                why = (f"{tol.get('window', 'dutch_roll_periods'):g} damped Dutch-roll periods "
                       f"([window] dutch_roll_periods); the window ends earlier where the linear "
                       f"abs(phi) or abs(beta) leaves small angles")
            out.append(RecordSpec(key=f"time/{surf}_{kind}", duration_s=duration, dt_s=design.dt_s,
                                  output_rate_hz=output_rate_hz, integrators=design.integrators,
                                  inputs=(inp,), analyse=analyse_step_record,
                                  params={"tol": tol, "length_reason": why},
                                  shorten_on_divergence=True,
                                  subtract_baseline=True))   # the trim residual (module doc)
    return out


#: Models the elevator runs are also compared with for information, never checked: the
#: constant-density 4-state model misses the phugoid of a run through the density gradient
#: (README, "What the linear model cannot do"); ``run`` checks the altitude-coupled model.
UNCHECKED_MODELS = ("4-state",)


def analyse_step_record(source, spec, run, context) -> tuple:
    """Worker side of :func:`step_records`: the run against the models at its trim.

    Elevator runs against both longitudinal models, aileron/rudder runs against the lateral
    model (labelled ``lateral``); the linear reference joins the input samples as the run's
    integrators do (:attr:`IntegratorSet.input_hold`).
    """
    models = models_at_trim(source.aircraft, source.condition, run.trim)
    (inp,) = run.inputs
    out = []
    for label, m in models.items():
        if inp.surface != "elevator" and label != "4-state":
            continue   # the lateral model is the same in both
        out.append(compare_run(run.history, run.dt_s, [inp], m,
                               label if inp.surface == "elevator" else "lateral",
                               spec.params["tol"], source.condition.name,
                               input_hold=run.integrators.input_hold))
    return tuple(out)


def steps_flight(aircraft, condition, trim, flown: dict) -> StepsFlight:
    """The :class:`StepsFlight` of flown :func:`step_records` (``{key: FlownRecord}``)."""
    comparisons = [c for key, f in flown.items() if key.startswith("time/") for c in f.analysis]
    return StepsFlight(trim=trim, models=models_at_trim(aircraft, condition, trim),
                       comparisons=tuple(comparisons))


def fly_steps(aircraft: AircraftData, condition: FlightCondition, amplitude_deg: float | None,
              tol: Tolerances | None = None, root_dir=None, output_rate_hz: float = 40.0,
              write: bool = True, design=None, executor=None, quiet: bool = True) -> StepsFlight:
    """Fly every surface x {step, ramp} at ``amplitude_deg`` [deg] (None: the design's
    per-surface amplitudes, as ``rq4-verify run`` flies them) and compare with the models.

    A run that diverges (large amplitudes at the seed condition spiral down out
    of the altitude range, below -500 m) is kept for the quarter of its duration
    before the divergence. The runs fly the
    :class:`~rq4verify.compare.experiments.design.ExperimentDesign`'s step and integrators
    (default: designed from the linear model at ``condition``), on ``executor``
    (default: this process). ``write=False`` flies the aircraft XML already in
    ``root_dir`` (a user's own JSBSim aircraft) instead of the one generated from
    the data file.
    """
    from rq4verify.nonlinear.trim import trim_level   # JSBSim side

    from ..experiments.design import design_experiments
    from ..flying.records import fly_in_directory

    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg)
    trim = trim_level(aircraft, condition, root_dir=root_dir, write=write)
    if design is None:
        design = design_experiments(models_at_trim(aircraft, condition, trim)["altitude-coupled"],
                                    amplitude_deg=amplitude_deg)
    specs = step_records(aircraft, condition, amplitude_deg, trim, design, tol, output_rate_hz)
    flown = fly_in_directory(specs, aircraft, condition, root_dir, executor, quiet=quiet,
                             desc="rq4-verify steps", write=write)
    return steps_flight(aircraft, condition, trim, flown)
