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
           "HISTORY_COLUMNS", "OUTPUT_STATE", "FREQUENCY_CHANNELS"]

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
