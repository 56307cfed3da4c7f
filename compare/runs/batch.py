"""Batch runs: a list of validation cases from a TOML file, one summary table.

Every case is one :func:`rq4verify.compare.runs.pipeline.run_validation` (aircraft data file
x flight condition x input set x amplitude) with its own report folder
``<out>/cases/<case id>/`` (the files of ``rq4-verify run``), and one row of
the summary ``batch.csv`` / ``batch.html`` / ``batch.json``.

Configuration (TOML)
--------------------
::

    [defaults]                      # optional; any case key, applied to every case
    aircraft = "rq4a"               # "rq4a" = the embedded RQ-4A, a packaged name, else a data file
                                    # path (relative to this file)
    input_set = "all"               # see INPUT_SETS ("sas": the stability-augmentation job)
    amplitude_deg = 0.1             # surface step/ramp amplitude [deg], 0.001 <= |a| <= 10
                                    # (default: that of rq4-verify run)
    derivative_frame = "stability"  # "stability" | "body_fixed" (default: the data
                                    # file's [derivatives] frame); a list runs both

    [[case]]
    id = "mission"                  # required: a safe name (the folder name), see below
    condition = "mission"           # a named condition of the data file ...

    [[case]]
    id = "high-fast"
    altitude_m = 15000              # ... or a geometric altitude [m] and
    speed_kt = 380                  #     a true airspeed [kt]
    input_set = "modes"

    [[case]]
    id = "amplitudes"
    condition = "seed"
    amplitude_deg = [0.5, 1.0, 2.0] # a list expands the case: one case per value

A list for ``aircraft``, ``condition``, ``altitude_m``, ``speed_kt``,
``input_set``, ``amplitude_deg`` or ``derivative_frame`` expands the case into the Cartesian
product of its lists (in that key order); the expanded ids are
``<id>-<key>=<value>-...``. ``stages = [...]`` (the pipeline stage names)
may replace ``input_set`` for full control (it must include a stage that
checks something: trim, linearization, time_domain or frequency). Ids, before
and after expansion, are safe names (:mod:`rq4verify._names`: 1 to 120 ASCII
letters, digits, ``.``, ``_``, ``-``, ``=``, starting with a letter or digit).
Every error names the field (``case[2].speed_kt``) and the file, and is found
before anything runs; the number of cases is counted before the lists are
expanded.

Resuming: each finished case is saved as its folder ``cases/<id>/`` (written
beside, then swapped in, so the folder holds the files of one run only) with
a record ``case.json`` under a key that hashes the case (data file bytes,
condition, stages, amplitude), the tolerances in force and the package version. A re-run reuses every
case whose key is unchanged, so a killed batch finishes by running it again;
case folders the configuration no longer lists are removed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import shutil
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pandas as pd

from rq4verify._io import OutputSet, output_folder, write_error
from rq4verify._names import SAFE_NAME_RULE, inside, name_problem
from rq4verify._tempdirs import TempDir
from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT, AircraftData, check_regular_file
from rq4verify.linear.conventions import DERIVATIVE_FRAMES
from rq4verify.linear.errors import ConfigFileError, InputError, Rq4VerifyError, TrimError
from rq4verify.linear.envelope import condition_violations
from rq4verify.linear.flight_condition import FlightCondition

from ..verdicts.checks import Verdict, check_margin
from ..constants import ALL_STAGES, KNOWN_STAGES
from ..experiments.amplitudes import amplitude_ok, amplitude_rule
from ..verdicts.tolerances import Tolerances, default_tolerances
from .pipeline import run_validation
from ..io import to_jsonable
from ..flying.executor import ExecutorSpec, run_tasks
from .points import package_version
from .source import AircraftSource

_BASE = ("audit", "linear", "xml", "trim", "linearization")
#: Named input sets: which inputs are flown (and so which stages run).
INPUT_SETS = {
    "modes": _BASE,                              # no input flown: trim + linearization checks
    "steps": _BASE + ("time_domain",),           # surface steps, ramps and doublets
    "sweeps": _BASE + ("frequency",),            # frequency sweeps (Bode fits)
    "all": ALL_STAGES,
    "sas": _BASE + ("sas",),                     # a SAS designed, written and verified (rq4-verify sas)
}
EMBEDDED_AIRCRAFT = "rq4a"
_CASE_KEYS = ("id", "aircraft", "condition", "altitude_m", "speed_kt", "input_set", "stages",
              "amplitude_deg", "derivative_frame")
_EXPANDABLE = ("aircraft", "condition", "altitude_m", "speed_kt", "input_set", "amplitude_deg",
               "derivative_frame")
#: Most cases one batch accepts after expansion (counted before anything is expanded).
MAX_CASES = 10000
#: The stages that make checks: a case must run at least one of them.
CHECKING_STAGES = ("trim", "linearization", "time_domain", "frequency", "sas")
#: Version of the case-record layout (part of every case key). 2: case reports hold SVG figures and
#: the frequency records fly per-record steps (a case cached by 1 would mix PNG reports and the
#: former check values into a new batch under the same package version).
CASE_SCHEMA = 3   # 3: not-judged checks counted, cases outside the data's envelope
#: The record of a finished case, written last into its folder (``cases/<id>/case.json``).
CASE_RECORD = "case.json"


class BatchConfigError(ConfigFileError):
    """A batch configuration file is missing, malformed or names impossible cases."""


@dataclass(frozen=True)
class BatchCase:
    """One validation case.

    Attributes
    ----------
    case_id : str
        Unique id (also the report folder name).
    aircraft_label : str
        ``"rq4a (embedded)"`` or the data file path.
    aircraft_sha256 : str
        Hash of the data file's bytes.
    condition_name : str
        Named condition, or ``"custom"``.
    altitude_m : float
        Geometric altitude [m].
    speed_kt : float
        True airspeed [kt].
    input_set : str
        A key of :data:`INPUT_SETS`, or ``"custom"`` when ``stages`` was given.
    stages : tuple of str
        Pipeline stages run.
    amplitude_deg : float or None
        Surface step/ramp amplitude [deg] (None: per surface from the linear model,
        :func:`rq4verify.compare.experiments.design.input_amplitudes`).
    derivative_frame : str
        The derivative frame the case runs in (``"stability"`` or
        ``"body_fixed"``; the data file's unless the case sets it).
    """

    case_id: str
    aircraft_label: str
    aircraft_sha256: str
    condition_name: str
    altitude_m: float
    speed_kt: float
    input_set: str
    stages: tuple
    amplitude_deg: float | None
    derivative_frame: str = "stability"

    def condition(self) -> FlightCondition:
        return FlightCondition.from_isa(self.altitude_m, self.speed_kt, name=self.condition_name)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["stages"] = list(self.stages)
        return d


@dataclass(frozen=True, eq=False)
class BatchConfig:
    """A validated batch configuration: the expanded cases and their aircraft."""

    path: str
    cases: tuple
    aircraft: dict   # label -> AircraftSource

    def to_dict(self) -> dict:
        return {"path": self.path, "cases": [c.to_dict() for c in self.cases],
                "aircraft": {k: v.to_dict() for k, v in self.aircraft.items()}}


def _fmt_value(v) -> str:
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    return str(v).replace("/", "_").replace(" ", "_")


def load_batch_config(path: str | Path, tolerances: Tolerances | None = None) -> BatchConfig:
    """Read, validate and expand a batch configuration file (the amplitudes against the range of
    ``tolerances``, default the packaged ones: :func:`rq4verify.compare.experiments.amplitudes.amplitude_ok`).

    Raises
    ------
    BatchConfigError
        Naming the file and the field (``case[2].speed_kt``) and what is expected.
    DataFileError
        A case's aircraft data file is bad (the message names the data file).
    """
    p = Path(path)
    shown = str(p)
    tol = tolerances or default_tolerances()

    def fail(msg, fld=None):
        raise BatchConfigError(msg, field_name=fld, path=shown)

    check_regular_file(p, shown, "a batch configuration (TOML), e.g. examples/batch.toml",
                       lambda msg, path: BatchConfigError(msg, path=path))
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8-sig"))   # a UTF-8 byte-order mark is allowed
    except (OSError, UnicodeDecodeError) as exc:
        fail(f"cannot read file ({exc})")
    except tomllib.TOMLDecodeError as exc:
        fail(f"not valid TOML: {exc}")
    except RecursionError:
        fail("not valid TOML for a batch file: nested too deeply")
    for key in doc:
        if key not in ("defaults", "case"):
            fail("unknown top-level field; expected [defaults] and [[case]] tables", key)
    defaults = doc.get("defaults", {})
    if not isinstance(defaults, dict):
        fail("must be a table ([defaults])", "defaults")
    for key in defaults:
        if key not in _CASE_KEYS or key == "id":
            fail(f"unknown field; expected one of {', '.join(k for k in _CASE_KEYS if k != 'id')}",
                 f"defaults.{key}")
    raw_cases = doc.get("case")
    if raw_cases is None:
        fail("no cases; add at least one [[case]] table with an id and a condition", "case")
    if not isinstance(raw_cases, list) or not all(isinstance(c, dict) for c in raw_cases):
        fail("must be an array of tables ([[case]])", "case")
    if not raw_cases:
        fail("no cases; add at least one [[case]] table", "case")

    sources: dict[str, AircraftSource] = {}
    cases: list[BatchCase] = []
    for n, raw in enumerate(raw_cases, start=1):
        where = f"case[{n}]"
        for key in raw:
            if key not in _CASE_KEYS:
                fail(f"unknown field; expected one of {', '.join(_CASE_KEYS)}", f"{where}.{key}")
        if "id" not in raw:
            fail(f"missing; every case needs an id ({SAFE_NAME_RULE})", f"{where}.id")
        base_id = raw["id"]
        problem = name_problem(base_id)
        if problem:
            fail(f"{problem}: the id names the case folder, so it must be {SAFE_NAME_RULE}",
                 f"{where}.id")
        merged = {**defaults, **raw}
        if "stages" in merged and "input_set" in raw and "stages" not in raw:
            merged.pop("stages")
        if "input_set" in merged and "stages" in raw and "input_set" not in raw:
            merged.pop("input_set")
        if "stages" in merged and "input_set" in merged:
            fail("give either input_set or stages, not both", f"{where}.stages")
        has_named = "condition" in merged
        has_explicit = "altitude_m" in merged or "speed_kt" in merged
        if has_named and has_explicit:
            fail("give either condition or altitude_m and speed_kt, not both", f"{where}.condition")
        if not has_named and not has_explicit:
            fail("missing; give condition = \"mission\" (a named condition of the data file) or "
                 "altitude_m and speed_kt", f"{where}.condition")
        if has_explicit and ("altitude_m" not in merged or "speed_kt" not in merged):
            missing = "speed_kt" if "altitude_m" in merged else "altitude_m"
            fail("missing; give both altitude_m and speed_kt", f"{where}.{missing}")
        lists = {k: merged[k] for k in _EXPANDABLE if isinstance(merged.get(k), list)}
        for k, v in lists.items():
            if not v:
                fail("empty list; give at least one value", f"{where}.{k}")
        n_combos = math.prod(len(v) for v in lists.values())   # counted, not expanded
        if len(cases) + n_combos > MAX_CASES:
            fail(f"expands to {n_combos:,} cases ({' x '.join(str(len(v)) for v in lists.values())}), "
                 f"{len(cases):,} before it: more than {MAX_CASES:,} in all; use shorter lists",
                 where)
        for combo in itertools.product(*lists.values()):
            values = dict(merged, **dict(zip(lists, combo)))
            cid = base_id + "".join(f"-{k}={_fmt_value(v)}" for k, v in zip(lists, combo))
            problem = name_problem(cid)
            if problem:
                fail(f"the expanded id {problem} (from {', '.join(lists)}): ids name the case folders "
                     f"and must be {SAFE_NAME_RULE}; shorten the id or the values", f"{where}.id")
            cases.append(_make_case(cid, values, where, p.parent, sources, fail, tol))
    seen = {}
    for c in cases:
        if c.case_id in seen:
            fail(f"duplicate case id '{c.case_id}'; ids must be unique", "case.id")
        seen[c.case_id] = c
    return BatchConfig(path=shown, cases=tuple(cases), aircraft=sources)


def _number(values, key, where, fail) -> float:
    v = values[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        fail(f"must be a finite number, got {v!r}", f"{where}.{key}")
    return float(v)


def _make_case(cid, values, where, base_dir: Path, sources, fail, tol: Tolerances) -> BatchCase:
    ac = values.get("aircraft", EMBEDDED_AIRCRAFT)
    if not isinstance(ac, str) or not ac.strip():
        fail(f"must be \"{EMBEDDED_AIRCRAFT}\" or the path of a data file, got {ac!r}", f"{where}.aircraft")
    if ac == EMBEDDED_AIRCRAFT:
        src_path = None
    else:
        src_path = Path(ac) if Path(ac).is_absolute() else base_dir / ac
        if not src_path.is_file():
            if ac in PACKAGED_AIRCRAFT:        # a packaged aircraft by name (no such file beside)
                src_path = ac
            else:
                fail(f"aircraft data file '{src_path}' not found (paths are relative to the batch "
                     f"file; packaged aircraft by name: {', '.join(PACKAGED_AIRCRAFT)})",
                     f"{where}.aircraft")
    key = "embedded" if src_path is None else str(src_path)
    if key not in sources:
        sources[key] = AircraftSource.load(src_path)
    source = sources[key]
    aircraft: AircraftData = source.aircraft

    if "condition" in values:
        name = values["condition"]
        if not isinstance(name, str):
            fail(f"must be a condition name (string), got {name!r}", f"{where}.condition")
        if name not in aircraft.conditions:
            known = ", ".join(sorted(aircraft.conditions)) or "none"
            fail(f"'{name}' is not a condition of {source.label} (known: {known})", f"{where}.condition")
        nc = aircraft.condition(name)
        altitude_m, speed_kt, cname = float(nc.altitude_m), float(nc.speed_kt), name
    else:
        altitude_m = _number(values, "altitude_m", where, fail)
        speed_kt = _number(values, "speed_kt", where, fail)
        cname = "custom"
    try:
        FlightCondition.from_isa(altitude_m, speed_kt)
    except InputError as exc:
        fld = "altitude_m" if "altitude" in str(exc) else "speed_kt"
        fail(str(exc).replace("; give --altitude-m in that range", ""),
             f"{where}.{fld if cname == 'custom' else 'condition'}")

    if "stages" in values:
        stages = values["stages"]
        if not isinstance(stages, list) or not stages or not all(isinstance(s, str) for s in stages):
            fail(f"must be a non-empty list of stage names ({', '.join(ALL_STAGES)})", f"{where}.stages")
        for s in stages:
            if s not in KNOWN_STAGES:
                fail(f"unknown stage '{s}'; expected some of {', '.join(KNOWN_STAGES)}", f"{where}.stages")
        stages = tuple(s for s in KNOWN_STAGES if s in stages)
        if not any(s in CHECKING_STAGES for s in stages):
            fail(f"runs no check: include at least one of {', '.join(CHECKING_STAGES)}",
                 f"{where}.stages")
        input_set = "custom"
    else:
        input_set = values.get("input_set", "all")
        if input_set not in INPUT_SETS:
            fail(f"unknown input set {input_set!r}; expected one of {', '.join(INPUT_SETS)}",
                 f"{where}.input_set")
        stages = INPUT_SETS[input_set]

    amplitude = (_number(values, "amplitude_deg", where, fail) if "amplitude_deg" in values
                 else None)   # None: the design's per-surface amplitudes, as rq4-verify run
    if amplitude is not None and not amplitude_ok(amplitude, tol):
        fail(f"{amplitude:g} deg {amplitude_rule(tol)}",
             f"{where}.amplitude_deg")
    frame = values.get("derivative_frame", aircraft.derivative_frame)
    if frame not in DERIVATIVE_FRAMES:
        fail(f"must be one of {', '.join(DERIVATIVE_FRAMES)} (default: the data file's "
             f"[derivatives] frame), got {frame!r}", f"{where}.derivative_frame")
    return BatchCase(case_id=cid, aircraft_label=source.label, aircraft_sha256=source.sha256,
                     condition_name=cname, altitude_m=altitude_m, speed_kt=speed_kt,
                     input_set=input_set, stages=stages, amplitude_deg=amplitude,
                     derivative_frame=frame)


# ---------------------------------------------------------------------------
# running

def case_key(case: BatchCase, version: str | None = None, tolerances_sha256: str | None = None) -> str:
    """Key of a case's result: a hash of everything it depends on (the data file's bytes through
    ``aircraft_sha256``, the condition, stages, amplitude), the tolerances its checks used
    (:attr:`~rq4verify.compare.verdicts.tolerances.Tolerances.sha256`) and the package version."""
    version = package_version() if version is None else version
    text = json.dumps({"schema": CASE_SCHEMA, "case": case.to_dict(), "version": version,
                       "tolerances_sha256": tolerances_sha256}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


@dataclass(frozen=True)
class CaseTask:
    """One case to run (pickled to the worker)."""

    case: BatchCase
    aircraft: AircraftData
    tolerances: Tolerances | None = None
    report: Callable | None = None


#: The statuses of a case: ``not_judged`` (no check failed, one or more could not be judged) and
#: ``outside_data_envelope`` (run, reported, never passed) are neither passed nor failed.
CASE_STATUSES = ("passed", "failed", "no_trim", "error", "not_judged", "outside_data_envelope")
#: The statuses the batch's verdict counts as not judged.
UNJUDGED_CASE_STATUSES = ("not_judged", "outside_data_envelope")


@dataclass(frozen=True)
class CaseResult:
    """The outcome of one case.

    Attributes
    ----------
    case : BatchCase
    status : str
        One of :data:`CASE_STATUSES`: ``passed``, ``failed`` (a check failed), ``no_trim``,
        ``error``, ``not_judged`` or ``outside_data_envelope``.
    reason : str
        The error text, the failed and not-judged checks, or the envelope's limit.
    n_checks, n_failed, n_not_judged : int
    worst_check : str
        The check with the largest |value| / tolerance.
    worst_value, worst_tolerance : float or None
        Its value and tolerance, in ``worst_unit``.
    worst_unit : str
    wall_time_s : float
        Wall time of the case [s] (of the run that computed it, when reused).
    report_files : tuple of str
        Relative paths of the files of the case's report folder.
    files : dict
        ``{relative path: bytes}`` of those files, carried from the worker to
        the parent (which alone writes, so remote workers need no shared file
        system); empty for a case reused from an earlier run.
    reused : bool
        Loaded from the case's record instead of computed.
    """

    case: BatchCase
    status: str
    reason: str = ""
    n_checks: int = 0
    n_failed: int = 0
    n_not_judged: int = 0
    worst_check: str = ""
    worst_value: float | None = None
    worst_tolerance: float | None = None
    worst_unit: str = ""
    wall_time_s: float = 0.0
    report_files: tuple = ()
    files: dict = dataclasses.field(default_factory=dict, compare=False, repr=False)
    reused: bool = dataclasses.field(default=False, compare=False)

    @property
    def passed(self) -> bool:
        return self.status == "passed"

    @property
    def cacheable(self) -> bool:
        """Whether a re-run may reuse it (internal errors are recomputed)."""
        return not self.reason.startswith("internal error")

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
             if f.name not in ("files", "reused")}
        d["case"] = self.case.to_dict()
        d["passed"] = self.passed
        d["report_files"] = list(self.report_files)
        return d


def run_case(task: CaseTask) -> CaseResult:
    """Run one case (module level: it runs in worker processes); never raises."""
    case = task.case
    t0 = time.perf_counter()
    try:
        condition = case.condition()
        outside = condition_violations(task.aircraft, condition)   # None: no trim (the run says so)
        if outside:   # run and report it, marked; never a passed case
            condition = dataclasses.replace(condition, outside_envelope="; ".join(outside))
        with TempDir("batch") as tmp:
            result = run_validation(task.aircraft, condition, Path(tmp) / "work", quiet=True,
                                    tolerances=task.tolerances, amplitude_deg=case.amplitude_deg,
                                    stages=case.stages)
            files = {}
            if task.report is not None:   # the report layer's writer, passed down by the caller
                report_dir = Path(tmp) / "report"
                task.report(result, report_dir)
                files = {f.relative_to(report_dir).as_posix(): f.read_bytes()
                         for f in sorted(report_dir.rglob("*")) if f.is_file()}
        checks = list(result.checks)
        verdict = Verdict.of(checks)
        judged = [c for c in checks if c.status != "not_judged"]
        worst = max(judged or checks, key=check_margin) if checks else None
        reason = "; ".join(c.describe(note=False) for c in checks if c.status != "passed")
        status = "failed" if verdict.n_failed else "not_judged" if verdict.n_not_judged else "passed"
        if outside:
            status = "outside_data_envelope"
            reason = "; ".join([f"outside the data's envelope: {condition.outside_envelope}",
                                f"checks {verdict.counts_text()}"] + ([reason] if reason else []))
        return CaseResult(case=case, status=status, reason=reason,
                          n_checks=verdict.n_checks, n_failed=verdict.n_failed,
                          n_not_judged=verdict.n_not_judged,
                          worst_check="" if worst is None else worst.name,
                          worst_value=None if worst is None else worst.value,
                          worst_tolerance=None if worst is None else worst.tolerance,
                          worst_unit="" if worst is None else worst.unit,
                          wall_time_s=time.perf_counter() - t0, report_files=tuple(sorted(files)),
                          files=files)
    except TrimError as exc:
        return CaseResult(case=case, status="no_trim", reason=str(exc), wall_time_s=time.perf_counter() - t0)
    except Rq4VerifyError as exc:
        return CaseResult(case=case, status="error", reason=str(exc), wall_time_s=time.perf_counter() - t0)
    except Exception as exc:  # noqa: BLE001 - one bad case must not stop the batch
        return CaseResult(case=case, status="error", reason=f"internal error: {type(exc).__name__}: {exc}",
                          wall_time_s=time.perf_counter() - t0)


# ---------------------------------------------------------------------------
# the case folders: records, swaps, stale folders

_RECORD_TYPES = {"status": str, "reason": str, "n_checks": int, "n_failed": int, "n_not_judged": int,
                 "worst_check": str,
                 "worst_value": (float, type(None)), "worst_tolerance": (float, type(None)),
                 "worst_unit": str, "wall_time_s": float}


class CaseStore:
    """``<out>/cases/``: one folder per finished case, with its record written last."""

    def __init__(self, out_dir: str | Path, tolerances_sha256: str | None = None):
        self.out = Path(out_dir)
        self.dir = self.out / "cases"
        self.tolerances_sha256 = tolerances_sha256

    def folder(self, case_id: str) -> Path:
        """``cases/<id>``, checked to stay inside the batch folder."""
        return inside(self.out, case_dir_name(case_id))

    def load(self, case: BatchCase) -> CaseResult | None:
        """The saved result of ``case`` if its key matches and its files are there, else None.

        A record that is not valid JSON, has fields of the wrong type or lists
        a file that is missing is treated as corrupt: the case is recomputed.
        """
        d = self.folder(case.case_id)
        try:
            rec = json.loads((d / CASE_RECORD).read_text(encoding="utf-8"))
            if not isinstance(rec, dict) or rec.get("key") != case_key(case, tolerances_sha256=self.tolerances_sha256):
                return None
            kw = {}
            for name, types in _RECORD_TYPES.items():
                v = rec[name]
                if isinstance(v, int) and not isinstance(v, bool) and float in _as_tuple(types):
                    v = float(v)
                if isinstance(v, bool) or not isinstance(v, types):
                    return None
                kw[name] = v
            files = rec["report_files"]
            if (kw["status"] not in CASE_STATUSES or not isinstance(files, list)
                    or not all(isinstance(f, str) for f in files)):
                return None
            for f in files:
                if not inside(d, f).is_file():
                    return None
        except (OSError, ValueError, KeyError, TypeError, InputError):
            return None
        res = CaseResult(case=case, report_files=tuple(files), reused=True, **kw)
        return res if res.cacheable else None

    def save(self, res: CaseResult) -> Path:
        """Write the case's folder beside its place, then swap it in (its old folder goes whole).

        The record goes in last: a folder without one (a killed swap) is not
        reused. The swap is two renames; the old folder is removed after.
        """
        target = self.folder(res.case.case_id)
        self.dir.mkdir(parents=True, exist_ok=True)
        staging = self.dir / f".{res.case.case_id}.new-{os.getpid()}"
        shutil.rmtree(staging, ignore_errors=True)
        record = {**res.to_dict(), "key": case_key(res.case, tolerances_sha256=self.tolerances_sha256),
                  "schema": CASE_SCHEMA}
        try:
            with OutputSet(staging) as files:
                for rel, data in res.files.items():
                    files.write_bytes(rel, data)
            with OutputSet(staging) as files:
                files.write_text(CASE_RECORD, json.dumps(to_jsonable(record), indent=1,
                                                         allow_nan=False) + "\n")
            old = self.dir / f".{res.case.case_id}.old-{os.getpid()}"
            shutil.rmtree(old, ignore_errors=True)
            if target.exists():
                os.replace(target, old)
            os.replace(staging, target)
        except OSError as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise write_error(target, exc) from None
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        shutil.rmtree(old, ignore_errors=True)
        return target

    def remove_others(self, keep_ids) -> list[str]:
        """Remove case folders not in ``keep_ids`` (an earlier configuration's) and leftovers
        of killed swaps; returns the names removed."""
        keep = set(keep_ids)
        removed = []
        if not self.dir.is_dir():
            return removed
        for d in sorted(self.dir.iterdir()):
            if d.name in keep or not d.is_dir() or d.is_symlink():
                continue
            shutil.rmtree(d, ignore_errors=True)
            removed.append(d.name)
        return removed


def _as_tuple(types) -> tuple:
    return types if isinstance(types, tuple) else (types,)


@dataclass(frozen=True, eq=False)
class BatchResult:
    """A finished batch: the results in configuration order."""

    config: BatchConfig
    results: tuple
    executor: ExecutorSpec
    wall_time_s: float
    n_reused: int = 0
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)

    @property
    def verdict(self) -> Verdict:
        """The cases as a verdict: passed; failed, no_trim and error failed; not judged and outside
        the data's envelope not judged."""
        c = self.counts()
        return Verdict(c["passed"], c["failed"] + c["no_trim"] + c["error"],
                       sum(c[s] for s in UNJUDGED_CASE_STATUSES))

    def counts(self) -> dict:
        out = {s: 0 for s in CASE_STATUSES}
        for r in self.results:
            out[r.status] += 1
        return out

    def to_pandas(self, timing: bool = True) -> pd.DataFrame:
        """The summary table (:func:`batch_table`)."""
        return batch_table(self.results, timing=timing)

    def to_dict(self) -> dict:
        return {"config": self.config.path, "passed": self.passed, "counts": self.counts(),
                "verdict": self.verdict.to_dict(),
                "executor": self.executor.to_dict(), "wall_time_s": self.wall_time_s,
                "n_reused": self.n_reused, "version": package_version(), "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
                "cases": [r.to_dict() for r in self.results]}


def case_dir_name(case_id: str) -> str:
    return f"cases/{case_id}"


def batch_table(results, timing: bool = True) -> pd.DataFrame:
    """One row per case: id, condition, input set, amplitude, checks, verdict, worst check, time.

    ``timing=False`` drops ``wall_time_s``: the rest is the same whichever
    executor ran the batch.
    """
    rows = []
    for r in results:
        c = r.case
        row = {"case_id": c.case_id, "aircraft": c.aircraft_label, "condition": c.condition_name,
               "altitude_m": c.altitude_m, "speed_kt": c.speed_kt, "input_set": c.input_set,
               "stages": " ".join(c.stages), "amplitude_deg": c.amplitude_deg,
               "derivative_frame": c.derivative_frame, "status": r.status,
               "passed": r.passed, "n_checks": r.n_checks, "n_failed": r.n_failed,
               "n_not_judged": r.n_not_judged,
               "worst_check": r.worst_check, "worst_value": r.worst_value,
               "worst_tolerance": r.worst_tolerance, "worst_unit": r.worst_unit}
        if timing:
            row["wall_time_s"] = r.wall_time_s
        row["report"] = f"{case_dir_name(c.case_id)}/report.html" if r.report_files else ""
        row["reason"] = r.reason
        rows.append(row)
    df = pd.DataFrame(rows)
    for col in ("worst_value", "worst_tolerance"):
        df[col] = df[col].astype(float)
    return df


def run_batch(config: BatchConfig, out_dir: str | Path, *, tolerances: Tolerances | None = None,
              report: Callable | None = None, executor: ExecutorSpec | None = None,
              quiet: bool = True) -> BatchResult:
    """Run every case not already done; write each case's report folder as it completes.

    Parameters
    ----------
    config : BatchConfig
    out_dir : path
        Batch folder: ``cases/<id>/`` per case (:func:`rq4verify.compare.report.batch_report.write_batch`
        writes the table). Locked while the batch runs (:func:`rq4verify._io.output_folder`).
        Cases whose record matches (same data file, settings and version) are
        reused; case folders the configuration does not list are removed.
    tolerances : Tolerances, optional
        Every case's tolerances (default: the packaged ones); part of every case's key.
    report : callable, optional
        ``report(result, folder)`` writes a case's report folder in the worker that ran it
        (:func:`rq4verify.compare.report.run_report.write_report`, what ``rq4-verify batch``
        passes; module level, it is pickled by name); None: no case folder files.
    executor : ExecutorSpec, optional
    quiet : bool
        No progress bar.
    """
    tol = tolerances or default_tolerances()
    executor = executor or ExecutorSpec()
    with output_folder(out_dir) as out:
        store = CaseStore(out, tol.sha256)
        sources = {s.label: s for s in config.aircraft.values()}
        t0 = time.perf_counter()
        results: list = [store.load(c) for c in config.cases]
        todo = [i for i, r in enumerate(results) if r is None]
        tasks = [CaseTask(case=config.cases[i], aircraft=sources[config.cases[i].aircraft_label].aircraft
                           .with_derivative_frame(config.cases[i].derivative_frame), tolerances=tol,
                          report=report)
                 for i in todo]

        def save(j, res: CaseResult):
            store.save(res)

        computed = run_tasks(run_case, tasks, executor, on_result=save, desc="rq4-verify batch",
                             quiet=quiet)
        for i, res in zip(todo, computed):
            results[i] = dataclasses.replace(res, files={})   # on disk now: drop the bytes
        store.remove_others(c.case_id for c in config.cases)
        return BatchResult(config=config, results=tuple(results), executor=executor,
                           wall_time_s=time.perf_counter() - t0, n_reused=len(results) - len(todo),
                           tolerances=tol)
