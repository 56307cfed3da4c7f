"""The linear model flown like JSBSim: at JSBSim's trim, sampled on the run's grid.

The same input is flown in JSBSim (:mod:`rq4verify.nonlinear.runner`) and through the
linear model built **at JSBSim's trim** (:func:`model_at_trim`: the analytic
model at the condition with the density and gravity JSBSim used), sampled on
the nonlinear run's output grid and returned as a DataFrame with the runner's
columns (deviations from trim, units in the names; :mod:`rq4verify.linear.signals`).

How the linear response is sampled
----------------------------------
JSBSim samples each command once per integration step (``dt`` = 1/120 s) and
integrates with explicit schemes (:mod:`rq4verify.nonlinear.integration`), so the
linear model is discretized exactly on the same step and driven by the same samples,
with the hold the integrator implies:

* a command set before frame k changes the accelerations computed in frame k, which
  ``FGPropagate`` integrates only in frame k+1: the input acts **one frame late**
  (``input_delay_steps=1``, default);
* an Adams-Bashforth scheme (the validation set, AB3) integrates the polynomial through
  the last derivative samples, i.e. it sees the command samples joined by straight
  lines: a **first-order hold** (``hold="foh"``, :func:`scipy.signal.cont2discrete`'s
  triangle hold). Rectangular Euler (JSBSim's default on the body rates) integrates each
  sample over the whole frame: a **zero-order hold** (``hold="zoh"``).

Measured (issue 12 study, section 2b; 0.1 deg steps at the mission condition, AB3 at
1/120 s): NRMSE of p after an aileron step 0.271 % against ZOH + 1 frame, 0.083 %
against FOH + 1 frame; r 0.139 % -> 0.004 %, q after an elevator step 0.456 % ->
0.108 %. With Euler, ZOH + 1 frame fits best (p 0.195 %, FOH 0.196 %, no delay 0.414 %).
"""

from __future__ import annotations

from typing import Sequence

import control as ct
import numpy as np
import pandas as pd
from scipy.signal import cont2discrete

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import LinearModel, build_linear_model
from rq4verify.linear.signals import STATE_COLUMNS, SUBSYSTEM_OF_SURFACE
from rq4verify.vocabulary import short_names

__all__ = ["model_at_trim", "linear_response", "subsystem", "steady_value"]


def model_at_trim(aircraft: AircraftData, condition: FlightCondition, density_kg_m3: float,
                  gravity_mps2: float, altitude_coupled: bool = False) -> LinearModel:
    """The analytic model at ``condition`` with JSBSim's trim density and gravity.

    Parameters
    ----------
    aircraft : AircraftData
        The data file.
    condition : FlightCondition
        Altitude [m] and true airspeed [m/s] of the trim.
    density_kg_m3 : float
        JSBSim's density at its trim [kg/m^3].
    gravity_mps2 : float
        JSBSim's gravity at its trim [m/s^2].
    altitude_coupled : bool
        Add the altitude state h [m].

    Returns
    -------
    LinearModel
        The analytic trim and model at those values, the model a JSBSim run is compared with.
    """
    cond = FlightCondition.from_isa(condition.altitude_m, condition.speed_kt,
                                    density_kg_m3=density_kg_m3, name=condition.name,
                                    gravity_mps2=gravity_mps2)
    return build_linear_model(aircraft, cond, altitude_coupled=altitude_coupled)


def subsystem(model: LinearModel, surface: str) -> ct.StateSpace:
    """The state-space subsystem (longitudinal or lateral) that ``surface`` drives."""
    try:
        return getattr(model, SUBSYSTEM_OF_SURFACE[surface])
    except KeyError:
        raise InputError(f"unknown surface '{surface}'; use elevator, aileron or rudder") from None


