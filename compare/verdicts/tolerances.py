"""The one reader of ``compare/data/tolerances.toml``: every acceptance number, typed.

Every tolerance of the project lives in that file with its reason beside it;
code reads it only through :class:`Tolerances`, whose sections are frozen
dataclasses with unit-bearing field names::

    tol = Tolerances.load()              # the packaged file, or Tolerances.load(path)
    tol = Tolerances.load_overrides("my.toml")   # a partial file merged over the packaged one
    tol.trim.angle_deg                   # 0.01 deg: JSBSim trim vs analytic trim
    tol.linearization.mode_rtol          # {(mode, quantity): relative tolerance}
    tol.nrmse("small", "q_dps")          # NRMSE tolerance of a channel in a response-size class
    tol.frequency.magnitude_db           # Bode magnitude over the coherent band
    tol.sas.crossover_rel                # the stability-augmentation checks

Every job takes ``tolerances=`` (default: the packaged file, read once per process by
:func:`default_tolerances`, the only reader of that default) and threads it down; the command
line's ``--tolerances FILE`` is :meth:`Tolerances.load_overrides`. A result states which
tolerances it used and where they came from (:meth:`Tolerances.provenance`: the file, its
SHA-256 and the keys it overrides).

A missing, malformed or unknown key is a :class:`ToleranceFileError` naming it (a
:class:`~rq4verify.errors.ConfigFileError`: one line and exit code 2 on the command line).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

from rq4verify.errors import ConfigFileError

__all__ = ["Tolerances", "ToleranceFileError", "default_tolerances", "TrimTolerance",
           "LinearizationTolerance", "WindowSettings", "IdentificationTolerance", "GainSettings",
           "EnvelopeSettings", "SeedStepTolerance", "FrequencyTolerance", "SeedReportTolerance",
           "SasTolerance", "JsbsimLinearizationTolerance", "PACKAGED"]

#: Where the packaged tolerances live (package data of ``rq4verify.compare``).
PACKAGED = "compare/data/tolerances.toml"


class ToleranceFileError(ConfigFileError):
    """The tolerances file is missing a key or holds a bad value.

    Parameters
    ----------
    message : str
        What is wrong and how to fix it.
    field_name : str, optional
        The dotted key (``"frequency.magnitude_db"``), put before the message.
    path : str, optional
        The file, put first.
    """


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
    """``[envelope]``: linearity envelope; nrmse [-] limit, amplitudes_deg [deg] flown (their
    largest is the largest input amplitude any entry point accepts, :attr:`max_amplitude_deg`)."""

    nrmse: float
    amplitudes_deg: tuple

    @property
    def max_amplitude_deg(self) -> float:
        """The top of the measured linearity envelope [deg]: nothing above it is measured."""
        return float(max(self.amplitudes_deg))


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
    fit_cancellation_rel: float

    def integration_limits(self) -> tuple[float, float]:
        """(dB, deg): the integration error a compared line may carry (integration_error_fraction
        of magnitude_db and phase_deg)."""
        return (self.integration_error_fraction * self.magnitude_db,
                self.integration_error_fraction * self.phase_deg)

    def estimate_limits(self) -> tuple[float, float]:
        """(dB, deg): the random error a compared line's estimate may carry (estimate_error_fraction
        of magnitude_db and phase_deg)."""
        return (self.estimate_error_fraction * self.magnitude_db,
                self.estimate_error_fraction * self.phase_deg)


@dataclass(frozen=True)
class SeedReportTolerance:
    """``[seed_report]``: the report's values recomputed (value_rel [-]) and measured
    (modal_magnitude_db [dB])."""

    value_rel: float
    modal_magnitude_db: float


@dataclass(frozen=True)
class SasTolerance:
    """``[sas]``: the stability-augmentation checks (:mod:`rq4verify.compare.runs.sas`).

    closed_loop_mode_rtol [-]: closed-loop modes of JSBSim's linearization (closed with
    the XML's FCS) relative to the analytic closed loop; xml_readback_rel [-]: the SAS read back
    from the XML against the design; magnitude_db [dB], phase_deg [deg]: the broken-loop frequency response;
    gain_margin_db [dB], phase_margin_deg [deg], crossover_rel [-]: the margins;
    line_spacing_fraction [-], band_factor [-], settle_decay_db [dB]: the loop-break excitation;
    nrmse_per_speed_excursion [-], speed_excursion_share [-]: the closed-loop step amplitude rule.
    """

    closed_loop_mode_rtol: float
    xml_readback_rel: float
    magnitude_db: float
    phase_deg: float
    gain_margin_db: float
    phase_margin_deg: float
    crossover_rel: float
    line_spacing_fraction: float
    band_factor: float
    settle_decay_db: float
    nrmse_per_speed_excursion: float
    speed_excursion_share: float


@dataclass(frozen=True)
class JsbsimLinearizationTolerance:
    """``[jsbsim_linearization]``: a JSBSim model's extracted modes against its FGLinearization.

    wn_rel [-], zeta_abs [-], tau_rel [-] for a pure-gain FCS; ``dynamic_fcs_*`` for an FCS with
    state in the loop.
    """

    wn_rel: float
    zeta_abs: float
    tau_rel: float
    dynamic_fcs_wn_rel: float
    dynamic_fcs_zeta_abs: float
    dynamic_fcs_tau_rel: float

    def mode_tolerances(self, dynamic_fcs: bool) -> dict:
        """``{"wn_rad_s", "zeta", "tau_s"}``: the tolerance of each modal quantity."""
        if dynamic_fcs:
            return {"wn_rad_s": self.dynamic_fcs_wn_rel, "zeta": self.dynamic_fcs_zeta_abs,
                    "tau_s": self.dynamic_fcs_tau_rel}
        return {"wn_rad_s": self.wn_rel, "zeta": self.zeta_abs, "tau_s": self.tau_rel}


def _section(cls, data: dict, name: str, where: str = "tolerances.toml"):
    table = data.get(name)
    if not isinstance(table, dict):
        raise ToleranceFileError(f"{where} has no [{name}] table; add it with its reasons")
    kw = {}
    for f in dataclasses.fields(cls):
        if f.name not in table:
            raise ToleranceFileError(f"{where} has no [{name}] {f.name}; add it with its reason")
        v = table[f.name]
        if isinstance(v, list):
            v = tuple(v)
        kw[f.name] = v
    return cls(**kw)


def _mode_rtol(data: dict, where: str = "tolerances.toml") -> dict:
    table = data.get("linearization", {}).get("mode_rtol")
    if not isinstance(table, dict) or not table:
        raise ToleranceFileError(f"{where} has no [linearization.mode_rtol]; add it with its reason")
    return {(mode, q): float(v) for mode, qs in table.items() for q, v in qs.items()}


#: Typed section -> (attribute of Tolerances, table of the file).
_SECTIONS = ((TrimTolerance, "trim", "trim"), (WindowSettings, "window", "window"),
             (IdentificationTolerance, "identification", "modes"), (GainSettings, "gains", "gains"),
             (EnvelopeSettings, "envelope", "envelope"), (SeedStepTolerance, "seed_steps", "seed_tables"),
             (FrequencyTolerance, "frequency", "frequency"),
             (SeedReportTolerance, "seed_report", "seed_report"), (SasTolerance, "sas", "sas"),
             (JsbsimLinearizationTolerance, "jsbsim_linearization", "jsbsim_linearization"))


def _known_keys(data: dict) -> set:
    """Every dotted key a tolerances document may hold, from the typed sections and the packaged
    document's open tables (``[nrmse.CLASS]`` channels, ``[linearization.mode_rtol]``)."""
    keys = {"schema_version"}
    for cls, _, table in _SECTIONS:
        keys.add(table)
        keys.update(f"{table}.{f.name}" for f in dataclasses.fields(cls))

    def walk(d, prefix):
        for k, v in d.items():
            keys.add(prefix + k)
            if isinstance(v, dict):
                walk(v, prefix + k + ".")
    walk({"linearization": data.get("linearization", {}), "nrmse": data.get("nrmse", {})}, "")
    return keys


