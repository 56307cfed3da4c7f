"""Cache entries that say when they were edited, and the sample of reused entries computed again.

The sweep's points (``points/*.json``) and the batch's case records (``cases/<id>/case.json``)
are caches: a re-run reuses an entry whose key matches. What this module adds, and what
the README's Reliability section calls the trust model:

* :func:`seal` stores a digest of an entry's content in it (SHA-256 of its canonical JSON)
  and :func:`unseal` gives the content back only when the digest matches: an entry edited
  by hand (or torn, or written by another program) is a miss and is computed again.
  The digest is not a signature: whoever can write the folder can also write a matching
  digest. So
* the commands never take a stored verdict: a reused entry's status is derived again from
  its stored values against the current tolerances (the sweep's point checks, the batch's
  check values), so a planted entry cannot claim PASS for values that fail; and
* ``--verify-reused N`` computes :func:`sample` -- N reused entries drawn at random by the
  operating system's generator, so a planter cannot know which -- again and fails on any
  difference: a planted entry with plausible values that pass is caught with a probability
  that grows with N (all of them for N at least the number of reused entries).

Numpy-free.
"""

from __future__ import annotations

import hashlib
import json
import random

__all__ = ["DIGEST_KEY", "content_digest", "seal", "unseal", "sample", "changed_fields", "recomputation_difference"]

#: The key of an entry's digest.
DIGEST_KEY = "digest"


def content_digest(doc: dict) -> str:
    """``sha256:<hex>`` of ``doc``'s canonical JSON (sorted keys, no spaces, ASCII)."""
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return "sha256:" + hashlib.sha256(text.encode("ascii")).hexdigest()


def seal(doc: dict) -> dict:
    """``doc`` (plain JSON data) with its :func:`content_digest` under :data:`DIGEST_KEY`."""
    body = {k: v for k, v in doc.items() if k != DIGEST_KEY}
    return {**body, DIGEST_KEY: content_digest(body)}


def unseal(doc) -> dict | None:
    """The content of a sealed entry, or None when it is not one or its digest does not match."""
    if not isinstance(doc, dict) or not isinstance(doc.get(DIGEST_KEY), str):
        return None
    body = {k: v for k, v in doc.items() if k != DIGEST_KEY}
    try:
        return body if content_digest(body) == doc[DIGEST_KEY] else None
    except (TypeError, ValueError):
        return None


def sample(indices, n: int) -> list:
    """At most ``n`` of ``indices``, drawn at random by the operating system's generator
    (unpredictable from the folder's contents), in their order."""
    pool = sorted(indices)
    if n >= len(pool):
        return pool
    return sorted(random.SystemRandom().sample(pool, n))


def changed_fields(stored, recomputed) -> list[str]:
    """The dataclass fields taking part in ``==`` in which ``recomputed`` differs from ``stored``."""
    import dataclasses
    return [f.name for f in dataclasses.fields(stored)
            if f.compare and getattr(stored, f.name) != getattr(recomputed, f.name)]


def recomputation_difference(label: str, what: str, stored, recomputed) -> str | None:
    """How a reused entry differs from its recomputation (``--verify-reused``), or None.

    Parameters
    ----------
    label : str
        Names the entry (a case id, a model, a sweep point), put first.
    what : str
        Its kind (``"case"``, ``"model"``, ``"point"``).
    stored, recomputed : dataclass
        The entry as read from the cache and as computed again.

    Returns
    -------
    str or None
        ``"LABEL: stored WHAT differs from its recomputation in F1, F2"`` naming the
        :func:`changed_fields`; None when there is none.
    """
    changed = changed_fields(stored, recomputed)
    return f"{label}: stored {what} differs from its recomputation in {', '.join(changed)}" if changed else None
