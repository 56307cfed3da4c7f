"""Frequency-response estimates from input/output time histories.

H1 estimator (Bendat & Piersol, *Random Data*, 4th ed., 2010, eq. 6.37)::

    H1(w) = G_uy(w) / G_uu(w),   gamma^2(w) = |G_uy|^2 / (G_uu G_yy)

with the auto- and cross-spectra from :func:`scipy.signal.csd` and
:func:`scipy.signal.welch`, averaged over ``n_d`` segments. Normalized random
error of the gain estimate (Bendat & Piersol 2010, Table 9.6)::

    eps_r(|H|) = sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d))

(the phase's standard deviation is about the same number, in rad).

Segments:

* **multisine** (periodic): one period per segment, rectangular window, the
  settling periods discarded; spectra read at the excited lines only. A
  periodic input in periodic steady state has no leakage, so the estimate is
  exact for a linear system; coherence below 1 measures what is *not*
  repeated from period to period (undecayed transients, spiral drift, trim
  drift, nonlinearity).
* **chirp**: Hann windows with 50 % overlap (Welch), read at every bin
  inside the sweep band.
* **sinestream**: phasors at the exact frequency, least-squares fitted with a
  quadratic drift over each whole cycle after the settling cycles; each cycle
  is one segment.

Responses are kept in SI per rad of input ((m/s)/rad, rad/rad, (rad/s)/rad);
:meth:`FrequencyResponseEstimate.magnitude_db` converts to the report's
units (per deg of input, angles in deg, rates in deg/s, speed in m/s).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import signal as sps

from rq4verify.errors import InputError
from rq4verify.linear import conventions as cv
from rq4verify.vocabulary import FREQUENCY_RESPONSE_COLUMNS

_RAD_PER_DEG = math.pi / 180.0


def report_factor(output: str) -> float:
    """Factor from SI-per-rad to the report's units per deg of input for ``output``."""
    state = {"u": "V"}.get(output, output)
    return cv.PRESENTATION_FACTORS.get(state, 1.0) * _RAD_PER_DEG


@dataclass(frozen=True, eq=False)
class FrequencyResponseEstimate:
    """A non-parametric frequency-response estimate of ``output/input``.

    Attributes
    ----------
    output, input : str
        Channel names (``theta``, ``elevator``, ...).
    omega_rad_s : ndarray
        Frequencies [rad/s].
    response : ndarray of complex
        H1 estimate in SI per rad of input.
    coherence : ndarray
        Squared coherence gamma^2 [-].
    random_error : ndarray
        Normalized random error of |H| [-] (Bendat & Piersol 2010, Table 9.6).
    n_averages : int
        Segments averaged (n_d).
    method : str
        ``multisine``, ``chirp``, ``sinestream`` (``+`` joined when merged).
    coherence_min : float
        Points with gamma^2 below this are marked (:attr:`usable` False): the caller's,
        ``[frequency] coherence_min`` of ``tolerances.toml`` in the jobs.
    """

    output: str
    input: str
    omega_rad_s: np.ndarray
    response: np.ndarray = field(repr=False)
    coherence: np.ndarray = field(repr=False)
    random_error: np.ndarray = field(repr=False)
    n_averages: int
    method: str
    coherence_min: float

    @property
    def name(self) -> str:
        return f"{self.output}/{self.input}"

    @property
    def usable(self) -> np.ndarray:
        """Points with gamma^2 >= :attr:`coherence_min` (the others are excluded from fits)."""
        return self.coherence >= self.coherence_min

    def response_report(self) -> np.ndarray:
        """Response in the report's units (per deg of input; deg, deg/s, m/s outputs)."""
        return self.response * report_factor(self.output)

    def magnitude_db(self) -> np.ndarray:
        """|H| [dB] in the report's units (dB of deg/deg, (deg/s)/deg, (m/s)/deg)."""
        return 20.0 * np.log10(np.abs(self.response_report()))

    def phase_deg(self) -> np.ndarray:
        """Phase [deg], unwrapped along frequency."""
        return np.degrees(np.unwrap(np.angle(self.response)))

    def band_rad_s(self, coherence_threshold: float):
        """[lo, hi] [rad/s] of the longest contiguous run of points with gamma^2 >= threshold, or None."""
        idx = coherent_run(self.coherence, coherence_threshold)
        if idx is None:
            return None
        return [float(self.omega_rad_s[idx[0]]), float(self.omega_rad_s[idx[-1]])]

    def to_pandas(self) -> pd.DataFrame:
        """One row per frequency, the columns :data:`rq4verify.vocabulary.FREQUENCY_RESPONSE_COLUMNS`
        (omega [rad/s], |H| [dB], phase [deg], coherence, random error [-], usable)."""
        values = (self.omega_rad_s, self.magnitude_db(), self.phase_deg(), self.coherence,
                  self.random_error, self.usable)
        return pd.DataFrame(dict(zip(FREQUENCY_RESPONSE_COLUMNS, values)))

    def to_dict(self) -> dict:
        return {"name": self.name, "method": self.method, "n_averages": self.n_averages,
                "coherence_min": self.coherence_min,
                "omega_rad_s": self.omega_rad_s.tolist(), "magnitude_db": self.magnitude_db().tolist(),
                "phase_deg": self.phase_deg().tolist(), "coherence": self.coherence.tolist(),
                "random_error": self.random_error.tolist()}

    def select(self, mask) -> "FrequencyResponseEstimate":
        """The estimate at the points where ``mask`` is true."""
        m = np.asarray(mask, dtype=bool)
        return dataclasses.replace(self, omega_rad_s=self.omega_rad_s[m], response=self.response[m],
                                   coherence=self.coherence[m], random_error=self.random_error[m])


