"""Modes identified from nonlinear responses, against the linear eigenvalues.

Method: the Eigensystem Realization Algorithm on a **free response** (Juang &
Pappa, J. Guidance 8(5), 1985): after a doublet (or from a step's transient
past the input change) the response is y_k = C A_d^k x_0; the block Hankel
matrices H0 = [y_{i+j}], H1 = [y_{i+j+1}] give A_d = S^-1/2 U^T H1 V S^-1/2
from the rank-n SVD H0 = U S V^T, and the continuous roots are
s = ln(z)/dt. Channels are scaled to unit RMS first. The root of each mode
is the one nearest (in |s - lambda|/|lambda|) to the linear model's root of
that class; that only *selects* among the identified roots, it does not
constrain them.

Experiments (each from a fresh trim): short period (elevator doublet; alpha, q), phugoid
(the same doublet; u, theta, h after the short period has decayed), Dutch roll (rudder doublet;
beta, r, p after the roll subsidence has decayed), roll (aileron doublet; p, r, beta). Their
doublet widths, fit windows, sample rates and ERA orders come from the aircraft's own modes
(:mod:`rq4verify.compare.experiments.experiment`); this module fits what was flown
(:func:`fit_roots`) and matches the roots with the linear modes.

Integration bias: what a run identifies is the root of JSBSim's *discrete* system
(:mod:`rq4verify.compare.time.companion`). JSBSim's default integrators put explicit
Euler on the body rates and attitude: z = 1 + lambda dt, s_eff = ln(1 + lambda dt)/dt ~
lambda - lambda^2 dt/2 (:func:`euler_root`); at its default 1/120 s this moves the
mission short-period zeta 0.181 -> 0.161 and roll tau 0.287 -> 0.283 s. The validation
runs fly AB3 at the design's step (:mod:`rq4verify.compare.experiments.design`), which leaves
+0.0001 in zeta and -0.002 % in tau (mostly JSBSim's one-frame alpha-dot lag); the main
job flies the short-period and roll experiments once more with JSBSim's defaults and checks
the identified bias against the companion model's prediction.

Fit windows start :attr:`ExperimentDesign.fit_start_s` after the doublet: the later of
the experiment's physics start and the integrator's start-up
(:func:`rq4verify.compare.experiments.rules.settle_frames`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rq4verify.errors import InputError
from rq4verify.linear.modes import Mode


def era_roots(t_s, signals, order: int, block_rows: int | None = None) -> np.ndarray:
    """Continuous-time roots [1/s] of a free response by ERA.

    Parameters
    ----------
    t_s : array_like
        Uniform sample times [s].
    signals : array_like, shape (channels, samples) or (samples,)
    order : int
        Model order n (number of roots).
    block_rows : int, optional
        Block rows of the Hankel matrix (default: a third of the samples).

    Notes
    -----
    ``control.eigensys_realization`` (python-control 0.10.2) is the same
    algorithm for impulse responses; fed this free response (padded with a
    leading sample, which it takes as the feedthrough, and with
    ``m = block_rows``, ``n`` the remaining columns) it returns roots that
    differ from these by 1.4e-13 relative on a two-mode synthetic case (both
    about 1e-13 from the exact roots: the rounding of the Hankel SVD, which it
    computes with full matrices), not the 1e-14 asked of a drop-in
    replacement, and it is 3-5 % slower (5.5 vs 5.2 ms, 41 vs 40 ms at the
    phugoid's 591 x 3 samples). Switching would move the last digits of the
    identified-mode checks, so this implementation stays; the agreement is
    tested (``tests/compare/time/test_time_validation.py``).
    """
    t = np.asarray(t_s, dtype=float)
    Y = np.atleast_2d(np.asarray(signals, dtype=float))
    if Y.shape[1] != t.size:
        raise InputError("signals must have one column per sample time")
    dt = float(np.mean(np.diff(t)))
    if np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise InputError("ERA needs uniformly sampled data")
    rms = np.sqrt(np.mean(Y ** 2, axis=1, keepdims=True))
    Y = Y[rms[:, 0] > 0] / rms[rms[:, 0] > 0]
    n = Y.shape[1]
    r = block_rows or n // 3
    c = n - r - 1
    if c < order or r * Y.shape[0] < order:
        raise InputError(f"too few samples ({n}) for ERA of order {order}")
    H0 = np.vstack([Y[:, i:i + c] for i in range(r)])
    H1 = np.vstack([Y[:, i + 1:i + 1 + c] for i in range(r)])
    U, S, Vt = np.linalg.svd(H0, full_matrices=False)
    U, S, Vt = U[:, :order], S[:order], Vt[:order]
    Sih = np.diag(S ** -0.5)
    Ad = Sih @ U.T @ H1 @ Vt.T @ Sih
    z = np.linalg.eigvals(Ad).astype(complex)
    return np.log(z) / dt


def euler_root(lam: complex, dt_s: float) -> complex:
    """Root [1/s] an explicit-Euler integration with step ``dt_s`` [s] shows for ``lam``: ln(1 + lam dt)/dt."""
    return complex(np.log(1.0 + complex(lam) * dt_s) / dt_s)


def nearest_root(roots, lam: complex) -> complex:
    """The root (upper half plane for a pair) nearest to ``lam`` relative to |lam|."""
    lam = complex(lam)
    cand = [complex(s) for s in roots if (s.imag >= 0.0 if abs(lam.imag) > 0 else abs(s.imag) < 1e-9)]
    if not cand:
        raise InputError(f"no identified root of the kind of {lam:.4g}")
    return min(cand, key=lambda s: abs(s - lam) / abs(lam))


@dataclass(frozen=True)
class ModeMatch:
    """An identified mode next to the linear one.

    Attributes
    ----------
    name : str
    identified, linear : Mode
    omega_error_rel : float or None
        (wn_id - wn_lin)/wn_lin [-] (oscillatory modes).
    zeta_error : float or None
        zeta_id - zeta_lin [-].
    tau_error_rel : float or None
        (tau_id - tau_lin)/tau_lin [-] (real modes).
    dt_s : float
        Integration step of the run [s].
    experiment : str
    """

    name: str
    identified: Mode
    linear: Mode
    omega_error_rel: float | None
    zeta_error: float | None
    tau_error_rel: float | None
    dt_s: float
    experiment: str

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["identified"] = self.identified.to_dict()
        d["linear"] = self.linear.to_dict()
        return d


def match_mode(name: str, roots, linear: Mode, dt_s: float, experiment: str,
               expected: complex | None = None) -> ModeMatch:
    """The identified root of ``name`` against the ``linear`` mode.

    ``expected`` [1/s]: the root the run is predicted to show (default: the linear eigenvalue).
    The identified root is the one nearest to it; the errors are always against ``linear``.
    A run whose integrator moves the root (JSBSim's default Euler at 1/120 s: the roll root by
    ln(1 + lambda dt)/dt, 4 % at lambda dt = 0.08) must be matched near the predicted root: an
    ERA fit of a short record can hold a spurious root between the two (a 0.73 s roll fit of
    order 5 with its slow spiral, drift and Dutch-roll roots beside it), which the linear
    eigenvalue would select instead of the mode.
    """
    s = nearest_root(roots, linear.eigenvalue if expected is None else expected)
    ident = Mode.from_eigenvalue(name, s)
    if linear.wn_rad_s is not None:
        return ModeMatch(name, ident, linear, (ident.wn_rad_s - linear.wn_rad_s) / linear.wn_rad_s,
                         ident.zeta - linear.zeta, None, dt_s, experiment)
    return ModeMatch(name, ident, linear, None, None, (ident.tau_s - linear.tau_s) / linear.tau_s,
                     dt_s, experiment)


def fit_roots(history, channels, start_s: float, end_s: float, rate_hz: float, order: int) -> np.ndarray:
    """ERA roots [1/s] of the free response in ``history`` over [``start_s``, ``end_s``] [s]:
    ``channels`` fitted together, taken every 1/``rate_hz`` [Hz] of the logged samples,
    ``order`` roots (the experiment's, :meth:`rq4verify.compare.experiments.experiment.Experiment.fit_window_s`)."""
    t = history["t_s"].to_numpy()
    sel = (t >= start_s - 1e-9) & (t <= end_s + 1e-9)
    step = int(round(1.0 / (rate_hz * (t[1] - t[0]))))
    idx = np.nonzero(sel)[0][::step] if step > 1 else np.nonzero(sel)[0]
    Y = np.vstack([history[c].to_numpy()[idx] for c in channels])
    return era_roots(t[idx], Y, order)


def analyse_mode_record(source, spec, run, context) -> np.ndarray:
    """Worker side of an identification record
    (:func:`rq4verify.compare.experiments.plans.mode_record`): the ERA roots of the record."""
    p = spec.params
    return fit_roots(run.history, p["channels"], p["fit_from_s"], p["fit_to_s"], p["fit_rate_hz"], p["order"])


def match_record(flown, linear_mode: Mode, expected: complex | None = None) -> ModeMatch:
    """The :class:`ModeMatch` of a flown identification record against ``linear_mode``
    (``expected``: the root the run is predicted to show, :func:`match_mode`)."""
    p = flown.spec.params
    return match_mode(p["mode"], flown.analysis, linear_mode, flown.spec.dt_s, p["description"],
                      expected=expected)
