"""Aircraft data file: schema, loader and validation.

A data file is TOML (schema version 1, documented in ``docs/data-file.md``,
linked from README.md, section "Aircraft data file"). Each numeric entry is either a bare number or an
inline table ``{value = ..., source = "...", note = "..."}``; the loader keeps
``source``/``note`` as :class:`Provenance`. The embedded default is the RQ-4A
(``linear/data/rq4a.toml``), loaded with :func:`default_aircraft`.

Internally every value is SI with angles in radians, derivatives per radian,
control derivatives in this project's sign conventions, inertias in body axes
with ``Ixz_kg_m2`` as +integral(x z dm) (see :mod:`rq4verify.linear.conventions`),
whatever the file's stated conventions. The lateral derivatives stay in the
axes the file gives them in (``derivative_axes``, at alpha_ref);
:mod:`rq4verify.linear.aero` rotates them as the ``derivative_frame`` says.
The printed precision of every derivative (half a unit of its last printed
digit, or the file's ``precision``) is kept in ``AircraftData.precision``.

Bad files raise :class:`DataFileError` (a ``ValueError``) whose message names
the offending field and says how to fix it.
"""

from __future__ import annotations

import dataclasses
import difflib
import errno
import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Mapping

import numpy as np

from rq4verify._names import SAFE_NAME_RULE, name_problem
from rq4verify._text import text_problem

from . import units
from .axes import stability_to_body_inertia
from .conventions import CONTROL_CONVENTIONS, DERIVATIVE_FRAMES
from .envelope import Envelope
from .errors import DataFileError
from .flight_condition import ALTITUDE_RANGE_M, SPEED_RANGE_KT
from .precision import printed_tolerance

SCHEMA_VERSION = 1
#: Bounds of reference and condition true airspeeds [kt]: the upper one as
#: FlightCondition; below 1 kt no aircraft flies (and q S underflows).
MIN_SPEED_KT, MAX_SPEED_KT = 1.0, SPEED_RANGE_KT[1]
#: Largest plausible magnitude of a dimensionless derivative [1/rad]; larger
#: values are almost always a unit error (e.g. per-degree values times 57.3).
MAX_DERIVATIVE_PER_RAD = 1000.0
#: Plausible range of the thrust speed exponent n in T ~ V^n [-]: from a
#: fixed-pitch propeller at constant power (n = -1) with margin, to a ramjet.
SPEED_EXPONENT_RANGE = (-3.0, 3.0)
#: Plausible range of the thrust density exponent in T ~ (rho/rho_SL)^x [-].
DENSITY_EXPONENT_RANGE = (0.0, 2.0)
#: Largest thrust-line inclination to x_b [deg].
MAX_THRUST_ANGLE_DEG = 30.0


@dataclass(frozen=True)
class Provenance:
    """Where a value comes from, and how it was resolved if it was corrected."""

    source: str = ""
    note: str = ""

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Geometry:
    """Reference geometry. Units in the field names."""

    wing_area_m2: float
    chord_m: float
    span_m: float
    #: Overall length [m] (optional; bounds the pitch and yaw radii of gyration, plausibility.toml).
    length_m: float | None = None


@dataclass(frozen=True)
class MassProperties:
    """Mass and body-axis inertia; ``Ixz_kg_m2`` is +integral(x z dm).

    ``file_axes`` records the axes the file gave the inertias in (``"body"``, or
    ``"stability"``: rotated to body axes by alpha_ref at load).
    """

    mass_kg: float
    Ixx_kg_m2: float
    Iyy_kg_m2: float
    Izz_kg_m2: float
    Ixz_kg_m2: float
    file_axes: str = "body"

    def inertia_tensor_kg_m2(self) -> np.ndarray:
        """Body-axis inertia tensor [kg m^2] (off-diagonal = -integral(x z dm))."""
        return np.array([
            [self.Ixx_kg_m2, 0.0, -self.Ixz_kg_m2],
            [0.0, self.Iyy_kg_m2, 0.0],
            [-self.Ixz_kg_m2, 0.0, self.Izz_kg_m2],
        ])


@dataclass(frozen=True)
class ReferenceCondition:
    """Flight condition at which the derivatives were taken (as stated in the file)."""

    altitude_m: float
    speed_mps: float
    alpha_rad: float
    CL: float
    CD: float
    flight_path_rad: float
    #: Named condition at which the force model is anchored so that level
    #: flight holds exactly at alpha_ref (CL_ref = W/(q S) there); None: CL as given.
    anchor_condition: str | None = None

    @property
    def speed_kt(self) -> float:
        return self.speed_mps * units.KT_PER_MPS


@dataclass(frozen=True)
class NamedCondition:
    """A named flight condition of the data file (e.g. ``mission``, ``seed``)."""

    name: str
    altitude_m: float
    speed_mps: float
    note: str = ""
    #: Gravity of the condition [m/s^2] from ``gravity_mps2`` (None: standard gravity): a file
    #: extracted from a simulation on a rotating Earth gives the specific force its level flight
    #: balances (gravitation less the centrifugal term), so the analytic trim is the simulator's.
    gravity_mps2: float | None = None

    @property
    def speed_kt(self) -> float:
        return self.speed_mps * units.KT_PER_MPS


@dataclass(frozen=True)
class LongitudinalDerivatives:
    """Dimensionless longitudinal derivatives [1/rad], reference stability axes.

    ``*_u`` are with respect to u_hat = dV/V_ref; ``*_q`` and ``*_alphadot``
    with respect to q c/(2V) and alpha_dot c/(2V). ``CT_u``/``CmT_u`` are the
    thrust parts, the others aerodynamic.
    """

    CD_u: float
    CD_alpha: float
    CT_u: float
    CL_u: float
    CL_alpha: float
    CL_alphadot: float
    CL_q: float
    Cm_u: float
    Cm_alpha: float
    Cm_alphadot: float
    Cm_q: float
    CmT_u: float
    CD_de: float
    CL_de: float
    Cm_de: float


@dataclass(frozen=True)
class LateralDerivatives:
    """Dimensionless lateral-directional derivatives [1/rad].

    ``*_p`` and ``*_r`` are with respect to p b/(2V) and r b/(2V). In the axes
    of ``AircraftData.derivative_axes`` (stability or body axes at alpha_ref);
    :func:`rq4verify.linear.aero.body_lateral_derivatives` gives the body-axis
    set the model uses at a trim.
    """

    CY_beta: float
    CY_p: float
    CY_r: float
    Cl_beta: float
    Cl_p: float
    Cl_r: float
    Cn_beta: float
    Cn_p: float
    Cn_r: float
    CnT_beta: float
    Cl_da: float
    Cl_dr: float
    CY_da: float
    CY_dr: float
    Cn_da: float
    Cn_dr: float


@dataclass(frozen=True)
class Propulsion:
    """Thrust law T = T_cmd (V/V_ref)^speed_exponent (rho/rho_SL)^density_exponent.

    The thrust acts along a line inclined ``thrust_angle_rad`` to x_b (positive
    nose up) passing ``thrust_offset_m`` above the CG (positive above: a
    nose-down moment for positive thrust).
    """

    speed_exponent: float
    thrust_offset_m: float
    thrust_angle_rad: float
    max_thrust_sl_N: float
    density_exponent: float
    #: Which of speed_exponent, thrust_offset_m were derived from CT_u, CmT_u.
    derived: tuple[str, ...] = ()
    #: dT/d(throttle) at the reference condition [N per unit of normalized throttle], from
    #: ``[propulsion] thrust_per_throttle_N``; None: the linear law's max_thrust_sl_N lapsed to
    #: the reference (:func:`rq4verify.linear.aero.thrust_per_throttle_N`).
    thrust_per_throttle_ref_N: float | None = None


@dataclass(frozen=True)
class Controls:
    """Surface deflection limits [rad] (symmetric), the file's sign conventions and the
    optional actuator time constant [s].

    The ``*_convention`` fields record what the file stated
    (:data:`rq4verify.linear.conventions.CONTROL_CONVENTIONS`); the control
    derivatives are already flipped to this project's convention.
    ``actuator_time_constant_s``: first-order lag of every surface actuator, from
    ``[controls] actuator_time_constant_s``; None when the file gives none (the SAS
    design then states its default, :mod:`rq4verify.linear.sas`).
    """

    elevator_limit_rad: float
    aileron_limit_rad: float
    rudder_limit_rad: float
    elevator_convention: str = CONTROL_CONVENTIONS["elevator"][0]
    aileron_convention: str = CONTROL_CONVENTIONS["aileron"][0]
    rudder_convention: str = CONTROL_CONVENTIONS["rudder"][0]
    actuator_time_constant_s: float | None = None


