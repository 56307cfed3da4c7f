"""NASA CR-2144's Boeing 747 (Section IX): printed dimensional derivatives -> the data-file schema.

CR-2144 (Heffley & Jewell 1972) prints the 747's derivatives only in dimensional form, per unit
mass or inertia, in body axes (Tables IX-4, IX-8; printed values in
``tests/data/cr2144_b747.toml``). The data-file schema takes dimensionless lift/drag (wind-axis)
longitudinal derivatives and body- or stability-axis lateral ones, so this module converts, and
writes ``linear/data/b747.toml`` (FC9) and ``linear/data/b747_fc3.toml`` (FC3)::

    python tests/cr2144.py --write

``tests/linear/test_published_aircraft.py`` checks that the shipped files are what :func:`data_file_text`
writes now (as ``tests/aircraft_xml/test_xml.py`` does for the generated JSBSim aircraft).

Conversion (one flight condition; US units as printed, SI only when written)
--------------------------------------------------------------------------
CR-2144's longitudinal equations are the body-axis small-perturbation equations (McRuer,
Ashkenas & Graham, *Aircraft Dynamics and Automatic Control*, 1973, ch. 4)::

    u' = X_u u + X_w w - W0 q - g cos(theta0) theta + X_de de
    (1 - Z_wdot) w' = Z_u u + Z_w w + (U0 + Z_q) q - g sin(theta0) theta + Z_de de
    q' = M_u u + M_w w + M_wdot w' + M_q q + M_de de

The force model of :mod:`rq4verify.linear.aero` has lift and drag in wind axes and C_m about
y_b, with state (V, alpha); u = V cos alpha, w = V sin alpha. For F in X, Z (times m) and M
(times Iy), at alpha0::

    F_V     = F_u cos a0 + F_w sin a0               F_alpha = V (-F_u sin a0 + F_w cos a0)
    L = X_a sin alpha - Z cos alpha                 D = -X_a cos alpha - Z sin alpha   (X_a = X - T)

so, with qS = qbar S and chat = cbar/(2V) (the -CD, +CL terms are the rotation of the trim
forces with alpha)::

    CL_alpha = (X_alpha sin a0 - Z_alpha cos a0)/qS - CD     CD_alpha = (-X_alpha cos a0 - Z_alpha sin a0)/qS + CL
    CL_u = V L_V/qS - 2 CL     CD_u = V D_V/qS - 2 CD        Cm_u = V M_V/(qS cbar)   Cm_alpha = M_alpha/(qS cbar)
    CL_q = -m Z_q cos a0/(qS chat)                           Cm_q = Iy M_q/(qS cbar chat)
    CL_alphadot = -m Z_wdot V cos^2 a0/(qS chat)             Cm_alphadot = Iy M_wdot V cos a0/(qS cbar chat)
    CL_de = m (X_de sin a0 - Z_de cos a0)/qS   CD_de = m (-X_de cos a0 - Z_de sin a0)/qS   Cm_de = Iy M_de/(qS cbar)

The body-z q and w' forces' drag parts (-m Z_q sin a0, -m Z_wdot V cos a0 sin a0) and the V'
part of w' have no field in the schema and are dropped: CR-2144's own denominators follow from
a stability-axis model that has none of them (the literal body-axis Table IX-4 model misses the
printed phugoid damping by 0.9 % at FC9 and up to 9 % at other conditions; the model here by
0.01 %: research notes of issue 11). Thrust: constant with speed (n = 0) along x_b through the
CG, so X_aV = X_V. C_D is not printed: V D_V/qS = 2 CD + CD_u, with CD_u = M C_DM
(C_DM read off CR-2144's plots by Caughey; 0 below the drag rise). C_L = W/qS - C_D tan a0
(lift + thrust lift = weight).

Lateral: CR-2144's primed derivatives L'_x = (L_x + (Ixz/Ix) N_x)/D, N'_x = (N_x + (Ixz/Iz) L_x)/D,
D = 1 - Ixz^2/(Ix Iz), with Ix p' - Ixz r' = L (CR-2144 App. A). The exact inverse
L_x = L'_x - (Ixz/Ix) N'_x, N_x = N'_x - (Ixz/Iz) L'_x, then C_lx = Ix L_x/(qS b k) and
C_nx = Iz N_x/(qS b k), k = 1 for beta and the controls, b/(2V) for p and r;
C_Ybeta = m Y_v V/qS, C_Ydr = m V Y*_dr/qS (Y*_dr = Y_dr/V). C_Yp, C_Yr, C_Yda are not in
Table IX-8 (zero in CR-2144's model). The rudder is written in CR-2144's sign (trailing edge
left positive) and the file says so (``rudder_convention = "positive_nose_left"``).

Precision: each derivative's ``precision`` is the sum over its printed inputs (the Table IX-4
and IX-8 entries) of |dC/dx| times half a unit of x's last printed digit, the flight-condition
quantities (V, qbar, W, inertias) and the derived C_L, C_D held fixed. This bounds, to first
order, what the printed digits allow.
"""

