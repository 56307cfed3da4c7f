"""The aircraft data-file loader, its controls and conditions: sign conventions, thrust
derivatives with a numeric thrust law, stability-axis inertias, control limits, the anchor
condition (one test per validation rule).

Bad files are built by loading ``linear/data/rq4a.toml`` with tomllib, editing the dict
(``data_file_edits``), and either validating it with ``parse_aircraft(doc)`` or writing it back
with the small writer of ``test_aircraft_data_writer``. Every rejection asserts that the
DataFileError names the offending field.
"""

from __future__ import annotations

import pytest

from rq4verify.linear.aircraft_data import DataFileError, load_aircraft, parse_aircraft
from data_file_edits import RQ4A_DOC, set_value, get_value, rejects  # tests/linear/data_file_edits.py
from test_aircraft_data_writer import dumps


# --- control sign conventions ----------------------------------------------------------------

@pytest.mark.parametrize("surface, convention, flipped", [
    ("elevator", "positive_nose_up", ("longitudinal", ("CD_de", "CL_de", "Cm_de"))),
    ("aileron", "positive_right_wing_up", ("lateral", ("Cl_da", "CY_da", "Cn_da"))),
    ("rudder", "positive_nose_left", ("lateral", ("Cl_dr", "CY_dr", "Cn_dr")))])
def test_control_convention_flips_the_surface_derivatives(doc, rq4a, surface, convention, flipped):
    """A source in the other convention (e.g. US: nose-left rudder) is flipped by the loader."""
    group, names = flipped
    table = doc["derivatives"][group]
    for k in names:
        set_value(doc, f"derivatives.{group}.{k}", -get_value(RQ4A_DOC, f"derivatives.{group}.{k}"))
    doc["controls"][f"{surface}_convention"] = convention
    ac = parse_aircraft(doc)
    assert getattr(ac.controls, f"{surface}_convention") == convention
    assert getattr(ac, group) == getattr(rq4a, group)      # the same aircraft inside
    assert table  # (edited in place)


@pytest.mark.parametrize("surface", ["elevator", "aileron", "rudder"])
def test_control_convention_unknown_value(doc, surface):
    doc["controls"][f"{surface}_convention"] = "te_left_positive"
    rejects(doc, f"controls.{surface}_convention", "must be one of")


@pytest.mark.parametrize("surface", ["elevator", "aileron", "rudder"])
def test_old_free_text_sign_field_is_migrated(doc, surface):
    doc["controls"][f"{surface}_sign"] = "positive gives a nose-right yawing moment"
    err = rejects(doc, f"controls.{surface}_sign", f"replaced by {surface}_convention",
                  "remove the free-text")
    assert "positive_" in str(err)


# --- thrust derivatives optional with a numeric thrust law ---------------------------------

def test_thrust_derivatives_optional_with_a_numeric_thrust_law(doc, rq4a):
    doc["propulsion"]["speed_exponent"] = 0.0
    doc["propulsion"]["thrust_offset_m"] = 1.2
    del doc["derivatives"]["longitudinal"]["CT_u"]
    del doc["derivatives"]["longitudinal"]["CmT_u"]
    ac = parse_aircraft(doc)
    CTs = 0.026
    assert ac.longitudinal.CT_u == pytest.approx(-2.0 * CTs, rel=1e-12)      # (n - 2) C_Ts
    assert ac.longitudinal.CmT_u == pytest.approx(-2.0 * (-1.2 * CTs / 1.48), rel=1e-12)
    assert ac.propulsion.derived == ()
    assert ac.provenance["derivatives.longitudinal.CT_u"].source == "derived"
    assert "derivatives.longitudinal.CT_u" not in ac.precision
    assert rq4a.propulsion.derived == ("speed_exponent", "thrust_offset_m")


@pytest.mark.parametrize("missing, law", [("CT_u", "speed_exponent"), ("CmT_u", "thrust_offset_m")])
def test_thrust_derivative_needed_for_a_derived_law(doc, missing, law):
    del doc["derivatives"]["longitudinal"][missing]
    rejects(doc, f"derivatives.longitudinal.{missing}", "missing", f"propulsion.{law} as a number")


