"""Uncertainty Monte Carlo: the linear draws on an executor, and JSBSim on some of them.

:func:`run_uncertainty` splits the draws of :mod:`rq4verify.linear.uncertainty`
into tasks of :data:`CHUNK_DRAWS` and runs them through
:func:`rq4verify.compare.flying.executor.run_tasks` (this process, local processes
or a Dask cluster). Each draw's numbers depend only on (seed, draw index), and
the tasks come back in task order, so the draws table is the same whichever
executor and however many workers ran it.

With ``jsbsim=K`` the first K drawn aircraft are each written as a JSBSim
aircraft in their own temporary directory, trimmed and linearized in JSBSim
(:func:`rq4verify.compare.linearization.compare_linearization`, the checks of
``rq4-verify linearize`` with the ``[linearization] mode_rtol`` tolerances of
``compare/data/tolerances.toml``), also through the executor: the agreement of
the analytic model and JSBSim must hold on every drawn aircraft, not only on
the nominal one.

Compute and draw apart: :func:`run_uncertainty` returns an
:class:`UncertaintyResult`; :func:`rq4verify.compare.report.uncertainty_report.write_uncertainty`
writes the CSV, the JSON summary and the figures.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field

import pandas as pd

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError, Rq4VerifyError, TrimError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.flying_qualities import DEFAULT_CATEGORY, check_category, resolve_class
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.uncertainty import (MAX_SAMPLES, DrawTask, SpreadModel, UncertaintySummary,
                                          drawn_aircraft, evaluate_draws, summarize)

from ..flying.executor import ExecutorSpec, run_tasks
from ..linearization import compare_modes, compare_with_jsbsim
from ..verdicts.modes import mode_checks
from ..verdicts.tolerances import Tolerances, default_tolerances

__all__ = ["CHUNK_DRAWS", "JsbsimDrawTask", "JsbsimDraw", "UncertaintyResult", "compute_jsbsim_draw",
           "run_uncertainty", "draw_tasks"]

#: Draws per task: ~0.1 s of work, so that a task outweighs its pickling and scheduling, and
#: 2000 draws make 20 tasks to balance over the workers. The draws do not depend on it.
CHUNK_DRAWS = 100
STATUS_VALIDATED, STATUS_MISMATCH, STATUS_NO_TRIM, STATUS_ERROR = "validated", "mismatch", "no_trim", "error"


def draw_tasks(aircraft: AircraftData, condition: FlightCondition, samples: int, spread: SpreadModel,
               seed: int, category: str = DEFAULT_CATEGORY, chunk: int = CHUNK_DRAWS) -> list[DrawTask]:
    """The linear draws 0 .. samples - 1 in tasks of ``chunk``."""
    cls = resolve_class(aircraft)
    return [DrawTask(aircraft=aircraft, condition=condition, spread=spread, seed=seed, start=a,
                     stop=min(samples, a + chunk), category=category, aircraft_class=cls)
            for a in range(0, samples, chunk)]


@dataclass(frozen=True)
class JsbsimDrawTask:
    """One drawn aircraft to check in JSBSim (picklable)."""

    aircraft: AircraftData
    condition: FlightCondition
    draw: int
    tolerances: Tolerances | None = None


@dataclass(frozen=True)
class JsbsimDraw:
    """The analytic model against JSBSim's linearization of one drawn aircraft.

    Attributes
    ----------
    draw : int
    status : str
        ``validated`` (every mode within tolerance), ``mismatch`` (one is not, or only one
        side trims), ``no_trim`` (neither side trims) or ``error``.
    reason : str
    modes : tuple of ModeDifference
        :func:`rq4verify.compare.linearization.compare_modes` rows (analytic at JSBSim's
        trimmed state, JSBSim, relative difference), in the order of ``[linearization] mode_rtol``.
    rtol : tuple of float
        The relative tolerance of each row (``[linearization] mode_rtol``).
    checks : tuple of Check
        Their verdicts (:func:`rq4verify.compare.verdicts.modes.mode_checks`), one per row.
    wall_time_s : float
    """

    draw: int
    status: str
    reason: str = ""
    modes: tuple = ()
    rtol: tuple = ()
    checks: tuple = ()
    wall_time_s: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status == STATUS_VALIDATED

    def rows(self) -> list[tuple]:
        """``[(ModeDifference, relative tolerance, passed)]``, one per modal quantity."""
        return [(m, r, c.passed) for m, r, c in zip(self.modes, self.rtol, self.checks)]

    def worst(self):
        """(ModeDifference, rtol) nearest its tolerance (largest |rel_diff| / rtol), or None."""
        rows = [(m, r) for m, r, _ in self.rows() if m.rel_diff is not None]
        return max(rows, key=lambda mr: abs(mr[0].rel_diff) / mr[1]) if rows else None

    def to_dict(self) -> dict:
        w = self.worst()
        return {"draw": self.draw, "status": self.status, "reason": self.reason,
                "modes": [{**m.to_dict(), "rtol": r, "ok": ok} for m, r, ok in self.rows()],
                "worst": None if w is None else {"mode": w[0].mode, "quantity": w[0].quantity,
                                                 "rel_diff": w[0].rel_diff, "rtol": w[1]},
                "wall_time_s": self.wall_time_s}


def compute_jsbsim_draw(task: JsbsimDrawTask) -> JsbsimDraw:
    """Write, trim and linearize one drawn aircraft in JSBSim and compare (module level: workers).

    Errors of the draw become its status; an unexpected exception is ``error`` with its text.
    """
    from rq4verify.nonlinear.linearize import linearize   # JSBSim side: compare/ imports without JSBSim

    t0 = time.perf_counter()
    tol = task.tolerances or default_tolerances()

    def result(status, reason="", modes=(), checks=()):
        return JsbsimDraw(draw=task.draw, status=status, reason=" ".join(reason.split()), modes=tuple(modes),
                          rtol=tuple(tol.linearization.mode_rtol[m.mode, m.quantity] for m in modes),
                          checks=tuple(checks), wall_time_s=time.perf_counter() - t0)

    try:
        try:
            with tempfile.TemporaryDirectory(prefix="rq4verify-mc-") as tmp:
                lin = linearize(task.aircraft, task.condition, root_dir=tmp)
        except TrimError as exc:
            try:
                build_linear_model(task.aircraft, task.condition)
            except TrimError as exc_a:
                return result(STATUS_NO_TRIM, f"JSBSim: {exc}; analytic: {exc_a}")
            return result(STATUS_MISMATCH, f"only the analytic model trims; JSBSim: {exc}")
        try:
            cmp = compare_with_jsbsim(task.aircraft, task.condition, lin)
        except TrimError as exc:
            return result(STATUS_MISMATCH, f"only JSBSim trims; analytic: {exc}")
        diffs = compare_modes(cmp.analytic_modes, cmp.jsbsim_modes, list(tol.linearization.mode_rtol))
        checks = mode_checks(cmp.analytic_modes, cmp.jsbsim_modes, tol)
        failed = [(m, c) for m, c in zip(diffs, checks) if not c.passed]
        reason = "; ".join(f"{m.mode} {m.quantity} {'-' if m.rel_diff is None else f'{m.rel_diff:+.3g}'} "
                           f"(tolerance {tol.linearization.mode_rtol[m.mode, m.quantity]:g})" for m, c in failed)
        return result(STATUS_MISMATCH if failed else STATUS_VALIDATED, reason, diffs, checks)
    except Rq4VerifyError as exc:
        return result(STATUS_ERROR, str(exc))
    except Exception as exc:  # noqa: BLE001 - one bad draw must not stop the others
        return result(STATUS_ERROR, f"internal error: {type(exc).__name__}: {exc}")


@dataclass(frozen=True, eq=False)
class UncertaintyResult:
    """A finished Monte Carlo.

    Parameters
    ----------
    aircraft : AircraftData
        The nominal aircraft.
    condition : FlightCondition
        Where every draw is trimmed and linearized.
    spread : SpreadModel
        How the derivatives were drawn.
    seed, samples : int
        The random seed and the number of draws.
    category : str
        MIL-F-8785C Flight Phase Category of the levels.
    draws : pandas.DataFrame
        One row per draw in draw order (:func:`rq4verify.linear.uncertainty.evaluate_draws`).
    summary : UncertaintySummary
        Per mode, the spread of its values and levels over the draws.
    nominal : LinearModel
        The model of the nominal data.
    jsbsim : tuple of JsbsimDraw
        The first K draws checked in JSBSim (empty without ``jsbsim``).
    executor : ExecutorSpec
        Where the draws were computed.
    wall_time_s, jsbsim_wall_time_s : float
        Wall time of the linear draws and of the JSBSim draws [s].
    tolerances : Tolerances or None
        The tolerances the JSBSim draws were judged with.
    """

    aircraft: AircraftData
    condition: FlightCondition
    spread: SpreadModel
    seed: int
    samples: int
    category: str
    draws: pd.DataFrame
    summary: UncertaintySummary
    nominal: object
    jsbsim: tuple = ()
    executor: ExecutorSpec = field(default_factory=ExecutorSpec)
    wall_time_s: float = 0.0
    jsbsim_wall_time_s: float = 0.0
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)

    @property
    def passed(self) -> bool:
        """Every JSBSim draw agrees with its analytic model (True when none was asked for)."""
        return all(j.ok for j in self.jsbsim)

    def jsbsim_counts(self) -> dict:
        """How many JSBSim draws ended in each status.

        Returns
        -------
        dict
            ``{status: count}``: ``validated``, ``mismatch``, ``no_trim``, ``error``.
        """
        out = {s: 0 for s in (STATUS_VALIDATED, STATUS_MISMATCH, STATUS_NO_TRIM, STATUS_ERROR)}
        for j in self.jsbsim:
            out[j.status] = out.get(j.status, 0) + 1
        return out

    def jsbsim_worst(self) -> list[dict]:
        """The worst JSBSim draw of each modal quantity.

        Returns
        -------
        list of dict
            Per (mode, quantity): ``mode``, ``quantity``, ``rel_diff`` (the largest abs
            relative difference over the JSBSim draws [-]), ``rtol`` and ``draw``.
        """
        worst: dict = {}
        for j in self.jsbsim:
            for m, rtol, _ in j.rows():
                if m.rel_diff is None:
                    continue
                k = (m.mode, m.quantity)
                if k not in worst or abs(m.rel_diff) > abs(worst[k]["rel_diff"]):
                    worst[k] = {"mode": m.mode, "quantity": m.quantity, "rel_diff": m.rel_diff,
                                "rtol": rtol, "draw": j.draw}
        return list(worst.values())

    def to_dict(self) -> dict:
        """The Monte Carlo as plain data: the document of ``uncertainty.json``.

        Returns
        -------
        dict
            The summary, the JSBSim draws (counts, worst, results, wall time), the tolerances'
            provenance, executor and wall time.
        """
        return {"aircraft": self.aircraft.name, **self.summary.to_dict(),
                "jsbsim": {"draws": len(self.jsbsim), "counts": self.jsbsim_counts(),
                           "passed": self.passed, "worst": self.jsbsim_worst(),
                           "results": [j.to_dict() for j in self.jsbsim],
                           "wall_time_s": self.jsbsim_wall_time_s},
                "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
                "executor": self.executor.to_dict(), "wall_time_s": self.wall_time_s}


def check_counts(samples: int, jsbsim: int) -> None:
    """InputError unless 1 <= samples <= MAX_SAMPLES and 0 <= jsbsim <= samples."""
    if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= MAX_SAMPLES:
        raise InputError(f"--samples must be an integer from 1 to {MAX_SAMPLES}, got {samples!r}")
    if isinstance(jsbsim, bool) or not isinstance(jsbsim, int) or not 0 <= jsbsim <= samples:
        raise InputError(f"--jsbsim must be an integer from 0 to --samples ({samples}), got {jsbsim!r}")


def check_seed(seed: int) -> int:
    """InputError unless ``seed`` is a non-negative integer (numpy SeedSequence entropy)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {seed!r}")
    return seed


