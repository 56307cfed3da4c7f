"""Running independent tasks: in this process, on local processes, or on a Dask cluster.

The sweep (:mod:`rq4verify.compare.runs.sweep`) and the batch (:mod:`rq4verify.compare.runs.batch`) hand a
list of picklable tasks and a top-level task function to :func:`run_tasks`;
what runs them is an :class:`ExecutorSpec`:

* ``jobs=1`` and no scheduler: one after the other, in this process;
* ``jobs=N`` (N > 1): a :class:`concurrent.futures.ProcessPoolExecutor` of
  N processes, forked from this one where the platform can (the workers
  inherit the imported numerical stack instead of importing it again, ~1.5 s
  each with ``spawn``), else spawned. The parent holds no JSBSim instance
  when it forks: each task builds its own JSBSim in its own temporary
  directory;
* ``scheduler="tcp://host:8786"``: a :class:`dask.distributed.Client`
  connected to that scheduler (``pip install 'rq4-verify[dask]'``), once a
  probe has connected to it and had it identify itself as a Dask scheduler
  with workers, within :data:`SCHEDULER_TIMEOUT_S` (:func:`probe_scheduler`).

Shutdown: on any exception, Ctrl-C or SIGTERM (:class:`rq4verify._shutdown.Terminated`)
while tasks run, local workers are terminated at once (:func:`stop_workers`;
they remove their temporary directories) and Dask futures are cancelled.
Local workers also end when the command dies (``PR_SET_PDEATHSIG`` on Linux).

Results come back to the parent in completion order through ``on_result``
(the parent is the only writer of output files, so a remote worker needs no
shared file system), and :func:`run_tasks` returns them in *task* order: the
tables built from them do not depend on the executor or on timing.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import importlib
import itertools
import multiprocessing
import os
import socket
import sys
import tempfile
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from rq4verify._shutdown import check_interrupt, init_worker, on_emergency
from rq4verify.linear.errors import InputError, Rq4VerifyError

#: Largest accepted --jobs.
MAX_JOBS = 256
#: Seconds a worker gets to exit after SIGTERM before it is killed.
WORKER_GRACE_S = 5.0
#: Seconds within which a Dask scheduler must accept the connection *and* identify
#: itself as a scheduler (one bound for both; also the bound on closing the client).
SCHEDULER_TIMEOUT_S = 10.0
#: Address schemes accepted by --scheduler.
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")


class ExecutionError(Rq4VerifyError, RuntimeError):
    """The executor itself failed (a worker process died, the cluster went away)."""


@dataclass(frozen=True)
class ExecutorSpec:
    """Where tasks run.

    Attributes
    ----------
    jobs : int
        Local worker processes (1 = in this process). Ignored with a scheduler.
    scheduler : str or None
        Address of a Dask scheduler (``tcp://host:port``); None = local.
    """

    jobs: int = 1
    scheduler: str | None = None

    def __post_init__(self):
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or not 1 <= self.jobs <= MAX_JOBS:
            raise InputError(f"--jobs must be an integer from 1 to {MAX_JOBS}, got {self.jobs!r}")
        if self.scheduler is not None:
            parse_scheduler_address(self.scheduler)

    @property
    def kind(self) -> str:
        """``"serial"``, ``"processes"`` or ``"dask"``."""
        if self.scheduler:
            return "dask"
        return "serial" if self.jobs == 1 else "processes"

    def describe(self) -> str:
        return {"serial": "1 process", "processes": f"{self.jobs} local processes",
                "dask": f"Dask scheduler {self.scheduler}"}[self.kind]

    def to_dict(self) -> dict:
        return {"jobs": self.jobs, "scheduler": self.scheduler, "kind": self.kind}


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the platform has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def default_jobs() -> int:
    """Default ``--jobs``: the usable CPUs, at most 8."""
    return min(8, usable_cpus())


def progress_enabled(quiet: bool) -> bool:
    """Progress bars are shown unless ``--quiet`` or the environment variable CI is set
    (and only on a terminal: :func:`progress_bar`)."""
    return not quiet and not os.environ.get("CI")


def progress_bar(total: float, desc: str, quiet: bool, unit: str = "task"):
    """A tqdm bar on stderr, or None: none with ``--quiet``, CI set or nothing to do; tqdm's
    ``disable=None`` hides it when stderr is not a terminal (piped or redirected output)."""
    if not progress_enabled(quiet) or not total:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit=unit, unit_scale=unit != "task", file=sys.stderr,
                dynamic_ncols=True, disable=None, leave=False)


def run_tasks(fn: Callable, tasks: Sequence, spec: ExecutorSpec,
              on_result: Callable[[int, object], None] | None = None,
              desc: str = "rq4-verify", quiet: bool = True,
              weights: Sequence[float] | None = None, unit: str = "task",
              preload: Sequence[str] = (), import_meanwhile: Sequence[str] = ()) -> list:
    """Run ``fn(task)`` for every task; return the results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled to the workers). It should
        catch the errors of its own task and return them as data: an
        exception escaping it stops the whole run.
    tasks : sequence
        Picklable task descriptions.
    spec : ExecutorSpec
    on_result : callable, optional
        ``on_result(index, result)``, called in this process as each task
        completes (completion order), e.g. to save it at once. What it returns,
        when not None, is kept and returned in place of the result (a batch case
        keeps its summary row once its files are written: the parent's memory
        does not grow with the number of tasks).
    desc : str
        Label of the progress bar.
    quiet : bool
        No progress bar (nor when the environment variable CI is set, nor off a terminal).
    weights : sequence of float, optional
        Work of each task (e.g. JSBSim steps): the bar advances by a task's weight when it
        completes (default 1 each).
    unit : str
        Unit of the weights, for the bar.
    preload : sequence of str
        Modules the task function imports when it runs (lazily, inside it): imported here
        before local workers are forked, so that each worker does not import them again
        (about 1 s each for the numerical stack and JSBSim).
    import_meanwhile : sequence of str
        Modules this process needs after the tasks (a report's: pandas, the figure
        code), imported while local workers run, once they have forked: on 2 cores the
        workers' first tasks and this import share the time instead of queueing behind
        each other (the 6 x 6 sweep: the report's 0.28 s of imports). Elsewhere (one
        process, Dask) nothing is imported: the caller's own import later does it.

    Raises
    ------
    InputError
        The Dask scheduler cannot be reached, or dask.distributed is missing.
    ExecutionError
        A worker process died.
    """
    tasks = list(tasks)
    results: list = [None] * len(tasks)
    w = [1] * len(tasks) if weights is None else list(weights)
    if len(w) != len(tasks):
        raise ValueError("weights must have one entry per task")
    bar = progress_bar(sum(w), desc, quiet, unit)

    def done(i, res):
        kept = on_result(i, res) if on_result is not None else None
        results[i] = res if kept is None else kept
        if bar is not None:
            bar.update(w[i])
        check_interrupt()            # a safe point between tasks (rq4verify._shutdown)

    try:
        if not tasks:
            return results
        if spec.kind == "dask":
            _run_dask(fn, tasks, spec.scheduler, done)
        elif spec.kind == "processes":
            for name in preload:
                importlib.import_module(name)
            _run_processes(fn, tasks, spec.jobs, done, import_meanwhile)
        else:
            for i, task in enumerate(tasks):
                check_interrupt()
                done(i, fn(task))
    finally:
        if bar is not None:
            bar.close()
    return results


def _start_method() -> str:
    """``fork`` where available (Linux), else ``spawn``; RQ4VERIFY_START_METHOD overrides."""
    wanted = os.environ.get("RQ4VERIFY_START_METHOD")
    methods = multiprocessing.get_all_start_methods()
    if wanted in methods:
        return wanted
    return "fork" if "fork" in methods else "spawn"


#: Seconds between two safe points (:func:`rq4verify._shutdown.check_interrupt`) while the
#: parent waits for its workers [s].
SAFE_POINT_S = 0.05
#: Tasks handed to the pool at a time, per worker: enough to keep every worker busy, few
#: enough that the parent holds a bounded number of submitted tasks and unread results.
IN_FLIGHT_PER_JOB = 2
#: Pools whose workers are alive (ended by a forced exit, :func:`rq4verify._shutdown.on_emergency`).
_LIVE_POOLS: set = set()


#: Seconds a forced exit waits for its workers to end on SIGTERM before it goes [s].
EMERGENCY_WAIT_S = 0.15


def _end_live_pools() -> None:
    """SIGTERM to every live worker, then up to :data:`EMERGENCY_WAIT_S` for them to end: each
    removes its temporary folders and exits on its own, if need be after this process is gone
    (a SIGKILL here would leave their folders: 21 of 128 workers' in a measured forced exit); the
    kernel repeats the SIGTERM when the parent dies (PR_SET_PDEATHSIG)."""
    procs = [p for pool in list(_LIVE_POOLS) for p in list((getattr(pool, "_processes", None) or {}).values())]
    for p in procs:
        with contextlib.suppress(Exception):
            p.terminate()
    deadline = time.monotonic() + EMERGENCY_WAIT_S
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(max(0.0, deadline - time.monotonic()))


on_emergency(_end_live_pools)


def _run_processes(fn, tasks, jobs, done, import_meanwhile: Sequence[str] = ()) -> None:
    # the task function's module and the ``preload`` modules (JSBSim, numpy, scipy,
    # control) are imported in the parent before the fork, so workers start ready to work
    ctx = multiprocessing.get_context(_start_method())
    # the temporary folder's name is found here, once, and inherited: tempfile finds it by writing
    # and removing a probe file, which a SIGTERM in each of 128 starting workers left behind (0 bytes)
    tempfile.gettempdir()
    n_workers = min(jobs, len(tasks))
    pool = cf.ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx,
                                  initializer=init_worker, initargs=(os.getpid(),))
    _LIVE_POOLS.add(pool)
    try:
        todo = iter(enumerate(tasks))
        futures: dict = {}

        def submit(n: int) -> None:
            for i, t in itertools.islice(todo, n):
                futures[pool.submit(fn, t)] = i
        submit(IN_FLIGHT_PER_JOB * n_workers)
        # the first submit forked every worker (the fork start method starts them all at
        # once), so importing here cannot leave an import lock held in a child
        for name in import_meanwhile:
            importlib.import_module(name)
        while futures:
            check_interrupt()        # a safe point every SAFE_POINT_S while the workers compute
            finished, _ = cf.wait(futures, timeout=SAFE_POINT_S, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                i = futures.pop(fut)
                try:
                    res = fut.result()
                except cf.process.BrokenProcessPool as exc:
                    raise ExecutionError(f"a worker process died ({exc}); re-run the same command "
                                         f"to finish the remaining tasks") from None
                done(i, res)
                res = None           # nothing of a finished task stays referenced here
            submit(len(finished))
    except BaseException:   # an error, Ctrl-C or SIGTERM (rq4verify._shutdown.Terminated)
        stop_workers(pool)
        raise
    finally:
        _LIVE_POOLS.discard(pool)
    pool.shutdown(wait=True)


def stop_workers(pool: cf.ProcessPoolExecutor, grace_s: float = WORKER_GRACE_S) -> None:
    """Cancel what has not started and end every worker process of ``pool`` now.

    ``shutdown(cancel_futures=True)`` alone lets running tasks finish (a batch
    case: minutes). Each worker gets SIGTERM (it removes its temporary
    directories and exits, :func:`rq4verify._shutdown.init_worker`), and
    SIGKILL if it is still alive ``grace_s`` [s] later.
    """
    procs = list((getattr(pool, "_processes", None) or {}).values())
    # Tasks still queued for the dead workers would keep the call queue's feeder thread
    # writing into a pipe nobody reads (a figure's data fills it), and the exit handlers
    # join that thread: the command hung at exit after SIGTERM. Nothing queued is wanted now.
    # Taken before shutdown(), which drops the executor's reference to it (the command hung
    # so in 1 of 11 random SIGTERMs of run: multiprocessing's exit handler joining the feeder).
    call_queue = getattr(pool, "_call_queue", None)
    if call_queue is not None:
        call_queue.cancel_join_thread()
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + grace_s
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)


def parse_scheduler_address(address: str) -> str:
    """``address`` if it reads as ``tcp://HOST:PORT`` (or tls://, ws://, wss://); else InputError."""
    text = str(address).strip()
    scheme, sep, loc = text.partition("://")
    host, colon, port = loc.rpartition(":")
    if (not sep or scheme not in SCHEDULER_SCHEMES or not colon or not host or not port.isdigit()
            or not 0 < int(port) < 65536 or any(c.isspace() or ord(c) < 32 for c in loc)):
        shown = repr(text) if len(text) <= 60 else repr(text[:57] + "...")
        raise InputError(f"--scheduler {shown} is not a Dask scheduler address; give "
                         f"tcp://HOST:PORT (e.g. tcp://10.0.0.5:8786, printed by 'dask scheduler')")
    return text


def probe_scheduler(address: str, timeout_s: float = SCHEDULER_TIMEOUT_S) -> dict:
    """Connect to ``address`` and ask it who it is, all within ``timeout_s`` [s].

    Returns the scheduler's identity (``n_workers``, ...). InputError when the
    address does not parse, nothing answers, the peer is not a Dask scheduler
    (a web server, a port that accepts TCP and says nothing: distributed's own
    handshake would wait forever) or it has no worker. The probe runs in its
    own event loop and leaves nothing behind.
    """
    import asyncio

    try:
        from distributed.comm import connect
    except ImportError:
        raise InputError("--scheduler needs dask.distributed: pip install 'rq4-verify[dask]'") from None
    address = parse_scheduler_address(address)
    fix = "start one with 'dask scheduler' or check --scheduler"
    host, _, port = address.partition("://")[2].rpartition(":")
    t0 = time.monotonic()
    try:   # plain TCP first: a refused or unreachable address fails now, with the reason
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        why = exc.strerror or ("timed out" if isinstance(exc, TimeoutError) else type(exc).__name__)
        raise InputError(f"cannot connect to the Dask scheduler at '{address}' ({why}); {fix}") from None
    bound_s, timeout_s = timeout_s, max(0.1, timeout_s - (time.monotonic() - t0))

    async def identify():
        comm = await connect(address, timeout=timeout_s)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    async def bounded():
        return await asyncio.wait_for(identify(), timeout_s)

    try:
        with _quiet_distributed(), cf.ThreadPoolExecutor(1) as thread:   # its own loop, even when
            ident = thread.submit(asyncio.run, bounded()).result()       # the caller runs one
    except (asyncio.TimeoutError, TimeoutError):
        raise InputError(f"no Dask scheduler answered at '{address}' within {bound_s:g} s "
                         f"(connect and identify); {fix}") from None
    except OSError as exc:
        why = " ".join((exc.strerror or str(exc) or type(exc).__name__).split())
        raise InputError(f"cannot connect to the Dask scheduler at '{address}' ({why}); {fix}") from None
    except Exception as exc:  # noqa: BLE001 - whatever the peer sent, it is not a scheduler
        raise InputError(f"'{address}' is not a Dask scheduler: it answered the handshake with data "
                         f"that is not Dask's protocol ({type(exc).__name__}); {fix}") from None
    if not isinstance(ident, dict) or ident.get("type") != "Scheduler":
        raise InputError(f"'{address}' is not a Dask scheduler (it answered as "
                         f"{ident.get('type') if isinstance(ident, dict) else type(ident).__name__!r}); "
                         f"{fix}")
    if not ident.get("n_workers"):
        raise InputError(f"the Dask scheduler at '{address}' has no workers; start some with "
                         f"'dask worker {address}'")
    return ident


@contextlib.contextmanager
def _quiet_distributed():
    """distributed logs connection failures as multi-line records: keep stderr to our one line."""
    import logging
    log = logging.getLogger("distributed")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        log.setLevel(level)


def connect_dask(address: str, timeout_s: float = SCHEDULER_TIMEOUT_S):
    """A :class:`distributed.Client` on ``address`` once :func:`probe_scheduler` accepts it."""
    probe_scheduler(address, timeout_s)
    from distributed import Client
    try:
        with _quiet_distributed():
            return Client(address, timeout=f"{timeout_s}s", set_as_default=False)
    except Exception as exc:  # noqa: BLE001 - the scheduler went away between probe and connect
        raise InputError(f"cannot connect to the Dask scheduler at '{address}' "
                         f"({type(exc).__name__}: {exc}); start one with 'dask scheduler' or check "
                         f"--scheduler") from None


def _run_dask(fn, tasks, address, done) -> None:
    from distributed import as_completed

    client = connect_dask(address)
    try:
        futures = client.map(fn, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        pending = as_completed(futures, loop=client.loop)
        del futures                  # the finished ones are released below, one by one
        try:
            while not pending.is_empty():
                if not pending.has_ready():
                    check_interrupt()    # a safe point while the cluster computes
                    time.sleep(SAFE_POINT_S)
                    continue
                fut = next(pending)
                try:
                    res = fut.result()
                except Exception as exc:   # the task function catches its own errors: infrastructure
                    raise ExecutionError(f"Dask task failed ({type(exc).__name__}: {exc}); re-run "
                                         f"the same command to finish the remaining tasks") from None
                done(index.pop(fut.key), res)
                fut.release()            # the cluster may forget the result
                fut = res = None
        except BaseException:
            with contextlib.suppress(Exception):
                client.cancel(list(pending.futures))
            raise
    finally:
        with _quiet_distributed(), contextlib.suppress(Exception):
            client.close(timeout=SCHEDULER_TIMEOUT_S)
