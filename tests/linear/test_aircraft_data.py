"""The aircraft data-file loader: one test per validation rule.

Bad files are built by loading ``linear/data/rq4a.toml`` with tomllib,
editing the dict, and either validating it with ``parse_aircraft(doc)`` or
writing it back with the small writer of ``test_aircraft_data_writer``.
Every rejection asserts that the DataFileError names the offending field.
"""

from __future__ import annotations

import copy
import dataclasses
import datetime as dt
import math
import os
import tomllib
from importlib import resources

import pytest

from rq4verify.linear import units
from rq4verify.linear.aircraft_data import (
    MAX_DERIVATIVE_PER_RAD, AircraftData, DataFileError, load_aircraft, parse_aircraft)
from test_aircraft_data_writer import dumps

RQ4A_TEXT = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
RQ4A_DOC = tomllib.loads(RQ4A_TEXT)


@pytest.fixture
def doc() -> dict:
    """A fresh, editable copy of the parsed RQ-4A data file."""
    return copy.deepcopy(RQ4A_DOC)


def _path(dotted: str) -> list[str]:
    return dotted.split(".")


def set_value(doc: dict, dotted: str, value) -> dict:
    """Set a number's value, keeping its provenance table if it has one."""
    *parents, key = _path(dotted)
    table = doc
    for p in parents:
        table = table[p]
    if isinstance(table.get(key), dict) and "value" in table[key]:
        table[key]["value"] = value
    else:
        table[key] = value
    return doc


def get_value(doc: dict, dotted: str):
    *parents, key = _path(dotted)
    table = doc
    for p in parents:
        table = table[p]
    v = table[key]
    return v["value"] if isinstance(v, dict) and "value" in v else v


def delete(doc: dict, dotted: str) -> dict:
    *parents, key = _path(dotted)
    table = doc
    for p in parents:
        table = table[p]
    del table[key]
    return doc


def rejects(doc: dict, field: str, *fragments: str) -> DataFileError:
    """parse_aircraft(doc) raises DataFileError naming ``field`` and containing ``fragments``."""
    with pytest.raises(DataFileError) as info:
        parse_aircraft(doc, "edited.toml")
    err = info.value
    msg = str(err)
    assert err.field_name == field, f"expected field {field!r}, got {err.field_name!r}: {msg}"
    assert f"field '{field}'" in msg, msg
    assert msg.startswith("edited.toml: "), msg
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"
    assert "\n" not in msg
    return err


def _leaves(table: dict, prefix: str = ""):
    """Dotted names of every value of a document (value tables count as one value)."""
    for k, v in table.items():
        if isinstance(v, dict) and "value" not in v:
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}"


OPTIONAL = {"aircraft.title", "aircraft.reference", "reference.anchor_condition", "conditions.mission.note",
            "conditions.seed.note", "derivatives.longitudinal_rate_length",
            "derivatives.lateral_rate_length", "derivatives.frame", "controls.elevator_convention",
            "controls.aileron_convention", "controls.rudder_convention", "flying_qualities.class"}
NUMBERS = [name for name in _leaves(RQ4A_DOC)
           if isinstance(get_value(RQ4A_DOC, name), (int, float))
           and name != "schema_version"]
POSITIVE = ["geometry.wing_area_m2", "geometry.chord_m", "geometry.span_m", "mass.mass_kg",
            "mass.Ixx_kg_m2", "mass.Iyy_kg_m2", "mass.Izz_kg_m2", "reference.speed_kt",
            "reference.CD", "conditions.seed.speed_kt", "propulsion.max_thrust_sl_N",
            "controls.elevator_limit_deg", "controls.aileron_limit_deg",
            "controls.rudder_limit_deg"]


# --- the file itself -------------------------------------------------------------------

