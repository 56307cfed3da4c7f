"""Unit conversions and the ISA atmosphere: the one place where units change.

Everything inside the project is SI with angles in radians. Conversions to
JSBSim's British units (ft, slug, lbf) and to presentation units (deg, kt,
dB) happen only through the constants and functions of this module.

All factors are exact by definition (international foot and pound, 1959),
not JSBSim's rounded ones (JSBSim uses KG*M2 -> SLUG*FT2 = 1.35594 where the
exact value is 1/1.3558179...; convert yourself where precision matters).
Every factor is written out from its definition, with the standard library only:
importing :mod:`scipy.constants` cost 0.09-0.18 s of every command's start-up (a sixth
of the 6 x 6 sweep's serial import time) for four numbers. The written-out knot,
standard gravity, pound-force and degree are the same doubles as scipy's (tested in
``tests/linear/test_units.py``); the foot, the pound and the horsepower are the definitions,
where scipy derives them (12 inch, 7000 grain, 550 ft lbf/s) and lands one unit of the
last digit away (``scipy.constants.foot`` = 0.30479999999999996).
"""

from __future__ import annotations

import math

import numpy as np

# --- exact definitions --------------------------------------------------------
M_PER_FT = 0.3048                            # international foot, exact
FT_PER_M = 1.0 / M_PER_FT
MPS_PER_KT = 1852.0 / 3600.0                # international knot, 1852 m / 3600 s, exact
KT_PER_MPS = 1.0 / MPS_PER_KT
LB_PER_KG = 1.0 / 0.45359237                 # avoirdupois pound, exact
G0_MPS2 = 9.80665                            # standard gravity [m/s^2], exact (CGPM 1901)
SLUG_PER_KG = 1.0 / (0.45359237 * G0_MPS2 / M_PER_FT)   # 1 slug = 14.5939 kg
LBF_PER_N = 1.0 / (0.45359237 * G0_MPS2)     # 1 lbf = 0.45359237 kg x g0 = 4.44822 N
SLUGFT2_PER_KGM2 = SLUG_PER_KG * FT_PER_M**2  # 1 kg m^2 = 0.737562 slug ft^2
SQFT_PER_M2 = FT_PER_M**2
PSF_PER_PA = LBF_PER_N / SQFT_PER_M2
KGM3_PER_SLUGFT3 = 1.0 / (SLUG_PER_KG * FT_PER_M**-3)
RAD_PER_DEG = math.pi / 180.0                # pi / 180
DEG_PER_RAD = 1.0 / RAD_PER_DEG              # 180 / pi
W_PER_HP = 745.69987158227022                # mechanical horsepower [W]


def deg(x_rad):
    """Radians -> degrees (scalar or array)."""
    return np.degrees(x_rad) if isinstance(x_rad, np.ndarray) else math.degrees(x_rad)


def rad(x_deg):
    """Degrees -> radians (scalar or array)."""
    return np.radians(x_deg) if isinstance(x_deg, np.ndarray) else math.radians(x_deg)


def db(magnitude):
    """Magnitude [-] -> decibels [dB] (20 log10)."""
    return 20.0 * np.log10(magnitude)


# --- ISA 1976 ---------------------------------------------------------------
#: Earth radius used to convert geometric to geopotential altitude [m]
#: (US Standard Atmosphere 1976, also JSBSim's FGStandardAtmosphere).
EARTH_RADIUS_GEOPOTENTIAL_M = 6356766.0
R_AIR_J_KG_K = 287.05287                      # specific gas constant of air [J/(kg K)]
GAMMA_AIR = 1.4
_ISA_LAYERS = (  # base geopotential altitude [m], base temperature [K], lapse [K/m]
    (0.0, 288.15, -0.0065),
    (11000.0, 216.65, 0.0),
    (20000.0, 216.65, 0.001),
    (32000.0, 228.65, 0.0028),
    (47000.0, 270.65, 0.0),
    (51000.0, 270.65, -0.0028),
    (71000.0, 214.65, -0.002),
)
_P0_PA = 101325.0


def geopotential_altitude_m(altitude_geometric_m: float) -> float:
    """Geometric altitude [m] -> geopotential altitude [m] (r0 = 6 356 766 m)."""
    r0 = EARTH_RADIUS_GEOPOTENTIAL_M
    return r0 * altitude_geometric_m / (r0 + altitude_geometric_m)


def isa(altitude_geometric_m: float, geopotential: bool = False) -> tuple[float, float, float]:
    """ISA temperature [K], pressure [Pa] and density [kg/m^3] at a geometric altitude.

    The altitude is *geometric* and is converted to geopotential before the
    layer formulas are applied, as JSBSim 1.3 does: rho(10 000 m) = 0.413510
    kg/m^3 here, 0.4135122 in JSBSim (4.6e-6 higher: its gas constant and unit
    factors are rounded differently; comparisons carry JSBSim's own density).
    With ``geopotential=True`` the altitude is taken as geopotential already,
    as printed standard-atmosphere tables are (rho(10,000 ft) = 0.904637 kg/m^3
    instead of 0.904773). Valid from -5 km to 84 km.
    """
    h = altitude_geometric_m if geopotential else geopotential_altitude_m(altitude_geometric_m)
    if not -5000.0 <= h <= 84000.0:
        raise ValueError(f"altitude {altitude_geometric_m} m is outside the ISA range (-5 km .. 84 km)")
    p = _P0_PA
    for i, (hb, tb, lapse) in enumerate(_ISA_LAYERS):
        top = _ISA_LAYERS[i + 1][0] if i + 1 < len(_ISA_LAYERS) else math.inf
        dh = min(h, top) - hb          # climb inside this layer (negative below 0 m)
        t = tb + lapse * dh
        if lapse == 0.0:
            p *= math.exp(-G0_MPS2 * dh / (R_AIR_J_KG_K * tb))
        else:
            p *= (t / tb) ** (-G0_MPS2 / (R_AIR_J_KG_K * lapse))
        if h <= top:
            break
    rho = p / (R_AIR_J_KG_K * t)
    return t, p, rho


def isa_density_kg_m3(altitude_geometric_m: float, geopotential: bool = False) -> float:
    """ISA density [kg/m^3] at a geometric (or, if asked, geopotential) altitude [m]."""
    return isa(altitude_geometric_m, geopotential)[2]


def isa_speed_of_sound_mps(altitude_geometric_m: float) -> float:
    """ISA speed of sound [m/s] at a geometric altitude [m]."""
    return math.sqrt(GAMMA_AIR * R_AIR_J_KG_K * isa(altitude_geometric_m)[0])


def isa_density_gradient_per_m(altitude_geometric_m: float, step_m: float = 1.0) -> float:
    """Relative ISA density gradient sigma = (1/rho) d(rho)/dh [1/m] (geometric h)."""
    up = isa_density_kg_m3(altitude_geometric_m + step_m)
    down = isa_density_kg_m3(altitude_geometric_m - step_m)
    return (up - down) / (2.0 * step_m) / isa_density_kg_m3(altitude_geometric_m)


def isa_altitude_for_density_m(density_kg_m3: float) -> float:
    """Geometric altitude [m] at which the ISA density equals ``density_kg_m3``."""
    from scipy.optimize import brentq

    if not isa_density_kg_m3(80000.0) < density_kg_m3 < isa_density_kg_m3(-4900.0):
        raise ValueError(f"density {density_kg_m3} kg/m^3 is outside the ISA range")
    return brentq(lambda h: isa_density_kg_m3(h) - density_kg_m3, -4900.0, 80000.0, xtol=1e-6)
