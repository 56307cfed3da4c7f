"""Aircraft data file: schema, loader and validation.

A data file is TOML (schema version 1, documented in README.md, section
"Aircraft data file"). Each numeric entry is either a bare number or an
inline table ``{value = ..., source = "...", note = "..."}``; the loader keeps
``source``/``note`` as :class:`Provenance`. The embedded default is the RQ-4A
(``linear/data/rq4a.toml``), loaded with :func:`default_aircraft`.

Internally every value is SI with angles in radians, derivatives per radian,
and ``Ixz_kg_m2`` as +integral(x z dm) in body axes (see
:mod:`linear.conventions`), whatever the file's stated convention.

Bad files raise :class:`DataFileError` (a ``ValueError``) whose message names
the offending field and says how to fix it.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import units
from .errors import DataFileError

SCHEMA_VERSION = 1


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


@dataclass(frozen=True)
class MassProperties:
    """Mass and body-axis inertia; ``Ixz_kg_m2`` is +integral(x z dm)."""

    mass_kg: float
    Ixx_kg_m2: float
    Iyy_kg_m2: float
    Izz_kg_m2: float
    Ixz_kg_m2: float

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
    """Dimensionless lateral-directional derivatives [1/rad], body axes.

    ``*_p`` and ``*_r`` are with respect to p b/(2V) and r b/(2V).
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


@dataclass(frozen=True)
class Controls:
    """Surface deflection limits [rad] (symmetric)."""

    elevator_limit_rad: float
    aileron_limit_rad: float
    rudder_limit_rad: float


@dataclass(frozen=True)
class AircraftData:
    """A validated aircraft data file, in SI units and radians."""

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

    def condition(self, name: str) -> NamedCondition:
        """The named condition ``name``; DataFileError listing the known ones if absent."""
        try:
            return self.conditions[name]
        except KeyError:
            known = ", ".join(sorted(self.conditions)) or "none"
            raise DataFileError(f"no condition named '{name}' (known: {known}); add a "
                                f"[conditions.{name}] table with altitude_m and speed_kt",
                                field_name=f"conditions.{name}", path=self.source_path) from None

    def to_dict(self) -> dict:
        out = dataclasses.asdict(self)
        out["provenance"] = {k: v.to_dict() for k, v in self.provenance.items()}
        out["conditions"] = {k: dataclasses.asdict(v) for k, v in self.conditions.items()}
        return out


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
_PROPULSION = {"speed_exponent": "derived_ok", "thrust_offset_m": "derived_ok",
               "thrust_angle_deg": _FINITE, "max_thrust_sl_N": _POSITIVE,
               "density_exponent": _FINITE}
_CONTROLS = {"elevator_limit_deg": _POSITIVE, "aileron_limit_deg": _POSITIVE,
             "rudder_limit_deg": _POSITIVE}
_CONTROL_STRINGS = ("elevator_sign", "aileron_sign", "rudder_sign")
_TOP = ("schema_version", "aircraft", "geometry", "mass", "reference", "conditions",
        "derivatives", "propulsion", "controls")