@dataclass(frozen=True)
class AircraftData:
    """A validated aircraft data file, in SI units and radians.

    Made by :func:`load_aircraft` (or :func:`parse_aircraft`); each field is one table of the
    file (:doc:`/data-file`).

    Parameters
    ----------
    name : str
        The aircraft's safe name (``[aircraft] name``), used in file and folder names.
    title : str
        Its human-readable title.
    geometry : Geometry
        Wing area [m^2], mean chord [m], span [m] and the optional length [m].
    mass : MassProperties
        Mass [kg] and body-axis inertias [kg m^2] (Ixz = +integral(x z dm)).
    reference : ReferenceCondition
        The condition the derivatives were taken at: altitude [m], speed [m/s], alpha_ref
        [rad], C_L, C_D.
    conditions : mapping of str to NamedCondition
        The ``[conditions.NAME]`` tables (altitude [m], true airspeed [m/s]).
    longitudinal : LongitudinalDerivatives
        The longitudinal derivatives [1/rad; rates hatted, c/2V].
    lateral : LateralDerivatives
        The lateral-directional derivatives [1/rad; rates hatted, b/2V].
    propulsion : Propulsion
        The thrust law: speed and density exponents, offset [m], thrust angle [rad], maximum
        sea-level thrust [N].
    controls : Controls
        Surface limits [rad], the source's sign conventions, the actuator lag [s].
    provenance : mapping of str to Provenance
        Where each value comes from (source, table, page), keyed by dotted field name.
    source_path : str
        The file it was read from ('' when built from a dict).
    derivative_axes : {"stability", "body"}
        Axes of the lateral derivatives at alpha_ref, as given in the file.
    derivative_frame : {"stability", "body_fixed"}
        Where the lateral moment derivatives live away from alpha_ref
        (:mod:`rq4verify.linear.conventions`, "The derivative frame"): from the
        file's ``[derivatives] frame``, default ``"stability"`` for
        stability-axis data and ``"body_fixed"`` for body-axis data; commands
        override it with ``--derivative-frame`` (``dataclasses.replace``).
    precision : mapping
        Half-width of every derivative's printed precision [1/rad, internal
        units], keyed by its dotted field name
        (``"derivatives.lateral.Cn_beta"``): half a unit of the last printed
        digit of the file's text, or the value table's ``precision``.
    flying_qualities_class : str or None
        MIL-F-8785C airplane Class from ``[flying_qualities] class`` (one of
        :data:`FLYING_QUALITIES_CLASSES`), or None: then
        :mod:`rq4verify.linear.flying_qualities` takes a default from the weight.
    extraction : mapping
        The optional ``[extraction]`` table as read (informational: where derivatives
        extracted from a JSBSim model come from, ``rq4-verify derive``).
    envelope : Envelope or None
        Where the derivatives hold (``[envelope]``, else the defaults of
        :mod:`rq4verify.linear.envelope`); None only for an AircraftData built by hand.
    """

    name: str
    title: str
    geometry: Geometry
    mass: MassProperties
    reference: ReferenceCondition
    conditions: Mapping[str, NamedCondition]
    longitudinal: LongitudinalDerivatives
    lateral: LateralDerivatives
    propulsion: Propulsion
    controls: Controls
    provenance: Mapping[str, Provenance] = field(default_factory=dict)
    source_path: str = ""
    derivative_axes: str = "body"
    derivative_frame: str = "body_fixed"
    precision: Mapping[str, float] = field(default_factory=dict)
    #: MIL-F-8785C airplane Class from ``[flying_qualities] class`` (one of
    #: :data:`FLYING_QUALITIES_CLASSES`), or None: then
    #: :mod:`rq4verify.linear.flying_qualities` takes a default from the weight.
    flying_qualities_class: str | None = None
    #: The optional ``[extraction]`` table as read (informational: where derivatives extracted
    #: from a JSBSim model come from, ``rq4-verify derive``; nothing in the analytic chain reads it).
    extraction: Mapping = field(default_factory=dict)
    #: Where the derivatives hold (``[envelope]``, else the defaults of
    #: :mod:`rq4verify.linear.envelope`); None only for an AircraftData built by hand.
    envelope: Envelope | None = None

    @property
    def reference_mach(self) -> float:
        """Mach number [-] of the ``[reference]`` condition (ISA speed of sound)."""
        return self.reference.speed_mps / units.isa_speed_of_sound_mps(self.reference.altitude_m)

    @property
    def data_envelope(self) -> Envelope:
        """:attr:`envelope`, or the default one of the reference (:meth:`Envelope.default`)."""
        return self.envelope or Envelope.default(self.reference_mach, self.reference.alpha_rad)

    @property
    def default_condition(self) -> str:
        """The name of the data file's own reference condition: the first ``[conditions.NAME]``
        flying at the ``[reference]`` altitude and speed (the RQ-4A's ``mission``, the Navion's
        ``sea_level``), else ``"reference"``. Every command's default ``--condition``."""
        ref = self.reference
        for name, c in self.conditions.items():
            if (name != "reference" and abs(c.altitude_m - ref.altitude_m) <= 1e-6
                    and abs(c.speed_mps - ref.speed_mps) <= 1e-9 * max(1.0, ref.speed_mps)):
                return name
        return "reference"

    def condition(self, name: str) -> NamedCondition:
        """The named condition ``name``.

        Parameters
        ----------
        name : str
            A key of :attr:`conditions` (``"mission"``, ``"seed"``, ``"reference"``).

        Returns
        -------
        NamedCondition
            Its altitude [m] and true airspeed [m/s].

        Raises
        ------
        DataFileError
            No such condition; the message lists the known ones.
        """
        try:
            return self.conditions[name]
        except KeyError:
            known = ", ".join(sorted(self.conditions)) or "none"
            raise DataFileError(f"no condition named '{name}' (known: {known}); add a "
                                f"[conditions.{name}] table with altitude_m and speed_kt",
                                field_name=f"conditions.{name}", path=self.source_path) from None

    def to_dict(self) -> dict:
        """The aircraft as plain JSON-ready data.

        Returns
        -------
        dict
            Every field, nested tables as dicts, the envelope resolved (:attr:`data_envelope`).
        """
        out = dataclasses.asdict(self)
        out["provenance"] = {k: v.to_dict() for k, v in self.provenance.items()}
        out["conditions"] = {k: dataclasses.asdict(v) for k, v in self.conditions.items()}
        out["precision"] = dict(self.precision)
        out["envelope"] = self.data_envelope.to_dict()
        return out

    def with_derivatives(self, changes: Mapping[str, float]) -> "AircraftData":
        """This aircraft with some derivatives replaced (internal units, per rad).

        A thrust law derived from CT_u or CmT_u (``propulsion.derived``) is
        derived again, as the loader would from a file with those values.

        Parameters
        ----------
        changes : mapping of str to float
            Dotted names (``"derivatives.lateral.Cn_beta"``, as in :attr:`precision`) or bare
            field names (``"Cn_beta"``) to new values [1/rad, internal units].

        Returns
        -------
        AircraftData
            A new aircraft; this one is unchanged.

        Raises
        ------
        KeyError
            A name that is no derivative.
        """
        # shallow copies of the two flat tables (dataclasses.asdict deep-copies: 5x slower,
        # and a Monte Carlo calls this once per draw)
        lon = {f.name: getattr(self.longitudinal, f.name) for f in dataclasses.fields(self.longitudinal)}
        lat = {f.name: getattr(self.lateral, f.name) for f in dataclasses.fields(self.lateral)}
        for key, value in changes.items():
            name = key.rsplit(".", 1)[-1]
            if name in lon:
                lon[name] = float(value)
            elif name in lat:
                lat[name] = float(value)
            else:
                raise KeyError(f"no derivative named {key!r}")
        prop = self.propulsion
        if prop.derived:
            law = thrust_law(self.reference, self.geometry, prop.thrust_angle_rad,
                             None if "speed_exponent" in prop.derived else prop.speed_exponent,
                             None if "thrust_offset_m" in prop.derived else prop.thrust_offset_m,
                             lon["CT_u"], lon["CmT_u"])
            prop = dataclasses.replace(prop, speed_exponent=law.speed_exponent,
                                       thrust_offset_m=law.thrust_offset_m)
        return dataclasses.replace(self, longitudinal=LongitudinalDerivatives(**lon),
                                   lateral=LateralDerivatives(**lat), propulsion=prop)

    def derivative_value(self, key: str) -> float:
        """A derivative by dotted or bare name.

        Parameters
        ----------
        key : str
            ``"derivatives.lateral.Cn_beta"`` or ``"Cn_beta"``.

        Returns
        -------
        float
            Its value [1/rad, internal units].
        """
        name = key.rsplit(".", 1)[-1]
        for group in (self.longitudinal, self.lateral):
            if hasattr(group, name):
                return float(getattr(group, name))
        raise KeyError(f"no derivative named {key!r}")

    def derivative_keys(self) -> tuple[str, ...]:
        """Dotted names of every derivative, in data-file order (longitudinal, then lateral).

        Returns
        -------
        tuple of str
            ``("derivatives.longitudinal.CL_alpha", ...)``.
        """
        return (tuple(f"derivatives.longitudinal.{f.name}" for f in dataclasses.fields(self.longitudinal))
                + tuple(f"derivatives.lateral.{f.name}" for f in dataclasses.fields(self.lateral)))

    def parameter_value(self, key: str) -> float:
        """A model parameter by dotted name: a derivative, a mass property or a reference coefficient.

        ``"mass.mass_kg"``, ``"mass.Ixx_kg_m2"`` ... (body axes, SI; Ixz = +integral(x z dm)),
        ``"reference.CL"`` (the force model's C_L at alpha_ref: with
        ``reference.anchor_condition`` the anchored value, not the printed one),
        ``"reference.CD"``, or a derivative (dotted or bare, :meth:`derivative_value`).

        Parameters
        ----------
        key : str
            The parameter's dotted name.

        Returns
        -------
        float
            Its value (SI; derivatives per rad).
        """
        group, _, name = key.rpartition(".")
        if group == "mass":
            _check_parameter(name, MASS_PARAMETERS, key)
            return float(getattr(self.mass, name))
        if group == "reference":
            _check_parameter(name, REFERENCE_PARAMETERS, key)
            if name == "CL":
                return float(anchored_CL(self))
            return float(getattr(self.reference, name))
        return self.derivative_value(key)

    def with_parameters(self, changes: Mapping[str, float]) -> "AircraftData":
        """This aircraft with some parameters (:meth:`parameter_value` keys) replaced.

        Derivatives as :meth:`with_derivatives` (a derived thrust law is derived
        again, also when ``reference.CD`` changes). Changing a mass property or a
        reference coefficient holds the aerodynamics: an anchored reference C_L
        (``reference.anchor_condition``, C_L = W/(q S) at that condition) is
        first fixed at its anchored value, so that a heavier aircraft trims at a
        higher alpha instead of carrying a larger C_L at alpha_ref.

        Parameters
        ----------
        changes : mapping of str to float
            :meth:`parameter_value` keys to new values (SI; derivatives per rad).

        Returns
        -------
        AircraftData
            A new aircraft; this one is unchanged.
        """
        derivatives, mass, reference = {}, {}, {}
        for key, value in changes.items():
            group, _, name = key.rpartition(".")
            if group == "mass":
                _check_parameter(name, MASS_PARAMETERS, key)
                mass[name] = float(value)
            elif group == "reference":
                _check_parameter(name, REFERENCE_PARAMETERS, key)
                reference[name] = float(value)
            else:
                derivatives[key] = value
        aircraft = self
        if mass or reference:
            ref = self.reference
            if ref.anchor_condition is not None:
                ref = dataclasses.replace(ref, CL=self.parameter_value("reference.CL"),
                                          anchor_condition=None)
            aircraft = dataclasses.replace(self, mass=dataclasses.replace(self.mass, **mass),
                                           reference=dataclasses.replace(ref, **reference))
        return aircraft.with_derivatives(derivatives)

    def with_derivative_frame(self, frame: str | None) -> "AircraftData":
        """This aircraft with ``derivative_frame`` replaced.

        Parameters
        ----------
        frame : {"stability", "body_fixed"} or None
            The new frame (:mod:`rq4verify.linear.conventions`); None keeps this one.

        Returns
        -------
        AircraftData
            This aircraft when the frame does not change, else a copy with the new frame.

        Raises
        ------
        InputError
            ``frame`` is not one of :data:`~rq4verify.linear.conventions.DERIVATIVE_FRAMES`.
        """
        if frame is None or frame == self.derivative_frame:
            return self
        if frame not in DERIVATIVE_FRAMES:
            from .errors import InputError
            raise InputError(f"derivative frame must be one of {', '.join(DERIVATIVE_FRAMES)}, "
                             f"got {frame!r}")
        return dataclasses.replace(self, derivative_frame=frame)


