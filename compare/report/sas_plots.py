"""Figures of the SAS job (compute and draw apart: these take data, return a Figure).

* :func:`nichols_loop_figure` -- the broken loop of one SAS loop on the Nichols chart:
  the linear L (dense), JSBSim's H1 lines, the critical point (-180 deg, 0 dB) and the
  margins (phase margin at each gain crossover, gain margin at each phase crossover).
* :func:`root_locus_figure` -- the design's root locus: the branch of the loop's mode
  over the searched gains, where the targets hold, the design gain.
* :func:`closed_loop_modes_figure` -- open-loop, analytic and JSBSim closed-loop roots.
"""

from __future__ import annotations

import numpy as np
import matplotlib.pyplot as plt

from .figures import MESH_KW

__all__ = ["nichols_loop_figure", "root_locus_figure", "closed_loop_modes_figure", "fixed_gain_map_figure"]


def _nichols_xy(L):
    mag = 20.0 * np.log10(np.abs(L))
    ph = np.degrees(np.unwrap(np.angle(L)))
    # the branch whose phase is nearest -180 deg at the strongest coupling
    k = np.round((ph[np.argmax(mag)] + 180.0) / 360.0)
    return ph - 360.0 * k, mag


def nichols_loop_figure(res, title: str = ""):
    """Nichols chart of a :class:`rq4verify.compare.frequency.broken_loop.BrokenLoopResult`."""
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    ph_l, mag_l = _nichols_xy(res.curve_linear)
    ax.plot(ph_l, mag_l, "-", color="C0", lw=1.4, label="linear loop L(jω)")
    # measured lines on the same branch as the linear curve at the same frequencies
    ph_lin_lines = np.interp(np.log10(res.omega_rad_s), np.log10(res.curve_omega_rad_s), ph_l)
    ph_m = np.degrees(np.angle(res.measured))
    ph_m = ph_m + 360.0 * np.round((ph_lin_lines - ph_m) / 360.0)
    sel = res.in_band
    ax.plot(ph_m[sel], 20 * np.log10(np.abs(res.measured[sel])), "o", ms=3.5, mfc="none", color="C3",
            label="JSBSim, loop-break multisine (H1)")
    if (~sel).any():
        ax.plot(ph_m[~sel], 20 * np.log10(np.abs(res.measured[~sel])), ".", ms=3, color="0.6",
                label="JSBSim, outside the coherent band")
    ax.plot([-180.0], [0.0], "k+", ms=14, mew=2, label="critical point")
    lw_c = np.log10(res.curve_omega_rad_s)
    for c in res.margins_linear.crossovers:
        if not lw_c[0] <= np.log10(c.omega_rad_s) <= lw_c[-1]:
            continue
        if c.kind == "gain":
            ph = float(np.interp(np.log10(c.omega_rad_s), lw_c, ph_l))   # on the plotted branch
            ax.annotate(f"PM {c.margin:.1f}° @ {c.omega_rad_s:.3g} rad/s", (ph, 0.0), fontsize=7,
                        xytext=(5, 6), textcoords="offset points")
        else:
            ax.annotate(f"GM {c.margin:.1f} dB @ {c.omega_rad_s:.3g} rad/s", (-180.0, c.magnitude_db),
                        fontsize=7, xytext=(5, -10), textcoords="offset points")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("phase of L [deg]")
    ax.set_ylabel("|L| [dB]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or f"{res.loop} loop broken at its SAS command (other loops closed)")
    return fig


def root_locus_figure(loop_design, closed_loop=None, title: str = ""):
    """The branch of the loop's mode over the searched gain (a :class:`LoopDesign`)."""
    ld = loop_design
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    k = np.abs(ld.gains_rad_per_rad_s)
    # up to three times the upper end of the feasible gains (beyond, the branch leaves the mode)
    k_max = 3.0 * abs(ld.interval_rad_per_rad_s[1]) if ld.interval_rad_per_rad_s else k.max()
    show = k <= k_max
    z = ld.branch[show]
    z = z.real + 1j * np.abs(z.imag)            # the upper member of a pair
    ok = ld.met[show]
    ax.plot(z.real, z.imag, "-", color="0.5", lw=1.0,
            label=f"{ld.loop.kind.mode} branch, |K| from 0 to {k_max:.3g}")
    ax.plot(z.real[ok], z.imag[ok], ".", color="C2", ms=4, label="targets met")
    ax.plot(z.real[0], z.imag[0], "x", color="k", ms=9, mew=2, label="open loop")
    if closed_loop is not None:
        mode = getattr(closed_loop.modes, ld.loop.kind.mode)
        if mode is not None:
            ax.plot(mode.eigenvalue.real, abs(mode.eigenvalue.imag), "o", color="C3", ms=9, mfc="none",
                    mew=2, label=f"design K = {ld.loop.gain_rad_per_rad_s:.4g} rad/(rad/s)")
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or f"{ld.loop.name} damper: root locus of the {ld.loop.kind.mode}")
    return fig


