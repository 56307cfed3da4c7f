"""Writing output files: atomic files, atomic sets of files, and output folders owned by one run.

JSBSim-free, used by every layer.

* :func:`atomic_write_bytes` writes one file to a temporary file beside its
  target and renames it into place (``os.replace`` is atomic on POSIX and
  Windows): a reader sees the old file or the new one, never a torn one.
* :class:`OutputSet` does the same for the files of one report: every file
  is written to its temporary first and all are renamed only when every one
  is written, so a failure half-way (a full disk) leaves the previous report
  untouched; on success the files of the set's *owned* patterns that this
  run did not write (figures of an earlier, larger run) are removed.
* :func:`output_folder` creates ``--out`` and holds an exclusive lock on it
  (``flock`` on the directory itself, so no lock file is left) while a
  command writes there: a second command on the same folder waits for the
  first, and the lock goes with the process however it ends. A command that
  fails removes the folder again if it created it and left it empty.

Every path is checked to stay inside its folder (:func:`rq4verify._names.inside`);
an ``OSError`` while writing (``ENOSPC``, ``EROFS``, ...) becomes an
:class:`~rq4verify.errors.InputError` naming the file.
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterable

from rq4verify.errors import InputError

from rq4verify._names import inside

try:   # POSIX; elsewhere output folders are not locked
    import fcntl
except ImportError:   # pragma: no cover - Windows
    fcntl = None

__all__ = ["ensure_dir", "atomic_write_bytes", "atomic_write_text", "OutputSet", "output_folder",
           "write_error", "to_jsonable"]

#: The process's file-creation mask, read once (os.umask can only be read by setting it).
_UMASK = os.umask(0)
os.umask(_UMASK)


def write_error(path: str | Path, exc: OSError) -> InputError:
    """The one-line InputError for an OSError while writing ``path``."""
    why = exc.strerror or type(exc).__name__
    hint = ("free some space or choose another --out" if exc.errno in (errno.ENOSPC, errno.EDQUOT)
            else "choose a writable --out")
    return InputError(f"cannot write '{path}': {why}; {hint}")


def ensure_dir(path: str | Path) -> Path:
    """Create ``path`` (and parents); InputError naming it if that is impossible."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output directory '{p}': {exc.strerror}; "
                         f"choose a writable --out") from None
    if not os.access(p, os.W_OK):
        raise InputError(f"output directory '{p}' is not writable; choose a writable --out")
    return p


def _write_temporary(p: Path, data: bytes, fsync: bool) -> str:
    """``data`` in a new temporary file beside ``p`` (mode 0666 less the umask); its path."""
    ensure_dir(p.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    except OSError as exc:
        raise write_error(p, exc) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)
    except BaseException as exc:
        _unlink(tmp)
        if isinstance(exc, OSError):
            raise write_error(p, exc) from None
        raise
    return tmp


