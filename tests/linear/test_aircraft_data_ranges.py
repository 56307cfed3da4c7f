"""The aircraft data-file loader, its physical ranges: sizes, inertias, trim, altitudes, speeds,
names (one test per validation rule).

Bad files are built by loading ``linear/data/rq4a.toml`` with tomllib, editing the dict
(``data_file_edits``), and either validating it with ``parse_aircraft(doc)`` or writing it back
with the small writer of ``test_aircraft_data_writer``. Every rejection asserts that the
DataFileError names the offending field.
"""

from __future__ import annotations

import pytest

from rq4verify.linear import units
from rq4verify.linear.aircraft_data import parse_aircraft
from data_file_edits import set_value, rejects, POSITIVE  # tests/linear/data_file_edits.py


# --- physical ranges ---------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, -1.0], ids=["zero", "negative"])
@pytest.mark.parametrize("name", POSITIVE)
def test_non_positive(doc, name, bad):
    set_value(doc, name, bad)
    rejects(doc, name, "must be positive", f"got {bad}")


def test_ixz_makes_tensor_not_positive_definite(doc):
    # |Ixz| > sqrt(Ixx Izz) = 188 566 kg m^2
    set_value(doc, "mass.Ixz_kg_m2", 2.0e5)
    rejects(doc, "mass.Ixz_kg_m2", "not positive definite", "188566.0")


def test_ixz_breaks_principal_triangle_inequality(doc):
    # diagonal moments fine, but Ixz = 1e5 gives principal moments 45 466, 87 569,
    # 291 851: 291 851 > 45 466 + 87 569
    set_value(doc, "mass.Ixz_kg_m2", 1.0e5)
    rejects(doc, "mass.Ixz_kg_m2", "principal moments", "triangle inequality")


@pytest.mark.parametrize("name, value", [
    ("mass.Izz_kg_m2", 300000.0), ("mass.Ixx_kg_m2", 300000.0), ("mass.Iyy_kg_m2", 400000.0)])
def test_triangle_inequality(doc, name, value):
    set_value(doc, name, value)
    rejects(doc, name, "triangle inequality")


def test_triangle_inequality_allows_a_flat_body(doc):
    # a planar mass distribution has Izz = Ixx + Iyy exactly: allowed
    set_value(doc, "mass.Izz_kg_m2", 168907.0 + 45466.0)
    set_value(doc, "mass.Ixz_kg_m2", 0.0)
    assert parse_aircraft(doc).mass.Izz_kg_m2 == 214373.0


@pytest.mark.parametrize("bad", ["plus", "", 1])
def test_ixz_convention_invalid(doc, bad):
    doc["mass"]["Ixz_convention"] = bad
    rejects(doc, "mass.Ixz_convention",
            *(("must be one of integral_xz_dm, negative_integral_xz_dm",) if isinstance(bad, str)
              else ("must be a string",)))


def test_negative_ixz_convention_flips_the_sign(doc):
    doc["mass"]["Ixz_convention"] = "negative_integral_xz_dm"
    set_value(doc, "mass.Ixz_kg_m2", 1660.0)
    ac = parse_aircraft(doc)
    assert ac.mass.Ixz_kg_m2 == -1660.0     # stored as +integral(x z dm)
    assert ac.mass.inertia_tensor_kg_m2()[0, 2] == 1660.0
    assert ac.provenance["mass.Ixz_kg_m2"].source == "Table 2.2 (I_xzb)"


@pytest.mark.parametrize("bad", [30.0, -20.0, 45.0], ids=["30", "-20", "45"])
def test_alpha_range(doc, bad):
    set_value(doc, "reference.alpha_deg", bad)
    rejects(doc, "reference.alpha_deg", "between -20 and 30 deg")


@pytest.mark.parametrize("bad", [0.0, -0.1, 3.0, 5.0])
def test_CL_range(doc, bad):
    set_value(doc, "reference.CL", bad)
    rejects(doc, "reference.CL", "between 0 and 3")


