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

A JSBSim model is a case's aircraft too: ``aircraft = "jsbsim:737"`` (the installed package's fleet,
or ``jsbsim_root = "path"`` beside it, relative to this file); ``condition`` is then one of the
model's airborne initialization files by name, or ``altitude_m``/``speed_kt``; ``input_set`` is
``"all"`` (default: ``run --aircraft jsbsim:NAME``, the extraction against FGLinearization, the
designed steps through the model's commands and the linearity envelope) or ``"steps"`` (without
the envelope); ``amplitude_deg`` sets the step; ``stages`` and ``derivative_frame`` take a data file
(the derivatives are extracted at the trim). Its key hashes the model's files
(:class:`~rq4verify.compare.runs.fleet.JsbsimSource`).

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
condition, stages, amplitude), the package version and the tolerances. A re-run
reuses every case whose key is unchanged, so a killed batch finishes by running
it again; case folders the configuration no longer lists are removed. The record
holds a digest of its content and of each report file (an edited one is a miss)
and every check's values, from which a reused case's verdict is derived again
(:meth:`CaseResult.judged`); ``--verify-reused N`` computes N reused cases again.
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

from rq4verify._display import html_table, result_html
from rq4verify._cache import recomputation_difference, sample, seal, unseal
from rq4verify._io import OutputSet, output_folder, replace_folder, to_jsonable
from rq4verify._text import json_text, text_problem
from rq4verify._names import SAFE_NAME_RULE, inside, name_problem
from rq4verify._tempdirs import TempDir
from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT, AircraftData, check_regular_file
from rq4verify.linear.conventions import DERIVATIVE_FRAMES
from rq4verify.linear.errors import ConfigFileError, InputError, Rq4VerifyError, TrimError
from rq4verify.linear.model import condition_violations
from rq4verify.linear.flight_condition import FlightCondition

from ..verdicts.checks import Check, Verdict, check_margin, check_passes
from ..constants import ALL_STAGES, KNOWN_STAGES
from ..experiments.amplitudes import amplitude_ok, amplitude_rule
from ..verdicts.tolerances import Tolerances, default_tolerances
from .pipeline import run_validation
from ..flying.executor import ExecutorSpec, run_tasks
from .points import package_version
from .fleet import JsbsimSource
from .jsbsim_run import run_jsbsim_validation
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
              "amplitude_deg", "derivative_frame", "jsbsim_root")
#: The input sets of a JSBSim model's case: its stages (what ``run --aircraft jsbsim:NAME`` does).
JSBSIM_INPUT_SETS = {"all": ("trim", "linearization", "time_domain", "envelope"),
                     "steps": ("trim", "linearization", "time_domain")}
_EXPANDABLE = ("aircraft", "condition", "altitude_m", "speed_kt", "input_set", "amplitude_deg",
               "derivative_frame")
