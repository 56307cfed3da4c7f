"""The aircraft's force and moment model built from the data file.

This is the single definition of the aerodynamic and propulsive model that
both sides implement: :mod:`rq4verify.linear` linearizes it in closed form, and
:mod:`rq4verify.aircraft_xml` writes it as JSBSim functions. The derivatives of the
data file are the first-order Taylor coefficients of this model about the
reference condition (alpha_ref, V_ref, zero deflections), so at the
reference the linearization *is* the report's small-perturbation model.

Model (all angles rad, rates rad/s; hats: c_hat = c/(2V), b_hat = b/(2V))::

    u_hat = V / V_ref - 1
    CL = CL_ref + CL_alpha (alpha - alpha_ref) + CL_u u_hat
         + CL_alphadot alphadot c_hat + CL_q q c_hat + CL_de de              (lift, wind axes)
    CD = CD_ref + CD_alpha (alpha - alpha_ref) + CD_u u_hat + CD_de de      (drag, wind axes)
    Cm = Cm0 + Cm_alpha (alpha - alpha_ref) + Cm_u u_hat
         + Cm_alphadot alphadot c_hat + Cm_q q c_hat + Cm_de de            (pitch, about y)
    CY = CY_beta beta + CY_p p' b_hat + CY_r r' b_hat + CY_da da + CY_dr dr (y force)
    Cl' = Cl_beta beta + Cl_p p' b_hat + Cl_r r' b_hat + Cl_da da + Cl_dr dr   (roll, about x')
    Cn' = (Cn_beta + CnT_beta) beta + Cn_p p' b_hat + Cn_r r' b_hat
          + Cn_da da + Cn_dr dr                                           (yaw, about z')
    T  = T_cmd (V / V_ref)^n_V (rho / rho_SL)^n_rho    along x_b rotated by thrust_angle,
         through the point thrust_offset_m above the CG: pitching moment -offset T cos(thrust_angle)

The primed axes x', z' and rates p', r' (rates relative to the air) are those of
the aircraft's ``derivative_frame`` (:mod:`rq4verify.linear.conventions`, "The
derivative frame"; the rotation is :mod:`rq4verify.linear.axes`):

* ``"stability"``: the stability axes of the **current** alpha, with the
  derivatives as given in (or rotated to) the reference stability axes
  (:func:`lateral_derivatives_in`)::

      p' = p_s = p cos(alpha) + r sin(alpha),  r' = r_s = r cos(alpha) - p sin(alpha)
      Cl_b = Cl' cos(alpha) - Cn' sin(alpha),  Cn_b = Cl' sin(alpha) + Cn' cos(alpha)

  (JSBSim's ``frame="STABILITY"`` moment axes). Linearized at a level trim
  (lateral moments zero there, so the alpha dependence of the rotation drops out
  at first order) the body-axis derivatives are the stability-axis ones rotated
  by the *trim* alpha (:func:`body_lateral_derivatives`).
* ``"body_fixed"``: the body axes and body rates, p' = p, r' = r, with the
  derivatives in body axes (stability-axis data rotated once by alpha_ref).

The two coincide at alpha = alpha_ref. Lift and drag follow the wind in both;
pitch, q and the y force are along the rotation axis: the longitudinal model is
the same in both frames.

CL_ref is the data's C_L, or, with ``reference.anchor_condition``, the
level-flight C_L at that condition (see :func:`anchored_CL`). Cm0 = -C_mTs anchors the pitching moment so that aerodynamic plus thrust
moment vanish at the reference (C_mTs = -offset C_Ts / c, C_Ts = C_D_ref
/ cos(alpha_ref + thrust_angle) in level flight); it does not depend on the
density because both thrust and aerodynamic moment scale with q there.

Rate derivatives act on body rates relative to the air.
"""

from __future__ import annotations

from dataclasses import dataclass

from .aircraft_data import AircraftData, LateralDerivatives, anchored_CL
from .axes import body_to_stability_lateral, stability_to_body_lateral
from .units import isa_density_kg_m3

RHO_SEA_LEVEL_KG_M3 = isa_density_kg_m3(0.0)