#: Mass properties :meth:`AircraftData.parameter_value` knows (``mass.<name>``; body axes, SI).
MASS_PARAMETERS = ("mass_kg", "Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2", "Ixz_kg_m2")
#: Reference coefficients it knows (``reference.<name>``): C_L and C_D at alpha_ref [-].
REFERENCE_PARAMETERS = ("CL", "CD")


def _check_parameter(name: str, known: tuple[str, ...], key: str) -> None:
    if name not in known:
        raise KeyError(f"no parameter named {key!r}")


# --- schema --------------------------------------------------------------------
# (section, key) -> (kind, rule). kind: "number" | "string" | "number_or_derived".
_POSITIVE = "positive"
_FINITE = "finite"

_GEOMETRY = {"wing_area_m2": _POSITIVE, "chord_m": _POSITIVE, "span_m": _POSITIVE}
_MASS = {"mass_kg": _POSITIVE, "Ixx_kg_m2": _POSITIVE, "Iyy_kg_m2": _POSITIVE,
         "Izz_kg_m2": _POSITIVE, "Ixz_kg_m2": _FINITE}
_REFERENCE = {"altitude_m": _FINITE, "speed_kt": _POSITIVE, "alpha_deg": _FINITE,
              "CL": _FINITE, "CD": _POSITIVE, "flight_path_deg": _FINITE}
_LON = tuple(f.name for f in dataclasses.fields(LongitudinalDerivatives))
_LAT = tuple(f.name for f in dataclasses.fields(LateralDerivatives))
#: Thrust derivatives that may be omitted when the thrust law is given numerically.
_THRUST_DERIVATIVES = {"CT_u": "speed_exponent", "CmT_u": "thrust_offset_m"}
_PROPULSION = {"speed_exponent": "derived_ok", "thrust_offset_m": "derived_ok",
               "thrust_angle_deg": _FINITE, "max_thrust_sl_N": _POSITIVE,
               "density_exponent": _FINITE}
_CONTROLS = {"elevator_limit_deg": _POSITIVE, "aileron_limit_deg": _POSITIVE,
             "rudder_limit_deg": _POSITIVE}
#: Control derivatives of each surface (their signs follow the surface's convention).
_CONTROL_DERIVATIVES = {"elevator": ("CD_de", "CL_de", "Cm_de"),
                        "aileron": ("Cl_da", "CY_da", "Cn_da"),
                        "rudder": ("Cl_dr", "CY_dr", "Cn_dr")}
#: The free-text fields of schema 1 drafts, replaced by the conventions.
_OLD_SIGN_FIELDS = {f"{surface}_sign": surface for surface in CONTROL_CONVENTIONS}
_TOP = ("schema_version", "aircraft", "geometry", "mass", "reference", "conditions",
        "derivatives", "propulsion", "controls", "flying_qualities", "envelope", "extraction")
#: ``[envelope]`` fields: (min, max) pairs of Mach [-], altitude [m], angle of attack [deg].
_ENVELOPE = (("mach_min", "mach_max"), ("altitude_min_m", "altitude_max_m"),
             ("alpha_min_deg", "alpha_max_deg"))
#: Optional ``[propulsion]`` key: dT/d(throttle) at the reference condition [N].
_THROTTLE_KEY = "thrust_per_throttle_N"
#: Airplane Classes of MIL-F-8785C 1.3 accepted by ``[flying_qualities] class``; the
#: suffix -L / -C (1.3.1) marks a land- / carrier-based airplane, "II" alone is
#: read as land-based (see :mod:`rq4verify.linear.flying_qualities`).
FLYING_QUALITIES_CLASSES = ("I", "II", "II-L", "II-C", "III", "IV")


class _PrintedFloat(float):
    """A TOML float that remembers its text (``tomllib``'s ``parse_float`` hook)."""

    def __new__(cls, text: str):
        obj = super().__new__(cls, text)
        obj.text = text
        return obj


def printed_text(raw) -> str:
    """The text a number was printed with: a TOML float's own text, else its shortest repr.

    Integers print as themselves; a float from a parsed dict without text
    (:func:`parse_aircraft` called directly) as ``repr``, which drops trailing
    zeros ("0.020" -> "0.02"): give ``precision`` explicitly in that case.
    """
    text = getattr(raw, "text", None)
    if text is not None:
        return text
    if isinstance(raw, int):
        return str(raw)
    return repr(float(raw))


