"""Figures of a trim sweep (compute and plot apart: these take a SweepResult, return Figures).

* :func:`mode_map_figure` -- JSBSim modal frequency, damping and time
  constants over the altitude x speed envelope, and the largest analytic vs
  JSBSim discrepancy;
* :func:`root_locus_figure` -- the JSBSim eigenvalues as the speed varies, at
  up to three altitudes (analytic ones as open circles);
* :func:`trim_curves_figure` -- trim alpha, elevator and throttle against
  speed, one curve per altitude (analytic lines, JSBSim crosses);
* :func:`level_maps_figure` -- the MIL-F-8785C level of each mode over the
  envelope (analytic model; points where JSBSim's linearization gives another
  level are marked).

Plots are in degrees and knots (the output edge); points that do not trim are
blank in the maps and absent from the curves.
"""

from __future__ import annotations

import math
from functools import partial

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from rq4verify._text import figure_text
from rq4verify.vocabulary import MODES_OF_SUBSYSTEM

from ..verdicts.tolerances import default_tolerances
from .fq_plots import level_map_figure
from .sas_plots import fixed_gain_map_figure
from .style import MESH_KW, light_minor_ticks, plain_symlog_ticks


_MAP_PANELS = (("short_period_wn_rad_s", "short period ω_n [rad/s]"),
               ("short_period_zeta", "short period ζ [-]"),
               ("phugoid_wn_rad_s", "phugoid ω_n [rad/s]"),
               ("phugoid_zeta", "phugoid ζ [-]"),
               ("dutch_roll_wn_rad_s", "Dutch roll ω_n [rad/s]"),
               ("dutch_roll_zeta", "Dutch roll ζ [-]"),
               ("roll_tau_s", "roll τ [s]"),
               ("spiral_tau_s", "spiral τ [s] (<0 unstable)"))


