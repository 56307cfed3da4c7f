"""Ending cleanly on SIGTERM, SIGHUP and Ctrl-C, in the command and in its worker processes.

The command line (:func:`terminating_signals`) turns SIGTERM and SIGHUP into a
:class:`Terminated` exception raised in the main thread, so the stack unwinds
like on Ctrl-C (``KeyboardInterrupt``): ``with`` blocks remove their temporary
directories, the executor terminates its workers, no output file is left
half-written; the command then prints one line and exits 128 + the signal
number (143 for SIGTERM, 129 for SIGHUP, 130 for SIGINT).

Worker processes (:func:`init_worker`, the executor's pool initializer)
ignore SIGINT -- the parent decides, and terminates them -- and on SIGTERM
remove their temporary directories and exit at once. On Linux they also ask
the kernel for SIGTERM when their parent dies (``PR_SET_PDEATHSIG``), so a
``kill -9`` of the command does not leave workers computing.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

from rq4verify._tempdirs import remove_all

__all__ = ["Terminated", "terminating_signals", "init_worker"]

#: Signals the command line turns into :class:`Terminated`.
_SIGNALS = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None))
                 if s is not None)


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


def _raise_terminated(signum, frame):
    for s in _SIGNALS:   # a second signal must not interrupt the clean-up the first one starts
        signal.signal(s, signal.SIG_IGN)
    raise Terminated(signum)


@contextlib.contextmanager
def terminating_signals():
    """Within the block, SIGTERM and SIGHUP raise :class:`Terminated` in the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise_terminated) for s in _SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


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
        signal.signal(s, _worker_terminated)
    _die_with_parent()
    if os.getppid() != parent_pid:
        _worker_terminated(signal.SIGTERM, None)
