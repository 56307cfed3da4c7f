"""The vocabulary: modes, surfaces, states, history columns and their units, named once.

Every module of rq4-verify that lists modes, channels, columns or units takes them from here
(the ground floor: no numpy, no other rq4verify module), so a new channel or mode is added in
one place. The axes, signs and state definitions these names stand for are stated in
:mod:`rq4verify.linear.conventions`; the unit conversions in :mod:`rq4verify.linear.units`.

Naming rule (STYLE.md): the unit is part of every column name (``alpha_deg``, ``q_dps``,
``u_mps``, ``h_m``, ``t_s``) and of every quantity name (``wn_rad_s``, ``tau_s``); ``zeta`` is
dimensionless.

>>> COLUMN_OF_STATE["q"], COLUMN_UNIT["q_dps"]
('q_dps', 'deg/s')
>>> MODES_OF_SUBSYSTEM["lateral"]
('dutch_roll', 'roll', 'spiral')
"""

from __future__ import annotations

__all__ = ["SUBSYSTEMS", "SURFACES", "SUBSYSTEM_OF_SURFACE", "MODES", "HEIGHT_MODE",
           "OSCILLATORY_MODES", "REAL_MODES", "MODES_OF_SUBSYSTEM", "SUBSYSTEM_MODES", "MODE_QUANTITIES",
           "LONGITUDINAL_STATES", "LATERAL_STATES", "ALTITUDE_STATE", "STATE_UNITS", "COLUMN_OF_STATE",
           "COLUMN_UNIT", "STATE_OF_COLUMN", "TIME_COLUMN", "STATE_HISTORY_COLUMNS", "SURFACE_COLUMNS",
           "HISTORY_COLUMNS", "OUTPUT_STATE", "FREQUENCY_CHANNELS", "UNIT_CONVENTIONS", "MODEL_NAME_OF",
           "UNIT_SUFFIXES", "QUANTITY_KIND", "UNITS_OF_KIND", "DIMENSIONLESS_NAMES", "LINEAR_SUFFIX",
           "FREQUENCY_RESPONSE_COLUMNS", "STEP_INFO_NAMES", "CHANNEL_UNIT_NAMES", "LABEL_NAMES", "COMPLEX_NAMES",
           "unit_of", "SHORT_OF_MODEL_NAME", "model_name", "short_name", "short_names"]

#: The two decoupled linear subsystems.
SUBSYSTEMS = ("longitudinal", "lateral")
#: The control surfaces an input can drive.
SURFACES = ("elevator", "aileron", "rudder")
#: Which linear subsystem each surface drives.
SUBSYSTEM_OF_SURFACE = {"elevator": "longitudinal", "aileron": "lateral", "rudder": "lateral"}

#: The airframe modes, in report order.
MODES = ("short_period", "phugoid", "dutch_roll", "roll", "spiral")
#: The slow real root of the altitude-coupled longitudinal model (density gradient).
HEIGHT_MODE = "height"
#: Modes that are a complex pair (wn_rad_s, zeta); the others are real roots (tau_s).
OSCILLATORY_MODES = ("short_period", "phugoid", "dutch_roll")
REAL_MODES = ("roll", "spiral")
#: The modes of each subsystem (the altitude-coupled longitudinal model adds the height mode).
MODES_OF_SUBSYSTEM = {"longitudinal": ("short_period", "phugoid"), "lateral": ("dutch_roll", "roll", "spiral")}
#: ... with the height mode: every root a subsystem can have.
SUBSYSTEM_MODES = {"longitudinal": ("short_period", "phugoid", HEIGHT_MODE),
                   "lateral": ("dutch_roll", "roll", "spiral")}
#: The quantities that describe each mode (a pair: natural frequency and damping; a real root:
#: its time constant).
MODE_QUANTITIES = {m: (("wn_rad_s", "zeta") if m in OSCILLATORY_MODES else ("tau_s",)) for m in MODES}

