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
JSBSim; the closed-loop steps do the same (compare/runs/sas.py). Cost: one no-input run per
record length and worker (two elevator records share one, four lateral records another).
"""

from __future__ import annotations

from dataclasses import dataclass

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flight_condition import FlightCondition

from .metrics import compare_run
from .simulation import model_at_trim

__all__ = ["StepsFlight", "analyse_step_record", "steps_flight", "models_at_trim", "STEP_KINDS",
           "UNCHECKED_MODELS"]

#: Input kinds of the report's step and ramp responses (flown on every surface).
STEP_KINDS = ("step", "ramp")


@dataclass(frozen=True, eq=False)
class StepsFlight:
    """Steps and ramps on every surface from one JSBSim trim, compared with the linear models.

    Parameters
    ----------
    trim : TrimResult
        JSBSim's trim the runs start from.
    models : dict
        ``{"4-state": LinearModel, "altitude-coupled": LinearModel}`` at JSBSim's trim.
    comparisons : tuple of RunComparison
        One per run and model (elevator runs against both longitudinal models,
        aileron/rudder runs against the lateral model, labelled ``lateral``).
    checks : tuple of Check
        The checked channels' verdicts (filled in by the job,
        :func:`rq4verify.compare.runs.flights.fly_steps`).
    tolerances : Tolerances or None
        The tolerances they were judged with (filled in by the job).
    """

    trim: object
    models: dict
    comparisons: tuple
    checks: tuple = ()
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)


def models_at_trim(aircraft: AircraftData, condition: FlightCondition, trim) -> dict:
    """``{"4-state": ..., "altitude-coupled": ...}`` at JSBSim's trim density and gravity."""
    return {label: model_at_trim(aircraft, condition, trim.density_kg_m3, trim.gravity_mps2, coupled)
            for label, coupled in (("4-state", False), ("altitude-coupled", True))}


#: Models the elevator runs are also compared with for information, never checked: the
#: constant-density 4-state model misses the phugoid of a run through the density gradient
#: (README, "What the linear model cannot do"); ``run`` checks the altitude-coupled model.
UNCHECKED_MODELS = ("4-state",)


def analyse_step_record(source, spec, run, context) -> tuple:
    """Worker side of a step or ramp record (:func:`rq4verify.compare.experiments.plans.step_records`):
    the run against the models at its trim, with the record's size classes and window rules
    (``spec.params``).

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
                               spec.params["classes"], spec.params["windows"],
                               condition_name=source.condition.name, input_hold=run.integrators.input_hold))
    return tuple(out)


def steps_flight(aircraft, condition, trim, flown: dict) -> StepsFlight:
    """The :class:`StepsFlight` of flown step records (``{key: FlownRecord}``)."""
    comparisons = [c for key, f in flown.items() if key.startswith("time/") for c in f.analysis]
    return StepsFlight(trim=trim, models=models_at_trim(aircraft, condition, trim),
                       comparisons=tuple(comparisons))
