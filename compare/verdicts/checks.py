"""Pass/fail checks with their tolerances: the currency of reports and summaries."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Check:
    """One verified quantity.

    Attributes
    ----------
    name : str
        Stable identifier, e.g. ``"modes.short_period.wn_rad_s"``.
    stage : str
        Pipeline stage that produced it (``linearization``, ``time_domain``, ...).
    value : float or None
        The measured discrepancy or value, in ``unit``.
    tolerance : float or None
        Largest acceptable ``value`` (checks compare ``|value| <= tolerance``).
    unit : str
        Unit of ``value`` and ``tolerance`` (``"%"`` for relative differences).
    passed : bool
    reference : float or None
        The value compared against (e.g. the analytic one), for the record.
    measured : float or None
        The value measured (e.g. JSBSim's), for the record.
    note : str
        What was compared, and why the tolerance is what it is.
    """

    name: str
    stage: str
    value: float | None
    tolerance: float | None
    unit: str
    passed: bool
    reference: float | None = None
    measured: float | None = None
    note: str = ""

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        for k, v in d.items():
            if isinstance(v, float) and not math.isfinite(v):
                d[k] = None
        return d


def relative_check(name: str, stage: str, measured: float, reference: float, tolerance_pct: float,
                   note: str = "") -> Check:
    """|measured / reference - 1| in % against ``tolerance_pct``."""
    value = abs(measured / reference - 1.0) * 100.0 if reference else math.inf
    return Check(name=name, stage=stage, value=value, tolerance=tolerance_pct, unit="%",
                 passed=bool(value <= tolerance_pct), reference=reference, measured=measured, note=note)


def absolute_check(name: str, stage: str, measured: float, reference: float, tolerance: float,
                   unit: str, note: str = "") -> Check:
    """|measured - reference| in ``unit`` against ``tolerance``."""
    value = abs(measured - reference)
    return Check(name=name, stage=stage, value=value, tolerance=tolerance, unit=unit,
                 passed=bool(value <= tolerance), reference=reference, measured=measured, note=note)


def check_margin(check: Check) -> float:
    """How close a check is to its tolerance: |value| / tolerance (1 at it, above 1 failed).

    A check without a value, or with no (or a zero) tolerance, has an infinite
    margin: it ranks first among the "worst" checks of a sweep point or batch case.
    """
    if check.value is None or not check.tolerance:
        return math.inf
    return abs(check.value) / check.tolerance