from __future__ import annotations

import math
import sys
import textwrap
import tomllib
from dataclasses import dataclass
from pathlib import Path

from rq4verify.linear.precision import printed_tolerance

REPO = Path(__file__).resolve().parent.parent
PRINTED_FILE = REPO / "tests" / "data" / "cr2144_b747.toml"
#: The shipped data file of each condition (repository paths).
DATA_FILES = {"fc9": REPO / "linear" / "data" / "b747.toml",
              "fc3": REPO / "linear" / "data" / "b747_fc3.toml"}
NAMES = {"fc9": "b747", "fc3": "b747_fc3"}

# exact unit factors (international foot and pound)
FT = 0.3048
LB_KG = 0.45359237
G0 = 9.80665
G_FPS2 = G0 / FT                         # ft/s^2: W [lb] / G_FPS2 = m [slug]
SLUG_KG = LB_KG * G0 / FT
SLUGFT2_KGM2 = SLUG_KG * FT**2
SLUGFT3_KGM3 = SLUG_KG / FT**3
KT_MPS = 1852.0 / 3600.0
LBF_N = LB_KG * G0

CR = "NASA CR-2144 (Heffley & Jewell 1972)"
#: The dimensional derivative inputs (rounded as printed) of Tables IX-4 and IX-8.
DERIVATIVE_INPUTS = ("X_u", "Z_u", "M_u", "X_w", "Z_w", "M_w", "Z_wdot", "Z_q", "M_wdot", "M_q",
                     "X_de", "Z_de", "M_de", "Y_v", "L_beta", "N_beta", "L_p", "N_p", "L_r", "N_r",
                     "L_da", "N_da", "Y_dr", "L_dr", "N_dr")
LONGITUDINAL = ("CD_u", "CD_alpha", "CL_u", "CL_alpha", "CL_alphadot", "CL_q", "Cm_u", "Cm_alpha",
                "Cm_alphadot", "Cm_q", "CD_de", "CL_de", "Cm_de")
LATERAL = ("CY_beta", "CY_p", "CY_r", "Cl_beta", "Cl_p", "Cl_r", "Cn_beta", "Cn_p", "Cn_r", "CnT_beta",
           "Cl_da", "CY_da", "Cn_da", "Cl_dr", "CY_dr", "Cn_dr")
#: Published modes of Tables IX-5 / IX-9 (keys of the printed file).
PUBLISHED_MODES = ("phugoid_wn", "phugoid_zeta", "short_period_wn", "short_period_zeta",
                   "spiral_inv_tau", "roll_inv_tau", "dutch_roll_wn", "dutch_roll_zeta")


@dataclass(frozen=True)
class PrintedCondition:
    """One CR-2144 flight condition as printed: ``text`` maps each key to its printed string."""

    key: str
    title: str
    text: dict

    def value(self, name: str) -> float:
        return float(self.text[name])

    def values(self) -> dict:
        return {k: float(v) for k, v in self.text.items()}


