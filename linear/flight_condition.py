"""Flight conditions: altitude, true airspeed, density, gravity."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from . import units
from .errors import InputError

#: Geometric altitudes [m] a condition may have (inclusive): where the ISA model and
#: JSBSim's atmosphere are used by this project.
ALTITUDE_RANGE_M = (-500.0, 30000.0)
#: True airspeeds [kt] a condition may have (exclusive at both ends).
SPEED_RANGE_KT = (0.0, 2000.0)


@dataclass(frozen=True)
class FlightCondition:
    """A steady, level flight condition.

    Parameters
    ----------
    altitude_m : float
        Geometric altitude [m] (ISA evaluated at the geopotential altitude).
    speed_mps : float
        True airspeed [m/s].
    density_kg_m3 : float
        Air density [kg/m^3]; the ISA value unless given explicitly.
    gravity_mps2 : float
        Gravitational acceleration [m/s^2] used by the linear model.
    name : str
        The data file's name of the condition (``mission``, ``sea_level``, ...), or ``custom``.
    density_is_isa : bool
        Whether the density is the ISA value at ``altitude_m``.
    outside_envelope : str
        Empty inside the data's envelope; otherwise the limits it crosses
        (:meth:`rq4verify.linear.envelope.Envelope.violations`), set when the user allowed it
        (``--outside-envelope``): every output then says "outside the data's envelope".
    """

    altitude_m: float
    speed_mps: float
    density_kg_m3: float
    gravity_mps2: float = units.G0_MPS2
    name: str = "custom"
    density_is_isa: bool = True
    outside_envelope: str = ""

    @classmethod
    def from_isa(cls, altitude_m: float, speed_kt: float, density_kg_m3: float | None = None,
                 name: str = "custom", gravity_mps2: float = units.G0_MPS2) -> "FlightCondition":
        """Condition at a geometric altitude [m] and true airspeed [kt].

        Parameters
        ----------
        altitude_m : float
            Geometric altitude [m], within :data:`ALTITUDE_RANGE_M`.
        speed_kt : float
            True airspeed [kt], within :data:`SPEED_RANGE_KT`.
        density_kg_m3 : float, optional
            Air density [kg/m^3]; default the ISA value at the geopotential altitude.
        name : str
            The condition's name in outputs.
        gravity_mps2 : float
            Gravitational acceleration [m/s^2] of the linear model.

        Returns
        -------
        FlightCondition
            The condition, ``density_is_isa`` True unless a density was given.

        Raises
        ------
        InputError
            A value that is not finite or is out of range (exit 2 on the command line).

        Examples
        --------
        >>> from rq4verify import FlightCondition
        >>> c = FlightCondition.from_isa(10000.0, 320.0)
        >>> round(c.density_kg_m3, 4), round(c.speed_mps, 2)
        (0.4135, 164.62)
        """
        for label, value in (("altitude_m", altitude_m), ("speed_kt", speed_kt)):
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(f"{label} must be a finite number, got {value!r}")
        (h_lo, h_hi), (v_lo, v_hi) = ALTITUDE_RANGE_M, SPEED_RANGE_KT
        if not h_lo <= altitude_m <= h_hi:
            raise InputError(f"altitude {altitude_m} m is outside {h_lo:g} .. {h_hi:g} m; give "
                             f"--altitude-m in that range")
        if not v_lo < speed_kt < v_hi:
            raise InputError(f"speed {speed_kt} kt must be positive and below {v_hi:g} kt")
        is_isa = density_kg_m3 is None
        if density_kg_m3 is None:
            density_kg_m3 = units.isa_density_kg_m3(altitude_m)
        elif not (math.isfinite(density_kg_m3) and 0.0 < density_kg_m3 < 2.0):
            raise InputError(f"density {density_kg_m3} kg/m^3 must be positive and below 2 kg/m^3")
        return cls(altitude_m=float(altitude_m), speed_mps=speed_kt * units.MPS_PER_KT,
                   density_kg_m3=float(density_kg_m3), gravity_mps2=gravity_mps2, name=name,
                   density_is_isa=is_isa)

    @property
    def label(self) -> str:
        """``"mission (10000 m, 320 kt TAS)"``: its name as the data file defines it and where it
        flies, with ``"; outside the data's envelope: ..."`` when it is."""
        text = f"{self.name} ({self.altitude_m:.0f} m, {self.speed_kt:.0f} kt TAS)"
        return text + (f"; outside the data's envelope: {self.outside_envelope}"
                       if self.outside_envelope else "")

    @classmethod
    def named(cls, aircraft, name: str) -> "FlightCondition":
        """A named condition of the data file (``mission``, ``seed``, ...) with ISA density.

        Parameters
        ----------
        aircraft : AircraftData
            The data file that names the condition.
        name : str
            A ``[conditions.NAME]`` of it, or ``"reference"``.

        Returns
        -------
        FlightCondition
            At the condition's altitude and speed, ISA density, its gravity if it states one.
        """
        c = aircraft.condition(name)
        gravity = getattr(c, "gravity_mps2", None)
        return cls.from_isa(c.altitude_m, c.speed_kt, name=name,
                            gravity_mps2=units.G0_MPS2 if gravity is None else gravity)

    @property
    def speed_kt(self) -> float:
        """True airspeed [kt]."""
        return self.speed_mps * units.KT_PER_MPS

    @property
    def dynamic_pressure_Pa(self) -> float:
        """q = rho V^2 / 2 [Pa]."""
        return 0.5 * self.density_kg_m3 * self.speed_mps**2

    @property
    def mach(self) -> float:
        """Mach number [-] with the ISA speed of sound at the altitude."""
        return self.speed_mps / units.isa_speed_of_sound_mps(self.altitude_m)

    def to_dict(self) -> dict:
        """The condition as plain data.

        Returns
        -------
        dict
            The fields, and ``speed_kt``, ``dynamic_pressure_Pa`` and ``mach``.
        """
        d = dataclasses.asdict(self)
        d["speed_kt"] = self.speed_kt
        d["dynamic_pressure_Pa"] = self.dynamic_pressure_Pa
        d["mach"] = self.mach
        return d
