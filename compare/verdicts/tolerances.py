"""The one reader of ``compare/data/tolerances.toml``: every acceptance number, typed.

Every tolerance of the project lives in that file with its reason beside it;
code reads it only through :class:`Tolerances`, whose sections are frozen
dataclasses with unit-bearing field names::

    tol = Tolerances.load()              # the packaged file, or Tolerances.load(path)
    tol.trim.angle_deg                   # 0.01 deg: JSBSim trim vs analytic trim
    tol.linearization.mode_rtol          # {(mode, quantity): relative tolerance}
    tol.nrmse("small", "q_dps")          # NRMSE tolerance of a channel in a response-size class
    tol.frequency.magnitude_db           # Bode magnitude over the coherent band

A missing or malformed key is a :class:`ToleranceFileError` naming it.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

from rq4verify.linear.errors import ConfigFileError

__all__ = ["Tolerances", "ToleranceFileError", "default_tolerances", "TrimTolerance",
           "LinearizationTolerance", "WindowSettings", "IdentificationTolerance", "GainSettings",
           "EnvelopeSettings", "SeedStepTolerance", "FrequencyTolerance", "SeedReportTolerance"]


class ToleranceFileError(ConfigFileError):
    """The tolerances file is missing a key or holds a bad value."""


@dataclass(frozen=True)
class TrimTolerance:
    """``[trim]``: JSBSim's FGTrim vs the analytic level trim.

    angle_deg : alpha and elevator [deg]; thrust_pct : thrust, relative [%].
    """

    angle_deg: float
    thrust_pct: float


@dataclass(frozen=True)
class LinearizationTolerance:
    """``[linearization]``: relative tolerance [-] of each (mode, quantity), in checking order."""

    mode_rtol: dict


@dataclass(frozen=True)
class WindowSettings:
    """``[window]``: comparison windows of the time-domain runs.

    phugoid_periods, dutch_roll_periods : window lengths in damped periods [-];
    small_angle_fraction : f of the lateral small-angle bound a_max = sqrt(2 f tol) [-].
    """

    phugoid_periods: float
    dutch_roll_periods: float
    small_angle_fraction: float


@dataclass(frozen=True)
class IdentificationTolerance:
    """``[modes]``: modes identified (ERA) from JSBSim runs vs the linear eigenvalues.

    omega_rel [-], zeta_abs [-], roll_tau_rel [-]; euler_prediction_zeta_abs [-],
    euler_prediction_tau_rel [-] : agreement of the identified bias of JSBSim's default
    integrators with the companion model's prediction.
    """

    omega_rel: float
    zeta_abs: float
    roll_tau_rel: float
    euler_prediction_zeta_abs: float
    euler_prediction_tau_rel: float


@dataclass(frozen=True)
class GainSettings:
    """``[gains]``: static gains; height_time_constants [-] of the run, value_rel [-]."""

    height_time_constants: float
    value_rel: float


@dataclass(frozen=True)
class EnvelopeSettings:
    """``[envelope]``: linearity envelope; nrmse [-] limit, amplitudes_deg [deg] flown."""

    nrmse: float
    amplitudes_deg: tuple


@dataclass(frozen=True)
class SeedStepTolerance:
    """``[seed_tables]``: the report's step/ramp cells against the nonlinear run.

    value_rel [-] (plus half a unit of the last printed digit), time_rel [-] and
    time_abs_s [s] for peak times.
    """

    value_rel: float
    time_rel: float
    time_abs_s: float


@dataclass(frozen=True)
class FrequencyTolerance:
    """``[frequency]``: the frequency-domain checks.

    magnitude_db [dB], phase_deg [deg] over the band of gamma^2 >= coherence_band [-];
    coherence_min [-] excludes points from fits; fit_wn_pct [%], fit_zeta_abs [-],
    fit_tau_pct [%] for the Bode-fit modes; dynamic_range_db [dB], integration_error_fraction
    [-] and estimate_error_fraction [-] (of magnitude_db and phase_deg) bound the compared band.
    """

    magnitude_db: float
    phase_deg: float
    coherence_band: float
    coherence_min: float
    fit_wn_pct: float
    fit_zeta_abs: float
    fit_tau_pct: float
    dynamic_range_db: float
    integration_error_fraction: float
    estimate_error_fraction: float


@dataclass(frozen=True)
class SeedReportTolerance:
    """``[seed_report]``: the report's values recomputed (value_rel [-]) and measured
    (modal_magnitude_db [dB])."""

    value_rel: float
    modal_magnitude_db: float


def _section(cls, data: dict, name: str):
    table = data.get(name)
    if not isinstance(table, dict):
        raise ToleranceFileError(f"tolerances.toml has no [{name}] table; add it with its reasons")
    kw = {}
    for f in dataclasses.fields(cls):
        if f.name not in table:
            raise ToleranceFileError(f"tolerances.toml has no [{name}] {f.name}; add it with its reason")
        v = table[f.name]
        if isinstance(v, list):
            v = tuple(v)
        kw[f.name] = v
    return cls(**kw)


def _mode_rtol(data: dict) -> dict:
    table = data.get("linearization", {}).get("mode_rtol")
    if not isinstance(table, dict) or not table:
        raise ToleranceFileError("tolerances.toml has no [linearization.mode_rtol]; add it with its reason")
    return {(mode, q): float(v) for mode, qs in table.items() for q, v in qs.items()}


@dataclass(frozen=True)
class Tolerances:
    """The parsed ``tolerances.toml`` (see the file for every reason).

    Attributes
    ----------
    data : dict
        The raw document (:meth:`get` reads any key of it).
    trim, linearization, window, identification, gains, envelope, seed_steps,
    frequency, seed_report
        The typed sections (``[modes]`` is :attr:`identification`,
        ``[seed_tables]`` :attr:`seed_steps`).
    """

    data: dict = field(repr=False)
    trim: TrimTolerance = field(init=False)
    linearization: LinearizationTolerance = field(init=False)
    window: WindowSettings = field(init=False)
    identification: IdentificationTolerance = field(init=False)
    gains: GainSettings = field(init=False)
    envelope: EnvelopeSettings = field(init=False)
    seed_steps: SeedStepTolerance = field(init=False)
    frequency: FrequencyTolerance = field(init=False)
    seed_report: SeedReportTolerance = field(init=False)

    def __post_init__(self):
        d = self.data
        sections = {"trim": _section(TrimTolerance, d, "trim"),
                    "linearization": LinearizationTolerance(_mode_rtol(d)),
                    "window": _section(WindowSettings, d, "window"),
                    "identification": _section(IdentificationTolerance, d, "modes"),
                    "gains": _section(GainSettings, d, "gains"),
                    "envelope": _section(EnvelopeSettings, d, "envelope"),
                    "seed_steps": _section(SeedStepTolerance, d, "seed_tables"),
                    "frequency": _section(FrequencyTolerance, d, "frequency"),
                    "seed_report": _section(SeedReportTolerance, d, "seed_report")}
        for name, value in sections.items():
            object.__setattr__(self, name, value)
        self.get("nrmse")

    @classmethod
    def load(cls, path=None) -> "Tolerances":
        """Read ``path`` or the packaged ``compare/data/tolerances.toml``."""
        try:
            if path is None:
                text = resources.files("rq4verify.compare").joinpath("data/tolerances.toml").read_text(
                    encoding="utf-8")
            else:
                with open(path, encoding="utf-8") as fh:
                    text = fh.read()
            data = tomllib.loads(text)
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ToleranceFileError(f"cannot read tolerances file {path or 'package data'}: "
                                     f"{exc}") from exc
        return cls(data)

    def get(self, *keys):
        """The raw value at ``keys`` (e.g. ``get("window", "phugoid_periods")``)."""
        d = self.data
        for k in keys:
            if not isinstance(d, dict) or k not in d:
                raise ToleranceFileError(f"tolerances.toml has no [{'.'.join(keys[:-1])}] "
                                         f"{keys[-1]}; add it with its reason")
            d = d[k]
        return d

    def nrmse_classes(self) -> list:
        """``[(name, speed_rel, smallest tolerance)]`` of ``[nrmse]``, smallest speed_rel first."""
        out = []
        for name, c in self.get("nrmse").items():
            tols = [float(v) for k, v in c.items() if k != "speed_rel"]
            out.append((name, float(c["speed_rel"]), min(tols)))
        return sorted(out, key=lambda x: x[1])

    def response_class(self, speed_rel: float, angle_rad: float = 0.0) -> str | None:
        """Name of the NRMSE class of a linear response with peak |dV/V| ``speed_rel`` [-] and
        peak |alpha|, |beta| ``angle_rad`` [rad] (None: above every class)."""
        for name, v_max, t_min in self.nrmse_classes():
            if (abs(speed_rel) <= v_max * (1 + 1e-9)
                    and abs(angle_rad) <= self.small_angle_bound_rad(t_min) * (1 + 1e-9)):
                return name
        return None

    def beyond_classes(self, speed_rel: float, angle_rad: float = 0.0) -> str:
        """Why a response of peak |dV/V| ``speed_rel`` [-] and |alpha|, |beta| ``angle_rad`` [rad]
        has no NRMSE class: the bounds of the largest class it exceeds, with its size ("" when a
        class holds). The reason of a not-judged time-domain check."""
        if self.response_class(speed_rel, angle_rad) is not None:
            return ""
        name, v_max, t_min = self.nrmse_classes()[-1]
        a_max = self.small_angle_bound_rad(t_min)
        over = []
        if abs(speed_rel) > v_max * (1 + 1e-9):
            over.append(f"peak abs(dV/V) {100 * abs(speed_rel):.3g} % > {100 * v_max:.3g} %")
        if abs(angle_rad) > a_max * (1 + 1e-9):
            over.append(f"peak abs(alpha), abs(beta) {math.degrees(abs(angle_rad)):.3g} deg > "
                        f"{math.degrees(a_max):.3g} deg")
        return (f"response beyond the largest NRMSE class '{name}' ({'; '.join(over)}): no "
                f"tolerance holds at this size; use a smaller input (--amplitude-deg)")

    def nrmse(self, cls: str | None, column: str) -> float | None:
        """NRMSE tolerance [-] of ``column`` in class ``cls`` (None: no class, no tolerance)."""
        return None if cls is None else float(self.get("nrmse", cls, column))

    def small_angle_bound_rad(self, nrmse_tolerance: float) -> float:
        """a_max = sqrt(2 f tol) [rad] (see [window] small_angle_fraction)."""
        return math.sqrt(2.0 * self.window.small_angle_fraction * nrmse_tolerance)


@lru_cache(maxsize=1)
def default_tolerances() -> Tolerances:
    """The packaged tolerances, read once per process."""
    return Tolerances.load()


@dataclass(frozen=True)
class SasTolerance:
    """``[sas]``: the stability-augmentation checks (:mod:`rq4verify.compare.runs.sas`).

    closed_loop_mode_rtol [-]: closed-loop modes of JSBSim's linearization (closed with
    the XML's FCS) relative to the analytic closed loop; magnitude_db [dB], phase_deg [deg]: the broken-loop frequency response;
    gain_margin_db [dB], phase_margin_deg [deg], crossover_rel [-]: the margins;
    line_spacing_fraction [-], band_factor [-], settle_decay_db [dB]: the loop-break excitation.
    """

    closed_loop_mode_rtol: float
    magnitude_db: float
    phase_deg: float
    gain_margin_db: float
    phase_margin_deg: float
    crossover_rel: float
    line_spacing_fraction: float
    band_factor: float
    settle_decay_db: float


def sas_tolerance(tol: Tolerances) -> SasTolerance:
    """The ``[sas]`` section of ``tol``, typed."""
    return _section(SasTolerance, tol.data, "sas")
