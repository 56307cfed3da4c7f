"""Flying-qualities levels of MIL-F-8785C from the modes of a linear model.

Per mode, the level the aircraft reaches for its Class and a Flight Phase Category,
with the criterion values, the boundaries of Levels 1-3 and the paragraph that governs:

============== ============================================ =============================
mode           criterion                                    MIL-F-8785C
============== ============================================ =============================
short period   equivalent damping ratio zeta_sp             3.2.2.1.2, Table IV
short period   CAP = wn_sp^2 / (n/alpha), wn_sp, n/alpha    3.2.2.1.1, Figures 1-3
phugoid        zeta_p; time to double T2 if unstable        3.2.1.2
Dutch roll     zeta_d, zeta_d wn_d, wn_d (larger zeta       3.3.1.1, Table VI
               governs; + the wn^2 |phi/beta| > 20 rule)
roll           roll-mode time constant tau_R                3.3.1.2, Table VII
spiral         time to double amplitude (stable: Level 1)   3.3.1.3, Table VIII
============== ============================================ =============================

The boundaries are packaged data (``linear/data/mil_f_8785c.toml``, read by
:func:`load_criteria`), each with its paragraph, table or figure and source. A
criterion's level is the smallest L whose every bound holds (bounds inclusive); a
criterion that fails Level 3 is "worse than Level 3" (:data:`WORSE_THAN_LEVEL_3` = 4).
A mode's level is the worst of its criteria.

n/alpha. 8785C 6.2.5 defines it as "the steady-state normal acceleration change per
unit change in angle of attack for an incremental pitch control deflection at
constant speed". For a linear model that is the steady state of the constant-speed
(alpha, q) subsystem after an elevator step: alpha' = q' = 0, the normal
acceleration n_z = V (q - alpha') / g = V q_ss / g, so

    n/alpha = V q_ss / (g alpha_ss)   [g/rad]                    (8785C 6.2.5)

which counts the pitch-rate and elevator lift (C_Lq, C_Lde) that hold the steady
pull-up. The usual approximation q S C_Lalpha / W (elevator and pitch-rate lift
neglected) is reported beside it as information (``n_alpha_lift_slope_g_per_rad``);
for the RQ-4A it is 9-10 % higher, which moves CAP but not its level.

Class. From the data file's ``[flying_qualities] class`` or, when absent, a default
from the weight (:func:`resolve_class`; a heuristic, not in the specification: see the
criteria file's ``[classes.weight_default]``).

Nothing here imports JSBSim: the inputs come from any pair of state-space models with
the project's state names (:func:`criterion_inputs`), the analytic one
(:func:`model_inputs`) or JSBSim's linearization, and can be replaced by identified
modes (:meth:`FlyingQualityInputs.with_modes`).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Mapping

import numpy as np

from . import units
from rq4verify.vocabulary import MODES as VOCABULARY_MODES
from rq4verify.vocabulary import OSCILLATORY_MODES, REAL_MODES
from rq4verify.vocabulary import short_names

from .aircraft_data import FLYING_QUALITIES_CLASSES, AircraftData
from .errors import ConfigFileError, InputError
from .flight_phase import CATEGORIES, DEFAULT_CATEGORY

__all__ = ["CATEGORIES", "CLASSES", "DEFAULT_CATEGORY", "WORSE_THAN_LEVEL_3", "MODES",
           "Criteria", "CriteriaRow", "Criterion", "load_criteria", "default_criteria",
           "AircraftClass", "resolve_class", "check_category",
           "FlyingQualityInputs", "criterion_inputs", "model_inputs", "n_alpha_g_per_rad",
           "dutch_roll_phi_beta", "required_dutch_roll_zeta",
           "Bound", "LevelCheck", "CriterionResult", "ModeLevel", "FlyingQualities",
           "assess", "flying_qualities", "level_text"]

#: Resolved airplane Classes (8785C 1.3, 1.3.1).
CLASSES = ("I", "II-L", "II-C", "III", "IV")
#: The outcome of a criterion that fails even its Level 3 boundary.
WORSE_THAN_LEVEL_3 = 4
#: Modes assessed, in report order (the vocabulary's, :data:`rq4verify.vocabulary.MODES`).
MODES = VOCABULARY_MODES

_LEVELS = (1, 2, 3)
_CRITERIA_KEYS = ("phugoid", "short_period_damping", "short_period_frequency", "dutch_roll", "roll",
                  "spiral")
#: Bound keys of the criteria file: key -> (quantity, "min" | "max").
_BOUND_KEYS = {
    "zeta_min": ("zeta", "min"), "zeta_max": ("zeta", "max"),
    "wn_min_rad_s": ("wn_rad_s", "min"),
    "zeta_wn_min_rad_s": ("zeta_wn_rad_s", "min"),
    "cap_min_per_g_s2": ("cap_per_g_s2", "min"), "cap_max_per_g_s2": ("cap_per_g_s2", "max"),
    "n_alpha_min_g_per_rad": ("n_alpha_g_per_rad", "min"),
    "tau_max_s": ("tau_s", "max"),
    "time_to_double_min_s": ("time_to_double_s", "min"),
}


def level_text(level: int | None) -> str:
    """'Level 1' .. 'Level 3', 'worse than Level 3' (4) or 'not assessed' (None)."""
    if level is None:
        return "not assessed"
    return "worse than Level 3" if level >= WORSE_THAN_LEVEL_3 else f"Level {level}"


# ---------------------------------------------------------------------------
# the criteria file


@dataclass(frozen=True)
class CriteriaRow:
    """One row of a criteria table: the bounds per level for some categories and classes.

    Attributes
    ----------
    categories, classes : tuple of str
        Where the row applies (``("all",)`` = every one; a class "II" = II-L and II-C).
    phases : tuple of str
        Flight phases the row is limited to (empty: any phase of its categories).
    levels : Mapping[int, Mapping[str, float]]
        ``{level: {bound key: value}}``, bound keys with units (``zeta_min``,
        ``cap_max_per_g_s2``, ``tau_max_s``, ...).
    source, note, figure : str
        How the numbers were obtained, where sources differ, the figure (if any).
    """

    categories: tuple
    classes: tuple
    phases: tuple
    levels: Mapping
    source: str = ""
    note: str = ""
    figure: str = ""

    def applies(self, category: str, aircraft_class: str) -> bool:
        """Whether the row applies to ``category`` and the resolved ``aircraft_class``."""
        cat_ok = "all" in self.categories or category in self.categories
        family = aircraft_class.split("-")[0]
        cls_ok = ("all" in self.classes or aircraft_class in self.classes
                  or (family == "II" and "II" in self.classes))
        return cat_ok and cls_ok


@dataclass(frozen=True)
class Criterion:
    """One requirement of the specification (a paragraph with its table or figures).

    Attributes
    ----------
    key : str
        Section of the criteria file (``short_period_damping``, ``dutch_roll``, ...).
    paragraph : str
        8785C paragraph number (``3.2.2.1.2``).
    reference : str
        Paragraph, table or figure, page and title.
    rows : tuple of CriteriaRow
    extra : Mapping
        The section's other entries (quantity, notes, rule constants).
    """

    key: str
    paragraph: str
    reference: str
    rows: tuple
    extra: Mapping = field(default_factory=dict)

    def rows_for(self, category: str, aircraft_class: str, phase: str | None = None) -> list:
        """Rows that apply (rows limited to flight phases only when ``phase`` is one of them)."""
        return [r for r in self.rows if r.applies(category, aircraft_class)
                and (not r.phases or (phase is not None and phase in r.phases))]


@dataclass(frozen=True)
class Criteria:
    """The criteria file, parsed (:func:`load_criteria`).

    Attributes
    ----------
    standard, title, scope : str
    criteria : Mapping[str, Criterion]
        By section key.
    class_I_below_lb, class_II_below_lb : float
        Weight thresholds of the default Class [lb] (a heuristic, see ``weight_note``).
    weight_note : str
    levels : Mapping[int, str]
        The definitions of the levels (8785C 1.5).
    path : str
    """

    standard: str
    title: str
    scope: str
    criteria: Mapping
    class_I_below_lb: float
    class_II_below_lb: float
    weight_note: str
    levels: Mapping
    path: str = ""

    def __getitem__(self, key: str) -> Criterion:
        return self.criteria[key]


def _strings(value, where: str, path: str) -> tuple:
    if value == "all":
        return ("all",)
    if not (isinstance(value, list) and value and all(isinstance(v, str) for v in value)):
        raise ConfigFileError("must be \"all\" or a non-empty list of strings", where, path)
    return tuple(value)


def _parse_row(raw: dict, where: str, path: str) -> CriteriaRow:
    if not isinstance(raw, dict):
        raise ConfigFileError("must be a table", where, path)
    levels = {}
    for lvl in _LEVELS:
        tab = raw.get(f"level{lvl}")
        if tab is None:
            continue
        if not isinstance(tab, dict):
            raise ConfigFileError("must be a table of bounds", f"{where}.level{lvl}", path)
        bounds = {}
        for k, v in tab.items():
            if k not in _BOUND_KEYS:
                raise ConfigFileError(f"unknown bound; use one of {', '.join(_BOUND_KEYS)}",
                                      f"{where}.level{lvl}.{k}", path)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigFileError(f"must be a finite number, got {v!r}", f"{where}.level{lvl}.{k}",
                                      path)
            bounds[k] = float(v)
        levels[lvl] = bounds
    if not levels:
        raise ConfigFileError("has no level1/level2/level3 bounds", where, path)
    unknown = set(raw) - {"categories", "classes", "phases", "source", "note", "figure",
                          "level1", "level2", "level3"}
    if unknown:
        raise ConfigFileError(f"unknown key(s) {sorted(unknown)}", where, path)
    cats = _strings(raw.get("categories"), f"{where}.categories", path)
    if any(c not in (*CATEGORIES, "all") for c in cats):
        raise ConfigFileError(f"categories must be among {CATEGORIES} or \"all\", got {cats}",
                              f"{where}.categories", path)
    classes = _strings(raw.get("classes"), f"{where}.classes", path)
    if any(c not in (*FLYING_QUALITIES_CLASSES, "all") for c in classes):
        raise ConfigFileError(f"classes must be among {FLYING_QUALITIES_CLASSES} or \"all\", got "
                              f"{classes}", f"{where}.classes", path)
    phases = _strings(raw["phases"], f"{where}.phases", path) if "phases" in raw else ()
    return CriteriaRow(categories=cats, classes=classes, phases=phases, levels=levels,
                       source=str(raw.get("source", "")), note=str(raw.get("note", "")),
                       figure=str(raw.get("figure", "")))


def load_criteria(path: str | Path | None = None) -> Criteria:
    """Read a criteria file (default: the packaged ``linear/data/mil_f_8785c.toml``).

    Raises
    ------
    ConfigFileError
        A section, row or bound is missing or malformed (the message names it).
    """
    if path is None:
        text = resources.files("rq4verify.linear").joinpath("data/mil_f_8785c.toml").read_text(
            encoding="utf-8")
        shown = "mil_f_8785c.toml (packaged)"
    else:
        shown = str(path)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigFileError(f"cannot read the criteria file ({exc})", path=shown) from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigFileError(f"not valid TOML: {exc}", path=shown) from None
    if doc.get("schema_version") != 1:
        raise ConfigFileError("must be 1", "schema_version", shown)
    criteria = {}
    for key in _CRITERIA_KEYS:
        sec = doc.get(key)
        if not isinstance(sec, dict) or not isinstance(sec.get("rows"), list) or not sec["rows"]:
            raise ConfigFileError("missing, or without [[rows]]", key, shown)
        for req in ("paragraph", "reference"):
            if not isinstance(sec.get(req), str):
                raise ConfigFileError("missing; give a string", f"{key}.{req}", shown)
        rows = tuple(_parse_row(r, f"{key}.rows[{i}]", shown) for i, r in enumerate(sec["rows"]))
        extra = {k: v for k, v in sec.items() if k not in ("rows", "paragraph", "reference")}
        criteria[key] = Criterion(key, sec["paragraph"], sec["reference"], rows, extra)
    wd = doc.get("classes", {}).get("weight_default", {})
    try:
        c1, c2 = float(wd["class_I_below_lb"]), float(wd["class_II_below_lb"])
    except (KeyError, TypeError, ValueError):
        raise ConfigFileError("needs class_I_below_lb and class_II_below_lb [lb]",
                              "classes.weight_default", shown) from None
    dr = criteria["dutch_roll"].extra
    for k in ("phi_beta_threshold_rad2_s2", "phi_beta_increment_s", "class_III_zeta_cap"):
        if k not in dr:
            raise ConfigFileError("missing", f"dutch_roll.{k}", shown)
    levels = {int(k): v for k, v in doc.get("levels", {}).items() if k.isdigit()}
    return Criteria(standard=str(doc.get("standard", "")), title=str(doc.get("title", "")),
                    scope=str(doc.get("scope", "")), criteria=criteria, class_I_below_lb=c1,
                    class_II_below_lb=c2, weight_note=str(wd.get("note", "")), levels=levels,
                    path=shown)


_DEFAULT: Criteria | None = None


def default_criteria() -> Criteria:
    """The packaged MIL-F-8785C criteria (read once)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_criteria()
    return _DEFAULT