def _leaves(d: dict, prefix: str = ""):
    """(dotted key, value) of every leaf of ``d`` (tables are walked, lists are leaves)."""
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


def _check_value(key: str, value, like, path: str | None) -> None:
    """A tolerance is a positive finite number (a list of them for the envelope's amplitudes),
    of the kind the packaged file holds there."""
    def bad(why):
        raise ToleranceFileError(f"{why}; give a positive number as in {PACKAGED}", field_name=key,
                                 path=path)
    if key == "schema_version":
        if value != like:
            raise ToleranceFileError(f"schema_version {value!r} is not {like}; write the file for "
                                     f"schema {like}", field_name=key, path=path)
        return
    if isinstance(like, list):
        if not isinstance(value, list) or not value:
            bad(f"expected a list of numbers, got {value!r}")
        for v in value:
            _check_value(key, v, like[0], path)
        return
    if isinstance(like, dict) or isinstance(value, dict):
        if not (isinstance(like, dict) and isinstance(value, dict)):
            bad(f"expected {'a table' if isinstance(like, dict) else 'a number'}, got {value!r}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        bad(f"expected a number, got {value!r}")
    if not (math.isfinite(value) and value > 0):
        bad(f"{value!r} is not a positive finite number")


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


def _digest(data: dict) -> str:
    """SHA-256 of a tolerances document (canonical JSON: the same numbers give the same digest,
    however the file was laid out or commented)."""
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _read(path) -> tuple[str, bytes]:
    """(text, bytes) of the packaged file (``path`` None) or of ``path``."""
    try:
        if path is None:
            raw = resources.files("rq4verify.compare").joinpath("data/tolerances.toml").read_bytes()
        else:
            raw = Path(path).read_bytes()
        return raw.decode("utf-8"), raw
    except (OSError, UnicodeDecodeError) as exc:
        raise ToleranceFileError(f"cannot read tolerances file {path or PACKAGED}: {exc}",
                                 path=None if path is None else str(path)) from exc


def _parse(text: str, path) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ToleranceFileError(f"cannot read tolerances file {path or PACKAGED}: {exc}",
                                 path=None if path is None else str(path)) from exc


@dataclass(frozen=True)
class Tolerances:
    """The parsed ``tolerances.toml`` (see the file for every reason).

    Made by :meth:`load` or :meth:`load_overrides`; the typed sections are parsed from
    ``data`` when it is made.

    Parameters
    ----------
    data : dict
        The raw document (:meth:`get` reads any key of it).
    source : str
        Where it came from: ``compare/data/tolerances.toml`` (the packaged file), a path, or
        ``<path> over compare/data/tolerances.toml`` (:meth:`load_overrides`).
    file_sha256 : str or None
        SHA-256 of the bytes of the file read (the override file for :meth:`load_overrides`).
    overrides : tuple of str
        The dotted keys an override file set (empty otherwise).

    Attributes
    ----------
    trim, linearization, window, identification, gains, envelope, seed_steps,
    frequency, seed_report, sas, jsbsim_linearization
        The typed sections (``[modes]`` is :attr:`identification`,
        ``[seed_tables]`` :attr:`seed_steps`).

    Raises
    ------
    ToleranceFileError
        A section or key missing from ``data``, or a bad value.

    Examples
    --------
    >>> from rq4verify import Tolerances
    >>> tol = Tolerances.load()
    >>> tol.frequency.magnitude_db, tol.frequency.phase_deg
    (0.5, 3.0)
    >>> tol.nrmse("small", "u_mps")
    0.01
    """

    data: dict = field(repr=False)
    source: str = PACKAGED
    file_sha256: str | None = None
    overrides: tuple = ()
    trim: TrimTolerance = field(init=False)
    linearization: LinearizationTolerance = field(init=False)
    window: WindowSettings = field(init=False)
    identification: IdentificationTolerance = field(init=False)
    gains: GainSettings = field(init=False)
    envelope: EnvelopeSettings = field(init=False)
    seed_steps: SeedStepTolerance = field(init=False)
    frequency: FrequencyTolerance = field(init=False)
    seed_report: SeedReportTolerance = field(init=False)
    sas: SasTolerance = field(init=False)
    jsbsim_linearization: JsbsimLinearizationTolerance = field(init=False)

    def __post_init__(self):
        d, where = self.data, self.source
        for cls, attr, table in _SECTIONS:
            object.__setattr__(self, attr, _section(cls, d, table, where))
        object.__setattr__(self, "linearization", LinearizationTolerance(_mode_rtol(d, where)))
        self.get("nrmse")

    @classmethod
    def load(cls, path=None) -> "Tolerances":
        """Read a whole tolerances file: ``path``, or the packaged ``compare/data/tolerances.toml``.

        Every key must be one the packaged file's sections know (a misspelt key would
        otherwise be silently ignored); see :meth:`load_overrides` for a partial file.

        Parameters
        ----------
        path : str or Path, optional
            A whole tolerances file; default the packaged one.

        Returns
        -------
        Tolerances
            Its ``source`` and ``file_sha256`` say which file it was.

        Raises
        ------
        ToleranceFileError
            A missing file, bad TOML, an unknown or missing key, a bad value.
        """
        text, raw = _read(path)
        data = _parse(text, path)
        if path is not None:
            known = _known_keys(_parse(_read(None)[0], None))
            unknown = sorted(k for k, _ in _leaves(data) if k not in known and not k.startswith(
                ("nrmse.", "linearization.mode_rtol.")))
            if unknown:
                raise ToleranceFileError(f"unknown key (no check reads it); the keys are those of "
                                         f"{PACKAGED}", field_name=unknown[0], path=str(path))
        return cls(data, source=PACKAGED if path is None else str(path),
                   file_sha256=hashlib.sha256(raw).hexdigest())

    @classmethod
    def load_overrides(cls, path, base: "Tolerances | None" = None) -> "Tolerances":
        """A partial tolerances file merged over ``base`` (default: the packaged tolerances).

        ``path`` holds only the keys to change, in the packaged file's tables
        (``[frequency]\\nmagnitude_db = 0.3``). Every key must exist there and every value be
        a positive finite number (a list of them for ``[envelope] amplitudes_deg``): anything
        else is a :class:`ToleranceFileError` naming the key and the file.

        Parameters
        ----------
        path : str or Path
            The partial file.
        base : Tolerances, optional
            What it is merged over; default the packaged tolerances.

        Returns
        -------
        Tolerances
            The merged tolerances; ``overrides`` lists the keys the file set, ``source`` reads
            ``"<path> over <base source>"``.

        Raises
        ------
        ToleranceFileError
            An unknown key, a table given as a value, a value that is not a positive finite
            number.
        """
        base = base or default_tolerances()
        text, raw = _read(path)
        over = _parse(text, path)
        base_leaves = dict(_leaves(base.data))
        known = _known_keys(base.data) | set(base_leaves)
        keys = []
        for key, value in _leaves(over):
            if key not in known:
                raise ToleranceFileError(f"unknown key: {PACKAGED} has no such tolerance (a table "
                                         f"and its key, e.g. [frequency] magnitude_db)",
                                         field_name=key, path=str(path))
            if key not in base_leaves:
                raise ToleranceFileError("a table, not a value: give its keys", field_name=key,
                                         path=str(path))
            _check_value(key, value, base_leaves[key], str(path))
            keys.append(key)
        return cls(_merge(base.data, over), source=f"{path} over {base.source}",
                   file_sha256=hashlib.sha256(raw).hexdigest(), overrides=tuple(base.overrides) + tuple(keys))

    @property
    def sha256(self) -> str:
        """SHA-256 of the document in force (canonical JSON of :attr:`data`)."""
        return _digest(self.data)

    def provenance(self) -> dict:
        """Which tolerances a result used and where they came from (summary.json, the reports).

        Returns
        -------
        dict
            ``source``, ``file_sha256`` (of the file read), ``sha256`` (of the document in
            force) and ``overrides`` (``{dotted key: value}`` an override file set).
        """
        return {"source": self.source, "file_sha256": self.file_sha256, "sha256": self.sha256,
                "overrides": {k: self.get(*k.split(".")) for k in self.overrides}}

    def digest(self) -> str:
        """SHA-256 of the whole document (canonical JSON).

        Part of every batch case's key, so a case computed against other tolerances is
        computed again.

        Returns
        -------
        str
            The hex digest.
        """
        import hashlib
        import json
        text = json.dumps(self.data, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    def get(self, *keys):
        """The raw value at ``keys`` (e.g. ``get("window", "phugoid_periods")``).

        Parameters
        ----------
        *keys : str
            The table names and the key, outermost first.

        Returns
        -------
        object
            The value (a number, a list or a table as a dict).

        Raises
        ------
        ToleranceFileError
            No such key.
        """
        d = self.data
        for k in keys:
            if not isinstance(d, dict) or k not in d:
                raise ToleranceFileError(f"tolerances.toml has no [{'.'.join(keys[:-1])}] "
                                         f"{keys[-1]}; add it with its reason")
            d = d[k]
        return d

    def nrmse_classes(self) -> list:
        """The NRMSE classes of ``[nrmse]``.

        Returns
        -------
        list of tuple
            ``(name, speed_rel [-], smallest tolerance of the class [-])``, smallest speed_rel
            first.
        """
        out = []
        for name, c in self.get("nrmse").items():
            tols = [float(v) for k, v in c.items() if k != "speed_rel"]
            out.append((name, float(c["speed_rel"]), min(tols)))
        return sorted(out, key=lambda x: x[1])

    def response_class(self, speed_rel: float, angle_rad: float = 0.0) -> str | None:
        """The NRMSE class of a linear response of a given size.

        Parameters
        ----------
        speed_rel : float
            Its peak abs(dV/V) [-].
        angle_rad : float
            Its peak abs(alpha), abs(beta) [rad].

        Returns
        -------
        str or None
            The strictest class that holds it; None above every class.
        """
        for name, v_max, t_min in self.nrmse_classes():
            if (abs(speed_rel) <= v_max * (1 + 1e-9)
                    and abs(angle_rad) <= self.small_angle_bound_rad(t_min) * (1 + 1e-9)):
                return name
        return None

    def beyond_classes(self, speed_rel: float, angle_rad: float = 0.0) -> str:
        """Why a response has no NRMSE class: the reason of a not-judged time-domain check.

        Parameters
        ----------
        speed_rel : float
            Its peak abs(dV/V) [-].
        angle_rad : float
            Its peak abs(alpha), abs(beta) [rad].

        Returns
        -------
        str
            The bounds of the largest class it exceeds, with its size; "" when a class holds.
        """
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
        """The NRMSE tolerance of a history column in a class.

        Parameters
        ----------
        cls : str or None
            The class (:meth:`response_class`).
        column : str
            The history column (``"u_mps"``, ``"alpha_deg"``, ...).

        Returns
        -------
        float or None
            The tolerance [-] (0.01 = 1 %); None when ``cls`` is None.
        """
        return None if cls is None else float(self.get("nrmse", cls, column))

    def small_angle_bound_rad(self, nrmse_tolerance: float) -> float:
        """The largest angle a lateral window lets through for an NRMSE tolerance.

        Parameters
        ----------
        nrmse_tolerance : float
            The tolerance [-].

        Returns
        -------
        float
            a_max = sqrt(2 f tol) [rad], f = ``[window] small_angle_fraction``.
        """
        return math.sqrt(2.0 * self.window.small_angle_fraction * nrmse_tolerance)


@lru_cache(maxsize=1)
def default_tolerances() -> Tolerances:
    """The packaged tolerances, read once per process: the default of every job's ``tolerances=``
    (and nowhere else: below the jobs, tolerances are passed down)."""
    return Tolerances.load()
