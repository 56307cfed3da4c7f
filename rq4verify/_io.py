"""Writing output files: atomic files, atomic sets of files, and output folders owned by one command.

JSBSim-free, used by every layer.

* :func:`atomic_write_bytes` writes one file to a temporary file beside its
  target and renames it into place (``os.replace`` is atomic on POSIX and
  Windows): a reader sees the old file or the new one, never a torn one.
* :class:`OutputSet` does the same for the files of one report: every file
  is written to its temporary first and all are renamed only when every one
  is written, so a failure half-way (a full disk) leaves the previous report
  untouched. The renames run in :func:`rq4verify._shutdown.critical` (signals
  deferred, no forced exit meanwhile): a SIGTERM cannot leave old and new
  files side by side.
* The **manifest** ``<folder>/.rq4verify-manifest.json`` records which command
  owns the folder and which files it wrote there. Stale files -- files of the
  set's *owned* patterns that an earlier commit wrote and this one does not --
  are removed only when the manifest lists them: a file this tool did not
  write is never removed. The manifest is written before the renames (the
  union of the old and new files) and after them (the new set), so a kill in
  between leaves nothing unlisted.
* :func:`output_folder` creates ``--out`` and holds an exclusive lock on it
  (``flock`` on the directory itself, so no lock file is left) while a
  command writes there: a second command on the same folder waits for the
  first, and the lock goes with the process however it ends. Once it holds
  the lock it refuses a folder that holds another command's results
  (:func:`claim`: exit 2; a folder is one command's, so no half of another
  command's set is ever removed) and removes the temporaries a killed command
  left (:func:`remove_stale_temporaries`: names starting with
  :data:`TEMP_PREFIX`, older than the lock). A command that fails removes the
  folders it created that are still empty (``--out`` itself, ``figures/``
  staged for a report that was never committed, ...).

Every path under an output folder is checked to stay inside it
(:func:`rq4verify._names.inside`, the one output-root guard); an ``OSError`` while
writing (``ENOSPC``, ``EROFS``, ...) becomes an
:class:`~rq4verify.linear.errors.InputError` naming the file. Temporary files and
staging folders in flight are registered: a forced exit after a signal removes them
(:func:`rq4verify._shutdown.on_emergency`); after ``kill -9`` the next command in the
folder does.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import secrets
import shutil
import time
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Callable, Iterable

from rq4verify.errors import InputError

from ._names import inside
from ._shutdown import check_interrupt, critical, on_emergency
from ._text import json_text, to_jsonable  # noqa: F401  (to_jsonable: its historical home)

try:   # POSIX; elsewhere output folders are not locked
    import fcntl
except ImportError:   # pragma: no cover - Windows
    fcntl = None

__all__ = ["TEMP_PREFIX", "MANIFEST", "ensure_dir", "atomic_write_bytes", "atomic_write_text", "OutputSet",
           "output_folder", "claim", "read_manifest", "remove_stale_temporaries", "replace_folder", "staging_name",
           "write_error", "to_jsonable"]

#: Prefix of every temporary file and staging folder this tool makes beside its outputs
#: (``.rq4verify-tmp-report.html.<16 hex>.tmp``): what :func:`remove_stale_temporaries` removes.
TEMP_PREFIX = ".rq4verify-tmp-"
#: The manifest of an output folder (see the module docstring).
MANIFEST = ".rq4verify-manifest.json"
_MANIFEST_FORMAT = "rq4-verify output manifest"
#: Files that mark a folder as a command's results when it has no manifest (written by a
#: version before the manifest): ``<command>.json`` for every command, and these.
LEGACY_MARKERS = {"run": ("summary.json", "report.md"), "sweep": ("sweep.csv",), "batch": ("batch.csv",),
                  "uncertainty": ("draws.csv",), "sas": ("sas.json",)}
#: Seconds between two looks at a folder's lock while another command holds it [s] (each
#: look is a safe point: a signal ends the wait).
LOCK_POLL_S = 0.05

#: The process's file-creation mask, read once (os.umask can only be read by setting it).
_UMASK = os.umask(0)
os.umask(_UMASK)

#: Temporary files and staging folders of this process not yet renamed or removed: a
#: forced exit removes them (path -> pid that made it; a forked worker leaves its parent's).
_IN_FLIGHT: dict[str, int] = {}


def _remove_in_flight() -> None:
    pid = os.getpid()
    for path, owner in list(_IN_FLIGHT.items()):
        if owner == pid:
            _remove_path(path)


on_emergency(_remove_in_flight)


def _remove_path(path) -> None:
    """Remove a file, link or folder (a folder with what it holds); quiet if it is gone."""
    try:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        else:
            os.unlink(path)
    except OSError:
        pass
    _IN_FLIGHT.pop(str(path), None)


def write_error(path: str | Path, exc: OSError) -> InputError:
    """The one-line InputError for an OSError while writing ``path``."""
    why = exc.strerror or type(exc).__name__
    hint = ("free some space or choose another --out" if exc.errno in (errno.ENOSPC, errno.EDQUOT)
            else "choose a writable --out")
    return InputError(f"cannot write '{path}': {why}; {hint}")


#: Folders created by :func:`ensure_dir` while an output folder is held: removed again, when
#: still empty, if the command fails (no empty skeleton stays after a full disk).
_CREATED: list[Path] = []


def ensure_dir(path: str | Path) -> Path:
    """Create ``path`` (and parents); InputError naming it if that is impossible."""
    p = Path(path)
    missing = _missing_ancestors(p)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output directory '{p}': {exc.strerror}; "
                         f"choose a writable --out") from None
    if not os.access(p, os.W_OK):
        raise InputError(f"output directory '{p}' is not writable; choose a writable --out")
    if _HELD:
        _CREATED.extend(missing)
    return p


def _missing_ancestors(p: Path) -> list[Path]:
    """``p`` and its parents that do not exist yet, deepest first."""
    out = []
    q = p.absolute()
    while not q.exists() and q != q.parent:
        out.append(q)
        q = q.parent
    return out


def _remove_empty(dirs: Iterable[Path], root: Path | None = None) -> None:
    """Remove each folder of ``dirs`` that is empty, deepest first (others stay); with ``root``,
    only those the output-root guard finds inside it."""
    for d in sorted(set(dirs), key=lambda q: len(q.parts), reverse=True):
        try:
            if root is not None:
                inside(root, d)
            d.rmdir()
        except (OSError, InputError):
            pass


def staging_name(name: str) -> str:
    """The name of a temporary beside ``name``: :data:`TEMP_PREFIX`, the name, 16 random hex digits."""
    return f"{TEMP_PREFIX}{name}.{secrets.token_hex(8)}"


def _write_temporary(p: Path, data: bytes, fsync: bool) -> str:
    """``data`` in a new temporary file beside ``p`` (mode 0666 less the umask); its path.

    The name is registered in flight *before* the file exists, so a forced exit at any
    moment leaves either nothing or a registered file it removes.
    """
    ensure_dir(p.parent)
    pid = os.getpid()
    for _ in range(100):
        tmp = os.path.join(p.parent, staging_name(p.name) + ".tmp")
        _IN_FLIGHT[tmp] = pid
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
            break
        except FileExistsError:   # 2^-64 per try
            _IN_FLIGHT.pop(tmp, None)
        except OSError as exc:
            _IN_FLIGHT.pop(tmp, None)
            raise write_error(p, exc) from None
    else:   # pragma: no cover
        raise InputError(f"no free temporary file name beside '{p}'")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
    except BaseException as exc:
        _remove_path(tmp)
        if isinstance(exc, OSError):
            raise write_error(p, exc) from None
        raise
    return tmp


def _replace(tmp: str, target: Path) -> None:
    os.replace(tmp, target)
    _IN_FLIGHT.pop(tmp, None)


def atomic_write_bytes(path: str | Path, data: bytes, fsync: bool = True) -> Path:
    """Write ``data`` to a temporary file beside ``path`` and rename it into place.

    ``fsync=False`` skips flushing to disk before the rename: for files that
    are regenerated on demand (the JSBSim aircraft written for each sweep
    point), where a flush costs more than the point itself. The rename is
    atomic either way. The file gets the permissions a plain ``open`` would
    give it (0666 less the umask). Callers writing under an output folder pass
    a path checked by :func:`rq4verify._names.inside`.
    """
    p = Path(path)
    tmp = _write_temporary(p, data, fsync)
    try:
        _replace(tmp, p)
    except OSError as exc:
        _remove_path(tmp)
        raise write_error(p, exc) from None
    return p


def atomic_write_text(path: str | Path, text: str, fsync: bool = True) -> Path:
    """Text version of :func:`atomic_write_bytes` (UTF-8)."""
    return atomic_write_bytes(path, text.encode("utf-8"), fsync=fsync)


# --- the manifest -----------------------------------------------------------------------

@dataclass(frozen=True)
class Manifest:
    """What :data:`MANIFEST` says: the command that owns the folder and the files it wrote there
    (relative POSIX paths)."""

    command: str | None
    files: tuple[str, ...]


def read_manifest(root: str | Path) -> Manifest | None:
    """The folder's manifest, or None when it has none; an unreadable or malformed one counts as
    one that lists nothing (nothing is removed on its word) and names no owner."""
    p = Path(root) / MANIFEST
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError, RecursionError):
        return Manifest(None, ())
    if not isinstance(d, dict) or d.get("format") != _MANIFEST_FORMAT:
        return Manifest(None, ())
    command = d.get("command") if isinstance(d.get("command"), str) else None
    files = d.get("files")
    files = tuple(f for f in files if isinstance(f, str)) if isinstance(files, list) else ()
    return Manifest(command, files)


def _write_manifest(root: Path, command: str | None, files: Iterable[str]) -> None:
    doc = {"format": _MANIFEST_FORMAT, "schema": 1, "command": command, "files": sorted(set(files))}
    atomic_write_text(root / MANIFEST, json_text(doc, indent=1))


def _owner_of(root: Path, command: str | None) -> str | None:
    """The command whose results ``root`` holds, if that is not ``command``: from the manifest,
    or for a folder without one from the files of :data:`LEGACY_MARKERS` and ``<command>.json``."""
    m = read_manifest(root)
    if m is not None:
        return m.command if m.command not in (None, command) else None
    if not root.is_dir():
        return None
    for other, names in LEGACY_MARKERS.items():
        if other != command and all((root / n).is_file() for n in names):
            return other
    for f in root.glob("*.json"):
        other = f.stem
        if other != command and other.isidentifier() and other in _COMMANDS_WITH_JSON:
            return other
    return None


#: Commands whose ``--out`` folder holds ``<command>.json`` (the ``--json`` document).
_COMMANDS_WITH_JSON = ("audit", "seed", "trim", "linearize", "sensitivity", "linear", "steps", "bode",
                       "sweep", "batch", "uncertainty", "sas")


def claim(root: str | Path, command: str | None) -> None:
    """InputError unless ``root`` is free for ``command``: a folder holds one command's results.

    A folder holding another command's results is refused (exit 2) rather than emptied:
    its files are the other command's whole set, and removing part of it left a run's
    ``report.md`` with 25 dead links after a sweep into its folder.
    """
    if command is None:
        return
    other = _owner_of(Path(root), command)
    if other is not None:
        raise InputError(f"'{root}' holds the results of 'rq4-verify {other}'; 'rq4-verify {command}' "
                         f"writes into a folder of its own: give another --out, or remove that folder "
                         f"first")


def _matches(rel: str, pattern: str) -> bool:
    r, p = PurePosixPath(rel), PurePosixPath(pattern)
    return len(r.parts) == len(p.parts) and r.match(pattern)


class OutputSet:
    """The files of one report, written all or none into ``root``.

    Parameters
    ----------
    root : path
        The output folder (created if needed).
    owned : iterable of str
        Glob patterns, relative to ``root``, of the files this kind of report
        writes (``"figures/*.svg"``): on :meth:`commit`, files matching them
        that an earlier commit wrote (the manifest lists them) and this set
        did not write are removed, so no stale file of an earlier run stays
        beside the new results; files the manifest does not list stay.
    command : str, optional
        The command whose results these are (``"run"``): recorded in the
        manifest; a folder that holds another command's results is refused.
    manifest : bool
        Keep the folder's manifest (default). False for a folder that is
        itself staged and swapped in whole (a batch case).

    Use as a context manager: the set is committed when the block ends
    normally and discarded (temporaries removed, previous files untouched)
    when it raises.
    """

    def __init__(self, root: str | Path, owned: Iterable[str] = (), command: str | None = None,
                 manifest: bool = True):
        created = _missing_ancestors(Path(root))
        self.root = ensure_dir(root)
        self.owned = tuple(owned)
        self.command = command
        self.manifest = manifest
        self._pending: list[tuple[str, Path]] = []
        self._created: list[Path] = list(created)
        self._done = False

    def path(self, relative: str | Path) -> Path:
        """The target of ``relative``, checked to stay inside the folder."""
        return inside(self.root, relative)

    def write_bytes(self, relative: str | Path, data: bytes) -> Path:
        """Stage ``data`` as ``root/relative``; returns the target path (written on commit)."""
        target = self.path(relative)
        self._created += _missing_ancestors(target.parent)
        self._pending.append((_write_temporary(target, data, fsync=True), target))
        return target

    def write_text(self, relative: str | Path, text: str) -> Path:
        """Text version of :meth:`write_bytes` (UTF-8)."""
        return self.write_bytes(relative, text.encode("utf-8"))

    def commit(self) -> list[Path]:
        """Rename every staged file into place, then remove the stale owned files.

        Runs in :func:`rq4verify._shutdown.critical`; before any rename, every stale
        file is checked to stay inside the folder and the folder to be free for this
        command (InputError otherwise, nothing renamed).
        """
        root = self.root.resolve()
        written = [t.relative_to(root).as_posix() for _, t in self._pending]
        try:
            check_interrupt()    # a signal while the set was staged: discard it, publish nothing
        except BaseException:
            self.abort()
            raise
        with critical():
            try:
                old = read_manifest(root) if self.manifest else None
                if self.manifest:
                    claim(root, self.command)
                listed = old.files if old is not None else ()
                stale = [inside(root, f) for f in listed
                         if f not in written and any(_matches(f, pat) for pat in self.owned)]
                if self.manifest:   # intent first: a kill during the renames leaves nothing unlisted
                    _write_manifest(root, self.command, set(listed) | set(written))
                targets = []
                for tmp, target in self._pending:
                    _replace(tmp, target)
                    targets.append(target)
                self._pending = []
                for f in stale:
                    if f.is_file() or f.is_symlink():
                        _remove_path(f)
                _remove_empty((d for f in stale for d in f.parents if root in d.parents), root=root)
                if self.manifest:
                    gone = {f.relative_to(root).as_posix() for f in stale}
                    _write_manifest(root, self.command, (set(listed) - gone) | set(written))
            except OSError as exc:
                self.abort()
                raise write_error(getattr(exc, "filename", None) or root, exc) from None
            except BaseException:
                self.abort()
                raise
        self._done = True
        return targets

    def abort(self) -> None:
        """Remove the staged temporaries and the folders staged for them that are still empty
        (the folder's previous files are untouched)."""
        for tmp, _ in self._pending:
            _remove_path(tmp)
        self._pending = []
        _remove_empty(self._created)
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


def replace_folder(root: str | Path, relative: str | Path, fill: Callable[[Path], None]) -> Path:
    """Replace the folder ``root/relative`` whole: ``fill(staging)`` writes the new one beside it,
    then two renames (in :func:`rq4verify._shutdown.critical`) swap it in; the old folder goes
    whole after. Returns the folder.

    The staging and the old folder are named with :data:`TEMP_PREFIX` and registered in
    flight: a failure or a forced exit removes them, and after ``kill -9`` the next command
    in the output folder does (a kill between the renames leaves no folder at its place, so
    its owner computes it again). Every path goes through the output-root guard.
    """
    target = inside(root, relative)
    parent = ensure_dir(target.parent)
    staging = inside(root, parent / (staging_name(target.name) + ".new"))
    old = inside(root, parent / (staging_name(target.name) + ".old"))
    pid = os.getpid()
    _IN_FLIGHT[str(staging)] = _IN_FLIGHT[str(old)] = pid
    try:
        fill(staging)
        with critical():
            if os.path.lexists(target):
                os.replace(target, old)
            os.replace(staging, target)
        _IN_FLIGHT.pop(str(staging), None)
    except OSError as exc:
        _remove_path(staging)
        _IN_FLIGHT.pop(str(old), None)
        raise write_error(target, exc) from None
    except BaseException:
        _remove_path(staging)
        _IN_FLIGHT.pop(str(old), None)
        raise
    _remove_path(old)
    return target


# --- output folders -----------------------------------------------------------------------

def remove_stale_temporaries(root: str | Path, older_than: float) -> int:
    """Remove the temporaries a killed command left under ``root``; returns how many.

    Every file and folder whose name starts with :data:`TEMP_PREFIX` and that was last
    modified before ``older_than`` (seconds since the epoch: when the caller took the
    folder's lock, so every one is a dead command's) goes, each through the output-root
    guard. Symbolic links are not followed. Only safe while holding the folder's lock.
    """
    base = Path(root).resolve()
    n = 0
    for dirpath, dirnames, filenames in os.walk(base):
        for name in [d for d in dirnames if d.startswith(TEMP_PREFIX)] + [
                f for f in filenames if f.startswith(TEMP_PREFIX)]:
            path = os.path.join(dirpath, name)
            try:
                if os.lstat(path).st_mtime >= older_than:
                    continue
            except OSError:
                continue
            # the guard: a link is removed itself (not what it points to), so its folder is checked
            inside(base, os.path.dirname(path) if os.path.islink(path) else path)
            _remove_path(path)
            n += 1
        dirnames[:] = [d for d in dirnames if not d.startswith(TEMP_PREFIX)]
    return n


#: Output folders this process holds the lock of: (st_dev, st_ino) -> nesting depth (the
#: command locks --out, and run_sweep / run_batch lock their folder again).
_HELD: dict[tuple[int, int], int] = {}


def _lock(p: Path, on_wait: Callable[[Path], None] | None) -> tuple[int, list[Path]]:
    """Open ``p`` and take its lock (waiting, a safe point every :data:`LOCK_POLL_S`); the fd and
    the folders created for it."""
    created = _missing_ancestors(p)
    ensure_dir(p)
    while True:
        try:
            fd = os.open(p, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        except OSError as exc:
            raise InputError(f"cannot open output directory '{p}': {exc.strerror}; "
                             f"choose a writable --out") from None
        try:
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    if on_wait is not None:
                        on_wait(p)
                        on_wait = None
                    check_interrupt()
                    time.sleep(LOCK_POLL_S)
        except BaseException:
            os.close(fd)
            raise
        # the holder we waited for may have removed the folder: start again on the new one
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(p))
        except OSError:
            same = False
        if same:
            return fd, created
        os.close(fd)
        created = _missing_ancestors(p)
        ensure_dir(p)


@contextlib.contextmanager
def output_folder(path: str | Path, on_wait: Callable[[Path], None] | None = None,
                  command: str | None = None):
    """Create ``path`` and hold an exclusive lock on it for the ``with`` block; yields the Path.

    A second process asking for the same folder waits until the first is
    done (``on_wait(path)`` is called once, e.g. to say so); within one
    process the lock nests. With ``command`` (``"sweep"``), the folder is
    claimed for it (:func:`claim`: another command's results are refused) and
    the temporaries a killed command left are removed
    (:func:`remove_stale_temporaries`). If the block raises, the folders
    created meanwhile are removed again when they are still empty (a failed
    run leaves no empty ``--out`` nor an empty ``figures/``).
    """
    p = Path(path)
    created = _missing_ancestors(p)
    ensure_dir(p)
    st = os.stat(p)
    ident = (st.st_dev, st.st_ino)
    fd = None
    outermost = ident not in _HELD
    if not outermost:
        _HELD[ident] += 1
    else:
        if fcntl is not None:
            fd, created_here = _lock(p, on_wait)
            created = created or created_here
            st = os.fstat(fd)
            ident = (st.st_dev, st.st_ino)
        if not _HELD:
            _CREATED.clear()
        _HELD[ident] = 1
    try:
        if outermost and command is not None:
            try:
                claim(p, command)
                remove_stale_temporaries(p, older_than=time.time())
            except BaseException:
                _remove_empty(created)
                raise
        yield p
    except BaseException:
        if _HELD.get(ident) == 1:
            _remove_empty(_CREATED, root=p)
            _remove_empty(created)   # deepest first; stops at the first non-empty one
        raise
    finally:
        _HELD[ident] -= 1
        if not _HELD[ident]:
            del _HELD[ident]
        if not _HELD:
            _CREATED.clear()
        if fd is not None:
            os.close(fd)
