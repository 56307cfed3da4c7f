"""The data's envelope: the Mach, altitude and angle-of-attack ranges where the derivatives hold.

A derivative set is a first-order Taylor expansion of the aerodynamics about one flight
condition (``[reference]``). It says nothing about another Mach number (compressibility moves
every derivative), or about an angle of attack far from alpha_ref (the lift curve bends towards
stall). A data file may state its envelope (``[envelope]``, docs/data-file.md); what it does not
state has the defaults below, each with its reason:

* **Mach**: the range over which the Prandtl-Glauert factor 1/sqrt(1 - M^2), by which a
  subsonic lift slope and the derivatives with it scale (Anderson, *Fundamentals of
  Aerodynamics*, sec. 11.4), stays within :data:`DEFAULT_COMPRESSIBILITY_CHANGE` (10 %) of its
  value at the reference Mach. It is always below Mach 1 for subsonic data: Mach >= 1 is never
  in a default envelope (a supersonic reference uses sqrt(M^2 - 1) the same way, above Mach 1).
  RQ-4A (reference Mach 0.550): 0.373 ... 0.651; 747 FC9 (0.80): 0.745 ... 0.838.
* **Altitude**: the whole range the project models (:data:`~rq4verify.linear.flight_condition.ALTITUDE_RANGE_M`):
  dimensionless derivatives depend on altitude only through the Reynolds number, a weak effect,
  while the dimensional model follows the density (which it takes from the condition).
* **Angle of attack**: alpha_ref +/- :data:`DEFAULT_ALPHA_HALF_WIDTH_DEG` (8 deg): the linear part
  of a conventional wing's lift curve (stall onset 12-16 deg; the expansion's error grows with
  (alpha - alpha_ref)^2).

:meth:`Envelope.violations` names every limit a flown condition (and its trim alpha) crosses;
the single-condition commands refuse such a condition (exit 2) unless ``--outside-envelope``, and
then mark every output "outside the data's envelope".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import units
from .flight_condition import ALTITUDE_RANGE_M

__all__ = ["Envelope", "default_mach_range", "DEFAULT_COMPRESSIBILITY_CHANGE",
           "DEFAULT_ALPHA_HALF_WIDTH_DEG", "OUTSIDE_ENVELOPE", "OUTSIDE_ENVELOPE_OPTION"]

#: Largest relative change [-] of the Prandtl-Glauert factor from the reference Mach in a default
#: envelope (10 %: the size of the other model errors the checks allow, a few % to 10 %).
DEFAULT_COMPRESSIBILITY_CHANGE = 0.10
#: Half-width [deg] of a default angle-of-attack range about alpha_ref.
DEFAULT_ALPHA_HALF_WIDTH_DEG = 8.0
#: The words every output outside the envelope carries.
OUTSIDE_ENVELOPE = "outside the data's envelope"
#: The command-line option that allows a condition outside it.
OUTSIDE_ENVELOPE_OPTION = "--outside-envelope"


def _beta(mach: float) -> float:
    return math.sqrt(abs(1.0 - mach * mach))


def default_mach_range(mach_ref: float, change: float = DEFAULT_COMPRESSIBILITY_CHANGE) -> tuple:
    """(lo, hi) Mach where beta_ref/beta(M) stays within 1 +/- ``change`` (beta = sqrt(abs(1 - M^2))),
    on the reference's side of Mach 1 (subsonic data never reach 1)."""
    b = _beta(mach_ref)
    if mach_ref < 1.0:
        hi = math.sqrt(1.0 - (b / (1.0 + change)) ** 2)
        lo2 = 1.0 - (b / (1.0 - change)) ** 2
        return (math.sqrt(lo2) if lo2 > 0.0 else 0.0, hi)
    lo = math.sqrt(1.0 + (b / (1.0 + change)) ** 2)
    hi = math.sqrt(1.0 + (b / (1.0 - change)) ** 2)
    return (lo, hi)


@dataclass(frozen=True)
class Envelope:
    """Where the data's derivatives hold.

    Attributes
    ----------
    mach_range : tuple of float
        (lo, hi) Mach number [-] (ISA speed of sound at the geometric altitude).
    altitude_range_m : tuple of float
        (lo, hi) geometric altitude [m].
    alpha_range_rad : tuple of float
        (lo, hi) angle of attack [rad] of the trim.
    reasons : dict
        ``{"mach" | "altitude" | "alpha": text}``: "stated in the data file" or the default's rule.
    """

    mach_range: tuple
    altitude_range_m: tuple
    alpha_range_rad: tuple
    reasons: dict

    @classmethod
    def default(cls, mach_ref: float, alpha_ref_rad: float) -> "Envelope":
        """The default envelope of data taken at ``mach_ref`` and ``alpha_ref_rad`` (module doc)."""
        half = math.radians(DEFAULT_ALPHA_HALF_WIDTH_DEG)
        return cls(mach_range=default_mach_range(mach_ref), altitude_range_m=tuple(ALTITUDE_RANGE_M),
                   alpha_range_rad=(alpha_ref_rad - half, alpha_ref_rad + half),
                   reasons={"mach": f"default: the reference Mach {mach_ref:.3f} with the "
                                    f"Prandtl-Glauert factor within "
                                    f"{100 * DEFAULT_COMPRESSIBILITY_CHANGE:g} %",
                            "altitude": "default: the modelled range",
                            "alpha": f"default: alpha_ref +/- {DEFAULT_ALPHA_HALF_WIDTH_DEG:g} deg"})

    @property
    def alpha_range_deg(self) -> tuple:
        return tuple(math.degrees(a) for a in self.alpha_range_rad)

    def violations(self, altitude_m: float, speed_mps: float, alpha_rad: float | None = None) -> list[str]:
        """One text per limit the condition (and its trim ``alpha_rad``, if given) crosses, naming
        the value, the limit and where the limit comes from; empty inside."""
        out = []
        mach = speed_mps / units.isa_speed_of_sound_mps(altitude_m)
        checks = [("Mach", mach, self.mach_range, "{:.3f}", "mach"),
                  ("altitude", altitude_m, self.altitude_range_m, "{:.0f} m", "altitude")]
        if alpha_rad is not None:
            checks.append(("trim alpha", math.degrees(alpha_rad), self.alpha_range_deg, "{:.2f} deg",
                           "alpha"))
        for label, value, (lo, hi), fmt, key in checks:
            if lo - 1e-9 <= value <= hi + 1e-9:
                continue
            side, limit = ("above", hi) if value > hi else ("below", lo)
            out.append(f"{label} {fmt.format(value)} is {side} the data's envelope "
                       f"{fmt.format(lo)} .. {fmt.format(hi)} ({self.reasons[key]})")
        return out

    def to_dict(self) -> dict:
        return {"mach_range": list(self.mach_range), "altitude_range_m": list(self.altitude_range_m),
                "alpha_range_deg": list(self.alpha_range_deg), "reasons": dict(self.reasons)}
