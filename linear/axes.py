"""Rotations between the stability and body axes (about y, by the angle of attack).

The rotation and its sign are stated in :mod:`rq4verify.linear.conventions`
("Stability and body axes"): x_s lies along the projection of the air-relative
velocity on the body x-z plane, i.e. x_b rotated nose-down by alpha about y_b,
so a vector with stability components (a_s, b, c_s) has the body components::

    a_b = a_s cos(alpha) - c_s sin(alpha)
    c_b = a_s sin(alpha) + c_s cos(alpha)

(the matrix T_s2b of JSBSim's ``FGAerodynamics::BuildStabilityTransformMatrices``,
read in the JSBSim 1.3 sources, which JSBSim applies to ``frame="STABILITY"``
moments). Moments transform as vectors (L, N), body rates
inversely (p_s = p cos alpha + r sin alpha, r_s = r cos alpha - p sin alpha),
and the inertia tensor as J_b = T_s2b J_s T_s2b^T.

Applied to the dimensionless lateral derivatives this is the standard
stability-to-body conversion of tabulated derivatives (the one Heffley & Jewell,
NASA CR-2144, 1972, use between their stability- and body-axis tables). Every
formula below is the rotation written out (no equation numbers are cited because
none were checked against the books); ``tests/linear/test_axes.py`` checks them against
a hand conversion, a rotation of the moment and rate vectors, and a point-mass
inertia. The longitudinal derivatives do not change:
q, the pitching moment and the y force are along y, which the rotation keeps, and
lift and drag are wind-axis forces in both frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["stability_to_body_lateral", "body_to_stability_lateral", "stability_to_body_inertia",
           "BodyInertia"]


def stability_to_body_lateral(lat, alpha_rad: float):
    """Lateral derivatives of stability axes re-expressed in body axes rotated by ``alpha_rad``.

    Parameters
    ----------
    lat : rq4verify.linear.aircraft_data.LateralDerivatives
        Dimensionless derivatives [1/rad, or per unit p b/(2V), r b/(2V)] taken
        about the stability axes and with respect to stability-axis rates.
    alpha_rad : float
        Angle of attack of x_b above x_s [rad].

    Returns
    -------
    LateralDerivatives
        The same force and moment model about the body axes with body rates.
        The thrust sideslip term is folded into ``Cn_beta`` (``CnT_beta = 0``):
        rotated, it contributes to the rolling moment too. Formulas (ca =
        cos alpha, sa = sin alpha; x = beta, da, dr)::

            Cl_x,b = Cl_x ca - Cn_x sa            Cn_x,b = Cl_x sa + Cn_x ca
            Cl_p,b = Cl_p ca^2 - (Cl_r + Cn_p) sa ca + Cn_r sa^2
            Cl_r,b = Cl_r ca^2 + (Cl_p - Cn_r) sa ca - Cn_p sa^2
            Cn_p,b = Cn_p ca^2 + (Cl_p - Cn_r) sa ca - Cl_r sa^2
            Cn_r,b = Cn_r ca^2 + (Cl_r + Cn_p) sa ca + Cl_p sa^2
            CY_p,b = CY_p ca - CY_r sa            CY_r,b = CY_p sa + CY_r ca

        and CY_beta, CY_da, CY_dr unchanged (y is the rotation axis).
    """
    import dataclasses

    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    out = {}
    cn_beta = lat.Cn_beta + lat.CnT_beta
    for x, cl, cn in (("beta", lat.Cl_beta, cn_beta), ("da", lat.Cl_da, lat.Cn_da),
                      ("dr", lat.Cl_dr, lat.Cn_dr)):
        out[f"Cl_{x}"] = cl * ca - cn * sa
        out[f"Cn_{x}"] = cl * sa + cn * ca
    Clp, Clr, Cnp, Cnr = lat.Cl_p, lat.Cl_r, lat.Cn_p, lat.Cn_r
    # L_b(p, r) = ca L_s(p_s, r_s) - sa N_s(p_s, r_s), p_s = p ca + r sa, r_s = -p sa + r ca
    out["Cl_p"] = Clp * ca * ca - (Clr + Cnp) * sa * ca + Cnr * sa * sa
    out["Cl_r"] = Clr * ca * ca + (Clp - Cnr) * sa * ca - Cnp * sa * sa
    out["Cn_p"] = Cnp * ca * ca + (Clp - Cnr) * sa * ca - Clr * sa * sa
    out["Cn_r"] = Cnr * ca * ca + (Clr + Cnp) * sa * ca + Clp * sa * sa
    out["CY_p"] = lat.CY_p * ca - lat.CY_r * sa
    out["CY_r"] = lat.CY_p * sa + lat.CY_r * ca
    return dataclasses.replace(lat, CnT_beta=0.0, **out)


def body_to_stability_lateral(lat, alpha_rad: float):
    """The inverse of :func:`stability_to_body_lateral` (a rotation by ``-alpha_rad``)."""
    return stability_to_body_lateral(lat, -alpha_rad)


@dataclass(frozen=True)
class BodyInertia:
    """The x-z inertias in body axes [kg m^2]; ``Ixz_kg_m2`` = +integral(x z dm)."""

    Ixx_kg_m2: float
    Izz_kg_m2: float
    Ixz_kg_m2: float

    def to_dict(self) -> dict:
        import dataclasses
        return dataclasses.asdict(self)


def stability_to_body_inertia(Ixx_s_kg_m2: float, Izz_s_kg_m2: float, Ixz_s_kg_m2: float,
                              alpha_rad: float) -> BodyInertia:
    """Body-axis Ixx, Izz, Ixz from stability-axis ones at the reference ``alpha_rad``.

    With Ixz = +integral(x z dm) and x_b = x_s ca - z_s sa, z_b = x_s sa + z_s ca
    (ca = cos alpha, sa = sin alpha), the integrals give (J_b = T_s2b J_s T_s2b^T)::

        Ixx_b = Ixx_s ca^2 + Izz_s sa^2 + Ixz_s sin(2 alpha)
        Izz_b = Izz_s ca^2 + Ixx_s sa^2 - Ixz_s sin(2 alpha)
        Ixz_b = Ixz_s cos(2 alpha) + (Izz_s - Ixx_s) sin(2 alpha) / 2

    Iyy is unchanged. Check: a unit mass on x_s (along the velocity) has
    Ixx_s = 0, Izz_s = 1, Ixz_s = 0 and sits at z_b = sin alpha, so Ixx_b = sa^2.
    """
    ca2, sa2 = math.cos(alpha_rad) ** 2, math.sin(alpha_rad) ** 2
    s2, c2 = math.sin(2.0 * alpha_rad), math.cos(2.0 * alpha_rad)
    return BodyInertia(Ixx_kg_m2=Ixx_s_kg_m2 * ca2 + Izz_s_kg_m2 * sa2 + Ixz_s_kg_m2 * s2,
                       Izz_kg_m2=Izz_s_kg_m2 * ca2 + Ixx_s_kg_m2 * sa2 - Ixz_s_kg_m2 * s2,
                       Ixz_kg_m2=Ixz_s_kg_m2 * c2 + 0.5 * (Izz_s_kg_m2 - Ixx_s_kg_m2) * s2)