def test_rq4a_file_loads_in_si(rq4a: AircraftData):
    assert rq4a.name == "rq4a"
    assert rq4a.geometry.wing_area_m2 == 48.68
    assert rq4a.reference.speed_mps == pytest.approx(320.0 * 1852.0 / 3600.0, rel=1e-12)
    assert rq4a.reference.altitude_m == 10000.0
    assert rq4a.mass.Ixz_kg_m2 == -1660.0
    assert rq4a.lateral.CY_beta == -0.296
    assert rq4a.controls.rudder_limit_rad == pytest.approx(math.radians(25.0), rel=1e-12)
    assert set(rq4a.conditions) == {"mission", "seed", "reference"}
    assert rq4a.conditions["seed"].altitude_m == 3048.0
    assert rq4a.provenance["derivatives.lateral.CY_beta"].source == "Table 2.4 (printed +0.296)"


def test_written_copy_loads_like_the_embedded_file(tmp_path, rq4a):
    path = tmp_path / "copy.toml"
    path.write_text(dumps(RQ4A_DOC), encoding="utf-8")
    loaded = load_aircraft(path)
    assert loaded.source_path == str(path)
    copy_, embedded = loaded.to_dict(), rq4a.to_dict()
    # the copy is written from the parsed floats, whose repr drops trailing zeros
    # ("0.020" -> "0.02"): those derivatives lose a printed digit of precision, no others
    lost = {k: (copy_["precision"][k], h) for k, h in embedded["precision"].items()
            if copy_["precision"][k] != h}
    assert lost == {"derivatives.longitudinal.Cm_alphadot": (0.05, 0.0005),
                    "derivatives.lateral.CY_p": (0.05, 0.0005),
                    "derivatives.lateral.CnT_beta": (0.05, 0.0005),
                    "derivatives.lateral.CY_da": (0.05, 0.0005),
                    "derivatives.lateral.Cn_dr": (0.005, 0.0005)}
    assert copy_ | {"source_path": "", "precision": {}} == embedded | {"source_path": "", "precision": {}}


# --- file-level errors -----------------------------------------------------------------

def test_missing_file(tmp_path):
    with pytest.raises(DataFileError, match="file not found") as info:
        load_aircraft(tmp_path / "nope.toml")
    assert "nope.toml" in str(info.value)


def test_directory_is_not_a_file(tmp_path):
    """Says what the path is (issue 17: a directory or FIFO was reported as "file not found")."""
    with pytest.raises(DataFileError, match="is a directory; give the path of a TOML aircraft data file"):
        load_aircraft(tmp_path)


def test_fifo_is_refused_without_being_opened(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)          # opening it for reading would block until a writer comes
    with pytest.raises(DataFileError, match="is not a regular file"):
        load_aircraft(fifo)


def test_utf8_byte_order_mark_is_accepted(tmp_path):
    text = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    assert load_aircraft(p).longitudinal == load_aircraft(None).longitudinal


@pytest.mark.parametrize("text, fragment", [
    ("schema_version = = 1\n", "not valid TOML"),
    ("[geometry\nchord_m = 1\n", "not valid TOML"),
    ("a = 1\na = 2\n", "not valid TOML"),
    ("a = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
], ids=["double-equals", "unclosed-header", "duplicate-key", "deep-nesting"])
def test_invalid_toml(tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DataFileError, match=fragment) as info:
        load_aircraft(path)
    assert str(path) in str(info.value)


def test_invalid_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b"schema_version = 1\n# \xe9\xff\n")
    with pytest.raises(DataFileError, match="cannot read file"):
        load_aircraft(path)


def test_document_not_a_table():
    with pytest.raises(DataFileError, match="must be a TOML table"):
        parse_aircraft(["not", "a", "dict"])


# --- schema version, sections, fields ----------------------------------------------------

@pytest.mark.parametrize("version", [2, 0, "1", 1.0, True, [1]],
                         ids=["2", "0", "string", "float", "bool", "list"])
def test_wrong_schema_version(doc, version):
    doc["schema_version"] = version
    rejects(doc, "schema_version", "must be the integer 1")


def test_missing_schema_version(doc):
    del doc["schema_version"]
    rejects(doc, "schema_version", "missing", "schema_version = 1")


