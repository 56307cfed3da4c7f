"""Data-consistency audit of an aircraft data file.

Checks that any user of a small-perturbation derivative set needs before
trusting it, computed from the data file alone (no JSBSim):

* **Level-flight lift**: the density implied by W = q S C_L at the reference
  speed against the ISA density at the stated altitude, the ISA altitude
  that implied density corresponds to, and the C_L that level flight at the
  stated altitude (and at each named condition) needs.
* **Thrust**: C_Ts = C_Ds / cos(alpha + epsilon) in level flight; whether
  C_Tu = -2 C_Ts (thrust independent of speed) and C_mTu = -2 C_mTs; the
  available thrust against the reference drag.
* **Signs** of the derivatives against the usual stability expectations and
  the control sign conventions of :mod:`rq4verify.linear.conventions`.
* **Static margin** -C_m_alpha / C_L_alpha [fraction of c].
* **Mach number** at the reference; **roll-mode time constant**
  tau_R = -I_x_hat / C_lp * b/(2U) as a sanity value.
* **Geometry**: S / (b c) and C_L_alpha against Helmbold's lifting-line value.

The result is a list of :class:`AuditFinding`. Severities: ``ok`` (as
expected), ``info`` (unusual but possible, or a value to know), ``warning``
(probably wrong, or physically implausible), ``error`` (the data contradict
themselves). The audit is a report: ``rq4-verify audit`` exits 0 whatever
the findings unless asked otherwise with ``--fail-on``.

Everything is SI and radians; the ISA is :mod:`rq4verify.linear.units` (geometric
altitude). Weight is m g0 with standard gravity.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Iterable, Sequence

from . import units
from .aircraft_data import AircraftData, anchored_CL

SEVERITIES = ("ok", "info", "warning", "error")

#: Relative density mismatch [-] up to which W = q S C_L counts as consistent:
#: the data files print C_L to 3 significant digits (0.5 % rounding) and the
#: mass and speed may be rounded similarly, so 2 % is "consistent".
DENSITY_TOL_OK = 0.02
#: Beyond this relative mismatch [-] the reference condition contradicts itself.
DENSITY_TOL_WARNING = 0.10
#: Printed precision of a 3-decimal derivative; |C_Tu + 2 C_Ts| below two of
#: these (one from C_Tu, one from C_Ds) is "equal within the printed precision".
PRINTED_PRECISION = 0.001
#: Static margin [fraction of c] of conventional aircraft: 5 % to 35 %.
STATIC_MARGIN_USUAL = (0.05, 0.35)
#: Above this static margin [c] the data are more likely wrong than very stable.
STATIC_MARGIN_IMPLAUSIBLE = 0.60
#: Mach number above which compressibility makes low-speed derivatives suspect.
MACH_COMPRESSIBLE = 0.7
MACH_TRANSONIC = 0.85
#: Plausible roll-mode time constants [s] of piloted and unmanned aircraft.
ROLL_TAU_USUAL_S = (0.05, 2.0)


@dataclass(frozen=True)
class AuditFinding:
    """One result of the audit.

    Attributes
    ----------
    check : str
        Identifier of the check (e.g. ``"implied_density"``, ``"sign.CY_beta"``).
    severity : str
        ``"ok"``, ``"info"``, ``"warning"`` or ``"error"``.
    value : float or None
        The value found, in ``unit``.
    expected : float or str or None
        The value or range expected (a number in ``unit``, or a text such as
        ``"< 0"`` or ``"0.05 .. 0.35"``).
    unit : str
        Unit of ``value`` and ``expected`` (``"-"`` for dimensionless,
        ``"1/rad"`` for derivatives).
    message : str
        One sentence for a human: what was found and what it means.
    """

    check: str
    severity: str
    value: float | None
    expected: float | str | None
    unit: str
    message: str

    def __post_init__(self):
        if self.severity not in SEVERITIES:
            raise ValueError(f"severity must be one of {SEVERITIES}, got {self.severity!r}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def summarize(findings: Iterable[AuditFinding]) -> dict:
    """Counts of findings per severity, and the worst severity present.

    Returns
    -------
    dict
        ``{"ok": n, "info": n, "warning": n, "error": n, "worst": severity}``.
    """
    counts = {s: 0 for s in SEVERITIES}
    for f in findings:
        counts[f.severity] += 1
    worst = max((s for s in SEVERITIES if counts[s]), key=SEVERITIES.index, default="ok")
    return {**counts, "worst": worst}


def find(findings: Sequence[AuditFinding], check: str) -> AuditFinding:
    """The finding of check ``check``; KeyError listing the checks if absent."""
    for f in findings:
        if f.check == check:
            return f
    raise KeyError(f"no finding '{check}'; checks: {', '.join(f.check for f in findings)}")


# --- physics helpers --------------------------------------------------------------------

def weight_N(aircraft: AircraftData) -> float:
    """Weight W = m g0 [N]."""
    return aircraft.mass.mass_kg * units.G0_MPS2


def implied_density_kg_m3(aircraft: AircraftData) -> float:
    """Density [kg/m^3] at which W = q S C_L at the reference speed.

    rho = 2 W / (V^2 S C_L)   (level flight, lift = weight, gamma = 0; Etkin & Reid
    1996, eq. 4.9,3 with small alpha + epsilon).
    """
    ref = aircraft.reference
    return 2.0 * weight_N(aircraft) / (ref.speed_mps**2 * aircraft.geometry.wing_area_m2 * ref.CL)


def level_flight_CL(aircraft: AircraftData, altitude_m: float, speed_mps: float) -> float:
    """C_L = W / (q S) [-] for level flight at an ISA altitude [m] and true airspeed [m/s]."""
    q = 0.5 * units.isa_density_kg_m3(altitude_m) * speed_mps**2
    return weight_N(aircraft) / (q * aircraft.geometry.wing_area_m2)


def roll_time_constant_s(aircraft: AircraftData, density_kg_m3: float) -> float:
    """Roll-subsidence time constant [s], single-degree-of-freedom approximation.

    tau_R = -I_x_hat / C_lp * b/(2U), with I_x_hat = Ixx / (rho S (b/2)^3)
    (the report's chapter 3 nondimensionalisation), i.e.
    tau_R = -4 Ixx / (rho U S b^2 C_lp)   (Etkin & Reid 1996, eq. 6.10,5).
    """
    g, ref = aircraft.geometry, aircraft.reference
    Ix_hat = aircraft.mass.Ixx_kg_m2 / (density_kg_m3 * g.wing_area_m2 * (g.span_m / 2.0) ** 3)
    return -Ix_hat / aircraft.lateral.Cl_p * g.span_m / (2.0 * ref.speed_mps)


# --- the checks ---------------------------------------------------------------------------

def _level_flight(ac: AircraftData) -> list[AuditFinding]:
    out = []
    ref = ac.reference
    rho_isa = units.isa_density_kg_m3(ref.altitude_m)
    rho_implied = implied_density_kg_m3(ac)
    rel = rho_implied / rho_isa - 1.0
    sev = ("ok" if abs(rel) <= DENSITY_TOL_OK
           else "warning" if abs(rel) <= DENSITY_TOL_WARNING else "error")
    out.append(AuditFinding(
        "implied_density", sev, rho_implied, rho_isa, "kg/m^3",
        f"W = q S C_L at {ref.speed_kt:.1f} kt TAS with C_L = {ref.CL:g} implies rho = "
        f"{rho_implied:.4f} kg/m^3; ISA at the stated {ref.altitude_m:.0f} m is "
        f"{rho_isa:.4f} kg/m^3 ({100 * rel:+.1f} %)"
        + ("" if sev == "ok" else "; the reference condition contradicts itself")))

    try:
        h_implied = units.isa_altitude_for_density_m(rho_implied)
    except ValueError:
        out.append(AuditFinding(
            "implied_altitude", "error", None, ref.altitude_m, "m",
            f"the implied density {rho_implied:.4g} kg/m^3 is outside the ISA range: "
            f"check mass, wing area, speed and C_L"))
    else:
        hint = ""
        if sev != "ok":
            # a stated altitude that is really in feet (the report's h_s = 10000)
            h_if_feet = ref.altitude_m * units.M_PER_FT
            if abs(h_implied - h_if_feet) <= 0.05 * max(h_if_feet, 300.0):
                hint = (f"; {ref.altitude_m:.0f} ft = {h_if_feet:.0f} m matches: the stated "
                        f"altitude looks like feet, not metres")
        out.append(AuditFinding(
            "implied_altitude", sev, h_implied, ref.altitude_m, "m",
            f"the implied density is ISA at {h_implied:.0f} m "
            f"({h_implied * units.FT_PER_M:.0f} ft); stated altitude "
            f"{ref.altitude_m:.0f} m{hint}"))

    CL_needed = level_flight_CL(ac, ref.altitude_m, ref.speed_mps)
    rel_CL = CL_needed / ref.CL - 1.0
    sev_CL = ("ok" if abs(rel_CL) <= DENSITY_TOL_OK
              else "warning" if abs(rel_CL) <= DENSITY_TOL_WARNING else "error")
    out.append(AuditFinding(
        "level_flight_CL", sev_CL, CL_needed, ref.CL, "-",
        f"level flight at the stated {ref.altitude_m:.0f} m and {ref.speed_kt:.1f} kt needs "
        f"C_L = {CL_needed:.4f}; the derivatives were taken at C_L = {ref.CL:g}"))

    if ref.anchor_condition is not None:
        CL_anchor = anchored_CL(ac)
        out.append(AuditFinding(
            "anchor_CL", "info", CL_anchor, ref.CL, "-",
            f"the force model takes C_L at alpha_ref = {CL_anchor:.5f} (level flight at "
            f"condition '{ref.anchor_condition}') instead of the printed {ref.CL:g}"))

    for name, cond in sorted(ac.conditions.items()):
        if name == "reference":
            continue
        CL_c = level_flight_CL(ac, cond.altitude_m, cond.speed_mps)
        rel_c = CL_c / ref.CL - 1.0
        note = ("within the reference" if abs(rel_c) <= DENSITY_TOL_OK else
                f"{100 * rel_c:+.0f} % from the reference C_L: the derivatives are used away "
                f"from the lift coefficient they were taken at")
        out.append(AuditFinding(
            f"condition_CL.{name}", "info", CL_c, ref.CL, "-",
            f"condition '{name}' ({cond.altitude_m:.0f} m, {cond.speed_kt:.1f} kt): level "
            f"flight needs C_L = {CL_c:.4f}, {note}"))
    return out


def _thrust(ac: AircraftData) -> list[AuditFinding]:
    out = []
    ref, lon, prop, geo = ac.reference, ac.longitudinal, ac.propulsion, ac.geometry
    # level flight: T cos(alpha + eps) = D  =>  C_Ts = C_Ds / cos(alpha + eps)
    CTs = ref.CD / math.cos(ref.alpha_rad + prop.thrust_angle_rad)
    out.append(AuditFinding(
        "thrust_coefficient", "info", CTs, ref.CD, "-",
        f"level reference flight: C_Ts = C_Ds / cos(alpha + epsilon) = {CTs:.4f} "
        f"(C_Ds = {ref.CD:g})"))

    # T ~ V^n  =>  C_Tu = (n - 2) C_Ts; n = 0 (speed-independent thrust): C_Tu = -2 C_Ts
    expected = -2.0 * CTs
    dev = lon.CT_u - expected
    n = lon.CT_u / CTs + 2.0
    if abs(dev) <= 2 * PRINTED_PRECISION:
        sev, what = "ok", "thrust independent of speed within the printed precision"
    elif -1.5 <= n <= 0.5:
        sev, what = "info", "thrust varies with speed"
    else:
        sev, what = "warning", "implausible thrust speed dependence; check CT_u and CD"
    out.append(AuditFinding(
        "CT_u_speed_independent", sev, lon.CT_u, expected, "-",
        f"C_Tu = {lon.CT_u:g} vs -2 C_Ts = {expected:.4f}: speed exponent n = C_Tu/C_Ts + 2 "
        f"= {n:.4f} ({what}); the data file uses n = {prop.speed_exponent:.4f}"))

    # thrust line z_T above the CG at x_CG, inclined epsilon (linear.aero):
    # C_mT = -z_T C_T cos(epsilon) / c  =>  C_mTu = (n - 2) C_mTs
    CmTs = -prop.thrust_offset_m * CTs * math.cos(prop.thrust_angle_rad) / geo.chord_m
    expected_m = (prop.speed_exponent - 2.0) * CmTs
    dev_m = lon.CmT_u - expected_m
    sev_m = "ok" if abs(dev_m) <= 2 * PRINTED_PRECISION else "warning"
    out.append(AuditFinding(
        "CmT_u_consistent", sev_m, lon.CmT_u, expected_m, "-",
        f"C_mTu = {lon.CmT_u:g} vs (n - 2) C_mTs = {expected_m:.4f} with C_mTs = {CmTs:.4f} "
        f"(thrust line {prop.thrust_offset_m:.3f} m = {prop.thrust_offset_m / geo.chord_m:.2f} c "
        f"{'above' if prop.thrust_offset_m >= 0 else 'below'} the CG, n = "
        f"{prop.speed_exponent:.4f})"
        + ("" if sev_m == "ok" else "; thrust_offset_m and CmT_u disagree")))

    rho = units.isa_density_kg_m3(ref.altitude_m)
    drag = 0.5 * rho * ref.speed_mps**2 * geo.wing_area_m2 * ref.CD
    from rq4verify.linear.aero import max_thrust_N
    t_max = max_thrust_N(ac, ref.speed_mps, rho)
    ratio = t_max * math.cos(ref.alpha_rad + prop.thrust_angle_rad) / drag
    out.append(AuditFinding(
        "thrust_margin", "ok" if ratio >= 1.0 else "warning", ratio, ">= 1", "-",
        f"full thrust at the stated reference ({t_max:.0f} N) over drag q S C_D ({drag:.0f} N) "
        f"= {ratio:.2f}" + ("" if ratio >= 1.0 else
                            ": the reference condition cannot be trimmed; check max_thrust_sl_N")))
    return out


# (field, group, expected sign, severity if the sign is the other one, why)
_SIGN_RULES = (
    ("CL_alpha", "longitudinal", +1, "error", "lift rises with angle of attack"),
    ("CD_alpha", "longitudinal", +1, "warning",
     "drag rises with alpha at positive lift (dC_D/dalpha = 2 C_L C_L_alpha / (pi A e))"),
    ("Cm_alpha", "longitudinal", -1, "warning", "static longitudinal stability"),
    ("Cm_q", "longitudinal", -1, "warning", "pitch damping"),
    ("CL_q", "longitudinal", +1, "info", "tail lift from pitch rate (aft tail)"),
    ("CL_alphadot", "longitudinal", +1, "info", "downwash lag on an aft tail"),
    ("Cm_alphadot", "longitudinal", -1, "info", "downwash lag on an aft tail"),
    ("CL_de", "longitudinal", +1, "warning",
     "trailing-edge-down elevator adds lift (linear.conventions)"),
    ("Cm_de", "longitudinal", -1, "warning",
     "trailing-edge-down elevator pitches nose down (linear.conventions)"),
    ("CY_beta", "lateral", -1, "warning", "side force opposes sideslip"),
    ("Cl_beta", "lateral", -1, "warning", "dihedral effect (roll away from sideslip)"),
    ("Cn_beta", "lateral", +1, "warning", "weathercock stability"),
    ("Cl_p", "lateral", -1, "warning", "roll damping"),
    ("Cn_r", "lateral", -1, "warning", "yaw damping"),
    ("Cl_r", "lateral", +1, "info", "yaw rate speeds up the outer wing (about C_L/4)"),
    ("Cn_p", "lateral", -1, "info", "wing adverse yaw from roll rate (about -C_L/8)"),
    ("CY_r", "lateral", +1, "info", "fin behind the CG"),
    ("Cl_da", "lateral", +1, "warning",
     "positive aileron rolls right wing down (linear.conventions)"),
    ("Cn_dr", "lateral", +1, "warning",
     "positive rudder yaws nose right (linear.conventions, the report's convention)"),
    ("CY_dr", "lateral", -1, "warning",
     "positive rudder (nose-right moment) pushes the fin, hence the aircraft, left"),
)


def _signs(ac: AircraftData) -> list[AuditFinding]:
    out = []
    for name, group, sign, bad_severity, why in _SIGN_RULES:
        value = getattr(ac.longitudinal if group == "longitudinal" else ac.lateral, name)
        expected = "> 0" if sign > 0 else "< 0"
        if value == 0.0:
            sev, verdict = ("info" if bad_severity != "error" else "error"), "is zero"
        elif math.copysign(1.0, value) == sign:
            sev, verdict = "ok", "has the usual sign"
        else:
            sev, verdict = bad_severity, "has the unusual sign"
        prov = ac.provenance.get(f"derivatives.{group}.{name}")
        src = f" [{prov.source}]" if prov and prov.source else ""
        out.append(AuditFinding(
            f"sign.{name}", sev, value, expected, "1/rad",
            f"{name} = {value:g}{src} {verdict} (expected {expected}: {why})"
            + ("" if sev == "ok" else "; check the sign in the source")))
    # rudder side force and yawing moment from the same fin: opposite signs
    lat = ac.lateral
    if lat.CY_dr * lat.Cn_dr > 0.0:
        out.append(AuditFinding(
            "sign.CY_dr_vs_Cn_dr", "warning", lat.CY_dr * lat.Cn_dr, "< 0", "-",
            f"CY_dr = {lat.CY_dr:g} and Cn_dr = {lat.Cn_dr:g} have the same sign: a fin behind "
            f"the CG gives side force and yawing moment of opposite signs"))
    return out


def _static_margin(ac: AircraftData) -> list[AuditFinding]:
    lon = ac.longitudinal
    # stick-fixed static margin: h_n - h = -C_m_alpha / C_L_alpha (Etkin & Reid 1996, eq. 2.3,27)
    sm = -lon.Cm_alpha / lon.CL_alpha
    lo, hi = STATIC_MARGIN_USUAL
    if sm < 0.0:
        sev, what = "warning", "statically unstable (neutral point ahead of the CG)"
    elif sm < lo:
        sev, what = "info", "marginally stable"
    elif sm <= hi:
        sev, what = "ok", "usual"
    elif sm <= STATIC_MARGIN_IMPLAUSIBLE:
        sev, what = "info", "large: very stable, large trim deflections"
    else:
        sev, what = "warning", "implausibly large; check Cm_alpha and CL_alpha"
    return [AuditFinding(
        "static_margin", sev, sm, f"{lo} .. {hi}", "c",
        f"static margin -Cm_alpha/CL_alpha = {sm:.3f} c ({sm * ac.geometry.chord_m:.3f} m): {what}")]


def _mach(ac: AircraftData) -> list[AuditFinding]:
    ref = ac.reference
    mach = ref.speed_mps / units.isa_speed_of_sound_mps(ref.altitude_m)
    if mach < MACH_COMPRESSIBLE:
        sev, what = "ok", "subsonic; compressibility effects small"
    elif mach < MACH_TRANSONIC:
        sev, what = "info", "compressibility matters: Mach derivatives belong in CD_u, CL_u, Cm_u"
    else:
        sev, what = "warning", "transonic or faster: a linear model from low-speed data is suspect"
    return [AuditFinding(
        "mach", sev, mach, f"< {MACH_COMPRESSIBLE}", "-",
        f"Mach {mach:.3f} at {ref.speed_kt:.1f} kt TAS and the stated {ref.altitude_m:.0f} m "
        f"(ISA speed of sound): {what}")]


def _roll_mode(ac: AircraftData) -> list[AuditFinding]:
    out = []
    lo, hi = ROLL_TAU_USUAL_S
    cases = (("stated_altitude", units.isa_density_kg_m3(ac.reference.altitude_m),
              f"ISA at the stated {ac.reference.altitude_m:.0f} m"),
             ("implied_density", implied_density_kg_m3(ac), "the density implied by W = q S C_L"))
    for label, rho, where in cases:
        if ac.lateral.Cl_p >= 0.0:
            out.append(AuditFinding(
                f"roll_time_constant.{label}", "warning", None, f"{lo} .. {hi}", "s",
                f"no roll subsidence: Cl_p = {ac.lateral.Cl_p:g} is not negative"))
            continue
        tau = roll_time_constant_s(ac, rho)
        sev = "ok" if lo <= tau <= hi else "info"
        out.append(AuditFinding(
            f"roll_time_constant.{label}", sev, tau, f"{lo} .. {hi}", "s",
            f"roll mode tau_R = -I_x_hat/Cl_p * b/(2U) = {tau:.3f} s at rho = {rho:.4f} kg/m^3 "
            f"({where})"))
    return out


def _geometry(ac: AircraftData) -> list[AuditFinding]:
    g = ac.geometry
    out = []
    # a tapered wing's area is close to span x mean aerodynamic chord (MAC slightly
    # above the mean geometric chord S/b): ratio about 0.85 .. 1.0
    ratio = g.wing_area_m2 / (g.span_m * g.chord_m)
    sev = "ok" if 0.7 <= ratio <= 1.1 else "warning"
    out.append(AuditFinding(
        "wing_area_vs_span_chord", sev, ratio, "0.7 .. 1.1", "-",
        f"S / (b c) = {ratio:.3f}" + ("" if sev == "ok" else
                                      ": check wing_area_m2, span_m and chord_m (units?)")))
    # Helmbold's lifting-line slope for an elliptic wing, a = 2 pi A / (2 + sqrt(A^2 + 4))
    # (incompressible; Anderson, Fundamentals of Aerodynamics, eq. 5.81 form)
    aspect = g.span_m**2 / g.wing_area_m2
    helmbold = 2.0 * math.pi * aspect / (2.0 + math.sqrt(aspect**2 + 4.0))
    r = ac.longitudinal.CL_alpha / helmbold
    sev = "ok" if 0.6 <= r <= 1.5 else "info"
    out.append(AuditFinding(
        "CL_alpha_vs_lifting_line", sev, ac.longitudinal.CL_alpha, helmbold, "1/rad",
        f"CL_alpha = {ac.longitudinal.CL_alpha:g} per rad is {r:.2f} x Helmbold's wing value "
        f"{helmbold:.3f} for aspect ratio {aspect:.2f} (a tail adds about 10-30 %)"))
    return out


def _plausible(ac: AircraftData) -> list[AuditFinding]:
    """Radius of gyration against span and length, wing loading (``plausibility.toml``: the
    loader's bounds, so a loaded file passes; kept here so that the audit states them)."""
    from .plausibility import radius_of_gyration_problems, wing_loading_problem

    m, g = ac.mass, ac.geometry
    bad = dict(radius_of_gyration_problems(m.mass_kg, {k: getattr(m, k) for k in
                                                       ("Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2")},
                                           g.span_m, g.length_m))
    out = []
    for name in ("Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2"):
        k = math.sqrt(getattr(m, name) / m.mass_kg)
        out.append(AuditFinding(f"radius_of_gyration.{name}", "error" if name in bad else "ok",
                                k, "plausibility.toml", "m",
                                bad.get(name, f"radius of gyration sqrt(I/m) = {k:.3f} m "
                                              f"({k / g.span_m:.3f} of the span)")))
    problem = wing_loading_problem(m.mass_kg, g.wing_area_m2)
    out.append(AuditFinding("wing_loading", "error" if problem else "ok", m.mass_kg / g.wing_area_m2,
                            "plausibility.toml", "kg/m^2",
                            problem or f"wing loading m/S = {m.mass_kg / g.wing_area_m2:.1f} kg/m^2"))
    return out


def _envelope(ac: AircraftData, flown=None) -> list[AuditFinding]:
    """Every named condition, and the flown one, against the data's envelope (Mach, altitude, the
    analytic trim's alpha): error outside it (the derivatives do not describe the aircraft there)."""
    from .flight_condition import FlightCondition
    from .model import condition_violations

    env = ac.data_envelope
    conds = [(n, FlightCondition.from_isa(c.altitude_m, c.speed_kt, name=n))
             for n, c in ac.conditions.items()]
    if flown is not None and not any(n == flown.name for n, _ in conds):
        conds.append((f"flown_{flown.name}", flown))
    out = []
    for label, cond in conds:
        problems = condition_violations(ac, cond)
        if problems is None:   # no level trim: Mach and altitude only
            problems = env.violations(cond.altitude_m, cond.speed_mps)
        out.append(AuditFinding(
            f"envelope.{label}", "error" if problems else "ok", cond.mach,
            f"Mach {env.mach_range[0]:.3f} .. {env.mach_range[1]:.3f}", "-",
            (f"condition '{cond.name}' is outside the data's envelope: " + "; ".join(problems)) if problems
            else f"condition '{cond.name}' (Mach {cond.mach:.3f}) lies inside the data's envelope"))
    return out


def _trim(ac: AircraftData, flown) -> list[AuditFinding]:
    """C_L and thrust of the analytic level trim at the flown condition (``[trim]`` of
    ``plausibility.toml``): error beyond them."""
    from .errors import TrimError
    from .model import trim_analytic
    from .plausibility import plausibility

    p = plausibility()
    try:
        t = trim_analytic(ac, flown)
    except TrimError as exc:
        return [AuditFinding("trim.level", "error", None, None, "-",
                             f"no level trim at '{flown.name}': {exc}")]
    tw = t.thrust_N / weight_N(ac)
    return [AuditFinding("trim.CL", "error" if not 0.0 < t.CL <= p.max_trim_CL else "ok", t.CL,
                         f"0 .. {p.max_trim_CL:g}", "-",
                         f"level flight at '{flown.name}' needs C_L = {t.CL:.4f}"
                         + ("" if 0.0 < t.CL <= p.max_trim_CL else
                            f": beyond any wing (plausibility.toml [trim] max_CL {p.max_trim_CL:g})")),
            AuditFinding("trim.thrust", "error" if tw > p.max_trim_thrust_over_weight else "ok", tw,
                         f"<= {p.max_trim_thrust_over_weight:g}", "-",
                         f"thrust at the trim at '{flown.name}' is {t.thrust_N:.0f} N, {tw:.3f} of the weight"
                         + ("" if tw <= p.max_trim_thrust_over_weight else
                            ": more than the weight, an L/D below 1 (plausibility.toml [trim])"))]


def audit_aircraft(aircraft: AircraftData, condition=None) -> list[AuditFinding]:
    """Run every data-consistency check on a validated data file.

    Parameters
    ----------
    aircraft : AircraftData
        A data set from :func:`rq4verify.linear.load_aircraft`.
    condition : FlightCondition, optional
        The flown condition: checked against the data's envelope (with every named condition)
        and for the C_L and thrust of its level trim (``plausibility.toml``).

    Returns
    -------
    list of AuditFinding
        In the order: level-flight lift, thrust, signs, static margin, Mach,
        roll mode, geometry, plausibility, the envelope, the flown condition's trim.
    """
    findings: list[AuditFinding] = []
    flown = () if condition is None else (lambda ac: _trim(ac, condition),)
    for check in (_level_flight, _thrust, _signs, _static_margin, _mach, _roll_mode, _geometry,
                  _plausible, lambda ac: _envelope(ac, condition), *flown):
        try:
            findings.extend(check(aircraft))
        except (ZeroDivisionError, OverflowError, ValueError) as exc:
            # extreme but loadable values (e.g. a 1e-200 m span): report, don't crash
            findings.append(AuditFinding(
                getattr(check, "__name__", "flown_condition").lstrip("_"), "error", None, None, "-",
                f"could not be computed ({type(exc).__name__}: {exc}); the data are extreme"))
    return findings
