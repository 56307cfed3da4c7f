"""The linear model integrated the way JSBSim integrates it: predicted discrete roots.

JSBSim does not solve the continuous model; it steps it with explicit multistep
schemes, one per group of states (:mod:`rq4verify.nonlinear.integration`). What a
nonlinear run identifies are therefore the roots of a *discrete* system. This module
predicts them, so the pipeline can state the bias of an integrator set and check it.

Two predictions of a continuous eigenvalue lambda:

* **principal root** of one scheme (:func:`principal_root`): the root mu of the
  characteristic polynomial rho(mu) - h lambda sigma(mu), h = dt, nearest to e^{h lambda},
  as s = ln(mu)/dt (Hairer, Norsett & Wanner, *Solving ODEs I*, 1993, III.2, eq. 2.6);
  for Euler s = ln(1 + lambda dt)/dt. The other roots are the parasitic ones
  (:func:`parasitic_radius`): the method's start-up transients, which must have decayed
  before a free response is fitted.
* **companion model** (:func:`predicted_modes`): the whole linear model stepped as
  ``FGPropagate::Run`` does it: body rates (p, q, r) with the rotational-rate scheme, the
  flight path (V, gamma = theta - alpha, chi = beta + psi - phi sin alpha_0) with the
  translational-rate scheme, attitude (theta, phi, psi) with the rotational-position scheme
  and h with the translational-position scheme, every derivative evaluated at state n and
  the derivative history d_{n-1..n-3} kept as state; plus JSBSim's one-frame lag of
  alpha-dot (``FGAuxiliary`` differentiates the previous frame's accelerations):
  d_n = A0 x_n + b alphadot_{n-1}. Its eigenvalues mu give s = ln(mu)/dt.

Measured against JSBSim at the RQ-4A's two conditions (issue 12 study, section 1): the
companion model predicts every identified mode of every integrator set to 1e-5 in zeta and
0.002 % in omega_n and tau; the scalar Euler root predicts JSBSim's defaults to 2e-5 (mission)
/ 6e-5 (seed) in zeta.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from rq4verify.linear.model import longitudinal_statespace
from rq4verify.linear.modes import Mode
from rq4verify.nonlinear.integration import SCHEMES, IntegratorSet, Scheme
from rq4verify.vocabulary import short_names

__all__ = ["characteristic_roots", "principal_root", "parasitic_radius", "companion_matrix",
           "predicted_modes", "discrete_frequency_response", "integration_error"]

#: Companion-model group of each JSBSim integrator (index into IntegratorSet.codes).
_ROT_RATE, _TRANS_RATE, _ROT_POS, _TRANS_POS = 0, 1, 2, 3


def _scheme(scheme) -> Scheme:
    return scheme if isinstance(scheme, Scheme) else SCHEMES[int(scheme)]


def characteristic_roots(lam: complex, dt_s: float, scheme) -> np.ndarray:
    """Roots mu of mu^k - mu^(k-1) - h lambda sum_j beta_j mu^(k-1-j) (k-step explicit scheme)."""
    beta = _scheme(scheme).coefficients
    h = complex(lam) * dt_s
    poly = np.zeros(len(beta) + 1, dtype=complex)
    poly[0], poly[1] = 1.0, -1.0
    for j, bj in enumerate(beta):
        poly[1 + j] -= h * bj
    return np.roots(poly) if len(beta) > 1 else np.array([1.0 + h * beta[0]])


def principal_root(lam: complex, dt_s: float, scheme) -> complex:
    """The root [1/s] a scheme shows for ``lam`` [1/s] at step ``dt_s`` [s]: ln(mu)/dt.

    Euler: ln(1 + lam dt)/dt exactly (:func:`rq4verify.compare.time.modefit.euler_root`).
    """
    mus = characteristic_roots(lam, dt_s, scheme)
    mu = mus[np.argmin(np.abs(mus - np.exp(complex(lam) * dt_s)))]
    return complex(np.log(mu) / dt_s)


def parasitic_radius(lam: complex, dt_s: float, scheme) -> float:
    """Largest |mu| of the parasitic roots (0 for a one-step scheme); > 1 means unstable."""
    mus = characteristic_roots(lam, dt_s, scheme)
    if mus.size < 2:
        return 0.0
    principal = np.argmin(np.abs(mus - np.exp(complex(lam) * dt_s)))
    return float(np.max(np.abs(np.delete(mus, principal))))


def companion_matrix(A0, groups, integrators: IntegratorSet, dt_s: float, T=None,
                     alphadot_row=None, alphadot_index: int | None = None) -> np.ndarray:
    """One frame of the JSBSim-stepped linear model, acting on [x_n, d_{n-1}, d_{n-2}, d_{n-3}].

    Parameters
    ----------
    A0 : (n, n) array
        Continuous state matrix (without the alpha-dot terms if ``alphadot_row`` is given).
    groups : sequence of int
        Integrator group (0 rot. rate, 1 trans. rate, 2 rot. position, 3 trans. position)
        of each coordinate of z = T x.
    T : (n, n) array, optional
        z = T x, the coordinates JSBSim integrates (identity if None).
    alphadot_row, alphadot_index
        d_n = A0 x_n + alphadot_row * d_{n-1}[alphadot_index]: the one-frame alpha-dot lag.
    """
    A0 = np.asarray(A0, dtype=float)
    n = A0.shape[0]
    T = np.eye(n) if T is None else np.asarray(T, dtype=float)
    Ti = np.linalg.inv(T)
    beta = np.zeros((4, n))
    for i, g in enumerate(groups):
        coef = SCHEMES[integrators.codes[g]].coefficients
        beta[:len(coef), i] = coef
    M = [Ti @ np.diag(beta[j]) @ T for j in range(4)]
    Dn = np.zeros((n, 4 * n))
    Dn[:, :n] = A0
    if alphadot_row is not None:
        Dn[:, n + alphadot_index] += alphadot_row
    Phi = np.zeros((4 * n, 4 * n))
    Phi[:n, :n] = np.eye(n)
    Phi[:n] += dt_s * M[0] @ Dn          # x_{n+1} = x_n + dt sum_j M_j d_{n-j}
    for j in range(1, 4):
        Phi[:n, n * j:n * (j + 1)] += dt_s * M[j]
    Phi[n:2 * n] = Dn                    # history shift
    Phi[2 * n:3 * n, n:2 * n] = np.eye(n)
    Phi[3 * n:, 2 * n:3 * n] = np.eye(n)
    return Phi


def _discrete_roots(Phi, dt_s):
    mu = np.linalg.eigvals(Phi).astype(complex)
    mu = mu[np.abs(mu) > 1e-12]
    return np.log(mu) / dt_s


def _nearest(roots, lam):
    lam = complex(lam)
    cand = [s for s in roots if (s.imag >= 0 if abs(lam.imag) > 0 else abs(s.imag) < 1e-9)]
    return complex(min(cand, key=lambda s: abs(s - lam)))


def _longitudinal_pieces(linear_model):
    """(A0, alpha-dot row b, T, groups, alpha index) of the longitudinal model."""
    aircraft, trim = linear_model.aircraft, linear_model.trim
    A = np.asarray(linear_model.longitudinal.A)
    no_adot = dataclasses.replace(aircraft, longitudinal=dataclasses.replace(
        aircraft.longitudinal, CL_alphadot=0.0, Cm_alphadot=0.0))
    A0 = np.asarray(longitudinal_statespace(no_adot, trim, linear_model.altitude_coupled).A)
    states = short_names(linear_model.longitudinal.state_labels)
    ia = states.index("alpha")
    r = A[ia]
    b = (A - A0) @ r / (r @ r)            # A = A0 + b A[alpha]: alpha-dot enters through b
    n = A.shape[0]
    T = np.eye(n)
    T[ia] = 0.0
    T[ia, states.index("theta")], T[ia, ia] = 1.0, -1.0     # gamma = theta - alpha
    group = {"V": _TRANS_RATE, "alpha": _TRANS_RATE, "theta": _ROT_POS, "q": _ROT_RATE,
             "h": _TRANS_POS}
    return A0, b, T, [group[s] for s in states], ia


def _lateral_pieces(linear_model):
    """(A, T, groups) of the lateral model: chi = beta + psi - phi sin(alpha_0)."""
    A = np.asarray(linear_model.lateral.A)
    states = short_names(linear_model.lateral.state_labels)
    n = A.shape[0]
    T = np.eye(n)
    ib = states.index("beta")
    T[ib] = 0.0
    T[ib, ib] = 1.0
    if "psi" in states:
        T[ib, states.index("psi")] = 1.0
    T[ib, states.index("phi")] = -math.sin(linear_model.trim.alpha_rad)
    group = {"beta": _TRANS_RATE, "p": _ROT_RATE, "r": _ROT_RATE, "phi": _ROT_POS, "psi": _ROT_POS}
    return A, T, [group[s] for s in states]


def predicted_modes(linear_model, integrators: IntegratorSet, dt_s: float,
                    alphadot_lag: bool = True) -> dict:
    """The modes a JSBSim run at step ``dt_s`` [s] with ``integrators`` shows (companion model).

    Returns
    -------
    dict of Mode by name (short_period, phugoid, dutch_roll, roll, spiral): the discrete root
    of the companion model nearest to each linear eigenvalue.
    """
    A0, b, T, groups, ia = _longitudinal_pieces(linear_model)
    if alphadot_lag:
        Phi = companion_matrix(A0, groups, integrators, dt_s, T, b, ia)
    else:
        Phi = companion_matrix(np.asarray(linear_model.longitudinal.A), groups, integrators, dt_s, T)
    lon = _discrete_roots(Phi, dt_s)
    Al, Tl, gl = _lateral_pieces(linear_model)
    lat = _discrete_roots(companion_matrix(Al, gl, integrators, dt_s, Tl), dt_s)
    modes = linear_model.modes
    out = {}
    for name, roots in (("short_period", lon), ("phugoid", lon), ("dutch_roll", lat), ("roll", lat),
                        ("spiral", lat)):
        mode = getattr(modes, name)
        if mode is not None:
            out[name] = Mode.from_eigenvalue(name, _nearest(roots, mode.eigenvalue))
    return out


def discrete_frequency_response(linear_model, integrators: IntegratorSet, dt_s: float, output: str,
                                surface: str, omega_rad_s) -> tuple[np.ndarray, np.ndarray]:
    """(H_d(e^{j omega dt}), H(j omega)) of ``output``/``surface`` [SI per rad]: the companion model
    driven as JSBSim drives it, and the continuous model.

    The input is sampled once per frame and enters the derivatives one frame late
    (d_n = A0 x_n + B0 u_{n-1} + b alphadot_{n-1}, the command set before frame n acting in
    frame n + 1), so H_d carries the one-frame delay e^{-j omega dt} as well as each scheme's
    truncation error and the alpha-dot lag. Measured against JSBSim (issue 12 study, section 2,
    the RQ-4A at both conditions, AB3, JSBSim's defaults and AB4 on the rotational rates at
    1/120 s): the predicted H_d / H matches the measured estimate / model ratio to <= 0.01 dB /
    0.02 deg away from the short-period peak.

    Parameters
    ----------
    linear_model : LinearModel
        Constant-density or altitude-coupled (the elevator channels' reference).
    output : str
        A state of the model (``u`` for V).
    omega_rad_s : array
        Frequencies [rad/s], 0 < omega < pi/dt.
    """
    lon = surface == "elevator"
    sys = linear_model.longitudinal if lon else linear_model.lateral
    states = short_names(sys.state_labels)
    state = {"u": "V"}.get(output, output)
    if state not in states:
        raise ValueError(f"output '{output}' is not a state of the {'longitudinal' if lon else 'lateral'} "
                         f"model ({', '.join(states)})")
    io = states.index(state)
    Bf = np.asarray(sys.B)[:, short_names(sys.input_labels).index(surface)]
    if lon:
        A0, b, T, groups, ia = _longitudinal_pieces(linear_model)
        B0 = Bf - b * Bf[ia]              # alpha-dot's share of B enters through the lagged history
        Phi = companion_matrix(A0, groups, integrators, dt_s, T, b, ia)
    else:
        A0, T, groups = _lateral_pieces(linear_model)
        B0 = Bf
        Phi = companion_matrix(A0, groups, integrators, dt_s, T)
    A = np.asarray(sys.A)
    n, N = A.shape[0], Phi.shape[0]
    beta0 = np.array([SCHEMES[integrators.codes[g]].coefficients[0] for g in groups])
    M0 = np.linalg.inv(T) @ np.diag(beta0) @ T
    P = np.zeros((N + 1, N + 1))          # the state carries u_{n-1}
    P[:N, :N] = Phi
    P[:n, N] = dt_s * M0 @ B0             # x_{n+1} += dt M0 B0 u_{n-1}
    P[n:2 * n, N] = B0                    # the new history slot d_n holds B0 u_{n-1}
    G = np.zeros(N + 1)
    G[N] = 1.0
    w = np.asarray(omega_rad_s, dtype=float).ravel()
    hd = np.empty(w.size, dtype=complex)
    hc = np.empty(w.size, dtype=complex)
    for i, wi in enumerate(w):
        hd[i] = np.linalg.solve(np.exp(1j * wi * dt_s) * np.eye(N + 1) - P, G)[io]
        hc[i] = np.linalg.solve(1j * wi * np.eye(n) - A, Bf)[io]
    return hd, hc


def integration_error(linear_model, integrators: IntegratorSet, dt_s, output: str, surface: str,
                      omega_rad_s) -> tuple[np.ndarray, np.ndarray]:
    """(magnitude [dB], phase [deg]) of H_d / (H e^{-j omega dt}) at each line: what JSBSim's
    integration adds to a response beyond the one-frame input delay the reference already models
    (:func:`discrete_frequency_response`). ``dt_s`` may be an array (each line's record step)."""
    w = np.asarray(omega_rad_s, dtype=float).ravel()
    dts = np.broadcast_to(np.asarray(dt_s, dtype=float), w.shape)
    ratio = np.full(w.size, np.nan, dtype=complex)      # a line without a step stays NaN
    for dt in np.unique(dts[np.isfinite(dts)]):
        sel = dts == dt
        hd, hc = discrete_frequency_response(linear_model, integrators, float(dt), output, surface, w[sel])
        ratio[sel] = hd / (hc * np.exp(-1j * w[sel] * dt))
    return 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))