# ---------------------------------------------------------------------------
# class and category


@dataclass(frozen=True)
class AircraftClass:
    """The airplane Class the levels are judged for.

    Attributes
    ----------
    name : str
        One of :data:`CLASSES`.
    source : str
        ``"data file"`` or ``"default from weight"``.
    reason : str
        Why: the data file's provenance, or the weight rule applied.
    """

    name: str
    source: str
    reason: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def resolve_class(aircraft: AircraftData, criteria: Criteria | None = None) -> AircraftClass:
    """The Class of ``aircraft``: ``[flying_qualities] class``, else a default from the weight.

    The default (W < 12,000 lb: I; < 100,000 lb: II-L; else III, thresholds from the
    criteria file's ``[classes.weight_default]``) is a heuristic: MIL-F-8785C 1.3
    assigns Classes by size and maneuverability and gives no weight limits. Class IV
    (high maneuverability) is never inferred. A bare "II" is read as land-based, II-L.
    """
    crit = criteria or default_criteria()
    given = aircraft.flying_qualities_class
    if given is not None:
        prov = aircraft.provenance.get("flying_qualities.class")
        why = "; ".join(x for x in (prov.source, prov.note) if x) if prov else ""
        name = "II-L" if given == "II" else given
        if given == "II":
            why = (why + "; " if why else "") + ("class 'II' read as land-based II-L (8785C 1.3.1); "
                                                 "give 'II-C' for a carrier-based airplane")
        return AircraftClass(name, "data file", why)
    weight_lb = aircraft.mass.mass_kg * units.LB_PER_KG   # weight in lbf at standard gravity
    if weight_lb < crit.class_I_below_lb:
        name = "I"
    elif weight_lb < crit.class_II_below_lb:
        name = "II-L"
    else:
        name = "III"
    return AircraftClass(name, "default from weight",
                         f"weight {weight_lb:,.0f} lb; I below {crit.class_I_below_lb:,.0f} lb, II (land-"
                         f"based) below {crit.class_II_below_lb:,.0f} lb, else III: a heuristic, not in "
                         f"MIL-F-8785C (1.3 gives no weight limits); set [flying_qualities] class in "
                         f"the data file to decide it")


