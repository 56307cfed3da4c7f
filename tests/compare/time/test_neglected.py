"""compare.time.neglected: the lateral model's leading neglected terms along its own response."""

import math

import numpy as np
import pytest

from rq4verify.compare.time.neglected import channel_error_estimate, lateral_neglected_error
from rq4verify.compare.time.simulation import linear_response
from rq4verify.linear import load_aircraft
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.signals import InputSignal


def _model(name, cond):
    ac = load_aircraft(name)
    return build_linear_model(ac, FlightCondition.named(ac, cond))


def _response(model, surface, amp_deg, t_end_s):
    t = np.arange(0.0, t_end_s + 1e-9, 0.05)
    return linear_response(model, [InputSignal.from_degrees(surface, "step", amp_deg)], t, 1.0 / 120.0)


@pytest.mark.parametrize("name, cond", [("b747", "fc9"), ("navion", "h500")])
def test_gravity_term_scales_as_the_cube_of_the_input(name, cond):
    """beta's forcing (g cos(theta0)/V)(sin phi - phi) ~ -phi^3/6: the error estimate grows as
    the input cubed, relative to beta's range as its square (the theta0 kinematic terms r phi^2
    grow the same way)."""
    m = _model(name, cond)
    small, big = (lateral_neglected_error(m, _response(m, "rudder", a, 20.0)) for a in (0.01, 0.1))
    for col in ("beta_deg", "p_dps", "r_dps"):
        ratio = big.nrmse[col][-1] / small.nrmse[col][-1]
        assert ratio == pytest.approx(100.0, rel=1e-3), col


def test_estimate_is_zero_when_phi_stays_zero():
    m = _model("b747", "fc9")
    lin = _response(m, "rudder", 0.1, 10.0)
    lin["phi_deg"] = 0.0
    est = channel_error_estimate(m, lin, 10.0)
    assert max(est.values()) == 0.0


def test_b747_rudder_step_estimate_is_the_measured_order():
    """The 747 FC9's 0.1 deg rudder step over its 24.6 s window (phi reaches 5.7 deg): the estimate
    of beta's NRMSE is 0.036 %; JSBSim measured 0.054 % (AB3, baseline subtracted; the rest is
    terms the estimate leaves out): the same order, two orders below the 1 % tolerance."""
    m = _model("b747", "fc9")
    lin = _response(m, "rudder", 0.1, 24.6)
    assert math.radians(np.abs(lin["phi_deg"]).max()) == pytest.approx(0.1, rel=0.05)
    est = channel_error_estimate(m, lin, 24.6)
    assert 1e-4 < est["beta_deg"] < 1e-3
