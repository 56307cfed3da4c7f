"""The plan of JSBSim records of a job, flown independently (in parallel) and analysed where flown.

Every nonlinear run the main job, ``steps`` and ``bode`` make is a :class:`RecordSpec`: what
to fly (inputs, duration, step, integrators, output rate) and two optional module-level
functions that run in the same worker, ``prepare(source, spec)`` (e.g. scales a multisine
to the linear response limits and returns the inputs to fly, with a context for the
analysis) and ``analyse(source, spec, run, context)`` (the per-record analysis: a
comparison with the linear model, an ERA fit, the record's H1 estimates). The records are
independent: :func:`fly_records` hands them to :func:`rq4verify.compare.flying.executor.run_tasks`
(the executor of ``sweep`` and ``batch``), longest first, with the progress bar weighted by
JSBSim steps, and returns them by key.

Each worker keeps one trimmed :class:`~rq4verify.nonlinear.runner.Simulator` per (JSBSim
directory, condition, step, integrators), loaded from the aircraft XML the job wrote
(``write=False``); a Simulator re-trims before every run and a run flown after others is
bit-identical to the same run on a fresh one, so the results do not depend on which worker
flew what, nor on the order (``run --jobs 1`` and ``--jobs 2`` give identical check values,
tested).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError, Rq4VerifyError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.nonlinear.integration import VALIDATION_INTEGRATORS, IntegratorSet

from .executor import ExecutorSpec, run_tasks

__all__ = ["FlightSource", "RecordSpec", "FlownRecord", "RecordFailed", "fly_record", "fly_records",
           "fly_in_directory", "plan_steps"]


class RecordFailed(ValueError):
    """A record broke down numerically (an overflow, a diverged response) where it was flown.

    ``key`` names the record; ``cause`` is the original error's ``Type: message``.
    """

    def __init__(self, key: str, cause: str):
        self.key, self.cause = key, cause
        super().__init__(f"record {key}: {cause}")

    def __reduce__(self):   # pickles back from a worker process
        return (RecordFailed, (self.key, self.cause))


@dataclass(frozen=True)
class FlightSource:
    """Where a worker finds the aircraft: its data, the condition and the written JSBSim directory."""

    aircraft: AircraftData
    condition: FlightCondition
    jsb_dir: str


@dataclass(frozen=True)
class RecordSpec:
    """One JSBSim record.

    Attributes
    ----------
    key : str
        Unique within a plan (``time/elevator_step``, ``modes/roll``, ``frequency/aileron/0``).
    duration_s : float
        Record length [s] (the weight of the progress bar is its JSBSim steps).
    dt_s : float
        Integration step [s].
    output_rate_hz : float
        Logging rate [Hz], a whole divisor of 1/dt_s.
    integrators : IntegratorSet
    inputs : tuple of InputSignal
        What to fly (or what ``prepare`` returns).
    prepare : callable, optional
        ``prepare(source, spec) -> (inputs, context)``, module level (it is pickled by name).
    analyse : callable, optional
        ``analyse(source, spec, run, context) -> object``, module level.
    params : dict
        Picklable parameters for ``prepare`` and ``analyse``.
    shorten_on_divergence : bool
        A run that diverges is flown again for a quarter of ``duration_s`` (large steps at the
        seed condition spiral into the ground) instead of failing.
    subtract_baseline : bool
        Subtract a no-input run of the same length (:meth:`Simulator.run`).
    """

    key: str
    duration_s: float
    dt_s: float
    output_rate_hz: float
    integrators: IntegratorSet = VALIDATION_INTEGRATORS
    inputs: tuple = ()
    prepare: Callable | None = None
    analyse: Callable | None = None
    params: dict = field(default_factory=dict, hash=False, compare=False)
    shorten_on_divergence: bool = False
    subtract_baseline: bool = False

    @property
    def n_steps(self) -> int:
        """JSBSim steps of the record (twice with a baseline)."""
        n = int(round(self.duration_s / self.dt_s))
        return 2 * n if self.subtract_baseline else n

    def to_dict(self) -> dict:
        return {"key": self.key, "duration_s": self.duration_s, "dt_s": self.dt_s,
                "output_rate_hz": self.output_rate_hz, "integrators": list(self.integrators.codes),
                "n_steps": self.n_steps, "subtract_baseline": self.subtract_baseline}


@dataclass(frozen=True, eq=False)
class FlownRecord:
    """A flown record: the run, what ``analyse`` made of it, and its cost.

    ``shortened``: the run diverged and was flown again for a quarter of its length.
    ``n_steps``: JSBSim steps actually flown; ``wall_s`` [s]: the worker's time for the record
    (prepare, fly, analyse); ``started_at`` [s since the epoch] and ``pid``: when and where
    (the benchmark's timeline).
    """

    spec: RecordSpec
    run: object = field(repr=False)
    analysis: object = field(default=None, repr=False)
    context: object = field(default=None, repr=False)
    shortened: bool = False
    n_steps: int = 0
    wall_s: float = 0.0
    pid: int = 0
    started_at: float = 0.0


#: This process's trimmed Simulators, by (JSBSim dir, condition, dt, integrators).
_SIMULATORS: dict = {}
if hasattr(os, "register_at_fork"):   # a forked worker starts with none of the parent's JSBSim instances
    os.register_at_fork(after_in_child=_SIMULATORS.clear)


def _simulator(source: FlightSource, spec: RecordSpec):
    from rq4verify.nonlinear.runner import Simulator   # JSBSim side

    c = source.condition
    key = (source.jsb_dir, c.altitude_m, c.speed_kt, c.density_kg_m3, round(1.0 / spec.dt_s, 6),
           spec.integrators)
    sim = _SIMULATORS.get(key)
    if sim is None:
        sim = _SIMULATORS[key] = Simulator(source.aircraft, c, root_dir=source.jsb_dir, dt_s=spec.dt_s,
                                           integrators=spec.integrators, write=False)
    return sim


def release_simulators() -> None:
    """Drop this process's Simulators (the serial path calls it when a plan is done)."""
    _SIMULATORS.clear()


def fly_record(task) -> FlownRecord:
    """Worker function: prepare, fly and analyse one record; ``task`` is (FlightSource, RecordSpec)."""
    source, spec = task
    t0 = time.perf_counter()
    try:
        return _fly(source, spec, t0, time.time())
    except (ArithmeticError, ValueError) as exc:
        if isinstance(exc, (Rq4VerifyError, RecordFailed)):
            raise
        raise RecordFailed(spec.key, f"{type(exc).__name__}: {exc}") from exc


def _fly(source: FlightSource, spec: RecordSpec, t0: float, started_at: float) -> FlownRecord:
    with np.errstate(over="raise"):   # an overflow means a diverged response: fail cleanly
        inputs, context = (spec.inputs, None) if spec.prepare is None else spec.prepare(source, spec)
        sim = _simulator(source, spec)
        shortened = False
        try:
            run = sim.run(inputs, spec.duration_s, spec.output_rate_hz,
                          subtract_baseline=spec.subtract_baseline)
        except InputError:
            if not spec.shorten_on_divergence:
                raise
            run = sim.run(inputs, spec.duration_s / 4.0, spec.output_rate_hz,
                          subtract_baseline=spec.subtract_baseline)
            shortened = True
        analysis = None if spec.analyse is None else spec.analyse(source, spec, run, context)
    return FlownRecord(spec=spec, run=run, analysis=analysis, context=context, shortened=shortened,
                       n_steps=run.n_steps, wall_s=time.perf_counter() - t0, pid=os.getpid(),
                       started_at=started_at)


#: What every record's worker imports when it runs (preloaded before workers fork).
RECORD_MODULES = ("rq4verify.nonlinear.runner", "rq4verify.linear.model")


def _modules_of(specs) -> set:
    """Modules of the specs' prepare/analyse functions (and what they import at their top)."""
    return {f.__module__ for s in specs for f in (s.prepare, s.analyse) if f is not None}


def fly_records(specs, source: FlightSource, executor: ExecutorSpec | None = None,
                quiet: bool = True, desc: str = "JSBSim records",
                import_meanwhile: tuple[str, ...] = ()) -> dict:
    """Fly every record of ``specs``; ``{key: FlownRecord}`` in plan order.

    ``import_meanwhile``: modules the caller needs afterwards, imported while local workers fly
    (:func:`rq4verify.compare.flying.executor.run_tasks`).

    Longest first (the longest record bounds the wall time on N workers; handing it out
    first keeps the others filling the remaining workers), progress weighted by JSBSim steps.
    """
    specs = list(specs)
    keys = [s.key for s in specs]
    if len(set(keys)) != len(keys):
        raise ValueError(f"record keys must be unique: {keys}")
    order = sorted(range(len(specs)), key=lambda i: -specs[i].n_steps)
    tasks = [(source, specs[i]) for i in order]
    spec = executor or ExecutorSpec()
    try:
        done = run_tasks(fly_record, tasks, spec, desc=desc, quiet=quiet,
                         weights=[specs[i].n_steps for i in order], unit="step",
                         preload=RECORD_MODULES + tuple(_modules_of(specs)),
                         import_meanwhile=import_meanwhile)
    finally:
        if spec.kind == "serial":
            release_simulators()
    by_key = {r.spec.key: r for r in done}
    return {k: by_key[k] for k in keys}


def plan_steps(specs) -> int:
    """Total JSBSim steps of a plan."""
    return int(sum(s.n_steps for s in specs))


def fly_in_directory(specs, aircraft: AircraftData, condition: FlightCondition, root_dir=None,
                     executor: ExecutorSpec | None = None, quiet: bool = True,
                     desc: str = "JSBSim records", write: bool = True) -> dict:
    """:func:`fly_records` after writing the aircraft into ``root_dir`` (default: a temporary
    directory, removed afterwards); for the commands that fly records outside the main job.
    ``write=False`` flies the aircraft XML already in ``root_dir`` (required then)."""
    from rq4verify._tempdirs import TempDir
    from rq4verify.aircraft_xml import write_aircraft

    if not write:
        if root_dir is None:
            raise ValueError("fly_in_directory(write=False) needs the root_dir of the aircraft XML")
        return fly_records(specs, FlightSource(aircraft, condition, str(root_dir)), executor,
                           quiet=quiet, desc=desc)
    if root_dir is not None:
        write_aircraft(aircraft, root_dir)
        return fly_records(specs, FlightSource(aircraft, condition, str(root_dir)), executor,
                           quiet=quiet, desc=desc)
    with TempDir("records") as tmp:   # registered: removed on SIGTERM too (rq4verify._tempdirs)
        write_aircraft(aircraft, tmp)
        return fly_records(specs, FlightSource(aircraft, condition, str(tmp)), executor, quiet=quiet,
                           desc=desc)

