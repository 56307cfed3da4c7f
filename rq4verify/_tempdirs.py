"""The project's temporary directories: created under one prefix, always removed.

Every temporary directory the project makes (the JSBSim aircraft of a trim, a
linearization, a run, a sweep point or a batch case) comes from here and is
named ``rq4verify-<label>-<16 hex digits>`` in the system temporary folder. It is
removed

* when its owner is done: :class:`TempDir` is a context manager and has
  :meth:`TempDir.cleanup`; the objects that hold one (``LoadedModel``,
  ``Simulator``) have ``close()``;
* when the owner is garbage-collected or the interpreter exits
  (``weakref.finalize``, the safety net for callers that forget to close);
* when a worker process is terminated (:func:`remove_all`, called by the
  executor's SIGTERM handler before the worker exits: a signal that ends a
  process skips ``atexit``).

Only ``kill -9`` of the process that made a directory leaves it behind:
nothing runs in a process killed that way.
"""

from __future__ import annotations

import atexit
import os
import secrets
import shutil
import tempfile
import weakref
from pathlib import Path

__all__ = ["PREFIX", "TempDir", "remove_all"]

#: Prefix of every temporary directory the project creates.
PREFIX = "rq4verify-"

#: Live directories of this process tree: path -> pid of the process that made it (a
#: forked worker inherits its parent's entries and must leave them alone).
_LIVE: dict[str, int] = {}


def _remove(path: str) -> None:
    # removed first, unregistered after: a signal handler running in between
    # (remove_all) removes it again instead of forgetting a half-deleted folder
    shutil.rmtree(path, ignore_errors=True)
    _LIVE.pop(path, None)


def _make(label: str) -> str:
    """Create ``<tmp>/rq4verify-<label>-<16 hex>`` (0700), registered *before* it exists.

    So a signal arriving at any point leaves either nothing or a registered
    folder that :func:`remove_all` removes (``tempfile.mkdtemp`` would leave a
    window between creating and registering).
    """
    base = tempfile.gettempdir()
    for _ in range(100):
        path = os.path.join(base, f"{PREFIX}{label}-{secrets.token_hex(8)}")
        _LIVE[path] = os.getpid()
        try:
            os.mkdir(path, 0o700)
            return path
        except FileExistsError:   # 2^-64 per try
            _LIVE.pop(path, None)
        except BaseException:
            _LIVE.pop(path, None)
            raise
    raise FileExistsError(f"no free temporary directory name in {base}")   # pragma: no cover


class TempDir:
    """A temporary directory ``rq4verify-<label>-<16 hex>``, removed on :meth:`cleanup`.

    Also removed when the object is garbage-collected or at interpreter exit.
    """

    def __init__(self, label: str = "tmp"):
        self.path = Path(_make(label))
        self._finalizer = weakref.finalize(self, _remove, str(self.path))

    def cleanup(self) -> None:
        """Remove the directory (idempotent)."""
        self._finalizer()

    @property
    def removed(self) -> bool:
        return not self._finalizer.alive

    def __enter__(self) -> Path:
        return self.path

    def __exit__(self, *exc) -> None:
        self.cleanup()

    def __repr__(self) -> str:
        return f"TempDir({str(self.path)!r}{', removed' if self.removed else ''})"


def remove_all() -> int:
    """Remove every live temporary directory this process made; returns how many."""
    pid = os.getpid()
    mine = [p for p, owner in list(_LIVE.items()) if owner == pid]
    for p in mine:
        _remove(p)
    return len(mine)


atexit.register(remove_all)   # what a finalizer interrupted half-way (a signal) left
