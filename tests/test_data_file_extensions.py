"""The data-file fields issue 26 adds (docs/data-file.md), each validated, and the file writer.

* ``[propulsion] thrust_per_throttle_N``: the throttle input's slope (positive);
* ``[mass] check_triangle_inequality = false``: inertias of a simulation model that violates it;
* ``[conditions.NAME] gravity_mps2``: the condition's gravity (within 10 % of g0);
* ``[extraction]``: an informational table, its strings checked;
* :func:`rq4verify.linear.data_file_writer.data_file_text` writes what the loader reads back.
"""

from __future__ import annotations

import math
import tomllib

import pytest

from rq4verify.linear import load_aircraft
from rq4verify.linear.aero import thrust_factor, thrust_per_throttle_N
from rq4verify.linear.aircraft_data import parse_aircraft
from rq4verify.linear.data_file_writer import data_file_text
from rq4verify.linear.errors import DataFileError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.packaged import PACKAGED_AIRCRAFT
from rq4verify.linear.units import G0_MPS2, isa_density_kg_m3


def _doc(name="navion"):
    from importlib import resources
    text = resources.files("rq4verify.linear").joinpath(PACKAGED_AIRCRAFT[name]).read_text()
    return tomllib.loads(text)


def test_thrust_per_throttle_scales_with_the_thrust_law():
    doc = _doc()
    base = parse_aircraft(doc)
    ref = base.reference
    # default: the linear law's full thrust lapsed to the condition
    assert thrust_per_throttle_N(base, ref.speed_mps, 1.0) == pytest.approx(
        base.propulsion.max_thrust_sl_N * thrust_factor(base, ref.speed_mps, 1.0), rel=1e-15)
    doc["propulsion"]["thrust_per_throttle_N"] = 1234.5
    ac = parse_aircraft(doc)
    rho_ref = isa_density_kg_m3(ref.altitude_m)
    assert thrust_per_throttle_N(ac, ref.speed_mps, rho_ref) == pytest.approx(1234.5, rel=1e-15)
    # the throttle column of the longitudinal model: B[V] = dT cos(alpha + eps) / m at the trim
    cond = FlightCondition.named(ac, "reference")
    lm = build_linear_model(ac, cond, throttle=True)
    dT = thrust_per_throttle_N(ac, cond.speed_mps, cond.density_kg_m3)
    a0 = lm.trim.alpha_rad + ac.propulsion.thrust_angle_rad
    assert lm.longitudinal.B[0, 1] == pytest.approx(dT * math.cos(a0) / ac.mass.mass_kg, rel=1e-12)
    for bad in (0.0, -1.0):
        doc["propulsion"]["thrust_per_throttle_N"] = bad
        with pytest.raises(DataFileError, match="propulsion.thrust_per_throttle_N"):
            parse_aircraft(doc)


def test_triangle_inequality_can_be_left_unchecked():
    doc = _doc()
    m = doc["mass"]
    val = lambda v: v["value"] if isinstance(v, dict) else v    # noqa: E731 (value tables)
    m["Izz_kg_m2"] = 1.05 * (val(m["Ixx_kg_m2"]) + val(m["Iyy_kg_m2"]))    # as JSBSim's global5000
    with pytest.raises(DataFileError, match="triangle inequality"):
        parse_aircraft(doc)
    m["check_triangle_inequality"] = False
    ac = parse_aircraft(doc)
    assert ac.mass.Izz_kg_m2 == pytest.approx(m["Izz_kg_m2"])
    m["check_triangle_inequality"] = "no"
    with pytest.raises(DataFileError, match="check_triangle_inequality"):
        parse_aircraft(doc)


def test_condition_gravity():
    doc = _doc()
    doc["conditions"] = {"cruise": {"altitude_m": 1000.0, "speed_kt": 100.0, "gravity_mps2": 9.75}}
    ac = parse_aircraft(doc)
    assert FlightCondition.named(ac, "cruise").gravity_mps2 == 9.75
    assert FlightCondition.named(ac, "reference").gravity_mps2 == G0_MPS2
    doc["conditions"]["cruise"]["gravity_mps2"] = 3.7    # Mars is not an Earth condition
    with pytest.raises(DataFileError, match="conditions.cruise.gravity_mps2"):
        parse_aircraft(doc)


def test_extraction_table_is_kept_and_its_strings_checked():
    doc = _doc()
    doc["extraction"] = {"model": "737", "steps": {"alpha": 1e-4}, "configuration": ["gear up"]}
    assert parse_aircraft(doc).extraction["steps"]["alpha"] == 1e-4
    doc["extraction"]["configuration"] = ["bad\nline"]
    with pytest.raises(DataFileError, match=r"extraction.configuration\[0\]"):
        parse_aircraft(doc)


@pytest.mark.parametrize("name", sorted(PACKAGED_AIRCRAFT))
def test_writer_round_trip(name):
    """Every shipped file written by data_file_text and read back: the same AircraftData."""
    doc = _doc(name)
    again = parse_aircraft(tomllib.loads(data_file_text(doc, header="written by the test")))
    ref = load_aircraft(name)
    for f in ("geometry", "mass", "reference", "longitudinal", "lateral", "propulsion", "controls"):
        assert getattr(again, f) == getattr(ref, f), f