class _Reader:
    """Pulls typed values out of the parsed TOML, recording provenance."""

    def __init__(self, doc: dict, path: str):
        self.doc = doc
        self.path = path
        self.provenance: dict[str, Provenance] = {}

    def fail(self, message: str, name: str | None = None):
        raise DataFileError(message, field_name=name, path=self.path)

    def section(self, name: str, parent: dict | None = None, prefix: str = "") -> dict:
        parent = self.doc if parent is None else parent
        full = f"{prefix}{name}"
        if name not in parent:
            self.fail(f"missing section; add a [{full}] table (see README, 'Aircraft data file')", full)
        value = parent[name]
        if not isinstance(value, dict):
            self.fail(f"must be a table, got {type(value).__name__}", full)
        return value

    def no_unknown(self, table: dict, allowed, prefix: str):
        for key in table:
            if key not in allowed:
                close = difflib.get_close_matches(key, list(allowed), n=1)
                hint = f"; did you mean '{close[0]}'?" if close else f"; allowed: {', '.join(allowed)}"
                self.fail(f"unknown field{hint}", f"{prefix}{key}")

    def number(self, table: dict, key: str, prefix: str, rule: str = _FINITE,
               derived_ok: bool = False) -> float | None:
        full = f"{prefix}{key}"
        if key not in table:
            self.fail("missing; give a number (or {value = ..., source = \"...\"})", full)
        raw = table[key]
        if isinstance(raw, dict):
            extra = set(raw) - {"value", "source", "note"}
            if extra:
                self.fail(f"unknown key(s) {sorted(extra)} in value table; use value, source, note", full)
            if "value" not in raw:
                self.fail("value table has no 'value'", full)
            src, note = raw.get("source", ""), raw.get("note", "")
            if not isinstance(src, str) or not isinstance(note, str):
                self.fail("'source' and 'note' must be strings", full)
            self.provenance[full] = Provenance(src, note)
            raw = raw["value"]
        if derived_ok and raw == "derived":
            return None
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            allowed = "a number or \"derived\"" if derived_ok else "a number"
            self.fail(f"must be {allowed}, got {raw!r}", full)
        value = float(raw)
        if not math.isfinite(value):
            self.fail(f"must be finite, got {value}", full)
        if rule == _POSITIVE and value <= 0.0:
            self.fail(f"must be positive, got {value}", full)
        return value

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
        if choices and value not in choices:
            self.fail(f"must be one of {', '.join(choices)}, got '{value}'", full)
        return value