def printed(key: str) -> PrintedCondition:
    """The printed values of ``"fc9"`` or ``"fc3"`` (with the common geometry)."""
    doc = tomllib.loads(PRINTED_FILE.read_text(encoding="utf-8"))
    text = dict(doc["geometry"])
    table = dict(doc[key])
    title = table.pop("title")
    text.update(table)
    return PrintedCondition(key, title, text)


def reference_forces(d: dict) -> dict:
    """C_D, C_L and W/qS of the reference (see the module docstring) [-]."""
    a = math.radians(d["alpha_deg"])
    ca, sa = math.cos(a), math.sin(a)
    qS = d["q_psf"] * d["S_ft2"]
    m = d["W_lb"] / G_FPS2
    X_V = m * (d["X_u"] * ca + d["X_w"] * sa)
    Z_V = m * (d["Z_u"] * ca + d["Z_w"] * sa)
    two_cd_plus_cdu = d["V_fps"] * (-X_V * ca - Z_V * sa) / qS      # n = 0: all of X_V is aerodynamic
    CD_u = d["mach"] * d["CD_M"]
    CD = (two_cd_plus_cdu - CD_u) / 2.0
    CW = d["W_lb"] / qS
    return {"CD": CD, "CL": CW - CD * math.tan(a), "CW": CW, "CD_u": CD_u, "two_CD_plus_CD_u": two_cd_plus_cdu}


def dimensionless(d: dict, CL: float, CD: float) -> dict:
    """The schema's dimensionless derivatives [per rad] from one condition's printed values ``d``.

    ``CL``, ``CD`` are the reference coefficients (held fixed when the precision is propagated).
    The rudder derivatives are in CR-2144's sign (trailing edge left positive).
    """
    a = math.radians(d["alpha_deg"])
    ca, sa = math.cos(a), math.sin(a)
    V = d["V_fps"]
    qS = d["q_psf"] * d["S_ft2"]
    b, c = d["b_ft"], d["cbar_ft"]
    m = d["W_lb"] / G_FPS2
    Ix, Iy, Iz, Ixz = d["Ix"], d["Iy"], d["Iz"], d["Ixz"]
    ch, bh = c / (2 * V), b / (2 * V)
    F = {}
    for f, mass in (("X", m), ("Z", m), ("M", Iy)):
        F[f + "_V"] = mass * (d[f + "_u"] * ca + d[f + "_w"] * sa)
        F[f + "_alpha"] = mass * V * (-d[f + "_u"] * sa + d[f + "_w"] * ca)
    L_V = F["X_V"] * sa - F["Z_V"] * ca
    D_V = -F["X_V"] * ca - F["Z_V"] * sa
    o = {
        "CL_alpha": (F["X_alpha"] * sa - F["Z_alpha"] * ca) / qS - CD,
        "CD_alpha": (-F["X_alpha"] * ca - F["Z_alpha"] * sa) / qS + CL,
        "CL_u": V * L_V / qS - 2 * CL,
        "CD_u": V * D_V / qS - 2 * CD,
        "Cm_alpha": F["M_alpha"] / (qS * c),
        "Cm_u": V * F["M_V"] / (qS * c),
        "CL_q": -m * d["Z_q"] * ca / (qS * ch),
        "CL_alphadot": -m * d["Z_wdot"] * V * ca * ca / (qS * ch),
        "Cm_q": Iy * d["M_q"] / (qS * c * ch),
        "Cm_alphadot": Iy * d["M_wdot"] * V * ca / (qS * c * ch),
        "CL_de": m * (d["X_de"] * sa - d["Z_de"] * ca) / qS,
        "CD_de": m * (-d["X_de"] * ca - d["Z_de"] * sa) / qS,
        "Cm_de": Iy * d["M_de"] / (qS * c),
        "CY_beta": m * d["Y_v"] * V / qS,
        "CY_dr": m * V * d["Y_dr"] / qS,
        "CY_p": 0.0, "CY_r": 0.0, "CY_da": 0.0, "CnT_beta": 0.0,
    }
    for x, scale in (("beta", 1.0), ("p", bh), ("r", bh), ("da", 1.0), ("dr", 1.0)):
        Lp_, Np_ = d["L_" + x], d["N_" + x]
        Lx, Nx = Lp_ - Ixz / Ix * Np_, Np_ - Ixz / Iz * Lp_
        o[f"Cl_{x}"] = Ix * Lx / (qS * b * scale)
        o[f"Cn_{x}"] = Iz * Nx / (qS * b * scale)
    return o


