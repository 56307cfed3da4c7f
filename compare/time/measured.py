"""A JSBSim model's run against the linear plant driven by the MEASURED surface positions.

A JSBSim model's surfaces are not its commands: the FCS gears them, may lag or rate-limit them, and
may feed the state back (a yaw damper, a fly-by-wire law). The plant comparison therefore drives
the linear model with the surfaces JSBSim logged (``fcs/*-pos-rad`` of each control's reference
surface, in this project's signs: :class:`~rq4verify.nonlinear.jsbsim_runner.JsbsimSimulator`),
every surface of the input's subsystem (an aileron step's rudder moved by a yaw damper included):
gearing, actuators and feedback are then outside the comparison, and the plant is compared open
loop.

Timing: the runner logs a sample before each step, so the surface logged at step k is the one the
FCS computed in step k-1 from the command of step k-1 (and the state it saw): exactly what a
command-driven linear reference sees one frame late (:mod:`rq4verify.compare.time.simulation`).
The measured surfaces therefore drive the model with no further delay (``input_delay_steps=0``),
sampled at every integration step (the record logs every step).

:func:`thrust_corrected_nrmse` measures what the engine's own dynamics do to a comparison: the
same linear response with the difference between the measured thrust and the steady-state
thrust law of the linear model (dT/dV u + dT/dh dh, the extraction's) added as a thrust input.
:func:`extra_surface_share` measures the FCS's other surfaces (flaps, leading-edge devices,
spoilers the FCS moves by itself): their moment against the reference surface's.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
from scipy.signal import cont2discrete

from rq4verify.linear.signals import STATE_COLUMNS, SUBSYSTEM_OF_SURFACE, SURFACES, InputSignal
from rq4verify.vocabulary import short_names

from .metrics import RunComparison, channel_agreement, compare_run

__all__ = ["SURFACE_COLUMN", "measured_inputs", "compare_measured", "thrust_corrected_nrmse", "coupled_nrmse",
           "extra_surface_share", "excited_ranges"]

#: The history column of each surface's measured position [deg, this project's signs].
SURFACE_COLUMN = {s: f"{s}_deg" for s in SURFACES}


def measured_inputs(history: pd.DataFrame, subsystem: str) -> tuple:
    """Sampled :class:`InputSignal` of every surface of ``subsystem`` from the logged positions [rad]."""
    t = tuple(history["t_s"].to_numpy().tolist())
    return tuple(InputSignal(s, "sampled", times_s=t,
                             values_rad=tuple(np.radians(history[SURFACE_COLUMN[s]].to_numpy()).tolist()))
                 for s in SURFACES if SUBSYSTEM_OF_SURFACE[s] == subsystem)


def compare_measured(history: pd.DataFrame, dt_s: float, command, model, model_label: str, classes, rules, *,
                     condition_name: str = "", input_hold: str = "foh", windows: dict | None = None) -> RunComparison:
    """``history`` against ``model`` driven by the measured surfaces of ``command``'s subsystem.

    ``command``: the :class:`InputSignal` flown through the surface command (its surface, kind and
    amplitude name the comparison). ``history`` must be logged at every integration step.
    """
    sub = SUBSYSTEM_OF_SURFACE[command.surface]
    inputs = measured_inputs(history, sub)
    # the commanded surface first: compare_run names the comparison after its first input
    inputs = tuple(sorted(inputs, key=lambda i: i.surface != command.surface))
    cmp = compare_run(history, dt_s, inputs, model, model_label, classes, rules, condition_name=condition_name,
                      input_delay_steps=0, windows=windows, input_hold=input_hold)
    amp = abs(math.degrees(command.amplitude_rad))
    return dataclasses.replace(cmp, kind=command.kind, amplitude_deg=amp,
                               label=f"{command.surface} {command.kind} {amp:g} deg (measured surfaces)")


def _discrete_response(A, B, t_s, u: np.ndarray, dt_s: float, hold: str) -> np.ndarray:
    """States at ``t_s`` of x' = A x + B u, u sampled at every step (n_in x n_steps)."""
    Ad, Bd, _, _, _ = cont2discrete((A, B, np.eye(A.shape[0]), np.zeros((A.shape[0], B.shape[1]))), dt_s,
                                    method=hold)
    n = u.shape[1]
    x = np.zeros((n, A.shape[0]))
    Bu = (Bd @ u).T
    for k in range(n - 1):
        x[k + 1] = Ad @ x[k] + Bu[k]
    k_out = np.rint(np.asarray(t_s) / dt_s).astype(int)
    return x[k_out]