#: Most cases one batch accepts after expansion (counted before anything is expanded).
MAX_CASES = 10000
#: The stages that make checks: a case must run at least one of them.
CHECKING_STAGES = ("trim", "linearization", "time_domain", "frequency", "sas")
#: Version of the case-record layout (part of every case key). 2: case reports hold SVG figures and
#: the frequency records fly per-record steps (a case cached by 1 would mix PNG reports and the
#: former check values into a new batch under the same package version). 3: not-judged checks
#: counted, cases outside the data's envelope. 4: the record holds every check's values (the
#: verdict is derived from them on reuse), the SHA-256 of every report file and a content digest;
#: the key holds the tolerances' digest.
CASE_SCHEMA = 4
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
    jsbsim_root : str
        A JSBSim model's root ("" for a data file, or the installed package's fleet).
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
    jsbsim_root: str = ""

    @property
    def is_jsbsim(self) -> bool:
        """The case flies a JSBSim model (``aircraft = "jsbsim:NAME"``)."""
        return self.aircraft_label.startswith("jsbsim:")

    def condition(self) -> FlightCondition:
        return FlightCondition.from_isa(self.altitude_m, self.speed_kt, name=self.condition_name)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["stages"] = list(self.stages)
        if not self.jsbsim_root:
            d.pop("jsbsim_root")     # a data file's case: its key as before the field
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
    """Read, validate and expand a batch configuration file.

    Parameters
    ----------
    path : str or Path
        The TOML file (``examples/batch.toml`` shows every key).
    tolerances : Tolerances, optional
        The amplitudes are checked against their range
        (:func:`rq4verify.compare.experiments.amplitudes.amplitude_ok`); default the
        packaged ones.

    Returns
    -------
    BatchConfig
        The cases, expanded (at most 10,000), and the aircraft they fly.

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


def _check_isa(altitude_m: float, speed_kt: float, fld: str | None, fail, where: str = "") -> None:
    """``fail`` when the condition is outside ISA's range, naming ``fld`` (None: ``where``'s
    ``altitude_m`` or ``speed_kt``, whichever the message names)."""
    try:
        FlightCondition.from_isa(altitude_m, speed_kt)
    except InputError as exc:
        fld = fld or f"{where}.{'altitude_m' if 'altitude' in str(exc) else 'speed_kt'}"
        fail(str(exc).replace("; give --altitude-m in that range", ""), fld)


def _custom_condition(values, where, fail) -> tuple:
    """(altitude [m], speed [kt], "custom") of a case's ``altitude_m`` and ``speed_kt``, checked."""
    altitude_m = _number(values, "altitude_m", where, fail)
    speed_kt = _number(values, "speed_kt", where, fail)
    _check_isa(altitude_m, speed_kt, None, fail, where)
    return altitude_m, speed_kt, "custom"


def _make_case(cid, values, where, base_dir: Path, sources, fail, tol: Tolerances) -> BatchCase:
    ac = values.get("aircraft", EMBEDDED_AIRCRAFT)
    if not isinstance(ac, str) or not ac.strip():
        fail(f"must be \"{EMBEDDED_AIRCRAFT}\", the path of a data file or jsbsim:NAME, got {ac!r}",
             f"{where}.aircraft")
    problem = text_problem(ac)
    if problem:
        fail(problem, f"{where}.aircraft")
    if ac.startswith("jsbsim:"):
        return _make_jsbsim_case(cid, ac, values, where, base_dir, sources, fail, tol)
    if "jsbsim_root" in values:
        fail("takes a JSBSim model: give aircraft = \"jsbsim:NAME\" with it, or drop it", f"{where}.jsbsim_root")
    if ac == EMBEDDED_AIRCRAFT:
        src_path = None
    else:
        src_path = Path(ac) if Path(ac).is_absolute() else base_dir / ac
        if ac in PACKAGED_AIRCRAFT and not os.path.lexists(src_path):
            src_path = ac                      # a packaged aircraft by name (no such file beside)
        else:                                  # a directory, FIFO or link loop says so, not "not found"
            check_regular_file(src_path, str(src_path), f"an aircraft data file (paths are relative "
                               f"to the batch file; packaged aircraft by name: "
                               f"{', '.join(PACKAGED_AIRCRAFT)})",
                               lambda msg, path: fail(f"aircraft data file '{path}' {msg}",
                                                      f"{where}.aircraft"))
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
        _check_isa(altitude_m, speed_kt, f"{where}.condition", fail)
    else:
        altitude_m, speed_kt, cname = _custom_condition(values, where, fail)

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