#: State names of the linear models (SI inside: m/s, rad, rad/s, m), in order.
LONGITUDINAL_STATES = ("V", "alpha", "theta", "q")
LATERAL_STATES = ("beta", "p", "r", "phi", "psi")
#: The altitude state of the altitude-coupled longitudinal model.
ALTITUDE_STATE = "h"
#: SI unit of each state.
STATE_UNITS = {"V": "m/s", "alpha": "rad", "theta": "rad", "q": "rad/s", "h": "m",
               "beta": "rad", "p": "rad/s", "r": "rad/s", "phi": "rad", "psi": "rad"}

#: Time column of every history [s].
TIME_COLUMN = "t_s"
#: History column of each state: deviations from trim, angles in deg, rates in deg/s.
COLUMN_OF_STATE = {"V": "u_mps", "alpha": "alpha_deg", "theta": "theta_deg", "q": "q_dps", "h": "h_m",
                   "beta": "beta_deg", "p": "p_dps", "r": "r_dps", "phi": "phi_deg", "psi": "psi_deg"}
STATE_OF_COLUMN = {c: s for s, c in COLUMN_OF_STATE.items()}
#: The state columns in the runner's order, and the surface deflections [deg].
STATE_HISTORY_COLUMNS = ("u_mps", "alpha_deg", "theta_deg", "q_dps", "beta_deg", "p_dps", "r_dps",
                         "phi_deg", "psi_deg", "h_m")
SURFACE_COLUMNS = tuple(f"{s}_deg" for s in SURFACES)
#: Every column of a time history, in the runner's order.
HISTORY_COLUMNS = (TIME_COLUMN,) + STATE_HISTORY_COLUMNS + SURFACE_COLUMNS
#: Unit of each history column.
COLUMN_UNIT = {"t_s": "s", "u_mps": "m/s", "alpha_deg": "deg", "theta_deg": "deg", "q_dps": "deg/s",
               "h_m": "m", "beta_deg": "deg", "p_dps": "deg/s", "r_dps": "deg/s", "phi_deg": "deg",
               "psi_deg": "deg", **{c: "deg" for c in SURFACE_COLUMNS}}
#: Transfer-function output names that differ from the state names (u is the speed state V).
OUTPUT_STATE = {"u": "V"}
#: The frequency-domain channels (output, input) every sweep validates.
FREQUENCY_CHANNELS = (("u", "elevator"), ("alpha", "elevator"), ("theta", "elevator"), ("q", "elevator"),
                      ("p", "aileron"), ("r", "aileron"), ("beta", "rudder"), ("r", "rudder"))

# --------------------------------------------------------------------------- the data schema
#: The units of the output files (docs/data.md states them for users):
#:
#: * series and tables -- time histories, frequency responses, step metrics, the report's tables,
#:   summary.json, sweep/batch tables and ``export --run``: SI, angles in degrees (deg, deg/s);
#: * state-space models -- ``export`` of A, B, C, D: SI and radians (the states the matrices act on),
#:   each state, input and output named with its unit (:data:`MODEL_NAME_OF`);
#: * JSBSim's own properties (ft, slug, lbf, rad) never reach a file: :mod:`rq4verify.nonlinear`
#:   converts them where it reads them.
UNIT_CONVENTIONS = {
    "series": "SI, angles in degrees (deg, deg/s); the unit is the suffix of every column name",
    "models": "SI and radians (m/s, rad, rad/s, m); states, inputs and outputs named with their unit",
}

#: Column of each state in a model export (SI and rad): speed is ``u`` in every file.
MODEL_NAME_OF = {"V": "u_mps", "alpha": "alpha_rad", "theta": "theta_rad", "q": "q_rad_s", "h": "h_m",
                 "beta": "beta_rad", "p": "p_rad_s", "r": "r_rad_s", "phi": "phi_rad", "psi": "psi_rad",
                 "elevator": "elevator_rad", "aileron": "aileron_rad", "rudder": "rudder_rad",
                 "throttle": "throttle"}