def coherent_run(coherence, threshold: float):
    """Indices of the longest contiguous run with coherence >= threshold (None if there is none)."""
    ok = np.asarray(coherence) >= threshold
    best, start = None, None
    for i, flag in enumerate(np.append(ok, False)):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            if best is None or i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    return None if best is None else np.arange(best[0], best[1])


def random_error(coherence, n_averages: int) -> np.ndarray:
    """Normalized random error of |H1|: sqrt(1 - g2) / (|g| sqrt(2 n_d)) (Bendat & Piersol, Table 9.6)."""
    g2 = np.clip(np.asarray(coherence, dtype=float), 1e-300, 1.0)
    return np.sqrt(1.0 - g2) / (np.sqrt(g2) * math.sqrt(2.0 * n_averages))


def _spectra(u, y, fs, nperseg, window, noverlap, detrend):
    kw = dict(fs=fs, window=window, nperseg=nperseg, noverlap=noverlap, detrend=detrend,
              scaling="spectrum", return_onesided=True)
    f, Puy = sps.csd(u, y, **kw)
    _, Puu = sps.welch(u, **kw)
    _, Pyy = sps.welch(y, **kw)
    return f, Puy, np.real(Puu), np.real(Pyy)


def remove_drift(y, n_per: int, order: int = 2) -> np.ndarray:
    """Remove a polynomial drift from a record of whole periods, keeping the periodic part intact.

    Least squares of ``y = periodic(t mod T) + sum_k c_k t^k`` (k = 1..order)
    with the periodic part free: the drift coefficients come from the part of
    ``y`` and of each t^k that is orthogonal to all periodic signals (each
    minus its average over periods), so the periodic content is untouched and
    a polynomial drift (spiral divergence, undecayed slow modes, trim drift)
    is removed exactly. Detrending each segment on its own
    (``scipy.signal.detrend``) would instead remove the periodic signal's own
    regression slope and bias every line.
    """
    y = np.asarray(y, dtype=float)
    n_seg = y.size // n_per
    yy = y[:n_seg * n_per]
    if n_seg < 2 or order < 1:
        return yy - yy.mean()

    def aperiodic(x):
        return x - np.tile(x.reshape(n_seg, n_per).mean(axis=0), n_seg)

    x = np.linspace(-1.0, 1.0, yy.size)
    basis = np.column_stack([x ** k for k in range(1, order + 1)])
    proj = np.column_stack([aperiodic(basis[:, k]) for k in range(order)])
    coef, *_ = np.linalg.lstsq(proj, aperiodic(yy), rcond=None)
    cleaned = yy - basis @ coef
    return cleaned - cleaned.mean()


