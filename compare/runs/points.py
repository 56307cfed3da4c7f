"""Sweep points: their keys, their results and the resumable store of ``points/*.json``.

Each point's result is saved as soon as it is known, as one small JSON file
``<out>/points/h<alt>_v<speed>_<key>.json`` written atomically (temporary file
+ rename). Its key (:func:`point_key`) hashes the aircraft data file's bytes,
the derivative frame, the altitude, the speed, the tolerances in force and the package version,
so a re-run of the same sweep loads the points already done and computes only the others; a
changed data file, other tolerances or a new version recomputes everything. Killing a sweep loses at
most the points in flight, never a saved one.

A point file holds a digest of its content (:func:`rq4verify._cache.seal`): one
edited by hand is a miss. The verdict it holds is not taken on reuse: the sweep
derives it again from the stored trims and modes
(:func:`rq4verify.compare.runs.sweep.judge_point`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flying_qualities import FlyingQualityInputs

from rq4verify._cache import seal, unseal
from rq4verify._io import to_jsonable
from rq4verify._names import inside
from rq4verify._text import json_text
from rq4verify.vocabulary import MODE_QUANTITIES as VOCABULARY_MODE_QUANTITIES
from rq4verify.vocabulary import OSCILLATORY_MODES, REAL_MODES

from ..io import atomic_write_text, ensure_dir
from ..verdicts.tolerances import Tolerances

__all__ = ["POINT_SCHEMA", "MODE_QUANTITIES", "STATUS_VALIDATED", "STATUS_MISMATCH", "STATUS_NO_TRIM",
           "STATUS_ERROR", "STATUS_NOT_JUDGED", "STATUS_OUTSIDE_ENVELOPE", "STATUSES", "UNJUDGED_STATUSES", "package_version", "point_key", "point_filename", "TrimValues", "ModeValues",
           "PointTask", "PointResult", "PointStore"]

#: Version of the point-file layout (part of the key). 2: flying-qualities inputs per side
#: and the derivative frame; 3: not-judged checks counted, the data's envelope; 4: the analytic
#: modes the checks compared (at JSBSim's trim), from which a reused point's verdict is derived
#: again, and the content digest.
POINT_SCHEMA = 4

#: Modal quantities tabulated per point: (mode, quantity), the vocabulary's in its order.
MODE_QUANTITIES = tuple((m, q) for m, qs in VOCABULARY_MODE_QUANTITIES.items() for q in qs)

STATUS_VALIDATED = "validated"   # both trim, every check passes
STATUS_MISMATCH = "mismatch"     # a check fails, or only one side trims
STATUS_NO_TRIM = "no_trim"       # neither side trims (outside the envelope)
STATUS_ERROR = "error"           # any other error at this point
STATUS_NOT_JUDGED = "not_judged"  # no check fails, but one or more cannot be judged
STATUS_OUTSIDE_ENVELOPE = "outside_data_envelope"   # outside where the data's derivatives hold


def package_version() -> str:
    """The installed rq4-verify version (part of every point key)."""
    try:
        return metadata.version("rq4-verify")
    except metadata.PackageNotFoundError:   # pragma: no cover - source checkout
        return "unknown"


def point_key(aircraft_sha256: str, altitude_m: float, speed_kt: float,
              version: str | None = None, derivative_frame: str = "stability",
              tolerances_sha256: str | None = None) -> str:
    """Key of one grid point's result: a hash of everything the result depends on.

    ``derivative_frame`` is the frame the point is computed in
    (``AircraftData.derivative_frame``): the same data file in the other frame
    is another point. ``tolerances_sha256``: the tolerances its checks used
    (:attr:`~rq4verify.compare.verdicts.tolerances.Tolerances.sha256`).
    """
    version = package_version() if version is None else version
    text = json.dumps({"schema": POINT_SCHEMA, "aircraft_sha256": aircraft_sha256,
                       "derivative_frame": derivative_frame,
                       "altitude_m": float(altitude_m), "speed_kt": float(speed_kt),
                       "tolerances_sha256": tolerances_sha256, "version": version}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


def point_filename(altitude_m: float, speed_kt: float, key: str) -> str:
    """``h<alt>_v<speed>_<key>.json`` (readable, and unique through the key)."""
    return f"h{altitude_m:g}_v{speed_kt:g}_{key}.json"


# ---------------------------------------------------------------------------
# per-point results


def _finite(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class TrimValues:
    """A level trim reduced to what the sweep tabulates.

    Attributes
    ----------
    alpha_rad : float
        Angle of attack [rad].
    elevator_rad : float
        Elevator deflection [rad] (positive trailing edge down).
    throttle : float
        Throttle [-] (1 = max_thrust_sl_N at V_ref, sea level).
    thrust_N : float
        Thrust [N].
    """

    alpha_rad: float
    elevator_rad: float
    throttle: float
    thrust_N: float

    @classmethod
    def from_trim(cls, trim) -> "TrimValues":
        """From a :class:`rq4verify.linear.model.TrimPoint` or :class:`rq4verify.nonlinear.trim.TrimResult`."""
        return cls(float(trim.alpha_rad), float(trim.elevator_rad), float(trim.throttle),
                   float(trim.thrust_N))

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha_rad)

    @property
    def elevator_deg(self) -> float:
        return math.degrees(self.elevator_rad)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict | None) -> "TrimValues | None":
        return None if d is None else cls(**d)


@dataclass(frozen=True)
class ModeValues:
    """The tabulated modal quantities of one model (None where a mode is absent).

    Attributes
    ----------
    short_period_wn_rad_s, phugoid_wn_rad_s, dutch_roll_wn_rad_s : float or None
        Natural frequencies [rad/s].
    short_period_zeta, phugoid_zeta, dutch_roll_zeta : float or None
        Damping ratios [-].
    roll_tau_s, spiral_tau_s : float or None
        Time constants [s] (negative: unstable).
    """

    short_period_wn_rad_s: float | None = None
    short_period_zeta: float | None = None
    phugoid_wn_rad_s: float | None = None
    phugoid_zeta: float | None = None
    dutch_roll_wn_rad_s: float | None = None
    dutch_roll_zeta: float | None = None
    roll_tau_s: float | None = None
    spiral_tau_s: float | None = None

    @classmethod
    def from_modes(cls, modes) -> "ModeValues":
        """From a :class:`rq4verify.linear.modes.Modes`."""
        values = {}
        for mode, quantity in MODE_QUANTITIES:
            m = getattr(modes, mode)
            values[f"{mode}_{quantity}"] = None if m is None else _finite(getattr(m, quantity))
        return cls(**values)

    def as_modes(self):
        """The quantities as a :class:`rq4verify.linear.modes.Modes`-like object (``.short_period.zeta``;
        None where a mode is absent), what :func:`rq4verify.compare.linearization.compare_modes` reads."""
        from types import SimpleNamespace
        out = {}
        for mode, quantity in MODE_QUANTITIES:
            out.setdefault(mode, {})[quantity] = getattr(self, f"{mode}_{quantity}")
        return SimpleNamespace(**{m: None if all(v is None for v in q.values()) else SimpleNamespace(**q)
                                  for m, q in out.items()})

    def eigenvalues(self) -> dict[str, list[complex]]:
        """Eigenvalues [1/s] rebuilt from the modal quantities (pairs as +/- imaginary)."""
        out = {}
        for mode in OSCILLATORY_MODES:
            wn, zeta = getattr(self, f"{mode}_wn_rad_s"), getattr(self, f"{mode}_zeta")
            if wn is not None and zeta is not None:
                im = wn * math.sqrt(max(0.0, 1.0 - zeta * zeta))
                out[mode] = [complex(-zeta * wn, im), complex(-zeta * wn, -im)]
        for mode in REAL_MODES:
            tau = getattr(self, f"{mode}_tau_s")
            if tau is not None and tau != 0.0:
                out[mode] = [complex(-1.0 / tau, 0.0)]
        return out

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict | None) -> "ModeValues | None":
        return None if d is None else cls(**d)


@dataclass(frozen=True)
class PointTask:
    """One grid point to compute (pickled to the worker)."""

    aircraft: AircraftData
    aircraft_sha256: str
    altitude_m: float
    speed_kt: float
    key: str
    version: str
    tolerances: Tolerances | None = None


@dataclass(frozen=True)
class PointResult:
    """The result at one grid point (what ``points/*.json`` holds).

    Attributes
    ----------
    key : str
        :func:`point_key` of the inputs.
    altitude_m : float
        Geometric altitude [m].
    speed_kt : float
        True airspeed [kt].
    status : str
        ``validated``, ``mismatch``, ``no_trim``, ``error``, ``not_judged`` (no check failed, one
        or more could not be judged) or ``outside_data_envelope`` (the point lies outside where
        the data's derivatives hold: computed and tabulated, never validated).
    reason : str
        Why a point is not ``validated`` ("" when it is): the TrimError text
        of each side that did not trim, the failed or not-judged checks, or the envelope's limit.
    analytic_trim, jsbsim_trim : TrimValues or None
    analytic_modes, jsbsim_modes : ModeValues or None
    compared_modes : ModeValues or None
        The analytic modes the mode checks compared with JSBSim's: the analytic model
        linearized at JSBSim's trimmed state and atmosphere
        (:func:`rq4verify.compare.linearization.compare_with_jsbsim`).
    analytic_fq, jsbsim_fq : FlyingQualityInputs or None
        The flying-qualities criterion inputs of the analytic model and of JSBSim's
        linearization (modes, n/alpha, |phi/beta|); the levels depend on the category
        and are evaluated when the table is made (:func:`rq4verify.compare.runs.sweep.sweep_table`).
    max_mode_discrepancy_pct : float or None
        Largest relative difference of a modal quantity [%].
    worst_check : str
        Name of the check closest to (or furthest beyond) its tolerance.
    n_checks, n_failed, n_not_judged : int
    wall_time_s : float
        Compute time of the point [s] (kept out of the CSV and of ``==``: it varies).
    aircraft_sha256, version, derivative_frame : str
        Inputs of the key, for the record.
    """

    key: str
    altitude_m: float
    speed_kt: float
    status: str
    reason: str = ""
    analytic_trim: TrimValues | None = None
    jsbsim_trim: TrimValues | None = None
    analytic_modes: ModeValues | None = None
    jsbsim_modes: ModeValues | None = None
    analytic_fq: FlyingQualityInputs | None = None
    jsbsim_fq: FlyingQualityInputs | None = None
    compared_modes: ModeValues | None = None
    max_mode_discrepancy_pct: float | None = None
    worst_check: str = ""
    n_checks: int = 0
    n_failed: int = 0
    n_not_judged: int = 0
    wall_time_s: float = field(default=0.0, compare=False)
    aircraft_sha256: str = ""
    version: str = ""
    derivative_frame: str = ""

    @property
    def passed(self) -> bool:
        return self.status == STATUS_VALIDATED

    @property
    def cacheable(self) -> bool:
        """Whether a re-run may reuse it (internal errors are recomputed)."""
        return not self.reason.startswith("internal error")

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        for name in ("analytic_trim", "jsbsim_trim", "analytic_modes", "jsbsim_modes", "analytic_fq",
                     "jsbsim_fq", "compared_modes"):
            d[name] = None if d[name] is None else d[name].to_dict()
        d["passed"] = self.passed
        d["schema"] = POINT_SCHEMA
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "PointResult":
        """From :meth:`to_dict`'s form; ValueError if a field is missing or of the wrong type.

        Point files are read back on resume: valid JSON of the wrong shape
        (``"reason": 5``, ``"altitude_m": "x"``) must count as corrupt, not
        reach the table.
        """
        if not isinstance(d, dict):
            raise ValueError(f"a point must be a JSON object, got {type(d).__name__}")
        kw = {}
        for f in dataclasses.fields(cls):
            if f.name not in d:
                if f.name in _REQUIRED:
                    raise ValueError(f"point field '{f.name}' is missing")
                continue
            kw[f.name] = _typed(f.name, d[f.name], _FIELD_TYPES.get(f.name))
        if kw["status"] not in STATUSES:
            raise ValueError(f"point status {kw['status']!r} is not one of {', '.join(STATUSES)}")
        for name in ("analytic_trim", "jsbsim_trim"):
            kw[name] = TrimValues.from_dict(_fields(kw.get(name), TrimValues, allow_none=False))
        for name in ("analytic_modes", "jsbsim_modes", "compared_modes"):
            kw[name] = ModeValues.from_dict(_fields(kw.get(name), ModeValues, allow_none=True))
        for name in ("analytic_fq", "jsbsim_fq"):
            kw[name] = FlyingQualityInputs.from_dict(kw.get(name))
        return cls(**kw)


#: Every status a point may have.
STATUSES = (STATUS_VALIDATED, STATUS_MISMATCH, STATUS_NO_TRIM, STATUS_ERROR, STATUS_NOT_JUDGED,
            STATUS_OUTSIDE_ENVELOPE)
#: Statuses that are neither validated nor failed: the sweep's verdict counts them as not judged.
UNJUDGED_STATUSES = (STATUS_NOT_JUDGED, STATUS_OUTSIDE_ENVELOPE)
_REQUIRED = ("key", "altitude_m", "speed_kt", "status")
_FIELD_TYPES = {"key": str, "altitude_m": "number", "speed_kt": "number", "status": str, "reason": str,
                "analytic_trim": dict, "jsbsim_trim": dict, "analytic_modes": dict, "jsbsim_modes": dict,
                "analytic_fq": dict, "jsbsim_fq": dict, "compared_modes": dict,
                "max_mode_discrepancy_pct": "number?", "worst_check": str, "n_checks": int, "n_failed": int,
                "n_not_judged": int,
                "wall_time_s": "number", "aircraft_sha256": str, "version": str}


def _typed(name: str, value, kind):
    """``value`` if it has the type ``kind`` (numbers as float, finite); ValueError otherwise."""
    if kind in ("number", "number?"):
        if value is None and kind == "number?":
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"point field '{name}' must be a finite number, got {value!r}")
        return float(value)
    if kind is dict:
        if value is not None and not isinstance(value, dict):
            raise ValueError(f"point field '{name}' must be an object or null")
        return value
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise ValueError(f"point field '{name}' must be an integer, got {value!r}")
    if kind is not None and not isinstance(value, kind):
        raise ValueError(f"point field '{name}' must be {kind.__name__}, got {value!r}")
    return value


def _fields(d: dict | None, cls, allow_none: bool) -> dict | None:
    """``d`` with exactly the fields of ``cls``, each a finite number (or None if allowed)."""
    if d is None:
        return None
    names = [f.name for f in dataclasses.fields(cls)]
    if sorted(d) != sorted(names):
        raise ValueError(f"{cls.__name__} fields {sorted(d)} are not {names}")
    return {n: _typed(n, d[n], "number?" if allow_none else "number") for n in names}


class PointStore:
    """The ``points/`` folder of a sweep: one atomically written JSON per point.

    Every path goes through the output-root guard (:func:`rq4verify._names.inside`): a
    ``points`` that is a symbolic link out of the sweep folder is refused (exit 2), not
    written through.
    """

    def __init__(self, out_dir: str | Path):
        self.out = Path(out_dir)
        self.dir = ensure_dir(inside(self.out, "points"))

    def _file(self, name: str) -> Path:
        return inside(self.out, f"points/{name}")

    def path(self, task: PointTask) -> Path:
        return self._file(point_filename(task.altitude_m, task.speed_kt, task.key))

    def load(self, task: PointTask) -> PointResult | None:
        """The saved result of ``task``, or None (absent, unreadable, edited -- its content
        digest does not match, :func:`rq4verify._cache.unseal` -- or for other inputs).

        The status and verdict it holds are not to be trusted: the sweep derives them
        again from the values (:func:`rq4verify.compare.runs.sweep.judge_point`).
        """
        p = self.path(task)
        try:
            d = unseal(json.loads(p.read_text(encoding="utf-8")))
            if d is None:
                return None
            res = PointResult.from_dict(d)
        except (OSError, ValueError, TypeError, KeyError, RecursionError):
            return None
        if (res.key != task.key or res.altitude_m != task.altitude_m or res.speed_kt != task.speed_kt
                or not res.cacheable):
            return None
        return res

    def save(self, res: PointResult) -> Path:
        p = self._file(point_filename(res.altitude_m, res.speed_kt, res.key))
        text = json_text(seal(to_jsonable(res.to_dict())), indent=1)
        return atomic_write_text(p, text)


# ---------------------------------------------------------------------------
# the sweep
