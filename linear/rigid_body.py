"""The full rigid-body linearization of a force model given by its Jacobian (six degrees of freedom).

The data file's models (:mod:`rq4verify.linear.model`) hold the derivatives a symmetric aircraft
needs, split into a longitudinal and a lateral block. A force model measured on a JSBSim model
(:mod:`rq4verify.nonlinear.extract`) has more: cross terms of an asymmetric trim, a propeller's
gyroscopic coupling, products of inertia Ixy and Iyz, beta-dot terms. :func:`rigid_body_statespace`
linearizes the complete six-degree-of-freedom equations with the complete force Jacobian, so that
the share of each term the data file leaves out can be measured (switch it off with
:meth:`ForceJacobian.without`).

Model (body axes, flat non-rotating Earth with gravity ``gravity_mps2`` down; Etkin & Reid,
*Dynamics of Flight*, 3rd ed., eqs. 4.7,1-4.7,5 in vector form)::

    m (u', v', w') = F_aero + F_prop + m g (-sin th, cos th sin ph, cos th cos ph) - m w x v_b
    J w'           = M_aero + M_prop - w x J w
    ph' = p + (q sin ph + r cos ph) tan th,  th' = q cos ph - r sin ph,  ps' = (q sin ph + r cos ph)/cos th

with V = |v_b|, alpha = atan(w/u), beta = asin(v/V). The aerodynamic forces are q S times the
coefficients ``CL, CD`` (wind axes), ``CY`` (body y), ``Cl, Cm, Cn`` (body moments about the CG,
times b, c, b); each coefficient is its trim value plus the Jacobian times the state deviation
(V, alpha, beta, p, q, r, and alpha-dot, beta-dot: an implicit term, solved for). Propulsive
body forces and moments likewise. The Jacobian is differentiated numerically (central
differences of this smooth function, h = 1e-6 of each state's scale: truncation below 1e-10).

States ``V alpha theta q beta p r phi psi`` [m/s, rad, rad, rad/s, rad, rad/s, rad/s, rad, rad];
inputs as the Jacobian names them. Never imports JSBSim.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import control as ct
import numpy as np

from rq4verify.vocabulary import model_name

__all__ = ["ForceJacobian", "rigid_body_statespace", "RIGID_BODY_STATES", "FORCE_VARIABLES",
           "COEFFICIENTS", "PROPULSIVE"]

#: States of the coupled model, in order.
RIGID_BODY_STATES = ("V", "alpha", "theta", "q", "beta", "p", "r", "phi", "psi")
#: Variables the forces depend on (the implicit ones last).
FORCE_VARIABLES = ("V", "alpha", "beta", "p", "q", "r", "theta", "phi", "alphadot", "betadot")
COEFFICIENTS = ("CL", "CD", "CY", "Cl", "Cm", "Cn")
PROPULSIVE = ("Xp", "Yp", "Zp", "Lp", "Mp", "Np")


@dataclass(frozen=True)
class ForceJacobian:
    """Forces at a level trim and their first derivatives (SI, rad).

    Attributes
    ----------
    mass_kg : float
    inertia_kg_m2 : ndarray (3, 3)
        Body-axis inertia tensor [[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]] with
        Ixy, Ixz, Iyz = +integral of the products (x y dm, ...).
    gravity_mps2 : float
    wing_area_m2, span_m, chord_m : float
    density_kg_m3 : float
    speed_mps, alpha_rad, beta_rad, theta_rad, phi_rad : float
        The trim.
    coefficients : ndarray (6,)
        CL, CD, CY, Cl, Cm, Cn at the trim.
    propulsive : ndarray (6,)
        X, Y, Z [N], L, M, N [N m] of propulsion at the trim.
    d_coefficients : ndarray (6, 10)
        Derivatives of the coefficients by :data:`FORCE_VARIABLES` [per m/s, rad, rad/s]; the
        attitude columns are zero but for an FCS that feeds the attitude back.
    d_propulsive : ndarray (6, 10)
    inputs : tuple of str
    d_coefficients_du, d_propulsive_du : ndarray (6, n_inputs)
        Per unit of each input.
    """

    mass_kg: float
    inertia_kg_m2: np.ndarray
    gravity_mps2: float
    wing_area_m2: float
    span_m: float
    chord_m: float
    density_kg_m3: float
    speed_mps: float
    alpha_rad: float
    beta_rad: float
    theta_rad: float
    phi_rad: float
    coefficients: np.ndarray
    propulsive: np.ndarray
    d_coefficients: np.ndarray
    d_propulsive: np.ndarray
    inputs: tuple = ()
    d_coefficients_du: np.ndarray = field(default_factory=lambda: np.zeros((6, 0)))
    d_propulsive_du: np.ndarray = field(default_factory=lambda: np.zeros((6, 0)))

    def without(self, *terms: tuple[str, str]) -> "ForceJacobian":
        """This Jacobian with the (quantity, variable) derivatives zeroed.

        A quantity is a coefficient or propulsive name, or ``"Ixy"``/``"Iyz"`` (with variable
        ``""``) to drop a product of inertia.
        """
        dc, dp, J = self.d_coefficients.copy(), self.d_propulsive.copy(), self.inertia_kg_m2.copy()
        for q, v in terms:
            if q in ("Ixy", "Iyz", "Ixz"):
                i, j = {"Ixy": (0, 1), "Iyz": (1, 2), "Ixz": (0, 2)}[q]
                J[i, j] = J[j, i] = 0.0
                continue
            k = FORCE_VARIABLES.index(v)
            if q in COEFFICIENTS:
                dc[COEFFICIENTS.index(q), k] = 0.0
            else:
                dp[PROPULSIVE.index(q), k] = 0.0
        return dataclasses.replace(self, d_coefficients=dc, d_propulsive=dp, inertia_kg_m2=J)

    def with_derivatives(self, d_coefficients=None, d_propulsive=None) -> "ForceJacobian":
        return dataclasses.replace(
            self, d_coefficients=self.d_coefficients if d_coefficients is None else d_coefficients,
            d_propulsive=self.d_propulsive if d_propulsive is None else d_propulsive)

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}


def _body_velocity(V, a, b):
    return np.array([V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)])


def _aero_body(j: ForceJacobian, V, a, b, C):
    """Body forces [N] and moments [N m] of the coefficients C = (CL, CD, CY, Cl, Cm, Cn)."""
    qS = 0.5 * j.density_kg_m3 * V * V * j.wing_area_m2
    L, D, Y = qS * C[0], qS * C[1], qS * C[2]
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    # drag = -(fx ca cb + fy sb + fz sa cb), lift = fx sa - fz ca (the extraction's definitions)
    rhs = -D - Y * sb
    M = np.array([[ca * cb, sa * cb], [sa, -ca]])
    fx, fz = np.linalg.solve(M, np.array([rhs, L]))
    F = np.array([fx, Y, fz])
    Mom = np.array([qS * j.span_m * C[3], qS * j.chord_m * C[4], qS * j.span_m * C[5]])
    return F, Mom


def _derivative(j: ForceJacobian, x: np.ndarray, xdot_ab: tuple[float, float], u: np.ndarray):
    """State derivative of the nonlinear model at x (RIGID_BODY_STATES) with alpha-dot, beta-dot given."""
    V, a, th, q, b, p, r, ph, ps = x
    dv = np.array([V - j.speed_mps, a - j.alpha_rad, b - j.beta_rad, p, q, r, th - j.theta_rad,
                   ph - j.phi_rad, xdot_ab[0], xdot_ab[1]])
    C = j.coefficients + j.d_coefficients @ dv + (j.d_coefficients_du @ u if u.size else 0.0)
    P = j.propulsive + j.d_propulsive @ dv + (j.d_propulsive_du @ u if u.size else 0.0)
    Fa, Ma = _aero_body(j, V, a, b, C)
    F = Fa + P[:3]
    Mo = Ma + P[3:]
    m, g = j.mass_kg, j.gravity_mps2
    vb = _body_velocity(V, a, b)
    w = np.array([p, q, r])
    grav = g * np.array([-math.sin(th), math.cos(th) * math.sin(ph), math.cos(th) * math.cos(ph)])
    vdot = F / m + grav - np.cross(w, vb)
    wdot = np.linalg.solve(j.inertia_kg_m2, Mo - np.cross(w, j.inertia_kg_m2 @ w))
    u_, v_, w_ = vb
    ud, vd, wd = vdot
    Vd = (u_ * ud + v_ * vd + w_ * wd) / V
    ad = (u_ * wd - w_ * ud) / (u_ * u_ + w_ * w_)
    bd = (vd * V - v_ * Vd) / (V * math.sqrt(u_ * u_ + w_ * w_))
    phd = p + (q * math.sin(ph) + r * math.cos(ph)) * math.tan(th)
    thd = q * math.cos(ph) - r * math.sin(ph)
    psd = (q * math.sin(ph) + r * math.cos(ph)) / math.cos(th)
    return np.array([Vd, ad, thd, wdot[1], bd, wdot[0], wdot[2], phd, psd])


def rigid_body_statespace(j: ForceJacobian, rate_loop: str = "converged") -> ct.StateSpace:
    """The coupled 9-state linear model of ``j`` at its trim (see the module docstring).

    The trim state itself: V, alpha, beta, theta, phi of ``j``, zero rates, psi = 0.

    ``rate_loop``: ``"converged"`` solves the alpha-dot and beta-dot terms (the implicit loop,
    the physics); ``"one_pass"`` evaluates them once from the state derivatives without them, as
    a simulator that takes alpha-dot from the previous pass' accelerations does in a single pass:
    the alpha and beta rows are then those without the rate terms and every other row sees the
    rate terms of those rows (the form JSBSim's FGLinearization is said to take; its notes list it
    as "the alpha-dot row quirk"), so that a linearization can be checked against both.
    """
    x0 = np.array([j.speed_mps, j.alpha_rad, j.theta_rad, 0.0, j.beta_rad, 0.0, 0.0, j.phi_rad, 0.0])
    nu = len(j.inputs)
    u0 = np.zeros(nu)
    ia, ib = RIGID_BODY_STATES.index("alpha"), RIGID_BODY_STATES.index("beta")
    scale = np.array([j.speed_mps, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    n = len(x0)

    def jac(fun, z0, sc):
        out = np.zeros((n, len(z0)))
        for k in range(len(z0)):
            h = 1e-6 * sc[k]
            zp, zm = z0.copy(), z0.copy()
            zp[k] += h
            zm[k] -= h
            out[:, k] = (fun(zp) - fun(zm)) / (2 * h)
        return out
    # f(x, alphadot, betadot): explicit part and the implicit rate terms
    Ax = jac(lambda z: _derivative(j, z, (0.0, 0.0), u0), x0, scale)
    Ar = jac(lambda z: _derivative(j, x0, (z[0], z[1]), u0), np.zeros(2), np.ones(2))
    Bu = (jac(lambda z: _derivative(j, x0, (0.0, 0.0), z), u0, np.ones(nu)) if nu
          else np.zeros((n, 0)))
    if rate_loop == "converged":
        E = np.eye(n)
        E[:, ia] -= Ar[:, 0]
        E[:, ib] -= Ar[:, 1]
        A = np.linalg.solve(E, Ax)
        B = np.linalg.solve(E, Bu)
    elif rate_loop == "one_pass":
        rates_x = np.vstack([Ax[ia], Ax[ib]])
        rates_u = np.vstack([Bu[ia], Bu[ib]])
        A = Ax + Ar @ rates_x
        B = Bu + Ar @ rates_u
        A[[ia, ib]] = rates_x
        B[[ia, ib]] = rates_u
    else:
        raise ValueError(f"rate_loop must be 'converged' or 'one_pass', got {rate_loop!r}")
    states = [model_name(x) for x in RIGID_BODY_STATES]       # the vocabulary's names, unit in each
    return ct.ss(A, B, np.eye(n), np.zeros((n, nu)), states=states, outputs=states,
                 inputs=[model_name(x) for x in j.inputs] or None, name="rigid_body")
