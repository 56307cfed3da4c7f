"""Stand-alone flights: the report's steps and ramps, and the identification experiments.

:func:`fly_steps` (``rq4-verify steps``, :func:`rq4verify.testing.assert_time_responses_agree`)
flies every surface's step and ramp from one JSBSim trim and judges them as the main job
does; :func:`identify_modes_nonlinear` flies the identification experiments and matches the
identified roots with the linear modes. Both plan (:mod:`rq4verify.compare.experiments.plans`),
fly (:mod:`rq4verify.compare.flying.records`) and analyse where flown
(:mod:`rq4verify.compare.time`).
"""

from __future__ import annotations

import dataclasses

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.nonlinear.integration import VALIDATION_INTEGRATORS

from ..experiments.amplitudes import check_amplitude_deg
from ..experiments.design import design_experiments
from ..experiments.plans import mode_record, step_records
from ..flying.records import fly_in_directory
from ..time.modefit import match_record
from ..time.steps import UNCHECKED_MODELS, StepsFlight, models_at_trim, steps_flight
from ..verdicts.time import run_checks
from ..verdicts.tolerances import Tolerances, default_tolerances

__all__ = ["fly_steps", "identify_modes_nonlinear"]


def fly_steps(aircraft: AircraftData, condition: FlightCondition, amplitude_deg: float | None = None, *,
              tolerances: Tolerances | None = None, root_dir=None, output_rate_hz: float = 40.0,
              write: bool = True, design=None, executor=None, quiet: bool = True) -> StepsFlight:
    """Fly every surface x {step, ramp} at ``amplitude_deg`` [deg] (None: the design's
    per-surface amplitudes, as ``rq4-verify run`` flies them), compare with the models and
    judge every checked channel (``StepsFlight.checks``: the NRMSE of each channel of the
    altitude-coupled and lateral comparisons against ``tolerances``, default the packaged
    ones).

    A run that diverges (large amplitudes at the seed condition spiral down out
    of the altitude range, below -500 m) is kept for the quarter of its duration
    before the divergence. The runs fly the
    :class:`~rq4verify.compare.experiments.design.ExperimentDesign`'s step and integrators
    (default: designed from the linear model at ``condition``), on ``executor``
    (default: this process).

    Parameters
    ----------
    aircraft : AircraftData
        The data file the JSBSim aircraft is generated from.
    condition : FlightCondition
        Where JSBSim is trimmed.
    amplitude_deg : float, optional
        Input amplitude [deg]; None: the design's per-surface amplitudes.
    tolerances : Tolerances, optional
        The NRMSE classes and the amplitude range; default the packaged ones.
    root_dir : path, optional
        JSBSim root directory (a temporary one if None).
    output_rate_hz : float
        Sample rate of the histories [Hz].
    write : bool
        Write the aircraft XML generated from the data file (default); False flies the
        aircraft XML already in ``root_dir`` (a user's own JSBSim aircraft).
    design : ExperimentDesign, optional
        Steps, integrators and lengths (default: designed from the linear model at JSBSim's
        trim).
    executor : ExecutorSpec, optional
        Where the records fly (default: this process).
    quiet : bool
        No progress bar.

    Returns
    -------
    StepsFlight
        The runs, their comparisons with the models and the checks.
    """
    from rq4verify.nonlinear.trim import trim_in_jsbsim   # JSBSim side: compare/ imports without JSBSim

    tol = tolerances or default_tolerances()
    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg, tol)
    trim = trim_in_jsbsim(aircraft, condition, root_dir=root_dir, write=write)
    if design is None:
        design = design_experiments(models_at_trim(aircraft, condition, trim)["altitude-coupled"], tol,
                                    amplitude_deg=amplitude_deg)
    specs = step_records(aircraft, condition, amplitude_deg, trim, design, tol, output_rate_hz)
    flown = fly_in_directory(specs, aircraft, condition, root_dir, executor, quiet=quiet,
                             desc="rq4-verify steps", write=write)
    flight = steps_flight(aircraft, condition, trim, flown)
    checks = [c for cmp in flight.comparisons if cmp.model_label not in UNCHECKED_MODELS
              for c in run_checks(cmp, f"{cmp.surface}_{cmp.kind}", tol)]
    return dataclasses.replace(flight, checks=tuple(checks), tolerances=tol)


def identify_modes_nonlinear(aircraft, condition, linear_model, design=None, amplitude_deg: float = 0.1, *,
                             tolerances: Tolerances | None = None, root_dir=None, integrators=None,
                             dt_s: float | None = None, modes=None, executor=None) -> dict:
    """Fly the identification experiments in JSBSim and identify the modes (measurements: the
    checks of the main job are :func:`rq4verify.compare.verdicts.modes.identified_checks`).

    Parameters
    ----------
    linear_model : LinearModel
        Supplies the linear roots to compare with (and to select among the
        identified roots).
    design : ExperimentDesign, optional
        Step, integrators and fit starts (default: :func:`rq4verify.compare.experiments.design.design_experiments`
        of ``linear_model`` with ``tolerances``).
    integrators, dt_s : optional
        Fly with these instead of the design's (e.g. JSBSim's defaults at 1/120 s to see
        their bias); the fit starts then follow :func:`rq4verify.compare.experiments.rules.settle_frames`
        of that set.
    modes : sequence of str, optional
        A subset of the design's experiments.

    Returns
    -------
    dict of ModeMatch by mode name
    """
    if design is None or integrators is not None or dt_s is not None:
        design = design_experiments(linear_model, tolerances or default_tolerances(),
                                    integrators=integrators or (design.integrators if design else VALIDATION_INTEGRATORS),
                                    fixed_dt_s=dt_s)
    specs = [mode_record(design.experiments[m], amplitude_deg, design.dt_s, design.integrators,
                         design.fit_start_s[m].value)
             for m in (modes or design.experiments)]
    flown = fly_in_directory(specs, aircraft, condition, root_dir, executor)
    return {f.spec.params["mode"]: match_record(f, getattr(linear_model.modes, f.spec.params["mode"]))
            for f in flown.values()}