def check_category(category: str) -> str:
    """``category`` upper-cased if it is A, B or C; InputError naming the option otherwise."""
    cat = str(category).upper()
    if cat not in CATEGORIES:
        raise InputError(f"--category must be A, B or C (MIL-F-8785C 1.4 Flight Phase Category: A "
                         f"precision maneuvering, B cruise/climb/loiter, C takeoff/approach/landing), "
                         f"got {category!r}")
    return cat


# ---------------------------------------------------------------------------
# criterion inputs from state-space models


def _index(names, name: str, what: str) -> int:
    names = list(names)
    if name not in names:
        raise InputError(f"the {what} model has no state '{name}' (states: {', '.join(names)})")
    return names.index(name)


def n_alpha_g_per_rad(longitudinal, speed_mps: float, gravity_mps2: float) -> float | None:
    """n/alpha [g/rad] of MIL-F-8785C 6.2.5 from a longitudinal state-space model.

    The constant-speed (alpha, q) subsystem (rows and columns of ``alpha`` and ``q``;
    V held, and in level flight theta does not enter these rows) in steady state after an
    elevator step: ``A_r x_ss = -B_r de``; with alpha' = 0 the normal acceleration is
    n_z = V q_ss / g, so n/alpha = V q_ss / (g alpha_ss). None when the elevator
    moves no angle of attack (alpha_ss = 0) or the subsystem is singular.

    Parameters
    ----------
    longitudinal : control.StateSpace
        States including ``alpha`` [rad] and ``q`` [rad/s], input ``elevator`` [rad].
    speed_mps : float
        True airspeed V [m/s].
    gravity_mps2 : float
        g [m/s^2].
    """
    states = short_names(longitudinal.state_labels)
    ia, iq = _index(states, "alpha", "longitudinal"), _index(states, "q", "longitudinal")
    inputs = short_names(longitudinal.input_labels)
    ie = inputs.index("elevator") if "elevator" in inputs else 0
    A = np.asarray(longitudinal.A)[np.ix_([ia, iq], [ia, iq])]
    B = np.asarray(longitudinal.B)[[ia, iq], ie]
    try:
        alpha_ss, q_ss = np.linalg.solve(A, -B)
    except np.linalg.LinAlgError:
        return None
    if alpha_ss == 0.0:
        return None
    return float(speed_mps * q_ss / (gravity_mps2 * alpha_ss))