def _make_jsbsim_case(cid, ac, values, where, base_dir: Path, sources, fail, tol: Tolerances) -> BatchCase:
    """A case whose aircraft is a JSBSim model (module docstring)."""
    for key, why in (("stages", "the stages of a data file's pipeline; give input_set = \"all\" or \"steps\""),
                     ("derivative_frame", "the frame of a data file's derivatives (a JSBSim model's are "
                                          "extracted at the trim)")):
        if key in values:
            fail(f"takes a data file: {why}", f"{where}.{key}")
    root = values.get("jsbsim_root")
    if root is not None:
        if not isinstance(root, str) or not root.strip() or text_problem(root):
            fail(f"must be the path of a JSBSim root (the folder that holds aircraft/NAME/NAME.xml), got {root!r}",
                 f"{where}.jsbsim_root")
        root = str(Path(root) if Path(root).is_absolute() else (base_dir / root))
    key = f"{ac}@{root or ''}"
    if key not in sources:
        try:
            sources[key] = JsbsimSource.load(ac, root)
        except InputError as exc:
            fail(str(exc), f"{where}.aircraft")
    source = sources[key]
    # JSBSim side: the model's initialization files
    from rq4verify.nonlinear.jsbsim_model import jsbsim_condition
    if "condition" in values:
        name = values["condition"]
        if not isinstance(name, str):
            fail(f"must be an initialization file's name (string), got {name!r}", f"{where}.condition")
        try:
            cond, _ = jsbsim_condition(source.spec, name)
        except InputError as exc:
            fail(str(exc), f"{where}.condition")
        altitude_m, speed_kt, cname = float(cond.altitude_m), float(cond.speed_kt), name
    else:
        altitude_m, speed_kt, cname = _custom_condition(values, where, fail)
    input_set = values.get("input_set", "all")
    if input_set not in JSBSIM_INPUT_SETS:
        fail(f"a JSBSim model's case takes input_set {' or '.join(repr(k) for k in JSBSIM_INPUT_SETS)} (the "
             f"steps through its commands, with or without the linearity envelope), got {input_set!r}",
             f"{where}.input_set")
    amplitude = _number(values, "amplitude_deg", where, fail) if "amplitude_deg" in values else None
    if amplitude is not None and not amplitude_ok(amplitude, tol):
        fail(f"{amplitude:g} deg {amplitude_rule(tol)}", f"{where}.amplitude_deg")
    return BatchCase(case_id=cid, aircraft_label=source.label, aircraft_sha256=source.sha256,
                     condition_name=cname, altitude_m=altitude_m, speed_kt=speed_kt, input_set=input_set,
                     stages=JSBSIM_INPUT_SETS[input_set], amplitude_deg=amplitude, derivative_frame="stability",
                     jsbsim_root=root or "")


# ---------------------------------------------------------------------------
# running

def case_key(case: BatchCase, version: str | None = None, tolerances_sha256: str | None = None) -> str:
    """Key of a case's result: a hash of everything it depends on (the data file's bytes through
    ``aircraft_sha256``, the condition, stages, amplitude), the tolerances its checks used
    (:attr:`~rq4verify.compare.verdicts.tolerances.Tolerances.sha256`: the stored check
    tolerances were derived from them) and the package version."""
    version = package_version() if version is None else version
    text = json.dumps({"schema": CASE_SCHEMA, "case": case.to_dict(), "version": version,
                       "tolerances_sha256": tolerances_sha256}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


@dataclass(frozen=True)
class CaseTask:
    """One case to run (pickled to the worker)."""

    case: BatchCase
    aircraft: AircraftData | None
    tolerances: Tolerances | None = None
    report: Callable | None = None
    spec: object = None     # a JSBSim model's JsbsimModelSpec (aircraft None)


#: The statuses of a case: ``not_judged`` (no check failed, one or more could not be judged) and
#: ``outside_data_envelope`` (run, reported, never passed) are neither passed nor failed.
CASE_STATUSES = ("passed", "failed", "no_trim", "error", "not_judged", "outside_data_envelope")
#: The statuses the batch's verdict counts as not judged.
UNJUDGED_CASE_STATUSES = ("not_judged", "outside_data_envelope")
#: The statuses a case without checks may have (its reason says why nothing was checked).
UNCHECKED_STATUSES = ("no_trim", "error")


def _encoded(x):
    """A float for a JSON record: non-finite ones as the strings 'nan', 'inf', '-inf'."""
    return x if x is None or math.isfinite(x) else str(float(x))


def _decoded(x, what: str):
    if x is None:
        return None
    if isinstance(x, str) and x in ("nan", "inf", "-inf"):
        return float(x)
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"check field '{what}' must be a number, got {x!r}")
    return float(x)