def load_aircraft(path: str | Path | None = None) -> AircraftData:
    """Load and validate an aircraft data file.

    Parameters
    ----------
    path : str or Path, optional
        TOML data file. ``None`` loads the embedded RQ-4A default.

    Returns
    -------
    AircraftData

    Raises
    ------
    DataFileError
        The file is missing, not TOML, or a field is missing, mistyped,
        unknown, out of range or physically implausible.
    """
    if path is None:
        text = resources.files("linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
        shown = "rq4a (embedded)"
    else:
        p = Path(path)
        shown = str(p)
        if not p.is_file():
            raise DataFileError("file not found; give the path of a TOML aircraft data file", path=shown)
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise DataFileError(f"cannot read file ({exc})", path=shown) from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(f"not valid TOML: {exc}", path=shown) from None
    return parse_aircraft(doc, shown)


def default_aircraft() -> AircraftData:
    """The embedded RQ-4A Global Hawk data set."""
    return load_aircraft(None)


def parse_aircraft(doc: dict, path: str = "<dict>") -> AircraftData:
    """Validate a parsed data-file document (see :func:`load_aircraft`)."""
    r = _Reader(doc, path)
    r.no_unknown(doc, _TOP, "")
    version = doc.get("schema_version")
    if version != SCHEMA_VERSION:
        r.fail(f"must be {SCHEMA_VERSION}, got {version!r}", "schema_version")

    sec = r.section("aircraft")
    r.no_unknown(sec, ("name", "title", "reference"), "aircraft.")
    name = r.string(sec, "name", "aircraft.")
    if not name or not all(c.isalnum() or c in "_-" for c in name):
        r.fail("must be a non-empty identifier of letters, digits, '_' or '-' (it names "
               "the JSBSim aircraft directory)", "aircraft.name")
    title = r.string(sec, "title", "aircraft.", required=False, default=name)

    sec = r.section("geometry")
    r.no_unknown(sec, _GEOMETRY, "geometry.")
    geometry = Geometry(**{k: r.number(sec, k, "geometry.", rule) for k, rule in _GEOMETRY.items()})

    sec = r.section("mass")
    r.no_unknown(sec, (*_MASS, "Ixz_convention"), "mass.")
    m = {k: r.number(sec, k, "mass.", rule) for k, rule in _MASS.items()}
    conv = r.string(sec, "Ixz_convention", "mass.",
                    choices=("integral_xz_dm", "negative_integral_xz_dm"))
    if conv == "negative_integral_xz_dm":
        m["Ixz_kg_m2"] = -m["Ixz_kg_m2"]
    mass = MassProperties(**m)
    _check_inertia(r, mass)

    sec = r.section("reference")
    r.no_unknown(sec, _REFERENCE, "reference.")
    ref = {k: r.number(sec, k, "reference.", rule) for k, rule in _REFERENCE.items()}
    _check_altitude(r, ref["altitude_m"], "reference.altitude_m")
    if not -20.0 < ref["alpha_deg"] < 30.0:
        r.fail(f"must be between -20 and 30 deg, got {ref['alpha_deg']}", "reference.alpha_deg")
    if not 0.0 < ref["CL"] < 3.0:
        r.fail(f"must be between 0 and 3 for a reference flight condition, got {ref['CL']}", "reference.CL")
    if not ref["CD"] < 1.0:
        r.fail(f"must be below 1, got {ref['CD']}", "reference.CD")
    if abs(ref["flight_path_deg"]) > 1e-9:
        r.fail("only level reference flight (0 deg) is supported", "reference.flight_path_deg")
    reference = ReferenceCondition(
        altitude_m=ref["altitude_m"], speed_mps=ref["speed_kt"] * units.MPS_PER_KT,
        alpha_rad=math.radians(ref["alpha_deg"]), CL=ref["CL"], CD=ref["CD"],
        flight_path_rad=math.radians(ref["flight_path_deg"]))

    conditions: dict[str, NamedCondition] = {}
    if "conditions" in doc:
        sec = r.section("conditions")
        for cname, ctab in sec.items():
            prefix = f"conditions.{cname}."
            if not isinstance(ctab, dict):
                r.fail("must be a table with altitude_m and speed_kt", f"conditions.{cname}")
            r.no_unknown(ctab, ("altitude_m", "speed_kt", "note"), prefix)
            alt = r.number(ctab, "altitude_m", prefix)
            _check_altitude(r, alt, prefix + "altitude_m")
            spd = r.number(ctab, "speed_kt", prefix, _POSITIVE)
            note = r.string(ctab, "note", prefix, required=False)
            conditions[cname] = NamedCondition(cname, alt, spd * units.MPS_PER_KT, note)
    conditions.setdefault("reference", NamedCondition(
        "reference", reference.altitude_m, reference.speed_mps, "the data file's reference condition"))
    conditions.setdefault("mission", NamedCondition(
        "mission", reference.altitude_m, reference.speed_mps, "the reference condition as stated"))

    sec = r.section("derivatives")
    r.no_unknown(sec, ("angle_unit", "axes", "longitudinal_rate_length", "lateral_rate_length",
                       "longitudinal", "lateral"), "derivatives.")
    angle_unit = r.string(sec, "angle_unit", "derivatives.", choices=("per_rad", "per_deg"))
    axes = r.string(sec, "axes", "derivatives.", choices=("stability", "body"))
    if axes == "stability" and abs(reference.alpha_rad) > 1e-12:
        r.fail("stability-axis derivatives are supported only with reference.alpha_deg = 0 "
               "(where stability and body axes coincide); give body-axis derivatives "
               "(axes = \"body\") for a non-zero reference angle of attack", "derivatives.axes")
    r.string(sec, "longitudinal_rate_length", "derivatives.", required=False,
             choices=("chord/2",))
    r.string(sec, "lateral_rate_length", "derivatives.", required=False, choices=("span/2",))
    per = math.degrees(1.0) if angle_unit == "per_deg" else 1.0   # per deg -> per rad
    lon_t = r.section("longitudinal", sec, "derivatives.")
    r.no_unknown(lon_t, _LON, "derivatives.longitudinal.")
    lon_vals = {k: r.number(lon_t, k, "derivatives.longitudinal.") for k in _LON}
    lat_t = r.section("lateral", sec, "derivatives.")
    r.no_unknown(lat_t, _LAT, "derivatives.lateral.")
    lat_vals = {k: r.number(lat_t, k, "derivatives.lateral.") for k in _LAT}
    # angle derivatives scale with the angle unit; rate/speed derivatives are
    # already per radian of a dimensionless rate (or per unit u_hat)
    for k in ("CD_alpha", "CL_alpha", "Cm_alpha", "CD_de", "CL_de", "Cm_de"):
        lon_vals[k] *= per
    for k in ("CY_beta", "Cl_beta", "Cn_beta", "CnT_beta", "Cl_da", "Cl_dr", "CY_da", "CY_dr",
              "Cn_da", "Cn_dr"):
        lat_vals[k] *= per
    lon = LongitudinalDerivatives(**lon_vals)
    lat = LateralDerivatives(**lat_vals)
    if not lon.CL_alpha > 0.0:
        r.fail(f"must be positive (lift rises with angle of attack), got {lon.CL_alpha}",
               "derivatives.longitudinal.CL_alpha")

    sec = r.section("propulsion")
    r.no_unknown(sec, _PROPULSION, "propulsion.")
    pr = {k: r.number(sec, k, "propulsion.", rule if rule != "derived_ok" else _FINITE,
                      derived_ok=(rule == "derived_ok")) for k, rule in _PROPULSION.items()}
    CTs = reference.CD / math.cos(reference.alpha_rad + math.radians(pr["thrust_angle_deg"]))
    if pr["speed_exponent"] is None:
        # C_Tu = C_Ts (n - 2) for T ~ V^n  (thrust coefficient T/(q S) ~ V^(n-2))
        pr["speed_exponent"] = lon.CT_u / CTs + 2.0
    if pr["thrust_offset_m"] is None:
        # C_mTu = C_mTs (n - 2);  C_mTs = -offset * C_Ts / c
        CmTs = lon.CmT_u / (pr["speed_exponent"] - 2.0)
        pr["thrust_offset_m"] = -CmTs * geometry.chord_m / CTs
    if abs(pr["thrust_offset_m"]) > 0.5 * geometry.span_m:
        r.fail(f"thrust line {pr['thrust_offset_m']:.2f} m from the CG is implausible "
               f"(more than half the span); check CmT_u/CT_u or give thrust_offset_m",
               "propulsion.thrust_offset_m")
    propulsion = Propulsion(
        speed_exponent=pr["speed_exponent"], thrust_offset_m=pr["thrust_offset_m"],
        thrust_angle_rad=math.radians(pr["thrust_angle_deg"]),
        max_thrust_sl_N=pr["max_thrust_sl_N"], density_exponent=pr["density_exponent"])

    sec = r.section("controls")
    r.no_unknown(sec, (*_CONTROLS, *_CONTROL_STRINGS), "controls.")
    c = {k: r.number(sec, k, "controls.", rule) for k, rule in _CONTROLS.items()}
    for k, v in c.items():
        if v >= 90.0:
            r.fail(f"must be below 90 deg, got {v}", f"controls.{k}")
    for k in _CONTROL_STRINGS:
        r.string(sec, k, "controls.", required=False)
    controls = Controls(*(math.radians(c[k]) for k in _CONTROLS))

    return AircraftData(name=name, title=title, geometry=geometry, mass=mass, reference=reference,
                        conditions=conditions, longitudinal=lon, lateral=lat, propulsion=propulsion,
                        controls=controls, provenance=r.provenance, source_path=path)


def _check_altitude(r: _Reader, altitude_m: float, name: str) -> None:
    if not -500.0 <= altitude_m <= 30000.0:
        r.fail(f"must be between -500 and 30000 m, got {altitude_m}", name)


def _check_inertia(r: _Reader, mass: MassProperties) -> None:
    """Principal moments positive and satisfying the triangle inequality."""
    principal = np.linalg.eigvalsh(mass.inertia_tensor_kg_m2())
    if principal[0] <= 0.0:
        r.fail(f"inertia tensor is not positive definite (principal moments {principal.round(1)}); "
               f"|Ixz| must be below sqrt(Ixx Izz)", "mass.Ixz_kg_m2")
    a, b, c = principal
    # each principal moment must not exceed the sum of the other two (rel. 1e-9 slack)
    if c > (a + b) * (1.0 + 1e-9):
        r.fail(f"inertias violate the triangle inequality (largest principal moment {c:.1f} > "
               f"sum of the other two {a + b:.1f} kg m^2); check Ixx, Iyy, Izz",
               "mass.Izz_kg_m2" if mass.Izz_kg_m2 >= max(mass.Ixx_kg_m2, mass.Iyy_kg_m2)
               else ("mass.Ixx_kg_m2" if mass.Ixx_kg_m2 >= mass.Iyy_kg_m2 else "mass.Iyy_kg_m2"))
