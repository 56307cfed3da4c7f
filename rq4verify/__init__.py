"""rq4-verify: JSBSim-backed verification of aircraft small-perturbation linear models.

The public API. Every name below is importable from ``rq4verify`` directly;
each is loaded on first use, so ``import rq4verify`` is cheap and never imports
JSBSim (only the names of the JSBSim side do, when used).

Aircraft and linear model (JSBSim-free)
---------------------------------------
load_aircraft, default_aircraft, AircraftData
    Read and validate a data file (TOML; the embedded RQ-4A by default).
FlightCondition
    Altitude [m], true airspeed [kt], ISA density; ``FlightCondition.named(aircraft, "mission")``.
build_linear_model, reference_model, trim_analytic, LinearModel
    The analytic trim, modes and python-control ``StateSpace`` / ``TransferFunction``
    models (longitudinal, lateral; optionally altitude-coupled).
InputSignal
    A step, ramp, doublet or sampled input on one surface [rad].
audit_aircraft
    Data-consistency checks of a derivative set.
mode_sensitivities
    Normalized sensitivity (C/lambda) d lambda/dC of every mode to every derivative, mass
    property and reference coefficient, ranked per mode.
SpreadModel
    How a Monte Carlo draws the derivatives (``printed`` precision or ``relative:P``).
flying_qualities, FlyingQualities
    MIL-F-8785C levels of a linear model's modes.
design_sas, SasTargets, SasDesignResult
    Rate dampers designed on the linear model (root locus, targets, Level 1).

Tolerances and verdicts
-----------------------
Tolerances
    Every acceptance number (``compare/data/tolerances.toml``), typed;
    ``Tolerances.load_overrides(path)`` merges a partial file of yours over it. Every job
    takes ``tolerances=``.
Check, linearization_checks, run_checks, size_classes, window_rules
    One verified quantity; the rules that judge a linearization comparison and a time
    comparison (and the size classes and windows a time comparison is measured with).

JSBSim side (imports JSBSim when used)
--------------------------------------
write_aircraft
    The JSBSim aircraft definition generated from the data file.
load_model, trim_in_jsbsim, linearize
    A JSBSim model in a directory, its level trim (FGTrim), its linearization.
Simulator, NonlinearRun, run_nonlinear
    A trimmed JSBSim model flying inputs into a pandas DataFrame of deviations.

Comparisons (measurements)
--------------------------
compare_linearization, compare_modes, LinearizationComparison
    JSBSim's linearization against the analytic model at JSBSim's trim.
model_at_trim, linear_response, compare_run, RunComparison
    The linear model flown like JSBSim; a run compared channel by channel.
seed_checks
    The seed report's Tables 4.1-5.16 recomputed, with verdicts.

Jobs and their results
----------------------
run_validation, ValidationResult
    The main job (data only; :func:`write_report` writes its folder).
run_sas, SasResult
    A SAS designed, written into the JSBSim FCS and verified (``write_sas_report``).
fly_steps, StepsFlight
    The report's steps and ramps on every surface, judged.
validate_frequency_response, BodeValidation
    Multisine sweeps, H1 estimates and Bode fits against the linear model, judged.
run_sweep, SweepResult, AircraftSource
    Trim sweeps over an altitude x speed grid, resumable (``write_sweep``).
load_batch_config, run_batch, BatchResult
    A list of validation cases from a TOML file (``write_batch``).
run_uncertainty, UncertaintyResult
    Monte Carlo of the modes and levels over the derivatives' uncertainty (optionally
    confirmed in JSBSim on some draws; ``write_uncertainty``).

Reports and figures
-------------------
write_report, write_sas_report, write_sweep, write_batch, write_uncertainty
    The folders of the jobs (figures drawn there).
time_comparison_figure, mode_map_figure, bode_curves, bode_figure, nichols_figure
    Figures drawn from results (matplotlib; the backend is the caller's).

Testing your own aircraft
-------------------------
:mod:`rq4verify.testing` (``assert_modes_agree``, ``assert_time_responses_agree``,
``assert_frequency_responses_agree``) and the pytest plugin
:mod:`rq4verify.pytest_plugin` (fixtures ``rq4_aircraft``, ``rq4_simulator``, ...).

Errors
------
Rq4VerifyError (base), DataFileError, InputError, ConfigFileError, TrimError,
StageError, ToleranceFileError: built-in bases (``ValueError``, ``RuntimeError``),
messages that name the field and the fix.

Examples
--------
>>> import rq4verify as rq
>>> aircraft = rq.default_aircraft()
>>> model = rq.build_linear_model(aircraft, rq.FlightCondition.named(aircraft, "seed"))
>>> round(model.modes.short_period.wn_rad_s, 3)
7.394
"""