@pytest.mark.parametrize("section", ["aircraft", "geometry", "mass", "reference", "derivatives",
                                     "propulsion", "controls", "derivatives.longitudinal",
                                     "derivatives.lateral"])
def test_missing_section(doc, section):
    delete(doc, section)
    rejects(doc, section, "missing section", f"[{section}]")


@pytest.mark.parametrize("section", ["geometry", "mass", "conditions", "derivatives.lateral"])
def test_section_not_a_table(doc, section):
    set_value(doc, section, 5)
    rejects(doc, section, "must be a table")


def test_conditions_are_optional(doc):
    del doc["conditions"]
    del doc["reference"]["anchor_condition"]
    ac = parse_aircraft(doc)
    # no "mission" is made up (issue 22): the default is the reference condition, under its name
    assert "mission" not in ac.conditions
    assert ac.default_condition == "reference"
    assert ac.condition("reference").altitude_m == 10000.0
    assert ac.condition("reference").speed_kt == pytest.approx(320.0, rel=1e-12)


def test_anchor_condition_must_name_a_condition(doc):
    doc["reference"]["anchor_condition"] = "cruise"
    rejects(doc, "reference.anchor_condition", "names no condition",
            "known: mission, reference, seed")


def test_condition_not_a_table(doc):
    doc["conditions"]["cruise"] = 3.0
    rejects(doc, "conditions.cruise", "must be a table with altitude_m and speed_kt")


def test_unknown_condition_lookup(rq4a):
    with pytest.raises(DataFileError, match=r"known: mission, reference, seed") as info:
        rq4a.condition("cruise")
    assert info.value.field_name == "conditions.cruise"


@pytest.mark.parametrize("name", [n for n in _leaves(RQ4A_DOC)
                                  if n not in OPTIONAL and n != "schema_version"])
def test_missing_field(doc, name):
    delete(doc, name)
    rejects(doc, name, "missing")


@pytest.mark.parametrize("name", sorted(OPTIONAL))
def test_optional_field_may_be_omitted(doc, name):
    delete(doc, name)
    parse_aircraft(doc)


@pytest.mark.parametrize("section, wrong, right", [
    ("geometry", "wing_area", "wing_area_m2"),
    ("mass", "Ixx_kgm2", "Ixx_kg_m2"),
    ("reference", "altitude_ft", "altitude_m"),
    ("derivatives.longitudinal", "CL_alfa", "CL_alpha"),
    ("derivatives.lateral", "Cn_betta", "Cn_beta"),
    ("propulsion", "speed_exp", "speed_exponent"),
    ("controls", "elevator_limit_rad", "elevator_limit_deg"),
    ("conditions.seed", "altitude_ft", "altitude_m"),
    ("aircraft", "titel", "title"),
], ids=lambda x: x if isinstance(x, str) and "." not in x else None)
def test_unknown_field_did_you_mean(doc, section, wrong, right):
    table = doc
    for p in _path(section):
        table = table[p]
    table[wrong] = 1.0
    rejects(doc, f"{section}.{wrong}", "unknown field", f"did you mean '{right}'?")


def test_unknown_field_without_close_match_lists_allowed(doc):
    doc["geometry"]["zzzz"] = 1.0
    rejects(doc, "geometry.zzzz", "unknown field", "allowed: wing_area_m2, chord_m, span_m")


def test_unknown_top_level_table(doc):
    doc["geometri"] = {}
    rejects(doc, "geometri", "did you mean 'geometry'?")


def test_unknown_key_in_value_table(doc):
    doc["geometry"]["chord_m"]["unit"] = "m"
    rejects(doc, "geometry.chord_m", "unknown key(s) ['unit']", "use value, source, note")


def test_value_table_without_value(doc):
    doc["geometry"]["chord_m"] = {"source": "Table 2.1"}
    rejects(doc, "geometry.chord_m", "no 'value'")


