"""The Navion against Nelson (1998) App. B and FlightGear's LaRCsim navion_aero.c: dimensional
derivatives, the sources' disagreements, the modes (tolerances: see
tests/linear/test_published_aircraft.py)."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import pytest

from rq4verify.linear import load_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.precision import printed_tolerance

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import cr2144  # noqa: E402  (tests/cr2144.py: the 747's printed values and their conversion)

# tests/linear/published_values.py: the sources' conventions, shared
from published_values import (SLUGFT3_KGM3, FT_UNITS, mode_value, input_envelope, reference_state,
                              body_axis_derivatives, derivative_envelope, table_text)


# ----------------------------------------------------------------------------------------------
# Navion: Nelson (1998) App. B; FlightGear's LaRCsim navion_aero.c
# ----------------------------------------------------------------------------------------------
#: FlightGear src/FDM/LaRCsim/navion_aero.c (Bruce Jackson, from Stanford AA271 notes): the
#: Navion's dimensional derivatives at 176 ft/s, sea level (ft, s, rad; aileron "+ left TE down",
#: i.e. positive rolls right wing down; rudder "+ trailing edge left").
LARCSIM_NAVION = {"X_u": "-0.0451", "X_w": "0.03607", "Z_u": "-0.3697", "Z_w": "-2.0244", "Z_de": "-28.17",
                  "M_w": "-0.05", "M_q": "-2.0767", "M_de": "-11.1892", "Y_v": "-0.2543",
                  "L_beta": "-15.982", "L_p": "-8.402", "L_r": "2.193", "L_da": "28.984", "L_dr": "2.548",
                  "N_beta": "4.495", "N_p": "-0.3498", "N_r": "-0.7605", "N_da": "-0.2218", "N_dr": "-4.597"}
#: LaRCsim's rudder is trailing edge left positive (nose left): our nose-right derivatives flipped.
_LARCSIM_RUDDER = {"L_dr", "N_dr"}
#: SOURCE disagreements between App. B's dimensionless values and LaRCsim's dimensional ones:
#: derivative -> (the file's derivative, the value LaRCsim's number implies).
LARCSIM_DISAGREES = {
    "M_de": ("derivatives.longitudinal.Cm_de", -0.8694),   # App. B -0.923: 6 % stronger
    "L_dr": ("derivatives.lateral.Cl_dr", -0.01179),       # App. B 0.107 (US sign) = C_lr: ERRATA?
    "N_beta": ("derivatives.lateral.Cn_beta", 0.07012),    # App. B 0.071: 1.8 half-units lower
}


#: Nelson's constants (woodentoken/lpv_273b Nelson_example.m): rho = 0.002378 slug/ft^3 and
#: m = W/(32.2 ft/s^2), 0.05 % and 0.08 % off ISA's 0.0023769 and W/g0; Y_v (0.13 % off with
#: ISA and g0) needs them.
NELSON_RHO_SLUGFT3 = 0.002378
NELSON_G_FPS2 = 32.2


def nelson_constants(ac):
    """(aircraft with m = W/32.2 ft/s^2, sea-level condition with rho = 0.002378 slug/ft^3)."""
    mass = dataclasses.replace(ac.mass, mass_kg=ac.mass.mass_kg * cr2144.G_FPS2 / NELSON_G_FPS2)
    cond = FlightCondition.from_isa(0.0, ac.reference.speed_kt, density_kg_m3=NELSON_RHO_SLUGFT3 * SLUGFT3_KGM3)
    return dataclasses.replace(ac, mass=mass), cond


def _larcsim_ours(ac, key: str) -> float:
    ac, cond = nelson_constants(ac)
    value = body_axis_derivatives(ac, reference_state(ac, cond))[key]
    value /= FT_UNITS.get(key, 1.0)
    return -value if key in _LARCSIM_RUDDER else value


@pytest.mark.parametrize("key", [k for k in LARCSIM_NAVION if k not in LARCSIM_DISAGREES])
def test_larcsim_navion_dimensional_derivatives(key):
    """The primary published Navion reference: FlightGear's LaRCsim navion_aero.c, derivative by derivative.

    Our force model is evaluated at Nelson's reference state (alpha = 0, zero elevator, C_L0 = 0.41,
    thrust = drag) with his constants (rho = 0.002378 slug/ft^3, m = W/32.2: :func:`nelson_constants`):
    Nelson's X_w = -(C_Dalpha - C_L0) qS/(m u0) and Z_u = -2 C_L0 qS/(m u0) use the
    printed C_L0 (the level trim at ISA has C_L = 0.406 and X_w 10 % smaller). The tolerance is
    LaRCsim's printed half-unit plus the envelope of App. B's printed digits. Three derivatives
    disagree beyond it; test_larcsim_navion_source_disagreements states them.
    """
    ac = load_aircraft("navion")
    ours = _larcsim_ours(ac, key)
    text = LARCSIM_NAVION[key]
    env = derivative_envelope(*nelson_constants(ac), key) / FT_UNITS.get(key, 1.0)
    allowed = printed_tolerance(text) + env
    assert abs(ours - float(text)) <= allowed, table_text([(key, ours, float(text), allowed)])


@pytest.mark.parametrize("key", list(LARCSIM_DISAGREES))
def test_larcsim_navion_source_disagreements(key):
    """# SOURCE: three LaRCsim numbers do not follow from App. B's printed dimensionless values.

    M_de = -11.1892 1/s^2 is C_mde = -0.869, not -0.923 (all three App. B transcriptions print
    -0.923); L_dr = 2.548 1/s^2 is |C_ldr| = 0.0118, not 0.107 (# ERRATA, suspected: App. B's
    0.107 equals its C_lr; it enters no mode); N_beta = 4.495 1/s^2 is C_nbeta = 0.0701, not 0.071
    (Nelson's lateral roots follow it: test_nelson_navion_lateral_roots). Each disagrees beyond
    the printed precision with the file's value, and agrees within it once that one
    dimensionless value is replaced by the one LaRCsim implies.
    """
    ac = load_aircraft("navion")
    text = LARCSIM_NAVION[key]
    name, implied = LARCSIM_DISAGREES[key]
    allowed = printed_tolerance(text) + derivative_envelope(*nelson_constants(ac), key) / FT_UNITS.get(key, 1.0)
    assert abs(_larcsim_ours(ac, key) - float(text)) > allowed
    replaced = ac.with_derivatives({name: implied})
    allowed = (printed_tolerance(text)
               + derivative_envelope(*nelson_constants(replaced), key) / FT_UNITS.get(key, 1.0))
    assert abs(_larcsim_ours(replaced, key) - float(text)) <= allowed


#: Nelson's Navion roots, as recalled (UNVERIFIED: no copy of the book or of a public
#: transcription of its root tables was found; see the test docstrings).
NELSON_NAVION_ROOTS = {("short_period", "re"): "-2.51", ("short_period", "im"): "2.59",
                       ("phugoid", "re"): "-0.017", ("phugoid", "im"): "0.213",
                       ("roll", "re"): "-8.435", ("spiral", "re"): "-0.0088",
                       ("dutch_roll", "re"): "-0.487", ("dutch_roll", "im"): "2.335"}


def _nelson_form(ac, changes=None):
    """Nelson's matrices: our model at his reference state (see :func:`reference_state`)."""
    ac = ac.with_derivatives(changes) if changes else ac
    cond = FlightCondition.from_isa(0.0, ac.reference.speed_kt)
    return ac, cond, build_linear_model(ac, cond, trim=reference_state(ac, cond))


def _check_roots(ac, cond, lm, keys):
    rows = []
    for mode, quantity in keys:
        text = NELSON_NAVION_ROOTS[(mode, quantity)]
        ours = mode_value(getattr(lm.modes, mode).eigenvalue, quantity)
        allowed = printed_tolerance(text) + input_envelope(ac, cond, lm, mode, quantity)
        rows.append((f"{mode} {quantity}", ours, float(text), allowed))
    bad = [r for r in rows if abs(r[1] - r[2]) > r[3]]
    return rows, bad


def test_nelson_navion_short_period():
    """Nelson's short period, -2.51 +/- 2.59i, from his matrix form: Z_q = Z_wdot = 0.

    UNVERIFIED SOURCE: the roots are a recollection of Nelson's worked example; no copy of the book
    was at hand and no public transcription of the roots was found (the dimensional cross-check
    above, against LaRCsim, is the verifiable one). They are corroborated: Nelson's longitudinal
    matrix (his eq. 4.51 form) drops Z_q, and our model with C_Lq = 0 at his reference state
    gives -2.5085 +/- 2.5914i, the recalled roots to their digits. The full model keeps
    C_Lq = 3.8 and trims level at ISA: -2.4960 +/- 2.5564i (Im 1.3 % lower): that difference is
    Z_q alone (the trimmed full model with C_Lq = 0 matches too).
    """
    ac = load_aircraft("navion")
    keys = [("short_period", "re"), ("short_period", "im")]
    rows, bad = _check_roots(*_nelson_form(ac, {"CL_q": 0.0}), keys)
    assert not bad, table_text(rows)
    cond = FlightCondition.named(ac, "sea_level")
    no_zq = ac.with_derivatives({"CL_q": 0.0})
    rows, bad = _check_roots(no_zq, cond, build_linear_model(no_zq, cond), keys)
    assert not bad, table_text(rows)
    full = build_linear_model(ac, cond).modes.short_period.eigenvalue
    assert full.real == pytest.approx(-2.4960, abs=5e-5) and full.imag == pytest.approx(2.5564, abs=5e-5)
    rows, bad = _check_roots(ac, cond, build_linear_model(ac, cond), keys)
    assert [r[0] for r in bad] == ["short_period re", "short_period im"]     # Z_q, stated


def test_nelson_navion_phugoid():
    """Nelson's phugoid, -0.017 +/- 0.213i (UNVERIFIED recollection, see the short-period test).

    Nelson's matrix form (Z_q = 0, at his reference state with C_L0 = 0.41) gives
    -0.01705 +/- 0.21289i. The full model (C_Lq = 3.8, level trim at ISA: C_L 0.406,
    alpha -0.054 deg) gives -0.01673 +/- 0.21389i: Im 0.42 % higher, beyond the printed 0.213's
    half-unit; both the dropped Z_q and the rounded C_L0 move it.
    """
    ac = load_aircraft("navion")
    keys = [("phugoid", "re"), ("phugoid", "im")]
    rows, bad = _check_roots(*_nelson_form(ac, {"CL_q": 0.0}), keys)
    assert not bad, table_text(rows)
    cond = FlightCondition.named(ac, "sea_level")
    full = build_linear_model(ac, cond).modes.phugoid.eigenvalue
    assert full.real == pytest.approx(-0.016730, abs=5e-7) and full.imag == pytest.approx(0.213892, abs=5e-7)


def test_nelson_navion_lateral_roots():
    """Nelson's lateral roots: roll -8.435, spiral -0.0088, Dutch roll -0.487 +/- 2.335i (UNVERIFIED).

    # SOURCE: they follow Nelson's dimensional N_beta = 4.495 1/s^2 (= LaRCsim's), i.e.
    C_nbeta = 0.0701, not App. B's printed 0.071: with 0.0701 every root is within its printed
    digits plus the envelope, in Nelson's form and in the full trimmed model. With the file's
    0.071 the Dutch-roll Im comes out 2.3467 (0.50 % high, 1.2 x the allowance).
    """
    ac = load_aircraft("navion")
    keys = [("roll", "re"), ("spiral", "re"), ("dutch_roll", "re"), ("dutch_roll", "im")]
    implied = {"Cn_beta": LARCSIM_DISAGREES["N_beta"][1]}
    rows, bad = _check_roots(*_nelson_form(ac, implied), keys)
    assert not bad, table_text(rows)
    cond = FlightCondition.named(ac, "sea_level")
    moved = ac.with_derivatives(implied)
    rows, bad = _check_roots(moved, cond, build_linear_model(moved, cond), keys)
    assert not bad, table_text(rows)
    rows, bad = _check_roots(ac, cond, build_linear_model(ac, cond), keys)
    assert [r[0] for r in bad] == ["dutch_roll im"], table_text(rows)