@dataclass(frozen=True)
class CaseCheck:
    """One check of a case as its record keeps it: what its verdict is derived from.

    Attributes
    ----------
    name, stage, unit : str
    value, tolerance, reference, measured : float or None
        As in :class:`rq4verify.compare.verdicts.checks.Check`, in ``unit``.
    not_judged : str
        Why the check could not be judged ("" for a judged one).
    """

    name: str
    stage: str
    value: float | None
    tolerance: float | None
    unit: str
    reference: float | None = None
    measured: float | None = None
    not_judged: str = ""

    @classmethod
    def from_check(cls, c) -> "CaseCheck":
        f = (lambda x: None if x is None else float(x))
        return cls(c.name, c.stage, f(c.value), f(c.tolerance), c.unit, f(c.reference), f(c.measured),
                   c.not_judged)

    @property
    def passed(self) -> bool:
        """Judged, and :func:`rq4verify.compare.verdicts.checks.check_passes` of the values (never a
        stored verdict)."""
        return not self.not_judged and check_passes(self.value, self.tolerance)

    def as_check(self) -> Check:
        """The :class:`~rq4verify.compare.verdicts.checks.Check` of these values and the derived verdict."""
        return Check(self.name, self.stage, self.value, self.tolerance, self.unit, self.passed,
                     self.reference, self.measured, not_judged=self.not_judged)

    def to_record(self) -> dict:
        return {"name": self.name, "stage": self.stage, "unit": self.unit, "not_judged": self.not_judged,
                **{k: _encoded(getattr(self, k)) for k in ("value", "tolerance", "reference", "measured")}}

    @classmethod
    def from_record(cls, d) -> "CaseCheck":
        if (not isinstance(d, dict) or not all(isinstance(d.get(k), str) for k in ("name", "stage", "unit"))
                or not isinstance(d.get("not_judged", ""), str)):
            raise ValueError("a check record needs the strings name, stage, unit and not_judged")
        return cls(d["name"], d["stage"], _decoded(d.get("value"), "value"),
                   _decoded(d.get("tolerance"), "tolerance"), d["unit"],
                   _decoded(d.get("reference"), "reference"), _decoded(d.get("measured"), "measured"),
                   d.get("not_judged", ""))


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
    checks : tuple of CaseCheck
        The case's checks, from which status, reason, counts and worst check are derived
        (:meth:`judged`); dropped once the case is saved (the parent keeps the summary row).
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
    wall_time_s: float = dataclasses.field(default=0.0, compare=False)
    report_files: tuple = ()
    files: dict = dataclasses.field(default_factory=dict, compare=False, repr=False)
    reused: bool = dataclasses.field(default=False, compare=False)
    checks: tuple = dataclasses.field(default=(), repr=False)

    @classmethod
    def judged(cls, case: BatchCase, checks, status: str = "", reason: str = "", outside: str = "",
               **kw) -> "CaseResult":
        """The result of ``case`` with its verdict derived from ``checks`` (a sequence of
        :class:`CaseCheck`): ``failed`` if one fails, else ``not_judged`` if one could not be
        judged, else ``passed``; ``outside_data_envelope`` (never passed) when ``outside`` (the
        data's envelope limits the condition breaks) is given. Without checks, ``status`` must
        be one of :data:`UNCHECKED_STATUSES` (with its ``reason``); a case that ran and checked
        nothing is ``failed`` ("no check ran"). ``kw``: the other fields.
        """
        checks = tuple(checks)
        if not checks:
            if status in UNCHECKED_STATUSES:
                return cls(case=case, status=status, reason=reason, checks=(), **kw)
            return cls(case=case, status="failed", reason="no check ran", checks=(), **kw)
        as_checks = [c.as_check() for c in checks]
        verdict = Verdict.of(as_checks)
        judged = [c for c in as_checks if c.status != "not_judged"]
        worst = max(judged or as_checks, key=check_margin)
        reason = "; ".join(c.describe(note=False) for c in as_checks if c.status != "passed")
        status = "failed" if verdict.n_failed else "not_judged" if verdict.n_not_judged else "passed"
        if outside:
            status = "outside_data_envelope"
            reason = "; ".join([f"outside the data's envelope: {outside}",
                                f"checks {verdict.counts_text()}"] + ([reason] if reason else []))
        return cls(case=case, status=status, reason=reason, n_checks=verdict.n_checks,
                   n_failed=verdict.n_failed, n_not_judged=verdict.n_not_judged, worst_check=worst.name,
                   worst_value=worst.value, worst_tolerance=worst.tolerance, worst_unit=worst.unit,
                   checks=checks, **kw)

    def row(self) -> "CaseResult":
        """This result without its files' bytes and checks: the summary row the parent keeps."""
        return dataclasses.replace(self, files={}, checks=())

    @property
    def passed(self) -> bool:
        return self.status == "passed"

    @property
    def cacheable(self) -> bool:
        """Whether a re-run may reuse it (internal errors are recomputed)."""
        return not self.reason.startswith("internal error")

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
             if f.name not in ("files", "reused", "checks")}
        d["case"] = self.case.to_dict()
        d["passed"] = self.passed
        d["report_files"] = list(self.report_files)
        return d


