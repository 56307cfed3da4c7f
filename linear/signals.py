"""Control inputs and the time-history column schema, shared by the linear and JSBSim sides.

JSBSim-free: the linear simulation (:mod:`rq4verify.compare.time`) and the JSBSim runner
(:mod:`rq4verify.nonlinear.runner`) both fly an :class:`InputSignal` and both return
histories with the columns of :data:`HISTORY_COLUMNS`.

Time histories are pandas DataFrames of **deviations from trim**, sampled at a
fixed output rate, with units in the column names: ``t_s``, ``u_mps``
(true-airspeed deviation, equal to the stability-axis u perturbation to first
order), ``alpha_deg``, ``theta_deg``, ``q_dps``, ``beta_deg``, ``p_dps``,
``r_dps``, ``phi_deg``, ``psi_deg``, ``h_m``, ``elevator_deg``,
``aileron_deg``, ``rudder_deg``. Inputs are deviations from the trimmed surface
deflections [rad] with the signs of :mod:`rq4verify.linear.conventions`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from . import units
from rq4verify.vocabulary import COLUMN_OF_STATE, HISTORY_COLUMNS, OUTPUT_STATE, SUBSYSTEM_OF_SURFACE, SURFACES
from rq4verify.vocabulary import short_name

from .errors import InputError

__all__ = ["SURFACES", "SUBSYSTEM_OF_SURFACE", "STATE_COLUMNS", "HISTORY_COLUMNS", "InputSignal", "ThrottleInput",
           "THROTTLE", "THROTTLE_COLUMN",
           "column_of", "si_factor", "divisor_output_rate_hz"]

# SURFACES, SUBSYSTEM_OF_SURFACE and HISTORY_COLUMNS: the vocabulary's (rq4verify.vocabulary).
#: History column of each linear-model state (SI) and the factor SI -> column unit.
STATE_COLUMNS = {s: (c, units.DEG_PER_RAD if c.endswith(("_deg", "_dps")) else 1.0)
                 for s, c in COLUMN_OF_STATE.items()}
#: Transfer-function output names that differ from the state names (u is the speed state V).
_OUTPUT_STATE = OUTPUT_STATE
INPUT_KINDS = ("step", "ramp", "doublet", "sampled")


def column_of(name: str) -> str:
    """History column of a state or transfer-function output name (``"u"``, ``"V"`` or the model's
    ``"u_mps"`` -> ``u_mps``; ``"alpha_rad"`` -> ``alpha_deg``)."""
    name = short_name(name)
    return STATE_COLUMNS[_OUTPUT_STATE.get(name, name)][0]


def si_factor(column: str) -> float:
    """Factor from a history column's unit to SI: [rad/deg] for ``*_deg``/``*_dps``, 1 for ``*_mps``/``*_m``."""
    return units.RAD_PER_DEG if column.endswith(("_deg", "_dps")) else 1.0


def divisor_output_rate_hz(dt_s: float, wanted_hz: float) -> float:
    """The lowest output rate >= ``wanted_hz`` [Hz] that divides the integration rate 1/dt_s."""
    n = max(1, int(math.floor(1.0 / (dt_s * wanted_hz))))
    return 1.0 / (n * dt_s)


