"""The bare airframe over an excited range (nonlinear/excited_range.py): breakpoint detection on
constructed slopes, and a fleet table's breakpoint found where the table has it."""

from __future__ import annotations

import math

import numpy as np
import pytest

excited = pytest.importorskip("rq4verify.nonlinear.excited_range")
pytestmark = pytest.mark.jsbsim


def test_one_slope_jump_among_even_changes_is_a_breakpoint():
    grid = np.linspace(-1.0, 1.0, 9)
    smooth = 2.0 + 0.1 * (grid[:-1] + grid[1:]) / 2          # a quadratic: slopes change evenly
    assert excited._kink(grid, smooth) is None
    kinked = np.where(grid[:-1] < 0.25, 2.0, 2.5)             # a linear table with a breakpoint at 0.25
    assert excited._kink(grid, kinked) == int(np.nonzero(grid == 0.25)[0][0])
    assert excited._kink(grid, np.full(8, 3.0)) is None       # linear over the range


def test_the_c172x_yaw_moment_breaks_at_zero_sideslip():
    """JSBSim's c172x: its total Cn has one-sided beta slopes 0.0648 and 0.0615 either side of
    beta = 0 (its trim), measured where JSBSim evaluates it; inside a range across it the
    breakpoint is found at the trim and the slopes either side of it kept."""
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear import jsbsim_model

    spec = jsbsim_model.resolve_model("jsbsim:c172x")
    with jsbsim_model.load_jsbsim_aircraft(spec) as model:
        jsbsim_model.trim_jsbsim(model, FlightCondition.from_isa(1219.2, 100.0))
        b0 = model.fdm["aero/beta-rad"]
        r, = excited.range_slopes(model, {"beta": (-math.radians(0.5), math.radians(0.5))}, {"beta": ("Cn",)})
    assert r.kink_at == pytest.approx(b0, abs=1e-9)
    assert r.slope_below == pytest.approx(0.0648, abs=5e-4) and r.slope_above == pytest.approx(0.0615, abs=5e-4)
    assert r.kink_difference == pytest.approx(0.051, abs=0.003)
    assert r.grid[0] == pytest.approx(b0 - math.radians(0.5)) and r.grid[-1] == pytest.approx(b0 + math.radians(0.5))


def test_a_generated_linear_airframe_has_no_breakpoint(rq4a, tmp_path):
    """The RQ-4A this project writes is linear in beta: no breakpoint, no departure from the tangent."""
    from rq4verify.aircraft_xml import write_aircraft
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear import jsbsim_model

    write_aircraft(rq4a, tmp_path)
    spec = jsbsim_model.resolve_model("jsbsim:rq4a", tmp_path)
    with jsbsim_model.load_jsbsim_aircraft(spec) as model:
        jsbsim_model.trim_jsbsim(model, FlightCondition.named(rq4a, "mission"))
        slopes = excited.range_slopes(model, {"beta": (-math.radians(1.0), math.radians(1.0))},
                                      {"beta": ("CY", "Cn")})
    for r in slopes:
        assert r.kink_at is None, r
        assert r.departure < 1e-3, r
