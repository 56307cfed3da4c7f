"""The fleet table: every model of a JSBSim root verified at its own airborne condition.

``rq4-verify fleet`` (:mod:`rq4verify.compare.commands.fleet`) runs one task per model of the
installed ``jsbsim`` package (or of a JSBSim root of one's own, ``--jsbsim-root DIR``) on the
executor every job shares (:func:`~rq4verify.compare.flying.executor.run_tasks`: one process,
``--jobs N`` local processes, or a Dask cluster), :func:`verify_fleet_model`:

1. **load** the model (sockets and output files disabled, :func:`~rq4verify.nonlinear.jsbsim_model.load_jsbsim_aircraft`).
   A model JSBSim does not load is ``not_loaded`` (JSBSim's reason in one line), one without an
   engine ``no_engine`` (FGTrim's throttle loop and FGLinearization need one).
2. **the condition**: the model's first airborne initialization file
   (:func:`~rq4verify.nonlinear.jsbsim_model.describe_initialization_files`), then level cruise at
   the lift coefficients of :data:`~rq4verify.nonlinear.jsbsim_model.CRUISE_LIFT_COEFFICIENTS`
   (0.4, 0.6, 0.8, 0.3: :func:`~rq4verify.nonlinear.jsbsim_model.cruise_condition`), each tried in
   that order until FGTrim's full trim converges. Every attempt is kept with FGTrim's reason. The
   same rule for every model: no model is named anywhere. A model no condition trims is
   ``no_trim`` (every attempt's reason: FGTrim's message, the residual accelerations, what is at
   its limit, an engine not running); one whose commands drive nothing is ``not_drivable`` (the
   property named: the check does not depend on the condition, so no other one is tried).
3. **the extraction against FGLinearization** at the trim
   (:func:`~rq4verify.compare.jsbsim_linearization.compare_jsbsim_linearization`): short period,
   phugoid, Dutch roll, roll and spiral within ``[jsbsim_linearization]`` of the tolerances
   (:func:`~rq4verify.compare.verdicts.modes.jsbsim_linearization_checks`), each difference with
   its measured cause. Derivatives the data-file schema cannot hold are ``not_extracted``.
4. **the flight verification** (:func:`~rq4verify.compare.runs.jsbsim_run.fly_jsbsim_model`, as
   ``rq4-verify run --aircraft jsbsim:NAME`` flies it): the designed step on each surface command,
   compared with the extracted bare airframe driven by the measured surfaces, each failed check with
   its measured causes, and the linearity envelope per surface. A flight that cannot be flown keeps
   its check, *not judged* (``flight.verification``) with the reason, so a model never passes by
   leaving it out. The frequency sweeps are not flown on a JSBSim model yet.

A model that trims ends ``passed``, ``failed`` or ``not_judged``, derived from its checks (never
stored); the others carry their status and reason. The fleet's verdict
(:attr:`FleetResult.verdict`) counts a model that passed as passed, one that failed (or an
internal error) as failed, and every other as not judged: a model the tool could not verify is
a verdict not given.

Resuming: each finished model is saved as ``<out>/models/<name>/model.json``, written beside and
swapped in whole (:func:`rq4verify._io.replace_folder`) and sealed (:func:`rq4verify._cache.seal`:
a record edited by hand is a miss), under a key (:func:`model_key`) that hashes the model's files
(its folder and the root's ``engine/`` and ``systems/``), the JSBSim and package versions, the
condition rule, the tolerances and the record schema. A re-run reuses every model whose key is
unchanged and derives its status again from the stored check values; a record that does not
parse, is not intact or whose fields have the wrong types is recomputed; ``--verify-reused N``
computes N reused models again and fails on any difference (README, "Reliability": the caches'
trust model). Internal errors are never reused.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from rq4verify._cache import recomputation_difference, sample, seal, unseal
from rq4verify._io import OutputSet, output_folder, replace_folder
from rq4verify._names import inside, name_problem
from rq4verify._text import json_text
from rq4verify.linear.errors import InputError, Rq4VerifyError, TrimError
from rq4verify.linear.flight_condition import FlightCondition

from ..flying.executor import ExecutorSpec, run_tasks
from ..jsbsim_linearization import ModeAgreement, compare_jsbsim_linearization
from ..verdicts.checks import Check, Verdict, check_margin, check_passes, not_judged_check
from ..verdicts.modes import jsbsim_linearization_checks
from ..verdicts.tolerances import Tolerances, default_tolerances
from .jsbsim_run import fly_jsbsim_model
from .points import package_version

__all__ = ["FLEET_STATUSES", "VERIFIED_STATUSES", "UNVERIFIED_STATUSES", "FLEET_COLUMNS", "FleetModel",
           "ConditionAttempt", "FleetModelResult", "FleetTask", "FleetResult", "ReasonCount", "fleet_models",
           "model_key", "verify_fleet_model", "FleetStore", "run_fleet", "fleet_table", "reason_histogram",
           "JsbsimSource"]

#: A model that trims: its status is derived from its checks.
VERIFIED_STATUSES = ("passed", "failed", "not_judged")
#: A model that does not get that far, with its reason (``error``: an internal error, never reused).
UNVERIFIED_STATUSES = ("no_trim", "not_drivable", "no_engine", "not_loaded", "not_extracted", "error")
FLEET_STATUSES = VERIFIED_STATUSES + UNVERIFIED_STATUSES
#: Version of the model-record layout (part of every key).
FLEET_SCHEMA = 2
#: The record of a finished model, written last into its folder (``models/<name>/model.json``).
MODEL_RECORD = "model.json"
#: The flight verification's check, not judged when its steps cannot be flown.
FLIGHT_CHECK = "flight.verification"
#: What the flight verification flies (part of every key: a record of another plan is recomputed).
FLIGHT_PLAN = ("the designed step on each surface command against the measured-surface model, each "
               "failed check with its measured causes, and the linearity envelope (compare/runs/jsbsim_run.py)")
#: The summary table's columns, in order (``fleet.csv``).
FLEET_COLUMNS = ("model", "title", "status", "cause", "reason", "engines", "condition", "condition_source",
                 "altitude_m", "speed_kt", "conditions_tried", "alpha_deg", "throttle", "fcs_class",
                 "worst_mode", "worst_mode_error", "worst_mode_tolerance", "worst_mode_unit",
                 "worst_mode_cause", "n_checks", "n_passed", "n_failed", "n_not_judged", "flight",
                 "envelope", "wall_time_s")


# ---------------------------------------------------------------------------------- the models

@dataclass(frozen=True)
class FleetModel:
    """One model of the fleet: which, and a digest of the files JSBSim reads for it.

    Attributes
    ----------
    name : str
        ``aircraft/NAME/NAME.xml`` of the root.
    root_dir : str
        The JSBSim root (absolute).
    installed : bool
        The root is the installed jsbsim package's.
    model_sha256 : str
        SHA-256 over the model's folder and the root's ``engine/`` and ``systems/`` folders
        (every file's relative path and bytes).
    """

    name: str
    root_dir: str
    installed: bool
    model_sha256: str

    @property
    def record_dir(self) -> str:
        """``models/<name>`` (a name that is not a safe file name: ``models/model-<digest>``)."""
        safe = self.name if name_problem(self.name) is None else f"model-{self.model_sha256[:16]}"
        return f"models/{safe}"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _tree_digest(h, root: Path, folder: Path) -> None:
    if not folder.is_dir():
        return
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            h.update(p.relative_to(root).as_posix().encode("utf-8", "surrogateescape") + b"\0")
            h.update(hashlib.sha256(p.read_bytes()).digest())


def _shared_digest(root: Path) -> bytes:
    h = hashlib.sha256()
    for sub in ("engine", "systems"):
        _tree_digest(h, root, root / sub)
    return h.digest()


def fleet_models(jsbsim_root: str | Path | None = None, names=None) -> tuple:
    """The models of the fleet table: every model of the root (the installed jsbsim package's by
    default), or the ``names`` among them, in the root's (sorted) order.

    Raises
    ------
    InputError
        The root is not a directory or holds no model; a name is not a model of it (the
        message gives the closest names, :func:`~rq4verify.nonlinear.jsbsim_model.resolve_model`).
    """
    # JSBSim side: the model names and the root come from rq4verify.nonlinear
    from rq4verify.nonlinear.jsbsim_model import installed_root, model_names, resolve_model
    installed = jsbsim_root is None
    root = installed_root() if installed else Path(jsbsim_root).expanduser()
    if not root.is_dir():
        raise InputError(f"--jsbsim-root '{root}' is not a directory; give a JSBSim root (the "
                         f"folder that holds aircraft/NAME/NAME.xml)")
    root = root.resolve()
    known = model_names(root)
    if names:
        # an unknown name: InputError with the closest names of the root
        wanted = {resolve_model(f"jsbsim:{n}", jsbsim_root).name for n in names}
        chosen = [n for n in known if n in wanted]
    else:
        if not known:
            raise InputError(f"the JSBSim root '{root}' holds no model (no aircraft/NAME/NAME.xml)")
        chosen = known
    shared = _shared_digest(root)
    out = []
    for n in chosen:
        h = hashlib.sha256(shared)
        _tree_digest(h, root, root / "aircraft" / n)
        out.append(FleetModel(name=n, root_dir=str(root), installed=installed, model_sha256=h.hexdigest()))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class JsbsimSource:
    """A JSBSim model for runs (a batch case's ``aircraft = "jsbsim:NAME"``): its spec and a digest of
    every file JSBSim reads for it.

    Parameters
    ----------
    spec : JsbsimModelSpec
        The model (:func:`rq4verify.nonlinear.jsbsim_model.resolve_model`).
    label : str
        ``jsbsim:NAME`` (and its root when it is not the installed package's).
    sha256 : str
        SHA-256 of the model's :attr:`FleetModel.model_sha256` (its folder, the root's ``engine/``
        and ``systems/``) and the JSBSim version: a case's key changes with any of them.
    """

    spec: object
    label: str
    sha256: str

    #: A JSBSim model has no data file: its derivatives are extracted at each case's trim.
    aircraft = None

    @classmethod
    def load(cls, text: str, jsbsim_root: str | Path | None = None) -> "JsbsimSource":
        """Resolve ``jsbsim:NAME`` (in ``jsbsim_root``, default the installed package's fleet).

        Raises
        ------
        InputError
            The model is not in the root (the message gives the closest names).
        """
        # JSBSim side: the model and its files are resolved by rq4verify.nonlinear
        from rq4verify.nonlinear.jsbsim_model import jsbsim_version, resolve_model
        spec = resolve_model(text, jsbsim_root)
        model = fleet_models(jsbsim_root, [spec.name])[0]
        digest = hashlib.sha256(f"{model.model_sha256}:{jsbsim_version()}".encode()).hexdigest()
        return cls(spec=spec, label=spec.label, sha256=digest)

    def to_dict(self) -> dict:
        """``name``, ``label`` and ``sha256``."""
        return {"name": self.spec.name, "label": self.label, "sha256": self.sha256}


def _condition_rule() -> dict:
    # JSBSim side: the rule's constants live with cruise_condition
    from rq4verify.nonlinear import jsbsim_model as jm
    return {"lift_coefficients": list(jm.CRUISE_LIFT_COEFFICIENTS), "altitude_m": jm.CRUISE_ALTITUDE_M,
            "max_mach": jm.CRUISE_MAX_MACH, "max_flying_cl": jm.MAX_FLYING_CL}


def model_key(model: FleetModel, tolerances: Tolerances, version: str | None = None) -> str:
    """SHA-256 of everything a model's record depends on: the model's files and root, the JSBSim and
    package versions, the condition rule, the tolerances (their digest) and the record schema."""
    from rq4verify.nonlinear.jsbsim_model import jsbsim_version   # JSBSim side
    doc = {"model": model.to_dict(), "jsbsim": jsbsim_version(), "version": version or package_version(),
           "rule": _condition_rule(), "tolerances": tolerances.sha256, "schema": FLEET_SCHEMA,
           "flight": FLIGHT_PLAN}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


# --------------------------------------------------------------------------------- the results

@dataclass(frozen=True)
class ConditionAttempt:
    """One condition tried for a model's trim.

    Attributes
    ----------
    source : str
        Where it came from: ``initialization file NAME`` or ``cruise C_L 0.4``.
    name : str
        The condition's name (the file's, ``cruise``, ``cruise_cl0.6``).
    altitude_m, speed_kt : float
        Geometric altitude [m], true airspeed [kt].
    trimmed : bool
    reason : str
        FGTrim's failure, as :func:`~rq4verify.nonlinear.jsbsim_model.trim_jsbsim` words it.
    cause : str
        That failure in a few words (:attr:`~rq4verify.nonlinear.jsbsim_model.JsbsimTrimError.cause`:
        ``engine not running``, ``udot doesn't appear to be trimmable``), for counting.
    """

    source: str
    name: str
    altitude_m: float
    speed_kt: float
    trimmed: bool
    reason: str = ""
    cause: str = ""

    @property
    def label(self) -> str:
        return f"{self.name} ({self.altitude_m:.0f} m, {self.speed_kt:.1f} kt TAS)"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ConditionAttempt":
        a = cls(**{f.name: d[f.name] for f in dataclasses.fields(cls)})
        if not (isinstance(a.source, str) and isinstance(a.name, str) and isinstance(a.reason, str)
                and isinstance(a.cause, str) and isinstance(a.trimmed, bool)):
            raise ValueError("a condition attempt needs strings source, name, reason, cause and a bool trimmed")
        return dataclasses.replace(a, altitude_m=_number(a.altitude_m), speed_kt=_number(a.speed_kt))


def _number(v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"expected a number, got {v!r}")
    return float(v)


def _optional_number(v) -> float | None:
    return None if v is None else _number(v)


def _check_record(c: Check) -> dict:
    return {"name": c.name, "stage": c.stage, "value": c.value, "tolerance": c.tolerance, "unit": c.unit,
            "reference": c.reference, "measured": c.measured, "note": c.note, "not_judged": c.not_judged}


def _check_from_record(d: dict) -> Check:
    """The check of stored values, its verdict derived again (never the stored one)."""
    if not all(isinstance(d.get(k), str) for k in ("name", "stage", "unit", "note", "not_judged")):
        raise ValueError("a check record needs the strings name, stage, unit, note and not_judged")
    value, tol = _optional_number(d["value"]), _optional_number(d["tolerance"])
    passed = not d["not_judged"] and check_passes(value, tol)
    return Check(d["name"], d["stage"], value, tol, d["unit"], passed, _optional_number(d["reference"]),
                 _optional_number(d["measured"]), note=d["note"], not_judged=d["not_judged"])


@dataclass(frozen=True)
class FleetModelResult:
    """One row of the fleet table (see the module docstring).

    Attributes
    ----------
    model : FleetModel
    status : str
        One of :data:`FLEET_STATUSES`; for a model that trims, derived from ``checks``.
    reason : str
        Why it is not ``passed``: the checks that did not pass, or why it stopped.
    cause : str
        Why it stopped, in a few words (``no engine``, ``engine not running``,
        ``'fcs/rudder-cmd-norm' drives no surface``) for a model that did not get to its checks;
        "" for one that did (:attr:`reason_class` names its checks instead).
    title : str
        The model's own name for itself (``<fdm_config name=...>``).
    engines : str
        ``"2 turbine"``, ``"1 piston (propeller)"``.
    attempts : tuple of ConditionAttempt
        The conditions tried, in order; the last is the trim when the model trimmed.
    initialization_files : tuple of str
        The model's initialization files and what each gives.
    alpha_deg, throttle : float or None
        At the trim [deg], [-].
    fcs_class : str
        ``"pure-gain FCS"`` or ``"FCS with state"``: which ``[jsbsim_linearization]`` tolerances
        judge the extraction.
    agreement : tuple of ModeAgreement
        The extraction's modes against FGLinearization, each difference with its measured cause.
    checks : tuple of Check
    flight : str
        ``"run"``, or why the flight verification did not run.
    envelope : str
        The linearity envelope per surface, or why there is none.
    stage_times_s : dict
        Wall time of each stage [s].
    wall_time_s : float
        Wall time of the model [s] (of the run that computed it, when reused).
    reused : bool
    """

    model: FleetModel
    status: str
    reason: str = ""
    cause: str = ""
    title: str = ""
    engines: str = ""
    attempts: tuple = ()
    initialization_files: tuple = ()
    alpha_deg: float | None = None
    throttle: float | None = None
    fcs_class: str = ""
    agreement: tuple = ()
    checks: tuple = ()
    flight: str = ""
    envelope: str = ""
    stage_times_s: dict = dataclasses.field(default_factory=dict, compare=False)
    wall_time_s: float = dataclasses.field(default=0.0, compare=False)
    reused: bool = dataclasses.field(default=False, compare=False)

    @classmethod
    def judged(cls, model: FleetModel, checks=(), status: str = "", reason: str = "", cause: str = "",
               **kw) -> "FleetModelResult":
        """The row with its status derived from ``checks``: ``failed`` if one fails, else
        ``not_judged`` if one was not judged, else ``passed``. Without checks ``status`` must be
        one of :data:`UNVERIFIED_STATUSES` (with its ``reason``); a model that trimmed and
        checked nothing is ``failed`` ("no check ran")."""
        checks = tuple(checks)
        if not checks:
            if status in UNVERIFIED_STATUSES:
                return cls(model=model, status=status, reason=reason, cause=cause, **kw)
            return cls(model=model, status="failed", reason="no check ran", **kw)
        v = Verdict.of(checks)
        status = "failed" if v.n_failed else "not_judged" if v.n_not_judged else "passed"
        reason = "; ".join(c.describe(note=False) for c in checks if c.status != "passed")
        return cls(model=model, status=status, reason=reason, checks=checks, **kw)

    @property
    def reason_class(self) -> str:
        """What the histogram counts (:func:`reason_histogram`): the :attr:`cause` of a model
        that stopped; for one that was checked, the checks that failed (``failed``) or were not
        judged (``not_judged``) by name, a flight's by its step (``time.elevator_step``: its
        channels are in the row), "every check passed" for one that passed."""
        if not self.verified:
            return self.cause or self.status
        if self.status == "passed":
            return "every check passed"
        want = "failed" if self.status == "failed" else "not_judged"
        names = sorted({(".".join(c.name.split(".")[:2]) if c.stage == "time_domain" else c.name)
                        + (" not run" if c.name == FLIGHT_CHECK else "")
                        for c in self.checks if c.status == want})
        return ", ".join(names)

    @property
    def verified(self) -> bool:
        """It trimmed and was checked (its status is a verdict)."""
        return self.status in VERIFIED_STATUSES

    @property
    def verdict(self) -> Verdict:
        return Verdict.of(self.checks)

    @property
    def condition(self) -> ConditionAttempt | None:
        """The condition it trimmed at (None if none did)."""
        return self.attempts[-1] if self.attempts and self.attempts[-1].trimmed else None

    @property
    def cacheable(self) -> bool:
        return self.status != "error"

    def worst_mode(self) -> tuple[Check | None, str]:
        """The extraction-vs-FGLinearization check nearest its tolerance (or beyond it) and the
        measured cause of that difference ("" if none was needed)."""
        modal = [c for c in self.checks if c.stage == "jsbsim_linearization" and c.value is not None]
        if not modal:
            return None, ""
        worst = max(modal, key=check_margin)
        _, mode, quantity = worst.name.split(".", 2)
        cause = next((a.cause for a in self.agreement if a.mode == mode and a.quantity == quantity), "")
        return worst, cause

    def to_dict(self) -> dict:
        v = self.verdict
        worst, cause = self.worst_mode()
        c = self.condition
        return {"model": self.model.to_dict(), "status": self.status, "reason": self.reason,
                "cause": self.cause, "reason_class": self.reason_class, "title": self.title, "engines": self.engines,
                "condition": None if c is None else c.to_dict(),
                "attempts": [a.to_dict() for a in self.attempts],
                "initialization_files": list(self.initialization_files),
                "alpha_deg": self.alpha_deg, "throttle": self.throttle, "fcs_class": self.fcs_class,
                "worst_mode": None if worst is None else worst.to_dict(), "worst_mode_cause": cause,
                "agreement": [a.to_dict() for a in self.agreement],
                "checks": [k.to_dict() for k in self.checks], "verdict": v.to_dict(),
                "flight": self.flight, "envelope": self.envelope,
                "stage_times_s": dict(self.stage_times_s), "wall_time_s": self.wall_time_s,
                "reused": self.reused}

    def to_record(self) -> dict:
        """What the model's record stores: the values, never a derived verdict (but the status and
        reason of a model without checks, which are what it has)."""
        return {"status": "" if self.checks else self.status, "reason": "" if self.checks else self.reason,
                "cause": "" if self.checks else self.cause, "title": self.title, "engines": self.engines,
                "attempts": [a.to_dict() for a in self.attempts],
                "initialization_files": list(self.initialization_files),
                "alpha_deg": self.alpha_deg, "throttle": self.throttle, "fcs_class": self.fcs_class,
                "agreement": [a.to_dict() for a in self.agreement],
                "checks": [_check_record(k) for k in self.checks], "flight": self.flight,
                "envelope": self.envelope, "stage_times_s": dict(self.stage_times_s),
                "wall_time_s": self.wall_time_s}

    @classmethod
    def from_record(cls, model: FleetModel, rec: dict) -> "FleetModelResult":
        """The row of a stored record, its status derived again (ValueError, KeyError, TypeError
        when a field is missing or of the wrong type)."""
        for k in ("status", "reason", "cause", "title", "engines", "fcs_class", "flight", "envelope"):
            if not isinstance(rec[k], str):
                raise ValueError(f"record field '{k}' must be a string")
        files = rec["initialization_files"]
        times = rec["stage_times_s"]
        if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
            raise ValueError("record field 'initialization_files' must be a list of strings")
        if not isinstance(times, dict) or not all(isinstance(k, str) for k in times):
            raise ValueError("record field 'stage_times_s' must be a table")
        agreement = []
        for a in rec["agreement"]:
            m = ModeAgreement(**{f.name: a[f.name] for f in dataclasses.fields(ModeAgreement)})
            if not (isinstance(m.mode, str) and isinstance(m.quantity, str) and isinstance(m.cause, str)):
                raise ValueError("a mode agreement needs the strings mode, quantity and cause")
            agreement.append(dataclasses.replace(
                m, extraction=_optional_number(m.extraction), fglinearization=_optional_number(m.fglinearization),
                error=_optional_number(m.error), unexplained=_optional_number(m.unexplained)))
        checks = [_check_from_record(c) for c in rec["checks"]]
        if not checks and rec["status"] not in UNVERIFIED_STATUSES:
            raise ValueError("a record without checks needs an unverified status")
        return cls.judged(model, checks, status=rec["status"], reason=rec["reason"], cause=rec["cause"],
                          title=rec["title"],
                          engines=rec["engines"],
                          attempts=tuple(ConditionAttempt.from_dict(a) for a in rec["attempts"]),
                          initialization_files=tuple(files),
                          alpha_deg=_optional_number(rec["alpha_deg"]),
                          throttle=_optional_number(rec["throttle"]), fcs_class=rec["fcs_class"],
                          agreement=tuple(agreement), flight=rec["flight"], envelope=rec["envelope"],
                          stage_times_s={k: _number(v) for k, v in times.items()},
                          wall_time_s=_number(rec["wall_time_s"]), reused=True)


# ------------------------------------------------------------------------------- one model

@dataclass(frozen=True)
class FleetTask:
    """What a worker needs to verify one model (picklable)."""

    model: FleetModel
    tolerances: Tolerances


def _engines_text(engines) -> str:
    kinds: dict[str, int] = {}
    for e in engines:
        k = e.kind + (f" ({e.thruster})" if e.thruster != "no rotor" else "")
        kinds[k] = kinds.get(k, 0) + 1
    return ", ".join(f"{n} {k}" for k, n in kinds.items())


def _candidates(spec, probe, init_files) -> list:
    """The conditions tried, in order: the first airborne initialization file, then cruise at each
    lift coefficient of the rule (module docstring)."""
    from rq4verify.nonlinear.jsbsim_model import CRUISE_LIFT_COEFFICIENTS, cruise_condition   # JSBSim side
    out = []
    airborne = [f for f in init_files if f.airborne]
    if airborne:
        f = airborne[0]
        out.append((f"initialization file {f.name}",
                    FlightCondition.from_isa(f.altitude_m, f.speed_kt, name=f.name)))
    for cl in CRUISE_LIFT_COEFFICIENTS:
        out.append((f"cruise C_L {cl:g}", cruise_condition(probe, cl)))
    return out


def _commonest_cause(attempts) -> str:
    """The cause most of the failed attempts share (the first tried among equals): what the
    histogram counts for a model no condition trims; each attempt's reason stays in the row."""
    causes = [a.cause for a in attempts if not a.trimmed]
    return max(dict.fromkeys(causes), key=causes.count) if causes else ""


def _verify_at_trim(spec, cond, model, trim, tol: Tolerances, times: dict) -> dict:
    """The checks of a trimmed model: the extraction against FGLinearization, then the flight
    verification (:func:`~rq4verify.compare.runs.jsbsim_run.fly_jsbsim_model`: the designed steps,
    each failed check with its measured cause, and the linearity envelope). A flight that cannot be
    flown keeps its check, not judged, with the reason."""
    # JSBSim side: extraction and FGLinearization talk to JSBSim
    from rq4verify.nonlinear.extract import extract_derivatives
    from rq4verify.nonlinear.jsbsim_linearization import fglinearization

    t = time.perf_counter()
    ext = extract_derivatives(model, trim)
    times["extract"] = time.perf_counter() - t
    t = time.perf_counter()
    lin = fglinearization(model)
    times["fglinearization"] = time.perf_counter() - t
    t = time.perf_counter()
    cmp = compare_jsbsim_linearization(model, trim, ext, lin,
                                       mode_tolerances=tol.jsbsim_linearization.mode_tolerances(False))
    times["compare"] = time.perf_counter() - t
    found = {"agreement": tuple(cmp.agreement), "fcs_class": cmp.tolerance_class}
    t = time.perf_counter()
    try:
        flown = fly_jsbsim_model(spec, cond, model, trim, ext, cmp, tolerances=tol)
    except Rq4VerifyError as exc:
        reason = f"not run: {exc}"
        checks = jsbsim_linearization_checks(cmp, tol) + [not_judged_check(FLIGHT_CHECK, "flight", "", reason)]
        return {"checks": checks, **found, "flight": reason, "envelope": reason}
    finally:
        times["flight"] = time.perf_counter() - t
    # its checks: the extraction against FGLinearization (jsbsim_linearization_checks), then the steps'
    time_checks = [c for c in flown.checks if c.stage == "time_domain"]
    return {"checks": list(flown.checks), **found, "flight": _flight_text(time_checks, flown.causes),
            "envelope": _envelope_text(flown.envelope)}


def _flight_text(checks, causes: dict) -> str:
    """The flight verification in a few words: the steps' checks counted, how many failed ones
    carry a measured cause (``causes``: check name -> its named causes), the worst named."""
    v = Verdict.of(checks)
    failed = [c for c in checks if c.status == "failed"]
    text = f"run: {v.n_passed} passed, {v.n_failed} failed, {v.n_not_judged} not judged of {len(checks)}"
    if not failed:
        return text
    n_caused = sum(1 for c in failed if causes.get(c.name))
    worst = max(failed, key=lambda c: abs(c.value or 0.0) / (c.tolerance or 1.0))
    kinds = ", ".join(dict.fromkeys(x.kind for x in causes.get(worst.name, ()))) or "no measured cause"
    return (f"{text}; {n_caused} of {len(failed)} failed with a measured cause; worst "
            f"{worst.describe(note=False)} ({kinds})")


def _envelope_text(entries) -> str:
    """Per surface the largest flown step at which every channel holds the 1 % and the 3 % class
    (``-``: not even the smallest)."""
    by_surface: dict = {}
    for e in entries:
        by_surface.setdefault(e.surface, []).append(e)
    if not by_surface:
        return "not flown: no surface's steps were compared"
    parts = []
    for surface, es in by_surface.items():
        lim = []
        for cls in ("1%", "3%"):
            vals = [e.limits_deg[cls] for e in es]
            lim.append("-" if any(v is None for v in vals) else f"{min(vals):g} deg")
        parts.append(f"{surface} 1 % to {lim[0]}, 3 % to {lim[1]}")
    return "; ".join(parts)


def verify_fleet_model(task: FleetTask) -> FleetModelResult:
    """Verify one model (module level: it runs in worker processes); never raises."""
    # JSBSim side: loading, trimming, extracting
    from rq4verify.nonlinear.extract import OutsideSchemaError
    from rq4verify.nonlinear.jsbsim_model import (JsbsimModelSpec, ModelLoadError, NoEngineError,
                                                  UndrivableModelError, describe_initialization_files,
                                                  load_jsbsim_aircraft, trim_jsbsim)
    m = task.model
    t0 = time.perf_counter()
    times: dict = {}
    info: dict = {}
    spec = JsbsimModelSpec(name=m.name, root_dir=m.root_dir, installed=m.installed)

    def row(status, reason="", cause="", **kw):
        return FleetModelResult.judged(m, status=status, reason=reason, cause=cause, stage_times_s=times,
                                       wall_time_s=time.perf_counter() - t0, **info, **kw)
    try:
        t = time.perf_counter()
        with load_jsbsim_aircraft(spec) as probe:
            info["title"] = probe.title
            info["engines"] = _engines_text(probe.engines)
            init_files = describe_initialization_files(spec)
            info["initialization_files"] = tuple(f.describe() for f in init_files)
            candidates = _candidates(spec, probe, init_files)
        times["load"] = time.perf_counter() - t
        attempts = []
        times["trim"] = 0.0
        for source, cond in candidates:
            with load_jsbsim_aircraft(spec) as model:
                t = time.perf_counter()
                try:
                    trim = trim_jsbsim(model, cond)
                except TrimError as exc:
                    times["trim"] += time.perf_counter() - t
                    attempts.append(ConditionAttempt(source, cond.name, cond.altitude_m, cond.speed_kt,
                                                     False, str(exc), getattr(exc, "cause", "no trim")))
                    continue
                times["trim"] += time.perf_counter() - t
                attempts.append(ConditionAttempt(source, cond.name, cond.altitude_m, cond.speed_kt, True))
                info["attempts"] = tuple(attempts)
                try:
                    found = _verify_at_trim(spec, cond, model, trim, task.tolerances, times)
                except OutsideSchemaError as exc:   # the extraction does not fit the data-file schema
                    return row("not_extracted", str(exc), f"{exc.field_name or 'a field'} outside the "
                               f"data-file schema", alpha_deg=trim.alpha_deg, throttle=trim.throttle)
                checks = found.pop("checks")
                return row("", alpha_deg=trim.alpha_deg, throttle=trim.throttle, checks=checks, **found)
        info["attempts"] = tuple(attempts)
        return row("no_trim", "no condition trims: " + " | ".join(f"{a.source}: {a.reason}" for a in attempts),
                   _commonest_cause(attempts))
    except UndrivableModelError as exc:
        info.setdefault("attempts", ())
        return row("not_drivable", str(exc), f"'{exc.prop}' drives no surface" if exc.prop else "cannot be driven")
    except NoEngineError as exc:
        return row("no_engine", str(exc), "no engine")
    except ModelLoadError as exc:
        return row("not_loaded", str(exc), "JSBSim does not load it")
    except Rq4VerifyError as exc:
        return row("error", f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 - one model must not stop the fleet
        return row("error", f"internal error: {type(exc).__name__}: {exc}")


# ---------------------------------------------------------------------------------- the store

class FleetStore:
    """``<out>/models/``: one folder per finished model, its record sealed
    (:func:`rq4verify._cache.seal`: a record edited by hand is a miss)."""

    def __init__(self, out_dir: str | Path, tolerances: Tolerances):
        self.out = Path(out_dir)
        self.tolerances = tolerances

    def folder(self, model: FleetModel) -> Path:
        return inside(self.out, model.record_dir)

    def load(self, model: FleetModel) -> FleetModelResult | None:
        """The saved row of ``model`` if its key matches and its record parses and is intact, else
        None; its status derived again from the stored check values against the current tolerances."""
        try:
            rec = unseal(json.loads((self.folder(model) / MODEL_RECORD).read_text(encoding="utf-8")))
            if rec is None or rec.get("key") != model_key(model, self.tolerances):
                return None
            res = FleetModelResult.from_record(model, rec)
        except (OSError, ValueError, KeyError, TypeError, InputError, RecursionError):
            return None
        return res if res.cacheable else None

    def save(self, res: FleetModelResult) -> Path:
        """Write the model's folder beside its place and swap it in whole
        (:func:`rq4verify._io.replace_folder`)."""
        record = seal(json.loads(json_text({**res.to_record(), "model": res.model.to_dict(),
                                            "key": model_key(res.model, self.tolerances),
                                            "schema": FLEET_SCHEMA})))

        def fill(staging: Path) -> None:
            with OutputSet(staging, manifest=False) as files:
                files.write_text(MODEL_RECORD, json_text(record, indent=1))
        return replace_folder(self.out, res.model.record_dir, fill)


# ---------------------------------------------------------------------------------- the fleet

@dataclass(frozen=True)
class ReasonCount:
    """One row of :func:`reason_histogram`: a status, its reason in a few words, the models."""

    status: str
    reason: str
    models: tuple

    def to_dict(self) -> dict:
        return {"status": self.status, "reason": self.reason, "n_models": len(self.models),
                "models": list(self.models)}


def reason_histogram(results) -> tuple:
    """The models counted by status and :attr:`FleetModelResult.reason_class`, statuses in the
    order of :data:`FLEET_STATUSES`, the commonest reason first within each."""
    groups: dict = {}
    for r in results:
        groups.setdefault((r.status, r.reason_class), []).append(r.model.name)
    order = {s: i for i, s in enumerate(FLEET_STATUSES)}
    keys = sorted(groups, key=lambda k: (order[k[0]], -len(groups[k]), k[1]))
    return tuple(ReasonCount(st, why, tuple(groups[(st, why)])) for st, why in keys)


@dataclass(frozen=True, eq=False)
class FleetResult:
    """A finished fleet table: one row per model, in the root's order.

    ``jsbsim_version`` and ``date`` (UTC, ISO 8601 day) say which JSBSim and when the table was
    made (the README's table quotes both)."""

    results: tuple
    executor: ExecutorSpec
    wall_time_s: float
    root_dir: str
    n_reused: int = 0
    tolerances: Tolerances | None = None
    jsbsim_version: str = ""
    date: str = ""
    n_verified: int = 0
    verification_failures: tuple = ()

    def counts(self) -> dict:
        out = {s: 0 for s in FLEET_STATUSES}
        for r in self.results:
            out[r.status] += 1
        return out

    @property
    def verdict(self) -> Verdict:
        """Models as a verdict: passed; failed and internal errors failed; the rest not judged (a
        model not verified is a verdict not given); a reused model whose recomputation differed
        (``--verify-reused``) counts as one more failure."""
        c = self.counts()
        failed = c["failed"] + c["error"] + len(self.verification_failures)
        passed = c["passed"]
        return Verdict(passed, failed, len(self.results) - passed - failed)

    @property
    def passed(self) -> bool:
        return self.verdict.passed

    def to_pandas(self, timing: bool = True) -> pd.DataFrame:
        """The summary table (:func:`fleet_table`)."""
        return fleet_table(self.results, timing=timing)

    def to_dict(self) -> dict:
        return {"root_dir": self.root_dir, "jsbsim_version": self.jsbsim_version, "date": self.date,
                "counts": self.counts(), "verdict": self.verdict.to_dict(),
                "reasons": [h.to_dict() for h in reason_histogram(self.results)],
                "executor": self.executor.to_dict(), "wall_time_s": self.wall_time_s,
                "n_reused": self.n_reused, "n_verified": self.n_verified,
                "verification_failures": list(self.verification_failures), "version": package_version(),
                "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
                "condition_rule": _condition_rule(), "models": [r.to_dict() for r in self.results]}


def fleet_table(results, timing: bool = True) -> pd.DataFrame:
    """One row per model, the columns of :data:`FLEET_COLUMNS` (``timing=False`` drops
    ``wall_time_s``: the rest does not depend on the executor)."""
    rows = []
    for r in results:
        c = r.condition
        worst, cause = r.worst_mode()
        v = r.verdict
        row = {"model": r.model.name, "title": r.title, "status": r.status, "cause": r.reason_class,
               "reason": r.reason,
               "engines": r.engines, "condition": "" if c is None else c.label,
               "condition_source": "" if c is None else c.source,
               "altitude_m": None if c is None else c.altitude_m,
               "speed_kt": None if c is None else c.speed_kt, "conditions_tried": len(r.attempts),
               "alpha_deg": r.alpha_deg, "throttle": r.throttle, "fcs_class": r.fcs_class,
               "worst_mode": "" if worst is None else worst.name.split(".", 1)[1],
               "worst_mode_error": None if worst is None else worst.value,
               "worst_mode_tolerance": None if worst is None else worst.tolerance,
               "worst_mode_unit": "" if worst is None else worst.unit, "worst_mode_cause": cause,
               "n_checks": v.n_checks, "n_passed": v.n_passed, "n_failed": v.n_failed,
               "n_not_judged": v.n_not_judged, "flight": r.flight, "envelope": r.envelope,
               "wall_time_s": r.wall_time_s}
        rows.append(row)
    df = pd.DataFrame(rows, columns=list(FLEET_COLUMNS))
    for col in ("altitude_m", "speed_kt", "alpha_deg", "throttle", "worst_mode_error", "worst_mode_tolerance",
                "wall_time_s"):
        df[col] = df[col].astype(float)
    return df if timing else df.drop(columns=["wall_time_s"])


#: Modules a model's task imports (lazily, inside it): imported before local workers fork.
PRELOAD = ("rq4verify.nonlinear.jsbsim_model", "rq4verify.nonlinear.extract",
           "rq4verify.nonlinear.jsbsim_linearization")


def run_fleet(models, out_dir: str | Path, *, tolerances: Tolerances | None = None,
              executor: ExecutorSpec | None = None, quiet: bool = True, verify_reused: int = 0) -> FleetResult:
    """Verify every model not already done; save each as it completes.

    Parameters
    ----------
    models : sequence of FleetModel
        :func:`fleet_models`.
    out_dir : path
        The fleet folder: ``models/<name>/model.json`` per model
        (:func:`rq4verify.compare.report.fleet_report.write_fleet` writes the table). Locked while
        the fleet runs and claimed for ``fleet`` (:func:`rq4verify._io.output_folder`: a folder
        holding another command's results is refused). Models whose record matches are reused.
        ``models/`` is the resume cache, like a sweep's ``points/``: the records of models this
        run does not list (a ``--models`` subset) stay for the next run that does.
    tolerances : Tolerances, optional
        Default: the packaged ones; part of every model's key.
    executor : ExecutorSpec, optional
        One process, local processes or a Dask cluster (:func:`rq4verify.compare.flying.executor.run_tasks`).
    quiet : bool
        No progress bar.
    verify_reused : int
        Compute this many reused models, drawn at random (:func:`rq4verify._cache.sample`), again
        and fail the fleet if one differs from its record (the recomputed model is kept).
    """
    tol = tolerances or default_tolerances()
    executor = executor or ExecutorSpec()
    models = tuple(models)
    with output_folder(out_dir, command="fleet") as out:
        store = FleetStore(out, tol)
        t0 = time.perf_counter()
        results: list = [store.load(m) for m in models]
        reused = [i for i, r in enumerate(results) if r is not None]
        checked = sample(reused, verify_reused)
        stored = {i: results[i] for i in checked}
        todo = [i for i, r in enumerate(results) if r is None]
        work = todo + checked
        tasks = [FleetTask(model=models[i], tolerances=tol) for i in work]
        failures = []

        def save(j, res: FleetModelResult) -> None:
            before = stored.pop(work[j], None)
            # a reused model computed again: the same?
            if before is not None and (note := recomputation_difference(res.model.name, "model", before, res)):
                failures.append(note)
            store.save(res)

        computed = run_tasks(verify_fleet_model, tasks, executor, on_result=save,
                             desc="rq4-verify fleet", quiet=quiet, unit="model", preload=PRELOAD)
        for i, res in zip(work, computed):
            results[i] = res
        root = models[0].root_dir if models else ""
        from rq4verify.nonlinear.jsbsim_model import jsbsim_version   # JSBSim side
        return FleetResult(results=tuple(results), executor=executor, wall_time_s=time.perf_counter() - t0,
                           root_dir=root, n_reused=len(reused), tolerances=tol,
                           jsbsim_version=jsbsim_version(),
                           date=datetime.datetime.now(datetime.timezone.utc).date().isoformat(),
                           n_verified=len(checked), verification_failures=tuple(failures))
