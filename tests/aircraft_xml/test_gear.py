"""The generated gear: placed from the aircraft's geometry, at rest on the ground, never in flight."""

import math
import xml.etree.ElementTree as ET

import pytest

from rq4verify.aircraft_xml import aircraft_files
from rq4verify.aircraft_xml.writer import (GEAR_CG_HEIGHT_CHORDS, GEAR_NOSE_SHARE, GEAR_TIP_BACK_DEG,
                                           gear_geometry)
from rq4verify.linear import load_aircraft, units
from rq4verify.linear.errors import TrimError
from rq4verify.linear.flight_condition import FlightCondition

AIRCRAFT = ("rq4a", "navion", "nt33a", "b747")


@pytest.mark.parametrize("name", AIRCRAFT)
def test_gear_is_placed_from_the_geometry(name):
    """CG height 0.8 chords, mains at a 15 deg tip-back angle, the nose carrying 10 %, in the XML."""
    ac = load_aircraft(name)
    g = gear_geometry(ac)
    assert g.cg_height_m == pytest.approx(GEAR_CG_HEIGHT_CHORDS * ac.geometry.chord_m, rel=1e-15)
    assert math.degrees(math.atan2(g.main_aft_m, g.cg_height_m)) == pytest.approx(GEAR_TIP_BACK_DEG, rel=1e-12)
    # moments about the CG at rest: nose share x nose arm = main share x main arm
    assert GEAR_NOSE_SHARE * g.nose_ahead_m == pytest.approx((1 - GEAR_NOSE_SHARE) * g.main_aft_m, rel=1e-12)
    assert sum(share for *_, share in g.contacts()) == pytest.approx(1.0, rel=1e-15)
    root = ET.fromstring(aircraft_files(ac)[f"aircraft/{name}/{name}.xml"].split("\n", 1)[1])
    contacts = root.find("ground_reactions").findall("contact")
    assert [c.get("name") for c in contacts] == ["NOSE", "LEFT_MAIN", "RIGHT_MAIN"]
    for c, (_, x_b, y_b, _) in zip(contacts, g.contacts()):
        loc = c.find("location")
        assert loc.get("unit") == "M"
        # structural frame: x aft, y right, z up
        assert float(loc.find("x").text) == pytest.approx(-x_b, rel=1e-15)
        assert float(loc.find("y").text) == pytest.approx(y_b, rel=1e-15)
        assert float(loc.find("z").text) == pytest.approx(-g.cg_height_m, rel=1e-15)


def test_reach_below_the_cg_follows_the_attitude():
    """Nose up lowers the mains: reach = x_m sin(theta) + h cos(theta); banked, a main wheel."""
    g = gear_geometry(load_aircraft("navion"))
    assert g.reach_below_cg_m() == pytest.approx(g.cg_height_m, rel=1e-15)
    th = math.radians(10.0)
    assert g.reach_below_cg_m(th) == pytest.approx(g.main_aft_m * math.sin(th) + g.cg_height_m * math.cos(th))
    ph = math.radians(30.0)
    assert g.reach_below_cg_m(0.0, ph) == pytest.approx(g.half_track_m * math.sin(ph)
                                                        + g.cg_height_m * math.cos(ph))


@pytest.mark.jsbsim
@pytest.mark.parametrize("name", ["navion", "b747"])
def test_aircraft_rests_on_its_gear(name, tmp_path):
    """Dropped 0.2 m onto flat ground at zero speed, it settles level on all three contacts, each
    compressed by the design's static deflection (the springs carry the weight as sized).

    Flown with JSBSim's default integrators, as plain JSBSim flies the written aircraft: with
    the validation set (AB3 on all four groups) at 1/120 s the stiff contacts do not settle
    (the Navion rocks on its mains, 0.0669/0.0720 m against 0.0695 m, still after 80 s); the
    project verifies free flight only, where AB3 is the better scheme."""
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS
    ac = load_aircraft(name)
    g = gear_geometry(ac)
    fdm = load_model(ac, tmp_path, integrators=JSBSIM_DEFAULTS).fdm
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/h-agl-ft"] = (g.cg_height_m + 0.2) * units.FT_PER_M
    fdm["ic/vt-kts"] = 0.0
    fdm.run_ic()
    for _ in range(int(10.0 / fdm.get_delta_t())):
        fdm.run()
    assert all(fdm[f"gear/unit[{i}]/WOW"] for i in range(3))
    for i in range(3):
        assert fdm[f"gear/unit[{i}]/compression-ft"] * units.M_PER_FT == pytest.approx(g.static_deflection_m,
                                                                                       rel=1e-3)
    assert fdm["position/h-agl-ft"] * units.M_PER_FT == pytest.approx(g.cg_height_m - g.static_deflection_m,
                                                                      abs=1e-4)
    assert abs(fdm["attitude/theta-deg"]) < 1e-3


@pytest.mark.jsbsim
def test_gear_clear_of_the_ground_in_flight_even_with_the_terrain_at_sea_level(tmp_path):
    """With JSBSim's default terrain (0 m) the Navion trims at 500 m: no contact touches; the
    gear reaches only 1.4 m below the CG."""
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.trim import trim_fdm
    ac = load_aircraft("navion")
    model = load_model(ac, tmp_path)
    trim = trim_fdm(model, FlightCondition.named(ac, "h500"), terrain_elevation_m=0.0)
    assert trim.converged
    fdm = model.fdm
    assert not any(fdm[f"gear/unit[{i}]/WOW"] for i in range(3))
    assert gear_geometry(ac).reach_below_cg_m(trim.theta_rad) < 1.5


@pytest.mark.jsbsim
def test_a_trim_on_the_ground_says_so(tmp_path):
    """The CG 1.0 m above the terrain, the gear reaching 1.39 m: the trim fails naming the contact."""
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.trim import trim_fdm
    ac = load_aircraft("navion")
    model = load_model(ac, tmp_path)
    cond = FlightCondition.from_isa(1.0, ac.reference.speed_kt)
    with pytest.raises(TrimError, match="ground contact") as exc:
        trim_fdm(model, cond, terrain_elevation_m=0.0)
    assert "gear unit(s) 0, 1, 2 on the ground" in str(exc.value)
