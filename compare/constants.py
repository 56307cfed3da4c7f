"""Names and limits shared by the main job, sweeps, batches and commands.

One definition each: the pipeline's stage names, the input amplitude of the
time-domain validation (default and limit), the report's ramp time and the
flight envelope accepted for conditions (from :mod:`rq4verify.linear.flight_condition`).
"""

from __future__ import annotations

import math

from rq4verify.linear.errors import InputError

__all__ = ["ALL_STAGES", "OPTIONAL_STAGES", "KNOWN_STAGES", "DEFAULT_AMPLITUDE_DEG", "MIN_AMPLITUDE_DEG",
           "MAX_AMPLITUDE_DEG", "REPORT_RAMP_TIME_S",
           "ALTITUDE_RANGE_M", "SPEED_RANGE_KT", "amplitude_ok", "check_amplitude_deg"]

#: Every stage of the main job, in the order it runs
#: (:func:`rq4verify.compare.runs.pipeline.run_validation`).
ALL_STAGES = ("audit", "linear", "xml", "trim", "linearization", "time_domain", "frequency")
#: Stages run only when asked for (``rq4-verify run --sas``, the batch input set ``sas``):
#: ``sas``, the stability-augmentation job (:func:`rq4verify.compare.runs.sas.run_sas`).
OPTIONAL_STAGES = ("sas",)
#: Every stage name a caller may select, in run order.
KNOWN_STAGES = ALL_STAGES + OPTIONAL_STAGES

#: Amplitude [deg] of the surface steps, ramps and doublets of the main job: the
#: small-perturbation class of ``tolerances.toml`` ([nrmse.small], 0.1 deg).
DEFAULT_AMPLITUDE_DEG = 0.1
#: Largest input amplitude [deg] any entry point accepts: the top of the measured
#: linearity envelope (``[envelope] amplitudes_deg`` of ``tolerances.toml``). Beyond
#: it nothing has been measured (h leaves the 3 % class at 0.46-0.68 deg, theta at
#: 1.1-1.8 deg; p, phi and alpha stay within 3 % up to 10 deg); and from the mission
#: trim (elevator -7.1 deg) a 13 deg trailing-edge-up step already reaches the
#: assumed +/-20 deg limit of the RQ-4A data.
MAX_AMPLITUDE_DEG = 10.0
#: Smallest input amplitude [deg] any entry point accepts. A JSBSim run starts from FGTrim's
#: trim, whose residual accelerations (up to its 1e-3 ft/s^2, 1e-4 rad/s^2 tolerance) make
#: the aircraft drift whatever the input: that drift is the error floor of every comparison.
#: Measured at the mission condition (rq4-verify steps), the elevator-step u NRMSE grows as
#: 1/amplitude below 0.1 deg: 0.23 % at 0.1 deg, 1.8 % at 0.01, 18 % at 0.001, 182 % at
#: 1e-4 deg. Below 1e-3 deg the comparison measures the trim residual, not the model (and
#: at 1e-300 deg the NRMSE overflowed to 1e298 %).
MIN_AMPLITUDE_DEG = 1e-3
#: The report's ramp reaches its plateau at 10 s (section 4.1.5).
REPORT_RAMP_TIME_S = 10.0


def amplitude_ok(amplitude_deg: float) -> bool:
    """Whether |amplitude| [deg] is within :data:`MIN_AMPLITUDE_DEG` .. :data:`MAX_AMPLITUDE_DEG`."""
    return math.isfinite(amplitude_deg) and MIN_AMPLITUDE_DEG <= abs(amplitude_deg) <= MAX_AMPLITUDE_DEG


#: The amplitude rule in words, for error messages.
AMPLITUDE_RULE = (f"must be at least {MIN_AMPLITUDE_DEG:g} deg (below, FGTrim's residual drift "
                  f"dominates) and at most {MAX_AMPLITUDE_DEG:g} deg in magnitude")


def check_amplitude_deg(amplitude_deg: float) -> float:
    """``amplitude_deg`` if :func:`amplitude_ok`, else InputError naming --amplitude-deg."""
    if not amplitude_ok(amplitude_deg):
        raise InputError(f"--amplitude-deg {amplitude_deg} {AMPLITUDE_RULE}")
    return amplitude_deg


def __getattr__(name):
    # the flight envelope is defined in linear.flight_condition (which imports numpy);
    # re-exported lazily so that the command line's parser can read the constants above
    if name in ("ALTITUDE_RANGE_M", "SPEED_RANGE_KT"):
        from rq4verify.linear import flight_condition
        return getattr(flight_condition, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
