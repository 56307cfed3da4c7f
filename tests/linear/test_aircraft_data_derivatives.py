"""The aircraft data-file loader, its derivatives: units and axes, derived propulsion values, the
derivative frame, the printed precision (one test per validation rule).

Bad files are built by loading ``linear/data/rq4a.toml`` with tomllib, editing the dict
(``data_file_edits``), and either validating it with ``parse_aircraft(doc)`` or writing it back
with the small writer of ``test_aircraft_data_writer``. Every rejection asserts that the
DataFileError names the offending field.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from rq4verify.linear.aircraft_data import MAX_DERIVATIVE_PER_RAD, load_aircraft, parse_aircraft
from data_file_edits import RQ4A_TEXT, set_value, get_value, rejects  # tests/linear/data_file_edits.py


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
