"""Stability <-> body axes: the rotation of lateral derivatives and inertias (linear.axes)."""

import dataclasses
import math

import numpy as np
import pytest

from rq4verify.linear.aircraft_data import LateralDerivatives
from rq4verify.linear.axes import (body_to_stability_lateral, stability_to_body_inertia,
                                   stability_to_body_lateral)

# NASA CR-2144 (Heffley & Jewell 1972), NT-33A flight condition 1, stability axes, per rad,
# rudder flipped to this project's convention; alpha_ref = 2.2 deg
NT33A_S = LateralDerivatives(CY_beta=-0.72, CY_p=0.0, CY_r=0.0, Cl_beta=-0.127, Cl_p=-0.57,
                             Cl_r=0.20, Cn_beta=0.049, Cn_p=-0.045, Cn_r=-0.16, CnT_beta=0.0,
                             Cl_da=0.14, Cl_dr=0.002, CY_da=0.0, CY_dr=-0.17, Cn_da=-0.009,
                             Cn_dr=0.073)


def test_hand_converted_case():
    """A hand conversion at 2.2 deg: ca = 0.999263, sa = 0.038388 (ca^2 = 0.998526,
    sa ca = 0.038360, sa^2 = 0.001474); six-digit hand arithmetic, hence abs=2e-6."""
    b = stability_to_body_lateral(NT33A_S, math.radians(2.2))
    # Cn_beta,b = Cl_beta sa + Cn_beta ca = -0.127 x 0.038388 + 0.049 x 0.999263 = 0.044089
    assert b.Cn_beta == pytest.approx(0.044089, abs=2e-6)
    # Cl_beta,b = Cl_beta ca - Cn_beta sa = -0.126906 - 0.001881 = -0.128787
    assert b.Cl_beta == pytest.approx(-0.128787, abs=2e-6)
    # Cn_p,b = Cn_p ca^2 + (Cl_p - Cn_r) sa ca - Cl_r sa^2
    #        = -0.044934 - 0.015727 - 0.000295 = -0.060956
    assert b.Cn_p == pytest.approx(-0.060956, abs=2e-6)
    # Cl_r,b = Cl_r ca^2 + (Cl_p - Cn_r) sa ca - Cn_p sa^2 = 0.199705 - 0.015727 + 0.000066
    assert b.Cl_r == pytest.approx(0.184044, abs=2e-6)
    # y is the rotation axis: the side-force angle derivatives do not change
    assert (b.CY_beta, b.CY_da, b.CY_dr) == (NT33A_S.CY_beta, NT33A_S.CY_da, NT33A_S.CY_dr)


def test_rotation_of_the_moment_and_rate_vectors():
    """Body derivatives at body rates = stability moments at stability rates, rotated."""
    rng = np.random.default_rng(7)
    lat = LateralDerivatives(*rng.normal(size=16))
    a = 0.3
    b = stability_to_body_lateral(lat, a)
    ca, sa = math.cos(a), math.sin(a)
    for _ in range(5):
        beta, p, r, da, dr = rng.normal(size=5)
        ps, rs = p * ca + r * sa, r * ca - p * sa
        Ls = lat.Cl_beta * beta + lat.Cl_p * ps + lat.Cl_r * rs + lat.Cl_da * da + lat.Cl_dr * dr
        Ns = ((lat.Cn_beta + lat.CnT_beta) * beta + lat.Cn_p * ps + lat.Cn_r * rs
              + lat.Cn_da * da + lat.Cn_dr * dr)
        Ys = lat.CY_beta * beta + lat.CY_p * ps + lat.CY_r * rs + lat.CY_da * da + lat.CY_dr * dr
        Lb = b.Cl_beta * beta + b.Cl_p * p + b.Cl_r * r + b.Cl_da * da + b.Cl_dr * dr
        Nb = (b.Cn_beta + b.CnT_beta) * beta + b.Cn_p * p + b.Cn_r * r + b.Cn_da * da + b.Cn_dr * dr
        Yb = b.CY_beta * beta + b.CY_p * p + b.CY_r * r + b.CY_da * da + b.CY_dr * dr
        assert Lb == pytest.approx(Ls * ca - Ns * sa, rel=1e-12, abs=1e-12)
        assert Nb == pytest.approx(Ls * sa + Ns * ca, rel=1e-12, abs=1e-12)
        assert Yb == pytest.approx(Ys, rel=1e-12, abs=1e-12)


def test_round_trip_and_zero_angle():
    back = body_to_stability_lateral(stability_to_body_lateral(NT33A_S, 0.2), 0.2)
    for k, v in dataclasses.asdict(NT33A_S).items():
        assert getattr(back, k) == pytest.approx(v, abs=1e-15), k
    assert stability_to_body_lateral(NT33A_S, 0.0) == NT33A_S


def test_thrust_sideslip_term_is_folded_into_Cn_beta():
    lat = dataclasses.replace(NT33A_S, CnT_beta=0.01)
    b = stability_to_body_lateral(lat, 0.1)
    ref = stability_to_body_lateral(dataclasses.replace(NT33A_S, Cn_beta=0.059), 0.1)
    assert b.CnT_beta == 0.0
    assert (b.Cn_beta, b.Cl_beta) == pytest.approx((ref.Cn_beta, ref.Cl_beta), abs=1e-15)


def test_point_mass_inertia():
    """A unit mass at (x_s, z_s) = (1, 0.5): body position by the rotation, integrals by hand."""
    a = 0.25
    xs, zs = 1.0, 0.5
    xb, zb = xs * math.cos(a) - zs * math.sin(a), xs * math.sin(a) + zs * math.cos(a)
    b = stability_to_body_inertia(Ixx_s_kg_m2=zs**2, Izz_s_kg_m2=xs**2, Ixz_s_kg_m2=xs * zs,
                                  alpha_rad=a)
    assert b.Ixx_kg_m2 == pytest.approx(zb**2, rel=1e-12)
    assert b.Izz_kg_m2 == pytest.approx(xb**2, rel=1e-12)
    assert b.Ixz_kg_m2 == pytest.approx(xb * zb, rel=1e-12)


def test_inertia_is_the_tensor_rotation():
    """J_b = T J_s T^T with T = T_s2b (JSBSim's stability-to-body matrix), Ixz = +int(xz dm)."""
    a = math.radians(4.6)
    Ix, Iz, Ixz = 1.82e7, 4.97e7, 9.7e5
    ca, sa = math.cos(a), math.sin(a)
    T = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])
    J_s = np.array([[Ix, 0.0, -Ixz], [0.0, 1.0, 0.0], [-Ixz, 0.0, Iz]])
    J_b = T @ J_s @ T.T
    b = stability_to_body_inertia(Ix, Iz, Ixz, a)
    assert b.Ixx_kg_m2 == pytest.approx(J_b[0, 0], rel=1e-12)
    assert b.Izz_kg_m2 == pytest.approx(J_b[2, 2], rel=1e-12)
    assert b.Ixz_kg_m2 == pytest.approx(-J_b[0, 2], rel=1e-12)
