"""Names that become file or folder names, and output paths that must stay inside ``--out``.

One rule for every name that reaches a path: the aircraft name (the JSBSim
aircraft directory and XML file), the data file's condition names (``steps
--out`` file names), batch case ids (``cases/<id>/``, after expansion) and the
figure and history names of the reports. A *safe name* matches
:data:`SAFE_NAME_PATTERN` -- an ASCII letter or digit, then letters, digits,
``.``, ``_``, ``-`` or ``=`` -- and has at most :data:`MAX_NAME_LENGTH`
characters. It therefore holds no path separator, no ``..`` component, no NUL
or control character, cannot be absolute, and stays a valid file name (255
bytes on common file systems) with the prefixes and suffixes the writers add.

Names are checked when the file that defines them loads
(:func:`name_problem`); every output path is also resolved and checked to stay
inside its output folder when it is written (:func:`inside`), so a name that
slipped past the first check still cannot write elsewhere.
"""

from __future__ import annotations

import re
from pathlib import Path

from rq4verify.errors import InputError

__all__ = ["SAFE_NAME_PATTERN", "MAX_NAME_LENGTH", "SAFE_NAME_RULE", "name_problem", "inside"]

#: The characters of a safe name (ASCII only: one character is one byte).
SAFE_NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._=-]*")
#: Longest safe name [characters]: with the longest prefix/suffix a writer adds
#: (``<condition>_<input>_<model>.csv`` in ``steps --out``, ``.rq4verify-tmp-<name>.<16 hex>.tmp``
#: temporaries) a file name stays below the usual 255-byte limit.
MAX_NAME_LENGTH = 120
#: The rule in words, for error messages.
SAFE_NAME_RULE = (f"1 to {MAX_NAME_LENGTH} ASCII letters, digits, '.', '_', '-' or '=', "
                  f"starting with a letter or digit")


def name_problem(value) -> str | None:
    """Why ``value`` is not a safe name (None if it is one)."""
    if not isinstance(value, str):
        return f"must be a string, got {type(value).__name__}"
    if not value:
        return "is empty"
    if len(value) > MAX_NAME_LENGTH:
        return f"is {len(value)} characters long, more than {MAX_NAME_LENGTH}"
    if not SAFE_NAME_PATTERN.fullmatch(value):
        return f"{_shown(value)} is not a safe name"
    return None


def _shown(value: str) -> str:
    """``value`` quoted for a one-line message (control characters escaped, long names cut)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def inside(root: str | Path, relative: str | Path) -> Path:
    """``root / relative``, resolved; InputError naming it if it would leave ``root``.

    The one output-root guard: every file and folder a command creates, removes or lists
    under its output folder goes through here first (:mod:`rq4verify._io`: output sets,
    atomic files, the sweep's points, the batch's case folders, the clean-up of stale
    temporaries and of stale files). Symbolic links are followed: a link inside ``root``
    pointing elsewhere is refused like ``..``. ``relative`` may also be an absolute path
    below ``root``.
    """
    base = Path(root).resolve()
    rel = str(relative)
    if "\x00" in rel:
        raise InputError(f"output file name {_shown(rel)} contains a NUL character")
    target = (base / relative).resolve()
    if target != base and base not in target.parents:
        raise InputError(f"output path '{_shown(rel)}' resolves to '{target}', outside the output folder "
                         f"'{base}': a name climbs out of it or a symbolic link inside it points "
                         f"elsewhere; remove the link or choose another --out (names that reach "
                         f"file names must be {SAFE_NAME_RULE})")
    return target