class _Reader:
    """Pulls typed values out of the parsed TOML, recording provenance and printed precision."""

    def __init__(self, doc: dict, path: str):
        self.doc = doc
        self.path = path
        self.provenance: dict[str, Provenance] = {}
        #: dotted name -> half-width in the file's unit (printed text or ``precision``)
        self.file_precision: dict[str, float] = {}
        #: Explicit ``precision`` keys of value tables, by dotted field name.
        self.explicit_precision: dict[str, object] = {}

    def fail(self, message: str, name: str | None = None):
        raise DataFileError(message, field_name=name, path=self.path)

    def section(self, name: str, parent: dict | None = None, prefix: str = "") -> dict:
        parent = self.doc if parent is None else parent
        full = f"{prefix}{name}"
        if name not in parent:
            self.fail(f"missing section; add a [{full}] table (see docs/data-file.md)", full)
        value = parent[name]
        if not isinstance(value, dict):
            self.fail(f"must be a table, got {type(value).__name__}", full)
        return value

    def check_text(self, value: str, name: str) -> None:
        """Reject the characters of the Unicode categories Cc, Cf, Zl, Zp (and the non-characters
        U+FFFE, U+FFFF) in a string (:func:`rq4verify._text.text_problem`).

        Strings reach one-line messages, reports and the JSBSim XML, where a control
        character, a line or paragraph separator would break the line or make the XML
        malformed, and an invisible format character (a bidirectional override, a
        zero-width space) would make the text display otherwise than it reads.
        """
        problem = text_problem(value)
        if problem:
            self.fail(problem, name)

    def no_unknown(self, table: dict, allowed, prefix: str, hints: Mapping[str, str] | None = None):
        for key in table:
            if key not in allowed:
                if hints and key in hints:
                    self.fail(hints[key], f"{prefix}{key}")
                close = difflib.get_close_matches(key, list(allowed), n=1)
                hint = f"; did you mean '{close[0]}'?" if close else f"; allowed: {', '.join(allowed)}"
                self.fail(f"unknown field{hint}", f"{prefix}{key}")

    def unwrap(self, raw, full: str, precision_ok: bool = False):
        """The value of a bare entry or of a value table ``{value, source, note}`` (provenance recorded).

        With ``precision_ok`` the table may also hold ``precision`` (a derivative's
        half-width), kept in :attr:`explicit_precision` under ``full``.
        """
        if not isinstance(raw, dict):
            return raw
        allowed = {"value", "source", "note"} | ({"precision"} if precision_ok else set())
        extra = set(raw) - allowed
        if extra:
            more = " (precision is read for derivatives only)" if "precision" in extra else ""
            self.fail(f"unknown key(s) {sorted(extra)} in value table; use "
                      f"{', '.join(sorted(allowed, key=['value', 'source', 'note', 'precision'].index))}"
                      f"{more}", full)
        if "value" not in raw:
            self.fail("value table has no 'value'", full)
        src, note = raw.get("source", ""), raw.get("note", "")
        if not isinstance(src, str) or not isinstance(note, str):
            self.fail("'source' and 'note' must be strings", full)
        for text in (src, note):
            self.check_text(text, full)
        self.provenance[full] = Provenance(src, note)
        if "precision" in raw:
            self.explicit_precision[full] = raw["precision"]
        return raw["value"]

    def number(self, table: dict, key: str, prefix: str, rule: str = _FINITE,
               derived_ok: bool = False, precision_ok: bool = False) -> float | None:
        full = f"{prefix}{key}"
        if key not in table:
            self.fail("missing; give a number (or {value = ..., source = \"...\"})", full)
        raw = self.unwrap(table[key], full, precision_ok)
        if derived_ok and raw == "derived":
            return None
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            allowed = "a number or \"derived\"" if derived_ok else "a number"
            self.fail(f"must be {allowed}, got {raw!r}", full)
        try:
            value = float(raw)
        except OverflowError:   # TOML integers are unbounded in tomllib
            self.fail(f"number {raw} is out of range; give a finite number", full)
        if not math.isfinite(value):
            self.fail(f"must be finite, got {value}", full)
        if rule == _POSITIVE and value <= 0.0:
            self.fail(f"must be positive, got {value}", full)
        if precision_ok:
            self.file_precision[full] = self._precision(self.explicit_precision.get(full), raw, full)
        return value

    def _precision(self, explicit, raw, full: str) -> float:
        """Half-width of a derivative: the explicit ``precision`` or half a unit of the last digit."""
        if explicit is None:
            return printed_tolerance(printed_text(raw))
        if isinstance(explicit, bool) or not isinstance(explicit, (int, float)):
            self.fail(f"'precision' must be a number (the half-width of the value, in its unit), "
                      f"got {explicit!r}", full)
        h = float(explicit)
        if not (math.isfinite(h) and h >= 0.0):
            self.fail(f"'precision' must be a finite half-width >= 0, got {explicit!r}", full)
        return h

    def string(self, table: dict, key: str, prefix: str, required: bool = True,
               choices: tuple[str, ...] | None = None, default: str = "") -> str:
        full = f"{prefix}{key}"
        if key not in table:
            if required:
                self.fail(f"missing; give a string{' (one of ' + ', '.join(choices) + ')' if choices else ''}", full)
            return default
        value = table[key]
        if not isinstance(value, str):
            self.fail(f"must be a string, got {value!r}", full)
        self.check_text(value, full)
        if choices and value not in choices:
            self.fail(f"must be one of {', '.join(choices)}, got '{value}'", full)
        return value


from .packaged import DEFAULT_AIRCRAFT, PACKAGED_AIRCRAFT  # noqa: E402  (re-exported)
_BARE_NAME = re.compile(r"^[A-Za-z0-9_-]+$")


def packaged_aircraft_name(path: str | Path | None) -> str | None:
    """The packaged aircraft ``path`` selects, or None when it is a file path.

    ``None`` selects the default (``"rq4a"``). A bare name (letters, digits, ``_``,
    ``-``: no directory, no suffix) that is not an existing file selects the packaged
    file of that name; an unknown one raises :class:`DataFileError` listing
    :data:`PACKAGED_AIRCRAFT`. Anything else is a file path (an existing file of a
    bare name wins, so ``--aircraft FILE`` always reads that file).
    """
    if path is None:
        return DEFAULT_AIRCRAFT
    text = str(path)
    if not _BARE_NAME.match(text) or Path(text).exists():
        return None
    if text in PACKAGED_AIRCRAFT:
        return text
    raise DataFileError(f"no packaged aircraft of that name and no such file; packaged aircraft: "
                        f"{', '.join(PACKAGED_AIRCRAFT)} (or give the path of a TOML data file)",
                        path=text)


def packaged_aircraft_bytes(name: str) -> bytes:
    """The bytes of the packaged data file ``name`` (a key of :data:`PACKAGED_AIRCRAFT`)."""
    return resources.files("rq4verify.linear").joinpath(PACKAGED_AIRCRAFT[name]).read_bytes()


def load_aircraft(path: str | Path | None = None) -> AircraftData:
    """Load and validate an aircraft data file.

    Parameters
    ----------
    path : str or Path, optional
        TOML data file, or the name of a packaged aircraft (:data:`PACKAGED_AIRCRAFT`:
        ``"navion"``, ``"nt33a"``, ``"b747"``, ...; see :func:`packaged_aircraft_name`).
        ``None`` loads the embedded RQ-4A default.

    Returns
    -------
    AircraftData
        The validated data, SI units and radians inside.

    Raises
    ------
    DataFileError
        The file is missing, not TOML, or a field is missing, mistyped,
        unknown, out of range or physically implausible.
    """
    return load_aircraft_with_bytes(path)[0]


def load_aircraft_with_bytes(path: str | Path | None = None) -> tuple[AircraftData, bytes]:
    """:func:`load_aircraft`, and the exact bytes it parsed.

    The file is read once: a cache keyed by the hash of these bytes
    (:class:`rq4verify.compare.runs.source.AircraftSource`) holds results computed from
    exactly them, even if the file is replaced meanwhile.
    """
    packaged = packaged_aircraft_name(path)
    if packaged is not None:
        data = packaged_aircraft_bytes(packaged)
        shown = f"{packaged} (embedded)"
    else:
        shown = str(path)
        data = read_regular_file(Path(path), shown, "a TOML aircraft data file", DataFileError)
    try:
        text = data.decode("utf-8-sig")   # a UTF-8 byte-order mark is allowed
    except UnicodeDecodeError as exc:
        raise DataFileError(f"cannot read file ({exc})", path=shown) from None
    try:
        # floats keep their text: the printed precision of every derivative comes from it
        doc = tomllib.loads(text, parse_float=_PrintedFloat)
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(f"not valid TOML: {exc}", path=shown) from None
    except RecursionError:
        raise DataFileError("not valid TOML for a data file: arrays or tables nested too "
                            "deeply", path=shown) from None
    return parse_aircraft(doc, shown), data