def run_uncertainty(aircraft: AircraftData, condition: FlightCondition, samples: int, spread: SpreadModel, *,
                    seed: int = 0, tolerances: Tolerances | None = None, executor: ExecutorSpec | None = None,
                    jsbsim: int = 0, category: str = DEFAULT_CATEGORY, quiet: bool = True) -> UncertaintyResult:
    """Draw ``samples`` aircraft, evaluate their modes and levels, and check ``jsbsim`` of them in JSBSim.

    Parameters
    ----------
    aircraft : AircraftData
        The nominal aircraft, in the derivative frame to analyse.
    condition : FlightCondition
        Where every draw is trimmed and linearized.
    samples : int
        Number of draws (1 to :data:`MAX_SAMPLES`).
    spread : SpreadModel
        How the derivatives are drawn (:meth:`SpreadModel.parse`).
    seed : int
        Non-negative; the draws depend only on it and their index.
    tolerances : Tolerances, optional
        The JSBSim draws' mode tolerances (default: the packaged ones).
    executor : ExecutorSpec, optional
        Default: this process.
    jsbsim : int
        The first ``jsbsim`` draws are also trimmed and linearized in JSBSim.
    category : str
        MIL-F-8785C Flight Phase Category of the levels.
    quiet : bool
        No progress bars.

    Returns
    -------
    UncertaintyResult
        Every draw's modes and levels, their summary, and the JSBSim draws' checks.

    Raises
    ------
    TrimError
        The nominal aircraft has no level trim at ``condition``.
    InputError
        Bad counts, seed or category.
    """
    tol = tolerances or default_tolerances()
    check_counts(samples, jsbsim)
    check_seed(seed)
    category = check_category(category)
    executor = executor or ExecutorSpec()
    nominal = build_linear_model(aircraft, condition)      # TrimError: nothing to draw around
    t0 = time.perf_counter()
    parts = run_tasks(evaluate_draws, draw_tasks(aircraft, condition, samples, spread, seed, category),
                      executor, desc="rq4-verify uncertainty", quiet=quiet)
    draws = pd.concat(parts, ignore_index=True)
    wall = time.perf_counter() - t0
    summary = summarize(draws, nominal, spread, seed, category)
    checked: tuple = ()
    t1 = time.perf_counter()
    if jsbsim:
        tasks = [JsbsimDrawTask(drawn_aircraft(aircraft, spread, seed, i), condition, i, tol) for i in range(jsbsim)]
        checked = tuple(run_tasks(compute_jsbsim_draw, tasks, executor, desc="JSBSim draws", quiet=quiet))
    return UncertaintyResult(aircraft=aircraft, condition=condition, spread=spread, seed=seed, samples=samples,
                             category=category, draws=draws, summary=summary, nominal=nominal, jsbsim=checked,
                             executor=executor, wall_time_s=wall,
                             jsbsim_wall_time_s=time.perf_counter() - t1 if jsbsim else 0.0,
                             tolerances=tol)
