"""The frequency-domain validation on its own (``rq4-verify bode``): sweeps flown, estimated, fitted, judged.

The main job flies the same records (multisines only) in its frequency stage
(:func:`rq4verify.compare.runs.stages.frequency_stage`).
"""

from __future__ import annotations

import dataclasses

from rq4verify.linear.model import build_linear_model
from rq4verify.vocabulary import FREQUENCY_CHANNELS as CHANNELS
from rq4verify.vocabulary import SURFACES

from ..experiments.design import design_experiments
from ..experiments.plans import frequency_records
from ..flying.records import fly_in_directory
from ..frequency.validation import BodeValidation, SweepSettings, validation_from_records
from ..verdicts.frequency import band_rules, bode_checks
from ..verdicts.tolerances import Tolerances, default_tolerances

__all__ = ["validate"]


def validate(aircraft, condition, settings: SweepSettings | None = None, *, tolerances: Tolerances | None = None,
             surfaces=SURFACES, channels=CHANNELS, root_dir=None, write: bool = True,
             design=None, executor=None, quiet: bool = True) -> BodeValidation:
    """Fly the sweeps at ``condition``, compare every channel with the linear model and judge it.

    Parameters
    ----------
    aircraft : AircraftData
        The data file the JSBSim aircraft is generated from.
    condition : FlightCondition
        Where the sweeps are flown.
    settings : SweepSettings, optional
        The multisines' band, lines and amplitudes (default ``SweepSettings()``).
    tolerances : Tolerances, optional
        The compared bands and the checks (``BodeValidation.checks``, as the main job's
        frequency stage makes them); default the packaged ones.
    surfaces : sequence of str
        Surfaces swept (default all three).
    channels : sequence of (output, surface)
        Channels compared (default :data:`CHANNELS`).
    root_dir : path, optional
        JSBSim root directory (a new temporary one, removed afterwards, if None).
    write : bool
        Write the aircraft XML generated from the data file (default); False
        flies the aircraft already in ``root_dir``.
    design : ExperimentDesign, optional
        :class:`~rq4verify.compare.experiments.design.ExperimentDesign` (default: designed from the
        linear model at ``condition``).
    executor : ExecutorSpec, optional
        Where the records fly (default: this process).
    quiet : bool
        No progress bar.

    Returns
    -------
    BodeValidation
        Per channel the H1 estimate with its coherence, the fit and the linear curves, and
        the checks.
    """
    tol = tolerances or default_tolerances()
    settings = settings or SweepSettings()
    lm = build_linear_model(aircraft, condition)
    design = design or design_experiments(build_linear_model(aircraft, condition, altitude_coupled=True), tol)
    bands, specs = frequency_records(lm, settings, design, tol, surfaces, channels)
    flown = fly_in_directory(specs, aircraft, condition, root_dir, executor, quiet=quiet,
                             desc="rq4-verify bode", write=write)
    v = validation_from_records(aircraft, condition, settings, band_rules(tol, settings), design.integrators,
                                flown, bands, channels)
    checks = [c for name, ch in v.channels.items() for c in bode_checks(name, ch, tol)]
    return dataclasses.replace(v, checks=tuple(checks), tolerances=tol)