def dutch_roll_phi_beta(lateral, eigenvalue: complex) -> float:
    """|phi/beta| [-] of the Dutch-roll eigenvector (the mode's roll-to-sideslip ratio).

    ``lateral`` has states ``beta`` and ``phi`` [rad]; the eigenvector is that of the
    eigenvalue nearest ``eigenvalue`` (with psi, if present, dropped: it is ignorable).
    """
    states = short_names(lateral.state_labels)
    keep = [i for i, n in enumerate(states) if n != "psi"]
    names = [states[i] for i in keep]
    ib, ip = _index(names, "beta", "lateral"), _index(names, "phi", "lateral")
    w, v = np.linalg.eig(np.asarray(lateral.A)[np.ix_(keep, keep)])
    k = int(np.argmin(np.abs(w - complex(eigenvalue))))
    return float(abs(v[ip, k]) / abs(v[ib, k]))


@dataclass(frozen=True)
class FlyingQualityInputs:
    """The quantities the criteria judge, from one model (None where a mode is absent).

    Attributes
    ----------
    altitude_m : float
        Geometric altitude [m] (Table IV's footnote applies above 20,000 ft).
    speed_mps, gravity_mps2 : float
        V [m/s], g [m/s^2].
    short_period_wn_rad_s, short_period_zeta : float or None
    n_alpha_g_per_rad : float or None
        n/alpha of 8785C 6.2.5 [g/rad] (:func:`n_alpha_g_per_rad`).
    n_alpha_lift_slope_g_per_rad : float or None
        q S C_Lalpha / W [g/rad], the usual approximation (information only).
    phugoid_wn_rad_s, phugoid_zeta : float or None
    dutch_roll_wn_rad_s, dutch_roll_zeta : float or None
    dutch_roll_phi_beta : float or None
        |phi/beta| of the Dutch-roll eigenvector [-].
    roll_tau_s, spiral_tau_s : float or None
        -1/lambda [s] (negative: divergent).
    source : str
        Where the values come from ("analytic model", "JSBSim linearization", ...).
    """

    altitude_m: float
    speed_mps: float
    gravity_mps2: float
    short_period_wn_rad_s: float | None = None
    short_period_zeta: float | None = None
    n_alpha_g_per_rad: float | None = None
    n_alpha_lift_slope_g_per_rad: float | None = None
    phugoid_wn_rad_s: float | None = None
    phugoid_zeta: float | None = None
    dutch_roll_wn_rad_s: float | None = None
    dutch_roll_zeta: float | None = None
    dutch_roll_phi_beta: float | None = None
    roll_tau_s: float | None = None
    spiral_tau_s: float | None = None
    source: str = ""

    @property
    def cap_per_g_s2(self) -> float | None:
        """CAP = wn_sp^2 / (n/alpha) [1/(g s^2)] (8785C 3.2.2.1.1, Figures 1-3)."""
        if self.short_period_wn_rad_s is None or not self.n_alpha_g_per_rad:
            return None
        return self.short_period_wn_rad_s ** 2 / self.n_alpha_g_per_rad

    def with_modes(self, modes: Mapping, source: str) -> "FlyingQualityInputs":
        """A copy with some modes replaced (e.g. identified in JSBSim runs).

        ``modes`` maps a mode name to a :class:`rq4verify.linear.modes.Mode`; n/alpha
        and |phi/beta| stay those of this model.
        """
        kw = {}
        for name, m in modes.items():
            if m is None:
                continue
            if name in OSCILLATORY_MODES:
                kw[f"{name}_wn_rad_s"], kw[f"{name}_zeta"] = m.wn_rad_s, m.zeta
            elif name in REAL_MODES:
                kw[f"{name}_tau_s"] = m.tau_s
        return dataclasses.replace(self, source=source, **kw)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["cap_per_g_s2"] = self.cap_per_g_s2
        return d

    @classmethod
    def from_dict(cls, d: Mapping | None) -> "FlyingQualityInputs | None":
        if d is None:
            return None
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


def _finite_or_none(x):
    return None if x is None or not math.isfinite(x) else float(x)