def case_outside_envelope(aircraft: AircraftData | None, case: BatchCase) -> str:
    """The limits of the data's envelope the case's condition breaks, joined ("" inside it, or
    when the condition does not trim: the run says so), :func:`rq4verify.linear.model.condition_violations`.
    A JSBSim model (``aircraft`` None) has no data envelope: its envelope is where it trims."""
    if aircraft is None:
        return ""
    return "; ".join(condition_violations(aircraft, case.condition()) or ())


def run_case(task: CaseTask) -> CaseResult:
    """Run one case (module level: it runs in worker processes); never raises."""
    case = task.case
    t0 = time.perf_counter()
    try:
        if task.spec is not None:
            return _run_jsbsim_case(task, t0)
        condition = case.condition()
        outside = case_outside_envelope(task.aircraft, case)
        if outside:   # run and report it, marked; never a passed case
            condition = dataclasses.replace(condition, outside_envelope=outside)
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
        # the verdict from the check values, as on every reuse of the case
        return CaseResult.judged(case, [CaseCheck.from_check(c) for c in result.checks],
                                 outside=outside,
                                 wall_time_s=time.perf_counter() - t0, report_files=tuple(sorted(files)),
                                 files=files)
    except TrimError as exc:
        return CaseResult(case=case, status="no_trim", reason=str(exc), wall_time_s=time.perf_counter() - t0)
    except Rq4VerifyError as exc:
        return CaseResult(case=case, status="error", reason=str(exc), wall_time_s=time.perf_counter() - t0)
    except Exception as exc:  # noqa: BLE001 - one bad case must not stop the batch
        return CaseResult(case=case, status="error", reason=f"internal error: {type(exc).__name__}: {exc}",
                          wall_time_s=time.perf_counter() - t0)


def _run_jsbsim_case(task: CaseTask, t0: float) -> CaseResult:
    """A JSBSim model's case: :func:`rq4verify.compare.runs.jsbsim_run.run_jsbsim_validation` (the
    envelope with ``input_set = "all"``), its report folder by ``task.report``."""
    case = task.case
    source = ("the case's condition" if case.condition_name == "custom"
              else f"initialization file {case.condition_name}")
    result = run_jsbsim_validation(task.spec, case.condition(), condition_source=source, tolerances=task.tolerances,
                                   amplitude_deg=case.amplitude_deg, envelope="envelope" in case.stages)
    files = {}
    if task.report is not None:
        with TempDir("batch") as tmp:
            report_dir = Path(tmp) / "report"
            task.report(result, report_dir)
            files = {f.relative_to(report_dir).as_posix(): f.read_bytes()
                     for f in sorted(report_dir.rglob("*")) if f.is_file()}
    return CaseResult.judged(case, [CaseCheck.from_check(c) for c in result.checks],
                             wall_time_s=time.perf_counter() - t0, report_files=tuple(sorted(files)), files=files)


# ---------------------------------------------------------------------------
# the case folders: records, swaps, stale folders

