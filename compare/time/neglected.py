"""The lateral model's own nonlinear error, estimated from its leading neglected terms (issue 11).

The lateral model (:func:`rq4verify.linear.model.lateral_statespace`) linearizes the gravity
and attitude kinematics about wings level:

* side force: m V beta' = ... + m g cos(theta0) sin(phi)  -> kept as phi
  (Etkin & Reid, *Dynamics of Flight*, 3rd ed. 1996, eq. 4.9,18 and 4.9,19);
* phi' = p + (q sin(phi) + r cos(phi)) tan(theta)          -> kept as p + r tan(theta0);
* psi' = (q sin(phi) + r cos(phi)) / cos(theta)            -> kept as r / cos(theta0).

The terms it drops, evaluated along the LINEAR response (first Picard iterate), are a forcing
d(t) of the same linear model; its response e(t) = int e^{A(t-s)} d(s) ds is the leading
nonlinear error of every channel, including the channels whose own motion is small:

* d_beta = (g cos(theta0) / V) (sin(phi) - phi)      [rad/s]
* d_phi  = r tan(theta0) (cos(phi) - 1)              [rad/s]
* d_psi  = r (cos(phi) - 1) / cos(theta0)            [rad/s]

(q = 0 in the lateral model: the pitch rate of a banked turn is a longitudinal coupling this
estimate leaves out.) The estimate of a channel's NRMSE over [0, T] is
RMS(e over [0, T]) / peak-to-peak(y_lin over [0, T]) (the NRMSE of ``tolerances.toml``).

This is a diagnostic, not yet a window rule of the checks (:func:`channel_error_estimate`).
Measured against JSBSim (747 FC9, AB3 at 1/120 s, no-input baseline subtracted, NRMSE over the
run's lateral window): 0.1 deg rudder step (24.6 s, phi to 5.7 deg) beta 0.054 % measured,
0.036 % estimated; p 0.048 / 0.035 %; r 0.060 / 0.043 %; psi 0.034 / 0.096 % (the turn's q,
left out, cancels part of the r (cos phi - 1) term); 1 deg aileron step (30.6 s) beta 0.108 /
0.063 %. But the 1 deg rudder step (3.9 s window) measured beta 0.080 % against 0.004 %: over a
short window other dropped terms (alpha-beta products, dynamic pressure) lead, so the estimate
does not yet bound every channel's error and is not used to end windows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
import pandas as pd

from rq4verify.linear.model import LinearModel
from rq4verify.vocabulary import short_names

__all__ = ["NeglectedError", "lateral_neglected_error", "channel_error_estimate"]

_COLS = {"beta": "beta_deg", "p": "p_dps", "r": "r_dps", "phi": "phi_deg", "psi": "psi_deg"}


@dataclass(frozen=True, eq=False)
class NeglectedError:
    """The estimated nonlinear error e(t) of each lateral channel along a linear response.

    ``error``: DataFrame of ``t_s`` and the lateral columns (deg, deg/s) of e(t);
    ``nrmse``: {column: running NRMSE estimate over [0, t] [-], an array on ``t_s``}.
    """

    error: pd.DataFrame
    nrmse: dict

    def to_dict(self) -> dict:
        return {c: float(v[-1]) for c, v in self.nrmse.items()}


def lateral_neglected_error(model: LinearModel, linear: pd.DataFrame) -> NeglectedError:
    """:class:`NeglectedError` of the lateral ``linear`` response (runner columns, from 0 s).

    The forcing (module doc) is evaluated on the samples of ``linear`` and held linearly
    between them; e(t) is the response of the lateral model (states beta, p, r, phi, psi [rad,
    rad/s]) to it from e(0) = 0.
    """
    sys = model.lateral
    trim = model.trim
    V, g = trim.condition.speed_mps, trim.condition.gravity_mps2
    th0 = trim.theta_rad
    t = linear["t_s"].to_numpy()
    phi = np.radians(linear["phi_deg"].to_numpy())
    r = np.radians(linear["r_dps"].to_numpy())
    states = short_names(sys.state_labels)
    d = np.zeros((len(states), t.size))
    d[states.index("beta")] = g * math.cos(th0) / V * (np.sin(phi) - phi)
    d[states.index("phi")] = r * math.tan(th0) * (np.cos(phi) - 1.0)
    if "psi" in states:
        d[states.index("psi")] = r * (np.cos(phi) - 1.0) / math.cos(th0)
    n = len(states)
    forced = ct.ss(np.asarray(sys.A), np.eye(n), np.eye(n), np.zeros((n, n)))
    e = ct.forced_response(forced, T=t, U=d).outputs
    out = {"t_s": t}
    nrmse = {}
    for i, s in enumerate(states):
        col = _COLS[s]
        f = math.degrees(1.0)
        out[col] = e[i] * f
        y = linear[col].to_numpy()
        k = np.arange(1, t.size + 1)
        rms = np.sqrt(np.cumsum((e[i] * f) ** 2) / k)
        ptp = np.maximum.accumulate(y) - np.minimum.accumulate(y)
        with np.errstate(divide="ignore", invalid="ignore"):
            nrmse[col] = np.where(ptp > 0, rms / ptp, 0.0)
    return NeglectedError(pd.DataFrame(out), nrmse)


def channel_error_estimate(model: LinearModel, linear: pd.DataFrame, end_s: float) -> dict:
    """{column: estimated NRMSE [-] over [0, end_s]} of the lateral channels (module doc)."""
    est = lateral_neglected_error(model, linear)
    t = linear["t_s"].to_numpy()
    k = int(np.searchsorted(t, end_s - 1e-9, side="right")) - 1
    return {c: float(v[max(k, 0)]) for c, v in est.nrmse.items()}