def _unlink(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def atomic_write_bytes(path: str | Path, data: bytes, fsync: bool = True) -> Path:
    """Write ``data`` to a temporary file beside ``path`` and rename it into place.

    ``fsync=False`` skips flushing to disk before the rename: for files that
    are regenerated on demand (the JSBSim aircraft written for each sweep
    point), where a flush costs more than the point itself. The rename is
    atomic either way. The file gets the permissions a plain ``open`` would
    give it (0666 less the umask; ``mkstemp`` alone makes it 0600).
    """
    p = Path(path)
    tmp = _write_temporary(p, data, fsync)
    try:
        os.replace(tmp, p)
    except OSError as exc:
        _unlink(tmp)
        raise write_error(p, exc) from None
    return p


def atomic_write_text(path: str | Path, text: str, fsync: bool = True) -> Path:
    """Text version of :func:`atomic_write_bytes` (UTF-8)."""
    return atomic_write_bytes(path, text.encode("utf-8"), fsync=fsync)


class OutputSet:
    """The files of one report, written all or none into ``root``.

    Parameters
    ----------
    root : path
        The output folder (created if needed).
    owned : iterable of str
        Glob patterns, relative to ``root``, of the files this kind of report
        writes (``"figures/*.svg"``): on :meth:`commit`, files matching them
        that this set did not write are removed, so no stale file of an
        earlier run stays beside the new results.

    Use as a context manager: the set is committed when the block ends
    normally and discarded (temporaries removed, previous files untouched)
    when it raises.
    """

    def __init__(self, root: str | Path, owned: Iterable[str] = ()):
        self.root = ensure_dir(root)
        self.owned = tuple(owned)
        self._pending: list[tuple[str, Path]] = []
        self._done = False

    def path(self, relative: str | Path) -> Path:
        """The target of ``relative``, checked to stay inside the folder."""
        return inside(self.root, relative)

    def write_bytes(self, relative: str | Path, data: bytes) -> Path:
        """Stage ``data`` as ``root/relative``; returns the target path (written on commit)."""
        target = self.path(relative)
        self._pending.append((_write_temporary(target, data, fsync=True), target))
        return target

    def write_text(self, relative: str | Path, text: str) -> Path:
        """Text version of :meth:`write_bytes` (UTF-8)."""
        return self.write_bytes(relative, text.encode("utf-8"))

    def commit(self) -> list[Path]:
        """Rename every staged file into place, then remove the stale owned files."""
        targets = []
        try:
            for tmp, target in self._pending:
                os.replace(tmp, target)
                targets.append(target)
        except OSError as exc:
            self.abort()
            raise write_error(target, exc) from None
        self._pending = []
        self._done = True
        keep = set(targets)
        for pattern in self.owned:
            for f in self.root.glob(pattern):
                if f.is_file() and not f.is_symlink() and f.resolve() not in keep:
                    _unlink(f)
        return targets

    def abort(self) -> None:
        """Remove the staged temporaries (the folder's previous files are untouched)."""
        for tmp, _ in self._pending:
            _unlink(tmp)
        self._pending = []
        self._done = True

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._done:
            return
        if exc_type is None:
            self.commit()
        else:
            self.abort()


def _missing_ancestors(p: Path) -> list[Path]:
    """``p`` and its parents that do not exist yet, deepest first."""
    out = []
    q = p.absolute()
    while not q.exists() and q != q.parent:
        out.append(q)
        q = q.parent
    return out


#: Output folders this process holds the lock of: (st_dev, st_ino) -> nesting depth (the
#: command locks --out, and run_sweep / run_batch lock their folder again).
_HELD: dict[tuple[int, int], int] = {}


@contextlib.contextmanager
def output_folder(path: str | Path, on_wait: Callable[[Path], None] | None = None):
    """Create ``path`` and hold an exclusive lock on it for the ``with`` block; yields the Path.

    A second process asking for the same folder waits until the first is
    done (``on_wait(path)`` is called once, e.g. to say so); within one
    process the lock nests. If the block raises, the folders this call
    created are removed again when they are still empty (a failed run leaves
    no empty ``--out``).
    """
    p = Path(path)
    created = _missing_ancestors(p)
    ensure_dir(p)
    st = os.stat(p)
    ident = (st.st_dev, st.st_ino)
    fd = None
    if ident in _HELD:
        _HELD[ident] += 1
    elif fcntl is not None:
        while True:
            try:
                fd = os.open(p, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
            except OSError as exc:
                raise InputError(f"cannot open output directory '{p}': {exc.strerror}; "
                                 f"choose a writable --out") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                if on_wait is not None:
                    on_wait(p)
                    on_wait = None
                fcntl.flock(fd, fcntl.LOCK_EX)
            # the holder we waited for may have removed the folder: start again on the new one
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(p))
            except OSError:
                same = False
            if same:
                break
            os.close(fd)
            created = _missing_ancestors(p)
            ensure_dir(p)
        st = os.fstat(fd)
        ident = (st.st_dev, st.st_ino)
        _HELD[ident] = 1
    else:   # pragma: no cover - no flock: nesting only
        _HELD[ident] = 1
    try:
        yield p
    except BaseException:
        if _HELD.get(ident) == 1:
            for d in created:   # deepest first; stops at the first non-empty one
                try:
                    d.rmdir()
                except OSError:
                    break
        raise
    finally:
        _HELD[ident] -= 1
        if not _HELD[ident]:
            del _HELD[ident]
        if fd is not None:
            os.close(fd)


def to_jsonable(obj):
    """Plain JSON data: complex as [re, im], numpy scalars/arrays as Python, non-finite floats
    as None, objects with ``to_dict()`` through it (for ``json.dumps(..., allow_nan=False)``).

    numpy is imported here, not at the top: the command line's parser imports this module
    (output folders) and must not load the numerical stack."""
    import numpy as np
    return _jsonable(obj, np)


def _jsonable(obj, np):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v, np) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v, np) for v in obj]
    if isinstance(obj, (complex, np.complexfloating)):
        return [_jsonable(float(obj.real), np), _jsonable(float(obj.imag), np)]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), np)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if hasattr(obj, "to_dict"):
        return _jsonable(obj.to_dict(), np)
    return obj
