"""The rules that name a failed check's measured cause (compare/verdicts/causes.py) and the
linearity envelope's limit, on constructed measurements with known answers."""

from __future__ import annotations

import pytest

from rq4verify.compare.verdicts.causes import (ENGINE_SHARE, Cause, envelope_limit, named_causes,
                                               with_causes)
from rq4verify.compare.verdicts.checks import Check, not_judged_check


def _failed(value_pct=2.5, tol_pct=1.0):
    return Check("time.elevator_step.q_dps.nrmse", "time_domain", value_pct, tol_pct, "%", False, note="n")


def test_a_departure_is_named_only_from_the_tolerance_up():
    """A coefficient that departs by delta over the range moves the response by at most about delta:
    below the 1 % tolerance it cannot explain the check, from it on it can."""
    below = Cause("curvature", 0.0099, "curvature 0.99 %")
    at = Cause("breakpoint", 0.010, "breakpoint 1.0 %")
    above = Cause("mach", 0.05, "Mach 5 %")
    named = named_causes(_failed(), "q_dps", [below, at, above])
    assert named == (above, at)     # largest share first


def test_a_correction_is_named_when_it_removes_half_of_the_excess():
    engine = Cause("engine", ENGINE_SHARE, "engine", ("q_dps",))
    weak = Cause("coupling", ENGINE_SHARE - 1e-9, "coupling", ("q_dps",))
    elsewhere = Cause("engine", 0.9, "engine on u", ("u_mps",))
    assert named_causes(_failed(), "q_dps", [engine, weak, elsewhere]) == (engine,)


def test_passed_and_not_judged_checks_carry_no_cause():
    big = [Cause("mach", 1.0, "Mach")]
    ok = Check("x", "s", 0.5, 1.0, "%", True)
    nj = not_judged_check("y", "s", "%", "beyond every class")
    assert named_causes(ok, "q_dps", big) == () and named_causes(nj, "q_dps", big) == ()
    assert with_causes(ok, "q_dps", big) == (ok, ())


def test_with_causes_writes_the_cause_or_the_largest_candidate():
    check, named = with_causes(_failed(), "q_dps", [Cause("breakpoint", 0.04, "table breakpoint X")])
    assert named and check.note.endswith("measured cause: table breakpoint X") and not check.passed
    check, named = with_causes(_failed(), "q_dps", [Cause("curvature", 0.002, "curvature 0.2 %"),
                                                    Cause("curvature", 0.004, "curvature 0.4 %")])
    assert named == () and "no measured candidate reaches the tolerance (largest: curvature 0.4 %)" in check.note
    check, _ = with_causes(_failed(), "q_dps", [])
    assert check.note.endswith("no measured candidate reaches the tolerance")


def test_a_tolerance_in_absolute_units_is_compared_as_it_is():
    check = Check("c", "s", 0.02, 0.005, "-", False)
    assert named_causes(check, "zeta", [Cause("mach", 0.006, "m")]) != ()
    assert named_causes(check, "zeta", [Cause("mach", 0.004, "m")]) == ()


@pytest.mark.parametrize("points, tol, expected", [
    ([(0.1, 0.002), (0.3, 0.006), (1.0, 0.02), (2.0, 0.05)], 0.01, 0.3),
    ([(0.1, 0.002), (0.3, 0.006), (1.0, 0.02), (2.0, 0.05)], 0.03, 1.0),
    ([(0.1, 0.02)], 0.01, None),                                   # beyond at the smallest
    ([(1.0, 0.005), (0.1, 0.001), (2.0, 0.02), (3.0, 0.004)], 0.01, 1.0),   # stops at the first excess
])
def test_envelope_limit(points, tol, expected):
    assert envelope_limit(points, tol) == expected


def test_the_mirrored_steps_part_is_named_on_the_tolerance_bound():
    """``amplitude``: a part of the error no linear model can remove; named from the tolerance up,
    like a departure, and ordered after the departures on a tie."""
    from rq4verify.compare.verdicts.causes import CAUSE_KINDS
    below = Cause("amplitude", 0.0099, "mirror 0.99 %", ("q_dps",))
    at = Cause("amplitude", 0.010, "mirror 1.0 %", ("q_dps",))
    other = Cause("amplitude", 0.5, "mirror on u", ("u_mps",))
    assert named_causes(_failed(), "q_dps", [below, at, other]) == (at,)
    assert CAUSE_KINDS.index("breakpoint") < CAUSE_KINDS.index("amplitude") < CAUSE_KINDS.index("engine")
