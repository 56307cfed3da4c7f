"""The NT-33A (NASA CR-2144 Section II, flight condition 1) and the 747 (Section IX, FC9 and FC3)
against their printed modes, dimensional derivatives and matrices (tolerances: see
tests/linear/test_published_aircraft.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from rq4verify.linear import load_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.precision import printed_tolerance

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import cr2144  # noqa: E402  (tests/cr2144.py: the 747's printed values and their conversion)
from rq4verify.vocabulary import short_names

# tests/linear/published_values.py: the sources' conventions, shared
from published_values import (SLUGFT3_KGM3, FT_UNITS, mode_value, input_envelope, reference_state,
                              body_axis_derivatives, derivative_envelope, table_text)


# ----------------------------------------------------------------------------------------------
# NT-33A: NASA CR-2144 Section II, flight condition 1
# ----------------------------------------------------------------------------------------------
#: Table II-4 (elevator denominator) and II-8 (aileron denominator), as printed (celikgo/galata's
#: transcription); the lateral identification is fixed by App. A's worked example of this very
#: condition, "(s + .0318)(s + 2.20)(s^2 + 2 x .0609 x 1.13 s + 1.13^2)".
CR2144_NT33A_MODES = {("short_period", "wn"): "1.59", ("short_period", "zeta"): "0.622",
                      ("phugoid", "wn"): "0.172", ("phugoid", "zeta"): "0.0948",
                      ("roll", "inv_tau"): "2.20", ("spiral", "inv_tau"): "0.0318",
                      ("dutch_roll", "wn"): "1.13", ("dutch_roll", "zeta"): "0.0609"}


@pytest.fixture(scope="module")
def nt33a():
    ac = load_aircraft("nt33a")
    cond = FlightCondition.named(ac, "sea_level")
    return ac, cond, build_linear_model(ac, cond)


@pytest.mark.parametrize("mode,quantity", list(CR2144_NT33A_MODES))
def test_cr2144_nt33a_fc1_modes(nt33a, mode, quantity):
    """Full-model roots at ISA sea level (trim alpha 2.148 deg) against Tables II-4 / II-8.

    CR-2144 evaluates its model at alpha = 2.20 deg with C_L = 0.813 = W/(qS) (no thrust term),
    0.052 deg above the level trim; the difference is inside the input envelope (the file is
    deliberately not anchored: anchoring moves the phugoid zeta +0.6 %).
    """
    ac, cond, lm = nt33a
    text = CR2144_NT33A_MODES[(mode, quantity)]
    ours = mode_value(getattr(lm.modes, mode).eigenvalue, quantity)
    allowed = printed_tolerance(text) + input_envelope(ac, cond, lm, mode, quantity)
    assert abs(ours - float(text)) <= allowed, table_text([(f"{mode} {quantity}", ours, float(text), allowed)])


#: Tables II-3 (body axes, ft, s) and II-7 (body axes, primed, US rudder), as printed.
CR2144_NT33A_DIMENSIONAL = {
    "X_u": "-0.0391", "Z_u": "-0.248", "M_u": "0.000318", "X_w": "0.0815", "Z_w": "-0.936",
    "M_w": "-0.00827", "M_wdot": "-0.00152", "M_q": "-0.694", "X_de": "0.516", "Z_de": "-13.4",
    "M_de": "-4.19", "Y_v": "-0.125", "L'_beta": "-5.49", "N'_beta": "0.667", "L'_p": "-2.03",
    "N'_p": "-0.116", "L'_r": "0.641", "N'_r": "-0.207", "L'_da": "6.01", "N'_da": "0.0286",
    "Y_dr": "0.0295", "L'_dr": "-0.0125", "N'_dr": "-1.24"}
#: The US rudder of the tables against this project's (the loader flipped the file's printed signs).
_US_RUDDER = {"Y_dr", "L'_dr", "N'_dr"}


@pytest.mark.parametrize("key", list(CR2144_NT33A_DIMENSIONAL))
def test_cr2144_nt33a_fc1_dimensional_derivatives(key):
    """Our force model's body-axis dimensional derivatives at CR-2144's own point against Tables II-3/II-7.

    The point is CR-2144's: alpha = 2.20 deg, zero elevator, C_L = 0.813, at its density
    rho = 2 Q/V^2 (Q = 61.7 psf, 0.13 % below ISA sea level's 61.78). Table II-7 checks what
    the loader did to the printed stability-axis data: the rotation to body axes by alpha_ref,
    the US rudder sign and Ixz = +integral(x z dm) (primed L' = (L + (Ixz/Ix) N)/D).
    """
    ac = load_aircraft("nt33a")
    rho = 2 * 61.7 / 228.0**2 * SLUGFT3_KGM3
    cond = FlightCondition.from_isa(0.0, ac.reference.speed_kt, density_kg_m3=rho)
    ours = body_axis_derivatives(ac, reference_state(ac, cond))[key] / FT_UNITS.get(key, 1.0)
    env = derivative_envelope(ac, cond, key) / FT_UNITS.get(key, 1.0)
    if key in _US_RUDDER:
        ours = -ours
    text = CR2144_NT33A_DIMENSIONAL[key]
    allowed = printed_tolerance(text) + env
    assert abs(ours - float(text)) <= allowed, table_text([(key, ours, float(text), allowed)])


# ----------------------------------------------------------------------------------------------
# Boeing 747: NASA CR-2144 Section IX, FC9 and FC3
# ----------------------------------------------------------------------------------------------
_CR2144_747_MODES = {"phugoid_wn": ("phugoid", "wn"), "phugoid_zeta": ("phugoid", "zeta"),
                     "short_period_wn": ("short_period", "wn"), "short_period_zeta": ("short_period", "zeta"),
                     "spiral_inv_tau": ("spiral", "inv_tau"), "roll_inv_tau": ("roll", "inv_tau"),
                     "dutch_roll_wn": ("dutch_roll", "wn"), "dutch_roll_zeta": ("dutch_roll", "zeta")}


@pytest.fixture(scope="module", params=["fc9", "fc3"])
def b747(request):
    ac = load_aircraft(cr2144.NAMES[request.param])
    cond = FlightCondition.named(ac, "cr2144_density")
    return request.param, ac, cond, build_linear_model(ac, cond)


@pytest.mark.parametrize("published", list(_CR2144_747_MODES))
def test_cr2144_b747_modes(b747, published):
    """Full-model roots at CR-2144's density against Tables IX-5 (elevator) and IX-9 (aileron).

    # SOURCE: CR-2144's q-bar (177 psf at 774 ft/s, FC9) implies rho = 0.30454 kg/m^3, 0.62 %
    above ISA at 40,000 ft (more than q-bar's rounding, 0.28 %); its derivatives are reproduced
    only there ([conditions.cr2144_density], the anchor: trim at alpha0 with zero elevator). At
    ISA 40,000 ft the short-period wn is 0.59 % low and the roll 1/T 0.69 % low, outside the
    envelope. The envelope here comes from the 747 file's precisions: the half-units of the printed
    dimensional derivatives propagated through the conversion (tests/cr2144.py).
    """
    key, ac, cond, lm = b747
    mode, quantity = _CR2144_747_MODES[published]
    text = cr2144.printed(key).text[published]
    ours = mode_value(getattr(lm.modes, mode).eigenvalue, quantity)
    allowed = printed_tolerance(text) + input_envelope(ac, cond, lm, mode, quantity)
    assert abs(ours - float(text)) <= allowed, table_text([(f"{key} {mode} {quantity}", ours, float(text), allowed)])


def test_cr2144_b747_lateral_matrices(b747):
    """The lateral model (beta, p, r, phi; aileron, rudder) is CR-2144's primed Table IX-8 model.

    CR-2144's form (App. A): beta' = Y_v beta + (W0/U0... ) -- at the reference, in body axes,
    beta' = Y_v beta + sin(a0) p - cos(a0) r + g cos(theta0)/V phi + Y*_dr dr, p' = L'_beta beta +
    L'_p p + L'_r r + L'_da da + L'_dr dr, r' likewise with N'. Entries agree to the 6 significant
    digits the file is written with (2e-5 relative); the rudder column with CR-2144's sign
    flipped (trailing edge left positive there, nose right here).
    """
    key, ac, cond, lm = b747
    d = cr2144.printed(key).values()
    lat = lm.lateral
    names = short_names(lat.state_labels)
    A = np.asarray(lat.A)
    B = np.asarray(lat.B)
    i = {n: names.index(n) for n in ("beta", "p", "r")}
    j = {n: short_names(lat.input_labels).index(n) for n in ("aileron", "rudder")}
    expected = {("p", "beta"): d["L_beta"], ("p", "p"): d["L_p"], ("p", "r"): d["L_r"],
                ("r", "beta"): d["N_beta"], ("r", "p"): d["N_p"], ("r", "r"): d["N_r"],
                ("beta", "beta"): d["Y_v"]}
    for (row, col), value in expected.items():
        assert A[i[row], i[col]] == pytest.approx(value, rel=2e-5), (row, col)
    controls = {("p", "aileron"): d["L_da"], ("r", "aileron"): d["N_da"], ("p", "rudder"): -d["L_dr"],
                ("r", "rudder"): -d["N_dr"], ("beta", "rudder"): -d["Y_dr"]}
    for (row, col), value in controls.items():
        assert B[i[row], j[col]] == pytest.approx(value, rel=2e-5), (row, col)