def criterion_inputs(longitudinal, lateral, altitude_m: float, speed_mps: float, gravity_mps2: float,
                     modes=None, source: str = "",
                     n_alpha_lift_slope_g_per_rad: float | None = None) -> FlyingQualityInputs:
    """The criterion inputs from a longitudinal and a lateral state-space model.

    Parameters
    ----------
    longitudinal, lateral : control.StateSpace
        With the project's state names (:mod:`rq4verify.linear.conventions`); a
        4-state (constant-density) longitudinal model.
    altitude_m, speed_mps, gravity_mps2 : float
        The flight condition [m, m/s, m/s^2].
    modes : rq4verify.linear.modes.Modes, optional
        The models' modes (computed when not given).
    """
    if modes is None:
        from .modes import identify_modes
        modes = identify_modes(longitudinal, lateral)
    sp, ph, dr = modes.short_period, modes.phugoid, modes.dutch_roll
    return FlyingQualityInputs(
        altitude_m=float(altitude_m), speed_mps=float(speed_mps), gravity_mps2=float(gravity_mps2),
        short_period_wn_rad_s=sp and sp.wn_rad_s, short_period_zeta=sp and sp.zeta,
        n_alpha_g_per_rad=n_alpha_g_per_rad(longitudinal, speed_mps, gravity_mps2),
        n_alpha_lift_slope_g_per_rad=n_alpha_lift_slope_g_per_rad,
        phugoid_wn_rad_s=ph and ph.wn_rad_s, phugoid_zeta=ph and ph.zeta,
        dutch_roll_wn_rad_s=dr and dr.wn_rad_s, dutch_roll_zeta=dr and dr.zeta,
        dutch_roll_phi_beta=None if dr is None else dutch_roll_phi_beta(lateral, dr.eigenvalue),
        roll_tau_s=modes.roll and _finite_or_none(modes.roll.tau_s),
        spiral_tau_s=modes.spiral and _finite_or_none(modes.spiral.tau_s),
        source=source)


def model_inputs(linear_model, source: str = "analytic model") -> FlyingQualityInputs:
    """:func:`criterion_inputs` of a :class:`rq4verify.linear.model.LinearModel` (4-state longitudinal).

    Adds the approximation n/alpha = q S C_Lalpha / W for information.
    """
    lm = linear_model
    c = lm.condition
    if lm.altitude_coupled:
        from .model import longitudinal_statespace
        lon = longitudinal_statespace(lm.aircraft, lm.trim)
        from .modes import identify_modes
        modes = identify_modes(lon, lm.lateral)
    else:
        lon, modes = lm.longitudinal, lm.modes
    ac = lm.aircraft
    approx = (c.dynamic_pressure_Pa * ac.geometry.wing_area_m2 * ac.longitudinal.CL_alpha
              / (ac.mass.mass_kg * c.gravity_mps2))
    return criterion_inputs(lon, lm.lateral, c.altitude_m, c.speed_mps, c.gravity_mps2, modes=modes,
                            source=source, n_alpha_lift_slope_g_per_rad=approx)


# ---------------------------------------------------------------------------
# results


@dataclass(frozen=True)
class Bound:
    """One boundary of one level.

    Attributes
    ----------
    quantity : str
        Criterion value it bounds (``zeta``, ``cap_per_g_s2``, ``tau_s``, ...).
    kind : str
        ``"min"`` (value >= limit) or ``"max"`` (value <= limit).
    limit : float
    key : str
        Its key in the boundaries (``zeta_min``, ``zeta_required``, ...).
    rule : str
        How a derived limit was formed ("" for a number of the table).
    """

    quantity: str
    kind: str
    limit: float
    key: str
    rule: str = ""

    def holds(self, value: float) -> bool:
        return value >= self.limit if self.kind == "min" else value <= self.limit

    def describe(self, value: float | None = None) -> str:
        op = ">=" if self.kind == "min" else "<="
        text = f"{self.quantity} {op} {self.limit:.4g}" + (f" = {self.rule}" if self.rule else "")
        return text if value is None else f"{text} ({self.quantity} = {value:.4g})"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class LevelCheck:
    """One level of one criterion: its boundaries and whether they hold.

    Attributes
    ----------
    level : int
    boundaries : Mapping[str, float]
        Every number of the level (bound keys with units; for the Dutch roll also
        the derived ``zeta_required``).
    bounds : tuple of Bound
        The bounds checked.
    met : bool
    failed : tuple of str
        The bounds that fail, with the value.
    """

    level: int
    boundaries: Mapping
    bounds: tuple
    met: bool
    failed: tuple

    def to_dict(self) -> dict:
        return {"level": self.level, "met": self.met, "failed": list(self.failed)}


@dataclass(frozen=True)
class CriterionResult:
    """The level one criterion gives.

    Attributes
    ----------
    name : str
        ``damping``, ``cap``, ``table_vi``, ...
    paragraph, reference : str
        8785C paragraph; paragraph, table or figure and page.
    level : int or None
        1-3, :data:`WORSE_THAN_LEVEL_3`, or None (not assessed).
    values : Mapping[str, float]
        The criterion values (keys with units).
    checks : tuple of LevelCheck
        Levels 1, 2, 3.
    governing : str
        What decides the level (the failing bounds of the level above it).
    notes : tuple of str
    """

    name: str
    paragraph: str
    reference: str
    level: int | None
    values: Mapping
    checks: tuple
    governing: str
    notes: tuple = ()

    def boundaries(self) -> dict:
        """``{"level1": {...}, "level2": {...}, "level3": {...}}``."""
        return {f"level{c.level}": dict(c.boundaries) for c in self.checks}

    def to_dict(self) -> dict:
        return {"name": self.name, "paragraph": self.paragraph, "reference": self.reference,
                "level": self.level, "level_text": level_text(self.level), "values": dict(self.values),
                "boundaries": self.boundaries(), "checks": [c.to_dict() for c in self.checks],
                "governing": self.governing, "notes": list(self.notes)}


@dataclass(frozen=True)
class ModeLevel:
    """The level of one mode: the worst of its criteria.

    Attributes
    ----------
    mode : str
    level : int or None
        1-3, :data:`WORSE_THAN_LEVEL_3` (4) or None (mode absent: not assessed).
    paragraph : str
        The governing requirement's paragraph(s).
    governing : str
    criteria : tuple of CriterionResult
    notes : tuple of str
    """

    mode: str
    level: int | None
    paragraph: str
    governing: str
    criteria: tuple
    notes: tuple = ()

    @property
    def level_text(self) -> str:
        return level_text(self.level)

    def values(self) -> dict:
        out = {}
        for c in self.criteria:
            out.update(c.values)
        return out

    def boundaries(self) -> dict:
        out = {f"level{lvl}": {} for lvl in _LEVELS}
        for c in self.criteria:
            for k, v in c.boundaries().items():
                out[k].update(v)
        return out

    def criterion(self, name: str) -> CriterionResult:
        for c in self.criteria:
            if c.name == name:
                return c
        raise KeyError(name)

    def to_dict(self) -> dict:
        return {"level": self.level, "level_text": self.level_text, "paragraph": self.paragraph,
                "governing": self.governing, "values": self.values(), "boundaries": self.boundaries(),
                "criteria": [c.to_dict() for c in self.criteria], "notes": list(self.notes)}


