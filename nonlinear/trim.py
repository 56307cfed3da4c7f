"""Level-flight trim of the generated aircraft with JSBSim's FGTrim.

:func:`trim_in_jsbsim` writes and loads the aircraft, sets a level, wings-level
initial condition at a geometric altitude and true airspeed, and runs
``do_trim(1)`` (full trim: w-dot <-> alpha, u-dot <-> throttle, q-dot <->
pitch trim, v-dot <-> phi, p-dot <-> aileron, r-dot <-> rudder). The result is
a frozen :class:`TrimResult` in SI units.

Altitude: the condition's altitude is *geometric* height above sea level
(``ic/h-sl-ft``); JSBSim 1.3 evaluates the ISA at the corresponding
geopotential altitude (r0 = 6 356 766 m), as :func:`rq4verify.linear.units.isa` does,
so the density JSBSim uses equals ``condition.density_kg_m3`` for ISA
conditions. A non-ISA density cannot be imposed on JSBSim's atmosphere here
and raises :class:`~rq4verify.linear.errors.InputError`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import jsbsim

from rq4verify.aircraft_xml.writer import (AILERON_POS_RAD, ELEVATOR_POS_RAD, RUDDER_POS_RAD,
                                 coefficient_properties)
from rq4verify.linear import units
from rq4verify.linear.aero import aero_constants, max_thrust_N
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError, TrimError
from rq4verify.linear.flight_condition import ALTITUDE_RANGE_M, FlightCondition

from .fdm import LoadedModel, load_model, recording_log

#: FGTrim's default alpha search range [rad] (no <alphalimits> in the generated XML).
TRIM_ALPHA_LIMITS_RAD = (math.radians(-5.0), math.radians(20.0))
#: Elevation of JSBSim's terrain [m] in every model the project flies: 10 km below the
#: lowest altitude a condition may have (-500 m, linear.flight_condition.ALTITUDE_RANGE_M).
#: JSBSim puts the terrain at 0 m by default, where the generated gear (about 0.8 mean
#: chords below the CG, aircraft_xml.writer.gear_geometry) makes a trim at or below sea
#: level a ground contact; the project verifies free flight, so the ground is put out of
#: reach: no validation run descends 10 km (the 1 deg elevator step loses about 1 km)
#: without having diverged.
TERRAIN_ELEVATION_M = ALTITUDE_RANGE_M[0] - 10_000.0
#: FGTrim's convergence tolerances: translational [ft/s^2] and rotational [rad/s^2]
#: (src/initialization/FGTrim.cpp).
TRIM_TOL_FT_S2 = 1e-3
TRIM_TOL_RAD_S2 = 1e-4

_ACCELERATIONS = (  # (field, JSBSim property, factor to SI, tolerance in JSBSim units)
    ("udot_mps2", "accelerations/udot-ft_sec2", units.M_PER_FT, TRIM_TOL_FT_S2),
    ("vdot_mps2", "accelerations/vdot-ft_sec2", units.M_PER_FT, TRIM_TOL_FT_S2),
    ("wdot_mps2", "accelerations/wdot-ft_sec2", units.M_PER_FT, TRIM_TOL_FT_S2),
    ("pdot_rad_s2", "accelerations/pdot-rad_sec2", 1.0, TRIM_TOL_RAD_S2),
    ("qdot_rad_s2", "accelerations/qdot-rad_sec2", 1.0, TRIM_TOL_RAD_S2),
    ("rdot_rad_s2", "accelerations/rdot-rad_sec2", 1.0, TRIM_TOL_RAD_S2),
)


@dataclass(frozen=True)
class TrimResult:
    """A JSBSim level-flight trim (SI units, radians).

    Attributes
    ----------
    condition : FlightCondition
        The requested condition (geometric altitude, true airspeed).
    converged : bool
        FGTrim reported success.
    alpha_rad, theta_rad, phi_rad : float
        Angle of attack, pitch and bank angles at trim [rad].
    elevator_rad, aileron_rad, rudder_rad : float
        Surface positions at trim [rad] (data sign conventions).
    throttle : float
        ``fcs/throttle-cmd-norm`` [-]: 1 = max_thrust_sl_N at V_ref, sea level.
    thrust_N : float
        Engine thrust [N].
    CL, CD : float
        Lift and drag coefficients [-] from the aerodynamic functions.
    udot_mps2, vdot_mps2, wdot_mps2 : float
        Residual body-axis accelerations [m/s^2].
    pdot_rad_s2, qdot_rad_s2, rdot_rad_s2 : float
        Residual angular accelerations [rad/s^2].
    density_kg_m3 : float
        Air density JSBSim used [kg/m^3].
    gravity_mps2 : float
        Gravity JSBSim used [m/s^2].
    speed_mps : float
        True airspeed at trim [m/s].
    altitude_m, geopotential_altitude_m : float
        Geometric altitude [m] and the geopotential altitude [m] at which
        JSBSim's ISA was evaluated.
    """

    condition: FlightCondition
    converged: bool
    alpha_rad: float
    theta_rad: float
    phi_rad: float
    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    throttle: float
    thrust_N: float
    CL: float
    CD: float
    udot_mps2: float
    vdot_mps2: float
    wdot_mps2: float
    pdot_rad_s2: float
    qdot_rad_s2: float
    rdot_rad_s2: float
    density_kg_m3: float
    gravity_mps2: float
    speed_mps: float
    altitude_m: float
    geopotential_altitude_m: float

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha_rad)

    @property
    def theta_deg(self) -> float:
        return math.degrees(self.theta_rad)

    @property
    def elevator_deg(self) -> float:
        return math.degrees(self.elevator_rad)

    @property
    def altitude_statement(self) -> str:
        return (f"geometric altitude {self.altitude_m:.1f} m (ic/h-sl-ft); JSBSim's ISA "
                f"evaluated at geopotential {self.geopotential_altitude_m:.1f} m")

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["condition"] = self.condition.to_dict()
        d.update(alpha_deg=self.alpha_deg, theta_deg=self.theta_deg,
                 elevator_deg=self.elevator_deg, altitude_statement=self.altitude_statement)
        return d


def _where(c: FlightCondition) -> str:
    name = f"'{c.name}' " if c.name != "custom" else ""
    return f"{name}({c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS)"


#: FGTrim's control pairs of a full trim (``do_trim(1)``): the moment each surface trims and the
#: derivative that gives the surface that moment (q-dot <-> pitch trim into the elevator, p-dot
#: <-> aileron, r-dot <-> rudder; see the JSBSim facts of the notes).
CONTROL_POWERS = (("elevator", "pitching", "longitudinal", "Cm_de"),
                  ("aileron", "rolling", "lateral", "Cl_da"),
                  ("rudder", "yawing", "lateral", "Cn_dr"))


def zero_control_powers(aircraft: AircraftData) -> list[str]:
    """One phrase per surface of :data:`CONTROL_POWERS` whose moment derivative is exactly 0,
    naming the field (``derivatives.lateral.Cn_dr``)."""
    out = []
    for surface, moment, group, name in CONTROL_POWERS:
        if getattr(getattr(aircraft, group), name) == 0.0:
            out.append(f"field 'derivatives.{group}.{name}' is 0: the {surface} makes no {moment} "
                       f"moment, and FGTrim trims the {moment} acceleration with the {surface}")
    return out


def precheck(aircraft: AircraftData, condition: FlightCondition) -> None:
    """Reject conditions that cannot trim, with a clear reason (before FGTrim is run).

    A few fixed-point passes of lift = weight, thrust = drag and zero pitching
    moment for (alpha, thrust, elevator), the thrust's lift neglected; then:
    alpha inside FGTrim's -5..20 deg range, thrust between 0 and full throttle,
    elevator within its limit, each with a 5 % margin so that only clearly
    impossible cases are rejected here (FGTrim decides the rest).

    Raises
    ------
    TrimError
    """
    k = aero_constants(aircraft)
    lon = aircraft.longitudinal
    if lon.Cm_de == 0.0:   # the pitch balance below divides by it; FGTrim could not trim q-dot
        raise TrimError(f"no level trim at {_where(condition)}: {zero_control_powers(aircraft)[0]}; "
                        f"give the elevator's pitching-moment derivative")
    V = condition.speed_mps
    qS = condition.dynamic_pressure_Pa * aircraft.geometry.wing_area_m2
    W = aircraft.mass.mass_kg * condition.gravity_mps2
    u_hat = V / k.speed_ref_mps - 1.0
    c = aircraft.geometry.chord_m
    CL = W / qS
    de = 0.0
    for _ in range(4):
        alpha = k.alpha_ref_rad + (CL - k.CL_ref - lon.CL_u * u_hat - lon.CL_de * de) / lon.CL_alpha
        CD = (k.CD_ref + lon.CD_alpha * (alpha - k.alpha_ref_rad) + lon.CD_u * u_hat
              + lon.CD_de * de)
        thrust = qS * CD / math.cos(alpha + aircraft.propulsion.thrust_angle_rad)
        # Cm0 + Cm_alpha da + Cm_u u_hat + Cm_de de - d T / (q S c) = 0
        Cm_rest = (k.Cm0 + lon.Cm_alpha * (alpha - k.alpha_ref_rad) + lon.Cm_u * u_hat
                   - aircraft.propulsion.thrust_offset_m * thrust / (qS * c))
        de = -Cm_rest / lon.Cm_de
    where = _where(condition)
    lo, hi = TRIM_ALPHA_LIMITS_RAD
    if not lo - 0.05 * (hi - lo) <= alpha <= hi + 0.05 * (hi - lo):
        raise TrimError(f"no level trim at {where}: lift = weight needs C_L = {CL:.3f}, "
                        f"alpha = {math.degrees(alpha):.1f} deg, outside FGTrim's "
                        f"{math.degrees(lo):.0f}..{math.degrees(hi):.0f} deg range")
    t_max = max_thrust_N(aircraft, V, condition.density_kg_m3)
    if thrust > 1.05 * t_max:
        raise TrimError(f"no level trim at {where}: drag needs thrust "
                        f"{thrust / 1e3:.1f} kN but full throttle gives {t_max / 1e3:.1f} kN "
                        f"(max_thrust_sl_N lapsed with (rho/rho_SL)^n_rho and (V/V_ref)^n_V)")
    if thrust < -0.05 * t_max:
        raise TrimError(f"no level trim at {where}: drag is negative (C_D = {CD:.4f}), it "
                        f"would need {thrust / 1e3:.1f} kN of thrust")
    limit = aircraft.controls.elevator_limit_rad
    if abs(de) > 1.05 * limit:
        raise TrimError(f"no level trim at {where}: pitch balance needs elevator "
                        f"{math.degrees(de):.1f} deg, beyond the +/-{math.degrees(limit):.0f} deg "
                        f"limit (alpha {math.degrees(alpha):.1f} deg)")


def set_level_ic(fdm: jsbsim.FGFDMExec, condition: FlightCondition, throttle_guess: float = 0.5,
                 terrain_elevation_m: float = TERRAIN_ELEVATION_M) -> None:
    """Level, wings-level initial condition at the condition's geometric altitude and TAS.

    The terrain is put at ``terrain_elevation_m`` [m] first (default
    :data:`TERRAIN_ELEVATION_M`, out of reach), so conditions at and below
    sea level fly free of the ground.
    """
    fdm["ic/terrain-elevation-ft"] = terrain_elevation_m * units.FT_PER_M
    for cmd in ("fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/rudder-cmd-norm",
                "fcs/pitch-trim-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm"):
        fdm[cmd] = 0.0
    fdm["fcs/throttle-cmd-norm"] = throttle_guess
    fdm["ic/lat-geod-rad"] = 0.0
    fdm["ic/long-gc-rad"] = 0.0
    fdm["ic/psi-true-rad"] = 0.0
    fdm["ic/phi-rad"] = 0.0
    fdm["ic/beta-rad"] = 0.0
    fdm["ic/p-rad_sec"] = 0.0
    fdm["ic/q-rad_sec"] = 0.0
    fdm["ic/r-rad_sec"] = 0.0
    fdm["ic/h-sl-ft"] = condition.altitude_m * units.FT_PER_M
    fdm["ic/gamma-rad"] = 0.0
    fdm["ic/vt-fps"] = condition.speed_mps * units.FT_PER_M   # set last: TAS is held
    fdm.run_ic()


def read_trim(fdm: jsbsim.FGFDMExec, aircraft: AircraftData, condition: FlightCondition,
              converged: bool) -> TrimResult:
    """Read the trimmed (or failed) state of ``fdm`` into a :class:`TrimResult`."""
    props = coefficient_properties(aircraft)
    qS = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    CL = sum(fdm[p] for p in props["LIFT"]) / qS
    CD = sum(fdm[p] for p in props["DRAG"]) / qS
    acc = {name: fdm[prop] * f for name, prop, f, _ in _ACCELERATIONS}
    h_m = fdm["position/h-sl-ft"] * units.M_PER_FT
    return TrimResult(
        condition=condition, converged=converged,
        alpha_rad=fdm["aero/alpha-rad"], theta_rad=fdm["attitude/theta-rad"],
        phi_rad=fdm["attitude/phi-rad"],
        elevator_rad=fdm[ELEVATOR_POS_RAD], aileron_rad=fdm[AILERON_POS_RAD],
        rudder_rad=fdm[RUDDER_POS_RAD],
        throttle=fdm["fcs/throttle-cmd-norm"],
        thrust_N=fdm["propulsion/engine/thrust-lbs"] / units.LBF_PER_N,
        CL=CL, CD=CD, **acc,
        density_kg_m3=fdm["atmosphere/rho-slugs_ft3"] * units.KGM3_PER_SLUGFT3,
        gravity_mps2=fdm["accelerations/gravity-ft_sec2"] * units.M_PER_FT,
        speed_mps=fdm["velocities/vt-fps"] * units.M_PER_FT,
        altitude_m=h_m, geopotential_altitude_m=units.geopotential_altitude_m(h_m))


def ground_contact(fdm: jsbsim.FGFDMExec) -> str | None:
    """Which gear contacts touch the ground, with the height above it (None if none does)."""
    units_touching = [i for i in range(int(fdm["gear/num-units"])) if fdm[f"gear/unit[{i}]/WOW"]]
    if not units_touching:
        return None
    return (f"gear unit(s) {', '.join(map(str, units_touching))} on the ground (CG "
            f"{fdm['position/h-agl-ft'] * units.M_PER_FT:.1f} m above the terrain at "
            f"{fdm['position/terrain-elevation-asl-ft'] * units.M_PER_FT:.0f} m)")


def trim_fdm(model: LoadedModel, condition: FlightCondition,
             terrain_elevation_m: float = TERRAIN_ELEVATION_M) -> TrimResult:
    """Trim an already loaded model at ``condition`` (see :func:`trim_in_jsbsim`).

    ``terrain_elevation_m`` [m]: where JSBSim's ground is (default out of reach,
    :data:`TERRAIN_ELEVATION_M`); a trim that fails with the gear on the ground says so.
    """
    aircraft = model.aircraft
    if not condition.density_is_isa:
        raise InputError(f"JSBSim uses ISA density; {_where(condition)} asks for "
                         f"{condition.density_kg_m3} kg/m^3 (drop --density-kg-m3)")
    precheck(aircraft, condition)
    fdm = model.fdm
    set_level_ic(fdm, condition, terrain_elevation_m=terrain_elevation_m)
    contact = ground_contact(fdm)
    if contact:   # FGTrim would lift the aircraft onto its gear and fail
        raise TrimError(f"no level trim at {_where(condition)}: ground contact at the initial "
                        f"condition, {contact}; a level trim needs free flight (the terrain is "
                        f"placed by terrain_elevation_m)")
    try:
        with recording_log() as log:
            fdm.do_trim(1)
    except jsbsim.TrimFailureError as exc:
        said = "".join(f"; {t.strip()}" for _, t in log.records if t.strip())
        res = read_trim(fdm, aircraft, condition, converged=False)
        bad = [f"{prop.split('/')[-1]} = {fdm[prop]:.3g}" for _, prop, _, tol in _ACCELERATIONS
               if not abs(fdm[prop]) <= tol]          # NaN (a broken model) counts as not converged
        contact = ground_contact(fdm)
        if contact:
            raise TrimError(f"JSBSim FGTrim failed at {_where(condition)} because of ground contact: "
                            f"{contact}; a level trim needs free flight (the terrain is placed by "
                            f"terrain_elevation_m)") from None
        why = "".join(f"; {z}" for z in zero_control_powers(aircraft))   # the likely cause, named
        raise TrimError(f"JSBSim FGTrim failed at {_where(condition)} ({exc}{said}): not converged: "
                        f"{', '.join(bad) or 'no residual above tolerance, solver gave up'} "
                        f"(alpha {res.alpha_deg:.2f} deg, throttle {res.throttle:.3f}, "
                        f"elevator {res.elevator_deg:.2f} deg){why}") from None
    contact = ground_contact(fdm)
    if contact:   # converged, but the gear carries part of the weight: not a free-flight trim
        raise TrimError(f"no free-flight trim at {_where(condition)}: FGTrim converged with {contact} "
                        f"(compression {_max_compression_m(fdm):.3f} m)")
    return read_trim(fdm, aircraft, condition, converged=True)


def _max_compression_m(fdm: jsbsim.FGFDMExec) -> float:
    """The largest gear compression [m] (0 in free flight)."""
    return max((fdm[f"gear/unit[{i}]/compression-ft"] * units.M_PER_FT
                for i in range(int(fdm["gear/num-units"]))), default=0.0)


def trim_in_jsbsim(aircraft: AircraftData, condition: FlightCondition, root_dir=None,
               write: bool = True) -> TrimResult:
    """Level-flight trim in JSBSim at a geometric altitude and true airspeed.

    Parameters
    ----------
    aircraft : AircraftData
        The data file the JSBSim aircraft is generated from.
    condition : FlightCondition
        Geometric altitude [m] and true airspeed [m/s]; ISA density.
    root_dir : str or Path, optional
        Where to write the JSBSim aircraft (a temporary directory if None).
    write : bool
        Write the XML generated from the data file first (default); False
        loads the aircraft already in ``root_dir``.

    Returns
    -------
    TrimResult
        FGTrim's state: alpha, theta, elevator [rad], throttle, thrust [N], density
        [kg/m^3], gravity [m/s^2] and the residual accelerations.

    Raises
    ------
    TrimError
        The pre-check finds no level trim (alpha out of range, not enough
        thrust) or FGTrim does not converge; the message names the condition
        and the accelerations that did not converge.
    """
    with load_model(aircraft, root_dir, write=write) as model:   # removes its temporary directory if it made one
        return trim_fdm(model, condition)
