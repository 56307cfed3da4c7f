"""The published aircraft's conventions, shared by tests/linear/test_published_*.py: mode values
of a root, the input envelope of a mode or of a derivative (the spread the printed precision
of the data allows), the sources' reference state and body-axis dimensional derivatives."""

from __future__ import annotations

import dataclasses
import math
import sys
import tomllib
from pathlib import Path

from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT
from rq4verify.linear.determinacy import eigenvalue_sensitivities
from rq4verify.linear.model import dimensional_derivatives, trim_point_at
from rq4verify.linear.precision import printed_tolerance

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import cr2144  # noqa: E402  (tests/cr2144.py: the 747's printed values and their conversion)

M_PER_FT = 0.3048
SLUGFT3_KGM3 = cr2144.SLUGFT3_KGM3
#: Unit of each printed value in SI: ft -> m where a length is in the numerator or denominator.
FT_UNITS = {"M_u": 1 / M_PER_FT, "M_w": 1 / M_PER_FT, "M_wdot": 1 / M_PER_FT, "X_de": M_PER_FT,
            "Z_de": M_PER_FT}


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------
def mode_value(lam: complex, quantity: str) -> float:
    """wn [rad/s], zeta [-], inv_tau = -lambda [1/s] (real roots), re / im [1/s] of a root."""
    return {"wn": lambda: abs(lam), "zeta": lambda: -lam.real / abs(lam), "inv_tau": lambda: -lam.real,
            "re": lambda: lam.real, "im": lambda: abs(lam.imag)}[quantity]()


def _mode_value_shift(lam: complex, dlam: complex, quantity: str) -> float:
    """First-order change of :func:`mode_value` for an eigenvalue change ``dlam``."""
    dwn = (lam.conjugate() * dlam).real / abs(lam) if lam.imag else 0.0
    return {"wn": dwn, "zeta": (-dlam.real / abs(lam) + lam.real * dwn / abs(lam) ** 2) if lam.imag else 0.0,
            "inv_tau": -dlam.real, "re": dlam.real, "im": dlam.imag}[quantity]


def input_envelope(aircraft, condition, model, mode: str, quantity: str) -> float:
    """sum_C |d q/dC| h_C over the data file's derivatives (h_C: their precision)."""
    sens = eigenvalue_sensitivities(aircraft, condition, model=model)
    lam = getattr(model.modes, mode).eigenvalue
    return sum(abs(_mode_value_shift(lam, s.dlambda_dC, quantity)) * s.precision for s in sens.for_mode(mode))


def reference_state(aircraft, condition):
    """The data's reference state as the sources evaluate their derivatives: alpha = theta = alpha_ref,
    zero elevator, thrust = the printed drag (C_Ts = C_D/cos(alpha_ref + eps)), the printed C_L.

    Nelson's and CR-2144's dimensional derivatives and Nelson's matrices are written about this
    point; with the printed C_L it is not exactly level at ISA (Navion: W/(qS) = 0.406, not 0.41).
    """
    ref = aircraft.reference
    qS = condition.dynamic_pressure_Pa * aircraft.geometry.wing_area_m2
    thrust = qS * ref.CD / math.cos(ref.alpha_rad + aircraft.propulsion.thrust_angle_rad)
    return trim_point_at(aircraft, condition, ref.alpha_rad, ref.alpha_rad, 0.0, thrust)