@dataclass(frozen=True)
class FlyingQualities:
    """MIL-F-8785C levels of every mode at one condition.

    Parameters
    ----------
    standard : str
        The standard the criteria file states (``"MIL-F-8785C"``).
    aircraft_class : AircraftClass
        The airplane Class (I-IV) and where it came from (the data file or the weight).
    category : str
        Flight Phase Category A, B or C.
    inputs : FlyingQualityInputs
        The modal values judged (omega [rad/s], zeta, tau [s], n/alpha [g/rad], CAP).
    modes : tuple of ModeLevel
        The level of each mode, in :data:`MODES` order.
    n_alpha_definition : str
        How n/alpha was computed (8785C 6.2.5, steady-state normal acceleration per alpha).
    notes : tuple of str
        What the levels do not cover, in words.
    """

    standard: str
    aircraft_class: AircraftClass
    category: str
    inputs: FlyingQualityInputs
    modes: tuple
    n_alpha_definition: str
    notes: tuple = ()

    def mode(self, name: str) -> ModeLevel:
        """The level of one mode.

        Parameters
        ----------
        name : str
            One of :data:`MODES` (``"short_period"``, ``"dutch_roll"``, ...).

        Returns
        -------
        ModeLevel
            Its level, the governing criterion and the values against the bounds.

        Raises
        ------
        KeyError
            No such mode.
        """
        for m in self.modes:
            if m.mode == name:
                return m
        raise KeyError(name)

    def levels(self) -> dict:
        """The level of every mode.

        Returns
        -------
        dict
            ``{mode: level}``, levels 1-3, 4 for worse than Level 3.
        """
        return {m.mode: m.level for m in self.modes}

    def to_dict(self) -> dict:
        """The levels as plain data (``summary.json``'s ``flying_qualities``).

        Returns
        -------
        dict
            Standard, class and its source, category, inputs and ``{mode: level table}``.
        """
        return {"standard": self.standard, "class": self.aircraft_class.name,
                "class_source": self.aircraft_class.source, "class_reason": self.aircraft_class.reason,
                "category": self.category, "source": self.inputs.source,
                "n_alpha_definition": self.n_alpha_definition, "inputs": self.inputs.to_dict(),
                "modes": {m.mode: m.to_dict() for m in self.modes}, "notes": list(self.notes)}


# ---------------------------------------------------------------------------
# evaluation


def _level_checks(levels_bounds: Mapping, values: Mapping, extra_bounds=None) -> list[LevelCheck]:
    """LevelChecks of levels 1-3 from ``{level: {bound key: limit}}`` and the values."""
    checks = []
    for lvl in _LEVELS:
        raw = dict(levels_bounds.get(lvl, {}))
        bounds = [Bound(*_BOUND_KEYS[k], v, k) for k, v in raw.items()]
        if extra_bounds:
            extra, raw_extra = extra_bounds(lvl, raw)
            bounds, raw = extra, {**raw, **raw_extra}
        failed = tuple(b.describe(values[b.quantity]) for b in bounds if not b.holds(values[b.quantity]))
        checks.append(LevelCheck(lvl, raw, tuple(bounds), not failed, failed))
    return checks


def _first_level(checks) -> int:
    for c in checks:
        if c.met:
            return c.level
    return WORSE_THAN_LEVEL_3


def _governing(level: int, checks) -> str:
    if level == 1:
        return "meets Level 1"
    above = checks[level - 2] if level <= 3 else checks[2]
    what = f"Level {above.level} needs" if level <= 3 else "fails Level 3:"
    return f"{what} {'; '.join(above.failed)}"


def _merge_rows(crit: Criterion, category: str, aircraft_class: str, phase=None) -> dict:
    """``{level: {bound key: limit}}`` from every applicable row; a key given twice is an error."""
    out: dict[int, dict] = {}
    for row in crit.rows_for(category, aircraft_class, phase):
        for lvl, bounds in row.levels.items():
            for k, v in bounds.items():
                if k in out.get(lvl, {}):
                    raise ConfigFileError(f"two rows give level{lvl}.{k} for category {category}, class "
                                          f"{aircraft_class}", crit.key)
                out.setdefault(lvl, {})[k] = v
    return out


def _row_notes(crit: Criterion, category: str, aircraft_class: str) -> tuple:
    return tuple(f"{crit.reference}: {r.note}" for r in crit.rows_for(category, aircraft_class) if r.note)


def _result(name: str, crit: Criterion, values: dict, checks, notes=()) -> CriterionResult:
    level = _first_level(checks)
    return CriterionResult(name, crit.paragraph, crit.reference, level, values, tuple(checks),
                           _governing(level, checks), tuple(notes))


def _not_assessed(mode: str, crit: Criterion, why: str) -> ModeLevel:
    return ModeLevel(mode, None, crit.paragraph, f"not assessed: {why}", (), (why,))


def _mode(mode: str, results) -> ModeLevel:
    worst = max(r.level for r in results)
    gov = [r for r in results if r.level == worst]
    text = (gov[0].governing if len(gov) == 1
            else "; ".join(f"{r.paragraph}: {r.governing}" for r in gov))
    return ModeLevel(mode, worst, ", ".join(r.paragraph for r in gov), text, tuple(results))


