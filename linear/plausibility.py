"""Physical plausibility bounds of an aircraft data file (``linear/data/plausibility.toml``).

The one place the bounds live, each with its reason in the table: the loader
(:func:`rq4verify.linear.aircraft_data.load_aircraft`) refuses a file that crosses one (exit 2
naming the field), and the audit (:func:`rq4verify.linear.audit.audit_aircraft`) reports the
same checks, plus the C_L and thrust of the trim at the flown condition, as error findings.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

__all__ = ["Plausibility", "plausibility", "radius_of_gyration_problems", "wing_loading_problem"]


@dataclass(frozen=True)
class Plausibility:
    """The bounds of ``plausibility.toml`` (units in the names; reasons in the file)."""

    roll_max_fraction_of_span: float
    max_length_in_spans: float
    pitch_max_fraction_of_length: float
    yaw_max_fraction_of_diagonal: float
    min_fraction_of_span: float
    min_wing_loading_kg_m2: float
    max_wing_loading_kg_m2: float
    max_trim_CL: float
    max_trim_thrust_over_weight: float


@lru_cache(maxsize=1)
def plausibility() -> Plausibility:
    """The packaged bounds, read once."""
    d = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/plausibility.toml")
                      .read_text(encoding="utf-8"))
    k, w, t = d["radius_of_gyration"], d["wing_loading"], d["trim"]
    return Plausibility(float(k["roll_max_fraction_of_span"]), float(k["max_length_in_spans"]),
                        float(k["pitch_max_fraction_of_length"]), float(k["yaw_max_fraction_of_diagonal"]),
                        float(k["min_fraction_of_span"]), float(w["min_kg_m2"]), float(w["max_kg_m2"]),
                        float(t["max_CL"]), float(t["max_thrust_over_weight"]))


def _length_m(span_m: float, length_m: float | None, p: Plausibility) -> tuple[float, str]:
    if length_m is not None:
        return length_m, f"length {length_m:.4g} m"
    return p.max_length_in_spans * span_m, (f"length at most {p.max_length_in_spans:g} spans "
                                            f"(no geometry.length_m)")


def radius_of_gyration_problems(mass_kg: float, inertias_kg_m2: dict, span_m: float,
                                length_m: float | None = None) -> list[tuple[str, str]]:
    """``[(field, message)]`` of the moments of inertia whose radius of gyration k = sqrt(I/m) is
    implausible against the span and length (``[radius_of_gyration]``); empty when all hold."""
    p = plausibility()
    length, length_text = _length_m(span_m, length_m, p)
    limits = {"Ixx_kg_m2": (p.roll_max_fraction_of_span * span_m, f"half the span {span_m:.4g} m"),
              "Iyy_kg_m2": (p.pitch_max_fraction_of_length * length, f"half the {length_text}"),
              "Izz_kg_m2": (p.yaw_max_fraction_of_diagonal * math.hypot(span_m, length),
                            f"half the diagonal of span and {length_text}")}
    out = []
    k_min = p.min_fraction_of_span * span_m
    for name, (k_max, what) in limits.items():
        k = math.sqrt(inertias_kg_m2[name] / mass_kg)
        if k > k_max:
            out.append((name, f"radius of gyration sqrt(I/m) = {k:.4g} m exceeds {what} ({k_max:.4g} m): "
                              f"no mass distribution of this size has it; check the unit (kg m^2) "
                              f"and the exponent"))
        elif k < k_min:
            out.append((name, f"radius of gyration sqrt(I/m) = {k:.4g} m is below "
                              f"{100 * p.min_fraction_of_span:g} % of the span ({k_min:.4g} m): "
                              f"orders of magnitude too small; check the unit (kg m^2) and the exponent"))
    return out


def wing_loading_problem(mass_kg: float, wing_area_m2: float) -> str:
    """Why m/S is implausible (``[wing_loading]``), or ""."""
    p = plausibility()
    ws = mass_kg / wing_area_m2
    if p.min_wing_loading_kg_m2 <= ws <= p.max_wing_loading_kg_m2:
        return ""
    return (f"wing loading m/S = {ws:.4g} kg/m^2 is outside {p.min_wing_loading_kg_m2:g} .. "
            f"{p.max_wing_loading_kg_m2:g} kg/m^2 (human-powered aircraft to the heaviest transports); "
            f"check mass_kg and geometry.wing_area_m2 (and their units)")