def _grid(result, getter) -> np.ndarray:
    """Array [altitude, speed] of ``getter(point)`` (NaN where None)."""
    n_v = len(result.speeds_kt)
    z = np.full((len(result.altitudes_m), n_v), np.nan)
    for k, p in enumerate(result.points):
        v = getter(p)
        if v is not None:
            z[k // n_v, k % n_v] = v
    return z


def _map(ax, fig, result, z, title, cmap="viridis", norm=None):
    x = np.asarray(result.speeds_kt, dtype=float)
    y = np.asarray(result.altitudes_m, dtype=float) / 1e3
    if len(x) >= 2 and len(y) >= 2:
        art = ax.pcolormesh(x, y, np.ma.masked_invalid(z), shading="nearest", cmap=cmap, norm=norm, **MESH_KW)
    else:
        xx, yy = np.meshgrid(x, y)
        art = ax.scatter(xx.ravel(), yy.ravel(), c=z.ravel(), marker="s", s=200, cmap=cmap, norm=norm)
    bad = ~np.isfinite(z)
    if bad.any():
        xx, yy = np.meshgrid(x, y)
        ax.plot(xx[bad], yy[bad], "x", color="0.5", ms=5, label="no trim")
    outside = _grid(result, lambda p: 1.0 if p.status == "outside_data_envelope" else None)
    if np.isfinite(outside).any():   # computed, never validated: marked on every map
        xx, yy = np.meshgrid(x, y)
        sel = np.isfinite(outside)
        ax.plot(xx[sel], yy[sel], "s", mfc="none", mec="0.35", ms=9, label="outside the data's envelope")
    fig.colorbar(art, ax=ax)
    ax.set_title(title, fontsize=9, y=1.0)
    ax.set_xlabel("true airspeed [kt]")
    ax.set_ylabel("altitude [km]")


def mode_map_figure(result):
    """Modal quantities of the JSBSim linearization over the envelope (3 x 3 panels)."""
    fig, axes = plt.subplots(3, 3, figsize=(13, 10.5))
    fig.subplots_adjust(left=0.05, right=0.98, bottom=0.05, top=0.93, wspace=0.28, hspace=0.38)
    for ax, (attr, title) in zip(axes.flat, _MAP_PANELS):
        z = _grid(result, lambda p, a=attr: None if p.jsbsim_modes is None else getattr(p.jsbsim_modes, a))
        cmap, norm = "viridis", None
        if attr == "spiral_tau_s" and np.isfinite(z).any():
            # tau_S crosses +/- infinity where the spiral changes stability: plot 1/tau
            z = np.where(np.isfinite(z), 1.0 / z, np.nan)
            title = "spiral 1/τ [1/s] (>0 stable)"
            lim = np.nanmax(np.abs(z)) or 1.0
            cmap, norm = "coolwarm_r", matplotlib.colors.Normalize(-lim, lim)
        _map(ax, fig, result, z, title, cmap, norm)
    ax = axes.flat[-1]
    z = _grid(result, lambda p: p.max_mode_discrepancy_pct)
    with np.errstate(divide="ignore", invalid="ignore"):
        zl = np.log10(np.where(z > 0, z, np.nan))
    rtol = (result.tolerances or default_tolerances()).linearization.mode_rtol   # the sweep's own
    _map(ax, fig, result, zl, f"log10 max mode discrepancy [%] (tolerance "
         f"{100 * rtol['short_period', 'wn_rad_s']:g} %, spiral {100 * rtol['spiral', 'tau_s']:g} %)", "magma")
    for k, p in enumerate(result.points):
        if p.status == "mismatch":
            n_v = len(result.speeds_kt)
            ax.plot(result.speeds_kt[k % n_v], result.altitudes_m[k // n_v] / 1e3, "o", mfc="none",
                    mec="red", ms=12)
    fig.suptitle(f"{figure_text(result.source.aircraft.title)}: JSBSim modes over the envelope (ISA, level flight)")
    return fig


def _altitude_indices(result, n: int = 3) -> list[int]:
    m = len(result.altitudes_m)
    if m <= n:
        return list(range(m))
    return sorted({0, m // 2, m - 1})


def root_locus_figure(result, altitudes_m=None):
    """Eigenvalues across speed at a few altitudes (lowest, middle, highest by default)."""
    idx = (_altitude_indices(result) if altitudes_m is None
           else [result.altitudes_m.index(h) for h in altitudes_m])
    n_v = len(result.speeds_kt)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    fig.subplots_adjust(left=0.05, right=0.9, bottom=0.22, top=0.86, wspace=0.25)
    groups = ((axes[0], ("short_period",), "short period"), (axes[1], ("phugoid",), "phugoid"),
              (axes[2], MODES_OF_SUBSYSTEM["lateral"], "lateral-directional"))
    markers = ("x", "+", "1", "2", "3")
    vmin, vmax = min(result.speeds_kt), max(result.speeds_kt)
    norm = matplotlib.colors.Normalize(vmin, vmax if vmax > vmin else vmin + 1.0)
    cmap = plt.get_cmap("viridis")
    for ax, modes, title in groups:
        for mk, i in zip(markers, idx):
            first = True
            for j in range(n_v):
                p = result.points[i * n_v + j]
                for side, mv, style in (("JSBSim", p.jsbsim_modes, mk), ("analytic", p.analytic_modes, "o")):
                    if mv is None:
                        continue
                    eig = mv.eigenvalues()
                    lam = [l for m in modes for l in eig.get(m, [])]
                    if not lam:
                        continue
                    kw = dict(color=cmap(norm(result.speeds_kt[j])))
                    if style == "o":
                        kw = dict(mfc="none", mec=kw["color"], ms=7, alpha=0.5)
                    label = (f"{result.altitudes_m[i] / 1e3:g} km (JSBSim)"
                             if first and side == "JSBSim" else None)
                    ax.plot([l.real for l in lam], [l.imag for l in lam], style, label=label, **kw)
                    if side == "JSBSim":
                        first = False
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        if title == "lateral-directional":
            ax.set_xscale("symlog", linthresh=1e-3)
            plain_symlog_ticks(ax)
        ax.set_xlabel("real part [1/s]" + (" (symlog: linear within ±0.001)"
                                           if title == "lateral-directional" else ""))
        ax.set_ylabel("imaginary part [rad/s]")
        ax.set_title(f"{title}: speed {vmin:g}–{vmax:g} kt (colour); ○ analytic", fontsize=10, y=1.0)
        ax.grid(True, alpha=0.3)
        if title == "lateral-directional":
            light_minor_ticks(ax, "x", grid_kw={"alpha": 0.3})
    # one legend for the three panels (the altitudes' markers), under the titles
    handles, labels = max((a.get_legend_handles_labels() for a in axes), key=lambda hl: len(hl[1]))
    if handles:   # no JSBSim point (none trims): no legend, no warning
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False,
                   title="altitude (JSBSim markers)", title_fontsize=8)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), cax=fig.add_axes((0.92, 0.22, 0.012, 0.64)),
                 label="true airspeed [kt]")
    fig.suptitle(f"{figure_text(result.source.aircraft.title)}: root locus across speed")
    return fig


def trim_curves_figure(result):
    """Trim alpha [deg], elevator [deg] and throttle [-] against speed, one curve per altitude."""
    n_v = len(result.speeds_kt)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    fig.subplots_adjust(left=0.05, right=0.87, bottom=0.12, top=0.88, wspace=0.25)
    quantities = (("alpha_deg", "trim α [deg]"), ("elevator_deg", "trim δe [deg]"),
                  ("throttle", "throttle [-]"))
    colors = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, max(1, len(result.altitudes_m))))
    v = np.asarray(result.speeds_kt, dtype=float)
    for ax, (attr, label) in zip(axes, quantities):
        for i, h in enumerate(result.altitudes_m):
            pts = result.points[i * n_v:(i + 1) * n_v]
            a = [math.nan if p.analytic_trim is None else getattr(p.analytic_trim, attr) for p in pts]
            j = [math.nan if p.jsbsim_trim is None else getattr(p.jsbsim_trim, attr) for p in pts]
            ax.plot(v, a, "-", color=colors[i], label=f"{h / 1e3:g} km")
            ax.plot(v, j, "x", color=colors[i])
        ax.set_xlabel("true airspeed [kt]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    # outside the panels, right of them: the curves fill the axes
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(0.875, 0.5), fontsize=8,
               title="altitude\n(— analytic,\n× JSBSim)", title_fontsize=8, frameon=False)
    fig.suptitle(f"{figure_text(result.source.aircraft.title)}: level-flight trim (ISA)")
    return fig


