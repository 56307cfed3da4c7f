"""Output helpers of the comparison layer: JSON-ready data and atomic files.

The atomic writers and :func:`to_jsonable` live in :mod:`rq4verify._io` (shared with
the XML writer and the model export); they are re-exported here for the commands and
reports.
"""

from __future__ import annotations

from rq4verify._io import atomic_write_bytes, atomic_write_text, ensure_dir, to_jsonable

__all__ = ["atomic_write_bytes", "atomic_write_text", "ensure_dir", "to_jsonable"]
