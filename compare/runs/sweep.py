"""Trim sweeps: analytic and JSBSim trim, linearization and modes over an altitude x speed grid.

At every grid point (geometric altitude [m], true airspeed [kt], ISA):

1. the analytic level trim and modes (:func:`rq4verify.linear.model.build_linear_model`);
2. the JSBSim trim and our central-difference linearization of it
   (:func:`rq4verify.nonlinear.linearize.linearize`, a fresh FGFDMExec in a fresh
   temporary directory) and its modes;
3. the agreement: :func:`rq4verify.compare.verdicts.modes.mode_checks` and the trim checks of
   the main job (the same rules and tolerances as ``rq4-verify run``).

A point that does not trim is a result too (``status="no_trim"``, with the
:class:`~rq4verify.linear.errors.TrimError` text of each side); the sweep goes on.
Every point is saved as soon as it is computed, so sweeps are resumable
(:mod:`rq4verify.compare.runs.points`).

Compute and draw apart: :func:`run_sweep` returns a :class:`SweepResult`;
:func:`rq4verify.compare.report.sweep_report.write_sweep` writes ``sweep.csv``,
``sweep.json``, ``sweep.html`` and the figures.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rq4verify._cache import recomputation_difference, sample
from rq4verify._display import html_table, result_html
from rq4verify._io import output_folder
from rq4verify._tempdirs import TempDir
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError, Rq4VerifyError, TrimError
from rq4verify.linear.model import condition_violations
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.flying_qualities import MODES as FQ_MODES
from rq4verify.linear.flying_qualities import (DEFAULT_CATEGORY, AircraftClass, assess, check_category,
                                               resolve_class)

from rq4verify.linear.flying_qualities import criterion_inputs, model_inputs
from rq4verify.linear.model import build_linear_model

from ..flying.executor import ExecutorSpec, run_tasks
from ..linearization import compare_with_jsbsim
from ..verdicts.checks import Verdict, check_margin
from ..verdicts.modes import mode_checks, trim_checks
from ..verdicts.tolerances import Tolerances, default_tolerances
from .points import (MODE_QUANTITIES, STATUS_ERROR, STATUS_MISMATCH, STATUS_NO_TRIM, STATUS_NOT_JUDGED,
                     STATUS_OUTSIDE_ENVELOPE, STATUS_VALIDATED, STATUSES, UNJUDGED_STATUSES, ModeValues,
                     PointResult, PointStore, PointTask, TrimValues, package_version,
                     point_key)
from .ranges import MAX_POINTS
from .source import AircraftSource

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["SweepResult", "compute_point", "judge_point", "point_flying_qualities", "run_sweep", "sweep_csv",
           "sweep_table", "sweep_tasks"]


def _compared_modes(lin, aircraft, condition) -> ModeValues:
    """The analytic modes the main job compares with JSBSim's: the analytic model at JSBSim's
    trimmed state and atmosphere (:func:`rq4verify.compare.linearization.compare_with_jsbsim`)."""
    return ModeValues.from_modes(compare_with_jsbsim(aircraft, condition, lin).analytic_modes)


def judge_point(p: PointResult, aircraft: AircraftData, tol: Tolerances) -> PointResult:
    """``p`` with its verdict derived from its values against the current tolerances.

    The status, the reason (the failed and not-judged checks), the worst check, the check
    counts and the largest mode discrepancy follow from the trims and modes it holds, by the
    checks of ``rq4-verify run`` with the tolerances ``tol`` (:func:`rq4verify.compare.verdicts.modes.mode_checks`
    of the compared modes, :func:`~rq4verify.compare.verdicts.modes.trim_checks`), and whether the
    point lies outside the data's envelope from ``aircraft`` and the analytic trim's alpha
    (:func:`rq4verify.linear.model.condition_violations`): this is :func:`compute_point`'s
    verdict and every reused point's -- a stored status is never taken. A point with neither
    trim keeps its stored ``no_trim`` or ``error`` (and its reason, the trim errors); one with a
    single trim is a mismatch.

    Raises
    ------
    ValueError
        The values cannot carry the point's status (a point without trims that claims to be
        validated): the sweep computes it again.
    """
    none = dict(n_checks=0, n_failed=0, n_not_judged=0, worst_check="", max_mode_discrepancy_pct=None)
    if p.analytic_trim is None and p.jsbsim_trim is None:
        if p.status not in (STATUS_NO_TRIM, STATUS_ERROR):
            raise ValueError(f"a point without a trim cannot be {p.status!r}")
        return dataclasses.replace(p, **none)
    if p.analytic_trim is None or p.jsbsim_trim is None:
        if not p.reason.startswith("only one side trims"):
            raise ValueError("a point with one trim has the reason of the other side")
        return dataclasses.replace(p, status=STATUS_MISMATCH, **none)
    if p.compared_modes is None or p.jsbsim_modes is None:
        raise ValueError("a point with both trims holds no compared modes")
    condition = FlightCondition.from_isa(p.altitude_m, p.speed_kt)
    outside = "; ".join(condition_violations(aircraft, condition, p.analytic_trim.alpha_rad) or ())
    modes = mode_checks(p.compared_modes.as_modes(), p.jsbsim_modes.as_modes(), tol)
    checks = modes + trim_checks(p.analytic_trim, p.jsbsim_trim, tol)
    verdict = Verdict.of(checks)
    judged = [c for c in checks if c.status != "not_judged"]
    worst = max(judged or checks, key=check_margin)
    values = [c.value for c in modes if c.value is not None]
    reason = "; ".join(c.describe(note=False) for c in checks if c.status != "passed")
    status = (STATUS_MISMATCH if verdict.n_failed else STATUS_NOT_JUDGED if verdict.n_not_judged
              else STATUS_VALIDATED)
    if outside:
        status, reason = STATUS_OUTSIDE_ENVELOPE, "; ".join(
            [f"outside the data's envelope: {outside}", f"checks {verdict.counts_text()}"]
            + ([reason] if reason else []))
    return dataclasses.replace(p, status=status, reason=reason,
                               max_mode_discrepancy_pct=max(values) if values else None,
                               worst_check=worst.name, n_checks=verdict.n_checks, n_failed=verdict.n_failed,
                               n_not_judged=verdict.n_not_judged)


def _jsbsim_fq_inputs(lin, condition):
    """Flying-qualities inputs of JSBSim's linearization (its modes, n/alpha and |phi/beta|)."""
    return criterion_inputs(lin.longitudinal, lin.lateral, condition.altitude_m, condition.speed_mps,
                            lin.trim.gravity_mps2, modes=lin.modes(), source="JSBSim linearization")


