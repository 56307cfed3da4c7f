"""Editable copies of the packaged RQ-4A data file and the edits the loader's tests make of them
(``set_value``, ``delete``, ``rejects``), shared by tests/linear/test_aircraft_data*.py and
tests/linear/test_sas_design.py; the ``doc`` fixture is in tests/linear/conftest.py."""

from __future__ import annotations

import tomllib
from importlib import resources

import pytest

from rq4verify.linear.aircraft_data import DataFileError, parse_aircraft

RQ4A_TEXT = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
RQ4A_DOC = tomllib.loads(RQ4A_TEXT)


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
