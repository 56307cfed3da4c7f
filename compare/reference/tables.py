"""The seed report's printed cells (``compare/data/seed_tables.toml``) and their precision.

One loader (:func:`load_seed_tables`) and one precision rule
(:func:`rq4verify.linear.precision.printed_tolerance`, re-exported here)
for every comparison with the report: the linear re-computation
(:mod:`rq4verify.compare.reference.seed`), the JSBSim step/ramp runs
(:mod:`~rq4verify.compare.reference.steps`) and the frequency responses
(:mod:`~rq4verify.compare.reference.magnitudes`).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from rq4verify.linear.precision import printed_tolerance

__all__ = ["SeedEntry", "printed_tolerance", "load_seed_tables", "seed_entries", "load_seed_findings"]


@dataclass(frozen=True)
class SeedEntry:
    """One printed cell of the report's tables (see ``compare/data/seed_tables.toml``)."""

    table: str
    quantity: str
    symbol: str
    printed: str
    unit: str
    function: str
    kind: str
    given: bool = True
    note: str | None = None

    @property
    def value(self) -> float:
        """The printed number (``~`` dropped)."""
        return float(self.printed.lstrip("~"))

    @property
    def tolerance(self) -> float:
        """Half a unit of the last printed significant digit (one unit for ``~`` values)."""
        return printed_tolerance(self.printed)


@lru_cache(maxsize=1)
def load_seed_tables() -> tuple[SeedEntry, ...]:
    """All transcribed cells of Tables 4.1-5.16, in table order (read once)."""
    text = resources.files("rq4verify.compare").joinpath("data/seed_tables.toml").read_text(encoding="utf-8")
    return tuple(SeedEntry(**e) for e in tomllib.loads(text)["entry"])


def seed_entries(*kinds: str) -> tuple[SeedEntry, ...]:
    """The printed (``given``) cells of the given kinds (``"step"``, ``"bode_magnitude"``, ...)."""
    return tuple(e for e in load_seed_tables() if e.given and e.kind in kinds)


@lru_cache(maxsize=1)
def load_seed_findings() -> dict:
    """``compare/data/seed_findings.toml``: the numbers of the investigations behind the verdicts."""
    text = resources.files("rq4verify.compare").joinpath("data/seed_findings.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)