#: What :func:`compute_point` imports when it runs (preloaded before workers fork).
POINT_MODULES = ("rq4verify.linear.model", "rq4verify.linear.flying_qualities",
                 "rq4verify.nonlinear.linearize", "rq4verify.compare.linearization",
                 "rq4verify.compare.verdicts.modes")


def compute_point(task: PointTask) -> PointResult:
    """Compute one grid point (module level: it runs in worker processes).

    Every :class:`~rq4verify.linear.errors.Rq4VerifyError` of the point becomes its
    ``reason``; any other exception is reported as ``internal error`` (and
    not reused by a re-run).
    """
    t0 = time.perf_counter()
    base = dict(key=task.key, altitude_m=task.altitude_m, speed_kt=task.speed_kt,
                aircraft_sha256=task.aircraft_sha256, version=task.version,
                derivative_frame=task.aircraft.derivative_frame)

    def result(**kw) -> PointResult:
        kw["reason"] = " ".join(kw.get("reason", "").split())    # one line (fsolve's text has breaks)
        return PointResult(**base, wall_time_s=time.perf_counter() - t0, **kw)

    try:
        condition = FlightCondition.from_isa(task.altitude_m, task.speed_kt)
        lm, lin, reasons = None, None, []
        try:
            lm = build_linear_model(task.aircraft, condition)
        except TrimError as exc:
            reasons.append(f"analytic: {exc}")
        try:
            from rq4verify.nonlinear.linearize import linearize   # JSBSim side: compare/ imports without JSBSim
            with TempDir("sweep") as tmp:
                lin = linearize(task.aircraft, condition, root_dir=tmp)
        except TrimError as exc:
            reasons.append(f"JSBSim: {exc}")
        sides = dict(analytic_trim=None if lm is None else TrimValues.from_trim(lm.trim),
                     jsbsim_trim=None if lin is None else TrimValues.from_trim(lin.trim),
                     analytic_modes=None if lm is None else ModeValues.from_modes(lm.modes),
                     jsbsim_modes=None if lin is None else ModeValues.from_modes(lin.modes()),
                     analytic_fq=None if lm is None else model_inputs(lm),
                     jsbsim_fq=None if lin is None else _jsbsim_fq_inputs(lin, condition))
        if lm is None and lin is None:
            return result(status=STATUS_NO_TRIM, reason="; ".join(reasons), **sides)
        if lm is None or lin is None:
            return result(status=STATUS_MISMATCH, reason="only one side trims: " + "; ".join(reasons),
                          **sides)
        # the verdict from the values, as on every reuse of the point
        return judge_point(result(status=STATUS_VALIDATED, **sides,
                                  compared_modes=_compared_modes(lin, task.aircraft, condition)),
                           task.aircraft, task.tolerances or default_tolerances())
    except Rq4VerifyError as exc:
        return result(status=STATUS_ERROR, reason=str(exc))
    except Exception as exc:  # noqa: BLE001 - one bad point must not stop the sweep
        return result(status=STATUS_ERROR, reason=f"internal error: {type(exc).__name__}: {exc}")