@pytest.mark.parametrize("key", ["source", "note"])
def test_provenance_must_be_strings(doc, key):
    doc["geometry"]["chord_m"][key] = 5
    rejects(doc, "geometry.chord_m", "'source' and 'note' must be strings")


# --- types and finiteness of numbers -----------------------------------------------------

@pytest.mark.parametrize("bad", ["48.68", [48.68], {"x": 1}, dt.date(2021, 5, 1), "derived"],
                         ids=["string", "list", "table", "date", "derived-not-allowed"])
@pytest.mark.parametrize("name", ["geometry.wing_area_m2", "mass.Ixz_kg_m2", "reference.CL",
                                  "derivatives.longitudinal.Cm_q", "derivatives.lateral.Cn_dr",
                                  "conditions.seed.altitude_m", "propulsion.thrust_angle_deg"])
def test_non_number(doc, name, bad):
    if isinstance(bad, dict) and name.startswith("conditions"):
        bad = {"value": {"x": 1}}  # a bare field: put the table inside a value table
    set_value(doc, name, bad)
    rejects(doc, name, "must be a number")


@pytest.mark.parametrize("name", NUMBERS)
def test_bool_is_not_a_number(doc, name):
    set_value(doc, name, True)
    rejects(doc, name, "must be a number", "got True")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("name", NUMBERS)
def test_non_finite(doc, name, bad):
    set_value(doc, name, bad)
    rejects(doc, name, "must be finite")


def test_nan_and_inf_from_a_toml_file(tmp_path):
    """TOML itself spells nan and inf; the loader rejects them, not tomllib."""
    text = RQ4A_TEXT.replace("span_m = { value = 35.42,", "span_m = { value = nan,")
    assert text != RQ4A_TEXT
    path = tmp_path / "nan.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DataFileError, match=r"field 'geometry.span_m': must be finite, got nan"):
        load_aircraft(path)
    path.write_text(RQ4A_TEXT.replace("mass_kg = { value = 9375.0,", "mass_kg = { value = -inf,"),
                    encoding="utf-8")
    with pytest.raises(DataFileError, match=r"field 'mass.mass_kg': must be finite, got -inf"):
        load_aircraft(path)


def test_integer_too_large_for_a_float(doc):
    # tomllib reads unbounded integers; float(10**400) would raise OverflowError
    set_value(doc, "mass.mass_kg", 10**400)
    rejects(doc, "mass.mass_kg", "out of range")


def test_integers_are_accepted_as_numbers(doc):
    set_value(doc, "mass.mass_kg", 9375)
    assert parse_aircraft(doc).mass.mass_kg == 9375.0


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


# --- derivatives: units and axes ---------------------------------------------------------

ANGLE_DERIVATIVES = {
    "longitudinal": ("CD_alpha", "CL_alpha", "Cm_alpha", "CD_de", "CL_de", "Cm_de"),
    "lateral": ("CY_beta", "Cl_beta", "Cn_beta", "CnT_beta", "Cl_da", "Cl_dr", "CY_da",
                "CY_dr", "Cn_da", "Cn_dr"),
}


def test_angle_unit_per_deg_scales_angle_derivatives_only(doc, rq4a):
    doc["derivatives"]["angle_unit"] = "per_deg"
    ac = parse_aircraft(doc)
    per_deg = 180.0 / math.pi   # 57.2958: a per-degree value is this many times larger per rad
    for group, names in ANGLE_DERIVATIVES.items():
        new, old = getattr(ac, group), getattr(rq4a, group)
        for n in names:
            assert getattr(new, n) == pytest.approx(getattr(old, n) * per_deg, rel=1e-12), n
    # rate, speed and alpha-dot derivatives are per unit of a dimensionless rate: unchanged
    for n in ("CD_u", "CT_u", "CL_u", "CL_alphadot", "CL_q", "Cm_u", "Cm_alphadot", "Cm_q",
              "CmT_u"):
        assert getattr(ac.longitudinal, n) == getattr(rq4a.longitudinal, n), n
    for n in ("CY_p", "CY_r", "Cl_p", "Cl_r", "Cn_p", "Cn_r"):
        assert getattr(ac.lateral, n) == getattr(rq4a.lateral, n), n
    assert ac.longitudinal.CL_alpha == pytest.approx(376.89, abs=0.01)