#: The quantity behind each model name (``u_mps`` -> ``V``): the short names the code keys on.
SHORT_OF_MODEL_NAME = {v: k for k, v in MODEL_NAME_OF.items()}


def model_name(name: str) -> str:
    """The linear models' name of a state, input or output: the python-control signal label of
    every ``StateSpace`` this package builds, the export's and the files' (unit in the name).

    Takes a short name (``alpha``, ``u`` or ``V``, ``elevator``) or a model name (returned as is).

    >>> model_name("alpha"), model_name("u"), model_name("q_rad_s"), model_name("throttle")
    ('alpha_rad', 'u_mps', 'q_rad_s', 'throttle')
    """
    return MODEL_NAME_OF.get(OUTPUT_STATE.get(name, name), name)


def short_name(label: str) -> str:
    """The short name (``V``, ``alpha``, ``elevator``) of a model name (``u_mps``, ``alpha_rad``); a
    short name, or a label of another model (FGLinearization's own), is returned as is.

    >>> short_name("u_mps"), short_name("alpha_rad"), short_name("alpha")
    ('V', 'alpha', 'alpha')
    """
    return SHORT_OF_MODEL_NAME.get(label, label)


def short_names(labels) -> list:
    """:func:`short_name` of each label (``sys.state_labels``, ...)."""
    return [short_name(x) for x in labels]

#: Unit suffixes of names, longest first (a name ends in one of them, or is dimensionless).
UNIT_SUFFIXES = (("_g_per_rad", "g/rad"), ("_per_g_s2", "1/(g s^2)"), ("_rad2_s2", "rad^2/s^2"),
                 ("_rad_s2", "rad/s^2"), ("_rad_s", "rad/s"), ("_kg_m3", "kg/m^3"), ("_per_s", "1/s"),
                 ("_mps2", "m/s^2"), ("_dps", "deg/s"), ("_deg", "deg"), ("_rad", "rad"), ("_mps", "m/s"),
                 ("_pct", "%"), ("_db", "dB"), ("_kt", "kt"), ("_hz", "Hz"), ("_Pa", "Pa"), ("_N", "N"),
                 ("_m", "m"), ("_s", "s"))

#: The kind of each quantity a name can end in before its unit (``analytic_alpha_deg``: alpha), and
#: the units a kind takes: a name whose quantity is listed must carry a unit of its kind.
QUANTITY_KIND = {
    "t": "time", "time": "time", "tau": "time", "u": "speed", "speed": "speed", "h": "length",
    "altitude": "length",
    **{s: "angle" for s in ("alpha", "theta", "beta", "phi", "psi", "elevator", "aileron", "rudder", "phase")},
    **{s: "rate" for s in ("q", "p", "r", "omega", "wn")},
    "magnitude": "level", "overshoot": "ratio", "undershoot": "ratio", "n_alpha": "load_factor_gradient",
}
UNITS_OF_KIND = {"time": ("s",), "speed": ("m/s", "kt"), "length": ("m",), "angle": ("deg", "rad"),
                 "rate": ("deg/s", "rad/s"), "level": ("dB",), "ratio": ("%",),
                 "load_factor_gradient": ("g/rad",)}
#: Quantities without a unit: ratios and flags (also as the last word: ``short_period_zeta``).
DIMENSIONLESS_NAMES = ("coherence", "random_error", "usable", "zeta", "throttle", "mach", "passed",
                       "normalized")
#: Columns that label a row rather than measure (verdicts, names, classes, JSBSim's integrator codes).
LABEL_NAMES = ("record", "model", "channel", "unit", "case", "status", "reason", "key", "worst_check",
               "fq_category", "fq_class", "name", "aircraft", "condition", "codes", "integrators", "cause",
               "fcs_class")
#: Complex roots written as ``[re, im]`` in JSON: their unit is the s-plane's [1/s] (the name is the
#: textbook's, kept since the first schema).
COMPLEX_NAMES = {"eigenvalue": "1/s", "root": "1/s", "linear_root": "1/s"}
#: A column of the linear model's response beside the nonlinear one (``q_dps_linear``).
LINEAR_SUFFIX = "_linear"

