"""The export formats and the choice of one from a file name (numpy-free).

Defined here, not in :mod:`rq4verify.linear.export` (which re-exports them), so that
the command line's parser offers ``--format`` and checks ``--out`` before any work
without importing the numerical stack (``rq4-verify export --help`` imports no numpy;
tested).
"""

from __future__ import annotations

from pathlib import Path

from .errors import InputError

__all__ = ["EXPORT_FORMATS", "format_from_path"]

#: Formats :func:`rq4verify.linear.export.render` writes, by file suffix.
EXPORT_FORMATS = ("json", "mat", "py")


def format_from_path(path: str | Path, fmt: str | None = None) -> str:
    """The export format: ``fmt`` if given, else the suffix of ``path``.

    Raises
    ------
    InputError
        Unknown format, no recognizable suffix, or a format that contradicts a
        recognizable suffix (``--format mat --out model.json``).
    """
    suffix = Path(path).suffix.lower().lstrip(".")
    if fmt is not None:
        if fmt not in EXPORT_FORMATS:
            raise InputError(f"--format must be one of {', '.join(EXPORT_FORMATS)}, got '{fmt}'")
        if suffix in EXPORT_FORMATS and suffix != fmt:
            raise InputError(f"--format {fmt} contradicts --out '{path}' (a .{suffix} file); "
                             f"drop --format or name the file .{fmt}")
        return fmt
    if suffix not in EXPORT_FORMATS:
        raise InputError(f"cannot tell the format of --out '{path}': give --format "
                         f"{'|'.join(EXPORT_FORMATS)} or a file ending in "
                         f"{', '.join('.' + f for f in EXPORT_FORMATS)}")
    return suffix