def test_per_deg_file_of_per_deg_values_equals_per_rad_file(doc, rq4a):
    doc["derivatives"]["angle_unit"] = "per_deg"
    for group, names in ANGLE_DERIVATIVES.items():
        for n in names:
            name = f"derivatives.{group}.{n}"
            set_value(doc, name, get_value(doc, name) * math.pi / 180.0)
    ac = parse_aircraft(doc)
    assert ac.longitudinal.Cm_alpha == pytest.approx(-2.701, rel=1e-12)
    assert ac.lateral.Cn_dr == pytest.approx(0.020, rel=1e-12)
    assert ac.lateral.Cl_p == -0.567


@pytest.mark.parametrize("bad", ["per_grad", "rad", 1])
def test_angle_unit_invalid(doc, bad):
    doc["derivatives"]["angle_unit"] = bad
    rejects(doc, "derivatives.angle_unit", "per_rad" if isinstance(bad, str) else "string")


def test_per_deg_applied_to_per_rad_values_is_implausible(doc):
    # CL_alpha = 20 "per degree" would be 1146 per rad
    doc["derivatives"]["angle_unit"] = "per_deg"
    set_value(doc, "derivatives.longitudinal.CL_alpha", 20.0)
    rejects(doc, "derivatives.longitudinal.CL_alpha", f"exceeds {MAX_DERIVATIVE_PER_RAD:.0f}",
            "angle_unit")


def test_derivative_magnitude(doc):
    set_value(doc, "derivatives.lateral.Cn_r", -5000.0)
    rejects(doc, "derivatives.lateral.Cn_r", "implausible")


def test_stability_axes_with_nonzero_alpha_accepted(doc):
    """Stability-axis data at alpha_ref != 0 load as given; the model rotates them."""
    set_value(doc, "reference.alpha_deg", 2.0)
    ac = parse_aircraft(doc)
    assert ac.derivative_axes == "stability" and ac.derivative_frame == "stability"
    assert ac.lateral.Cn_beta == 0.007        # kept in the file's axes


def test_body_axes_with_nonzero_alpha_accepted(doc):
    set_value(doc, "reference.alpha_deg", 2.0)
    doc["derivatives"]["axes"] = "body"
    assert parse_aircraft(doc).reference.alpha_rad == pytest.approx(math.radians(2.0), rel=1e-12)


@pytest.mark.parametrize("name, bad", [("derivatives.axes", "wind"),
                                       ("derivatives.longitudinal_rate_length", "chord"),
                                       ("derivatives.lateral_rate_length", "span")])
def test_derivative_choices(doc, name, bad):
    set_value(doc, name, bad)
    rejects(doc, name, "must be one of")


# --- derived propulsion values -----------------------------------------------------------

def test_derived_speed_exponent_and_thrust_offset(rq4a):
    # n = C_Tu / C_Ts + 2 with C_Ts = C_Ds (level, alpha = epsilon = 0):
    # (-0.051 + 0.052) / 0.026 = 1/26
    assert rq4a.propulsion.speed_exponent == pytest.approx(1.0 / 26.0, rel=1e-9)
    assert rq4a.propulsion.speed_exponent == pytest.approx(0.0385, abs=5e-5)
    # C_mTs = C_mTu / (n - 2) = -0.02243; offset = -C_mTs c / C_Ts
    CmTs = 0.044 / (1.0 / 26.0 - 2.0)
    assert rq4a.propulsion.thrust_offset_m == pytest.approx(-CmTs * 1.48 / 0.026, rel=1e-9)
    assert rq4a.propulsion.thrust_offset_m == pytest.approx(1.277, abs=5e-4)
    assert rq4a.propulsion.thrust_offset_m / rq4a.geometry.chord_m == pytest.approx(0.863, abs=1e-3)