#: The columns of every frequency-response table (``run``'s ``histories/frequency_response_*.csv``,
#: ``bode --out``'s ``<channel>.csv``): omega [rad/s], |H| [dB of the series units per deg of input],
#: the unwrapped phase [deg], the coherence gamma^2, the normalized random error of |H| and whether
#: the point is coherent enough to fit (``coherence >= coherence_min``).
FREQUENCY_RESPONSE_COLUMNS = ("omega_rad_s", "magnitude_db", "phase_deg", "coherence", "random_error",
                              "usable")

#: The step metrics of python-control's ``step_info`` (MATLAB ``stepinfo``) under their names here;
#: ``peak`` (largest |y|) and ``steady_state`` are in the unit of the channel they belong to.
STEP_INFO_NAMES = {"RiseTime": "rise_time_s", "SettlingTime": "settling_time_s",
                   "Overshoot": "overshoot_pct", "Undershoot": "undershoot_pct", "Peak": "peak",
                   "PeakTime": "peak_time_s", "SteadyStateValue": "steady_state"}
#: Names whose unit is the one of the channel they describe (the channel's name carries it).
CHANNEL_UNIT_NAMES = ("peak", "steady_state")


def unit_of(name: str) -> str:
    """The unit of column or field ``name`` by the naming rule.

    ``"-"`` for a dimensionless one (:data:`DIMENSIONLESS_NAMES`, also as the last word; a MIL-F-8785C
    ``*_level``; a count ``n_*``; a relative error ``*_rel``), ``"label"`` for a
    :data:`LABEL_NAMES` column, ``"channel"`` for :data:`CHANNEL_UNIT_NAMES` (the unit of the
    channel beside it), the unit of a :data:`COMPLEX_NAMES` root; otherwise the unit suffix of :data:`UNIT_SUFFIXES`, which must be one
    :data:`UNITS_OF_KIND` allows for the quantity before it (:data:`QUANTITY_KIND`, the whole
    stem or its last words). :data:`LINEAR_SUFFIX` (the linear model's column) is ignored.

    >>> unit_of("q_dps_linear"), unit_of("omega_rad_s"), unit_of("analytic_short_period_zeta")
    ('deg/s', 'rad/s', '-')

    Raises
    ------
    KeyError
        ``name`` follows none of these rules, or its unit does not fit its quantity (``alpha_m``).
    """
    base = name[: -len(LINEAR_SUFFIX)] if name.endswith(LINEAR_SUFFIX) else name
    base = base[: -len("_range")] if base.endswith("_range") else base     # [lo, hi] of a quantity
    last = base.rsplit("_", 1)[-1]
    if base in DIMENSIONLESS_NAMES or last in DIMENSIONLESS_NAMES or base.endswith(("_level", "_rel")) \
            or base.startswith("n_"):
        return "-"
    if base in LABEL_NAMES:
        return "label"
    if base in COMPLEX_NAMES:
        return COMPLEX_NAMES[base]
    if base in CHANNEL_UNIT_NAMES:
        return "channel"
    for suffix, unit in UNIT_SUFFIXES:
        if base.endswith(suffix) and len(base) > len(suffix):
            stem = base[: -len(suffix)]
            kind = next((QUANTITY_KIND[k] for k in sorted(QUANTITY_KIND, key=len, reverse=True)
                         if stem == k or stem.endswith("_" + k)), None)
            if kind is None or unit in UNITS_OF_KIND[kind]:
                return unit
            raise KeyError(f"'{name}': unit {unit} is not one of a {kind} ({', '.join(UNITS_OF_KIND[kind])})")
    raise KeyError(f"'{name}' is not a name of rq4verify.vocabulary: no unit suffix of UNIT_SUFFIXES and "
                   f"not one of DIMENSIONLESS_NAMES or LABEL_NAMES")
