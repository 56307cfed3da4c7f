"""Checks with their tolerances and their verdicts: the currency of reports and summaries.

:class:`Check` is one verified quantity; the rules that make one are few and generic:
:func:`within` (a measured error against a tolerance, the rule of nearly every check),
:func:`relative_check` and :func:`absolute_check` (a measured value against a reference), and
:func:`not_judged_check` (a planned check that could not be judged, with its reason).
The rooms of :mod:`rq4verify.compare.verdicts` apply them to each measurement.

A planned check ends in one of three states (:data:`CHECK_STATUSES`):

* ``passed``: judged, within its tolerance;
* ``failed``: judged, beyond it;
* ``not_judged``: it could not be judged, and says why (:attr:`Check.not_judged`, with the size
  that put it there, e.g. a response beyond the largest NRMSE class).

A not-judged check is never dropped and never counts as passed: every verdict line counts the
three (:class:`Verdict`), and a command with a not-judged check exits
:data:`EXIT_NOT_JUDGED` unless the user allowed it (``--allow-not-judged``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Iterable

#: The states of a check, in the order verdict lines count them.
CHECK_STATUSES = ("passed", "failed", "not_judged")

#: Exit codes of a completed judging command (README, "Exit codes"): every check passed; a check
#: failed; no check failed but one or more could not be judged (0 with ``--allow-not-judged``).
EXIT_OK, EXIT_CHECK_FAILED, EXIT_NOT_JUDGED = 0, 1, 3


@dataclass(frozen=True)
class Check:
    """One verified quantity.

    Parameters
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
        Judged and within the tolerance (False for a failed or a not-judged check).
    reference : float or None
        The value compared against (e.g. the analytic one), for the record.
    measured : float or None
        The value measured (e.g. JSBSim's), for the record.
    note : str
        What was compared, and why the tolerance is what it is.
    not_judged : str
        Empty for a judged check; otherwise why it could not be judged, with the size that put it
        there (then ``passed`` is False and :attr:`status` is ``"not_judged"``).

    Raises
    ------
    ValueError
        A check that is not judged and passed.

    Examples
    --------
    >>> from rq4verify import Check
    >>> k = Check("modes.short_period.wn_rad_s", "linearization", value=0.02, tolerance=0.5,
    ...           unit="%", passed=True)
    >>> k.status, k.describe()
    ('passed', 'modes.short_period.wn_rad_s: 0.020 % <= 0.500 %')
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
    not_judged: str = ""

    def __post_init__(self):
        if self.not_judged and self.passed:
            raise ValueError(f"check {self.name}: a check that is not judged cannot pass")

    @property
    def status(self) -> str:
        """``"passed"``, ``"failed"`` or ``"not_judged"`` (:data:`CHECK_STATUSES`)."""
        return "not_judged" if self.not_judged else "passed" if self.passed else "failed"

    def to_dict(self) -> dict:
        """The check as plain JSON-ready data (``summary.json``'s ``checks``).

        Returns
        -------
        dict
            The fields (a non-finite number as None) and ``status``.
        """
        d = dataclasses.asdict(self)
        for k, v in d.items():
            if isinstance(v, float) and not math.isfinite(v):
                d[k] = None
        d["status"] = self.status
        return d

    def describe(self, note: bool = True) -> str:
        """One line for a person.

        Parameters
        ----------
        note : bool
            Append the note in parentheses.

        Returns
        -------
        str
            The name, the verdict with its numbers at the tolerance's precision
            (:func:`format_value`) or the reason of a not-judged check, and the note.
        """
        if self.not_judged:
            what = f"not judged: {self.not_judged}"
        else:
            op = "<=" if self.passed else ">"
            what = (f"{format_value(self.value, self.tolerance)} {self.unit} {op} "
                    f"{format_value(self.tolerance, self.tolerance)} {self.unit}")
        return f"{self.name}: {what}" + (f" ({self.note})" if note and self.note else "")


def not_judged_check(name: str, stage: str, unit: str, reason: str, *, value: float | None = None,
                     tolerance: float | None = None, note: str = "", reference: float | None = None,
                     measured: float | None = None) -> Check:
    """A planned check that could not be judged: ``reason`` says why, with the size that put it there."""
    if not reason:
        raise ValueError(f"check {name}: a not-judged check needs its reason")
    return Check(name=name, stage=stage, value=value, tolerance=tolerance, unit=unit, passed=False,
                 reference=reference, measured=measured, note=note, not_judged=reason)


def check_passes(value: float | None, tolerance: float | None) -> bool:
    """The verdict of a judged check from its values alone: ``|value| <= tolerance``.

    No value, no tolerance or a non-finite value fails (a check that could not be judged says
    so in :attr:`Check.not_judged` instead). What a reused batch case's checks are judged by
    (:mod:`rq4verify.compare.runs.batch`): a stored ``passed`` is never taken;
    ``tests/compare/runs/test_cache.py`` checks that every check of a main job follows it (a check scaled for
    the record, :func:`within`, is judged on its unscaled numbers: the two agree but at a rounding
    of the scale exactly at the tolerance).
    """
    if value is None or tolerance is None:
        return False
    return bool(abs(value) <= tolerance)


def within(name: str, stage: str, error: float | None, tolerance: float, unit: str, *, scale: float = 1.0,
           reference: float | None = None, measured: float | None = None, note: str = "") -> Check:
    """|``error``| against ``tolerance`` (both in the measurement's unit; ``scale`` converts both
    for the record, e.g. 100 for a relative error shown in %). The verdict is taken on the
    unscaled numbers. ``error`` None (nothing was measured) does not pass."""
    if error is None:
        return Check(name=name, stage=stage, value=None, tolerance=scale * tolerance, unit=unit, passed=False,
                     reference=reference, measured=measured, note=note)
    return Check(name=name, stage=stage, value=scale * abs(error), tolerance=scale * tolerance, unit=unit,
                 passed=bool(abs(error) <= tolerance), reference=reference, measured=measured, note=note)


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


def format_value(value: float | None, tolerance: float | None = None) -> str:
    """``value`` as a person reads it next to ``tolerance``: two digits beyond the tolerance's
    leading one (4.47 against 3, 0.274 against 0.2, 0.0123 against 0.01); four significant
    digits without a tolerance. ``None`` or a non-finite value reads ``n/a``.

    The one formatting rule of user-facing check numbers (verdict lines, the report, sweep and
    batch tables), so that a number never carries more digits than its tolerance can judge.
    """
    if value is None or not math.isfinite(value):
        return "n/a"
    if tolerance is None or not math.isfinite(tolerance) or tolerance <= 0.0:
        return f"{value:.4g}"
    decimals = max(0, 2 - math.floor(math.log10(tolerance)))
    return f"{value:.{decimals}f}"


@dataclass(frozen=True)
class Verdict:
    """The counts of a set of checks and what they mean (every verdict line, exit code and summary).

    Attributes
    ----------
    n_passed, n_failed, n_not_judged : int
    """

    n_passed: int
    n_failed: int
    n_not_judged: int

    @classmethod
    def of(cls, checks: Iterable[Check]) -> "Verdict":
        counts = {s: 0 for s in CHECK_STATUSES}
        for c in checks:
            counts[c.status] += 1
        return cls(counts["passed"], counts["failed"], counts["not_judged"])

    @property
    def n_checks(self) -> int:
        return self.n_passed + self.n_failed + self.n_not_judged

    @property
    def passed(self) -> bool:
        """Every check judged and passed."""
        return self.n_failed == 0 and self.n_not_judged == 0

    @property
    def word(self) -> str:
        """``PASS``, ``FAIL`` (a check failed) or ``NOT JUDGED`` (none failed, some not judged)."""
        return "FAIL" if self.n_failed else "NOT JUDGED" if self.n_not_judged else "PASS"

    def counts_text(self, what: str = "checks") -> str:
        """``"87 passed, 1 failed, 10 not judged of 98 checks"``."""
        return (f"{self.n_passed} passed, {self.n_failed} failed, {self.n_not_judged} not judged "
                f"of {self.n_checks} {what}")

    def line(self, what: str = "checks", where: str = "") -> str:
        """The verdict line: ``"FAIL: 87 passed, 1 failed, 10 not judged of 98 checks at ..."``."""
        return f"{self.word}: {self.counts_text(what)}" + (f" {where}" if where else "")

    def exit_code(self, allow_not_judged: bool = False) -> int:
        """:data:`EXIT_CHECK_FAILED` if a check failed, else :data:`EXIT_NOT_JUDGED` if one was not
        judged (:data:`EXIT_OK` when ``allow_not_judged``), else :data:`EXIT_OK`."""
        if self.n_failed:
            return EXIT_CHECK_FAILED
        if self.n_not_judged and not allow_not_judged:
            return EXIT_NOT_JUDGED
        return EXIT_OK

    def to_dict(self) -> dict:
        return {"n_checks": self.n_checks, "n_passed": self.n_passed, "n_failed": self.n_failed,
                "n_not_judged": self.n_not_judged, "verdict": self.word}