def test_explicit_propulsion_values_are_used(doc):
    set_value(doc, "propulsion.speed_exponent", -0.5)
    set_value(doc, "propulsion.thrust_offset_m", 0.75)
    prop = parse_aircraft(doc).propulsion
    assert (prop.speed_exponent, prop.thrust_offset_m) == (-0.5, 0.75)


def test_derived_offset_uses_explicit_exponent(doc):
    set_value(doc, "propulsion.speed_exponent", -1.0)
    # offset = C_mTu c / ((2 - n) C_Ts) = 0.044 * 1.48 / (3 * 0.026)
    assert parse_aircraft(doc).propulsion.thrust_offset_m == pytest.approx(
        0.044 * 1.48 / (3.0 * 0.026), rel=1e-12)


@pytest.mark.parametrize("edit", [
    {"derivatives.longitudinal.CmT_u": 1.0},          # offset 29 m
    {"propulsion.thrust_offset_m": 20.0},              # > b/2 = 17.7 m
    {"propulsion.thrust_offset_m": -18.0},
], ids=["derived", "explicit", "explicit-below"])
def test_implausible_thrust_offset(doc, edit):
    for k, v in edit.items():
        set_value(doc, k, v)
    rejects(doc, "propulsion.thrust_offset_m", "implausible", "half the span")


def test_thrust_offset_not_derivable_when_CT_u_is_zero(doc):
    # n = 2: C_mTu = (n - 2) C_mTs = 0 carries no thrust-line information
    # (this used to raise ZeroDivisionError)
    set_value(doc, "derivatives.longitudinal.CT_u", 0.0)
    rejects(doc, "propulsion.thrust_offset_m", "cannot be derived", "give thrust_offset_m")


def test_thrust_offset_given_when_CT_u_is_zero(doc):
    set_value(doc, "derivatives.longitudinal.CT_u", 0.0)
    set_value(doc, "propulsion.thrust_offset_m", 1.0)
    assert parse_aircraft(doc).propulsion.speed_exponent == pytest.approx(2.0, rel=1e-12)


@pytest.mark.parametrize("edit, fragment", [
    ({"derivatives.longitudinal.CT_u": 0.5}, "derived from"),   # n = 21.2
    ({"propulsion.speed_exponent": -4.0}, "give a plausible exponent"),
], ids=["derived", "explicit"])
def test_implausible_speed_exponent(doc, edit, fragment):
    for k, v in edit.items():
        set_value(doc, k, v)
    rejects(doc, "propulsion.speed_exponent", "outside -3.0 .. 3.0", fragment)


@pytest.mark.parametrize("name, bad, fragment", [
    ("propulsion.thrust_angle_deg", 60.0, "between -30 and 30 deg"),
    ("propulsion.thrust_angle_deg", -90.0, "between -30 and 30 deg"),
    ("propulsion.density_exponent", -0.1, "between 0.0 and 2.0"),
    ("propulsion.density_exponent", 3.0, "between 0.0 and 2.0"),
])
def test_propulsion_ranges(doc, name, bad, fragment):
    set_value(doc, name, bad)
    rejects(doc, name, fragment)


def test_derived_string_must_be_exact(doc):
    set_value(doc, "propulsion.speed_exponent", "Derived")
    rejects(doc, "propulsion.speed_exponent", "must be a number or \"derived\"")


# --- derivative frame ----------------------------------------------------------------------

@pytest.mark.parametrize("axes, frame", [("stability", "stability"), ("body", "body_fixed")])
def test_derivative_frame_defaults_to_the_axes(doc, axes, frame):
    doc["derivatives"]["axes"] = axes
    del doc["derivatives"]["frame"]
    ac = parse_aircraft(doc)
    assert (ac.derivative_axes, ac.derivative_frame) == (axes, frame)


