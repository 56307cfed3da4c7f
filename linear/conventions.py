"""Axes, sign conventions and channel names: stated once, used everywhere.

Axis systems
------------
* **Body axes** ``_b``: origin at the centre of gravity, x forward along the
  fuselage reference line, y out of the right wing, z down. Body rates p, q, r
  [rad/s] are about x_b, y_b, z_b. Inertias are body axes inside (a data file
  may give stability-axis ones, ``[mass] axes = "stability"``: the loader
  rotates them by alpha_ref, :func:`rq4verify.linear.axes.stability_to_body_inertia`).
* **Stability axes** ``_s``: body axes rotated about y_b so that x_s lies along
  the projection of the air-relative velocity on the x_b-z_b plane: x_b is
  *above* x_s by the angle of attack alpha (nose up positive). A vector's
  components transform as (ca = cos alpha, sa = sin alpha)::

      a_b = a_s ca - c_s sa,   c_b = a_s sa + c_s ca      (x and z components)
      L_b = L_s ca - N_s sa,   N_b = L_s sa + N_s ca      (rolling, yawing moments)
      p_s = p ca + r sa,       r_s = r ca - p sa          (rates, the inverse)

  the matrix T_s2b JSBSim applies to ``frame="STABILITY"`` axes
  (``FGAerodynamics::BuildStabilityTransformMatrices``); the functions are in
  :mod:`rq4verify.linear.axes`. The *reference* stability axes are those of
  alpha_ref, where a data file's stability-axis derivatives were taken.
* **Wind axes** ``_w``: x_w along the instantaneous air-relative velocity.
  Lift is positive up (-z_w), drag positive aft (-x_w), side force positive
  along +y_w (to the right), as in JSBSim's LIFT/DRAG/SIDE axes.
* **JSBSim structural frame**: x aft, y right, z up, in inches or metres; the
  XML writer converts.

The derivative frame
--------------------
``AircraftData.derivative_frame`` says where the lateral moment derivatives
(and the side force's rate derivatives) live when the trim alpha moves away from
alpha_ref:

* ``"stability"`` (default for ``axes = "stability"`` data): in the stability
  axes of the *current* alpha, with stability-axis rates p_s, r_s: rolling and
  yawing moments are rotated into body axes by the instantaneous alpha, as
  JSBSim does for ``<axis name="ROLL" frame="STABILITY">``. Linearized at a
  trim, the body-axis derivatives are the data rotated by the trim alpha.
* ``"body_fixed"`` (default for ``axes = "body"`` data): fixed in the body axes
  (for stability-axis data: the reference stability axes, rotated once by
  alpha_ref), with body rates.

Both frames agree at alpha = alpha_ref. Lift and drag are wind-axis forces and
the pitching moment, q and the y force are along the rotation axis, so the
longitudinal model is the same in both.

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
Inside, every control derivative is in this project's convention; a data file
states its own (``[controls] elevator_convention``, ``aileron_convention``,
``rudder_convention``) and the loader flips the signs of that surface's three
derivatives when it differs (:data:`CONTROL_CONVENTIONS`).

* Elevator ``de``: positive trailing edge **down**, giving a nose-down pitching
  moment, Cm_de < 0 (``"positive_nose_down"``).
* Aileron ``da``: positive **right aileron trailing edge up / left down**,
  giving a positive (right-wing-down) rolling moment, Cl_da > 0
  (``"positive_right_wing_down"``). The common US convention (right aileron
  trailing edge down positive, Cl_da < 0, e.g. Nelson) is
  ``"positive_right_wing_up"``.
* Rudder ``dr``: positive deflection gives a positive (nose-right) yawing
  moment, Cn_dr > 0, and a side force to the left, CY_dr < 0
  (``"positive_nose_right"``, the report's convention: "una deflexion positiva
  del timon de direccion genera un momento de guinada positivo"). The common US
  convention (trailing edge left positive, Cn_dr < 0, CY_dr > 0) is
  ``"positive_nose_left"``.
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
#: The optional second longitudinal input: normalized throttle [-] (0 idle .. 1 full), all engines
#: together (JSBSim's fcs/throttle-cmd-norm[i]; FGLinearization's ThtlCmd).
THROTTLE_INPUT = "throttle"

#: The derivative frames (see "The derivative frame" above).
DERIVATIVE_FRAMES = ("stability", "body_fixed")

#: Per surface: (this project's convention, the opposite one). A data file in the
#: opposite convention has the surface's derivatives flipped by the loader.
CONTROL_CONVENTIONS = {
    "elevator": ("positive_nose_down", "positive_nose_up"),
    "aileron": ("positive_right_wing_down", "positive_right_wing_up"),
    "rudder": ("positive_nose_right", "positive_nose_left"),
}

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