def _file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class CaseStore:
    """``<out>/cases/``: one folder per finished case, with its record written last."""

    def __init__(self, out_dir: str | Path, tolerances_sha256: str | None = None):
        self.out = Path(out_dir)
        self.dir = self.out / "cases"
        self.tolerances_sha256 = tolerances_sha256

    def folder(self, case_id: str) -> Path:
        """``cases/<id>``, checked to stay inside the batch folder."""
        return inside(self.out, case_dir_name(case_id))

    def load(self, case: BatchCase, outside: str = "") -> CaseResult | None:
        """The saved result of ``case`` if its key matches and its files are there, else None.

        ``outside``: the data's envelope limits the case's condition breaks, found again by the
        caller (:func:`case_outside_envelope`), never read from the record.

        A record that is not valid JSON, whose content digest does not match (edited by
        hand, :func:`rq4verify._cache.unseal`), has fields of the wrong type, or lists a
        report file that is missing or whose SHA-256 differs is treated as corrupt: the case
        is recomputed. The verdict is derived from the stored check values against the
        current tolerances (:meth:`CaseResult.judged`; the key holds the tolerances'
        digest): a stored status is never taken.
        """
        d = self.folder(case.case_id)
        try:
            rec = unseal(json.loads((d / CASE_RECORD).read_text(encoding="utf-8")))
            if rec is None or rec.get("key") != case_key(case, tolerances_sha256=self.tolerances_sha256):
                return None
            status, reason, wall, digests = rec["status"], rec["reason"], rec["wall_time_s"], rec["report_sha256"]
            if (not isinstance(status, str) or not isinstance(reason, str) or isinstance(wall, bool)
                    or not isinstance(wall, (int, float)) or not isinstance(digests, dict)):
                return None
            checks = [CaseCheck.from_record(c) for c in rec["checks"]]
            for f, sha in digests.items():
                if not isinstance(sha, str) or _file_sha256(inside(d, f)) != sha:
                    return None
        except (OSError, ValueError, KeyError, TypeError, InputError, RecursionError):
            return None
        if not checks and status not in UNCHECKED_STATUSES:
            return None                      # a verdict without checks is not taken
        res = CaseResult.judged(case, checks, status=status, reason=reason, outside=outside,
                                wall_time_s=float(wall), report_files=tuple(sorted(digests)), reused=True)
        return res if res.cacheable else None

    def save(self, res: CaseResult) -> Path:
        """Write the case's folder beside its place, then swap it in (its old folder goes whole,
        :func:`rq4verify._io.replace_folder`).

        The record goes in last: a folder without one (a killed swap) is not reused.
        """
        record = seal(to_jsonable({**res.to_dict(), "checks": [c.to_record() for c in res.checks],
                                   "report_sha256": {rel: hashlib.sha256(data).hexdigest()
                                                     for rel, data in res.files.items()},
                                   "key": case_key(res.case, tolerances_sha256=self.tolerances_sha256),
                                   "schema": CASE_SCHEMA}))

        def fill(staging: Path) -> None:
            with OutputSet(staging, manifest=False) as files:
                for rel, data in res.files.items():
                    files.write_bytes(rel, data)
            with OutputSet(staging, manifest=False) as files:
                files.write_text(CASE_RECORD, json_text(record, indent=1))
        return replace_folder(self.out, case_dir_name(res.case.case_id), fill)

    def remove_others(self, keep_ids) -> list[str]:
        """Remove the case folders of an earlier configuration that this one does not list;
        returns the names removed.

        Only folders this tool wrote go: those holding a case record (``case.json``, the
        folder's own list of its files); anything else in ``cases/`` stays. (Staging
        folders of killed swaps went when the batch took its folder.)
        """
        keep = set(keep_ids)
        removed = []
        if not os.path.isdir(inside(self.out, "cases")):
            return removed
        for d in sorted(inside(self.out, "cases").iterdir()):
            if d.name in keep or d.is_symlink() or not d.is_dir() or not _is_case_record(d / CASE_RECORD):
                continue
            shutil.rmtree(inside(self.out, d), ignore_errors=True)
            removed.append(d.name)
        return removed