# ---------------------------------------------------------------------------
# the point store


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A finished sweep.

    Parameters
    ----------
    source : AircraftSource
        The data file swept.
    altitudes_m, speeds_kt : tuple of float
        The grid axes [m], [kt].
    points : tuple of PointResult
        Altitude-major, speed-minor: ``points[i * len(speeds_kt) + j]``.
    n_computed, n_reused : int
        Points computed by this run and loaded from ``points/`` (their verdicts derived
        again from their values, :func:`judge_point`).
    n_verified : int
        Reused points computed again to check them (``--verify-reused``).
    verification_failures : tuple of str
        Those whose recomputation differs from the stored point (point and fields): the
        sweep fails.
    executor : ExecutorSpec
        Where the points were computed.
    wall_time_s : float
        Wall time of this run [s].
    category : str
        MIL-F-8785C Flight Phase Category of the level columns and maps.
    sas : FixedGainSweep or None
        A SAS designed at one condition, closed with fixed gains at every point
        (:mod:`rq4verify.compare.runs.fixed_gain`; ``rq4-verify sweep --sas``): its
        ``sas_*`` columns join the table.
    tolerances : Tolerances
        Which tolerances the points' checks used and where they came from.
    """

    source: AircraftSource
    altitudes_m: tuple
    speeds_kt: tuple
    points: tuple
    n_computed: int
    n_reused: int
    n_verified: int = 0
    verification_failures: tuple = ()
    executor: ExecutorSpec = field(default_factory=ExecutorSpec)
    wall_time_s: float = 0.0
    category: str = DEFAULT_CATEGORY
    sas: object | None = None
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)

    @cached_property
    def aircraft_class(self):
        """The :class:`~rq4verify.linear.flying_qualities.AircraftClass` of the levels."""
        return resolve_class(self.source.aircraft)

    @cached_property
    def flying_qualities(self) -> dict:
        """``{"analytic" | "jsbsim": [FlyingQualities or None per point]}`` (evaluated once)."""
        return {side: point_flying_qualities(self.points, self.category, self.aircraft_class, side)
                for side in ("analytic", "jsbsim")}

    def levels(self, side: str = "analytic") -> dict:
        """The MIL-F-8785C level of every mode over the grid.

        Parameters
        ----------
        side : {"analytic", "jsbsim"}
            The modes of the analytic model or of JSBSim's linearization.

        Returns
        -------
        dict
            ``{mode: array [altitude, speed]}`` of levels (NaN: no trim, not assessed).
        """
        n_v = len(self.speeds_kt)
        out = {m: np.full((len(self.altitudes_m), n_v), np.nan) for m in FQ_MODES}
        for k, fq in enumerate(self.flying_qualities[side]):
            if fq is None:
                continue
            for mode, level in fq.levels().items():
                if level is not None:
                    out[mode][k // n_v, k % n_v] = level
        return out

    def counts(self) -> dict:
        """Number of points per status.

        Returns
        -------
        dict
            ``{status: count}`` (``validated``, ``mismatch``, ``no_trim``, ``error``, ...).
        """
        out = {s: 0 for s in STATUSES}
        for p in self.points:
            out[p.status] = out.get(p.status, 0) + 1
        return out

    @property
    def verdict(self) -> Verdict:
        """The points as a verdict: validated passed; mismatch and error failed; not judged and
        outside the data's envelope not judged; no_trim (neither side trims, they agree) not counted;
        a reused point whose recomputation differed (``--verify-reused``) counts as one more failure."""
        c = self.counts()
        return Verdict(c[STATUS_VALIDATED], c[STATUS_MISMATCH] + c[STATUS_ERROR] + len(self.verification_failures),
                       sum(c[s] for s in UNJUDGED_STATUSES))

    @property
    def passed(self) -> bool:
        """No point failed a check or errored, every trimmed point was judged, and every reused
        point computed again (``--verify-reused``) came out the same."""
        return self.verdict.passed

    def to_pandas(self) -> pd.DataFrame:
        """The sweep table (:func:`sweep_table`), with the fixed-gain SAS columns when there is one.

        Returns
        -------
        pandas.DataFrame
            One row per point: altitude [m], speed [kt], status, the trims, the modes of both
            sides, the levels, the worst check and the reason (``sweep.csv``).
        """
        df = sweep_table(self.points, self.category, self.aircraft_class, self.flying_qualities)
        return df if self.sas is None else self.sas.merge(df)

    def to_dataframe(self):
        """The sweep table.

        Returns
        -------
        pandas.DataFrame
            One row a point (:meth:`to_pandas`).
        """
        return self.to_pandas()

    def _repr_html_(self) -> str:
        df = self.to_pandas()
        cols = [c for c in ("altitude_m", "speed_kt", "status", "worst_check", "max_mode_discrepancy_pct",
                            "analytic_short_period_wn_rad_s", "jsbsim_short_period_wn_rad_s",
                            "analytic_dutch_roll_zeta", "jsbsim_dutch_roll_zeta") if c in df.columns]
        order = {"error": 0, "mismatch": 1, "not_judged": 2, "outside_data_envelope": 3}
        rows = sorted(df[cols].to_dict("records"), key=lambda r: order.get(r["status"], 9))
        return result_html(f"rq4-verify sweep: {self.source.aircraft.title}, {len(self.altitudes_m)} altitudes "
                           f"x {len(self.speeds_kt)} speeds", self.verdict,
                           [("Points (worst first) and their modes", html_table(rows, cols))])

    def to_dict(self) -> dict:
        """The sweep as plain data: the document of ``sweep.json``.

        Returns
        -------
        dict
            The source, the grid, the counts and verdict, the executor, wall time, version,
            the tolerances' provenance and the flying-qualities class (and the SAS summary).
        """
        out = self._to_dict()
        if self.sas is not None:
            out["sas"] = self.sas.summary()
        return out

    def _to_dict(self) -> dict:
        return {"aircraft": self.source.to_dict(), "altitudes_m": list(self.altitudes_m),
                "speeds_kt": list(self.speeds_kt), "counts": self.counts(), "passed": self.passed,
                "verdict": self.verdict.to_dict(),
                "n_points": len(self.points), "n_computed": self.n_computed, "n_reused": self.n_reused,
                "n_verified": self.n_verified, "verification_failures": list(self.verification_failures),
                "executor": self.executor.to_dict(), "wall_time_s": self.wall_time_s,
                "version": package_version(), "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
                "flying_qualities": {"standard": "MIL-F-8785C", "category": self.category,
                                     "class": self.aircraft_class.to_dict()}}


def point_flying_qualities(points, category: str, aircraft_class, side: str = "analytic") -> list:
    """The :class:`~rq4verify.linear.flying_qualities.FlyingQualities` of each point (None: no inputs)."""
    out = []
    for p in points:
        inp = getattr(p, f"{side}_fq")
        out.append(None if inp is None else assess(inp, aircraft_class, category))
    return out


def sweep_table(points, category: str = DEFAULT_CATEGORY, aircraft_class=None,
                flying_qualities: dict | None = None) -> pd.DataFrame:
    """One row per point; angles in degrees (the table is an output edge).

    Columns: altitude_m, speed_kt, status, passed, then ``analytic_*`` and
    ``jsbsim_*`` of alpha_deg, elevator_deg, throttle and every quantity of
    :data:`MODE_QUANTITIES`, then the MIL-F-8785C levels (``fq_category``,
    ``fq_class``, ``analytic_<mode>_level`` and ``jsbsim_<mode>_level`` for every mode of
    :data:`~rq4verify.linear.flying_qualities.MODES`, 4 = worse than Level 3, blank = not
    assessed; ``analytic_n_alpha_g_per_rad``, ``analytic_cap_per_g_s2``,
    ``analytic_dutch_roll_zeta_wn_rad_s``), then max_mode_discrepancy_pct, worst_check,
    n_checks, n_failed, n_not_judged, reason and key. No wall time: the table of a sweep
    is the same whoever computed it. ``aircraft_class`` defaults to Class II-L;
    ``flying_qualities`` (``{side: [FlyingQualities or None]}``, as
    :attr:`SweepResult.flying_qualities`) is evaluated when not given.
    """
    cls = aircraft_class or AircraftClass("II-L", "default", "")
    fqs = flying_qualities or {side: point_flying_qualities(points, category, cls, side)
                               for side in ("analytic", "jsbsim")}
    rows = []
    for k, p in enumerate(points):
        row = {"altitude_m": p.altitude_m, "speed_kt": p.speed_kt, "status": p.status,
               "passed": p.passed}
        for side, trim in (("analytic", p.analytic_trim), ("jsbsim", p.jsbsim_trim)):
            row[f"{side}_alpha_deg"] = None if trim is None else trim.alpha_deg
            row[f"{side}_elevator_deg"] = None if trim is None else trim.elevator_deg
            row[f"{side}_throttle"] = None if trim is None else trim.throttle
        for mode, quantity in MODE_QUANTITIES:
            for side, modes in (("analytic", p.analytic_modes), ("jsbsim", p.jsbsim_modes)):
                row[f"{side}_{mode}_{quantity}"] = (None if modes is None
                                                    else getattr(modes, f"{mode}_{quantity}"))
        row.update(fq_category=category, fq_class=cls.name)
        for side in ("analytic", "jsbsim"):
            fq = fqs[side][k]
            for mode in FQ_MODES:
                row[f"{side}_{mode}_level"] = None if fq is None else fq.mode(mode).level
        inp = p.analytic_fq
        row["analytic_n_alpha_g_per_rad"] = None if inp is None else inp.n_alpha_g_per_rad
        row["analytic_cap_per_g_s2"] = None if inp is None else inp.cap_per_g_s2
        row["analytic_dutch_roll_zeta_wn_rad_s"] = (
            None if inp is None or inp.dutch_roll_zeta is None
            else inp.dutch_roll_zeta * inp.dutch_roll_wn_rad_s)
        row.update(max_mode_discrepancy_pct=p.max_mode_discrepancy_pct, worst_check=p.worst_check,
                   n_checks=p.n_checks, n_failed=p.n_failed, n_not_judged=p.n_not_judged,
                   reason=p.reason, key=p.key)
        rows.append(row)
    import pandas as pd   # here: the sweep's workers start before this process needs pandas

    df = pd.DataFrame(rows)
    for col in df.columns:
        if col.endswith("_level"):
            df[col] = df[col].astype("Int64")   # nullable integer: blank where not assessed
        elif col.startswith(("analytic_", "jsbsim_")) or col == "max_mode_discrepancy_pct":
            df[col] = df[col].astype(float)
    return df


def sweep_tasks(source: AircraftSource, altitudes_m, speeds_kt, tol: Tolerances) -> list[PointTask]:
    """The grid's tasks, altitude-major (the table's order), judged with ``tol``."""
    version = package_version()
    if len(altitudes_m) * len(speeds_kt) > MAX_POINTS:
        raise InputError(f"{len(altitudes_m)} x {len(speeds_kt)} points, more than {MAX_POINTS}; "
                         f"use coarser --altitude-m/--speed-kt steps")
    return [PointTask(aircraft=source.aircraft, aircraft_sha256=source.sha256, altitude_m=h,
                      speed_kt=v, key=point_key(source.sha256, h, v, version,
                                                source.aircraft.derivative_frame, tol.sha256),
                      version=version, tolerances=tol)
            for h in altitudes_m for v in speeds_kt]


def _judged(res: PointResult | None, aircraft: AircraftData, tol: Tolerances) -> PointResult | None:
    """A loaded point with its verdict derived again (:func:`judge_point`); None if it cannot be."""
    if res is None:
        return None
    try:
        return judge_point(res, aircraft, tol)
    except ValueError:
        return None


def run_sweep(source: AircraftSource, altitudes_m, speeds_kt, out_dir: str | Path, *,
              tolerances: Tolerances | None = None, executor: ExecutorSpec | None = None, quiet: bool = True,
              category: str = DEFAULT_CATEGORY, import_meanwhile: tuple[str, ...] = (),
              verify_reused: int = 0) -> SweepResult:
    """Compute (or load) every point of the grid, saving each as it completes.

    Parameters
    ----------
    source : AircraftSource
        The data file and the hash of its bytes (:meth:`AircraftSource.load`).
    altitudes_m, speeds_kt : sequence of float
        Grid axes: geometric altitude [m], true airspeed [kt].
    out_dir : path
        Sweep folder; points go to ``out_dir/points/``. Locked while the sweep
        runs (:func:`rq4verify._io.output_folder`): a second sweep into the same
        folder waits, then reuses the points.
    tolerances : Tolerances, optional
        The checks' tolerances (default: the packaged ones); part of every point's key.
    executor : ExecutorSpec, optional
        Where the points are computed (default: in this process).
    quiet : bool
        No progress bar.
    category : str
        MIL-F-8785C Flight Phase Category of the level columns (A, B, C). Not part of the
        point keys: the points store the criterion inputs, the levels are evaluated here.
    import_meanwhile : tuple of str
        Modules the caller needs afterwards (the report's), imported while local workers
        compute the points (:func:`rq4verify.compare.flying.executor.run_tasks`).
    verify_reused : int
        Compute this many reused points again, drawn at random (:func:`rq4verify._cache.sample`),
        and fail the sweep if one differs from its stored self (the recomputed point is kept).

    Returns
    -------
    SweepResult
        Every point in grid order, computed or loaded; :func:`write_sweep
        <rq4verify.compare.report.sweep_report.write_sweep>` writes the table and the maps.
    """
    tol = tolerances or default_tolerances()
    category = check_category(category)
    executor = executor or ExecutorSpec()
    t0 = time.perf_counter()
    tasks = sweep_tasks(source, tuple(altitudes_m), tuple(speeds_kt), tol)
    # one sweep at a time in a folder (another one waits here); a folder with another command's
    # results is refused, the temporaries of a killed sweep are removed
    with output_folder(out_dir, command="sweep"):
        store = PointStore(out_dir)
        # a reused point's verdict is derived again from its values (never the stored one)
        results: list = [_judged(store.load(t), source.aircraft, tol) for t in tasks]
        todo = [i for i, r in enumerate(results) if r is None]
        checked = sample([i for i, r in enumerate(results) if r is not None], verify_reused)
        work, failures = todo + checked, []

        def save(j, res):
            i = work[j]
            label = f"{res.altitude_m:g} m, {res.speed_kt:g} kt"
            # a reused point computed again: the same?
            if results[i] is not None and (note := recomputation_difference(label, "point", results[i], res)):
                failures.append(note)
            store.save(res)

        computed = run_tasks(compute_point, [tasks[i] for i in work], executor, on_result=save,
                             preload=POINT_MODULES, desc="rq4-verify sweep", quiet=quiet,
                             import_meanwhile=import_meanwhile)
        for i, res in zip(work, computed):
            results[i] = res
    return SweepResult(source=source, altitudes_m=tuple(altitudes_m), speeds_kt=tuple(speeds_kt),
                       points=tuple(results), n_computed=len(todo), n_reused=len(tasks) - len(todo),
                       n_verified=len(checked), verification_failures=tuple(failures),
                       executor=executor, wall_time_s=time.perf_counter() - t0, category=category,
                       tolerances=tol)


# ---------------------------------------------------------------------------
# output


def sweep_csv(result: SweepResult) -> str:
    """The CSV text of the sweep table (full float precision: repr round-trips)."""
    return result.to_pandas().to_csv(index=False, lineterminator="\n")
