"""Atomic output writing: a reader never sees a half-written file."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from linear.errors import InputError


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


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path`` and rename it into place."""
    p = Path(path)
    ensure_dir(p.parent)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return p


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Text version of :func:`atomic_write_bytes` (UTF-8)."""
    return atomic_write_bytes(path, text.encode("utf-8"))