def thrust_corrected_nrmse(cmp: RunComparison, model, dt_s: float, thrust_error_N: np.ndarray,
                           thrust_per_throttle_N: float) -> dict:
    """``{channel: NRMSE}`` of an elevator comparison once the thrust error is added to the model.

    ``thrust_error_N``: measured thrust deviation minus the linear model's steady-state thrust law
    at the measured speed and height [N], at every step of the history; ``thrust_per_throttle_N``:
    the linear model's dT/d(throttle) [N] (its ``throttle`` input's thrust).
    """
    sys = model.longitudinal
    if "throttle" not in short_names(sys.input_labels) or not thrust_per_throttle_N:
        return {}
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    j = short_names(sys.input_labels).index("throttle")
    t = cmp.linear["t_s"].to_numpy()
    u = (np.asarray(thrust_error_N) / thrust_per_throttle_N)[None, :]
    dx = _discrete_response(A, B[:, [j]], t, u, dt_s, cmp.input_hold)
    C = np.asarray(sys.C)
    dy = dx @ C.T
    out = {}
    for c in cmp.channels:
        state = next(s for s in short_names(sys.output_labels) if STATE_COLUMNS[s][0] == c.channel)
        i = short_names(sys.output_labels).index(state)
        lin = cmp.linear[c.channel].to_numpy() + dy[:, i] * STATE_COLUMNS[state][1]
        out[c.channel] = channel_agreement(t, lin, cmp.nonlinear[c.channel].to_numpy(), c.channel,
                                           c.window, None).nrmse
    return out


#: The longitudinal and lateral states of the coupled 9-state model (its cross blocks are the coupling).
_LON9, _LAT9 = ("V", "alpha", "theta", "q"), ("beta", "p", "r", "phi", "psi")


def coupled_nrmse(cmp: RunComparison, rigid_body, dt_s: float, speed_mps: float) -> dict:
    """``{channel: NRMSE}`` of the channels of ``cmp`` once the coupling of the subsystems is added
    to its linear response.

    The coupling's contribution: the coupled 9-state model ``rigid_body``
    (:func:`rq4verify.linear.rigid_body.rigid_body_statespace`: states V, alpha, theta, q, beta, p,
    r, phi, psi; inputs elevator, aileron, rudder [rad], ...) driven by every measured surface, minus
    the same model with its longitudinal-lateral cross blocks removed (what an asymmetric mass or a
    propeller's moments add); the height's from the kinematics of level flight,
    dh/dt = V0 (theta - alpha), V0 = ``speed_mps`` [m/s]. Added to ``cmp.linear`` (superposition:
    both are linear)."""
    A, B = np.asarray(rigid_body.A), np.asarray(rigid_body.B)
    states = short_names(rigid_body.state_labels)
    inputs = short_names(rigid_body.input_labels)
    h = cmp.nonlinear
    t = h["t_s"].to_numpy()
    u = np.zeros((len(inputs), len(t)))
    for j, name in enumerate(inputs):
        if name in SURFACE_COLUMN:
            u[j] = np.radians(h[SURFACE_COLUMN[name]].to_numpy())
    lon = [states.index(s) for s in _LON9]
    lat = [states.index(s) for s in _LAT9]
    A_dec = A.copy()
    A_dec[np.ix_(lon, lat)] = 0.0
    A_dec[np.ix_(lat, lon)] = 0.0
    B_dec = B.copy()
    for j, name in enumerate(inputs):
        if name in SUBSYSTEM_OF_SURFACE:
            B_dec[lat if SUBSYSTEM_OF_SURFACE[name] == "longitudinal" else lon, j] = 0.0
    dx = (_discrete_response(A, B, t, u, dt_s, cmp.input_hold)
          - _discrete_response(A_dec, B_dec, t, u, dt_s, cmp.input_hold))
    delta = {}
    for s_name in states:
        col = STATE_COLUMNS.get(s_name)
        if col is not None:
            delta[col[0]] = dx[:, states.index(s_name)] * col[1]
    if "h_m" in h:
        rate = speed_mps * (dx[:, states.index("theta")] - dx[:, states.index("alpha")])
        delta["h_m"] = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    out = {}
    for c in cmp.channels:
        if c.channel not in delta:
            continue
        lin = cmp.linear[c.channel].to_numpy() + delta[c.channel]
        out[c.channel] = channel_agreement(t, lin, h[c.channel].to_numpy(), c.channel, c.window, None).nrmse
    return out


def extra_surface_share(history: pd.DataFrame, columns: dict, reference_column: str,
                        reference_derivative: float) -> float:
    """Largest |moment of the other surfaces| over the largest |moment of the reference surface| [-].

    ``columns``: history column of each other surface -> its derivative of the axis' moment
    coefficient per unit of the column; ``reference_column`` [deg] and ``reference_derivative``
    [1/rad]: the reference surface's.
    """
    ref = np.radians(history[reference_column].to_numpy()) * reference_derivative
    other = sum((history[c].to_numpy() * d for c, d in columns.items() if c in history), np.zeros(len(history)))
    top = float(np.max(np.abs(ref)))
    return float(np.max(np.abs(other))) / top if top > 0 else 0.0


def excited_ranges(history: pd.DataFrame, window_end_s: float, speed_mps: float) -> dict:
    """``{state: (lowest, highest) deviation}`` [rad, rad/s, m/s] over the window: the range the
    flight excited (the extraction's state names)."""
    w = history["t_s"].to_numpy() <= window_end_s + 1e-9
    out = {}
    for state, col, f in (("alpha", "alpha_deg", math.radians(1.0)), ("beta", "beta_deg", math.radians(1.0)),
                          ("p", "p_dps", math.radians(1.0)), ("q", "q_dps", math.radians(1.0)),
                          ("r", "r_dps", math.radians(1.0)), ("V", "u_mps", 1.0)):
        if col in history:
            v = history[col].to_numpy()[w] * f
            out[state] = (float(np.min(v)), float(np.max(v)))
    return out