def test_derivative_frame_from_the_file(doc):
    doc["derivatives"]["frame"] = "body_fixed"
    assert parse_aircraft(doc).derivative_frame == "body_fixed"


@pytest.mark.parametrize("bad", ["body", "wind", 1])
def test_derivative_frame_invalid(doc, bad):
    doc["derivatives"]["frame"] = bad
    rejects(doc, "derivatives.frame",
            "must be one of stability, body_fixed" if isinstance(bad, str) else "must be a string")


def test_with_derivative_frame_overrides(rq4a):
    from rq4verify.linear.errors import InputError
    assert rq4a.derivative_frame == "stability"
    assert rq4a.with_derivative_frame(None) is rq4a
    assert rq4a.with_derivative_frame("body_fixed").derivative_frame == "body_fixed"
    with pytest.raises(InputError, match="stability, body_fixed"):
        rq4a.with_derivative_frame("wind")


# --- printed precision ----------------------------------------------------------------------

@pytest.mark.parametrize("text, half_width", [
    ("0.020", 0.0005), ("6.578", 0.0005), ("-13.777", 0.0005), ("0.0", 0.05), ("1e-3", 0.0005),
    ("6", 0.5), ("-2.5E-2", 0.0005), ("+0.000", 0.0005), ("1_0.5", 0.05)])
def test_precision_from_the_printed_text(tmp_path, text, half_width):
    path = tmp_path / "p.toml"
    path.write_text(RQ4A_TEXT.replace("Cn_beta = { value = 0.007,", f"Cn_beta = {{ value = {text},"),
                    encoding="utf-8")
    ac = load_aircraft(path)
    assert ac.precision["derivatives.lateral.Cn_beta"] == pytest.approx(half_width, rel=1e-12)


def test_precision_of_a_bare_number(tmp_path):
    text = RQ4A_TEXT.replace('Cl_beta = { value = -0.022, source = "Table 2.4" }', "Cl_beta = -0.0220")
    assert text != RQ4A_TEXT
    path = tmp_path / "p.toml"
    path.write_text(text, encoding="utf-8")
    assert load_aircraft(path).precision["derivatives.lateral.Cl_beta"] == pytest.approx(5e-5)


def test_rq4a_precision_is_half_a_unit_of_three_decimals(rq4a):
    """Every derivative of Table 2.4 is printed with three decimals (the zeros too)."""
    assert set(rq4a.precision) == {f"derivatives.longitudinal.{k}" for k in
                                   dataclasses.asdict(rq4a.longitudinal)} | {
        f"derivatives.lateral.{k}" for k in dataclasses.asdict(rq4a.lateral)}
    assert set(rq4a.precision.values()) == {0.0005}


def test_explicit_precision(doc):
    doc["derivatives"]["lateral"]["Cn_beta"]["precision"] = 0.002
    assert parse_aircraft(doc).precision["derivatives.lateral.Cn_beta"] == 0.002


def test_precision_scales_with_the_angle_unit(doc):
    doc["derivatives"]["angle_unit"] = "per_deg"
    for k in ("Cn_beta", "Cl_p"):
        doc["derivatives"]["lateral"][k]["precision"] = 0.0001
    ac = parse_aircraft(doc)
    assert ac.precision["derivatives.lateral.Cn_beta"] == pytest.approx(0.0001 * 180 / math.pi)
    assert ac.precision["derivatives.lateral.Cl_p"] == 0.0001      # a rate derivative: not scaled


@pytest.mark.parametrize("bad", [-0.001, "0.001", math.inf, True])
def test_explicit_precision_invalid(doc, bad):
    doc["derivatives"]["lateral"]["Cn_beta"]["precision"] = bad
    rejects(doc, "derivatives.lateral.Cn_beta", "'precision' must be")


def test_precision_key_only_for_derivatives(doc):
    doc["geometry"]["chord_m"]["precision"] = 0.005
    rejects(doc, "geometry.chord_m", "unknown key(s) ['precision']", "derivatives only")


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