from __future__ import annotations

import importlib
from importlib import metadata as _metadata

try:
    #: The installed distribution's version (``rq4-verify --version``).
    __version__ = _metadata.version("rq4-verify")
except _metadata.PackageNotFoundError:   # pragma: no cover - a source tree that is not installed
    __version__ = "0+unknown"

#: Public name -> (module, attribute). One name per object, no aliases.
_API = {
    # aircraft and linear model
    "load_aircraft": ("rq4verify.linear.aircraft_data", "load_aircraft"),
    "default_aircraft": ("rq4verify.linear.aircraft_data", "default_aircraft"),
    "AircraftData": ("rq4verify.linear.aircraft_data", "AircraftData"),
    "FlightCondition": ("rq4verify.linear.flight_condition", "FlightCondition"),
    "build_linear_model": ("rq4verify.linear.model", "build_linear_model"),
    "reference_model": ("rq4verify.linear.model", "reference_model"),
    "trim_analytic": ("rq4verify.linear.model", "trim_analytic"),
    "LinearModel": ("rq4verify.linear.model", "LinearModel"),
    "InputSignal": ("rq4verify.linear.signals", "InputSignal"),
    "audit_aircraft": ("rq4verify.linear.audit", "audit_aircraft"),
    "mode_sensitivities": ("rq4verify.linear.sensitivity", "mode_sensitivities"),
    "SpreadModel": ("rq4verify.linear.uncertainty", "SpreadModel"),
    # flying qualities and stability augmentation (linear)
    "flying_qualities": ("rq4verify.linear.flying_qualities", "flying_qualities"),
    "FlyingQualities": ("rq4verify.linear.flying_qualities", "FlyingQualities"),
    "design_sas": ("rq4verify.linear.sas_design", "design_sas"),
    "SasTargets": ("rq4verify.linear.sas_design", "SasTargets"),
    "SasDesignResult": ("rq4verify.linear.sas_design", "SasDesignResult"),
    # tolerances and verdicts
    "Tolerances": ("rq4verify.compare.verdicts.tolerances", "Tolerances"),
    "Check": ("rq4verify.compare.verdicts.checks", "Check"),
    "linearization_checks": ("rq4verify.compare.verdicts.modes", "linearization_checks"),
    "run_checks": ("rq4verify.compare.verdicts.time", "run_checks"),
    "size_classes": ("rq4verify.compare.verdicts.time", "size_classes"),
    "window_rules": ("rq4verify.compare.verdicts.time", "window_rules"),
    # JSBSim side
    "write_aircraft": ("rq4verify.aircraft_xml", "write_aircraft"),
    "load_model": ("rq4verify.nonlinear.fdm", "load_model"),
    "trim_in_jsbsim": ("rq4verify.nonlinear.trim", "trim_in_jsbsim"),
    "linearize": ("rq4verify.nonlinear.linearize", "linearize"),
    "Simulator": ("rq4verify.nonlinear.runner", "Simulator"),
    "NonlinearRun": ("rq4verify.nonlinear.runner", "NonlinearRun"),
    "run_nonlinear": ("rq4verify.nonlinear.runner", "run_nonlinear"),
    # comparisons (measurements)
    "compare_linearization": ("rq4verify.compare.linearization", "compare_linearization"),
    "compare_modes": ("rq4verify.compare.linearization", "compare_modes"),
    "LinearizationComparison": ("rq4verify.compare.linearization", "LinearizationComparison"),
    "model_at_trim": ("rq4verify.compare.time.simulation", "model_at_trim"),
    "linear_response": ("rq4verify.compare.time.simulation", "linear_response"),
    "compare_run": ("rq4verify.compare.time.metrics", "compare_run"),
    "RunComparison": ("rq4verify.compare.time.metrics", "RunComparison"),
    "seed_checks": ("rq4verify.compare.reference.seed", "seed_checks"),
    # jobs (plan -> fly -> analyse -> judge -> result) and their results
    "run_validation": ("rq4verify.compare.runs.pipeline", "run_validation"),
    "ValidationResult": ("rq4verify.compare.runs.pipeline", "ValidationResult"),
    "run_sas": ("rq4verify.compare.runs.sas", "run_sas"),
    "SasResult": ("rq4verify.compare.runs.sas", "SasResult"),
    "fly_steps": ("rq4verify.compare.runs.flights", "fly_steps"),
    "StepsFlight": ("rq4verify.compare.time.steps", "StepsFlight"),
    "validate_frequency_response": ("rq4verify.compare.runs.bode", "validate"),
    "BodeValidation": ("rq4verify.compare.frequency.validation", "BodeValidation"),
    "run_sweep": ("rq4verify.compare.runs.sweep", "run_sweep"),
    "SweepResult": ("rq4verify.compare.runs.sweep", "SweepResult"),
    "AircraftSource": ("rq4verify.compare.runs.source", "AircraftSource"),
    "load_batch_config": ("rq4verify.compare.runs.batch", "load_batch_config"),
    "run_batch": ("rq4verify.compare.runs.batch", "run_batch"),
    "BatchResult": ("rq4verify.compare.runs.batch", "BatchResult"),
    "run_uncertainty": ("rq4verify.compare.runs.uncertainty", "run_uncertainty"),
    "UncertaintyResult": ("rq4verify.compare.runs.uncertainty", "UncertaintyResult"),
    # reports and figures (matplotlib, drawn from results; the backend is the caller's)
    "write_report": ("rq4verify.compare.report.run_report", "write_report"),
    "write_sas_report": ("rq4verify.compare.report.sas_report", "write_sas_report"),
    "write_sweep": ("rq4verify.compare.report.sweep_report", "write_sweep"),
    "write_batch": ("rq4verify.compare.report.batch_report", "write_batch"),
    "write_uncertainty": ("rq4verify.compare.report.uncertainty_report", "write_uncertainty"),
    "time_comparison_figure": ("rq4verify.compare.report.figures", "time_comparison_figure"),
    "mode_map_figure": ("rq4verify.compare.report.figures", "mode_map_figure"),
    "bode_curves": ("rq4verify.compare.frequency.curves", "bode_curves"),
    "bode_figure": ("rq4verify.compare.report.bode_plots", "bode_figure"),
    "nichols_figure": ("rq4verify.compare.report.bode_plots", "nichols_figure"),
    # errors
    "Rq4VerifyError": ("rq4verify.errors", "Rq4VerifyError"),
    "DataFileError": ("rq4verify.errors", "DataFileError"),
    "InputError": ("rq4verify.errors", "InputError"),
    "ConfigFileError": ("rq4verify.errors", "ConfigFileError"),
    "TrimError": ("rq4verify.errors", "TrimError"),
    "StageError": ("rq4verify.compare.runs.pipeline", "StageError"),
    "ToleranceFileError": ("rq4verify.compare.verdicts.tolerances", "ToleranceFileError"),
}

__all__ = list(_API)


def __getattr__(name: str):
    """Load a public name on first use (PEP 562)."""
    try:
        module, attr = _API[name]
    except KeyError:
        raise AttributeError(f"module 'rq4verify' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
