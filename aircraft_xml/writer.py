"""Write a JSBSim aircraft definition from an aircraft data file (never imports JSBSim).

Layout written by :func:`write_aircraft` (``NAME`` = ``aircraft.name``)::

    <out_dir>/aircraft/NAME/NAME.xml               the aircraft
    <out_dir>/aircraft/NAME/engine/NAME_engine.xml <electric_engine>
    <out_dir>/aircraft/NAME/engine/direct.xml      <direct> thruster

``out_dir`` is a JSBSim root directory: ``FGFDMExec(str(out_dir))`` then
``load_model(NAME)`` finds the aircraft, and JSBSim looks for engine and
thruster files in ``aircraft/NAME/engine/`` before its engine path, so the
aircraft directory is self-contained (``load_model_with_paths(NAME,
out_dir/"aircraft", ...)`` works with any engine path).

What the XML implements (the model of :mod:`rq4verify.linear.aero`, term by term)
---------------------------------------------------------------------------------
* ``<planet>``: a non-rotating sphere of radius 1000 R_E (WGS84 semimajor
  axis), J2 = 0 and GM = g0 R^2, so that gravity is g0 = 9.80665 m/s^2 at sea
  level and g0 (1 - 2h/R) above it: relative residual 9.6e-7 at 3048 m and
  3.1e-6 at 10 000 m (g = 9.806620 m/s^2). Curvature terms (transport rate
  V/R ~ 3e-8 rad/s) are negligible; Earth rotation is absent, as in the
  linear model.
* ``<metrics>``: S, b, cbar in ft^2/ft; AERORP = VRP = CG = origin, so no
  moment transfer arm exists.
* ``<mass_balance negated_crossproduct_inertia="false">``: ``<ixz>`` holds
  +integral(x z dm), the data's ``Ixz_kg_m2`` (the xz product is the same in
  body axes, x fwd z down, and in JSBSim's structural frame, x aft z up,
  because both axes flip). Units converted with the exact factors of
  :mod:`rq4verify.linear.units`.
* ``<aerodynamics>``: every derivative is one named function
  ``aero/coefficient/<Derivative>`` giving its force [lbf] or moment
  [lbf ft]; forces in DRAG/SIDE/LIFT (wind) axes. SIDE = (CY + CD beta) q S,
  so that the body-axis side force Y = SIDE cos(beta) - D sin(beta) equals
  CY q S to first order (the residual is O(beta^2) relative, 1.5e-4 at 1 deg).
  The moments follow ``aircraft.derivative_frame``
  (:mod:`rq4verify.linear.aero`): in ``"stability"`` the ROLL/PITCH/YAW axes are
  written ``frame="STABILITY"`` (JSBSim rotates them into body axes by the
  current alpha every step, ``FGAerodynamics`` T_s2b) with the reference
  stability-axis derivatives, and every lateral rate term (moments and side
  force) uses the stability-axis rates ``aero/ps-aero-rad_sec`` = p cos(alpha)
  + r sin(alpha) and ``aero/rs-aero-rad_sec`` = r cos(alpha) - p sin(alpha),
  two functions of ``aero/alpha-rad`` and the body rates relative to the air
  (``velocities/p-aero-rad_sec``, ``velocities/r-aero-rad_sec``) evaluated
  before the axes. In ``"body_fixed"`` they are body axes with body-axis
  derivatives and body rates. Pitch is the same in both (a rotation about y).
* ``<propulsion>``: one ``<electric_engine>`` driving a ``direct`` thruster:
  thrust [lbf] = throttle-pos-norm * P_W / 745.7 * 550 (FGElectric),
  independent of speed, with P_W chosen so that throttle-pos-norm 1 gives
  ``max_thrust_sl_N``. The FCS throttle channel sets throttle-pos-norm =
  throttle-cmd-norm (V/V_ref)^n_V (rho/rho_SL)^n_rho, which is the thrust law
  of :mod:`rq4verify.linear.aero` (V/V_ref floored at :data:`SPEED_RATIO_FLOOR`, far below
  flight, so that a negative n is finite at V = 0 on load). The thruster sits ``thrust_offset_m`` above the CG
  (structural z up) and is pitched ``thrust_angle_rad`` nose up.
* ``<flight_control>``: surface [rad] = limit_rad * clip(cmd-norm +
  trim-cmd-norm, -1, 1) for elevator (pitch trim, which FGTrim moves),
  aileron (roll trim) and rudder (yaw trim), written to
  ``fcs/elevator-pos-rad``, ``fcs/aileron-pos-rad``, ``fcs/rudder-pos-rad``;
  positive positions are the data's positive deflections (see
  :mod:`rq4verify.linear.conventions`). Optional first-order actuator lag; optional
  stability augmentation (``sas=``: :mod:`rq4verify.aircraft_xml.fcs`).
* ``<ground_reactions>``: three BOGEY contacts placed from the aircraft's own
  geometry (:func:`gear_geometry`): the CG rests 0.8 mean chords above the ground,
  the mains behind it at a 15 deg tip-back angle and 15 % of the span to each
  side, the nose gear ahead carrying 10 % of the weight. They only rest the
  aircraft on the ground: a contact touches only when the CG is less than
  :meth:`GearGeometry.reach_below_cg_m` (about a chord) above the terrain, and
  :mod:`rq4verify.nonlinear.trim` puts JSBSim's terrain 10 km below the lowest
  allowed altitude, so no trimmed condition (sea level and below included) and no
  run touches the ground.
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from rq4verify._io import atomic_write_text
from rq4verify._names import inside
from rq4verify.linear import units
from rq4verify.linear.aero import RHO_SEA_LEVEL_KG_M3, aero_constants, lateral_derivatives_in
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError

from ._elements import _sub

#: WGS84 semimajor axis [m]; the planet radius is PLANET_SCALE times it.
WGS84_A_M = 6378137.0
PLANET_SCALE = 1000.0
PLANET_RADIUS_M = PLANET_SCALE * WGS84_A_M
PLANET_GM_M3_S2 = units.G0_MPS2 * PLANET_RADIUS_M**2

#: FGElectric's constants (src/models/propulsion/FGElectric.cpp, FGJSBBase.h):
#: thrust[lbf] = throttle * P_W / HP_TO_WATTS_JSBSIM * HP_TO_FTLBS_JSBSIM.
HP_TO_WATTS_JSBSIM = 745.7
HP_TO_FTLBS_JSBSIM = 550.0

#: Property names shared with :mod:`rq4verify.nonlinear` (surface positions in rad).
ELEVATOR_POS_RAD = "fcs/elevator-pos-rad"
AILERON_POS_RAD = "fcs/aileron-pos-rad"
RUDDER_POS_RAD = "fcs/rudder-pos-rad"
THROTTLE_FACTOR = "fcs/throttle-lapse-factor"
#: Smallest V/V_ref the thrust law's speed factor sees [-] (see :func:`_flight_control`): far
#: below any flight speed (1 % of V_ref), so that it changes nothing a trim or run can reach.
SPEED_RATIO_FLOOR = 0.01
#: Stability-axis roll and yaw rates relative to the air [rad/s] (``"stability"`` frame).
STABILITY_ROLL_RATE = "aero/ps-aero-rad_sec"
STABILITY_YAW_RATE = "aero/rs-aero-rad_sec"

#: Height of the CG above the ground at rest, in mean aerodynamic chords [-]: a geometric
#: proxy for the gear length, about what the Navion (1.4 m), the T-33 (1.6 m) and the 747
#: (6.7 m against ~6 m) stand at. It sets where the contacts are, nothing in flight.
GEAR_CG_HEIGHT_CHORDS = 0.8
#: Tip-back angle [deg]: the mains sit behind the CG so that the CG is 15 deg ahead of the
#: vertical through them (the usual minimum, Raymer, Aircraft Design, sec. 11.2).
GEAR_TIP_BACK_DEG = 15.0
#: Share of the weight on the nose gear at rest [-] (8-15 % is usual; Raymer sec. 11.2).
GEAR_NOSE_SHARE = 0.10
#: Half track of the mains, in spans [-].
GEAR_HALF_TRACK_SPANS = 0.15
#: Static deflection of the gear springs under the weight, in CG heights [-].
GEAR_STATIC_DEFLECTION_HEIGHTS = 0.05


@dataclass(frozen=True)
class GearGeometry:
    """Where the generated contacts are, relative to the CG (body axes: x forward, z down).

    Attributes
    ----------
    cg_height_m : float
        Height of the CG above the contacts' plane at zero attitude [m].
    main_aft_m, nose_ahead_m : float
        Distance of the main and nose contacts behind / ahead of the CG [m].
    half_track_m : float
        Lateral distance of each main contact from the plane of symmetry [m].
    static_deflection_m : float
        Spring compression under the weight at rest [m].
    """

    cg_height_m: float
    main_aft_m: float
    nose_ahead_m: float
    half_track_m: float
    static_deflection_m: float

    def contacts(self) -> tuple[tuple[str, float, float, float], ...]:
        """(name, x_b [m, forward], y_b [m, right], weight share [-]) of the three contacts."""
        main_share = 0.5 * (1.0 - GEAR_NOSE_SHARE)
        return (("NOSE", self.nose_ahead_m, 0.0, GEAR_NOSE_SHARE),
                ("LEFT_MAIN", -self.main_aft_m, -self.half_track_m, main_share),
                ("RIGHT_MAIN", -self.main_aft_m, self.half_track_m, main_share))

    def reach_below_cg_m(self, theta_rad: float = 0.0, phi_rad: float = 0.0) -> float:
        """How far below the CG the lowest contact reaches at pitch ``theta_rad``, bank ``phi_rad`` [m].

        A body point (x, y, z) lies -x sin(theta) + (y sin(phi) + z cos(phi)) cos(theta)
        below the CG (z down). The gear touches only when the CG is closer than this to
        the terrain.
        """
        st, ct = math.sin(theta_rad), math.cos(theta_rad)
        sp, cp = math.sin(phi_rad), math.cos(phi_rad)
        return max(-x * st + (y * sp + self.cg_height_m * cp) * ct for _, x, y, _ in self.contacts())

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def gear_geometry(aircraft: AircraftData) -> GearGeometry:
    """The generated gear, from the aircraft's chord and span (see the module constants).

    The CG height h is :data:`GEAR_CG_HEIGHT_CHORDS` mean chords; the mains sit
    h tan(:data:`GEAR_TIP_BACK_DEG`) behind the CG, the nose gear far enough ahead
    to carry :data:`GEAR_NOSE_SHARE` of the weight (moments about the CG:
    share_n x_n = (1 - share_n) x_m).
    """
    g = aircraft.geometry
    h = GEAR_CG_HEIGHT_CHORDS * g.chord_m
    main_aft = h * math.tan(math.radians(GEAR_TIP_BACK_DEG))
    nose_ahead = main_aft * (1.0 - GEAR_NOSE_SHARE) / GEAR_NOSE_SHARE
    return GearGeometry(cg_height_m=h, main_aft_m=main_aft, nose_ahead_m=nose_ahead,
                        half_track_m=GEAR_HALF_TRACK_SPANS * g.span_m,
                        static_deflection_m=GEAR_STATIC_DEFLECTION_HEIGHTS * h)


def engine_file_name(aircraft: AircraftData) -> str:
    """Base name of the engine file (``<name>_engine``)."""
    return f"{aircraft.name}_engine"


def _location(parent: ET.Element, name: str | None, x_m: float, y_m: float, z_m: float,
              tag: str = "location") -> ET.Element:
    """A structural-frame location [m] (x aft, y right, z up)."""
    attrib = {"unit": "M"}
    if name is not None:
        attrib = {"name": name, "unit": "M"}
    loc = _sub(parent, tag, **attrib)
    _sub(loc, "x", x_m)
    _sub(loc, "y", y_m)
    _sub(loc, "z", z_m)
    return loc


# --- expression builders (JSBSim <function> math elements) -------------------
def _p(name: str) -> tuple:
    return ("property", name)


def _v(value: float) -> tuple:
    return ("value", float(value))


def _op(tag: str, *args) -> tuple:
    return (tag, *args)


def _emit(parent: ET.Element, expr: tuple) -> None:
    tag, *args = expr
    if tag in ("property", "value"):
        _sub(parent, tag, args[0])
        return
    el = _sub(parent, tag)
    for a in args:
        _emit(el, a)


def _function(parent: ET.Element, name: str, description: str, expr: tuple) -> ET.Element:
    fn = _sub(parent, "function", name=name)
    _sub(fn, "description", description)
    _emit(fn, expr)
    return fn


QBAR_S = (_p("aero/qbar-psf"), _p("metrics/Sw-sqft"))


def _alpha_increment(alpha_ref_rad: float) -> tuple:
    return _op("difference", _p("aero/alpha-rad"), _v(alpha_ref_rad))


def _u_hat(speed_ref_fps: float) -> tuple:
    return _op("difference", _op("quotient", _p("velocities/vt-fps"), _v(speed_ref_fps)), _v(1.0))


def _coefficient_terms(aircraft: AircraftData) -> dict[str, list[tuple[str, str, float, tuple | None]]]:
    """Per axis: (name, description, derivative value, variable expression or None)."""
    c = aero_constants(aircraft)
    stability = aircraft.derivative_frame == "stability"
    lon = aircraft.longitudinal
    lat = lateral_derivatives_in(aircraft, "stability" if stability else "body")
    da = _alpha_increment(c.alpha_ref_rad)
    uh = _u_hat(c.speed_ref_mps * units.FT_PER_M)
    adot = _op("product", _p("aero/alphadot-rad_sec"), _p("aero/ci2vel"))
    qh = _op("product", _p("velocities/q-aero-rad_sec"), _p("aero/ci2vel"))
    p_rate = STABILITY_ROLL_RATE if stability else "velocities/p-aero-rad_sec"
    r_rate = STABILITY_YAW_RATE if stability else "velocities/r-aero-rad_sec"
    ph = _op("product", _p(p_rate), _p("aero/bi2vel"))
    rh = _op("product", _p(r_rate), _p("aero/bi2vel"))
    axes = "stability-axis" if stability else "body-axis"
    de, dail, drud = _p(ELEVATOR_POS_RAD), _p(AILERON_POS_RAD), _p(RUDDER_POS_RAD)
    beta = _p("aero/beta-rad")
    drag = [
        ("CD_ref", "Drag at the reference condition", c.CD_ref, None),
        ("CD_alpha", "Drag due to alpha - alpha_ref [1/rad]", lon.CD_alpha, da),
        ("CD_u", "Drag due to u_hat = V/V_ref - 1", lon.CD_u, uh),
        ("CD_de", "Drag due to elevator [1/rad]", lon.CD_de, de),
    ]
    return {
        "DRAG": drag,
        "SIDE": [
            ("CY_beta", "Side force due to beta [1/rad]", lat.CY_beta, beta),
            ("CY_p", f"Side force due to {axes} p b/(2V)", lat.CY_p, ph),
            ("CY_r", f"Side force due to {axes} r b/(2V)", lat.CY_r, rh),
            ("CY_da", "Side force due to aileron [1/rad]", lat.CY_da, dail),
            ("CY_dr", "Side force due to rudder [1/rad]", lat.CY_dr, drud),
        ],
        "LIFT": [
            ("CL_ref", "Lift at the reference condition", c.CL_ref, None),
            ("CL_alpha", "Lift due to alpha - alpha_ref [1/rad]", lon.CL_alpha, da),
            ("CL_u", "Lift due to u_hat = V/V_ref - 1", lon.CL_u, uh),
            ("CL_alphadot", "Lift due to alphadot cbar/(2V)", lon.CL_alphadot, adot),
            ("CL_q", "Lift due to q cbar/(2V)", lon.CL_q, qh),
            ("CL_de", "Lift due to elevator [1/rad]", lon.CL_de, de),
        ],
        "ROLL": [
            ("Cl_beta", f"{axes.capitalize()} rolling moment due to beta [1/rad]", lat.Cl_beta, beta),
            ("Cl_p", f"{axes.capitalize()} rolling moment due to p b/(2V)", lat.Cl_p, ph),
            ("Cl_r", f"{axes.capitalize()} rolling moment due to r b/(2V)", lat.Cl_r, rh),
            ("Cl_da", f"{axes.capitalize()} rolling moment due to aileron [1/rad]", lat.Cl_da, dail),
            ("Cl_dr", f"{axes.capitalize()} rolling moment due to rudder [1/rad]", lat.Cl_dr, drud),
        ],
        "PITCH": [
            ("Cm0", "Pitching moment anchor -CmT_ref (trims the thrust moment at the reference)",
             c.Cm0, None),
            ("Cm_alpha", "Pitching moment due to alpha - alpha_ref [1/rad]", lon.Cm_alpha, da),
            ("Cm_u", "Pitching moment due to u_hat = V/V_ref - 1", lon.Cm_u, uh),
            ("Cm_alphadot", "Pitching moment due to alphadot cbar/(2V)", lon.Cm_alphadot, adot),
            ("Cm_q", "Pitching moment due to q cbar/(2V)", lon.Cm_q, qh),
            ("Cm_de", "Pitching moment due to elevator [1/rad]", lon.Cm_de, de),
        ],
        "YAW": [
            ("Cn_beta", f"{axes.capitalize()} yawing moment due to beta (aerodynamic Cn_beta + thrust CnT_beta) [1/rad]",
             lat.Cn_beta + lat.CnT_beta, beta),
            ("Cn_p", f"{axes.capitalize()} yawing moment due to p b/(2V)", lat.Cn_p, ph),
            ("Cn_r", f"{axes.capitalize()} yawing moment due to r b/(2V)", lat.Cn_r, rh),
            ("Cn_da", f"{axes.capitalize()} yawing moment due to aileron [1/rad]", lat.Cn_da, dail),
            ("Cn_dr", f"{axes.capitalize()} yawing moment due to rudder [1/rad]", lat.Cn_dr, drud),
        ],
    }


def coefficient_properties(aircraft: AircraftData) -> dict[str, tuple[str, ...]]:
    """Per axis (DRAG, SIDE, LIFT, ROLL, PITCH, YAW): the JSBSim properties of its functions.

    Forces [lbf] for DRAG/SIDE/LIFT, moments [lbf ft] for ROLL/PITCH/YAW; the
    sum over an axis divided by q S (times b or cbar) is the coefficient.
    SIDE includes ``aero/coefficient/SIDE_CD_beta``.
    """
    out = {axis: tuple(f"aero/coefficient/{name}" for name, *_ in terms)
           for axis, terms in _coefficient_terms(aircraft).items()}
    out["SIDE"] = out["SIDE"] + ("aero/coefficient/SIDE_CD_beta",)
    return out


_AXIS_LENGTH = {"DRAG": None, "SIDE": None, "LIFT": None, "ROLL": "metrics/bw-ft",
                "PITCH": "metrics/cbarw-ft", "YAW": "metrics/bw-ft"}


def _term_expr(axis: str, value: float, var: tuple | None) -> tuple:
    factors = list(QBAR_S)
    if _AXIS_LENGTH[axis]:
        factors.append(_p(_AXIS_LENGTH[axis]))
    if var is not None:
        factors.append(var)
    factors.append(_v(value))
    return _op("product", *factors)


def _drag_coefficient_expr(drag_terms) -> tuple:
    """Total CD [-] as one expression (used by the SIDE axis' CD*beta term)."""
    parts = [(_v(v) if var is None else _op("product", var, _v(v))) for _, _, v, var in drag_terms]
    return _op("sum", *parts)


# --- sections -----------------------------------------------------------------
def _fileheader(root: ET.Element, aircraft: AircraftData) -> None:
    fh = _sub(root, "fileheader")
    _sub(fh, "author", "rq4-verify aircraft_xml (generated)")
    _sub(fh, "filecreationdate", "2000-01-01")
    _sub(fh, "version", "1")
    _sub(fh, "description", f"{aircraft.title}: linear-derivative model generated from the "
                            f"aircraft data file; see aircraft_xml/writer.py")
    _sub(fh, "note", "Do not edit: regenerate with 'rq4-verify xml --out DIR'.")


def _planet(root: ET.Element) -> None:
    pl = _sub(root, "planet", name="non-rotating-sphere")
    _sub(pl, "description", "Non-rotating sphere of 1000 Earth radii, J2 = 0, "
                            "GM = g0 R^2 (g = 9.80665 m/s^2 at sea level)")
    _sub(pl, "semimajor_axis", PLANET_RADIUS_M, unit="M")
    _sub(pl, "semiminor_axis", PLANET_RADIUS_M, unit="M")
    _sub(pl, "rotation_rate", 0.0, unit="RAD/SEC")
    _sub(pl, "GM", PLANET_GM_M3_S2 * units.FT_PER_M**3, unit="FT3/SEC2")
    _sub(pl, "J2", 0.0)


def _metrics(root: ET.Element, aircraft: AircraftData) -> None:
    g = aircraft.geometry
    m = _sub(root, "metrics")
    _sub(m, "wingarea", g.wing_area_m2 * units.SQFT_PER_M2, unit="FT2")
    _sub(m, "wingspan", g.span_m * units.FT_PER_M, unit="FT")
    _sub(m, "chord", g.chord_m * units.FT_PER_M, unit="FT")
    _location(m, "AERORP", 0.0, 0.0, 0.0)
    _location(m, "EYEPOINT", 0.0, 0.0, 0.0)
    _location(m, "VRP", 0.0, 0.0, 0.0)


def _mass_balance(root: ET.Element, aircraft: AircraftData) -> None:
    mp = aircraft.mass
    k = units.SLUGFT2_PER_KGM2
    mb = _sub(root, "mass_balance", negated_crossproduct_inertia="false")
    _sub(mb, "ixx", mp.Ixx_kg_m2 * k, unit="SLUG*FT2")
    _sub(mb, "iyy", mp.Iyy_kg_m2 * k, unit="SLUG*FT2")
    _sub(mb, "izz", mp.Izz_kg_m2 * k, unit="SLUG*FT2")
    _sub(mb, "ixy", 0.0, unit="SLUG*FT2")
    _sub(mb, "ixz", mp.Ixz_kg_m2 * k, unit="SLUG*FT2")   # +integral(x z dm), attribute false
    _sub(mb, "iyz", 0.0, unit="SLUG*FT2")
    _sub(mb, "emptywt", mp.mass_kg * units.LB_PER_KG, unit="LBS")
    _location(mb, "CG", 0.0, 0.0, 0.0)


def _ground_reactions(root: ET.Element, aircraft: AircraftData) -> None:
    gear = gear_geometry(aircraft)
    weight_lbf = aircraft.mass.mass_kg * units.G0_MPS2 * units.LBF_PER_N
    spring_lbf_ft = weight_lbf / (gear.static_deflection_m * units.FT_PER_M)
    mass_slug = aircraft.mass.mass_kg * units.SLUG_PER_KG
    damping = 2.0 * 0.5 * math.sqrt(spring_lbf_ft * mass_slug)   # ~ half critical
    gr = _sub(root, "ground_reactions")
    for name, x_b, y_b, share in gear.contacts():
        c = _sub(gr, "contact", type="BOGEY", name=name)
        _location(c, None, -x_b, y_b, -gear.cg_height_m)     # structural frame: x aft, z up
        _sub(c, "static_friction", 0.8)
        _sub(c, "dynamic_friction", 0.5)
        _sub(c, "rolling_friction", 0.02)
        _sub(c, "spring_coeff", spring_lbf_ft * share, unit="LBS/FT")
        _sub(c, "damping_coeff", damping * share, unit="LBS/FT/SEC")
        _sub(c, "max_steer", 0.0, unit="DEG")
        _sub(c, "brake_group", "NONE")
        _sub(c, "retractable", "0")


def _propulsion(root: ET.Element, aircraft: AircraftData) -> None:
    pr = aircraft.propulsion
    p = _sub(root, "propulsion")
    eng = _sub(p, "engine", file=engine_file_name(aircraft))   # no <location>: JSBSim uses the thruster's
    thr = _sub(eng, "thruster", file="direct")
    _location(thr, None, 0.0, 0.0, pr.thrust_offset_m)
    orient = _sub(thr, "orient", unit="DEG")
    _sub(orient, "roll", 0.0)
    _sub(orient, "pitch", math.degrees(pr.thrust_angle_rad))
    _sub(orient, "yaw", 0.0)


def engine_element(aircraft: AircraftData) -> ET.Element:
    """The ``<electric_engine>``: full throttle-pos-norm = max_thrust_sl_N."""
    thrust_lbf = aircraft.propulsion.max_thrust_sl_N * units.LBF_PER_N
    power_w = thrust_lbf * HP_TO_WATTS_JSBSIM / HP_TO_FTLBS_JSBSIM
    eng = ET.Element("electric_engine", name=engine_file_name(aircraft))
    _sub(eng, "power", power_w, unit="WATTS")
    return eng


def thruster_element() -> ET.Element:
    """The ``direct`` thruster: thrust [lbf] = engine power [ft lbf/s] as given."""
    return ET.Element("direct", name="direct")


def _surface_channel(fcs: ET.Element, channel: str, surface: str, cmd: str, trim: str,
                     limit_rad: float, out: str, lag_s: float | None,
                     sas_inputs: tuple = (), actuator_lag_per_s: float | None = None) -> None:
    ch = _sub(fcs, "channel", name=channel)
    s = _sub(ch, "summer", name=f"fcs/{surface}-cmd-sum-norm")
    _sub(s, "input", cmd)
    _sub(s, "input", trim)
    for extra in sas_inputs:          # SAS commands (aircraft_xml.fcs), normalized
        _sub(s, "input", extra)
    clip = _sub(s, "clipto")
    _sub(clip, "min", -1.0)
    _sub(clip, "max", 1.0)
    g = _sub(ch, "pure_gain", name=f"fcs/{surface}-cmd-rad")
    _sub(g, "input", f"fcs/{surface}-cmd-sum-norm")
    _sub(g, "gain", limit_rad)
    if actuator_lag_per_s is not None:   # the SAS aircraft: a JSBSim <actuator> (transparent in trim)
        act = _sub(ch, "actuator", name=f"fcs/{surface}-actuator")
        _sub(act, "input", f"fcs/{surface}-cmd-rad")
        _sub(act, "lag", actuator_lag_per_s)
        _sub(act, "output", out)
        return
    if lag_s is None:
        _sub(g, "output", out)
        return
    lag = _sub(ch, "lag_filter", name=f"fcs/{surface}-actuator")
    _sub(lag, "input", f"fcs/{surface}-cmd-rad")
    _sub(lag, "c1", 1.0 / lag_s)
    _sub(lag, "output", out)


def _flight_control(root: ET.Element, aircraft: AircraftData, lag_s: float | None,
                    sas=None) -> None:
    ctl = aircraft.controls
    fcs = _sub(root, "flight_control", name=f"{aircraft.name} FCS")
    act = None
    if sas is not None:               # stability augmentation (aircraft_xml/fcs.py)
        from .fcs import actuator_lag_per_s, add_sas_channels
        add_sas_channels(fcs, aircraft, sas)
        act = actuator_lag_per_s(sas)
    from .fcs import sas_summer_inputs
    _surface_channel(fcs, "Pitch", "elevator", "fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm",
                     ctl.elevator_limit_rad, ELEVATOR_POS_RAD, lag_s,
                     sas_summer_inputs(sas, "elevator"), act)
    _surface_channel(fcs, "Roll", "aileron", "fcs/aileron-cmd-norm", "fcs/roll-trim-cmd-norm",
                     ctl.aileron_limit_rad, AILERON_POS_RAD, lag_s,
                     sas_summer_inputs(sas, "aileron"), act)
    _surface_channel(fcs, "Yaw", "rudder", "fcs/rudder-cmd-norm", "fcs/yaw-trim-cmd-norm",
                     ctl.rudder_limit_rad, RUDDER_POS_RAD, lag_s,
                     sas_summer_inputs(sas, "rudder"), act)
    # throttle: T = T_cmd (V/V_ref)^n_V (rho/rho_SL)^n_rho, T_cmd = throttle-cmd * T_max,SL
    pr = aircraft.propulsion
    ch = _sub(fcs, "channel", name="Throttle")
    f = _sub(ch, "fcs_function", name=THROTTLE_FACTOR)
    fn = _sub(f, "function")
    _sub(fn, "description", "(V/V_ref)^n_V (rho/rho_SL)^n_rho")
    v_ref_fps = aircraft.reference.speed_mps * units.FT_PER_M
    rho_sl_slugft3 = RHO_SEA_LEVEL_KG_M3 / units.KGM3_PER_SLUGFT3
    # V/V_ref floored at SPEED_RATIO_FLOOR: JSBSim evaluates the FCS at V = 0 when it loads
    # the model, before the initial condition, and 0^n of a negative exponent (thrust falling
    # with speed, a propeller's n ~ -1) is infinite; the NaN it makes never leaves the state
    _emit(fn, _op("product",
                  _op("pow", _op("max", _op("quotient", _p("velocities/vt-fps"), _v(v_ref_fps)),
                                 _v(SPEED_RATIO_FLOOR)),
                      _v(pr.speed_exponent)),
                  _op("pow", _op("quotient", _p("atmosphere/rho-slugs_ft3"), _v(rho_sl_slugft3)),
                      _v(pr.density_exponent))))
    thr = _sub(ch, "fcs_function", name="fcs/throttle-pos-computed-norm")
    fn = _sub(thr, "function")
    _emit(fn, _op("product", _p("fcs/throttle-cmd-norm"), _p(THROTTLE_FACTOR)))
    _sub(thr, "output", "fcs/throttle-pos-norm")


def _stability_rates(aero: ET.Element) -> None:
    """The stability-axis rates p_s, r_s [rad/s] as functions run before the axes."""
    alpha = _p("aero/alpha-rad")
    p, r = _p("velocities/p-aero-rad_sec"), _p("velocities/r-aero-rad_sec")
    _function(aero, STABILITY_ROLL_RATE,
              "Stability-axis roll rate relative to the air p cos(alpha) + r sin(alpha) [rad/s]",
              _op("sum", _op("product", p, _op("cos", alpha)), _op("product", r, _op("sin", alpha))))
    _function(aero, STABILITY_YAW_RATE,
              "Stability-axis yaw rate relative to the air r cos(alpha) - p sin(alpha) [rad/s]",
              _op("difference", _op("product", r, _op("cos", alpha)),
                  _op("product", p, _op("sin", alpha))))


def _aerodynamics(root: ET.Element, aircraft: AircraftData) -> None:
    terms = _coefficient_terms(aircraft)
    aero = _sub(root, "aerodynamics")
    stability = aircraft.derivative_frame == "stability"
    if stability:
        _stability_rates(aero)
    for axis in ("DRAG", "SIDE", "LIFT", "ROLL", "PITCH", "YAW"):
        frame = {"frame": "STABILITY"} if stability and axis in ("ROLL", "PITCH", "YAW") else {}
        ax = _sub(aero, "axis", name=axis, **frame)
        for name, desc, value, var in terms[axis]:
            _function(ax, f"aero/coefficient/{name}", desc, _term_expr(axis, value, var))
        if axis == "SIDE":
            _function(ax, "aero/coefficient/SIDE_CD_beta",
                      "Wind-axis side force CD beta: makes the body side force CY q S "
                      "(Y_b = SIDE cos(beta) - D sin(beta))",
                      _op("product", *QBAR_S, _p("aero/beta-rad"),
                          _drag_coefficient_expr(terms["DRAG"])))


def aircraft_element(aircraft: AircraftData, actuator_lag_s: float | None = None,
                     planet: bool = True, sas=None) -> ET.Element:
    """The ``<fdm_config>`` tree of the aircraft (see the module docstring).

    Parameters
    ----------
    aircraft : AircraftData
        The validated data file.
    actuator_lag_s : float, optional
        First-order actuator time constant [s] of every surface; None connects the
        commands to the surfaces directly.
    planet : bool
        Write the generated non-rotating ``<planet>``; False leaves JSBSim's default
        rotating WGS84 Earth (only to measure the effect of Earth rotation).
    sas : rq4verify.linear.sas.SasDesign, optional
        Adds its loops and actuators (:mod:`rq4verify.aircraft_xml.fcs`).

    Returns
    -------
    xml.etree.ElementTree.Element
        The root ``<fdm_config>`` element.

    Raises
    ------
    InputError
        A lag that is not a positive time, or a lag given beside a SAS design.
    """
    if actuator_lag_s is not None and not (math.isfinite(actuator_lag_s) and actuator_lag_s > 0):
        raise InputError(f"actuator lag must be a positive time constant [s], got {actuator_lag_s!r}")
    if sas is not None and actuator_lag_s is not None:
        raise InputError("give the actuator time constant in the SAS design, not as actuator_lag_s")
    # release PRODUCTION: JSBSim prints "BETA release ... probably will not fly as expected ...
    # for development purposes ONLY" for BETA; this model is verified against its linear model
    root = ET.Element("fdm_config", name=aircraft.name, version="2.0", release="PRODUCTION")
    _fileheader(root, aircraft)
    if planet:
        _planet(root)
    _metrics(root, aircraft)
    _mass_balance(root, aircraft)
    _ground_reactions(root, aircraft)
    _propulsion(root, aircraft)
    _flight_control(root, aircraft, actuator_lag_s, sas)
    _aerodynamics(root, aircraft)
    return root


def _to_text(el: ET.Element) -> str:
    ET.indent(el, space="  ")
    body = ET.tostring(el, encoding="unicode")
    return '<?xml version="1.0" encoding="utf-8"?>\n' + body + "\n"


def aircraft_files(aircraft: AircraftData, actuator_lag_s: float | None = None,
                   planet: bool = True, sas=None) -> dict[str, str]:
    """The files :func:`write_aircraft` writes, as text.

    Parameters
    ----------
    aircraft : AircraftData
        The validated data file.
    actuator_lag_s : float, optional
        As :func:`aircraft_element`.
    planet : bool
        As :func:`aircraft_element`.
    sas : rq4verify.linear.sas.SasDesign, optional
        As :func:`aircraft_element`.

    Returns
    -------
    dict of str to str
        Relative path (``aircraft/<name>/<name>.xml``, its two engine files) -> XML text.
    """

    name = aircraft.name
    return {
        f"aircraft/{name}/{name}.xml": _to_text(aircraft_element(aircraft, actuator_lag_s, planet, sas)),
        f"aircraft/{name}/engine/{engine_file_name(aircraft)}.xml": _to_text(engine_element(aircraft)),
        f"aircraft/{name}/engine/direct.xml": _to_text(thruster_element()),
    }


def write_aircraft(aircraft: AircraftData, out_dir: str | Path,
                   actuator_lag_s: float | None = None, planet: bool = True, sas=None) -> Path:
    """Write the JSBSim aircraft directory of ``aircraft`` under ``out_dir``.

    Parameters
    ----------
    aircraft : AircraftData
        The validated data file.
    out_dir : str or Path
        JSBSim root directory to write into (created if needed).
    actuator_lag_s : float, optional
        First-order actuator time constant [s] for all surfaces; ``None``
        (default) connects commands to surfaces directly.
    planet : bool
        Write the non-rotating planet (default). ``False`` leaves JSBSim's
        rotating WGS84 Earth, for measuring the Earth-rotation effect only.
    sas : rq4verify.linear.sas.SasDesign, optional
        Stability augmentation: its loops as FCS channels switched by
        ``fcs/sas-<loop>-on`` (1 as written) and first-order ``<actuator>``
        components on every surface (:mod:`rq4verify.aircraft_xml.fcs`).

    Returns
    -------
    Path
        The aircraft XML, ``<out_dir>/aircraft/<name>/<name>.xml``.
    """
    out = Path(out_dir)
    for rel, text in aircraft_files(aircraft, actuator_lag_s, planet, sas).items():
        # regenerated from the data file on demand (every sweep point writes one): atomic,
        # not flushed to disk (see rq4verify._io.atomic_write_bytes); the aircraft name is
        # in the path: checked to stay inside out_dir (rq4verify._names.inside)
        atomic_write_text(inside(out, rel), text, fsync=False)
    return out / "aircraft" / aircraft.name / f"{aircraft.name}.xml"