def read_regular_file(p: Path, shown: str, what: str, error) -> bytes:
    """The bytes of the regular file ``p``, read once (:func:`check_regular_file`'s errors
    otherwise; opened without blocking and checked again once open, so a FIFO put in its
    place meanwhile is not waited on)."""
    check_regular_file(p, shown, what, error)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise error(f"cannot read file ({exc.strerror or exc})", path=shown) from None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise error(f"is not a regular file (a device, FIFO or socket); give the path of {what}",
                        path=shown)
        try:
            return fh.read()
        except OSError as exc:
            raise error(f"cannot read file ({exc.strerror or exc})", path=shown) from None


def check_regular_file(p: Path, shown: str, what: str, error) -> None:
    """``error(..., path=shown)`` unless ``p`` is a regular file (a FIFO is never opened).

    Says what it is instead: a directory, a device, FIFO or socket, a loop of symbolic
    links, a symbolic link to nothing, unreadable, or not there.
    """
    try:
        st = os.stat(p)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise error(f"is a loop of symbolic links; give the path of {what}", path=shown) from None
        if exc.errno == errno.ENOENT and os.path.lexists(p):
            raise error(f"is a symbolic link to '{os.readlink(p)}', which does not exist; give the "
                        f"path of {what}", path=shown) from None
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            raise error(f"file not found; give the path of {what}", path=shown) from None
        raise error(f"cannot read file ({exc.strerror or exc}); give the path of {what}",
                    path=shown) from None
    if stat.S_ISREG(st.st_mode):
        return
    if stat.S_ISDIR(st.st_mode):
        raise error(f"is a directory; give the path of {what}", path=shown)
    raise error(f"is not a regular file (a device, FIFO or socket); give the path of {what}",
                path=shown)


def default_aircraft() -> AircraftData:
    """The embedded RQ-4A Global Hawk data set.

    Returns
    -------
    AircraftData
        ``load_aircraft(None)``: ``linear/data/rq4a.toml``.

    Examples
    --------
    >>> import rq4verify as rq
    >>> aircraft = rq.default_aircraft()
    >>> aircraft.name, round(aircraft.geometry.span_m, 2)
    ('rq4a', 35.42)
    """

    return load_aircraft(None)


def parse_aircraft(doc: dict, path: str = "<dict>") -> AircraftData:
    """Validate a parsed data-file document (see :func:`load_aircraft`).

    The sections are read in file order (``[mass]`` after ``[reference]``,
    whose alpha_ref rotates stability-axis inertias), each by its own
    function; the first problem found raises :class:`DataFileError` naming the
    field. A document parsed without :func:`load_aircraft` has no printed text
    for its floats: their precision comes from ``repr`` (see :func:`printed_text`).
    """
    if not isinstance(doc, dict):
        raise DataFileError(f"the document must be a TOML table (dict), got {type(doc).__name__}",
                            path=path)
    r = _Reader(doc, path)
    r.no_unknown(doc, _TOP, "")
    _check_schema_version(r, doc)
    name, title = _parse_identity(r)
    geometry = _parse_geometry(r)
    reference = _parse_reference(r)
    mass = _parse_mass(r, reference)
    _check_plausible(r, geometry, mass)
    conditions = _parse_conditions(r, doc, reference)
    lon_vals, lat_vals, axes, frame, per = _parse_derivatives(r)
    propulsion, lon_vals = _parse_propulsion(r, reference, geometry, lon_vals)
    controls = _parse_controls(r)
    fq_class = _parse_flying_qualities(r, doc)
    envelope = _parse_envelope(r, doc, reference)
    extraction = _parse_extraction(r, doc)
    precision = {k: h * (per if _scales_with_angle_unit(k) else 1.0)
                 for k, h in r.file_precision.items()}
    for surface, derivatives in _CONTROL_DERIVATIVES.items():
        if getattr(controls, f"{surface}_convention") != CONTROL_CONVENTIONS[surface][0]:
            for k in derivatives:   # the source's positive deflection is our negative one
                vals = lon_vals if k in lon_vals else lat_vals
                vals[k] = -vals[k]
    lon = LongitudinalDerivatives(**lon_vals)
    lat = LateralDerivatives(**lat_vals)
    aircraft = AircraftData(name=name, title=title, geometry=geometry, mass=mass,
                            reference=reference, conditions=conditions, longitudinal=lon,
                            lateral=lat, propulsion=propulsion, controls=controls,
                            provenance=r.provenance, source_path=path, derivative_axes=axes,
                            derivative_frame=frame, precision=precision,
                            flying_qualities_class=fq_class, envelope=envelope, extraction=extraction)
    if reference.anchor_condition is not None:
        # fail at load, not at first use: the anchor condition must fly at the
        # reference speed and need the data's C_L within the printing precision
        anchored_CL(aircraft)
    return aircraft


#: Largest relative difference between the data's C_L and the level-flight C_L
#: at the anchor condition that anchoring may absorb (the printing precision of
#: a 3-decimal C_L of order 0.1 is ~0.3 %).
ANCHOR_CL_RTOL = 0.01


def anchored_CL(aircraft: "AircraftData") -> float:
    """C_L at alpha_ref of the force model [-].

    Without ``reference.anchor_condition`` this is the data's C_L. With it,
    C_L = W/(q S) - C_D tan(alpha_ref + thrust_angle) at that condition (ISA
    density, standard gravity), so that the condition is an exact level trim at
    alpha_ref with zero elevator. The data's C_L must agree within
    :data:`ANCHOR_CL_RTOL`.
    """
    ref = aircraft.reference
    if ref.anchor_condition is None:
        return ref.CL
    c = aircraft.condition(ref.anchor_condition)
    qS = 0.5 * units.isa_density_kg_m3(c.altitude_m) * c.speed_mps**2 * aircraft.geometry.wing_area_m2
    cl = (aircraft.mass.mass_kg * units.G0_MPS2 / qS
          - ref.CD * math.tan(ref.alpha_rad + aircraft.propulsion.thrust_angle_rad))
    if abs(cl - ref.CL) > ANCHOR_CL_RTOL * abs(ref.CL):
        raise DataFileError(f"level flight at condition '{ref.anchor_condition}' needs C_L = {cl:.4f}, "
                            f"not {ref.CL} within {ANCHOR_CL_RTOL:.0%}; remove anchor_condition or fix "
                            f"the condition", field_name="reference.anchor_condition",
                            path=aircraft.source_path)
    if abs(c.speed_mps - ref.speed_mps) > 1e-9 * ref.speed_mps:
        raise DataFileError("the anchor condition must fly at the reference speed",
                            field_name="reference.anchor_condition", path=aircraft.source_path)
    return cl


def _check_schema_version(r: _Reader, doc: dict) -> None:
    if "schema_version" not in doc:
        r.fail(f"missing; put 'schema_version = {SCHEMA_VERSION}' at the top of the file",
               "schema_version")
    version = doc["schema_version"]
    if isinstance(version, bool) or not isinstance(version, int) or version != SCHEMA_VERSION:
        r.fail(f"must be the integer {SCHEMA_VERSION} (this loader reads schema version "
               f"{SCHEMA_VERSION} only), got {version!r}", "schema_version")


def _parse_identity(r: _Reader) -> tuple[str, str]:
    """``[aircraft]``: the name (a JSBSim directory name) and the title."""
    sec = r.section("aircraft")
    r.no_unknown(sec, ("name", "title", "reference"), "aircraft.")
    if isinstance(sec.get("name"), str):
        problem = name_problem(sec["name"])
        if problem:
            r.fail(f"{problem}: it names the JSBSim aircraft directory and files, so it must be "
                   f"{SAFE_NAME_RULE}", "aircraft.name")
    name = r.string(sec, "name", "aircraft.")
    title = r.string(sec, "title", "aircraft.", required=False, default=name)
    return name, title


def _parse_geometry(r: _Reader) -> Geometry:
    sec = r.section("geometry")
    r.no_unknown(sec, (*_GEOMETRY, "length_m"), "geometry.")
    length = r.number(sec, "length_m", "geometry.", _POSITIVE) if "length_m" in sec else None
    return Geometry(**{k: r.number(sec, k, "geometry.", rule) for k, rule in _GEOMETRY.items()},
                    length_m=length)


