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
build_linear_model, reference_model, LinearModel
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
Tolerances
    Every acceptance number (``compare/data/tolerances.toml``), typed.

JSBSim side (imports JSBSim when used)
--------------------------------------
write_aircraft
    The JSBSim aircraft definition generated from the data file.
load_model, trim, linearize
    A JSBSim model in a directory, its level trim (FGTrim), its linearization.
Simulator, NonlinearRun, run_nonlinear
    A trimmed JSBSim model flying inputs into a pandas DataFrame of deviations.

Comparisons
-----------
compare_linearization, compare_modes
    JSBSim's linearization against the analytic model at JSBSim's trim.
model_at_trim, linear_response, compare_run, fly_steps
    The linear model flown like JSBSim; a run compared channel by channel; the
    report's steps and ramps on every surface.
validate_frequency_response
    Multisine sweeps, H1 estimates and Bode fits against the linear model.
seed_checks
    The seed report's Tables 4.1-5.16 recomputed, with verdicts.

Runs and reports
----------------
run_validation, write_report
    The main job (data only) and its report folder (figures drawn there).
run_sweep, write_sweep, AircraftSource
    Trim sweeps over an altitude x speed grid, resumable.
load_batch_config, run_batch, write_batch
    A list of validation cases from a TOML file.
run_uncertainty, write_uncertainty
    Monte Carlo of the modes and levels over the derivatives' uncertainty (optionally
    confirmed in JSBSim on some draws), and its folder (CSV, JSON, figures).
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

#: Public name -> (module, attribute).
_API = {
    # aircraft and linear model
    "load_aircraft": ("rq4verify.linear.aircraft_data", "load_aircraft"),
    "default_aircraft": ("rq4verify.linear.aircraft_data", "default_aircraft"),
    "AircraftData": ("rq4verify.linear.aircraft_data", "AircraftData"),
    "FlightCondition": ("rq4verify.linear.flight_condition", "FlightCondition"),
    "build_linear_model": ("rq4verify.linear.model", "build_linear_model"),
    "reference_model": ("rq4verify.linear.model", "reference_model"),
    "LinearModel": ("rq4verify.linear.model", "LinearModel"),
    "InputSignal": ("rq4verify.linear.signals", "InputSignal"),
    "audit_aircraft": ("rq4verify.linear.audit", "audit_aircraft"),
    "mode_sensitivities": ("rq4verify.linear.sensitivity", "mode_sensitivities"),
    "SpreadModel": ("rq4verify.linear.uncertainty", "SpreadModel"),
    "Tolerances": ("rq4verify.compare.verdicts.tolerances", "Tolerances"),
    # JSBSim side
    "write_aircraft": ("rq4verify.aircraft_xml", "write_aircraft"),
    "load_model": ("rq4verify.nonlinear.fdm", "load_model"),
    "trim": ("rq4verify.nonlinear.trim", "trim_level"),
    "linearize": ("rq4verify.nonlinear.linearize", "linearize"),
    "Simulator": ("rq4verify.nonlinear.runner", "Simulator"),
    "NonlinearRun": ("rq4verify.nonlinear.runner", "NonlinearRun"),
    "run_nonlinear": ("rq4verify.nonlinear.runner", "run_nonlinear"),
    # comparisons
    "compare_linearization": ("rq4verify.compare.linearization", "compare_linearization"),
    "compare_modes": ("rq4verify.compare.linearization", "compare_modes"),
    "model_at_trim": ("rq4verify.compare.time.simulation", "model_at_trim"),
    "linear_response": ("rq4verify.compare.time.simulation", "linear_response"),
    "compare_run": ("rq4verify.compare.time.metrics", "compare_run"),
    "fly_steps": ("rq4verify.compare.time.steps", "fly_steps"),
    "validate_frequency_response": ("rq4verify.compare.frequency.validation", "validate"),
    "seed_checks": ("rq4verify.compare.reference.seed", "seed_checks"),
    # runs and reports
    "run_validation": ("rq4verify.compare.runs.pipeline", "run_validation"),
    "write_report": ("rq4verify.compare.report.run_report", "write_report"),
    "run_sweep": ("rq4verify.compare.runs.sweep", "run_sweep"),
    "write_sweep": ("rq4verify.compare.report.sweep_report", "write_sweep"),
    "AircraftSource": ("rq4verify.compare.runs.source", "AircraftSource"),
    "load_batch_config": ("rq4verify.compare.runs.batch", "load_batch_config"),
    "run_batch": ("rq4verify.compare.runs.batch", "run_batch"),
    "write_batch": ("rq4verify.compare.report.batch_report", "write_batch"),
    "run_uncertainty": ("rq4verify.compare.runs.uncertainty", "run_uncertainty"),
    "write_uncertainty": ("rq4verify.compare.report.uncertainty_report", "write_uncertainty"),
    # figures (matplotlib, drawn from results)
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
