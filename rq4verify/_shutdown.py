"""Ending cleanly on SIGTERM, SIGHUP and Ctrl-C, in the command and in its worker processes.

The command line (:func:`terminating_signals`) installs one handler for SIGTERM, SIGHUP and
SIGINT that **only records the signal**: it never raises. A handler that raises lands
wherever the main thread happens to be, and where that is a finalizer (a ``weakref``
callback, ``__del__``) Python prints the exception and carries on: a run went on for 5.6 s
after its SIGTERM and exited 0. Instead, the code checks the record at *safe points*
(:func:`check_interrupt`: between tasks, while waiting for workers or for a lock, between
pipeline stages, every few hundred JSBSim steps) and raises :class:`Terminated` (or
``KeyboardInterrupt`` for SIGINT) there, so the stack unwinds like on Ctrl-C: ``with``
blocks remove their temporary directories, the executor terminates its workers, staged
output files are discarded; the command then prints one line and exits 128 + the signal
number (143 for SIGTERM, 129 for SIGHUP, 130 for SIGINT).

Two backstops keep the exit within :data:`EXIT_DEADLINE_S` of the signal whatever the main
thread is doing (a long computation between safe points, a hung wait): a second signal, or
the deadline passing, ends the process from a watchdog thread after the *emergency clean-up*
(:func:`on_emergency` callbacks: worker processes killed, staged and in-flight temporary
files removed; then :func:`rq4verify._tempdirs.remove_all`). Neither ever ends the process in
the middle of a commit: :func:`critical` marks the renames that publish an output set, during
which signals are deferred (blocked in this thread, and recorded by a deferring handler if
another thread takes them) and the watchdog waits.

Worker processes (:func:`init_worker`, the executor's pool initializer) ignore SIGINT -- the
parent decides, and terminates them -- and on SIGTERM remove their temporary directories and
exit at once. A worker forked before its initializer ran still has the command's handler: it
sees that it is not the process that installed it and exits the same way. On Linux workers
also ask the kernel for SIGTERM when their parent dies (``PR_SET_PDEATHSIG``), so a
``kill -9`` of the command does not leave workers computing.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from typing import Callable

from ._tempdirs import remove_all

__all__ = ["Terminated", "terminating_signals", "check_interrupt", "interrupted", "critical",
           "on_emergency", "init_worker", "EXIT_DEADLINE_S"]

#: Signals that end a command: SIGTERM and SIGHUP raise :class:`Terminated`, SIGINT KeyboardInterrupt.
_SIGNALS = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None),
                             signal.SIGINT) if s is not None)
#: Seconds from the first signal to the end of the process at the latest [s]: the watchdog ends
#: it then if the orderly unwinding has not (100 random SIGTERMs of ``run``: tests/compare/commands/test_signals.py).
EXIT_DEADLINE_S = 0.6


class Terminated(BaseException):
    """The process was asked to end (SIGTERM or SIGHUP); unwinds like KeyboardInterrupt.

    Attributes
    ----------
    signum : int
        The signal received.
    """

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """128 + the signal number (the shell's convention): 143 for SIGTERM."""
        return 128 + self.signum


class _State:
    """What the handler records and the safe points and the watchdog read (one per process)."""

    def __init__(self):
        self.owner_pid: int | None = None     # the process that installed the handler
        self.signum: int | None = None        # the first signal received
        self.raised = False                   # a safe point has raised it
        self.at = 0.0                         # time.monotonic() of the first signal
        self.label = "rq4-verify"             # the command, for the one line of a forced exit
        self.wake = threading.Event()         # set by the first signal and when the block ends
        self.force = threading.Event()        # set by a second signal: end now
        self.done = False                     # the block has ended


_STATE = _State()
#: Held while an output set is published (:func:`critical`): the watchdog waits for it.
_CRITICAL = threading.RLock()
_EMERGENCY: list[Callable[[], None]] = []


def on_emergency(callback: Callable[[], None]) -> Callable[[], None]:
    """Register ``callback`` for a forced exit (kill workers, remove temporaries); returns it.

    Callbacks run in the watchdog thread, in registration order, each guarded: they must be
    idempotent and quick, and touch only what their module registered.
    """
    _EMERGENCY.append(callback)
    return callback


def _on_signal(signum, frame):
    """The one handler: record the signal (never raise; see the module docstring)."""
    st = _STATE
    if os.getpid() != st.owner_pid:       # a worker forked before its initializer ran
        _worker_terminated(signum, frame)
    if st.signum is None:
        st.signum, st.at = signum, time.monotonic()
        st.wake.set()
    else:                                 # a second signal: end now (after any commit)
        st.force.set()


def interrupted() -> int | None:
    """The signal received and not yet acted on, or None."""
    st = _STATE
    return None if st.raised or os.getpid() != st.owner_pid else st.signum


def check_interrupt() -> None:
    """A safe point: raise :class:`Terminated` (KeyboardInterrupt for SIGINT) once a signal came.

    Cheap (a comparison); a no-op outside :func:`terminating_signals`, in worker processes
    and once the exception has been raised (the clean-up that follows runs undisturbed).
    """
    signum = interrupted()
    if signum is None:
        return
    _STATE.raised = True
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Terminated(signum)


@contextlib.contextmanager
def critical():
    """Publish an output set undisturbed: signals deferred, no forced exit until the block ends.

    In the main thread, SIGTERM, SIGHUP and SIGINT are blocked for this thread and, should
    another thread take one, recorded by a deferring handler; when the block ends the
    previous handlers come back and each recorded signal is raised again, so it takes its
    ordinary course (under :func:`terminating_signals`: recorded for the next safe point).
    Elsewhere only the watchdog is held off. Nests.
    """
    with _CRITICAL:
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        got: list[int] = []
        previous = {s: signal.signal(s, lambda signum, frame: got.append(signum)) for s in _SIGNALS}
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS) if hasattr(signal, "pthread_sigmask") else None
        try:
            yield
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
            if mask is not None:   # signals pending for this thread now reach the handlers restored
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)
            for s in got:
                signal.raise_signal(s)