@pytest.mark.parametrize("bad, fragment", [(1.0, "below 1"), (2.5, "below 1"),
                                           (0.0, "positive")])
def test_CD_range(doc, bad, fragment):
    set_value(doc, "reference.CD", bad)
    rejects(doc, "reference.CD", fragment)


@pytest.mark.parametrize("bad", [2.0, -0.5, 1e-6])
def test_non_level_flight_path(doc, bad):
    set_value(doc, "reference.flight_path_deg", bad)
    rejects(doc, "reference.flight_path_deg", "only level reference flight")


@pytest.mark.parametrize("name", ["reference.altitude_m", "conditions.seed.altitude_m",
                                  "conditions.mission.altitude_m"])
@pytest.mark.parametrize("bad", [-501.0, 30000.1, 1e6])
def test_altitude_range(doc, name, bad):
    set_value(doc, name, bad)
    rejects(doc, name, "between -500 and 30000 m")


@pytest.mark.parametrize("name", ["reference.speed_kt", "conditions.seed.speed_kt"])
@pytest.mark.parametrize("bad", [2500.0, 2000.0, 0.5, 1e-243])
def test_speed_range(doc, name, bad):
    set_value(doc, name, bad)
    rejects(doc, name, "between 1 and 2000 kt")


def test_new_condition_is_loaded(doc):
    doc["conditions"]["cruise"] = {"altitude_m": 18000.0, "speed_kt": 340.0, "note": "ceiling"}
    c = parse_aircraft(doc).condition("cruise")
    assert (c.altitude_m, c.note) == (18000.0, "ceiling")
    assert c.speed_mps == pytest.approx(340.0 * units.MPS_PER_KT, rel=1e-12)


def test_CL_alpha_must_be_positive(doc):
    set_value(doc, "derivatives.longitudinal.CL_alpha", -6.5)
    rejects(doc, "derivatives.longitudinal.CL_alpha", "must be positive")


@pytest.mark.parametrize("name", ["aircraft.name"])
@pytest.mark.parametrize("bad, why", [("Global Hawk", "is not a safe name"), ("", "is empty"),
                                      ("rq4a/../x", "is not a safe name"), ("ñandú", "is not a safe name"),
                                      ("..", "is not a safe name"), ("/etc/x", "is not a safe name"),
                                      ("a\x00b", "is not a safe name"), ("-rq4a", "is not a safe name"),
                                      ("x" * 5000, "is 5000 characters long, more than 120")])
def test_aircraft_name_is_a_safe_name(doc, name, bad, why):
    """The name becomes the JSBSim directory and file names: the safe-name rule, checked at load."""
    doc["aircraft"]["name"] = bad
    rejects(doc, name, why, "1 to 120 ASCII letters, digits")


@pytest.mark.parametrize("bad", ["../../esc", "/tmp/abs", "a/b", "a\\b", "nul\x00", "tab\tx", "x" * 5000, ".hidden"])
def test_condition_names_are_safe_names(doc, bad):
    """Condition names reach ``steps --out`` file names (issue 17: ``../../esc`` wrote outside --out)."""
    doc["conditions"][bad] = {"altitude_m": 3000.0, "speed_kt": 300.0}
    rejects(doc, "conditions", "condition name", "1 to 120 ASCII letters, digits")


@pytest.mark.parametrize("where", ["aircraft.title", "conditions.seed.note", "mass.mass_kg"])
@pytest.mark.parametrize("char", ["\x07", "\n", "\x00", "\x1b", "\x7f", "\x85", "\ufffe"])
def test_control_characters_in_strings_are_rejected(doc, where, char):
    """A control character would make the generated XML malformed or break a one-line message."""
    if where == "mass.mass_kg":     # the provenance strings of a value table
        doc["mass"]["mass_kg"]["source"] = f"Table 1{char}"
    elif where == "aircraft.title":
        doc["aircraft"]["title"] = f"RQ-4A{char}Global Hawk"
    else:
        doc["conditions"]["seed"]["note"] = f"10,000 ft{char}"
    rejects(doc, where, f"U+{ord(char):04X}")