def converted(key: str) -> tuple[dict, dict, dict]:
    """(derivatives, precisions, reference forces) of a condition."""
    p = printed(key)
    d = p.values()
    ref = reference_forces(d)
    nominal = dimensionless(d, ref["CL"], ref["CD"])
    precision = {k: 0.0 for k in nominal}
    for x in DERIVATIVE_INPUTS:
        moved = dict(d)
        moved[x] = d[x] + printed_tolerance(p.text[x])
        shifted = dimensionless(moved, ref["CL"], ref["CD"])   # affine in every input: exact
        for k in nominal:
            precision[k] += abs(shifted[k] - nominal[k])
    return nominal, precision, ref


# ----------------------------------------------------------------------------------------------
# the data file
# ----------------------------------------------------------------------------------------------
def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _num(x: float, digits: int = 6) -> str:
    if x == 0.0:
        return "0.0"
    s = f"{x:.{digits}g}"
    if "e" in s:
        mantissa, exponent = s.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        return f"{mantissa}e{int(exponent)}"
    return s if "." in s else s + ".0"


def _entry(key: str, value: float, source: str, note: str = "", precision: float | None = None,
           digits: int = 6) -> str:
    parts = [f"value = {_num(value, digits)}"]
    if precision is not None:
        parts.append(f"precision = {_num(precision, 2)}")
    parts.append(f"source = {_q(source)}")
    if note:
        parts.append(f"note = {_q(note)}")
    return f"{key} = {{ {', '.join(parts)} }}"