def closed_loop_modes_figure(analytic, jsbsim, title: str = ""):
    """s-plane: open-loop roots, analytic and JSBSim-linearization closed-loop roots (ClosedLoopModels)."""
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    ol = np.array(list(analytic.closed_loop_modes.open_loop_roots.values()))
    ca = np.array(list(analytic.closed_loop_modes.roots.values()))
    cj = np.array(list(jsbsim.closed_loop_modes.roots.values()))
    ax.plot(ol.real, ol.imag, "x", color="0.4", ms=8, label="open loop (with actuators, filters)")
    ax.plot(ca.real, ca.imag, "o", mfc="none", ms=10, color="C0", label="closed loop, analytic")
    ax.plot(cj.real, cj.imag, "+", ms=9, color="C3", label="closed loop, JSBSim linearization + XML FCS")
    ax.set_xscale("symlog", linthresh=1e-2)
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("real part [1/s] (symlog)")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or "closed-loop roots")
    return fig


def fixed_gain_map_figure(fixed, altitudes_m, speeds_kt):
    """Where the fixed-gain SAS meets its targets over the grid, with its closed-loop Dutch-roll
    zeta wn and short-period zeta (a :class:`rq4verify.compare.runs.fixed_gain.FixedGainSweep`)."""
    from matplotlib.colors import ListedColormap

    h, v = np.asarray(altitudes_m, float), np.asarray(speeds_kt, float)
    met = fixed.met_map(h.size, v.size)
    cols = fixed.columns()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), constrained_layout=True)

    def grid(col):
        return cols[col].to_numpy(dtype=float).reshape(h.size, v.size)

    def edges(x):
        if x.size == 1:
            return np.array([x[0] - 0.5, x[0] + 0.5])
        mid = 0.5 * (x[1:] + x[:-1])
        return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])

    ve, he = edges(v), edges(h)
    ax = axes[0]
    ax.pcolormesh(ve, he, np.ma.masked_invalid(met), cmap=ListedColormap(["#d9534f", "#5cb85c"]), vmin=0, vmax=1,
                  **MESH_KW)
    ax.set_title("targets met (green) / not (red); blank: no trim")
    for ax, col, title in ((axes[1], "sas_dutch_roll_zeta_wn_rad_s", "Dutch roll ζωn [rad/s]"),
                           (axes[2], "sas_short_period_zeta", "short-period ζ")):
        if cols[col].isna().all():
            ax.set_title(f"{title}: no loop")
            continue
        pc = ax.pcolormesh(ve, he, np.ma.masked_invalid(grid(col)), cmap="viridis", **MESH_KW)
        fig.colorbar(pc, ax=ax)
        ax.set_title(f"closed loop {title}")
    c = fixed.design_condition
    for ax in axes:
        ax.plot([c.speed_kt], [c.altitude_m], "w*", ms=14, mec="k", label="design point")
        ax.set_xlabel("true airspeed [kt]")
        ax.set_ylabel("altitude [m]")
    axes[0].legend(loc="best", fontsize=8)
    gains = ", ".join(f"{lp.name} K = {lp.gain_rad_per_rad_s:.3g}" for lp in fixed.design.design.loops)
    fig.suptitle(f"fixed-gain SAS designed at {c.name} ({c.altitude_m:.0f} m, {c.speed_kt:.0f} kt): {gains}")
    return fig
