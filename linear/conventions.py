"""Axes, sign conventions and channel names: stated once, used everywhere.

Axis systems
------------
* **Body axes** ``_b``: origin at the centre of gravity, x forward along the
  fuselage reference line, y out of the right wing, z down. Body rates p, q, r
  [rad/s] are about x_b, y_b, z_b. The aircraft data file's inertias are body
  axes. The aerodynamic rolling and yawing moment derivatives of the data
  file are taken about the body axes and with respect to body rates (at the
  RQ-4A reference the body and stability axes coincide, alpha_ref = 0).
* **Stability axes** ``_s``: body axes rotated about y_b by the reference
  angle of attack, so that x_s lies along the reference velocity.
* **Wind axes** ``_w``: x_w along the instantaneous air-relative velocity.
  Lift is positive up (-z_w), drag positive aft (-x_w), side force positive
  along +y_w (to the right), as in JSBSim's LIFT/DRAG/SIDE axes.
* **JSBSim structural frame**: x aft, y right, z up, in inches or metres; the
  XML writer converts.

Angles and states
-----------------
* alpha = atan(w/u) [rad], beta = asin(v/V) [rad] (right sideslip positive,
  wind from the right).
* Euler angles phi, theta, psi [rad], 3-2-1 sequence.
* Longitudinal state ``(V, alpha, theta, q)``: true airspeed perturbation
  [m/s] (to first order equal to the stability-axis u perturbation of the
  report), angle of attack [rad], pitch angle [rad], pitch rate [rad/s].
  This is the state of JSBSim's FGLinearization (Vt, Alpha, Theta, Q), so
  the two models compare element by element.
* Lateral state ``(beta, p, r, phi, psi)`` [rad, rad/s, rad/s, rad, rad].

Controls (deflection signs)
---------------------------
* Elevator ``de``: positive trailing edge **down** (gives nose-down pitching
  moment, Cm_de < 0).
* Aileron ``da``: positive **right aileron trailing edge up / left down**,
  giving a positive (right-wing-down) rolling moment, Cl_da > 0.
* Rudder ``dr``: positive deflection gives a positive (nose-right) yawing
  moment, Cn_dr > 0, and a side force to the left, CY_dr < 0 (the report's
  convention: "una deflexion positiva del timon de direccion genera un
  momento de guinada positivo"). Note that this is the opposite of the
  common US "trailing edge left" convention.
* Surface deflections are in rad internally; JSBSim's normalized commands
  map linearly to them through the limits in the data file.

Product of inertia
------------------
``Ixz`` in this project is **+integral of x z dm** in body axes, so that the
rolling and yawing equations read ``Ix p' - Ixz r' = L`` and
``Iz r' - Ixz p' = N`` (Etkin & Reid 1996, eq. 4.8,1). JSBSim's XML
``<ixz>`` with ``negated_crossproduct_inertia="false"`` holds the same
quantity (see ``aircraft_xml``).
"""

from __future__ import annotations

#: Longitudinal state names and units, in order.
LONGITUDINAL_STATES = ("V", "alpha", "theta", "q")
LONGITUDINAL_STATE_UNITS = ("m/s", "rad", "rad", "rad/s")
#: Optional altitude state of the altitude-coupled longitudinal model.
ALTITUDE_STATE = ("h", "m")
LONGITUDINAL_INPUTS = ("elevator",)

LATERAL_STATES = ("beta", "p", "r", "phi", "psi")
LATERAL_STATE_UNITS = ("rad", "rad/s", "rad/s", "rad", "rad")
LATERAL_INPUTS = ("aileron", "rudder")
INPUT_UNITS = {"elevator": "rad", "aileron": "rad", "rudder": "rad", "throttle": "-"}

#: Presentation unit of each output when shown per degree of input
#: (the report's units). Angles in deg, rates in deg/s, speed in m/s.
PRESENTATION_UNITS = {
    "V": "m/s", "u": "m/s", "alpha": "deg", "theta": "deg", "q": "deg/s", "h": "m",
    "beta": "deg", "p": "deg/s", "r": "deg/s", "phi": "deg", "psi": "deg",
}
#: Factor from the internal SI unit of each output to its presentation unit.
PRESENTATION_FACTORS = {
    "V": 1.0, "u": 1.0, "h": 1.0,
    "alpha": 57.29577951308232, "theta": 57.29577951308232, "q": 57.29577951308232,
    "beta": 57.29577951308232, "p": 57.29577951308232, "r": 57.29577951308232,
    "phi": 57.29577951308232, "psi": 57.29577951308232,
}
