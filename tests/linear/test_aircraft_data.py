"""The aircraft data-file loader, its format: the file itself, file-level errors, schema, sections
and fields, types and finiteness of numbers (one test per validation rule).

Bad files are built by loading ``linear/data/rq4a.toml`` with tomllib, editing the dict
(``data_file_edits``), and either validating it with ``parse_aircraft(doc)`` or writing it back
with the small writer of ``test_aircraft_data_writer``. Every rejection asserts that the
DataFileError names the offending field.
"""

from __future__ import annotations

import datetime as dt
import math
import os
from importlib import resources

import pytest

from rq4verify.linear.aircraft_data import AircraftData, DataFileError, load_aircraft, parse_aircraft
# tests/linear/data_file_edits.py: the packaged file and its edits
from data_file_edits import (_path, RQ4A_TEXT, RQ4A_DOC, set_value, delete, rejects, _leaves,
                            OPTIONAL, NUMBERS)
from test_aircraft_data_writer import dumps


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