_FORMULAS = {
    "CD_u": ("IX-4", "CD_u = V D_V/(qbar S) - 2 CD, D_V = -X_V cos a0 - Z_V sin a0, X_V = m (X_u cos a0 + X_w sin a0), "
             "Z_V likewise (X_u = {X_u}, X_w = {X_w}, Z_u = {Z_u}, Z_w = {Z_w}; thrust constant with speed, so X_V is "
             "all aerodynamic). By construction M C_DM = {mach} x {CD_M} (the split of V D_V/(qbar S) between CD and "
             "CD_u; at the reference the linear model does not depend on it)"),
    "CD_alpha": ("IX-4", "CD_alpha = (-X_alpha cos a0 - Z_alpha sin a0)/(qbar S) + CL, X_alpha = m V (-X_u sin a0 + "
                 "X_w cos a0), Z_alpha likewise"),
    "CL_u": ("IX-4", "CL_u = V L_V/(qbar S) - 2 CL, L_V = X_V sin a0 - Z_V cos a0"),
    "CL_alpha": ("IX-4", "CL_alpha = (X_alpha sin a0 - Z_alpha cos a0)/(qbar S) - CD"),
    "CL_alphadot": ("IX-4", "CL_alphadot = -m Z_wdot V cos^2(a0)/(qbar S cbar/(2V)), Z_wdot = {Z_wdot} (lift part of "
                    "the body-z alpha-dot force). NEGATIVE because CR-2144 prints Z_wdot > 0 at every condition; with "
                    "that sign its own denominators (Table IX-5) are reproduced at all ten conditions, with the "
                    "opposite sign the short period is 0.6-3.4 % slower, so the printed sign is what CR-2144 computed "
                    "with (Caughey flips it as a 'seemingly obvious error'; Etkin & Reid keep it: C_zalphadot = "
                    "+5.896 at FC9)"),
    "CL_q": ("IX-4", "CL_q = -m Z_q cos(a0)/(qbar S cbar/(2V)), Z_q = {Z_q} ft/s (lift part of the body-z q force; "
             "X_q = 0 in CR-2144)"),
    "Cm_u": ("IX-4", "Cm_u = V M_V/(qbar S cbar), M_V = Iy (M_u cos a0 + M_w sin a0), M_u = {M_u} 1/(ft s): includes "
             "any thrust-moment change with speed"),
    "Cm_alpha": ("IX-4", "Cm_alpha = Iy V (-M_u sin a0 + M_w cos a0)/(qbar S cbar), M_w = {M_w} 1/(ft s)"),
    "Cm_alphadot": ("IX-4", "Cm_alphadot = Iy M_wdot V cos(a0)/(qbar S cbar cbar/(2V)), M_wdot = {M_wdot} 1/ft"),
    "Cm_q": ("IX-4", "Cm_q = Iy M_q/(qbar S cbar cbar/(2V)), M_q = {M_q} 1/s"),
    "CD_de": ("IX-4", "CD_de = m (-X_de cos a0 - Z_de sin a0)/(qbar S), X_de = {X_de}, Z_de = {Z_de} ft/(s^2 rad): "
              "near zero, CR-2144's X_de is the x_b component of the elevator's lift"),
    "CL_de": ("IX-4", "CL_de = m (X_de sin a0 - Z_de cos a0)/(qbar S)"),
    "Cm_de": ("IX-4", "Cm_de = Iy M_de/(qbar S cbar), M_de = {M_de} 1/(s^2 rad) (trailing edge down positive, as "
              "this project)"),
    "CY_beta": ("IX-8", "CY_beta = m Y_v V/(qbar S), Y_v = {Y_v} 1/s"),
    "Cl_beta": ("IX-8", "Cl_beta = Ix L_beta/(qbar S b), L'_beta = {L_beta}, N'_beta = {N_beta} 1/s^2"),
    "Cl_p": ("IX-8", "Cl_p = Ix L_p/(qbar S b b/(2V)), L'_p = {L_p}, N'_p = {N_p} 1/s"),
    "Cl_r": ("IX-8", "Cl_r = Ix L_r/(qbar S b b/(2V)), L'_r = {L_r}, N'_r = {N_r} 1/s"),
    "Cn_beta": ("IX-8", "Cn_beta = Iz N_beta/(qbar S b)"),
    "Cn_p": ("IX-8", "Cn_p = Iz N_p/(qbar S b b/(2V))"),
    "Cn_r": ("IX-8", "Cn_r = Iz N_r/(qbar S b b/(2V))"),
    "Cl_da": ("IX-8", "Cl_da = Ix L_da/(qbar S b), L'_da = {L_da}, N'_da = {N_da} 1/s^2; positive rolls right wing "
              "down (L'_da > 0), as this project"),
    "Cn_da": ("IX-8", "Cn_da = Iz N_da/(qbar S b)"),
    "Cl_dr": ("IX-8", "Cl_dr = Ix L_dr/(qbar S b), L'_dr = {L_dr}, N'_dr = {N_dr} 1/s^2; US rudder (trailing edge "
              "left positive), as printed"),
    "CY_dr": ("IX-8", "CY_dr = m V Y*_dr/(qbar S), Y*_dr = {Y_dr} 1/s (= Y_dr/V); US rudder, as printed"),
    "Cn_dr": ("IX-8", "Cn_dr = Iz N_dr/(qbar S b); US rudder, as printed (N'_dr < 0)"),
}
_UNPRIMED = ("Un-primed with Ixz = +{Ixz} slug ft^2: L = L' - (Ixz/Ix) N', N = N' - (Ixz/Iz) L' (the inverse of "
             "CR-2144's primed derivatives); body axes.")
