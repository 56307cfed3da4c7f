"""Bode and Nichols curves of a channel validation, as plain arrays (for the report layer to draw).

:func:`bode_curves` turns a :class:`~rq4verify.compare.frequency.validation.ChannelValidation`
into :class:`BodeCurves` in report units: dB of deg/deg, (deg/s)/deg or
(m/s)/deg; phase in deg; frequency in rad/s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import control as ct
import numpy as np

from rq4verify.linear.transfer import _gain_unit

__all__ = ["BodeCurves", "bode_curves"]


@dataclass(frozen=True, eq=False)
class BodeCurves:
    """Arrays for one channel's Bode/Nichols figures (report units).

    omega_* [rad/s], magnitude_* [dB], phase_* [deg] (unwrapped; the estimate's
    and the fit's phase aligned to the linear curve by whole turns),
    coherence [-] (gamma^2), usable: gamma^2 >= coherence_min, band_rad_s:
    [lo, hi] of gamma^2 >= coherence_band (None if empty).
    """

    name: str
    unit: str
    omega_model_rad_s: np.ndarray = field(repr=False)
    magnitude_linear_db: np.ndarray = field(repr=False)
    phase_linear_deg: np.ndarray = field(repr=False)
    magnitude_fit_db: np.ndarray = field(repr=False)
    phase_fit_deg: np.ndarray = field(repr=False)
    omega_estimate_rad_s: np.ndarray = field(repr=False)
    magnitude_estimate_db: np.ndarray = field(repr=False)
    phase_estimate_deg: np.ndarray = field(repr=False)
    coherence: np.ndarray = field(repr=False)
    usable: np.ndarray = field(repr=False)
    band_rad_s: list | None
    reference_label: str
    magnitude_constant_density_db: np.ndarray | None = field(default=None, repr=False)
    phase_constant_density_deg: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                for k, v in dataclasses.asdict(self).items()}


def _align(phase, ref_w, ref_phase, w):
    """Shift ``phase`` by whole turns to sit closest to the reference curve."""
    ref = np.interp(np.log(w), np.log(ref_w), ref_phase)
    turns = np.round((ref - phase) / 360.0)
    return phase + 360.0 * np.median(turns)


def bode_curves(channel, linear_model, *, n_points: int = 400, constant_density_model=None) -> BodeCurves:
    """The Bode curves of one validated channel, for the figures.

    Parameters
    ----------
    channel : ChannelValidation
        One channel of a :class:`~rq4verify.compare.frequency.validation.BodeValidation`.
    linear_model : LinearModel
        The channel's reference model (altitude-coupled for the elevator).
    n_points : int
        Frequencies of the linear curves, log-spaced over the estimate's band widened by 2
        on each side.
    constant_density_model : LinearModel, optional
        Adds the 4-state model's curve (the report's kind of model).

    Returns
    -------
    BodeCurves
        Magnitude [dB] and phase [deg] against omega [rad/s] of the linear model(s), the
        JSBSim estimate with its coherence and the fit; the linear curves carry the channel's
        input delay (``channel.input_delay_at``: JSBSim's one frame of the record flying each
        frequency), as in the checks.
    """
    out, inp = channel.name.split("/")
    est = channel.estimate
    lo, hi = est.omega_rad_s.min(), est.omega_rad_s.max()
    w = np.geomspace(lo / 2.0, hi * 2.0, n_points)
    delays = channel.input_delay_at(w)
    delays = np.where(np.isfinite(delays), delays, 0.0)
    lag = np.exp(-1j * w * delays)
    lo_ms, hi_ms = 1e3 * float(delays.min()), 1e3 * float(delays.max())
    late = ("" if not hi_ms else f", input {hi_ms:.2f} ms late" if hi_ms - lo_ms < 1e-9 else
            f", input one step late ({lo_ms:.2f}-{hi_ms:.2f} ms)")
    tf = linear_model.transfer_function(out, inp, units="report")
    g = np.asarray(ct.frequency_response(tf, w).complex).reshape(-1) * lag
    ph_lin = np.degrees(np.unwrap(np.angle(g)))
    fit = channel.fit.frequency_response(w)
    ph_fit = _align(np.degrees(np.unwrap(np.angle(fit))), w, ph_lin, w)
    cd_mag = cd_ph = None
    if constant_density_model is not None:
        g0 = np.asarray(ct.frequency_response(
            constant_density_model.transfer_function(out, inp, units="report"), w).complex).reshape(-1) * lag
        cd_mag = 20 * np.log10(np.abs(g0))
        cd_ph = _align(np.degrees(np.unwrap(np.angle(g0))), w, ph_lin, w)
    h = est.response_report()
    ph_est = _align(np.degrees(np.unwrap(np.angle(h))), w, ph_lin, est.omega_rad_s)
    return BodeCurves(
        name=channel.name, unit=_gain_unit(out, inp), omega_model_rad_s=w,
        magnitude_linear_db=20 * np.log10(np.abs(g)), phase_linear_deg=ph_lin,
        magnitude_fit_db=20 * np.log10(np.abs(fit)), phase_fit_deg=ph_fit,
        omega_estimate_rad_s=est.omega_rad_s, magnitude_estimate_db=est.magnitude_db(),
        phase_estimate_deg=ph_est, coherence=est.coherence, usable=est.usable,
        band_rad_s=channel.band_rad_s,
        reference_label=(("linear, altitude-coupled" if channel.reference == "altitude_coupled"
                          else "linear") + late),
        magnitude_constant_density_db=cd_mag, phase_constant_density_deg=cd_ph)
