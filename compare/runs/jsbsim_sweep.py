"""A trim sweep of a JSBSim model (``rq4-verify sweep --aircraft jsbsim:NAME``): at every point of an
altitude x speed grid, the model trimmed with its own controls, its derivatives extracted and its
linear model compared with JSBSim's FGLinearization mode by mode.

One shape, as every job: plan (the grid) -> compute (each point, :func:`compute_jsbsim_point`, in
worker processes or on Dask) -> judge (:func:`~rq4verify.compare.verdicts.modes.jsbsim_linearization_checks`,
the checks of ``run --aircraft jsbsim:NAME``'s first stage) -> result (:class:`JsbsimSweepResult`).

Where the data-file sweep compares the analytic model of a data file with the JSBSim model written
from it, a JSBSim model has no data file: its linear model *is* the extraction, and what a grid
shows is where the extraction stops agreeing with JSBSim's own linearization (an FCS with state,
an engine state, a table edge) and how the modes move over the envelope. A point that does not
trim keeps FGTrim's reason (``no_trim``); it counts neither way, as in the data-file sweep: a
JSBSim model's envelope is where it trims. The points are not cached (each takes 0.2-1 s).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

from rq4verify._display import html_table, result_html
from rq4verify.errors import InputError, Rq4VerifyError, TrimError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.vocabulary import MODE_QUANTITIES, MODES

from ..flying.executor import ExecutorSpec, run_tasks
from ..jsbsim_linearization import compare_jsbsim_linearization
from ..verdicts.checks import Verdict, check_margin
from ..verdicts.modes import jsbsim_linearization_checks
from ..verdicts.tolerances import Tolerances
from .ranges import MAX_POINTS

__all__ = ["JsbsimSweepPoint", "JsbsimSweepResult", "JsbsimPointTask", "compute_jsbsim_point", "jsbsim_sweep",
           "MODEL_SIDES"]

#: The linear models whose modes each point records: the extraction with the FCS's instantaneous
#: feedback (compared), JSBSim's FGLinearization, and the bare airframe (surfaces held).
MODEL_SIDES = ("extraction", "fglinearization", "extraction_bare")
#: Point statuses, as the data-file sweep's where they mean the same.
STATUSES = ("validated", "mismatch", "not_judged", "no_trim", "error")


@dataclass(frozen=True)
class JsbsimPointTask:
    """One grid point to compute (pickled to the worker)."""

    spec: object
    altitude_m: float
    speed_kt: float
    tolerances: Tolerances


@dataclass(frozen=True)
class JsbsimSweepPoint:
    """One grid point.

    Attributes
    ----------
    altitude_m, speed_kt : float
        Geometric altitude [m], true airspeed [kt].
    status : str
        ``validated`` (every check passes), ``mismatch`` (one fails), ``not_judged``, ``no_trim``
        (FGTrim's reason in ``reason``) or ``error``.
    reason : str
        The failed and not-judged checks, or why there is no trim.
    cause : str
        A trim failure in a few words (FGTrim's, a control at its limit, an engine not running).
    alpha_deg, theta_deg, throttle : float or None
        The trim [deg, deg, -].
    modes : dict
        ``{side: {mode: {quantity: value}}}`` for each of :data:`MODEL_SIDES`, the quantities of
        :data:`rq4verify.vocabulary.MODE_QUANTITIES` (rad/s, -, s).
    worst_check : str
    n_checks, n_failed, n_not_judged : int
    fcs_class : str
        ``pure-gain FCS`` or the FCS with state (its tolerance class).
    wall_time_s : float
    """

    altitude_m: float
    speed_kt: float
    status: str
    reason: str = ""
    cause: str = ""
    alpha_deg: float | None = None
    theta_deg: float | None = None
    throttle: float | None = None
    modes: dict = field(default_factory=dict)
    worst_check: str = ""
    n_checks: int = 0
    n_failed: int = 0
    n_not_judged: int = 0
    fcs_class: str = ""
    wall_time_s: float = field(default=0.0, compare=False)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _mode_values(modes) -> dict:
    out = {}
    for m in MODES:
        mode = getattr(modes, m, None)
        out[m] = {} if mode is None else {q: getattr(mode, q) for q in MODE_QUANTITIES[m]}
    return out


def compute_jsbsim_point(task: JsbsimPointTask) -> JsbsimSweepPoint:
    """Trim, extract, linearize and judge one point (module level: it runs in worker processes);
    every error of the point becomes its reason (an internal one says so)."""
    # JSBSim side: loading, trimming, extracting, FGLinearization
    from rq4verify.nonlinear.extract import extract_derivatives
    from rq4verify.nonlinear.jsbsim_linearization import fglinearization
    from rq4verify.nonlinear.jsbsim_model import load_jsbsim_aircraft, trim_jsbsim

    t0 = time.perf_counter()
    base = dict(altitude_m=task.altitude_m, speed_kt=task.speed_kt)

    def point(**kw) -> JsbsimSweepPoint:
        kw["reason"] = " ".join(kw.get("reason", "").split())
        return JsbsimSweepPoint(**base, wall_time_s=time.perf_counter() - t0, **kw)

    tol = task.tolerances
    try:
        condition = FlightCondition.from_isa(task.altitude_m, task.speed_kt)
        with load_jsbsim_aircraft(task.spec) as model:
            try:
                trim = trim_jsbsim(model, condition)
            except TrimError as exc:
                return point(status="no_trim", reason=str(exc), cause=getattr(exc, "cause", "no trim"))
            ext = extract_derivatives(model, trim)
            lin = fglinearization(model)
            cmp = compare_jsbsim_linearization(model, trim, ext, lin,
                                               mode_tolerances=tol.jsbsim_linearization.mode_tolerances(False))
        checks = jsbsim_linearization_checks(cmp, tol)
        verdict = Verdict.of(checks)
        judged = [c for c in checks if c.status != "not_judged"]
        worst = max(judged or checks, key=check_margin) if checks else None
        status = "mismatch" if verdict.n_failed else "not_judged" if verdict.n_not_judged else "validated"
        return point(status=status, reason="; ".join(c.describe(note=False) for c in checks if c.status != "passed"),
                     alpha_deg=trim.alpha_deg, theta_deg=math.degrees(trim.theta_rad), throttle=trim.throttle,
                     modes={s: _mode_values(cmp.modes[s]) for s in MODEL_SIDES if s in cmp.modes},
                     worst_check="" if worst is None else worst.name, n_checks=verdict.n_checks,
                     n_failed=verdict.n_failed, n_not_judged=verdict.n_not_judged, fcs_class=cmp.tolerance_class)
    except Rq4VerifyError as exc:
        return point(status="error", reason=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 - one bad point must not stop the sweep
        return point(status="error", reason=f"internal error: {type(exc).__name__}: {exc}")


@dataclass(frozen=True, eq=False)
class JsbsimSweepResult:
    """A finished sweep of a JSBSim model.

    Attributes
    ----------
    model : str
        ``jsbsim:NAME`` (and its root).
    altitudes_m, speeds_kt : tuple of float
        The grid axes [m], [kt].
    points : tuple of JsbsimSweepPoint
        Altitude-major, speed-minor.
    executor : ExecutorSpec
    wall_time_s : float
    tolerances : Tolerances
    """

    model: str
    altitudes_m: tuple
    speeds_kt: tuple
    points: tuple
    executor: ExecutorSpec = field(default_factory=ExecutorSpec)
    wall_time_s: float = 0.0
    tolerances: object = None

    def counts(self) -> dict:
        """``{status: number of points}``."""
        out = {s: 0 for s in STATUSES}
        for p in self.points:
            out[p.status] += 1
        return out

    @property
    def verdict(self) -> Verdict:
        """validated passed; mismatch and error failed; not_judged not judged; no_trim not counted
        (the model's envelope is where it trims), as the data-file sweep counts its points."""
        c = self.counts()
        return Verdict(c["validated"], c["mismatch"] + c["error"], c["not_judged"])

    @property
    def passed(self) -> bool:
        return self.verdict.passed

    def to_pandas(self):
        """One row per point (``sweep.csv``): the grid, status, trim [deg, -], per side of
        :data:`MODEL_SIDES` every mode's quantities (``extraction_short_period_wn_rad_s``, ...),
        the checks and the reason."""
        import pandas as pd   # here: the workers start before this process needs pandas

        rows = []
        for p in self.points:
            row = {"altitude_m": p.altitude_m, "speed_kt": p.speed_kt, "status": p.status,
                   "alpha_deg": p.alpha_deg, "theta_deg": p.theta_deg, "throttle": p.throttle}
            for side in MODEL_SIDES:
                for m in MODES:
                    for q in MODE_QUANTITIES[m]:
                        row[f"{side}_{m}_{q}"] = p.modes.get(side, {}).get(m, {}).get(q)
            row.update(fcs_class=p.fcs_class, worst_check=p.worst_check, n_checks=p.n_checks,
                       n_failed=p.n_failed, n_not_judged=p.n_not_judged, cause=p.cause, reason=p.reason)
            rows.append(row)
        return pd.DataFrame(rows)

    def to_dataframe(self):
        """The sweep table (:meth:`to_pandas`)."""
        return self.to_pandas()

    def to_dict(self) -> dict:
        """The sweep as plain data (``sweep.json``): the model, the grid, the counts, the verdict, the
        points, the executor, the wall time and the tolerances' provenance."""
        return {"aircraft": self.model, "altitudes_m": list(self.altitudes_m), "speeds_kt": list(self.speeds_kt),
                "counts": self.counts(), "passed": self.passed, "verdict": self.verdict.to_dict(),
                "n_points": len(self.points), "points": [p.to_dict() for p in self.points],
                "executor": self.executor.to_dict(), "wall_time_s": self.wall_time_s,
                "tolerances": None if self.tolerances is None else self.tolerances.provenance()}

    def _repr_html_(self) -> str:
        cols = ["altitude_m", "speed_kt", "status", "alpha_deg", "worst_check", "reason"]
        order = {"error": 0, "mismatch": 1, "not_judged": 2, "validated": 3, "no_trim": 4}
        rows = sorted((p.to_dict() for p in self.points), key=lambda r: order.get(r["status"], 9))
        return result_html(f"rq4-verify sweep: {self.model}, {len(self.altitudes_m)} altitudes x "
                           f"{len(self.speeds_kt)} speeds", self.verdict,
                           [("Points (worst first)", html_table(rows, cols))])


def jsbsim_sweep(spec, altitudes_m, speeds_kt, *, tolerances: Tolerances, executor: ExecutorSpec | None = None,
                 quiet: bool = True) -> JsbsimSweepResult:
    """Every point of the grid (module docstring).

    Parameters
    ----------
    spec : JsbsimModelSpec
    altitudes_m, speeds_kt : sequence of float
        Geometric altitudes [m] and true airspeeds [kt] (ISA).
    tolerances : Tolerances
        ``[jsbsim_linearization]`` and ``[modes]`` of the checks.
    executor : ExecutorSpec, optional
        Where the points are computed (default: this process).
    quiet : bool
        No progress bar.

    Returns
    -------
    JsbsimSweepResult
    """
    executor = executor or ExecutorSpec()
    t0 = time.perf_counter()
    if len(altitudes_m) * len(speeds_kt) > MAX_POINTS:
        raise InputError(f"{len(altitudes_m)} x {len(speeds_kt)} points, more than {MAX_POINTS}; "
                         f"use coarser --altitude-m/--speed-kt steps")
    tasks = [JsbsimPointTask(spec, float(h), float(v), tolerances) for h in altitudes_m for v in speeds_kt]
    points = run_tasks(compute_jsbsim_point, tasks, executor, desc="rq4-verify sweep", quiet=quiet,
                       preload=("rq4verify.nonlinear.jsbsim_model", "rq4verify.nonlinear.extract",
                                "rq4verify.nonlinear.jsbsim_linearization"))
    return JsbsimSweepResult(model=spec.label, altitudes_m=tuple(altitudes_m), speeds_kt=tuple(speeds_kt),
                             points=tuple(points), executor=executor, wall_time_s=time.perf_counter() - t0,
                             tolerances=tolerances)