_ZEROS = {
    "CY_p": "not in Table IX-8: CR-2144's side-force equation has only the kinematic W0 p term (zero in its model)",
    "CY_r": "not in Table IX-8: only the kinematic -U0 r term (zero in CR-2144's model)",
    "CY_da": "not in Table IX-8 (zero in CR-2144's model)",
    "CnT_beta": "no separate thrust term: any is inside CR-2144's N'_beta",
}
_FC9_ZWDOT_FLAG = (" FLAG: Etkin & Reid (C_zalphadot 5.896) and Caughey (5.91) both imply |Z_wdot| ~ 0.0066 here; the "
                   "printed 0.00556 is off the Mach trend of FC8/FC10. A re-read of p. 230 would settle it; with "
                   "0.0066 the modes move by < 0.05 %.")


def data_file_text(key: str) -> str:
    """The TOML text of ``linear/data/b747.toml`` (``"fc9"``) or ``b747_fc3.toml`` (``"fc3"``)."""
    from rq4verify.linear.units import isa_altitude_for_density_m

    p = printed(key)
    d = p.values()
    t = p.text
    o, prec, ref = converted(key)
    fc = key[2:]
    a_deg = d["alpha_deg"]
    V_mps = d["V_fps"] * FT
    speed_kt = V_mps / KT_MPS
    rho_cr = 2 * d["q_psf"] / d["V_fps"] ** 2 * SLUGFT3_KGM3
    h_cr = isa_altitude_for_density_m(rho_cr)
    T3, T4, T8 = f"{CR} Table IX-3", f"{CR} Table IX-4", f"{CR} Table IX-8"
    name = NAMES[key]
    density_note = (f"the ISA altitude whose density is CR-2144's 2 qbar/V^2 = {rho_cr:.5f} kg/m^3 ({t['q_psf']} psf, "
                    f"{t['V_fps']} ft/s): the published condition, where the published modes are compared")
    where = (f"at alpha0 = {t['alpha_deg']} deg, qbar = {t['q_psf']} psf, V = {t['V_fps']} ft/s, m = W/g0 "
             f"(tests/cr2144.py)")
    role = ("the jet transport at high-subsonic cruise of the shipped set (README, 'Published aircraft'). It also "
            "takes the business-jet slot issue 11 named (the Lockheed JetStar, CR-2144 Section VII), which no "
            "public transcription could fill" if key == "fc9" else
            "the same airplane at low altitude: the sea-level companion of b747.toml (FC9)")
    out = textwrap.wrap(f"Boeing 747-100, {CR}, Section IX, {p.title}: {role}.", 96,
                        initial_indent="# ", subsequent_indent="# ")
    out += [
        "# GENERATED by tests/cr2144.py from the printed dimensional body-axis derivatives in",
        "# tests/data/cr2144_b747.toml (python tests/cr2144.py --write); do not edit by hand:",
        "# tests/test_published_aircraft.py checks that this file is what the generator writes. Every",
        "# conversion formula is in tests/cr2144.py and in each value's note. Each derivative's precision",
        "# is its printed inputs' half-units propagated through the conversion.",
        "",
        "schema_version = 1",
        "",
        "[aircraft]",
        f"name = {_q(name)}",
        f"title = {_q('Boeing 747-100, NASA CR-2144 ' + p.title)}",
        f"reference = {_q(f'R. K. Heffley and W. F. Jewell, Aircraft Handling Qualities Data, NASA CR-2144 (Systems Technology Inc., Dec. 1972; NTRS 19730003312), Section IX, Tables IX-3, IX-4, IX-8 (dimensional body-axis derivatives), converted by tests/cr2144.py')}",
        "",
        "[geometry]",
        _entry("wing_area_m2", d["S_ft2"] * FT**2, f"{CR} Fig. IX-2", f"S = {t['S_ft2']} ft^2 x 0.09290304", digits=7),
        _entry("chord_m", d["cbar_ft"] * FT, f"{CR} Fig. IX-2", f"cbar = {t['cbar_ft']} ft x 0.3048", digits=7),
        _entry("span_m", d["b_ft"] * FT, f"{CR} Fig. IX-2", f"b = {t['b_ft']} ft x 0.3048", digits=7),
        "",
        "[mass]",
        _entry("mass_kg", d["W_lb"] * LB_KG, T3, f"W = {t['W_lb']} lb; m = W/g0 = W x 0.45359237 kg", digits=7),
        _entry("Ixx_kg_m2", d["Ix"] * SLUGFT2_KGM2, T3, f"Ix = {t['Ix']} slug ft^2 x 1.35581795, body axes", digits=7),
        _entry("Iyy_kg_m2", d["Iy"] * SLUGFT2_KGM2, T3, f"Iy = {t['Iy']} slug ft^2 x 1.35581795", digits=7),
        _entry("Izz_kg_m2", d["Iz"] * SLUGFT2_KGM2, T3, f"Iz = {t['Iz']} slug ft^2 x 1.35581795, body axes", digits=7),
        _entry("Ixz_kg_m2", d["Ixz"] * SLUGFT2_KGM2, T3,
               f"Ixz = {t['Ixz']} slug ft^2 x 1.35581795, body axes, taken as +integral(x z dm): rotated to stability "
               "axes at 4.6 deg (FC9) it gives Etkin & Reid's Izx = -0.212e7 kg m^2 (the other sign gives -0.471e7)",
               digits=7),
        'Ixz_convention = "integral_xz_dm"',
        'axes = "body"',
        "",
        "[reference]",
        _entry("altitude_m", d["h_ft"] * FT, T3,
               f"h = {t['h_ft']} ft, geometric as printed. CR-2144's qbar = {t['q_psf']} psf at V = {t['V_fps']} ft/s "
               f"implies rho = {rho_cr:.5f} kg/m^3, the ISA density at {h_cr:.1f} m: see [conditions.cr2144_density]",
               digits=7),
        _entry("speed_kt", speed_kt, T3, f"V = {t['V_fps']} ft/s = {V_mps:.4f} m/s TAS (M {t['mach']})", digits=7),
        _entry("alpha_deg", a_deg, T3, "angle of attack of the body x axis (fuselage reference line) at the reference",
               digits=7),
        _entry("CL", ref["CL"], "derived (level flight)",
               f"CL = W/(qbar S) - CD tan(alpha0) = {ref['CW']:.5f} - {ref['CD']:.5f} x "
               f"{math.tan(math.radians(a_deg)):.5f}: lift + thrust x sin(alpha0) = weight with thrust along x_b, at "
               "CR-2144's qbar; not printed in Tables IX-3/4"),
        _entry("CD", ref["CD"], "derived (Table IX-4 and the thrust law)",
               f"V D_V/(qbar S) = 2 CD + CD_u = {ref['two_CD_plus_CD_u']:.5f} from {T4} (D_V = -X_V cos a0 - Z_V "
               f"sin a0, constant thrust), with CD_u = M C_DM = {t['mach']} x {t['CD_M']}"
               + (" (Caughey's reading of CR-2144's drag plots); Etkin & Reid print CD = 0.043" if key == "fc9"
                  else " (below the drag rise)")
               + ". At the reference the linear model does not depend on CD"),
        _entry("flight_path_deg", 0.0, T3, "gamma = 0"),
        "# the condition at which the dimensional derivatives of Tables IX-4 and IX-8 are reproduced",
        'anchor_condition = "cr2144_density"',
        "",
        f"[conditions.fc{fc}]",
        f"altitude_m = {_num(d['h_ft'] * FT, 7)}",
        f"speed_kt = {_num(speed_kt, 7)}",
        f"note = {_q(f'CR-2144 FC{fc} at the printed geometric altitude, ISA density')}",
        "",
        "[conditions.cr2144_density]",
        f"altitude_m = {h_cr:.1f}",
        f"speed_kt = {_num(speed_kt, 7)}",
        f"note = {_q(density_note)}",
        "",
        "[derivatives]",
        'angle_unit = "per_rad"',
        "# body-axis data, fixed in body axes: the default frame of axes = \"body\"",
        'axes = "body"',
        'frame = "body_fixed"',
        'longitudinal_rate_length = "chord/2"',
        'lateral_rate_length = "span/2"',
        "",
        "[derivatives.longitudinal]",
    ]
    for k in LONGITUDINAL:
        table, formula = _FORMULAS[k]
        note = formula.format(**t) + f". From {CR} Table {table} (body axes) {where}."
        if k == "CL_alphadot" and key == "fc9":
            note += _FC9_ZWDOT_FLAG
        out.append(_entry(k, o[k], f"derived from {CR} Table {table}", note, prec[k]))
    out += ["", "[derivatives.lateral]"]
    for k in LATERAL:
        if k in _ZEROS:
            out.append(_entry(k, 0.0, T8 if k != "CnT_beta" else "assumed", _ZEROS[k], 0.0))
            continue
        table, formula = _FORMULAS[k]
        note = formula.format(**t) + "."
        if k.startswith(("Cl_", "Cn_")):
            note += " " + _UNPRIMED.format(**t)
        note += f" {where[0].upper()}{where[1:]}."
        out.append(_entry(k, o[k], f"derived from {T8}", note, prec[k]))
    out += [
        "",
        "[propulsion]",
        "# constant thrust through the CG: the loader derives C_Tu = -2 C_Ts and C_mTu = 0",
        _entry("speed_exponent", 0.0, "assumed",
               "thrust constant with speed (turbofan at constant throttle). CR-2144's X_u*, Z_u*, M_u* lump thrust with "
               "the aerodynamics, so CD_u, CL_u, Cm_u are effective speed derivatives; at the reference any n gives "
               "the same linear model once CD_u is derived with the same n"),
        _entry("thrust_offset_m", 0.0, "assumed", "thrust line through the CG: Table IX-4 has no throttle derivatives "
               "here, and M_u* lumps any thrust moment (so at the reference the choice does not change the model)"),
        _entry("thrust_angle_deg", 0.0, "assumed", "thrust along x_b"),
        _entry("max_thrust_sl_N", 4 * 43500 * LBF_N, "assumed",
               "4 x 43,500 lbf (Pratt & Whitney JT9D-3A sea-level static rating): only bounds the trim envelope"),
        _entry("density_exponent", 0.7, "assumed", "typical turbofan lapse T ~ sigma^0.7; only bounds the trim envelope"),
        "",
        "[controls]",
        _entry("elevator_limit_deg", 20.0, "assumed", "not in the source"),
        _entry("aileron_limit_deg", 20.0, "assumed", "not in the source"),
        _entry("rudder_limit_deg", 25.0, "assumed", "not in the source"),
        "# CR-2144's signs: elevator trailing edge down positive (M_de < 0) and aileron positive right wing",
        "# down (L'_da > 0), as this project; rudder trailing edge left positive (N'_dr < 0, Y*_dr > 0)",
        'elevator_convention = "positive_nose_down"',
        'aileron_convention = "positive_right_wing_down"',
        'rudder_convention = "positive_nose_left"',
        "",
        "[flying_qualities]",
        _entry_string("class", "III", "MIL-F-8785C 1.3",
                      "Class III: large, heavy, low-to-medium maneuverability airplanes (heavy transport). The weight "
                      "default (above 100,000 lb) agrees."),
    ]
    return "\n".join(out) + "\n"


def _entry_string(key: str, value: str, source: str, note: str) -> str:
    return f"{key} = {{ value = {_q(value)}, source = {_q(source)}, note = {_q(note)} }}"


def main(argv: list[str]) -> int:
    if argv != ["--write"]:
        print("usage: python tests/cr2144.py --write   (rewrites linear/data/b747.toml and b747_fc3.toml)")
        return 2
    for key, path in DATA_FILES.items():
        path.write_text(data_file_text(key), encoding="utf-8")
        print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