@dataclass(frozen=True)
class InputSignal:
    """A control input on one surface, as a deviation from trim.

    Parameters
    ----------
    surface : {"elevator", "aileron", "rudder"}
        The surface deflected (sign conventions: :mod:`rq4verify.linear.conventions`).
    kind : {"step", "ramp", "doublet", "sampled"}
        ``ramp`` is the report's saturated ramp: 0 -> amplitude over
        ``ramp_time_s``, then held. ``doublet``: +amplitude for ``width_s``,
        then -amplitude for ``width_s``, then 0. ``sampled``: linear
        interpolation of (``times_s``, ``values_rad``), held after the end.
    amplitude_rad : float
        Step height / ramp plateau / doublet amplitude [rad].
    start_s : float
        Time the input begins [s].
    ramp_time_s, width_s : float
        Ramp duration and doublet half-width [s].
    times_s, values_rad : tuple
        Samples of a ``sampled`` input [s], [rad].

    Raises
    ------
    InputError
        An unknown surface or kind, a ramp without duration, mismatched samples.

    Examples
    --------
    >>> from rq4verify import InputSignal
    >>> step = InputSignal.from_degrees("elevator", "step", 0.1)
    >>> round(step.amplitude_rad, 6), step.value_rad(-1.0), round(step.value_rad(5.0), 6)
    (0.001745, 0.0, 0.001745)
    """

    surface: str
    kind: str = "step"
    amplitude_rad: float = math.radians(1.0)
    start_s: float = 0.0
    ramp_time_s: float = 10.0
    width_s: float = 1.0
    times_s: tuple = ()
    values_rad: tuple = ()

    def __post_init__(self):
        if self.surface not in SURFACES:
            raise InputError(f"input surface must be one of {', '.join(SURFACES)}, got '{self.surface}'")
        if self.kind not in INPUT_KINDS:
            raise InputError(f"input kind must be step, ramp, doublet or sampled, got '{self.kind}'")
        if self.kind == "ramp" and not self.ramp_time_s > 0:
            raise InputError("ramp_time_s must be positive")
        if self.kind == "sampled" and (len(self.times_s) < 2 or len(self.times_s) != len(self.values_rad)):
            raise InputError("a sampled input needs matching times_s and values_rad (at least 2)")

    def value_rad(self, t_s):
        """Deflection deviation at time(s) ``t_s``.

        Parameters
        ----------
        t_s : float or array_like
            Time [s] from the start of the record.

        Returns
        -------
        float or numpy.ndarray
            The deviation from trim [rad], a float for a scalar ``t_s``.
        """
        t = np.asarray(t_s, dtype=float) - self.start_s
        a = self.amplitude_rad
        if self.kind == "step":
            v = np.where(t >= 0.0, a, 0.0)
        elif self.kind == "ramp":
            v = a * np.clip(t / self.ramp_time_s, 0.0, 1.0)
        elif self.kind == "doublet":
            v = np.where((t >= 0) & (t < self.width_s), a,
                         np.where((t >= self.width_s) & (t < 2 * self.width_s), -a, 0.0))
        else:
            v = np.interp(t, np.asarray(self.times_s), np.asarray(self.values_rad), left=0.0)
        return v if np.ndim(t_s) else float(v)

    @classmethod
    def from_degrees(cls, surface: str, kind: str = "step", amplitude_deg: float = 1.0, **kw):
        """The same input with its amplitude given in [deg].

        Parameters
        ----------
        surface : {"elevator", "aileron", "rudder"}
            The surface deflected.
        kind : {"step", "ramp", "doublet", "sampled"}
            The shape (see the class).
        amplitude_deg : float
            Step height / ramp plateau / doublet amplitude [deg].
        **kw : dict
            The other fields (``start_s``, ``ramp_time_s``, ``width_s``, ...).

        Returns
        -------
        InputSignal
            With ``amplitude_rad`` = radians(``amplitude_deg``).
        """
        return cls(surface=surface, kind=kind, amplitude_rad=math.radians(amplitude_deg), **kw)

    def to_dict(self) -> dict:
        """The input as plain data.

        Returns
        -------
        dict
            The fields, and ``amplitude_deg``.
        """
        d = dataclasses.asdict(self)
        d["amplitude_deg"] = math.degrees(self.amplitude_rad)
        return d


#: The throttle as an input name (the longitudinal models' ``throttle`` input) and its history column:
#: the deviation of the normalized throttle command from the trim [-].
THROTTLE = "throttle"
THROTTLE_COLUMN = "throttle_norm"


@dataclass(frozen=True)
class ThrottleInput:
    """A throttle input: the deviation of every engine's normalized throttle command from the trim [-].

    The throttle is not a surface: its value is a share of the command's 0..1 range, not an angle
    (the longitudinal models' ``throttle`` input, :func:`rq4verify.linear.model.longitudinal_statespace`,
    dT/d(throttle) of every engine together). ``kind``, ``start_s``, ``ramp_time_s`` and ``width_s``
    as :class:`InputSignal`'s.
    """

    kind: str = "step"
    amplitude: float = 0.01
    start_s: float = 0.0
    ramp_time_s: float = 10.0
    width_s: float = 1.0

    #: The input it drives (the same attribute as :attr:`InputSignal.surface`).
    surface = THROTTLE

    def __post_init__(self):
        if self.kind not in ("step", "ramp", "doublet"):
            raise InputError(f"throttle input kind must be step, ramp or doublet, got '{self.kind}'")
        if not math.isfinite(self.amplitude) or abs(self.amplitude) > 1.0:
            raise InputError(f"throttle amplitude must be within -1..1 of the normalized command, got "
                             f"{self.amplitude}")
        if self.kind == "ramp" and not self.ramp_time_s > 0:
            raise InputError("ramp_time_s must be positive")

    def value(self, t_s):
        """Throttle deviation [-] at time(s) ``t_s`` [s]."""
        return InputSignal("elevator", self.kind, self.amplitude, self.start_s, self.ramp_time_s,
                           self.width_s).value_rad(t_s)

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "surface": THROTTLE}