def _check_plausible(r: _Reader, geometry: Geometry, mass: MassProperties) -> None:
    """Radius of gyration against span and length, mass against wing loading
    (``linear/data/plausibility.toml``, :mod:`rq4verify.linear.plausibility`)."""
    from .plausibility import radius_of_gyration_problems, wing_loading_problem

    problem = wing_loading_problem(mass.mass_kg, geometry.wing_area_m2)
    if problem:
        r.fail(problem, "mass.mass_kg")
    inertias = {k: getattr(mass, k) for k in ("Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2")}
    for name, message in radius_of_gyration_problems(mass.mass_kg, inertias, geometry.span_m,
                                                     geometry.length_m):
        r.fail(message, f"mass.{name}")


def _parse_mass(r: _Reader, reference: ReferenceCondition) -> MassProperties:
    """``[mass]``: Ixz converted to +integral(x z dm), stability-axis inertias to body axes.

    With ``axes = "stability"`` the moments are about the reference stability
    axes and are rotated by alpha_ref
    (:func:`rq4verify.linear.axes.stability_to_body_inertia`), whatever the
    derivative frame: JSBSim and the equations of motion need body inertias.
    """
    sec = r.section("mass")
    r.no_unknown(sec, (*_MASS, "Ixz_convention", "axes", _TRIANGLE_KEY), "mass.")
    m = {k: r.number(sec, k, "mass.", rule) for k, rule in _MASS.items()}
    conv = r.string(sec, "Ixz_convention", "mass.",
                    choices=("integral_xz_dm", "negative_integral_xz_dm"))
    axes = r.string(sec, "axes", "mass.", required=False, choices=("body", "stability"),
                    default="body")
    if conv == "negative_integral_xz_dm":
        m["Ixz_kg_m2"] = -m["Ixz_kg_m2"]
    if axes == "stability":
        b = stability_to_body_inertia(m["Ixx_kg_m2"], m["Izz_kg_m2"], m["Ixz_kg_m2"],
                                      reference.alpha_rad)
        m.update(b.to_dict())
    mass = MassProperties(**m, file_axes=axes)
    triangle = sec.get(_TRIANGLE_KEY, True)
    if not isinstance(triangle, bool):
        r.fail(f"must be true or false, got {triangle!r}", f"mass.{_TRIANGLE_KEY}")
    _check_inertia(r, mass, triangle)
    return mass


def _parse_reference(r: _Reader) -> ReferenceCondition:
    """``[reference]``: the level flight condition the derivatives were taken at."""
    sec = r.section("reference")
    r.no_unknown(sec, (*_REFERENCE, "anchor_condition"), "reference.")
    ref = {k: r.number(sec, k, "reference.", rule) for k, rule in _REFERENCE.items()}
    anchor = r.string(sec, "anchor_condition", "reference.", required=False) or None
    _check_altitude(r, ref["altitude_m"], "reference.altitude_m")
    _check_speed(r, ref["speed_kt"], "reference.speed_kt")
    if not -20.0 < ref["alpha_deg"] < 30.0:
        r.fail(f"must be between -20 and 30 deg, got {ref['alpha_deg']}", "reference.alpha_deg")
    if not 0.0 < ref["CL"] < 3.0:
        r.fail(f"must be between 0 and 3 for a reference flight condition, got {ref['CL']}", "reference.CL")
    if not ref["CD"] < 1.0:
        r.fail(f"must be below 1, got {ref['CD']}", "reference.CD")
    if abs(ref["flight_path_deg"]) > 1e-9:
        r.fail("only level reference flight (0 deg) is supported", "reference.flight_path_deg")
    return ReferenceCondition(
        altitude_m=ref["altitude_m"], speed_mps=ref["speed_kt"] * units.MPS_PER_KT,
        alpha_rad=math.radians(ref["alpha_deg"]), CL=ref["CL"], CD=ref["CD"],
        flight_path_rad=math.radians(ref["flight_path_deg"]), anchor_condition=anchor)


def _parse_conditions(r: _Reader, doc: dict, reference: ReferenceCondition) -> dict[str, NamedCondition]:
    """``[conditions.*]``, plus ``reference`` (the ``[reference]`` condition) when not given."""
    anchor = reference.anchor_condition
    conditions: dict[str, NamedCondition] = {}
    if "conditions" in doc:
        sec = r.section("conditions")
        for cname, ctab in sec.items():
            problem = name_problem(cname)
            if problem:
                r.fail(f"condition name {problem}: it reaches output file names, so it must be "
                       f"{SAFE_NAME_RULE}", "conditions")
            prefix = f"conditions.{cname}."
            if not isinstance(ctab, dict):
                r.fail("must be a table with altitude_m and speed_kt", f"conditions.{cname}")
            r.no_unknown(ctab, ("altitude_m", "speed_kt", "note", "gravity_mps2"), prefix)
            alt = r.number(ctab, "altitude_m", prefix)
            _check_altitude(r, alt, prefix + "altitude_m")
            spd = r.number(ctab, "speed_kt", prefix, _POSITIVE)
            _check_speed(r, spd, prefix + "speed_kt")
            note = r.string(ctab, "note", prefix, required=False)
            grav = None
            if "gravity_mps2" in ctab:
                grav = r.number(ctab, "gravity_mps2", prefix, _POSITIVE)
                if not 0.9 * units.G0_MPS2 <= grav <= 1.1 * units.G0_MPS2:
                    r.fail(f"must be within 10 % of standard gravity {units.G0_MPS2} m/s^2 (an Earth "
                           f"condition), got {grav}", prefix + "gravity_mps2")
            conditions[cname] = NamedCondition(cname, alt, spd * units.MPS_PER_KT, note, grav)
    conditions.setdefault("reference", NamedCondition(
        "reference", reference.altitude_m, reference.speed_mps, "the data file's reference condition"))
    if anchor is not None and anchor not in conditions:
        r.fail(f"names no condition (known: {', '.join(sorted(conditions))}); add a "
               f"[conditions.{anchor}] table or remove anchor_condition", "reference.anchor_condition")
    return conditions


#: Derivatives per unit angle (alpha, beta, a deflection): scaled by angle_unit.
_ANGLE_DERIVATIVES = ("CD_alpha", "CL_alpha", "Cm_alpha", "CD_de", "CL_de", "Cm_de",
                      "CY_beta", "Cl_beta", "Cn_beta", "CnT_beta", "Cl_da", "Cl_dr", "CY_da",
                      "CY_dr", "Cn_da", "Cn_dr")


def _scales_with_angle_unit(dotted: str) -> bool:
    return dotted.rsplit(".", 1)[-1] in _ANGLE_DERIVATIVES


def _parse_derivatives(r: _Reader) -> tuple[dict, dict, str, str, float]:
    """``[derivatives]``: values per radian (lon, lat dicts), axes, frame, per-radian factor.

    ``CT_u``/``CmT_u`` may be absent (None here): :func:`_parse_propulsion`
    needs them only for a ``"derived"`` thrust law.
    """
    sec = r.section("derivatives")
    r.no_unknown(sec, ("angle_unit", "axes", "frame", "longitudinal_rate_length",
                       "lateral_rate_length", "longitudinal", "lateral"), "derivatives.")
    angle_unit = r.string(sec, "angle_unit", "derivatives.", choices=("per_rad", "per_deg"))
    axes = r.string(sec, "axes", "derivatives.", choices=("stability", "body"))
    frame = r.string(sec, "frame", "derivatives.", required=False, choices=DERIVATIVE_FRAMES,
                     default="stability" if axes == "stability" else "body_fixed")
    r.string(sec, "longitudinal_rate_length", "derivatives.", required=False,
             choices=("chord/2",))
    r.string(sec, "lateral_rate_length", "derivatives.", required=False, choices=("span/2",))
    per = math.degrees(1.0) if angle_unit == "per_deg" else 1.0   # per deg -> per rad
    lon_t = r.section("longitudinal", sec, "derivatives.")
    r.no_unknown(lon_t, _LON, "derivatives.longitudinal.")
    lon_vals = {k: (None if k in _THRUST_DERIVATIVES and k not in lon_t
                    else r.number(lon_t, k, "derivatives.longitudinal.", precision_ok=True))
                for k in _LON}
    lat_t = r.section("lateral", sec, "derivatives.")
    r.no_unknown(lat_t, _LAT, "derivatives.lateral.")
    lat_vals = {k: r.number(lat_t, k, "derivatives.lateral.", precision_ok=True) for k in _LAT}
    # angle derivatives scale with the angle unit; rate/speed derivatives are
    # already per radian of a dimensionless rate (or per unit u_hat)
    for vals in (lon_vals, lat_vals):
        for k in _ANGLE_DERIVATIVES:
            if k in vals:
                vals[k] *= per
    for group, vals in (("longitudinal", lon_vals), ("lateral", lat_vals)):
        for k, v in vals.items():
            if v is not None and not abs(v) <= MAX_DERIVATIVE_PER_RAD:
                r.fail(f"|value| {abs(v):.4g} per rad exceeds {MAX_DERIVATIVE_PER_RAD:.0f}: "
                       f"implausible for a dimensionless derivative; check angle_unit "
                       f"(per_rad or per_deg) and the value", f"derivatives.{group}.{k}")
    if not lon_vals["CL_alpha"] > 0.0:
        r.fail(f"must be positive (lift rises with angle of attack), got {lon_vals['CL_alpha']}",
               "derivatives.longitudinal.CL_alpha")
    return lon_vals, lat_vals, axes, frame, per


