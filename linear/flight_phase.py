"""MIL-F-8785C Flight Phase Categories (8785C 1.4), without numpy.

Defined here, not in :mod:`rq4verify.linear.flying_qualities` (which re-exports them),
so that the command line's parser can offer ``--category`` without importing the
numerical stack (``rq4-verify <cmd> --help`` imports no numpy; tested).
"""

from __future__ import annotations

__all__ = ["CATEGORIES", "DEFAULT_CATEGORY"]

#: Flight Phase Categories (8785C 1.4).
CATEGORIES = ("A", "B", "C")
#: Default category: B, the cruise (CR) and loiter (LO) phases of a long-endurance aircraft.
DEFAULT_CATEGORY = "B"
