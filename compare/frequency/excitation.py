"""Small-amplitude excitation signals for frequency sweeps: multisines, chirps, sinestreams.

Every signal is a deviation from the trimmed surface deflection [rad], sampled
on the simulation's integration grid so that
:class:`rq4verify.nonlinear.runner.InputSignal` (``kind="sampled"``, linear
interpolation) reproduces it exactly at every integration step. The module
itself does not import JSBSim: :meth:`Excitation.to_input_signal` hands the
arrays over.

Signals
-------
``multisine``
    Periodic sum of sinusoids at harmonics k of the fundamental 2 pi / T, with
    Schroeder phases (Schroeder 1970, IEEE Trans. Inf. Theory 16(1), eq. 11:
    phi_k = phi_1 - 2 pi sum_{i<k} (k - i) p_i, p_i the power share of line i)
    for a low crest factor. Repeated ``settle_periods + n_periods`` times: the
    first periods let transients decay, the rest are the averaging segments of
    the spectral estimate (rectangular window on whole periods: no leakage).
``chirp``
    Exponential (log) or linear frequency sweep (scipy.signal.chirp) with
    cosine tapers at both ends and a quiet tail, for a Welch estimate.
``sinestream``
    One sinusoid at an exact frequency (MATLAB ``frestimate``'s sinestream):
    settling cycles discarded, the remaining whole cycles Fourier-analysed at
    that frequency. Used for the modal-frequency magnitudes.

Band per channel (:func:`channel_band`)
--------------------------------------
The band is chosen from the linear model's modes at the flight condition:
the low end a decade below the slowest *reachable* mode (phugoid for the
elevator, Dutch roll for aileron and rudder), the high end five times the
fastest (short period, roll subsidence), capped to 0.01..20 rad/s. The
spiral is not reachable: its break 1/|tau_S| (0.0017 rad/s at the mission
condition, 5e-5 rad/s at the seed) would need records of many thousand
seconds, through which bank grows far beyond small perturbations (the lateral
gains below the Dutch roll are 10^2-10^3 deg of bank per deg of aileron).

Amplitude (:func:`scale_to_limits`)
-----------------------------------
The peak input is scaled so that the *linear* model's predicted response
to the whole record stays inside small-perturbation limits
(:data:`RESPONSE_LIMITS`): the nonlinear run is then linear to well below the
0.5 dB / 3 deg comparison tolerance (terms of second order in 1 deg are
~1e-4 relative).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps

import control as ct

from rq4verify.errors import InputError
from rq4verify.linear import conventions as cv
from rq4verify.linear.signals import SURFACES, InputSignal, column_of
from rq4verify.vocabulary import short_names

#: JSBSim's default integration step [s]; signals are sampled on this grid.
DEFAULT_DT_S = 1.0 / 120.0
#: Band limits for every channel [rad/s].
BAND_FLOOR_RAD_S, BAND_CEILING_RAD_S = 0.01, 20.0

#: Largest allowed linear-predicted peak deviation per logged output, in the
#: logged units (deg, deg/s, m/s). Angles of 1 deg keep sin/cos and the
#: aerodynamic coefficients linear to ~1e-4; bank is allowed 3 deg because
#: its only nonlinear effect (g cos(phi), turn coupling) is 1 - cos(3 deg) ~ 1e-3.
RESPONSE_LIMITS = {"u_mps": 2.0, "alpha_deg": 0.5, "theta_deg": 1.0, "q_dps": 1.0,
                   "beta_deg": 0.5, "p_dps": 2.0, "r_dps": 1.0, "phi_deg": 3.0}



@dataclass(frozen=True, eq=False)
class Excitation:
    """A sampled excitation on one surface.

    Attributes
    ----------
    surface : {"elevator", "aileron", "rudder"}
    kind : {"multisine", "chirp", "sinestream"}
    t_s : ndarray
        Sample times [s], from 0 at the integration step ``dt_s``.
    values_rad : ndarray
        Deflection deviation from trim [rad] at ``t_s``.
    dt_s : float
        Sample interval [s].
    omega_rad_s : ndarray
        Excited frequencies [rad/s] (multisine lines, the sinestream frequency,
        or the chirp's start and end).
    settle_s : float
        Initial time to discard before analysis [s].
    segment_s : float
        Analysis segment length [s] (one multisine period; the sinestream's
        analysed cycles; the chirp's Welch segment).
    n_segments : int
        Number of non-overlapping segments after ``settle_s`` (multisine periods).
    """

    surface: str
    kind: str
    t_s: np.ndarray = field(repr=False)
    values_rad: np.ndarray = field(repr=False)
    dt_s: float
    omega_rad_s: np.ndarray
    settle_s: float
    segment_s: float
    n_segments: int

    @property
    def duration_s(self) -> float:
        """Record length [s]."""
        return float(self.t_s[-1])

    @property
    def peak_rad(self) -> float:
        """Largest |deflection deviation| [rad]."""
        return float(np.max(np.abs(self.values_rad)))

    def scaled(self, factor: float) -> "Excitation":
        """The same signal times ``factor``."""
        return dataclasses.replace(self, values_rad=self.values_rad * factor)

    def to_input_signal(self):
        """A :class:`rq4verify.linear.signals.InputSignal` (``kind="sampled"``) flying this signal."""
        return InputSignal(surface=self.surface, kind="sampled", amplitude_rad=self.peak_rad,
                           times_s=tuple(self.t_s.tolist()), values_rad=tuple(self.values_rad.tolist()))

    def to_dict(self) -> dict:
        return {"surface": self.surface, "kind": self.kind, "dt_s": self.dt_s,
                "duration_s": self.duration_s, "peak_rad": self.peak_rad,
                "peak_deg": math.degrees(self.peak_rad),
                "omega_min_rad_s": float(np.min(self.omega_rad_s)),
                "omega_max_rad_s": float(np.max(self.omega_rad_s)),
                "n_lines": int(self.omega_rad_s.size) if self.kind != "chirp" else None,
                "settle_s": self.settle_s, "segment_s": self.segment_s,
                "n_segments": self.n_segments}


def _check_surface(surface: str) -> None:
    if surface not in SURFACES:
        raise InputError(f"surface must be one of {', '.join(SURFACES)}, got '{surface}'")


def _grid(duration_s: float, dt_s: float) -> np.ndarray:
    n = int(round(duration_s / dt_s))
    return np.arange(n + 1) * dt_s


def schroeder_phases(power_share) -> np.ndarray:
    """Schroeder phases [rad] for lines with the given power shares (normalized inside).

    phi_k = -2 pi sum_{i<k} (k - i) p_i (Schroeder 1970, eq. 11, phi_1 = 0);
    for equal shares this is phi_k = -pi k (k - 1) / N.
    """
    p = np.asarray(power_share, dtype=float)
    p = p / p.sum()
    k = np.arange(1, p.size + 1)
    phases = np.array([-2.0 * np.pi * np.sum((kk - k[:kk - 1]) * p[:kk - 1]) for kk in k])
    return np.mod(phases, 2.0 * np.pi)


def log_harmonics(omega_lo_rad_s: float, omega_hi_rad_s: float, period_s: float,
                  n_lines: int) -> np.ndarray:
    """About ``n_lines`` distinct harmonic numbers k, log-spaced so that 2 pi k / T spans the band."""
    w0 = 2.0 * np.pi / period_s
    k_lo = max(1, int(math.floor(omega_lo_rad_s / w0 + 1e-9)))
    k_hi = int(math.ceil(omega_hi_rad_s / w0 - 1e-9))
    if k_hi <= k_lo:
        raise InputError(f"band {omega_lo_rad_s:g}..{omega_hi_rad_s:g} rad/s holds no harmonic "
                         f"of a {period_s:g} s period; lengthen the period")
    ks = np.unique(np.round(np.geomspace(k_lo, k_hi, n_lines)).astype(int))
    return ks


def multisine(surface: str, omega_lo_rad_s: float, omega_hi_rad_s: float, peak_rad: float,
              n_lines: int = 60, n_periods: int = 3, settle_periods: int = 1,
              period_s: float | None = None, dt_s: float = DEFAULT_DT_S,
              extra_omega_rad_s=(), period_quantum_s: float = 1.0,
              fade_periods: int | None = None) -> Excitation:
    """A periodic Schroeder-phased multisine, repeated ``settle_periods + n_periods`` times.

    Parameters
    ----------
    omega_lo_rad_s, omega_hi_rad_s : float
        Band [rad/s]; the period defaults to 2 pi / omega_lo so that the
        fundamental is the lowest line.
    peak_rad : float
        Peak |deflection| of the sum [rad].
    n_lines : int
        Number of log-spaced harmonic lines requested (duplicates merged).
    extra_omega_rad_s : sequence of float
        Frequencies [rad/s] to add as lines (rounded to the nearest harmonic).
    period_quantum_s : float
        The period is rounded up to a multiple of this [s] (and of ``dt_s``),
        so that any output rate dividing 1/period_quantum_s holds whole periods.
    fade_periods : int, optional
        Raised-cosine fade-in length in periods (default ``settle_periods - 1``,
        at least 1; 0 for none). A slow fade kicks the slow modes less: switching
        lines at >= 0.48 rad/s on within one 13 s period rings the phugoid
        (0.11 rad/s), whose undecayed transient then swamps the tiny u/de
        response above 1 rad/s; over three periods it does not.
    """
    _check_surface(surface)
    if not 0 < omega_lo_rad_s < omega_hi_rad_s:
        raise InputError("multisine band needs 0 < omega_lo < omega_hi [rad/s]")
    if not peak_rad > 0:
        raise InputError("multisine peak amplitude must be positive [rad]")
    period = period_s or 2.0 * np.pi / omega_lo_rad_s
    q = max(1, int(round(period_quantum_s / dt_s)))
    n_per = int(math.ceil(period / dt_s / q - 1e-9)) * q
    period = n_per * dt_s                      # whole number of integration steps
    ks = log_harmonics(omega_lo_rad_s, omega_hi_rad_s, period, n_lines)
    w0 = 2.0 * np.pi / period
    if len(extra_omega_rad_s):
        ks = np.unique(np.concatenate([ks, np.round(np.asarray(extra_omega_rad_s) / w0).astype(int)]))
    nyquist = np.pi / dt_s
    if ks.max() * w0 >= nyquist:
        raise InputError(f"highest line {ks.max() * w0:.3g} rad/s is above the Nyquist "
                         f"frequency {nyquist:.3g} rad/s")
    phases = schroeder_phases(np.ones(ks.size))
    t_one = np.arange(n_per) * dt_s
    one = np.sum(np.cos(np.outer(ks * w0, t_one) + phases[:, None]), axis=0)
    one *= peak_rad / np.max(np.abs(one))
    total = settle_periods + n_periods
    values = np.concatenate([np.tile(one, total), one[:1]])
    t = np.arange(values.size) * dt_s
    if fade_periods is None:
        fade_periods = max(1, settle_periods - 1) if settle_periods > 0 else 0
    fade_periods = min(fade_periods, settle_periods)
    if fade_periods > 0:
        # raised-cosine fade-in: no step at t = 0, so the slow modes (phugoid,
        # spiral) are barely kicked by the start
        t_fade = fade_periods * period
        fade = t < t_fade
        values[fade] *= 0.5 * (1.0 - np.cos(np.pi * t[fade] / t_fade))
    return Excitation(surface=surface, kind="multisine", t_s=t, values_rad=values, dt_s=dt_s,
                      omega_rad_s=ks * w0, settle_s=settle_periods * period, segment_s=period,
                      n_segments=n_periods)


def chirp(surface: str, omega_lo_rad_s: float, omega_hi_rad_s: float, peak_rad: float,
          sweep_s: float, method: str = "logarithmic", taper_s: float | None = None,
          tail_s: float = 30.0, segment_s: float | None = None,
          dt_s: float = DEFAULT_DT_S) -> Excitation:
    """A frequency sweep from ``omega_lo`` to ``omega_hi`` [rad/s] (scipy.signal.chirp).

    Parameters
    ----------
    method : {"logarithmic", "linear"}
        Exponential or linear sweep.
    sweep_s : float
        Sweep duration [s].
    taper_s : float, optional
        Cosine fade-in/out at both ends [s] (default: one period of the lowest
        frequency, at most 10 % of the sweep).
    tail_s : float
        Quiet time after the sweep [s], so the response decays inside the record.
    segment_s : float, optional
        Suggested Welch segment length [s] (default: the whole record).
    """
    _check_surface(surface)
    if method not in ("logarithmic", "linear"):
        raise InputError("chirp method must be 'logarithmic' or 'linear'")
    if not 0 < omega_lo_rad_s < omega_hi_rad_s:
        raise InputError("chirp band needs 0 < omega_lo < omega_hi [rad/s]")
    t_sweep = _grid(sweep_s, dt_s)
    f0, f1 = omega_lo_rad_s / (2 * np.pi), omega_hi_rad_s / (2 * np.pi)
    x = sps.chirp(t_sweep, f0=f0, t1=sweep_s, f1=f1, method=method, phi=-90.0)  # sin start: x(0) = 0
    taper = taper_s if taper_s is not None else min(2 * np.pi / omega_lo_rad_s, 0.1 * sweep_s)
    if taper > 0:
        w = np.ones_like(t_sweep)
        ramp = t_sweep < taper
        w[ramp] = 0.5 * (1 - np.cos(np.pi * t_sweep[ramp] / taper))
        end = t_sweep > sweep_s - taper
        w[end] = 0.5 * (1 - np.cos(np.pi * (sweep_s - t_sweep[end]) / taper))
        x = x * w
    values = np.concatenate([x, np.zeros(int(round(tail_s / dt_s)))]) * peak_rad
    t = np.arange(values.size) * dt_s
    seg = segment_s or float(t[-1])
    return Excitation(surface=surface, kind="chirp", t_s=t, values_rad=values, dt_s=dt_s,
                      omega_rad_s=np.array([omega_lo_rad_s, omega_hi_rad_s]), settle_s=0.0,
                      segment_s=seg, n_segments=max(1, int(t[-1] // seg)))


def sinestream(surface: str, omega_rad_s: float, peak_rad: float, settle_s: float,
               n_cycles: int = 4, dt_s: float = DEFAULT_DT_S) -> Excitation:
    """A sinusoid at exactly ``omega_rad_s``: ``settle_s`` rounded up to whole cycles, then ``n_cycles``.

    The analysis window is the last ``n_cycles`` cycles (:attr:`Excitation.segment_s`
    is one cycle, :attr:`Excitation.n_segments` the number of cycles).
    """
    _check_surface(surface)
    if not omega_rad_s > 0:
        raise InputError("sinestream frequency must be positive [rad/s]")
    period = 2.0 * np.pi / omega_rad_s
    n_settle = int(math.ceil(settle_s / period - 1e-9))
    duration = (n_settle + n_cycles) * period
    t = _grid(duration, dt_s)
    values = peak_rad * np.sin(omega_rad_s * t)
    fade_s = 0.5 * n_settle * period
    if fade_s > 0:   # raised-cosine fade-in over half the settling time: a gentler start
        fade = t < fade_s
        values[fade] *= 0.5 * (1.0 - np.cos(np.pi * t[fade] / fade_s))
    return Excitation(surface=surface, kind="sinestream", t_s=t, values_rad=values, dt_s=dt_s,
                      omega_rad_s=np.array([omega_rad_s]), settle_s=n_settle * period,
                      segment_s=period, n_segments=n_cycles)


# --------------------------------------------------------------------------- design from the modes
@dataclass(frozen=True)
class ChannelBand:
    """The excitation band of one input channel and where it comes from.

    Attributes
    ----------
    surface : str
    omega_lo_rad_s, omega_hi_rad_s : float
        Band [rad/s].
    slowest_mode, fastest_mode : str
        Modes that set the band ends.
    excluded : tuple of str
        Modes left out, with the reason.
    """

    surface: str
    omega_lo_rad_s: float
    omega_hi_rad_s: float
    slowest_mode: str
    fastest_mode: str
    excluded: tuple = ()

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["excluded"] = list(self.excluded)
        return d


def _mode_frequency_rad_s(mode) -> float:
    return mode.wn_rad_s if mode.wn_rad_s is not None else abs(1.0 / mode.tau_s)


def channel_band(linear_model, surface: str, decade_below: float = 10.0,
                 factor_above: float = 5.0) -> ChannelBand:
    """Band [rad/s] for ``surface`` from the modes of ``linear_model`` (see the module docstring)."""
    _check_surface(surface)
    m = linear_model.modes
    if surface == "elevator":
        slow, fast, excluded = m.phugoid, m.short_period, ()
    else:
        slow = m.dutch_roll
        fast = m.roll
        spiral = m.spiral
        why = ()
        if spiral is not None:
            why = (f"spiral (1/|tau_S| = {abs(1.0 / spiral.tau_s):.2g} rad/s): needs records of "
                   f"several {abs(spiral.tau_s):.0f} s with bank far beyond small perturbations",)
        excluded = why
    missing = [name for name, mode in (("slowest", slow), ("fastest", fast)) if mode is None]
    if missing:
        raise InputError(f"the linear model has no classical {' and no '.join(missing)} mode for the "
                         f"{surface} band (its roots are not the classical pattern): the frequency "
                         f"sweep cannot be designed from its modes; check the derivatives it is built from")
    lo = max(BAND_FLOOR_RAD_S, _mode_frequency_rad_s(slow) / decade_below)
    hi = min(BAND_CEILING_RAD_S, _mode_frequency_rad_s(fast) * factor_above)
    return ChannelBand(surface, float(lo), float(hi), slow.name, fast.name, excluded)


def scale_to_limits(excitation: Excitation, linear_model, speed_rel: float, limits: dict | None = None,
                    max_peak_rad: float = math.radians(2.0),
                    sample_rate_hz: float | None = None) -> Excitation:
    """Scale ``excitation`` so the linear model's response stays inside ``limits``.

    ``speed_rel`` [-]: the largest peak |dV/V| (the time-domain small class's bound,
    ``[nrmse.small] speed_rel`` of ``tolerances.toml``: q-bar goes as V^2), the limit of u
    unless ``limits`` gives one in m/s.

    The linear response of every logged output (in the logged units, see
    :data:`RESPONSE_LIMITS`) to the whole record is computed with
    python-control; the signal is scaled so that the worst output reaches
    its limit, and never beyond ``max_peak_rad`` [rad] of deflection.
    ``sample_rate_hz``: the rate [Hz] the response is computed at, a divisor of the
    integration rate — the record's own output rate, at which JSBSim's response is
    logged (:func:`rq4verify.compare.experiments.design.record_output_rate_hz`); default 20 Hz.
    python-control's forced response steps through every sample in Python: the RQ-4A's
    2895 s elevator low band at 20 Hz took 0.4 s of the worker's CPU, at its 10 Hz 0.2 s.
    """
    if limits is None:
        limits = dict(RESPONSE_LIMITS)
        # the speed as a fraction of the trim speed, as the time-domain small class bounds it
        limits["u_mps"] = speed_rel * linear_model.trim.condition.speed_mps
    sys = linear_model.longitudinal if excitation.surface == "elevator" else linear_model.lateral
    t = excitation.t_s
    # decimate for speed: the response is smooth at the record's output rate (its top line
    # and fastest root at a quarter of the Nyquist frequency or less), else 20 Hz
    step = max(1, int(round(1.0 / ((sample_rate_hz or 20.0) * excitation.dt_s))))
    tt, uu = t[::step], excitation.values_rad[::step]
    u = np.zeros((sys.ninputs, tt.size))
    u[short_names(sys.input_labels).index(excitation.surface)] = uu
    resp = ct.forced_response(sys, tt, u)
    ratio = 0.0
    for i, state in enumerate(short_names(sys.output_labels)):
        col = column_of(state)
        if col not in limits:
            continue
        peak = np.max(np.abs(resp.outputs[i])) * cv.PRESENTATION_FACTORS.get(state, 1.0)
        ratio = max(ratio, peak / limits[col])
    if ratio <= 0:
        return excitation
    factor = min(1.0 / ratio, max_peak_rad / excitation.peak_rad)
    return excitation.scaled(factor)
