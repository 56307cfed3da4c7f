"""Analytic level-flight trim and closed-form small-perturbation models.

The force model is :mod:`rq4verify.linear.aero`. Its closed-form linearization about a
level trim at any condition gives

* the longitudinal model, state ``(V, alpha, theta, q)`` [m/s, rad, rad,
  rad/s] (optionally ``h`` [m], with the density gradient), input elevator
  [rad];
* the lateral-directional model, state ``(beta, p, r, phi, psi)`` [rad,
  rad/s, rad/s, rad, rad], inputs aileron and rudder [rad];

as python-control ``StateSpace`` objects with named states, inputs and
outputs (outputs = states). Axes and signs: :mod:`rq4verify.linear.conventions`.

Equations (symmetric flight in wind axes with body pitch rate; Stevens,
Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., eqs. 2.5-19
and 3.4-1; body-axis lateral equations as Etkin & Reid, *Dynamics of
Flight*, 3rd ed., eqs. 4.7,1-4.7,5; L_aero, N_aero are body-axis moments, from
the stability frame of the trim alpha when ``aircraft.derivative_frame`` is
``"stability"``, see :mod:`rq4verify.linear.aero`)::

    m V'      = T cos(alpha + eps) - D - m g sin(theta - alpha)
    m V alpha' = -T sin(alpha + eps) - L + m g cos(theta - alpha) + m V q
    Iy q'     = M_aero - d T cos(eps)
    theta'    = q
    h'        = V sin(theta - alpha)
    m V beta' = Y + m g cos(theta) phi + m V (p sin(alpha) - r cos(alpha))
    Ix p' - Ixz r' = L_aero ;  Iz r' - Ixz p' = N_aero
    phi' = p + tan(theta) r ;  psi' = r / cos(theta)

Two ways to pick the linearization point:

* :func:`build_linear_model` trims the force model (:func:`trim_analytic`) and
  linearizes there: the model a 6-DOF simulation of the same data must match.
* :func:`reference_model` linearizes at the data's reference point with the
  printed C_L and C_D, the way the report does (weight = q S C_Ls): the model
  ``rq4-verify seed`` checks the report's tables with, at the seed condition
  (ISA 0.90477 kg/m^3 at 3048 m geometric; the printed-table 0.904637 at
  10,000 ft geopotential gives the same verdicts, e.g. tau_S = 19 726 vs
  19 729 s against 19 730 printed).

With alpha_ref = 0 and level flight these reduce exactly to the report's
dimensionless stability-axis equations (its chapter 3): e.g. its
C_Xalpha = C_Ls - C_Dalpha appears here as -dD/dalpha + m g, and
(2 mu - C_Zalphadot) D alpha as (m V + dL/dalphadot) alpha'.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.optimize import fsolve

from rq4verify._display import MODE_COLUMNS, frame, html_table, mode_rows, result_html
from rq4verify.vocabulary import model_name, short_name

from . import conventions as cv
from .aero import (AeroConstants, aero_constants, body_lateral_derivatives, max_thrust_N, thrust_factor,
                   thrust_per_throttle_N)
from .aircraft_data import AircraftData
from .errors import TrimError
from .flight_condition import FlightCondition
from .units import isa_density_gradient_per_m

#: Default angle-of-attack range for a level trim [rad] (JSBSim FGTrim's default).
ALPHA_LIMITS_RAD = (math.radians(-5.0), math.radians(20.0))


@dataclass(frozen=True)
class TrimPoint:
    """An analytic level-flight trim.

    Attributes (SI, rad): condition; alpha_rad, theta_rad (= alpha in level
    flight), elevator_rad, thrust_N, thrust_cmd_N (thrust at V_ref, sea level
    for the same throttle), throttle [-] (0..1 of max thrust), CL, CD, Cm_aero
    (aerodynamic pitching-moment coefficient balancing the thrust moment).
    """

    condition: FlightCondition
    alpha_rad: float
    theta_rad: float
    elevator_rad: float
    thrust_N: float
    thrust_cmd_N: float
    throttle: float
    CL: float
    CD: float
    Cm_aero: float

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha_rad)

    @property
    def elevator_deg(self) -> float:
        return math.degrees(self.elevator_rad)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["condition"] = self.condition.to_dict()
        d.update(alpha_deg=self.alpha_deg, theta_deg=math.degrees(self.theta_rad),
                 elevator_deg=self.elevator_deg)
        return d


def _coefficients(ac: AircraftData, k: AeroConstants, alpha, speed, de):
    """Static CL, CD, Cm (no rates) of the :mod:`rq4verify.linear.aero` model."""
    lon = ac.longitudinal
    da = alpha - k.alpha_ref_rad
    uh = speed / k.speed_ref_mps - 1.0
    CL = k.CL_ref + lon.CL_alpha * da + lon.CL_u * uh + lon.CL_de * de
    CD = k.CD_ref + lon.CD_alpha * da + lon.CD_u * uh + lon.CD_de * de
    Cm = k.Cm0 + lon.Cm_alpha * da + lon.Cm_u * uh + lon.Cm_de * de
    return CL, CD, Cm


def trim_analytic(aircraft: AircraftData, condition: FlightCondition) -> TrimPoint:
    """Level, wings-level, unaccelerated trim of the :mod:`rq4verify.linear.aero` model.

    Solves lift + thrust lift = weight, thrust = drag and zero pitching moment
    for alpha, elevator and thrust.

    Parameters
    ----------
    aircraft : AircraftData
        The data file.
    condition : FlightCondition
        Altitude [m], true airspeed [m/s], density [kg/m^3], gravity [m/s^2].

    Returns
    -------
    TrimPoint
        alpha, theta, elevator [rad], thrust [N], throttle [-], C_L, C_D at the trim.

    Raises
    ------
    TrimError
        No solution, or the solution needs alpha outside -5..20 deg, an
        elevator beyond its limit, or more than full thrust.
    """
    ac = aircraft
    k = aero_constants(ac)
    g = ac.geometry
    qS = condition.dynamic_pressure_Pa * g.wing_area_m2
    W = ac.mass.mass_kg * condition.gravity_mps2
    eps = ac.propulsion.thrust_angle_rad
    d = ac.propulsion.thrust_offset_m
    V = condition.speed_mps

    def residual(x):
        alpha, de, thrust_kN = x
        T = thrust_kN * 1e3
        CL, CD, Cm = _coefficients(ac, k, alpha, V, de)
        return [(T * math.sin(alpha + eps) + qS * CL - W) / W,
                (T * math.cos(alpha + eps) - qS * CD) / W,
                (qS * g.chord_m * Cm - d * T * math.cos(eps)) / (W * g.chord_m)]

    alpha0 = k.alpha_ref_rad + (W / qS - k.CL_ref) / ac.longitudinal.CL_alpha
    where = f"{condition.altitude_m:.0f} m, {condition.speed_kt:.1f} kt TAS"
    if not ALPHA_LIMITS_RAD[0] - 0.1 <= alpha0 <= ALPHA_LIMITS_RAD[1] + 0.1:
        raise TrimError(f"no level trim at {where}: level flight needs C_L = {W / qS:.3f} "
                        f"(alpha about {math.degrees(alpha0):.0f} deg), outside -5..20 deg")
    x0 = [alpha0, 0.0, qS * k.CD_ref / 1e3]
    sol, info, ier, msg = fsolve(residual, x0, full_output=True, xtol=1e-13)
    # fsolve may stop short of xtol ("not making good progress") at a point that
    # already solves the equations to rounding: judge by the residual itself
    # (relative to the weight and W c: 1e-9 is 1e-4 N for the RQ-4A)
    # an elevator without pitching moment (a data file's Cm_de = 0) trims with its lift alone
    why = ("; field 'derivatives.longitudinal.Cm_de' is 0: the elevator makes no pitching moment, "
           "only lift" if ac.longitudinal.Cm_de == 0.0 else "")
    if max(abs(r) for r in residual(sol)) > 1e-9:
        raise TrimError(f"analytic level trim did not converge at {where}: {msg}{why}")
    alpha, de, thrust_kN = sol
    T = thrust_kN * 1e3
    CL, CD, Cm = _coefficients(ac, k, alpha, V, de)
    if not ALPHA_LIMITS_RAD[0] <= alpha <= ALPHA_LIMITS_RAD[1]:
        raise TrimError(f"no level trim at {where}: needs alpha = {math.degrees(alpha):.1f} deg "
                        f"(C_L = {CL:.3f}), outside -5..20 deg")
    if abs(de) > ac.controls.elevator_limit_rad:
        raise TrimError(f"no level trim at {where}: needs elevator {math.degrees(de):.1f} deg, "
                        f"beyond the +/-{math.degrees(ac.controls.elevator_limit_rad):.0f} deg limit{why}")
    t_max = max_thrust_N(ac, V, condition.density_kg_m3)
    if T <= 0.0 or T > t_max:
        raise TrimError(f"no level trim at {where}: needs thrust {T / 1e3:.1f} kN, available "
                        f"0..{t_max / 1e3:.1f} kN")
    t_cmd = T / thrust_factor(ac, V, condition.density_kg_m3)
    return TrimPoint(condition=condition, alpha_rad=float(alpha), theta_rad=float(alpha),
                     elevator_rad=float(de), thrust_N=float(T), thrust_cmd_N=float(t_cmd),
                     throttle=float(t_cmd / ac.propulsion.max_thrust_sl_N), CL=float(CL),
                     CD=float(CD), Cm_aero=float(Cm))


def trim_point_at(aircraft: AircraftData, condition: FlightCondition, alpha_rad: float,
                  theta_rad: float, elevator_rad: float, thrust_N: float) -> TrimPoint:
    """A :class:`TrimPoint` at a given state (e.g. one a simulator trimmed to).

    The coefficients are evaluated from the force model at that state; the
    state need not be an exact equilibrium of the analytic model (a simulator's
    trim stops at its own tolerance), and linearizing there compares both
    models at literally the same point.
    """
    k = aero_constants(aircraft)
    CL, CD, Cm = _coefficients(aircraft, k, alpha_rad, condition.speed_mps, elevator_rad)
    t_cmd = thrust_N / thrust_factor(aircraft, condition.speed_mps, condition.density_kg_m3)
    return TrimPoint(condition=condition, alpha_rad=float(alpha_rad), theta_rad=float(theta_rad),
                     elevator_rad=float(elevator_rad), thrust_N=float(thrust_N),
                     thrust_cmd_N=float(t_cmd),
                     throttle=float(t_cmd / aircraft.propulsion.max_thrust_sl_N), CL=float(CL),
                     CD=float(CD), Cm_aero=float(Cm))


@dataclass(frozen=True)
class DimensionalDerivatives:
    """Dimensional force/moment derivatives at a trim (SI; forces N, moments N m).

    Keys follow ``<quantity>_<variable>``: e.g. ``L_alpha`` [N/rad] is the lift
    derivative, ``M_q`` [N m s/rad] the pitching-moment derivative, ``Lr_p`` and
    ``N_p`` the rolling and yawing moment derivatives [N m s/rad].
    """

    values: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return dict(self.values)


def dimensional_derivatives(aircraft: AircraftData, trim: TrimPoint,
                            density_gradient_per_m: float = 0.0) -> DimensionalDerivatives:
    """Closed-form partial derivatives of the :mod:`rq4verify.linear.aero` forces at ``trim``.

    The lateral moments and rates are body axes: in the ``"stability"``
    derivative frame the data's stability-axis derivatives rotated by the trim
    alpha, in ``"body_fixed"`` the body-axis ones
    (:func:`rq4verify.linear.aero.body_lateral_derivatives`). The longitudinal
    derivatives are the same in both frames.
    """
    ac, c = aircraft, trim.condition
    lon, geo = ac.longitudinal, ac.geometry
    lat = body_lateral_derivatives(ac, trim.alpha_rad)
    k = aero_constants(ac)
    V, rho = c.speed_mps, c.density_kg_m3
    qbar = c.dynamic_pressure_Pa
    S, cbar, b = geo.wing_area_m2, geo.chord_m, geo.span_m
    prop = ac.propulsion
    sigma = density_gradient_per_m
    T0 = trim.thrust_N
    L0, D0 = qbar * S * trim.CL, qbar * S * trim.CD
    Ma0 = qbar * S * cbar * trim.Cm_aero
    arm = prop.thrust_offset_m * math.cos(prop.thrust_angle_rad)
    ch, bh = cbar / (2 * V), b / (2 * V)
    d = {
        # thrust T = T_cmd f(V, rho)
        "T_V": prop.speed_exponent * T0 / V,
        "T_h": prop.density_exponent * sigma * T0,
        # lift, drag [N]
        "L_V": rho * V * S * trim.CL + qbar * S * lon.CL_u / k.speed_ref_mps,
        "L_alpha": qbar * S * lon.CL_alpha,
        "L_alphadot": qbar * S * lon.CL_alphadot * ch,
        "L_q": qbar * S * lon.CL_q * ch,
        "L_de": qbar * S * lon.CL_de,
        "L_h": sigma * L0,
        "D_V": rho * V * S * trim.CD + qbar * S * lon.CD_u / k.speed_ref_mps,
        "D_alpha": qbar * S * lon.CD_alpha,
        "D_de": qbar * S * lon.CD_de,
        "D_h": sigma * D0,
        # aerodynamic pitching moment [N m]
        "M_V": rho * V * S * cbar * trim.Cm_aero + qbar * S * cbar * lon.Cm_u / k.speed_ref_mps,
        "M_alpha": qbar * S * cbar * lon.Cm_alpha,
        "M_alphadot": qbar * S * cbar * lon.Cm_alphadot * ch,
        "M_q": qbar * S * cbar * lon.Cm_q * ch,
        "M_de": qbar * S * cbar * lon.Cm_de,
        "M_h": sigma * Ma0,
        "thrust_arm_m": arm,
        # lateral [N, N m]
        "Y_beta": qbar * S * lat.CY_beta, "Y_p": qbar * S * lat.CY_p * bh,
        "Y_r": qbar * S * lat.CY_r * bh, "Y_da": qbar * S * lat.CY_da, "Y_dr": qbar * S * lat.CY_dr,
        "Lr_beta": qbar * S * b * lat.Cl_beta, "Lr_p": qbar * S * b * lat.Cl_p * bh,
        "Lr_r": qbar * S * b * lat.Cl_r * bh, "Lr_da": qbar * S * b * lat.Cl_da,
        "Lr_dr": qbar * S * b * lat.Cl_dr,
        "N_beta": qbar * S * b * (lat.Cn_beta + lat.CnT_beta), "N_p": qbar * S * b * lat.Cn_p * bh,
        "N_r": qbar * S * b * lat.Cn_r * bh, "N_da": qbar * S * b * lat.Cn_da,
        "N_dr": qbar * S * b * lat.Cn_dr,
    }
    return DimensionalDerivatives(d)


def longitudinal_statespace(aircraft: AircraftData, trim: TrimPoint, altitude_coupled: bool = False,
                            gravity_gradient_per_m: float = 0.0, throttle: bool = False) -> ct.StateSpace:
    """Longitudinal model ``E x' = A' x + B' u`` solved for x', as a StateSpace.

    Parameters
    ----------
    altitude_coupled : bool
        Add the altitude state h [m] with h' = V sin(theta - alpha) and the
        ISA density gradient acting on lift, drag, moment and thrust.
    gravity_gradient_per_m : float
        (1/g) dg/dh [1/m] used with ``altitude_coupled`` (0: constant g;
        -2/R for an inverse-square field of radius R).
    throttle : bool
        Add the input ``throttle`` [-] (normalized, 0..1) after ``elevator``: the thrust per
        throttle dT/d(throttle) of the data's thrust law
        (:func:`rq4verify.linear.aero.thrust_per_throttle_N`) along the thrust line, i.e.
        B = (dT cos(alpha + eps), -dT sin(alpha + eps), 0, -d_T cos(eps) dT) in the V, alpha,
        theta, q rows before E is solved (the same rows as the thrust's speed term).
    """
    c = trim.condition
    sigma = isa_density_gradient_per_m(c.altitude_m) if altitude_coupled else 0.0
    dd = dimensional_derivatives(aircraft, trim, sigma).values
    m, Iy = aircraft.mass.mass_kg, aircraft.mass.Iyy_kg_m2
    V, g = c.speed_mps, c.gravity_mps2
    a0 = trim.alpha_rad + aircraft.propulsion.thrust_angle_rad
    gam0 = trim.theta_rad - trim.alpha_rad
    T0 = trim.thrust_N
    arm = dd["thrust_arm_m"]
    n = 5 if altitude_coupled else 4
    E = np.eye(n)
    A = np.zeros((n, n))
    B = np.zeros((n, 2 if throttle else 1))
    iV, ia, it, iq, ih = 0, 1, 2, 3, 4
    # V row: m V' = T cos(a+eps) - D - m g sin(gamma)
    E[iV, iV] = m
    A[iV, iV] = dd["T_V"] * math.cos(a0) - dd["D_V"]
    A[iV, ia] = -T0 * math.sin(a0) - dd["D_alpha"] + m * g * math.cos(gam0)
    A[iV, it] = -m * g * math.cos(gam0)
    B[iV, 0] = -dd["D_de"]
    # alpha row: (m V + L_alphadot) alpha' = -T sin(a+eps) - L + m g cos(gamma) + m V q
    E[ia, ia] = m * V + dd["L_alphadot"]
    A[ia, iV] = -dd["T_V"] * math.sin(a0) - dd["L_V"]
    A[ia, ia] = -T0 * math.cos(a0) - dd["L_alpha"] + m * g * math.sin(gam0)
    A[ia, it] = -m * g * math.sin(gam0)
    A[ia, iq] = m * V - dd["L_q"]
    B[ia, 0] = -dd["L_de"]
    # q row: Iy q' - M_alphadot alpha' = M_aero - arm T
    E[iq, iq] = Iy
    E[iq, ia] = -dd["M_alphadot"]
    A[iq, iV] = dd["M_V"] - arm * dd["T_V"]
    A[iq, ia] = dd["M_alpha"]
    A[iq, iq] = dd["M_q"]
    B[iq, 0] = dd["M_de"]
    # theta row
    A[it, iq] = 1.0
    if altitude_coupled:
        A[iV, ih] = dd["T_h"] * math.cos(a0) - dd["D_h"] - m * g * gravity_gradient_per_m * math.sin(gam0)
        A[ia, ih] = (-dd["T_h"] * math.sin(a0) - dd["L_h"]
                     + m * g * gravity_gradient_per_m * math.cos(gam0))
        A[iq, ih] = dd["M_h"] - arm * dd["T_h"]
        A[ih, iV] = math.sin(gam0)
        A[ih, ia] = -V * math.cos(gam0)
        A[ih, it] = V * math.cos(gam0)
    inputs = list(cv.LONGITUDINAL_INPUTS)
    if throttle:
        dT = thrust_per_throttle_N(aircraft, V, c.density_kg_m3)
        B[iV, 1] = dT * math.cos(a0)
        B[ia, 1] = -dT * math.sin(a0)
        B[iq, 1] = -arm * dT
        inputs.append(cv.THROTTLE_INPUT)
    Ainv = np.linalg.solve(E, A)
    Binv = np.linalg.solve(E, B)
    states = [model_name(x) for x in
              list(cv.LONGITUDINAL_STATES) + ([cv.ALTITUDE_STATE[0]] if altitude_coupled else [])]
    import control as ct   # here, not at import: the trim alone (the envelope check) needs no python-control
    return ct.ss(Ainv, Binv, np.eye(n), np.zeros((n, len(inputs))), states=states, outputs=states,
                 inputs=[model_name(x) for x in inputs], name="longitudinal")


def lateral_statespace(aircraft: AircraftData, trim: TrimPoint, include_psi: bool = True) -> ct.StateSpace:
    """Lateral-directional model, states (beta, p, r, phi[, psi]), inputs (aileron, rudder)."""
    c = trim.condition
    dd = dimensional_derivatives(aircraft, trim).values
    mp = aircraft.mass
    m, V, g = mp.mass_kg, c.speed_mps, c.gravity_mps2
    a0, th0 = trim.alpha_rad, trim.theta_rad
    n = 5 if include_psi else 4
    ib, ip, ir, iphi, ipsi = 0, 1, 2, 3, 4
    E = np.eye(n)
    A = np.zeros((n, n))
    B = np.zeros((n, 2))
    # side force: m V beta' = Y + m g cos(theta) phi + m V (p sin(alpha) - r cos(alpha))
    E[ib, ib] = m * V
    A[ib, ib] = dd["Y_beta"]
    A[ib, ip] = dd["Y_p"] + m * V * math.sin(a0)
    A[ib, ir] = dd["Y_r"] - m * V * math.cos(a0)
    A[ib, iphi] = m * g * math.cos(th0)
    B[ib] = dd["Y_da"], dd["Y_dr"]
    # Ix p' - Ixz r' = L ;  Iz r' - Ixz p' = N
    E[ip, ip], E[ip, ir] = mp.Ixx_kg_m2, -mp.Ixz_kg_m2
    E[ir, ir], E[ir, ip] = mp.Izz_kg_m2, -mp.Ixz_kg_m2
    A[ip, [ib, ip, ir]] = dd["Lr_beta"], dd["Lr_p"], dd["Lr_r"]
    A[ir, [ib, ip, ir]] = dd["N_beta"], dd["N_p"], dd["N_r"]
    B[ip] = dd["Lr_da"], dd["Lr_dr"]
    B[ir] = dd["N_da"], dd["N_dr"]
    # kinematics
    A[iphi, ip], A[iphi, ir] = 1.0, math.tan(th0)
    if include_psi:
        A[ipsi, ir] = 1.0 / math.cos(th0)
    Ainv = np.linalg.solve(E, A)
    Binv = np.linalg.solve(E, B)
    states = [model_name(x) for x in cv.LATERAL_STATES[:n]]
    import control as ct
    return ct.ss(Ainv, Binv, np.eye(n), np.zeros((n, 2)), states=states, outputs=states,
                 inputs=[model_name(x) for x in cv.LATERAL_INPUTS], name="lateral")


@dataclass(frozen=True, eq=False)
class LinearModel:
    """Longitudinal and lateral-directional models of an aircraft at one trim.

    Made by :func:`build_linear_model` (or :func:`reference_model`).

    Parameters
    ----------
    aircraft : AircraftData
        The data the model is built from.
    trim : TrimPoint
        The trim it is linearized at (alpha, theta, elevator [rad], thrust [N]).
    longitudinal : control.StateSpace
        States (V, alpha, theta, q) [m/s, rad, rad, rad/s] (+ h [m] when
        altitude-coupled), input elevator [rad].
    lateral : control.StateSpace
        States (beta, p, r, phi, psi) [rad, rad/s, rad/s, rad, rad], inputs (aileron,
        rudder) [rad].
    altitude_coupled : bool
        Whether the longitudinal model carries the altitude state h with the ISA density
        gradient (the phugoid of a 6-DOF run through the atmosphere).

    Examples
    --------
    >>> import rq4verify as rq
    >>> aircraft = rq.default_aircraft()
    >>> model = rq.build_linear_model(aircraft, rq.FlightCondition.named(aircraft, "mission"))
    >>> model.longitudinal.state_labels
    ['u_mps', 'alpha_rad', 'theta_rad', 'q_rad_s']
    >>> round(model.modes.short_period.wn_rad_s, 3), round(model.modes.short_period.zeta, 4)
    (4.944, 0.1812)
    """

    aircraft: AircraftData
    trim: TrimPoint
    longitudinal: ct.StateSpace
    lateral: ct.StateSpace
    altitude_coupled: bool = False

    @property
    def condition(self) -> FlightCondition:
        return self.trim.condition

    @cached_property
    def modes(self):
        """The aircraft's modes (:class:`rq4verify.linear.modes.Modes`)."""
        from .modes import identify_modes
        return identify_modes(self.longitudinal, self.lateral)

    def transfer_function(self, output: str, input: str, units: str = "si") -> ct.TransferFunction:
        """Transfer function ``output/input`` (:func:`rq4verify.linear.transfer.transfer_function`).

        Parameters
        ----------
        output : str
            ``u`` (= V), ``alpha``, ``theta``, ``q``, ``h`` (altitude-coupled model),
            ``beta``, ``p``, ``r``, ``phi``, ``psi``.
        input : str
            ``elevator``, ``aileron`` or ``rudder``.
        units : {"si", "report"}
            ``si``: output in m/s, rad, rad/s, m per rad of input. ``report``: per degree of
            input with angles in deg, rates in deg/s, speed in m/s.

        Returns
        -------
        control.TransferFunction
            The single-input, single-output transfer function.
        """
        from .transfer import transfer_function
        return transfer_function(self, output, input, units=units)

    def factored(self, output: str, input: str):
        """Factored form of ``output/input`` in report units, as the seed report prints it.

        Parameters
        ----------
        output : str
            As :meth:`transfer_function`.
        input : str
            ``elevator``, ``aileron`` or ``rudder`` (or ``elevator_rad``, ...).

        Returns
        -------
        FactoredTF
            Gain, time constants [s] and second-order factors (omega [rad/s], zeta) of
            :class:`rq4verify.linear.transfer.FactoredTF`, per degree of input.
        """
        from .transfer import factor
        out = "u" if output == model_name("u") else short_name(output)     # the name it is shown under
        return factor(self.transfer_function(output, input, units="report"), out, short_name(input))

    def to_dict(self) -> dict:
        """The model's condition, trim and modes as plain data.

        Returns
        -------
        dict
            ``{"condition", "trim", "modes"}``, each a dict.
        """
        return {"condition": self.condition.to_dict(), "trim": self.trim.to_dict(),
                "modes": self.modes.to_dict()}

    def to_dataframe(self):
        """The modes, one row each.

        Returns
        -------
        pandas.DataFrame
            Columns :data:`rq4verify._display.MODE_COLUMNS`: eigenvalue [1/s], wn [rad/s], zeta,
            tau [s], period [s], times to half and to double [s].
        """
        return frame(mode_rows(self.modes), MODE_COLUMNS)

    def _repr_html_(self) -> str:
        t = self.trim
        trim = [{"alpha_deg": t.alpha_deg, "elevator_deg": t.elevator_deg, "throttle": t.throttle,
                 "thrust_N": t.thrust_N, "CL": t.CL, "CD": t.CD}]
        kind = "altitude-coupled " if self.altitude_coupled else ""
        return result_html(f"{kind}linear model of {self.aircraft.title} at {self.condition.label}", None,
                           [("Trim (analytic)", html_table(trim)),
                            ("Modes", html_table(mode_rows(self.modes), MODE_COLUMNS))])


def build_linear_model(aircraft: AircraftData, condition: FlightCondition,
                       altitude_coupled: bool = False, trim: TrimPoint | None = None,
                       throttle: bool = False) -> LinearModel:
    """Trim the :mod:`rq4verify.linear.aero` model at ``condition`` and linearize it there.

    Parameters
    ----------
    aircraft : AircraftData
        The data file (:func:`~rq4verify.linear.aircraft_data.load_aircraft`).
    condition : FlightCondition
        Altitude [m], true airspeed [m/s], density [kg/m^3].
    altitude_coupled : bool
        Add the altitude state h [m] with the ISA density gradient to the longitudinal model.
    trim : TrimPoint, optional
        Use this trim instead of the analytic one (e.g. one carried over from
        JSBSim); it must be a level trim of the same model.
    throttle : bool
        Give the longitudinal model the input ``throttle`` [-] after ``elevator``
        (:func:`longitudinal_statespace`).

    Returns
    -------
    LinearModel
        The two state-space models (python-control, named states and inputs), the trim and
        the modes.

    Raises
    ------
    TrimError
        The model does not trim at ``condition`` (:func:`trim_analytic`).
    """
    trim = trim or trim_analytic(aircraft, condition)
    return LinearModel(aircraft=aircraft, trim=trim,
                       longitudinal=longitudinal_statespace(aircraft, trim, altitude_coupled,
                                                            throttle=throttle),
                       lateral=lateral_statespace(aircraft, trim), altitude_coupled=altitude_coupled)


def reference_trim(aircraft: AircraftData, condition: FlightCondition) -> TrimPoint:
    """The data's reference point used as a 'trim', the way the report builds its model.

    alpha = theta = alpha_ref, zero elevator, the data's printed C_L and C_D,
    thrust = drag, at the condition's density and speed. The report's equations
    use C_Zs = -C_Ls where the weight belongs, so the weight is taken as
    q S C_Ls: the condition's gravity is replaced by the implied
    g = q S C_Ls / m. This is not an equilibrium of the force model unless the
    density is the one at which W = q S C_Ls; use it to reproduce the report,
    and :func:`trim_analytic` for anything that must agree with a simulation.
    """
    ref = aircraft.reference
    k = aero_constants(aircraft)
    qS = condition.dynamic_pressure_Pa * aircraft.geometry.wing_area_m2
    eps = aircraft.propulsion.thrust_angle_rad
    thrust = qS * ref.CD / math.cos(ref.alpha_rad + eps)
    g_implied = (qS * ref.CL + thrust * math.sin(ref.alpha_rad + eps)) / aircraft.mass.mass_kg
    cond = dataclasses.replace(condition, gravity_mps2=g_implied)
    t_cmd = thrust / thrust_factor(aircraft, condition.speed_mps, condition.density_kg_m3)
    return TrimPoint(condition=cond, alpha_rad=ref.alpha_rad, theta_rad=ref.alpha_rad,
                     elevator_rad=0.0, thrust_N=thrust, thrust_cmd_N=t_cmd,
                     throttle=t_cmd / aircraft.propulsion.max_thrust_sl_N, CL=ref.CL, CD=ref.CD,
                     Cm_aero=k.Cm0)


def reference_model(aircraft: AircraftData, condition: FlightCondition,
                    altitude_coupled: bool = False) -> LinearModel:
    """The report's small-perturbation model at ``condition`` (see :func:`reference_trim`).

    Parameters
    ----------
    aircraft : AircraftData
        The data file.
    condition : FlightCondition
        Where the model is evaluated (density and speed; gravity is implied by the data).
    altitude_coupled : bool
        Add the altitude state h [m].

    Returns
    -------
    LinearModel
        Linearized at the data's reference point, not at a trim of the force model.
    """
    return build_linear_model(aircraft, condition, altitude_coupled,
                              trim=reference_trim(aircraft, condition))


def condition_violations(aircraft, condition, alpha_rad: float | None = None) -> list[str] | None:
    """The limits of ``aircraft``'s envelope (:class:`~rq4verify.linear.envelope.Envelope`) that
    ``condition`` crosses, with the trim alpha of the analytic model (``alpha_rad`` when the caller
    has it); None when the condition has no level trim at all (the caller's trim then fails with its
    own reason). Here, not in :mod:`rq4verify.linear.envelope`: it needs the trim, and the model
    reads the data file, which holds the envelope.

    Parameters
    ----------
    aircraft : AircraftData
    condition : FlightCondition
    alpha_rad : float, optional
        The analytic trim's alpha [rad] (default: trimmed here).

    Returns
    -------
    list of str or None
        One sentence per crossed limit (empty inside the envelope).
    """
    if alpha_rad is None:
        try:
            alpha_rad = trim_analytic(aircraft, condition).alpha_rad
        except TrimError:
            return None
    return aircraft.data_envelope.violations(condition.altitude_m, condition.speed_mps, alpha_rad)