@dataclass(frozen=True)
class ThrustLaw:
    """The thrust law's exponent and line, and the thrust derivatives that go with it.

    Attributes
    ----------
    speed_exponent : float
        n in T ~ V^n [-].
    thrust_offset_m : float
        Thrust line above the CG [m].
    CT_u, CmT_u : float
        dC_T/du_hat = (n - 2) C_Ts and dC_mT/du_hat = (n - 2) C_mTs [-].
    derived : tuple of str
        Which of ``speed_exponent``, ``thrust_offset_m`` came from CT_u, CmT_u.
    """

    speed_exponent: float
    thrust_offset_m: float
    CT_u: float
    CmT_u: float
    derived: tuple[str, ...]


def thrust_law(reference: ReferenceCondition, geometry: Geometry, thrust_angle_rad: float,
               speed_exponent: float | None, thrust_offset_m: float | None,
               CT_u: float | None, CmT_u: float | None) -> ThrustLaw:
    """Complete the thrust law from whichever of (n, CT_u) and (z_T, CmT_u) is given.

    Level reference flight: thrust along its line balances drag,
    C_Ts cos(alpha_ref + eps) = C_Ds. T ~ V^n gives C_T = T/(q S) ~ V^(n-2), so
    C_Tu = (n - 2) C_Ts; with C_mT = -z_T C_T cos(eps)/c, C_mTu = (n - 2) C_mTs
    (docs/data-file.md, "Derived propulsion values"). ``None`` means "derive it
    from the other one"; the caller checks that one of each pair is given and
    that n = 2 does not leave the offset undetermined.
    """
    CTs = reference.CD / math.cos(reference.alpha_rad + thrust_angle_rad)
    derived = []
    if speed_exponent is None:
        speed_exponent = CT_u / CTs + 2.0
        derived.append("speed_exponent")
    if thrust_offset_m is None:
        CmTs = CmT_u / (speed_exponent - 2.0)
        thrust_offset_m = -CmTs * geometry.chord_m / (CTs * math.cos(thrust_angle_rad))
        derived.append("thrust_offset_m")
    CmTs = -thrust_offset_m * CTs * math.cos(thrust_angle_rad) / geometry.chord_m
    return ThrustLaw(speed_exponent=speed_exponent, thrust_offset_m=thrust_offset_m,
                     CT_u=(speed_exponent - 2.0) * CTs if CT_u is None else CT_u,
                     CmT_u=(speed_exponent - 2.0) * CmTs if CmT_u is None else CmT_u,
                     derived=tuple(derived))


def _parse_propulsion(r: _Reader, reference: ReferenceCondition, geometry: Geometry,
                      lon_vals: dict) -> tuple[Propulsion, dict]:
    """``[propulsion]``; a ``"derived"`` speed exponent or thrust offset comes from CT_u, CmT_u.

    Absent CT_u/CmT_u are computed from a numeric exponent and offset (their
    provenance says so). Returns the propulsion and the completed derivatives.
    """
    sec = r.section("propulsion")
    r.no_unknown(sec, (*_PROPULSION, _THROTTLE_KEY), "propulsion.")
    pr = {k: r.number(sec, k, "propulsion.", rule if rule != "derived_ok" else _FINITE,
                      derived_ok=(rule == "derived_ok")) for k, rule in _PROPULSION.items()}
    throttle_N = (r.number(sec, _THROTTLE_KEY, "propulsion.", _POSITIVE) if _THROTTLE_KEY in sec
                  else None)
    if not abs(pr["thrust_angle_deg"]) <= MAX_THRUST_ANGLE_DEG:
        r.fail(f"must be between -{MAX_THRUST_ANGLE_DEG:.0f} and {MAX_THRUST_ANGLE_DEG:.0f} deg "
               f"(thrust-line inclination to x_b), got {pr['thrust_angle_deg']}",
               "propulsion.thrust_angle_deg")
    lo, hi = DENSITY_EXPONENT_RANGE
    if not lo <= pr["density_exponent"] <= hi:
        r.fail(f"must be between {lo} and {hi} (T ~ sigma^x; turbofans about 0.7), got "
               f"{pr['density_exponent']}", "propulsion.density_exponent")
    for deriv, law in _THRUST_DERIVATIVES.items():
        if lon_vals[deriv] is None and pr[law] is None:
            r.fail(f"missing; give a number, or give propulsion.{law} as a number instead of "
                   f"\"derived\"", f"derivatives.longitudinal.{deriv}")
    eps = math.radians(pr["thrust_angle_deg"])
    n = pr["speed_exponent"]
    if n is None:
        n = thrust_law(reference, geometry, eps, None, 0.0, lon_vals["CT_u"], 0.0).speed_exponent
    lo, hi = SPEED_EXPONENT_RANGE
    if not lo < n < hi:
        how = ("derived from derivatives.longitudinal.CT_u and reference.CD as "
               "n = CT_u/C_Ts + 2; check CT_u (about -2 C_Ts for a turbofan) or give the "
               "exponent" if _is_derived(sec, "speed_exponent")
               else "give a plausible exponent (0 for a turbofan, -1 for a propeller)")
        r.fail(f"thrust speed exponent {n:.4g} is outside {lo} .. {hi}; {how}",
               "propulsion.speed_exponent")
    if pr["thrust_offset_m"] is None and abs(n - 2.0) < 1e-6:
        r.fail("cannot be derived: with speed_exponent = 2 (derivatives.longitudinal.CT_u = 0) the thrust moment "
               "does not change with speed, so CmT_u carries no information on the "
               "thrust line; give thrust_offset_m [m] explicitly", "propulsion.thrust_offset_m")
    law = thrust_law(reference, geometry, eps, n, pr["thrust_offset_m"], lon_vals["CT_u"],
                     lon_vals["CmT_u"])
    if pr["speed_exponent"] is None:
        law = dataclasses.replace(law, derived=("speed_exponent", *law.derived))
    if abs(law.thrust_offset_m) > 0.5 * geometry.span_m:
        r.fail(f"thrust line {law.thrust_offset_m:.2f} m from the CG is implausible "
               f"(more than half the span); check CmT_u/CT_u or give thrust_offset_m",
               "propulsion.thrust_offset_m")
    for deriv, law_field in _THRUST_DERIVATIVES.items():
        if lon_vals[deriv] is None:
            r.provenance[f"derivatives.longitudinal.{deriv}"] = Provenance(
                "derived", f"not in the file: (n - 2) times the reference thrust "
                           f"{'coefficient' if deriv == 'CT_u' else 'moment coefficient'} from "
                           f"propulsion.speed_exponent and thrust_offset_m")
    lon_vals = {**lon_vals, "CT_u": law.CT_u, "CmT_u": law.CmT_u}
    return Propulsion(
        speed_exponent=law.speed_exponent, thrust_offset_m=law.thrust_offset_m,
        thrust_angle_rad=eps, max_thrust_sl_N=pr["max_thrust_sl_N"],
        density_exponent=pr["density_exponent"], derived=law.derived,
        thrust_per_throttle_ref_N=throttle_N), lon_vals


def _parse_controls(r: _Reader) -> Controls:
    """``[controls]``: deflection limits [deg in the file, rad inside] and sign conventions."""
    sec = r.section("controls")
    conventions = tuple(f"{s}_convention" for s in CONTROL_CONVENTIONS)
    hints = {old: (f"replaced by {surface}_convention = "
                   f"{' or '.join(repr(c) for c in CONTROL_CONVENTIONS[surface])} "
                   f"(what a positive deflection does; docs/data-file.md, [controls]): "
                   f"remove the free-text {old}")
             for old, surface in _OLD_SIGN_FIELDS.items()}
    r.no_unknown(sec, (*_CONTROLS, *conventions, _ACTUATOR_KEY), "controls.", hints=hints)
    c = {k: r.number(sec, k, "controls.", rule) for k, rule in _CONTROLS.items()}
    for k, v in c.items():
        if v >= 90.0:
            r.fail(f"must be below 90 deg, got {v}", f"controls.{k}")
    conv = {f"{s}_convention": r.string(sec, f"{s}_convention", "controls.", required=False,
                                        choices=CONTROL_CONVENTIONS[s], default=CONTROL_CONVENTIONS[s][0])
            for s in CONTROL_CONVENTIONS}
    return Controls(*(math.radians(c[k]) for k in _CONTROLS), **conv,
                    actuator_time_constant_s=_parse_actuator(r, sec))


