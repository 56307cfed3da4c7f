"""Names and limits shared by the main job, sweeps, batches and commands.

One definition each: the pipeline's stage names, the input amplitude of the
time-domain validation (default and smallest; the largest is ``[envelope]`` of
``tolerances.toml``), the report's ramp time and the flight envelope accepted for
conditions (from :mod:`rq4verify.linear.flight_condition`). Nothing numerical is imported:
the command line's parser reads these.
"""

from __future__ import annotations

__all__ = ["ALL_STAGES", "OPTIONAL_STAGES", "KNOWN_STAGES", "DEFAULT_AMPLITUDE_DEG", "MIN_AMPLITUDE_DEG",
           "REPORT_RAMP_TIME_S", "ALTITUDE_RANGE_M", "SPEED_RANGE_KT"]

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
#: Smallest input amplitude [deg] any entry point accepts. A JSBSim run starts from FGTrim's
#: trim, whose residual accelerations (up to its 1e-3 ft/s^2, 1e-4 rad/s^2 tolerance) make
#: the aircraft drift whatever the input: that drift is the error floor of every comparison.
#: Measured at the mission condition (rq4-verify steps), the elevator-step u NRMSE grows as
#: 1/amplitude below 0.1 deg: 0.23 % at 0.1 deg, 1.8 % at 0.01, 18 % at 0.001, 182 % at
#: 1e-4 deg. Below 1e-3 deg the comparison measures the trim residual, not the model (and
#: at 1e-300 deg the NRMSE overflowed to 1e298 %). The largest is the top of the measured
#: linearity envelope, ``[envelope] amplitudes_deg`` of ``tolerances.toml``
#: (:func:`rq4verify.compare.experiments.amplitudes.check_amplitude_deg`).
MIN_AMPLITUDE_DEG = 1e-3
#: The report's ramp reaches its plateau at 10 s (section 4.1.5).
REPORT_RAMP_TIME_S = 10.0


def __getattr__(name):
    # the flight envelope is defined in linear.flight_condition (which imports numpy);
    # re-exported lazily so that the command line's parser can read the constants above
    if name in ("ALTITUDE_RANGE_M", "SPEED_RANGE_KT"):
        from rq4verify.linear import flight_condition   # numpy: imported on first use, keeps --help fast
        return getattr(flight_condition, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