def _emergency_exit(signum: int) -> None:
    """End the process from the watchdog: clean-up callbacks, temporary directories, one line."""
    with _CRITICAL:                  # never half-way through publishing an output set
        for cb in list(_EMERGENCY):
            try:
                cb()
            except Exception:  # noqa: BLE001 - best effort: the process ends either way
                pass
        remove_all()
        name = signal.Signals(signum).name
        word = "interrupted" if signum == signal.SIGINT else "terminated"
        try:
            os.write(2, f"{_STATE.label}: {word} ({name}); nothing half-written is left\n".encode())
        except OSError:
            pass
        os._exit(128 + signum)


def _watchdog(st: _State) -> None:
    """Wait for the first signal; end the process at its deadline, or at once on a second one,
    unless the command's block has ended by then (its orderly exit is under way)."""
    st.wake.wait()
    if st.done or st.signum is None:
        return
    st.force.wait(max(0.0, st.at + EXIT_DEADLINE_S - time.monotonic()))
    if st.done:
        return
    _emergency_exit(st.signum)


@contextlib.contextmanager
def terminating_signals(label: str = "rq4-verify"):
    """Within the block, SIGTERM, SIGHUP and SIGINT are recorded for :func:`check_interrupt`.

    Yields the record, whose ``label`` (``"rq4-verify run"``, settable) starts the one line a
    forced exit prints. Outside the main thread nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield _State()
        return
    global _STATE
    st = _STATE = _State()
    st.owner_pid, st.label = os.getpid(), label
    dog = threading.Thread(target=_watchdog, args=(st,), name="rq4verify-signal-watchdog", daemon=True)
    dog.start()
    previous = {s: signal.signal(s, _on_signal) for s in _SIGNALS}
    try:
        yield st
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        st.done = True
        st.wake.set()                # the watchdog returns (or, after a signal, lets the exit be)
        st.force.set()
        st.owner_pid = None


def _worker_terminated(signum, frame):
    remove_all()
    os._exit(128 + signum)


def _die_with_parent() -> None:
    """Linux: SIGTERM to this process when its parent dies (best effort elsewhere: nothing)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):   # pragma: no cover - no prctl
        pass


def init_worker(parent_pid: int) -> None:
    """Signal set-up of a worker process (the process pool's initializer).

    SIGINT ignored (the parent terminates its workers), SIGTERM removes this
    worker's temporary directories and exits, SIGHUP likewise; the worker is
    sent SIGTERM when its parent dies. ``parent_pid`` catches a parent that
    died before the request took effect.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for s in _SIGNALS:
        if s != signal.SIGINT:
            signal.signal(s, _worker_terminated)
    _die_with_parent()
    if os.getppid() != parent_pid:
        _worker_terminated(signal.SIGTERM, None)