#: Optional ``[controls]`` key: first-order actuator time constant [s] (SAS design).
_ACTUATOR_KEY = "actuator_time_constant_s"


def _parse_actuator(r: _Reader, sec: dict) -> float | None:
    """``[controls] actuator_time_constant_s`` [s], optional; positive and below 10 s."""
    if _ACTUATOR_KEY not in sec:
        return None
    tau = r.number(sec, _ACTUATOR_KEY, "controls.", _POSITIVE)
    if tau >= 10.0:
        r.fail(f"an actuator time constant of {tau} s is implausible (a surface actuator "
               f"responds in well under a second); give seconds", f"controls.{_ACTUATOR_KEY}")
    return tau


def _parse_flying_qualities(r: _Reader, doc: dict) -> str | None:
    """Optional ``[flying_qualities]``: ``class`` as a string or a value table with its provenance."""
    if "flying_qualities" not in doc:
        return None
    sec = r.section("flying_qualities")
    r.no_unknown(sec, ("class",), "flying_qualities.")
    if "class" not in sec:
        return None
    full = "flying_qualities.class"
    raw = r.unwrap(sec["class"], full)
    if raw not in FLYING_QUALITIES_CLASSES:
        r.fail(f"must be one of {', '.join(repr(c) for c in FLYING_QUALITIES_CLASSES)} "
               f"(MIL-F-8785C 1.3; -L land-based, -C carrier-based), got {raw!r}", full)
    return raw


def _parse_envelope(r: _Reader, doc: dict, reference: ReferenceCondition) -> Envelope:
    """Optional ``[envelope]``: stated limits replace the defaults of :meth:`Envelope.default`;
    the reference condition must lie inside what the file states."""
    mach_ref = reference.speed_mps / units.isa_speed_of_sound_mps(reference.altitude_m)
    env = Envelope.default(mach_ref, reference.alpha_rad)
    if "envelope" not in doc:
        return env
    sec = r.section("envelope")
    r.no_unknown(sec, tuple(k for pair in _ENVELOPE for k in pair), "envelope.")
    ranges = {"mach": list(env.mach_range), "altitude": list(env.altitude_range_m),
              "alpha": list(env.alpha_range_deg)}
    reasons = dict(env.reasons)
    for (lo_key, hi_key), what in zip(_ENVELOPE, ("mach", "altitude", "alpha")):
        for i, key in enumerate((lo_key, hi_key)):
            if key in sec:
                ranges[what][i] = r.number(sec, key, "envelope.")
                reasons[what] = "stated in the data file"
        lo, hi = ranges[what]
        if not lo < hi:
            r.fail(f"must be above envelope.{lo_key} ({lo:g}), got {hi:g}", f"envelope.{hi_key}")
    if ranges["mach"][0] < 0.0:
        r.fail(f"must be >= 0, got {ranges['mach'][0]:g}", "envelope.mach_min")
    for key, value in (("altitude_min_m", ranges["altitude"][0]), ("altitude_max_m", ranges["altitude"][1])):
        if key in sec:
            _check_altitude(r, value, f"envelope.{key}")
    stated = Envelope(mach_range=tuple(ranges["mach"]), altitude_range_m=tuple(ranges["altitude"]),
                      alpha_range_rad=tuple(math.radians(a) for a in ranges["alpha"]), reasons=reasons)
    outside = stated.violations(reference.altitude_m, reference.speed_mps, reference.alpha_rad)
    if outside:
        r.fail(f"the reference condition, where the derivatives were taken, must lie inside the "
               f"envelope: {'; '.join(outside)}", "envelope")
    return stated


def _parse_extraction(r: _Reader, doc: dict) -> dict:
    """Optional ``[extraction]``: an informational table (strings, numbers, booleans, lists, tables).

    Written by ``rq4-verify derive`` (docs/data-file.md, "[extraction]"); only its strings are
    checked (printable, one line), since they reach reports.
    """
    if "extraction" not in doc:
        return {}
    sec = r.section("extraction")

    def check(value, name):
        if isinstance(value, str):
            r.check_text(value, name)
        elif isinstance(value, dict):
            for k, v in value.items():
                check(v, f"{name}.{k}")
        elif isinstance(value, list):
            for i, v in enumerate(value):
                check(v, f"{name}[{i}]")
    check(sec, "extraction")
    return sec


def _is_derived(table: dict, key: str) -> bool:
    """Whether ``table[key]`` is the string "derived" (bare or as a value table)."""
    raw = table.get(key)
    if isinstance(raw, dict):
        raw = raw.get("value")
    return raw == "derived"


def _check_altitude(r: _Reader, altitude_m: float, name: str) -> None:
    """Geometric altitude [m] inside the range the ISA model and JSBSim runs cover."""
    lo, hi = ALTITUDE_RANGE_M
    if not lo <= altitude_m <= hi:
        r.fail(f"must be between {lo:g} and {hi:g} m, got {altitude_m}", name)


def _check_speed(r: _Reader, speed_kt: float, name: str) -> None:
    """True airspeed [kt] in 1 .. 2000 kt (FlightCondition accepts below 2000 kt)."""
    if not MIN_SPEED_KT <= speed_kt < MAX_SPEED_KT:
        r.fail(f"must be between {MIN_SPEED_KT:.0f} and {MAX_SPEED_KT:.0f} kt (true airspeed), "
               f"got {speed_kt}", name)


#: Optional ``[mass]`` key: false leaves the triangle inequality unchecked (inertias copied from
#: a simulation model that violates it, e.g. JSBSim's global5000; the equations of motion only
#: need a positive-definite tensor).
_TRIANGLE_KEY = "check_triangle_inequality"


def _check_inertia(r: _Reader, mass: MassProperties, triangle: bool = True) -> None:
    """Inertia tensor positive definite; principal moments satisfy the triangle inequality.

    The diagonal moments are checked first (naming the offending one), then
    the principal moments, which differ only through Ixz (so a failure there
    names ``mass.Ixz_kg_m2``). ``triangle=False`` (``[mass] check_triangle_inequality =
    false``) checks positive definiteness only.
    """
    Ixx, Iyy, Izz, Ixz = mass.Ixx_kg_m2, mass.Iyy_kg_m2, mass.Izz_kg_m2, mass.Ixz_kg_m2
    # x-z block [[Ixx, -Ixz], [-Ixz, Izz]] is positive definite iff Ixz^2 < Ixx Izz
    if not Ixz * Ixz < Ixx * Izz:
        r.fail(f"inertia tensor is not positive definite: |Ixz| = {abs(Ixz):.1f} must be below "
               f"sqrt(Ixx Izz) = {math.sqrt(Ixx * Izz):.1f} kg m^2; check Ixz_kg_m2 "
               f"(and its units)", "mass.Ixz_kg_m2")
    if not triangle:
        if not min(Ixx, Iyy, Izz) > 0.0:
            r.fail("inertia tensor is not positive definite", "mass.Ixx_kg_m2")
        return
    # each moment must not exceed the sum of the other two (rel. 1e-9 slack for rounding)
    diag = {"mass.Ixx_kg_m2": Ixx, "mass.Iyy_kg_m2": Iyy, "mass.Izz_kg_m2": Izz}
    name_max = max(diag, key=diag.get)
    largest = diag[name_max]
    others = sum(diag.values()) - largest
    if largest > others * (1.0 + 1e-9):
        r.fail(f"inertias violate the triangle inequality ({name_max.split('.')[1]} = "
               f"{largest:.1f} > sum of the other two {others:.1f} kg m^2; no real mass "
               f"distribution has these moments); check Ixx, Iyy, Izz", name_max)
    with np.errstate(all="ignore"):
        a, b, c = np.linalg.eigvalsh(mass.inertia_tensor_kg_m2() / largest) * largest
    if not (a > 0.0 and c <= (a + b) * (1.0 + 1e-9)):
        r.fail(f"with this Ixz the principal moments ({a:.1f}, {b:.1f}, {c:.1f} kg m^2) "
               f"violate the triangle inequality (largest > sum of the other two); "
               f"|Ixz| is too large for Ixx, Iyy, Izz", "mass.Ixz_kg_m2")