def linear_response(model: LinearModel, inputs: Sequence, t_s, dt_s: float, *,
                    input_delay_steps: int = 1, hold: str = "foh") -> pd.DataFrame:
    """The linear model's response to ``inputs`` on the sample times ``t_s``.

    Parameters
    ----------
    model : LinearModel
        The linear model flown.
    inputs : sequence of InputSignal
        Anything with ``surface`` and ``value_rad(t)``, all on one subsystem.
    t_s : array_like
        Output times [s], multiples of ``dt_s`` from 0.
    dt_s : float
        JSBSim's integration step [s]: the sample interval of the input.
    input_delay_steps : int
        Frames by which the input acts late (1 for JSBSim, see module doc).
    hold : {"foh", "zoh"}
        How the input samples are joined: first-order hold for JSBSim's multistep
        integrators, zero-order hold for Euler
        (:attr:`rq4verify.nonlinear.integration.IntegratorSet.input_hold`).

    Returns
    -------
    pandas.DataFrame
        ``t_s`` and the runner's columns of the subsystem's states (deviations:
        u_mps [m/s], angles [deg], rates [deg/s], h_m [m]) and the input
        columns ``<surface>_deg`` as applied (after the delay).

    Notes
    -----
    The discrete recursion x[k+1] = A_d x[k] + B_d u[k], y[k] = C_d x[k] + D_d u[k]
    (:func:`scipy.signal.cont2discrete`, ``zoh`` or ``foh``) is a plain loop:
    ``scipy.signal.dlsim`` and ``control.forced_response`` on the same discrete model
    give bit-identical outputs but take 159 ms against 120 ms for a 290 s run at 120 Hz
    (34 801 steps, 5 states); both loop in Python too. When the output times are every
    m-th step (the runner's output grid), the loop runs over the outputs only:
    x[k+m] = A_d^m x[k] + sum_i A_d^(m-1-i) B_d u[k+i], the inner sums vectorized
    (the same arithmetic regrouped: equal to the step loop to 1e-13 relative, 6x faster at
    20 Hz output on a 120 Hz grid).
    """
    inputs = tuple(inputs)
    if not inputs:
        raise InputError("linear_response needs at least one input")
    subs = {SUBSYSTEM_OF_SURFACE[i.surface] for i in inputs}
    if len(subs) != 1:
        raise InputError("inputs must all drive one subsystem (elevator, or aileron/rudder)")
    sys = subsystem(model, inputs[0].surface)
    t_s = np.asarray(t_s, dtype=float)
    k_out = np.rint(t_s / dt_s).astype(int)
    if np.any(np.abs(k_out * dt_s - t_s) > 1e-6 * dt_s + 1e-9):
        raise InputError("output times must be multiples of the integration step dt_s")
    n = int(k_out[-1]) + 1
    k = np.arange(n)
    u = np.zeros((sys.ninputs, n))
    labels = short_names(sys.input_labels)
    for i in inputs:
        u[labels.index(i.surface)] += i.value_rad((k - input_delay_steps) * dt_s)
    if hold not in ("zoh", "foh"):
        raise InputError(f"hold must be 'zoh' or 'foh', got '{hold}'")
    Ad, Bd, Cd, Dd, _ = cont2discrete((np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C),
                                       np.asarray(sys.D)), dt_s, method=hold)
    x = _states_at(Ad, (Bd @ u).T, k_out)
    y = x @ Cd.T + u[:, k_out].T @ Dd.T
    out = {"t_s": t_s}
    for idx, name in enumerate(short_names(sys.output_labels)):
        col, f = STATE_COLUMNS[name]
        out[col] = y[:, idx] * f
    for idx, name in enumerate(labels):
        out[f"{name}_deg"] = np.degrees(u[idx, k_out])
    return pd.DataFrame(out)



def _states_at(Ad: np.ndarray, Bu: np.ndarray, k_out: np.ndarray) -> np.ndarray:
    """x[k] at the steps ``k_out`` of x[k+1] = Ad x[k] + Bu[k], x[0] = 0 (see linear_response)."""
    n, ns = Bu.shape[0], Ad.shape[0]
    m = int(k_out[1] - k_out[0]) if k_out.size > 1 else 1
    if m > 1 and k_out[0] == 0 and np.all(np.diff(k_out) == m):
        nb = k_out.size - 1
        powers = [np.eye(ns)]
        for _ in range(m - 1):
            powers.append(Ad @ powers[-1])
        Am = Ad @ powers[-1]
        rev = np.stack(powers[::-1])                      # A^(m-1-i), i = 0..m-1
        c = np.einsum("ipq,jiq->jp", rev, Bu[:nb * m].reshape(nb, m, ns))
        x = np.zeros((k_out.size, ns))
        for j in range(nb):
            x[j + 1] = Am @ x[j] + c[j]
        return x
    x = np.zeros((n, ns))
    for j in range(n - 1):
        x[j + 1] = Ad @ x[j] + Bu[j]
    return x[k_out]


def steady_value(sys: ct.StateSpace, state: str, input_name: str, final_input_rad: float):
    """DC gain x final input [SI] of ``state``, or None when the subsystem is not asymptotically
    stable (psi, a pure integral, is left out of the stability test and has no steady value)."""
    keep = [i for i, s in enumerate(short_names(sys.state_labels)) if s != "psi"]
    A = np.asarray(sys.A)[np.ix_(keep, keep)]
    if state == "psi" or np.any(np.linalg.eigvals(A).real >= 0.0):
        return None
    B = np.asarray(sys.B)[keep, short_names(sys.input_labels).index(input_name)]
    x_ss = -np.linalg.solve(A, B) * final_input_rad
    names = [short_names(sys.state_labels)[i] for i in keep]
    return float(x_ss[names.index(state)])