def estimate_h1(t_s, u, y, excitation, output: str, input: str | None = None,
                detrend: str | bool = "constant", drift_order: int = 4, *,
                coherence_min: float) -> FrequencyResponseEstimate:
    """H1 estimate of ``y/u`` for a record flown with ``excitation``.

    Parameters
    ----------
    t_s : array
        Uniform sample times [s].
    u : array
        Input deviation [rad] at ``t_s``.
    y : array
        Output deviation, SI (m/s, rad, rad/s) at ``t_s``.
    excitation : rq4verify.compare.frequency.excitation.Excitation
        The signal flown: sets segments, window and the frequencies read out.
    detrend : {"constant", "linear", False}
        Per-segment detrending in :func:`scipy.signal.csd`. Keep "constant" for
        multisines: "linear" changes every line of a periodic signal.
    drift_order : int
        Multisines: degree of the polynomial drift removed by
        :func:`remove_drift` before the spectra (-1: none). Quartic: over the
        39 s of a high-band record the undecayed phugoid (46 s period at the
        seed condition) is not quadratic; with degree 2 the u/de lines near
        -50 dB scatter by 3 deg (gamma^2 0.994), with degree 4 by 1.4 deg.
    """
    t = np.asarray(t_s, dtype=float)
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    if not (t.size == u.size == y.size) or t.size < 4:
        raise InputError("t_s, u and y must be arrays of the same length (at least 4 samples)")
    # the step from the span: the median of np.diff(t) carries the rounding of t itself
    # (4.5e-13 s at t = 3500 s), which times a period of 1.4e6 samples exceeds the check below
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise InputError("t_s must be uniformly sampled")
    fs = 1.0 / dt
    input = input or excitation.surface
    i0 = int(round(excitation.settle_s / dt))
    if excitation.kind == "sinestream":
        return _sinestream_estimate(t, u, y, excitation, output, input, i0, coherence_min)
    if excitation.kind == "multisine":
        nper = int(round(excitation.segment_s / dt))
        if abs(nper * dt - excitation.segment_s) > 1e-6 * dt:
            raise InputError(f"the multisine period {excitation.segment_s} s is not a whole number "
                             f"of samples at {fs:g} Hz; use an output rate that divides it")
        n_seg = min(excitation.n_segments, (t.size - i0) // nper)
        if n_seg < 1:
            raise InputError("the record is shorter than settling plus one multisine period")
        sl = slice(i0, i0 + n_seg * nper)
        ys = remove_drift(y[sl], nper, drift_order) if drift_order >= 0 else y[sl]
        f, Puy, Puu, Pyy = _spectra(u[sl], ys, fs, nper, "boxcar", 0, detrend)
        k = np.round(excitation.omega_rad_s * excitation.segment_s / (2 * np.pi)).astype(int)
        Puy, Puu, Pyy, w = Puy[k], Puu[k], Pyy[k], 2 * np.pi * f[k]
        n_avg = n_seg
    elif excitation.kind == "chirp":
        nper = min(int(round(excitation.segment_s / dt)), t.size - i0)
        nover = nper // 2
        f, Puy, Puu, Pyy = _spectra(u[i0:], y[i0:], fs, nper, "hann", nover, detrend)
        w = 2 * np.pi * f
        lo, hi = excitation.omega_rad_s.min(), excitation.omega_rad_s.max()
        sel = (w >= lo) & (w <= hi)
        Puy, Puu, Pyy, w = Puy[sel], Puu[sel], Pyy[sel], w[sel]
        n_avg = max(1, (t.size - i0 - nover) // (nper - nover))
    else:
        raise InputError(f"unknown excitation kind '{excitation.kind}'")
    H = Puy / Puu
    coh = np.clip(np.abs(Puy) ** 2 / (Puu * Pyy), 0.0, 1.0)
    return FrequencyResponseEstimate(output=output, input=input, omega_rad_s=w, response=H,
                                     coherence=coh, random_error=random_error(coh, n_avg),
                                     n_averages=n_avg, method=excitation.kind,
                                     coherence_min=coherence_min)


def _sine_coefficients(t, x, w, drift_order):
    """Least-squares a cos(w t) + b sin(w t) + polynomial drift; returns a - j b (the phasor)."""
    tc = (t - t.mean()) / max(t.max() - t.min(), 1e-12)
    cols = [np.cos(w * t), np.sin(w * t)] + [tc ** k for k in range(drift_order + 1)]
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), x, rcond=None)
    return complex(coef[0], -coef[1])


def _sinestream_estimate(t, u, y, excitation, output, input, i0, coherence_min, drift_order=2):
    """Phasors at the exact frequency, fitted jointly with a polynomial drift, one segment per cycle.

    A joint least-squares fit of cos, sin and the drift polynomial (rather than
    detrending first) keeps the sinusoid intact: detrending one cycle of a
    sine removes its own regression slope.
    """
    w = float(excitation.omega_rad_s[0])
    dt = t[1] - t[0]
    per = excitation.segment_s
    Us, Ys = [], []
    for c in range(excitation.n_segments):
        a = i0 + int(round(c * per / dt))
        b = i0 + int(round((c + 1) * per / dt))
        if b > t.size:
            break
        Us.append(_sine_coefficients(t[a:b], u[a:b], w, drift_order))
        Ys.append(_sine_coefficients(t[a:b], y[a:b], w, drift_order))
    if not Us:
        raise InputError("the record is shorter than the sinestream's settling plus one cycle")
    U, Y = np.array(Us), np.array(Ys)
    Puy = np.mean(np.conj(U) * Y)
    Puu = np.mean(np.abs(U) ** 2)
    Pyy = np.mean(np.abs(Y) ** 2)
    coh = min(1.0, abs(Puy) ** 2 / (Puu * Pyy))
    return FrequencyResponseEstimate(output=output, input=input, omega_rad_s=np.array([w]),
                                     response=np.array([Puy / Puu]), coherence=np.array([coh]),
                                     random_error=random_error([coh], len(U)),
                                     n_averages=len(U), method="sinestream",
                                     coherence_min=coherence_min)


def merge(estimates, ranges) -> FrequencyResponseEstimate:
    """Join estimates of the same channel, each kept inside its own [lo, hi) range [rad/s]."""
    parts = []
    for est, (lo, hi) in zip(estimates, ranges):
        parts.append(est.select((est.omega_rad_s >= lo) & (est.omega_rad_s < hi)))
    w = np.concatenate([p.omega_rad_s for p in parts])
    order = np.argsort(w)
    cat = lambda a: np.concatenate([getattr(p, a) for p in parts])[order]  # noqa: E731
    first = estimates[0]
    return FrequencyResponseEstimate(output=first.output, input=first.input, omega_rad_s=w[order],
                                     response=cat("response"), coherence=cat("coherence"),
                                     random_error=cat("random_error"),
                                     n_averages=min(p.n_averages for p in parts),
                                     method="+".join(dict.fromkeys(p.method for p in parts)),
                                     coherence_min=first.coherence_min)