def _is_case_record(p: Path) -> bool:
    """Whether ``p`` is a case record this tool wrote (a JSON object with its key and schema)."""
    try:
        rec = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(rec, dict) and isinstance(rec.get("key"), str) and "schema" in rec


def _row(res: CaseResult | None) -> CaseResult | None:
    return None if res is None else res.row()


@dataclass(frozen=True, eq=False)
class BatchResult:
    """A finished batch: the results in configuration order.

    Parameters
    ----------
    config : BatchConfig
        The configuration run.
    results : tuple of CaseResult
        One per case, in configuration order.
    executor : ExecutorSpec
        Where the cases ran.
    wall_time_s : float
        Wall time of the batch [s].
    n_reused : int
        Cases reused from an earlier run of the same folder.
    tolerances : Tolerances or None
        The tolerances every case used.
    n_verified : int
        Reused cases computed again to check them (``--verify-reused``).
    verification_failures : tuple of str
        The reused cases whose recomputation differed from their record (each fails the
        batch).
    """

    config: BatchConfig
    results: tuple
    executor: ExecutorSpec
    wall_time_s: float
    n_reused: int = 0
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)
    n_verified: int = 0
    verification_failures: tuple = ()

    @property
    def passed(self) -> bool:
        """Every case passed, and every reused case computed again (``--verify-reused``) came
        out the same."""
        return all(r.passed for r in self.results) and not self.verification_failures

    @property
    def verdict(self) -> Verdict:
        """The cases as a verdict: passed; failed, no_trim and error failed; not judged and outside
        the data's envelope not judged; a reused case whose recomputation differed
        (``--verify-reused``) counts as one more failure."""
        c = self.counts()
        return Verdict(c["passed"], c["failed"] + c["no_trim"] + c["error"] + len(self.verification_failures),
                       sum(c[s] for s in UNJUDGED_CASE_STATUSES))

    def counts(self) -> dict:
        """How many cases ended in each status.

        Returns
        -------
        dict
            ``{status: count}`` over :data:`CASE_STATUSES` (``passed``, ``failed``,
            ``no_trim``, ``error``, ...).
        """
        out = {s: 0 for s in CASE_STATUSES}
        for r in self.results:
            out[r.status] += 1
        return out

    def to_pandas(self, timing: bool = True) -> pd.DataFrame:
        """The summary table (:func:`batch_table`).

        Parameters
        ----------
        timing : bool
            Keep the ``wall_time_s`` column (False: the table is the same whichever executor
            ran the batch).

        Returns
        -------
        pandas.DataFrame
            One row per case: id, condition, input set, amplitude, checks, verdict, worst
            check, time.
        """
        return batch_table(self.results, timing=timing)

    def to_dataframe(self, timing: bool = True) -> pd.DataFrame:
        """The summary table.

        Parameters
        ----------
        timing : bool
            Keep the ``wall_time_s`` column.

        Returns
        -------
        pandas.DataFrame
            One row a case (:meth:`to_pandas`).
        """
        return self.to_pandas(timing=timing)

    def _repr_html_(self) -> str:
        cols = ["case_id", "condition", "status", "n_checks", "n_failed", "worst_check", "worst_value",
                "worst_tolerance", "worst_unit"]
        order = {"error": 0, "failed": 1, "no_trim": 2}
        rows = sorted(self.to_pandas(timing=False)[cols].to_dict("records"),
                      key=lambda r: order.get(r["status"], 9))
        return result_html(f"rq4-verify batch: {len(self.results)} cases of {self.config.path}", self.verdict,
                           [("Cases (worst first) and their worst checks", html_table(rows, cols))])

    def to_dict(self) -> dict:
        """The batch as plain data: the document of ``batch.json``.

        Returns
        -------
        dict
            Configuration path, verdict and counts, executor, wall time, reused cases, the
            package version, the tolerances' provenance and every case.
        """
        return {"config": self.config.path, "passed": self.passed, "counts": self.counts(),
                "verdict": self.verdict.to_dict(),
                "executor": self.executor.to_dict(), "wall_time_s": self.wall_time_s,
                "n_reused": self.n_reused, "n_verified": self.n_verified,
                "verification_failures": list(self.verification_failures), "version": package_version(),
                "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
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
              quiet: bool = True, verify_reused: int = 0) -> BatchResult:
    """Run every case not already done; write each case's report folder as it completes.

    Each case's files are written as it arrives and only its summary row is kept
    (:meth:`CaseResult.row`): the command's memory does not grow with the number of cases.

    Parameters
    ----------
    config : BatchConfig
        The cases (:func:`load_batch_config`).
    out_dir : path
        Batch folder: ``cases/<id>/`` per case (:func:`rq4verify.compare.report.batch_report.write_batch`
        writes the table). Locked while the batch runs (:func:`rq4verify._io.output_folder`).
        Cases whose record matches (same data file, settings, version and tolerances) are
        reused, their verdicts derived again from their check values; case folders the
        configuration does not list are removed.
    tolerances : Tolerances, optional
        Every case's tolerances (default: the packaged ones); part of every case's key.
    report : callable, optional
        ``report(result, folder)`` writes a case's report folder in the worker that ran it
        (:func:`rq4verify.compare.report.run_report.write_report`, what ``rq4-verify batch``
        passes; module level, it is pickled by name); None: no case folder files.
    executor : ExecutorSpec, optional
        Where the cases run (default: this process); the results do not depend on it.
    quiet : bool
        No progress bar.
    verify_reused : int
        Compute this many reused cases, drawn at random (:func:`rq4verify._cache.sample`),
        again and fail the batch if one differs from its record (the recomputed case is kept).

    Returns
    -------
    BatchResult
        Every case's result, in configuration order; :func:`write_batch
        <rq4verify.compare.report.batch_report.write_batch>` writes the table.
    """
    tol = tolerances or default_tolerances()
    executor = executor or ExecutorSpec()
    # locked; a folder with another command's results is refused, a killed batch's temporaries go
    with output_folder(out_dir, command="batch") as out:
        store = CaseStore(out, tol.sha256)
        sources = {(s.label, s.sha256): s for s in config.aircraft.values()}
        t0 = time.perf_counter()
        src = [sources[(c.aircraft_label, c.aircraft_sha256)] for c in config.cases]
        aircraft = [None if s.aircraft is None else s.aircraft.with_derivative_frame(c.derivative_frame)
                    for s, c in zip(src, config.cases)]

        def load(i: int) -> CaseResult | None:   # the envelope found again, never read from the record
            return store.load(config.cases[i], outside=case_outside_envelope(aircraft[i], config.cases[i]))
        results: list = [_row(load(i)) for i in range(len(config.cases))]   # the summary rows only
        reused = [i for i, r in enumerate(results) if r is not None]
        checked = sample(reused, verify_reused)
        stored = {i: load(i) for i in checked}                          # with their checks, to compare
        todo = [i for i, r in enumerate(results) if r is None]
        work = todo + checked
        tasks = [CaseTask(case=config.cases[i], aircraft=aircraft[i], tolerances=tol, report=report,
                          spec=getattr(src[i], "spec", None)) for i in work]
        failures = []

        def save(j, res: CaseResult) -> CaseResult:
            before = stored.pop(work[j], None)
            # a reused case computed again: the same?
            if before is not None and (note := recomputation_difference(res.case.case_id, "case", before, res)):
                failures.append(note)
            store.save(res)
            return res.row()                                # on disk now: keep the summary row

        computed = run_tasks(run_case, tasks, executor, on_result=save, desc="rq4-verify batch",
                             quiet=quiet)
        for i, res in zip(work, computed):
            results[i] = res
        store.remove_others(c.case_id for c in config.cases)
        return BatchResult(config=config, results=tuple(results), executor=executor,
                           wall_time_s=time.perf_counter() - t0, n_reused=len(reused),
                           n_verified=len(checked), verification_failures=tuple(failures), tolerances=tol)