@dataclass(frozen=True)
class AeroConstants:
    """Constants of the force model derived from a data file (SI, rad)."""

    alpha_ref_rad: float
    speed_ref_mps: float
    CL_ref: float
    CD_ref: float
    Cm0: float
    CT_ref: float
    CmT_ref: float

    def to_dict(self) -> dict:
        from dataclasses import asdict
        return asdict(self)




def aero_constants(aircraft: AircraftData) -> AeroConstants:
    """Anchor constants of the model (see module docstring)."""
    import math

    ref = aircraft.reference
    prop = aircraft.propulsion
    CT_ref = ref.CD / math.cos(ref.alpha_rad + prop.thrust_angle_rad)
    CmT_ref = -prop.thrust_offset_m * CT_ref * math.cos(prop.thrust_angle_rad) / aircraft.geometry.chord_m
    return AeroConstants(alpha_ref_rad=ref.alpha_rad, speed_ref_mps=ref.speed_mps, CL_ref=anchored_CL(aircraft),
                         CD_ref=ref.CD, Cm0=-CmT_ref, CT_ref=CT_ref, CmT_ref=CmT_ref)


def thrust_factor(aircraft: AircraftData, speed_mps: float, density_kg_m3: float) -> float:
    """T / T_cmd = (V/V_ref)^n_V (rho/rho_SL)^n_rho [-]."""
    prop = aircraft.propulsion
    return ((speed_mps / aircraft.reference.speed_mps) ** prop.speed_exponent
            * (density_kg_m3 / RHO_SEA_LEVEL_KG_M3) ** prop.density_exponent)


def thrust_per_throttle_N(aircraft: AircraftData, speed_mps: float, density_kg_m3: float) -> float:
    """dT/d(throttle) [N per unit of normalized throttle] at a speed and density.

    The thrust law is T = throttle T_max,SL (V/V_ref)^n_V (rho/rho_SL)^n_rho, so the slope is
    ``max_thrust_sl_N`` times :func:`thrust_factor`; a file that gives ``[propulsion]
    thrust_per_throttle_N`` (the slope at the reference condition, e.g. measured on a JSBSim
    engine whose thrust is not linear in throttle) scales that value by the same law from the
    reference condition instead.
    """
    prop = aircraft.propulsion
    factor = thrust_factor(aircraft, speed_mps, density_kg_m3)
    if prop.thrust_per_throttle_ref_N is None:
        return prop.max_thrust_sl_N * factor
    ref = aircraft.reference
    return prop.thrust_per_throttle_ref_N * factor / thrust_factor(
        aircraft, ref.speed_mps, isa_density_kg_m3(ref.altitude_m))


def max_thrust_N(aircraft: AircraftData, speed_mps: float, density_kg_m3: float) -> float:
    """Full-throttle thrust [N] at a speed and density."""
    return aircraft.propulsion.max_thrust_sl_N * thrust_factor(aircraft, speed_mps, density_kg_m3)


def lateral_derivatives_in(aircraft: AircraftData, axes: str) -> LateralDerivatives:
    """The data's lateral derivatives about the reference ``"stability"`` or ``"body"`` axes.

    The file gives them in ``aircraft.derivative_axes`` at alpha_ref; the other
    axes are a rotation by alpha_ref (:mod:`rq4verify.linear.axes`; a rotated
    set has the thrust sideslip term folded into ``Cn_beta``).
    """
    if axes not in ("stability", "body"):
        raise ValueError(f"axes must be 'stability' or 'body', got {axes!r}")
    lat, alpha_ref = aircraft.lateral, aircraft.reference.alpha_rad
    if axes == aircraft.derivative_axes:
        return lat
    if axes == "body":
        return stability_to_body_lateral(lat, alpha_ref)
    return body_to_stability_lateral(lat, alpha_ref)


def body_lateral_derivatives(aircraft: AircraftData, alpha_rad: float) -> LateralDerivatives:
    """Body-axis lateral derivatives of the model linearized at angle of attack ``alpha_rad``.

    In the ``"stability"`` frame the reference stability-axis derivatives
    rotated by ``alpha_rad``; in ``"body_fixed"`` the body-axis ones whatever
    ``alpha_rad`` (see the module docstring). With body rates p, r.
    """
    if aircraft.derivative_frame == "stability":
        return stability_to_body_lateral(lateral_derivatives_in(aircraft, "stability"), alpha_rad)
    return lateral_derivatives_in(aircraft, "body")
