"""An independent implementation of the nonlinear equations of motion (tests only).

Written from the `linear.aero` model statement and the equations in the
`linear.model` docstring, *without* the closed-form partial derivatives, so
that central differences of these functions check `linear.model`'s Jacobians.
"""

from __future__ import annotations

import math

import numpy as np

from rq4verify.linear.aero import RHO_SEA_LEVEL_KG_M3, aero_constants
from rq4verify.linear.units import isa_density_kg_m3


def longitudinal_rates(ac, trim, x, de, altitude_coupled=False):
    """d/dt of (V, alpha, theta, q[, h]) for absolute states x and elevator de [rad].

    alpha_dot appears on both sides (lift and moment depend on it): solved by
    fixed-point iteration.
    """
    k = aero_constants(ac)
    lon, geo, prop = ac.longitudinal, ac.geometry, ac.propulsion
    c = trim.condition
    V, alpha, theta, q = x[:4]
    h = x[4] if altitude_coupled else c.altitude_m
    if altitude_coupled:
        rho = c.density_kg_m3 * isa_density_kg_m3(h) / isa_density_kg_m3(c.altitude_m)
    else:
        rho = c.density_kg_m3
    m, Iy, g = ac.mass.mass_kg, ac.mass.Iyy_kg_m2, c.gravity_mps2
    qS = 0.5 * rho * V**2 * geo.wing_area_m2
    T = trim.thrust_cmd_N * (V / k.speed_ref_mps) ** prop.speed_exponent * (
        rho / RHO_SEA_LEVEL_KG_M3) ** prop.density_exponent
    eps = prop.thrust_angle_rad
    uh = V / k.speed_ref_mps - 1.0
    ch = geo.chord_m / (2 * V)
    da = alpha - k.alpha_ref_rad
    alphadot = 0.0
    for _ in range(60):
        CL = (k.CL_ref + lon.CL_alpha * da + lon.CL_u * uh + lon.CL_alphadot * alphadot * ch
              + lon.CL_q * q * ch + lon.CL_de * de)
        CD = k.CD_ref + lon.CD_alpha * da + lon.CD_u * uh + lon.CD_de * de
        Cm = (k.Cm0 + lon.Cm_alpha * da + lon.Cm_u * uh + lon.Cm_alphadot * alphadot * ch
              + lon.Cm_q * q * ch + lon.Cm_de * de)
        L, D = qS * CL, qS * CD
        new = (-T * math.sin(alpha + eps) - L + m * g * math.cos(theta - alpha)) / (m * V) + q
        if abs(new - alphadot) < 1e-15:
            break
        alphadot = new
    Vdot = (T * math.cos(alpha + eps) - D - m * g * math.sin(theta - alpha)) / m
    qdot = (qS * geo.chord_m * Cm - prop.thrust_offset_m * math.cos(eps) * T) / Iy
    out = [Vdot, alphadot, q, qdot]
    if altitude_coupled:
        out.append(V * math.sin(theta - alpha))
    return np.array(out)


def derivative_axes_angle(ac, alpha_rad, frame=None):
    """Angle [rad] of the axes the data's lateral derivatives act in, above the body x axis.

    From the model statement (linear.aero, linear.conventions): the data are
    stability axes at alpha_ref (or body axes) and live in the stability axes of
    the current alpha (frame "stability") or stay where they are at alpha_ref
    (frame "body_fixed"). Rotations about y add, so the data act in axes
    rotated by (alpha or alpha_ref) - (alpha_ref if the data are body axes).
    """
    frame = ac.derivative_frame if frame is None else frame
    alpha_ref = ac.reference.alpha_rad
    held = alpha_rad if frame == "stability" else alpha_ref
    return held - (alpha_ref if ac.derivative_axes == "body" else 0.0)


def lateral_rates(ac, trim, x, da_rad, dr_rad, frame=None):
    """d/dt of (beta, p, r, phi, psi) for small lateral states about a level trim.

    ``frame``: the derivative frame ("stability" or "body_fixed"; default the
    aircraft's). The rates the derivatives see and the moments they give are
    rotated here from the statement, p' = p cos a + r sin a, r' = r cos a - p sin a,
    L_b = L' cos a - N' sin a, N_b = L' sin a + N' cos a, written out
    independently of linear.axes.
    """
    lat, geo, mp = ac.lateral, ac.geometry, ac.mass
    c = trim.condition
    beta, p_b, r_b, phi, psi = x
    V, a0, th = c.speed_mps, trim.alpha_rad, trim.theta_rad
    qS = c.dynamic_pressure_Pa * geo.wing_area_m2
    bh = geo.span_m / (2 * V)
    # lateral perturbations leave alpha at its trim value (u, w fixed below)
    a = derivative_axes_angle(ac, a0, frame)
    p = p_b * math.cos(a) + r_b * math.sin(a)
    r = r_b * math.cos(a) - p_b * math.sin(a)
    CY = lat.CY_beta * beta + lat.CY_p * p * bh + lat.CY_r * r * bh + lat.CY_da * da_rad + lat.CY_dr * dr_rad
    Cl_d = lat.Cl_beta * beta + lat.Cl_p * p * bh + lat.Cl_r * r * bh + lat.Cl_da * da_rad + lat.Cl_dr * dr_rad
    Cn_d = ((lat.Cn_beta + lat.CnT_beta) * beta + lat.Cn_p * p * bh + lat.Cn_r * r * bh
            + lat.Cn_da * da_rad + lat.Cn_dr * dr_rad)
    Cl = Cl_d * math.cos(a) - Cn_d * math.sin(a)
    Cn = Cl_d * math.sin(a) + Cn_d * math.cos(a)
    p, r = p_b, r_b
    # body velocities and the side-force equation m (v' + r u - p w) = Y + m g cos(theta) sin(phi)
    u, w = V * math.cos(a0), V * math.sin(a0)
    vdot = qS * CY / mp.mass_kg + c.gravity_mps2 * math.cos(th) * math.sin(phi) - r * u + p * w
    beta_dot = vdot / (V * math.cos(beta))
    J = np.array([[mp.Ixx_kg_m2, -mp.Ixz_kg_m2], [-mp.Ixz_kg_m2, mp.Izz_kg_m2]])
    pdot, rdot = np.linalg.solve(J, [qS * geo.span_m * Cl, qS * geo.span_m * Cn])
    phidot = p + math.tan(th) * (r * math.cos(phi))
    psidot = r * math.cos(phi) / math.cos(th)
    return np.array([beta_dot, pdot, rdot, phidot, psidot])


def jacobian(f, x0, u0, steps):
    """Central-difference Jacobians (A, B) of f(x, u) about (x0, u0)."""
    x0, u0 = np.asarray(x0, float), np.asarray(u0, float)
    n, m = x0.size, u0.size
    A, B = np.zeros((n, n)), np.zeros((n, m))
    for j in range(n):
        e = np.zeros(n); e[j] = steps[j]
        A[:, j] = (f(x0 + e, u0) - f(x0 - e, u0)) / (2 * steps[j])
    for j in range(m):
        e = np.zeros(m); e[j] = 1e-6
        B[:, j] = (f(x0, u0 + e) - f(x0, u0 - e)) / 2e-6
    return A, B