def sweep_figures(result) -> dict:
    """``{name: draw}`` of every sweep figure (none if no point trimmed); ``draw()`` returns the
    Figure. Each ``draw`` pickles, so :func:`rq4verify.compare.report.style.render_figures` can draw
    them in worker processes."""
    if not any(p.jsbsim_modes is not None or p.analytic_modes is not None for p in result.points):
        return {}
    out = {"mode_maps": partial(mode_map_figure, result), "root_locus": partial(root_locus_figure, result),
           "trim_curves": partial(trim_curves_figure, result), "level_maps": partial(level_maps_figure, result)}
    if getattr(result, "sas", None) is not None:      # rq4-verify sweep --sas
        out["sas_fixed_gain_map"] = partial(fixed_gain_map_figure, result.sas, result.altitudes_m,
                                            result.speeds_kt)
    return out


def level_maps_figure(result):
    """MIL-F-8785C level of every mode over the grid (analytic model), JSBSim disagreements marked."""

    analytic, jsbsim = result.levels("analytic"), result.levels("jsbsim")
    differs = {m: np.isfinite(analytic[m]) & np.isfinite(jsbsim[m]) & (analytic[m] != jsbsim[m])
               for m in analytic}
    return level_map_figure(result.altitudes_m, result.speeds_kt, analytic, result.category,
                            result.aircraft_class.name, differs)