def body_axis_derivatives(aircraft, trim) -> dict:
    """Dimensional derivatives in the sources' body-axis form (SI: 1/s, 1/(m s), m/s^2, 1/s^2).

    X, Z per unit mass and M per unit Iyy against body u, w (u = V cos alpha, w = V sin alpha:
    d/du = cos a d/dV - (sin a / V) d/dalpha, d/dw = sin a d/dV + (cos a / V) d/dalpha);
    X = T - D cos a + L sin a, Z = -D sin a - L cos a (wind -> body, thrust along x_b). Lateral:
    per unit Ix, Iz and m V (Y_v), body axes at the trim alpha, this project's control signs.
    """
    d = dimensional_derivatives(aircraft, trim).values
    ac = aircraft
    m, V, a = ac.mass.mass_kg, trim.condition.speed_mps, trim.alpha_rad
    ca, sa = math.cos(a), math.sin(a)
    qS = trim.condition.dynamic_pressure_Pa * ac.geometry.wing_area_m2
    L0, D0 = qS * trim.CL, qS * trim.CD
    X_V = d["T_V"] - d["D_V"] * ca + d["L_V"] * sa
    X_a = -d["D_alpha"] * ca + D0 * sa + d["L_alpha"] * sa + L0 * ca
    Z_V = -d["D_V"] * sa - d["L_V"] * ca
    Z_a = -d["D_alpha"] * sa - D0 * ca - d["L_alpha"] * ca + L0 * sa
    M_V, M_a = d["M_V"], d["M_alpha"]
    Iy, Ix, Iz = ac.mass.Iyy_kg_m2, ac.mass.Ixx_kg_m2, ac.mass.Izz_kg_m2
    out = {
        "X_u": (X_V * ca - X_a * sa / V) / m, "X_w": (X_V * sa + X_a * ca / V) / m,
        "Z_u": (Z_V * ca - Z_a * sa / V) / m, "Z_w": (Z_V * sa + Z_a * ca / V) / m,
        "M_u": (M_V * ca - M_a * sa / V) / Iy, "M_w": (M_V * sa + M_a * ca / V) / Iy,
        "M_q": d["M_q"] / Iy, "M_wdot": d["M_alphadot"] * ca / V / Iy,
        "X_de": (d["L_de"] * sa - d["D_de"] * ca) / m, "Z_de": -(d["L_de"] * ca + d["D_de"] * sa) / m,
        "M_de": d["M_de"] / Iy, "Y_v": d["Y_beta"] / (m * V), "Y_dr": d["Y_dr"] / (m * V),
    }
    for x in ("beta", "p", "r", "da", "dr"):
        out[f"L_{x}"] = d[f"Lr_{x}"] / Ix
        out[f"N_{x}"] = d[f"N_{x}"] / Iz
    Ixz = ac.mass.Ixz_kg_m2
    D = 1.0 - Ixz**2 / (Ix * Iz)
    for x in ("beta", "p", "r", "da", "dr"):   # CR-2144's primed derivatives (App. A)
        out[f"L'_{x}"] = (out[f"L_{x}"] + Ixz / Ix * out[f"N_{x}"]) / D
        out[f"N'_{x}"] = (out[f"N_{x}"] + Ixz / Iz * out[f"L_{x}"]) / D
    return out


def reference_precision(name: str) -> dict:
    """Half a unit of the printed C_L and C_D of a packaged data file's [reference]."""
    text = (Path(__file__).resolve().parents[2] / "linear" / PACKAGED_AIRCRAFT[name]).read_text()
    ref = tomllib.loads(text, parse_float=str)["reference"]
    return {k: printed_tolerance(ref[k]["value"] if isinstance(ref[k], dict) else ref[k]) for k in ("CL", "CD")}


def derivative_envelope(aircraft, condition, key: str) -> float:
    """sum_x |d D/dx| h_x of one :func:`body_axis_derivatives` entry at the reference state.

    x: every derivative of the data file and the printed reference C_L and C_D (Nelson's X_u,
    X_w, Z_u are written with C_L0 and C_D0; C_D0 = 0.05 is printed to +/-0.005).
    """
    base = body_axis_derivatives(aircraft, reference_state(aircraft, condition))[key]
    moved = [aircraft.with_derivatives({name: aircraft.derivative_value(name) + h})
             for name, h in aircraft.precision.items() if h > 0.0]
    for coefficient, h in reference_precision(aircraft.name).items():
        ref = dataclasses.replace(aircraft.reference, **{coefficient: getattr(aircraft.reference, coefficient) + h})
        moved.append(dataclasses.replace(aircraft, reference=ref))
    return sum(abs(body_axis_derivatives(m, reference_state(m, condition))[key] - base) for m in moved)


def table_text(rows) -> str:
    return "\n".join(f"{r[0]:<24} ours {r[1]:+.6g}  published {r[2]:+.6g}  |diff| {abs(r[1] - r[2]):.3g}"
                     f"  allowed {r[3]:.3g}" for r in rows)