def _short_period(inp: FlyingQualityInputs, crit: Criteria, category: str, cls: str) -> ModeLevel:
    damp, freq = crit["short_period_damping"], crit["short_period_frequency"]
    if inp.short_period_wn_rad_s is None:
        return _not_assessed("short_period", damp, "no oscillatory short-period pair in the model")
    zeta = inp.short_period_zeta
    notes = []
    if inp.altitude_m > float(damp.extra.get("footnote_altitude_m", math.inf)):
        notes.append(f"{damp.reference}: {damp.extra.get('footnote', '')} (the condition is at "
                     f"{inp.altitude_m * units.FT_PER_M:,.0f} ft)")
    results = [_result("damping", damp, {"zeta": zeta},
                       _level_checks(_merge_rows(damp, category, cls), {"zeta": zeta}),
                       notes + list(_row_notes(damp, category, cls)))]
    cap = inp.cap_per_g_s2
    if cap is None:
        results[0] = dataclasses.replace(results[0], notes=results[0].notes + (
            "n/alpha not defined (the elevator moves no angle of attack): CAP not assessed",))
    else:
        values = {"cap_per_g_s2": cap, "wn_rad_s": inp.short_period_wn_rad_s,
                  "n_alpha_g_per_rad": inp.n_alpha_g_per_rad}
        info = []
        if inp.n_alpha_lift_slope_g_per_rad:
            values["n_alpha_lift_slope_g_per_rad"] = inp.n_alpha_lift_slope_g_per_rad
            values["cap_lift_slope_per_g_s2"] = inp.short_period_wn_rad_s ** 2 / inp.n_alpha_lift_slope_g_per_rad
            info.append(f"with the approximation n/alpha = q S C_Lalpha / W = "
                        f"{inp.n_alpha_lift_slope_g_per_rad:.4g} g/rad, CAP would be "
                        f"{values['cap_lift_slope_per_g_s2']:.4g} 1/(g s^2) (information only)")
        results.append(_result("cap", freq, values,
                               _level_checks(_merge_rows(freq, category, cls), values),
                               info + list(_row_notes(freq, category, cls))))
    return _mode("short_period", results)


def _phugoid(inp: FlyingQualityInputs, crit: Criteria, category: str, cls: str) -> ModeLevel:
    c = crit["phugoid"]
    if inp.phugoid_wn_rad_s is None:
        return _not_assessed("phugoid", c, "no oscillatory phugoid pair in the model")
    zeta, wn = inp.phugoid_zeta, inp.phugoid_wn_rad_s
    # a stable phugoid never doubles; an unstable one doubles in ln 2 / (-zeta wn)
    t2 = math.inf if zeta >= 0.0 else math.log(2.0) / (-zeta * wn)
    values = {"zeta": zeta, "wn_rad_s": wn, "time_to_double_s": t2}
    checks = _level_checks(_merge_rows(c, category, cls), values)
    return _mode("phugoid", [_result("phugoid", c, values, checks, _row_notes(c, category, cls))])


def required_dutch_roll_zeta(zeta_min: float, zeta_wn_min_rad_s: float, wn_rad_s,
                             aircraft_class: str, class_III_cap: float = 0.7):
    """zeta_d required by 8785C Table VI: the larger of zeta_min and (zeta wn)_min / wn_d.

    "The governing damping requirement is that yielding the larger value of zeta_d,
    except that a zeta_d of 0.7 is the maximum required for Class III" (Table VI note).

    Parameters
    ----------
    zeta_min : float
    zeta_wn_min_rad_s : float
        Minimum zeta_d wn_d [rad/s] (already increased by the |phi/beta| rule).
    wn_rad_s : float or numpy.ndarray
        Dutch-roll natural frequency [rad/s].
    """
    req = np.maximum(zeta_min, zeta_wn_min_rad_s / np.asarray(wn_rad_s, dtype=float))
    if aircraft_class == "III":
        req = np.minimum(req, class_III_cap)
    return float(req) if np.ndim(req) == 0 else req


def _dutch_roll(inp: FlyingQualityInputs, crit: Criteria, category: str, cls: str) -> ModeLevel:
    c = crit["dutch_roll"]
    if inp.dutch_roll_wn_rad_s is None:
        return _not_assessed("dutch_roll", c, "no oscillatory Dutch-roll pair in the model")
    zeta, wn = inp.dutch_roll_zeta, inp.dutch_roll_wn_rad_s
    phi_beta = inp.dutch_roll_phi_beta or 0.0
    x = wn * wn * phi_beta
    threshold = float(c.extra["phi_beta_threshold_rad2_s2"])
    increments = c.extra["phi_beta_increment_s"]
    cap = float(c.extra["class_III_zeta_cap"])
    values = {"zeta": zeta, "wn_rad_s": wn, "zeta_wn_rad_s": zeta * wn, "phi_beta": phi_beta,
              "wn2_phi_beta_rad2_s2": x}

    def table_vi(lvl, raw):
        zwn_min = raw.get("zeta_wn_min_rad_s", 0.0)
        extra = {}
        if x > threshold:   # Table VI: minimum zeta wn raised by k (wn^2 |phi/beta| - 20)
            zwn_min += float(increments[f"level{lvl}"]) * (x - threshold)
            extra["zeta_wn_min_rad_s"] = zwn_min
        req = required_dutch_roll_zeta(raw.get("zeta_min", 0.0), zwn_min, wn, cls, cap)
        extra["zeta_required"] = req
        rule = f"max({raw.get('zeta_min', 0.0):.4g}, {zwn_min:.4g}/{wn:.4g})"
        if cls == "III" and req == cap:
            rule += f", at most {cap:g} for Class III"
        bounds = [Bound("zeta", "min", req, "zeta_required", rule)]
        if "wn_min_rad_s" in raw:
            bounds.append(Bound("wn_rad_s", "min", raw["wn_min_rad_s"], "wn_min_rad_s"))
        return bounds, extra

    checks = _level_checks(_merge_rows(c, category, cls), values, table_vi)
    notes = list(_row_notes(c, category, cls))
    if x > threshold:
        notes.append(f"wn^2 |phi/beta| = {x:.3g} (rad/s)^2 > {threshold:g}: minimum zeta wn raised "
                     f"(Table VI)")
    if cls == "III":
        notes.append(f"{c.reference}: {c.extra.get('class_III_wn_exception', '')}")
    if category == "A" and cls == "IV":
        skipped = [r for r in c.rows if r.phases and r.applies(category, cls)]
        notes += [f"{c.reference}: row for {', '.join(r.phases)} not applied: {r.note}" for r in skipped]
    return _mode("dutch_roll", [_result("table_vi", c, values, checks, notes)])


