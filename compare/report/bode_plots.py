"""Bode and Nichols figures of a channel validation.

Compute and plot apart: :func:`rq4verify.compare.frequency.curves.bode_curves`
turns a :class:`~rq4verify.compare.frequency.validation.ChannelValidation` into
plain arrays (:class:`~rq4verify.compare.frequency.curves.BodeCurves`, report
units); :func:`bode_figure` and :func:`nichols_figure` take those arrays and
return a Figure. Three curves each: the linear model, the nonlinear estimate
(points; low-coherence points hollow) and the fit; the coherent band shaded.

Drawing cost (the main job draws 16 of these): fixed margins instead of
``tight_layout`` (which draws every figure twice to measure it), plain-text
labels instead of mathtext, and a fixed legend corner instead of ``loc="best"``
(which searches the data): about half the time, the same content. In the
report (:func:`rq4verify.compare.report.style.render_figures`) each kind is drawn
into one reused figure per process (:func:`~rq4verify.compare.report.style.reusable_figure`).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..frequency.curves import BodeCurves
from .style import light_minor_ticks, plain_log_ticks, reusable_figure


def bode_figure(c: BodeCurves, title: str | None = None) -> plt.Figure:
    """Magnitude, phase and coherence against log frequency, coherent band shaded.

    Parameters
    ----------
    c : BodeCurves
        One channel's curves (:func:`rq4verify.compare.frequency.curves.bode_curves`).
    title : str, optional
        Default the channel's name.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes: magnitude [dB], phase [deg], coherence [-] against omega [rad/s].
    """
    fig, (ax_m, ax_p, ax_c) = reusable_figure("bode", lambda: plt.subplots(
        3, 1, sharex=True, figsize=(7.5, 8.5), gridspec_kw={"height_ratios": [3, 3, 1.4]}))
    ok, bad = c.usable, ~c.usable
    for ax in (ax_m, ax_p, ax_c):
        if c.band_rad_s:
            ax.axvspan(*c.band_rad_s, color="0.92", zorder=0)
        ax.grid(True, lw=0.3)
    ax_m.semilogx(c.omega_model_rad_s, c.magnitude_linear_db, "k-", lw=1.4, label=c.reference_label)
    if c.magnitude_constant_density_db is not None:
        ax_m.semilogx(c.omega_model_rad_s, c.magnitude_constant_density_db, "0.5", ls=":", lw=1.2,
                      label="linear, constant density (4-state)")
    ax_m.semilogx(c.omega_model_rad_s, c.magnitude_fit_db, "C1--", lw=1.2, label="fit")
    ax_m.semilogx(c.omega_estimate_rad_s[ok], c.magnitude_estimate_db[ok], "C0o", ms=4,
                  label="nonlinear estimate (H1)")
    if bad.any():
        ax_m.semilogx(c.omega_estimate_rad_s[bad], c.magnitude_estimate_db[bad], "o", mfc="none",
                      mec="C0", ms=4, label="estimate, low coherence")
    ax_m.set_ylabel(f"magnitude [dB re 1 {c.unit}]")
    ax_m.legend(loc="best", fontsize=8)
    ax_p.semilogx(c.omega_model_rad_s, c.phase_linear_deg, "k-", lw=1.4, label=c.reference_label)
    if c.phase_constant_density_deg is not None:
        ax_p.semilogx(c.omega_model_rad_s, c.phase_constant_density_deg, "0.5", ls=":", lw=1.2)
    ax_p.semilogx(c.omega_model_rad_s, c.phase_fit_deg, "C1--", lw=1.2, label="fit")
    ax_p.semilogx(c.omega_estimate_rad_s[ok], c.phase_estimate_deg[ok], "C0o", ms=4,
                  label="nonlinear estimate (H1)")
    if bad.any():
        ax_p.semilogx(c.omega_estimate_rad_s[bad], c.phase_estimate_deg[bad], "o", mfc="none",
                      mec="C0", ms=4)
    ax_p.set_ylabel("phase [deg]")
    ax_c.semilogx(c.omega_estimate_rad_s, c.coherence, "C2.-", lw=0.8, label="coherence")
    ax_c.set_ylim(0.0, 1.05)
    ax_c.set_ylabel("coherence \u03b3\u00b2 [-]")
    ax_c.set_xlabel("frequency [rad/s]")
    light_minor_ticks((ax_m, ax_p, ax_c), "x", grid_kw={"lw": 0.3})
    plain_log_ticks(ax_c)          # the three share the frequency axis
    fig.suptitle(title or f"{c.name}: Bode (shaded: \u03b3\u00b2 \u2265 0.9)")
    fig.subplots_adjust(left=0.13, right=0.97, top=0.94, bottom=0.07, hspace=0.12)
    return fig


def _nichols_axes():
    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    return fig, (ax,)


def nichols_figure(c: BodeCurves, title: str | None = None) -> plt.Figure:
    """Magnitude [dB] against phase [deg]; estimate points inside the coherent band filled.

    Parameters
    ----------
    c : BodeCurves
        One channel's curves (:func:`rq4verify.compare.frequency.curves.bode_curves`).
    title : str, optional
        Default the channel's name.

    Returns
    -------
    matplotlib.figure.Figure
        The Nichols chart of the linear model(s), the fit and the JSBSim estimate.
    """
    fig, (ax,) = reusable_figure("nichols", _nichols_axes)
    ax.plot(c.phase_linear_deg, c.magnitude_linear_db, "k-", lw=1.4, label=c.reference_label)
    if c.magnitude_constant_density_db is not None:
        ax.plot(c.phase_constant_density_deg, c.magnitude_constant_density_db, "0.5", ls=":", lw=1.2,
                label="linear, constant density (4-state)")
    ax.plot(c.phase_fit_deg, c.magnitude_fit_db, "C1--", lw=1.2, label="fit")
    inband = np.zeros_like(c.usable)
    if c.band_rad_s:
        inband = (c.omega_estimate_rad_s >= c.band_rad_s[0]) & (c.omega_estimate_rad_s <= c.band_rad_s[1])
    ax.plot(c.phase_estimate_deg[inband], c.magnitude_estimate_db[inband], "C0o", ms=4,
            label="nonlinear estimate, coherent band")
    if (~inband).any():
        ax.plot(c.phase_estimate_deg[~inband], c.magnitude_estimate_db[~inband], "o", mfc="none",
                mec="C0", ms=4, label="nonlinear estimate, outside band")
    ax.set_xlabel("phase [deg]")
    ax.set_ylabel(f"magnitude [dB re 1 {c.unit}]")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or f"{c.name}: Nichols", y=1.0)
    fig.subplots_adjust(left=0.12, right=0.97, top=0.93, bottom=0.09)
    return fig
