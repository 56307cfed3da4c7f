"""JSBSim level trim of the generated RQ-4A (FGTrim full trim)."""

import json
import math

import pytest

from rq4verify.compare.cli import main
from rq4verify.linear import units
from rq4verify.linear.errors import TrimError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.nonlinear.trim import TRIM_TOL_FT_S2, TRIM_TOL_RAD_S2, trim_in_jsbsim


@pytest.fixture(scope="module")
def trims(rq4a, tmp_path_factory):
    return {name: trim_in_jsbsim(rq4a, FlightCondition.named(rq4a, name), tmp_path_factory.mktemp(name))
            for name in ("seed", "mission")}


@pytest.mark.parametrize("name", ["seed", "mission"])
def test_trim_converges_level(trims, name):
    t = trims[name]
    assert t.converged
    assert abs(t.udot_mps2) <= TRIM_TOL_FT_S2 * units.M_PER_FT
    assert abs(t.wdot_mps2) <= TRIM_TOL_FT_S2 * units.M_PER_FT
    assert abs(t.qdot_rad_s2) <= TRIM_TOL_RAD_S2
    assert abs(t.theta_rad - t.alpha_rad) < 1e-9          # level: gamma = 0
    assert abs(t.phi_rad) < 1e-9
    assert t.speed_mps == pytest.approx(320.0 * units.MPS_PER_KT, rel=1e-12)
    # JSBSim's ISA at the geometric altitude vs linear.units: constants differ by < 1e-5 relative
    assert t.density_kg_m3 == pytest.approx(t.condition.density_kg_m3, rel=1e-5)
    assert t.altitude_m == pytest.approx(t.condition.altitude_m, abs=1e-6)


def test_seed_trim_is_the_reference_point(trims, rq4a):
    """At 10,000 ft / 320 kt the trim is the report's reference: alpha = alpha_ref, C_L = C_Ls."""
    t = trims["seed"]
    # FGTrim's w-dot tolerance 1e-3 ft/s^2 over Z_alpha/m ~ 420 m/s^2/rad: ~7e-7 rad
    assert abs(t.alpha_rad - rq4a.reference.alpha_rad) < 2e-6
    assert t.CL == pytest.approx(0.154, abs=1e-3)
    assert abs(t.elevator_rad) < 1e-5
    assert t.CD == pytest.approx(rq4a.reference.CD, abs=1e-6)


def test_mission_trim_matches_analytic(trims, rq4a):
    from rq4verify.linear.model import trim_analytic as analytic_trim
    t = trims["mission"]
    c = FlightCondition.from_isa(10000.0, 320.0, density_kg_m3=t.density_kg_m3,
                                 gravity_mps2=t.gravity_mps2)
    a = analytic_trim(rq4a, c)
    # differences allowed by FGTrim's tolerances (1e-3 ft/s^2 -> ~1e-6 rad, 1e-4 rad/s^2 in q-dot)
    assert t.alpha_rad == pytest.approx(a.alpha_rad, abs=5e-6)
    assert t.elevator_rad == pytest.approx(a.elevator_rad, abs=2e-5)
    assert t.thrust_N == pytest.approx(a.thrust_N, rel=1e-4)
    assert t.CL == pytest.approx(0.3363, abs=1e-4)


@pytest.mark.parametrize("speed_kt, why", [(60.0, "alpha"), (600.0, "thrust")])
def test_impossible_trims_fail_cleanly(rq4a, tmp_path, speed_kt, why):
    with pytest.raises(TrimError) as exc:
        trim_in_jsbsim(rq4a, FlightCondition.from_isa(10000.0, speed_kt), tmp_path)
    msg = str(exc.value)
    assert "10000 m" in msg and f"{speed_kt:.1f} kt" in msg and why in msg


def test_fgtrim_failure_is_trimerror(rq4a, tmp_path):
    """A case the pre-check lets through but FGTrim cannot trim (slightly negative drag needed)."""
    with pytest.raises(TrimError, match="FGTrim failed at .*180.0 kt.*not converged"):
        trim_in_jsbsim(rq4a, FlightCondition.from_isa(3048.0, 180.0), tmp_path)


def test_cli_trim_json(capsys):
    assert main(["trim", "--condition", "seed", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("condition", "converged", "alpha_deg", "theta_deg", "elevator_deg", "throttle",
                "thrust_N", "CL", "CD", "density_kg_m3"):
        assert key in d
    assert d["converged"] is True
    assert d["CL"] == pytest.approx(0.154, abs=1e-3)


def test_cli_trim_failure_exit_2(capsys):
    assert main(["trim", "--altitude-m", "10000", "--speed-kt", "600"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no level trim" in err[0]