# --- stability-axis inertias -----------------------------------------------------------------

def test_stability_axis_inertias_rotated_to_body_axes(doc):
    """Hand conversion at alpha_ref = 10 deg (ca^2 = 0.96985, sa^2 = 0.03015, sin 2a = 0.34202)."""
    set_value(doc, "reference.alpha_deg", 10.0)
    doc["mass"]["axes"] = "stability"
    set_value(doc, "mass.Ixx_kg_m2", 100000.0)
    set_value(doc, "mass.Izz_kg_m2", 200000.0)
    set_value(doc, "mass.Ixz_kg_m2", 5000.0)
    set_value(doc, "mass.Iyy_kg_m2", 120000.0)
    doc["reference"].pop("anchor_condition")
    m = parse_aircraft(doc).mass
    # Ixx_b = Ixx_s ca^2 + Izz_s sa^2 + Ixz_s sin 2a = 96984.6 + 6030.8 + 1710.1
    assert m.Ixx_kg_m2 == pytest.approx(104725.5, abs=0.1)
    # Izz_b = Izz_s ca^2 + Ixx_s sa^2 - Ixz_s sin 2a = 193969.2 + 3015.4 - 1710.1
    assert m.Izz_kg_m2 == pytest.approx(195274.5, abs=0.1)
    # Ixz_b = Ixz_s cos 2a + (Izz_s - Ixx_s) sin 2a / 2 = 4698.5 + 17101.0
    assert m.Ixz_kg_m2 == pytest.approx(21799.5, abs=0.1)
    assert m.Iyy_kg_m2 == 120000.0 and m.file_axes == "stability"
    # the trace is invariant under the rotation
    assert m.Ixx_kg_m2 + m.Izz_kg_m2 == pytest.approx(300000.0, rel=1e-12)


def test_mass_axes_invalid(doc):
    doc["mass"]["axes"] = "wind"
    rejects(doc, "mass.axes", "must be one of body, stability")


# --- controls ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["controls.elevator_limit_deg", "controls.aileron_limit_deg",
                                  "controls.rudder_limit_deg"])
@pytest.mark.parametrize("bad, fragment", [(0.0, "positive"), (-5.0, "positive"),
                                           (90.0, "below 90 deg"), (120.0, "below 90 deg")])
def test_control_limits(doc, name, bad, fragment):
    set_value(doc, name, bad)
    rejects(doc, name, fragment)


@pytest.mark.parametrize("name", ["controls.elevator_convention", "controls.rudder_convention"])
def test_control_convention_must_be_a_string(doc, name):
    set_value(doc, name, 1)
    rejects(doc, name, "must be a string")


# --- a bad file through load_aircraft ----------------------------------------------------

def test_bad_file_message_names_file_and_field(tmp_path, doc):
    set_value(doc, "mass.Ixx_kg_m2", -168907.0)
    path = tmp_path / "bad.toml"
    path.write_text(dumps(doc), encoding="utf-8")
    with pytest.raises(DataFileError) as info:
        load_aircraft(path)
    assert str(info.value) == (f"{path}: field 'mass.Ixx_kg_m2': must be positive, "
                               f"got -168907.0")
    assert isinstance(info.value, ValueError)


# --- anchor condition (checked at load time) ---------------------------------------------

def test_anchor_condition_needs_the_reference_CL(doc):
    # at 10,000 m level flight needs C_L = 0.337, not 0.154
    doc["reference"]["anchor_condition"] = "mission"
    rejects(doc, "reference.anchor_condition", "needs C_L = 0.3371")


def test_anchor_condition_must_fly_at_the_reference_speed(doc):
    # 3048 m at 321 kt needs C_L = 0.1531, within 1 % of 0.154, but the speed differs
    doc["conditions"]["seed"]["speed_kt"] = 321.0
    rejects(doc, "reference.anchor_condition", "reference speed")


def test_anchor_condition_seed_loads(rq4a):
    assert rq4a.reference.anchor_condition == "seed"
