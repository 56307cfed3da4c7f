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
(:func:`rq4verify.compare.experiments.design.identification_experiments`); :data:`EXPERIMENTS` holds the
RQ-4A-sized ones of the first version, kept for callers that pass no design.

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
(:func:`rq4verify.compare.experiments.design.settle_frames`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rq4verify.linear.errors import InputError
from rq4verify.linear.modes import Mode
from rq4verify.linear.signals import InputSignal
from rq4verify.nonlinear.integration import VALIDATION_INTEGRATORS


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
    tested (``tests/test_time_validation.py``).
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


@dataclass(frozen=True)
class Experiment:
    """A mode-identification experiment: a doublet from trim, then an ERA fit of the free response.

    Attributes
    ----------
    mode, surface : str
    width_s : float
        Doublet half-width [s] (+amplitude for width_s, -amplitude for width_s).
    duration_s : float
        Record length [s].
    channels : tuple of str
        History columns fitted together.
    physics_start_s : float
        Earliest fit start after the doublet ends [s] set by the aircraft's other modes
        (0: only the integrator's start-up, :func:`rq4verify.compare.experiments.design.settle_frames`,
        bounds it); the design takes the later of the two.
    physics_start_reason : str
    fit_length_s : float
        Length of the fitted free response [s].
    decimate_hz : float or None
        Rate [Hz] the fitted samples are decimated to (slow modes).
    order : int
        ERA model order.
    output_rate_hz : float
        Logging rate of the record [Hz] (rounded to a divisor of the integration rate).
    """

    mode: str
    surface: str
    width_s: float
    duration_s: float
    channels: tuple
    physics_start_s: float
    physics_start_reason: str
    fit_length_s: float
    decimate_hz: float | None
    order: int
    output_rate_hz: float

    @property
    def doublet_end_s(self) -> float:
        return 2.0 * self.width_s


#: The four experiments (each from a fresh trim, 0.1 deg inputs). Fast modes: no other mode
#: in the fitted channels is faster, so only the integrator's start-up bounds the fit start.
EXPERIMENTS = {
    "short_period": Experiment("short_period", "elevator", 0.5, 5.0, ("alpha_deg", "q_dps"), 0.0,
                               "", 3.0, None, 4, 120.0),
    "phugoid": Experiment("phugoid", "elevator", 0.5, 600.0, ("u_mps", "theta_deg", "h_m"), 9.0,
                          "9 s: after the short period has decayed (fixed; issue 11 derives it "
                          "from the modes)", 590.0, 1.0, 4, 10.0),
    "dutch_roll": Experiment("dutch_roll", "rudder", 2.0, 50.0, ("beta_deg", "r_dps", "p_dps"), 1.0,
                             "1 s: after the roll subsidence has decayed (fixed; issue 11 derives "
                             "it from the modes)", 40.0, 10.0, 4, 120.0),
    "roll": Experiment("roll", "aileron", 1.0, 5.0, ("p_dps", "r_dps", "beta_deg"), 0.0, "", 2.0,
                       None, 3, 120.0),
}


def identified_roots(mode: str, history, fit_start_s: float | None = None,
                     experiment: Experiment | None = None) -> np.ndarray:
    """ERA roots [1/s] of ``mode``'s free response in a history flown as ``experiment``
    (default :data:`EXPERIMENTS`).

    ``fit_start_s``: fit start after the doublet ends [s] (default: the experiment's
    physics start; the main job passes :attr:`ExperimentDesign.fit_start_s`).
    """
    e = experiment or EXPERIMENTS[mode]
    start = e.physics_start_s if fit_start_s is None else fit_start_s
    t = history["t_s"].to_numpy()
    t0 = e.doublet_end_s + start
    sel = (t >= t0 - 1e-9) & (t <= t0 + e.fit_length_s + 1e-9)
    rate = e.decimate_hz or e.output_rate_hz
    step = int(round(1.0 / (rate * (t[1] - t[0]))))
    if step > 1:
        idx = np.nonzero(sel)[0][::step]
    else:
        idx = np.nonzero(sel)[0]
    Y = np.vstack([history[c].to_numpy()[idx] for c in e.channels])
    return era_roots(t[idx], Y, e.order)


def describe_experiment(mode: str, amplitude_deg: float, fit_start_s: float | None = None,
                        integrators=None, experiment: Experiment | None = None) -> str:
    e = experiment or EXPERIMENTS[mode]
    start = e.physics_start_s if fit_start_s is None else fit_start_s
    t0 = e.doublet_end_s + start
    ints = "" if integrators is None else f", JSBSim integrators {integrators.label}"
    return (f"{e.surface} doublet 2x{e.width_s:.3g} s, {amplitude_deg:g} deg; ERA order {e.order} on "
            f"{', '.join(e.channels)} {t0:.4g}..{t0 + e.fit_length_s:.4g} s{ints}")


def identify_from_history(mode: str, history, linear_mode: Mode, dt_s: float,
                          amplitude_deg: float = 0.1, fit_start_s: float | None = None) -> ModeMatch:
    """Identify ``mode`` in a doublet-response history made as in :data:`EXPERIMENTS`."""
    roots = identified_roots(mode, history, fit_start_s)
    return match_mode(mode, roots, linear_mode, dt_s,
                      describe_experiment(mode, amplitude_deg, fit_start_s))


def mode_record(mode: str, amplitude_deg: float, dt_s: float, integrators, fit_start_s: float | None,
                key: str | None = None, experiment: Experiment | None = None):
    """The :class:`~rq4verify.compare.flying.records.RecordSpec` of one experiment (ERA in the worker;
    ``experiment`` default :data:`EXPERIMENTS`)."""
    from rq4verify.linear.signals import divisor_output_rate_hz

    from ..flying.records import RecordSpec

    e = experiment or EXPERIMENTS[mode]
    inp = InputSignal.from_degrees(e.surface, "doublet", amplitude_deg, width_s=e.width_s)
    return RecordSpec(key=key or f"modes/{mode}", duration_s=e.duration_s, dt_s=dt_s,
                      output_rate_hz=divisor_output_rate_hz(dt_s, e.output_rate_hz),
                      integrators=integrators, inputs=(inp,), analyse=analyse_mode_record,
                      params={"mode": mode, "fit_start_s": fit_start_s, "amplitude_deg": amplitude_deg,
                              "experiment": e,
                              "length_reason": f"the doublet, then the fit start and its "
                                               f"{e.fit_length_s:.4g} s of free response "
                                               f"(design.identification_experiments)"})


def analyse_mode_record(source, spec, run, context) -> np.ndarray:
    """Worker side of :func:`mode_record`: the ERA roots of the record."""
    return identified_roots(spec.params["mode"], run.history, spec.params["fit_start_s"],
                            spec.params.get("experiment"))


def match_record(flown, linear_mode: Mode, expected: complex | None = None) -> ModeMatch:
    """The :class:`ModeMatch` of a flown :func:`mode_record` against ``linear_mode``
    (``expected``: the root the run is predicted to show, :func:`match_mode`)."""
    p = flown.spec.params
    return match_mode(p["mode"], flown.analysis, linear_mode, flown.spec.dt_s,
                      describe_experiment(p["mode"], p["amplitude_deg"], p["fit_start_s"],
                                          flown.spec.integrators, p.get("experiment")),
                      expected=expected)


def identify_modes_nonlinear(aircraft, condition, linear_model, design=None,
                             amplitude_deg: float = 0.1, root_dir=None, integrators=None,
                             dt_s: float | None = None, modes=None, executor=None) -> dict:
    """Fly the experiments in JSBSim and identify the modes.

    Parameters
    ----------
    linear_model : LinearModel
        Supplies the linear roots to compare with (and to select among the
        identified roots).
    design : ExperimentDesign, optional
        Step, integrators and fit starts (default: :func:`rq4verify.compare.experiments.design.design_experiments`
        of ``linear_model``).
    integrators, dt_s : optional
        Fly with these instead of the design's (e.g. JSBSim's defaults at 1/120 s to see
        their bias); the fit starts then follow :func:`rq4verify.compare.experiments.design.settle_frames`
        of that set.
    modes : sequence of str, optional
        A subset of :data:`EXPERIMENTS`.

    Returns
    -------
    dict of ModeMatch by mode name
    """
    from ..experiments.design import design_experiments
    from ..flying.records import fly_in_directory

    if design is None or integrators is not None or dt_s is not None:
        design = design_experiments(linear_model, integrators=integrators or
                                    (design.integrators if design else VALIDATION_INTEGRATORS),
                                    fixed_dt_s=dt_s)
    specs = [mode_record(m, amplitude_deg, design.dt_s, design.integrators,
                         design.fit_start_s[m].value, experiment=design.experiments.get(m))
             for m in (modes or design.experiments or EXPERIMENTS)]
    flown = fly_in_directory(specs, aircraft, condition, root_dir, executor)
    return {f.spec.params["mode"]: match_record(f, getattr(linear_model.modes, f.spec.params["mode"]))
            for f in flown.values()}