def _roll(inp: FlyingQualityInputs, crit: Criteria, category: str, cls: str) -> ModeLevel:
    c = crit["roll"]
    if inp.roll_tau_s is None:
        return _not_assessed("roll", c, "no real roll-subsidence root (a coupled roll-spiral "
                                        "oscillation, 8785C 3.3.1.4, is not assessed)")
    tau = inp.roll_tau_s
    values = {"tau_s": tau if tau > 0.0 else math.inf}   # a divergent roll root meets no level
    checks = _level_checks(_merge_rows(c, category, cls), values)
    notes = list(_row_notes(c, category, cls))
    if tau <= 0.0:
        notes.append(f"the roll root is divergent (tau = {tau:.4g} s)")
    return _mode("roll", [_result("roll", c, values | {"tau_signed_s": tau}, checks, notes)])


def _spiral(inp: FlyingQualityInputs, crit: Criteria, category: str, cls: str) -> ModeLevel:
    c = crit["spiral"]
    if inp.spiral_tau_s is None:
        return _not_assessed("spiral", c, "no real spiral root (a coupled roll-spiral oscillation, "
                                          "8785C 3.3.1.3/3.3.1.4, is not assessed)")
    tau = inp.spiral_tau_s
    # tau = -1/lambda: a convergent spiral (tau > 0) never doubles; a divergent one
    # doubles in ln 2 / lambda = ln 2 |tau|
    t2 = math.inf if tau > 0.0 else math.log(2.0) * abs(tau)
    values = {"tau_s": tau, "time_to_double_s": t2}
    checks = _level_checks(_merge_rows(c, category, cls), values)
    notes = list(_row_notes(c, category, cls))
    if tau > 0.0:
        notes.append("convergent spiral: it never doubles, every level is met")
    return _mode("spiral", [_result("spiral", c, values, checks, notes)])


def assess(inputs: FlyingQualityInputs, aircraft_class: AircraftClass, category: str = DEFAULT_CATEGORY,
           criteria: Criteria | None = None) -> FlyingQualities:
    """The MIL-F-8785C level of every mode of ``inputs``.

    Parameters
    ----------
    inputs : FlyingQualityInputs
    aircraft_class : AircraftClass
        (:func:`resolve_class`).
    category : str
        Flight Phase Category A, B or C (8785C 1.4).
    criteria : Criteria, optional
        Default: the packaged MIL-F-8785C file.
    """
    crit = criteria or default_criteria()
    category = check_category(category)
    cls = aircraft_class.name
    if cls not in CLASSES:
        raise InputError(f"aircraft class must be one of {', '.join(CLASSES)}, got {cls!r}")
    modes = tuple(fn(inputs, crit, category, cls)
                  for fn in (_short_period, _phugoid, _dutch_roll, _roll, _spiral))
    notes = (crit.scope,) if crit.scope else ()
    return FlyingQualities(standard=crit.standard, aircraft_class=aircraft_class, category=category,
                           inputs=inputs, modes=modes,
                           n_alpha_definition=("8785C 6.2.5: steady-state normal acceleration per unit "
                                               "angle of attack after an elevator step at constant "
                                               "speed, n/alpha = V q_ss / (g alpha_ss) of the "
                                               "constant-speed (alpha, q) model"),
                           notes=notes)


def flying_qualities(linear_model, category: str = DEFAULT_CATEGORY,
                     aircraft_class: AircraftClass | None = None,
                     criteria: Criteria | None = None) -> FlyingQualities:
    """MIL-F-8785C levels of a :class:`rq4verify.linear.model.LinearModel`.

    Parameters
    ----------
    linear_model : LinearModel
        The analytic model at one condition.
    category : str
        MIL-F-8785C Flight Phase Category A, B or C.
    aircraft_class : AircraftClass, optional
        Default :func:`resolve_class` of the model's aircraft (its data file's
        ``[flying_qualities] class``, else from the weight).
    criteria : Criteria, optional
        Default: the packaged ``linear/data/mil_f_8785c.toml``.

    Returns
    -------
    FlyingQualities
        The level of every mode.

    Examples
    --------
    >>> from rq4verify.linear.flying_qualities import flying_qualities
    >>> from rq4verify.linear import default_aircraft
    >>> from rq4verify.linear.flight_condition import FlightCondition
    >>> from rq4verify.linear.model import build_linear_model
    >>> ac = default_aircraft()
    >>> fq = flying_qualities(build_linear_model(ac, FlightCondition.named(ac, "seed")))
    >>> fq.levels()["short_period"], fq.levels()["dutch_roll"]
    (2, 1)
    """
    crit = criteria or default_criteria()
    cls = aircraft_class or resolve_class(linear_model.aircraft, crit)
    return assess(model_inputs(linear_model), cls, category, crit)
