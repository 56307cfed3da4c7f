"""Flying-qualities charts (compute and draw apart: these take FlyingQualities, return Figures).

* :func:`cap_zeta_figure` -- the short period on the CAP-zeta_sp plane with the Level 1-3
  boundaries of the category (8785C Table IV x Figures 1-3);
* :func:`dutch_roll_figure` -- the Dutch roll on the wn_d-zeta_d plane with the Level 1-3
  boundaries of Table VI (the larger zeta governs: zeta >= max(zeta_min, (zeta wn)_min / wn));
* :func:`level_map_figure` -- the level of each mode over a sweep's altitude x speed grid.

Each chart shows the analytic point and, when given, the point of the modes identified
in JSBSim runs, and (``cloud=``) the points of a Monte Carlo over the data's uncertainty
(``rq4-verify uncertainty``).
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Rectangle

from rq4verify.linear.flying_qualities import level_text, required_dutch_roll_zeta

from .style import MESH_KW, light_minor_ticks, plain_log_ticks

__all__ = ["cap_zeta_figure", "dutch_roll_figure", "level_map_figure", "LEVEL_COLORS"]

#: Fill colours of Levels 1, 2, 3 and "worse than Level 3".
LEVEL_COLORS = ("#b7e1b0", "#f3e39b", "#f4b48a", "#d9534f")


def _title(fq, what: str) -> str:
    return (f"{what}: {fq.standard}, Class {fq.aircraft_class.name}, Category {fq.category}")


def _points(ax, fq, identified, getter, label_fmt):
    for f, marker, label in ((fq, "o", "analytic model"), (identified, "x", "identified in JSBSim runs")):
        if f is None:
            continue
        xy = getter(f)
        if xy is None:
            continue
        m = f.mode(xy[2])
        ax.plot(xy[0], xy[1], marker, color="k", ms=9 if marker == "o" else 10,
                mfc="none" if marker == "o" else None, mew=1.6,
                label=f"{label}: {level_text(m.level)} ({label_fmt(xy)})")


def _cloud(ax, cloud, label: str) -> None:
    """Scatter a Monte Carlo's points (x, y arrays) under the markers."""
    if cloud is None:
        return
    x, y = (np.asarray(v, dtype=float) for v in cloud)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.any():
        ax.scatter(x[ok], y[ok], s=4, color="tab:blue", alpha=0.35, lw=0, zorder=2,
                   label=f"{int(ok.sum())} {label}")


def _fq_axes():
    """One 7.2 x 5.4 in axes with fixed margins [in] for the two-line title and the log tick labels
    (constrained_layout measured 0.05-0.08 s a chart: it lays the figure out by drawing it)."""
    w_in, h_in = 7.2, 5.4
    fig, ax = plt.subplots(figsize=(w_in, h_in))
    fig.subplots_adjust(left=0.85 / w_in, right=1.0 - 0.2 / w_in, bottom=0.6 / h_in, top=1.0 - 0.62 / h_in)
    return fig, ax


def cap_zeta_figure(fq, identified=None, cloud=None):
    """Short period on the CAP-zeta_sp plane (log-log) with the Level 1-3 boxes of the category.

    Parameters
    ----------
    fq : FlyingQualities
        The analytic model's levels (their boundaries are drawn).
    identified : FlyingQualities, optional
        Levels of the modes identified in JSBSim runs (second point).
    cloud : (array, array), optional
        zeta_sp [-] and CAP [1/(g s^2)] of Monte Carlo draws (scattered).
    """
    m = fq.mode("short_period")
    damp, cap = m.criterion("damping"), m.criterion("cap")
    x_lo, x_hi, y_lo, y_hi = 0.05, 3.0, 0.01, 30.0
    fig, ax = _fq_axes()
    ax.add_patch(Rectangle((x_lo, y_lo), x_hi - x_lo, y_hi - y_lo, color=LEVEL_COLORS[3], alpha=0.5, lw=0))
    ax.annotate("worse than Level 3", (x_lo, y_lo), textcoords="offset points", xytext=(4, 4), fontsize=8,
                color="0.25")
    for check_d, check_c in sorted(zip(damp.checks, cap.checks), key=lambda c: -c[0].level):
        b_d, b_c = check_d.boundaries, check_c.boundaries
        z0, z1 = b_d.get("zeta_min", x_lo), b_d.get("zeta_max", x_hi)
        c0, c1 = b_c.get("cap_min_per_g_s2", y_lo), b_c.get("cap_max_per_g_s2", y_hi)
        ax.add_patch(Rectangle((z0, c0), z1 - z0, c1 - c0, facecolor=LEVEL_COLORS[check_d.level - 1],
                               edgecolor="0.3", lw=0.8))
        ax.annotate(f"Level {check_d.level}", (z0, c1 if c1 < y_hi else c0), textcoords="offset points",
                    xytext=(3, -11 if c1 < y_hi else 3), fontsize=8, color="0.25")

    def point(f):
        v = f.mode("short_period").values()
        if "cap_per_g_s2" not in v:
            return None
        return v["zeta"], v["cap_per_g_s2"], "short_period"

    _cloud(ax, cloud, "Monte Carlo draws")
    _points(ax, fq, identified, point, lambda p: f"zeta {p[0]:.3f}, CAP {p[1]:.3f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    ax.set_xlabel("short-period damping ratio ζ_sp [-] (Table IV, 3.2.2.1.2)")
    ax.set_ylabel("CAP = ω_sp² / (n/α) [1/(g s²)] (3.2.2.1.1)")
    floors = [k for c in cap.checks for k in c.boundaries if k in ("wn_min_rad_s", "n_alpha_min_g_per_rad")]
    sub = ("; the ω_sp and n/α floors of the figure are not shown on this plane (they are checked)"
           if floors else "")
    ax.set_title(_title(fq, "Short period") + f"\nn/α per 6.2.5 (constant-speed steady state){sub}",
                 fontsize=9, y=1.0)
    ax.grid(True, alpha=0.3)
    light_minor_ticks(ax, "x", grid_kw={"alpha": 0.3})
    light_minor_ticks(ax, "y", grid_kw={"alpha": 0.3})
    plain_log_ticks(ax, "x")
    plain_log_ticks(ax, "y")
    ax.legend(loc="lower right", fontsize=8)
    return fig


def dutch_roll_figure(fq, identified=None, cloud=None):
    """Dutch roll on the wn_d-zeta_d plane with the Level 1-3 boundaries of Table VI.

    Each boundary is zeta_required(wn) = max(zeta_min, (zeta wn)_min / wn) for wn >= wn_min
    (:func:`rq4verify.linear.flying_qualities.required_dutch_roll_zeta`, with the
    |phi/beta| increment of the analytic model when it applies). ``cloud``: wn_d [rad/s]
    and zeta_d [-] of Monte Carlo draws (scattered).
    """
    m = fq.mode("dutch_roll")
    v = m.values()
    wn_pts = [v["wn_rad_s"]] + ([identified.mode("dutch_roll").values()["wn_rad_s"]]
                                if identified is not None and identified.mode("dutch_roll").level else [])
    z_pts = [v["zeta"]] + ([identified.mode("dutch_roll").values()["zeta"]]
                           if identified is not None and identified.mode("dutch_roll").level else [])
    if cloud is not None:
        cw, cz = (np.asarray(c, dtype=float) for c in cloud)
        ok = np.isfinite(cw) & np.isfinite(cz)
        wn_pts += [float(np.max(cw[ok]))] if ok.any() else []
        z_pts += [float(np.max(cz[ok])), float(np.min(cz[ok]))] if ok.any() else []
    w_hi = max(2.0, 1.3 * max(wn_pts))
    z_hi = max(0.6, 1.3 * max(z_pts))
    z_lo = min(-0.05, 1.3 * min(z_pts))
    w = np.linspace(1e-3, w_hi, 600)
    fig, ax = _fq_axes()
    ax.fill_between([0, w_hi], z_lo, z_hi, color=LEVEL_COLORS[3], alpha=0.5, lw=0)
    ax.annotate("worse than Level 3", (0.0, z_lo), textcoords="offset points", xytext=(4, 4), fontsize=8,
                color="0.25")
    crit = m.criterion("table_vi")
    for check in sorted(crit.checks, key=lambda c: -c.level):
        b = check.boundaries
        req = required_dutch_roll_zeta(b.get("zeta_min", 0.0), b.get("zeta_wn_min_rad_s", 0.0), w,
                                       fq.aircraft_class.name)
        ok = w >= b.get("wn_min_rad_s", 0.0)
        ax.fill_between(w, np.where(ok, req, z_hi), z_hi, where=ok, color=LEVEL_COLORS[check.level - 1],
                        lw=0)
        ax.plot(w[ok], req[ok], color="0.3", lw=0.9)
        if "wn_min_rad_s" in b:
            ax.plot([b["wn_min_rad_s"]] * 2, [req[ok][0], z_hi], color="0.3", lw=0.9)
        k = int(np.argmax(ok)) + len(w) // 12
        ax.annotate(f"Level {check.level}", (w[min(k, len(w) - 1)], req[min(k, len(w) - 1)]),
                    textcoords="offset points", xytext=(2, 3), fontsize=8, color="0.25")

    def point(f):
        d = f.mode("dutch_roll")
        if d.level is None:
            return None
        dv = d.values()
        return dv["wn_rad_s"], dv["zeta"], "dutch_roll"

    _cloud(ax, cloud, "Monte Carlo draws")
    _points(ax, fq, identified, point, lambda p: f"ωn {p[0]:.3f} rad/s, ζ {p[1]:.3f}, ζωn {p[0] * p[1]:.3f}")
    ax.set_xlim(0.0, w_hi)
    ax.set_ylim(z_lo, z_hi)
    ax.set_xlabel("Dutch-roll natural frequency ω_nd [rad/s]")
    ax.set_ylabel("Dutch-roll damping ratio ζ_d [-]")
    x = v.get("wn2_phi_beta_rad2_s2")
    note = (f"ω²|φ/β| = {x:.3g} (rad/s)²" + (" > 20: ζω minima raised" if x is not None and x > 20
                                              else " ≤ 20: no increase")) if x is not None else ""
    ax.set_title(_title(fq, "Dutch roll (Table VI, 3.3.1.1)") +
                 f"\nζ ≥ max(ζ_min, (ζω)_min/ω_n), ω_n ≥ ω_min; {note}", fontsize=9, y=1.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    return fig


def level_map_figure(altitudes_m, speeds_kt, levels: dict, category: str, aircraft_class: str,
                     differs: dict | None = None):
    """The level of each mode over an altitude x speed grid.

    Parameters
    ----------
    altitudes_m, speeds_kt : sequence of float
        Grid axes [m], [kt].
    levels : dict
        ``{mode: array [altitude, speed]}`` of levels 1-4 (NaN: no trim or not assessed).
    category, aircraft_class : str
    differs : dict, optional
        ``{mode: bool array}``: points where JSBSim's linearization gives another level
        (marked with a red dot).
    """
    modes = list(levels)
    n = len(modes)
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    w_in, h_in = 4.4 * ncol + 1.0, 3.4 * nrow
    fig, axes = plt.subplots(nrow, ncol, figsize=(w_in, h_in), squeeze=False)
    # fixed margins in inches, the colour bar in its own strip on the right: constrained_layout
    # measured 0.15 s of this figure's 0.39 s (it lays the figure out by drawing it)
    fig.subplots_adjust(left=0.6 / w_in, right=1.0 - 1.35 / w_in, bottom=0.55 / h_in, top=1.0 - 0.55 / h_in,
                        wspace=0.3, hspace=0.45)
    cmap = ListedColormap(LEVEL_COLORS)
    norm = BoundaryNorm([0.5, 1.5, 2.5, 3.5, 4.5], cmap.N)
    x = np.asarray(speeds_kt, dtype=float)
    y = np.asarray(altitudes_m, dtype=float) / 1e3
    art = None
    for ax, mode in zip(axes.ravel(), modes):
        z = np.asarray(levels[mode], dtype=float)
        if len(x) >= 2 and len(y) >= 2:
            art = ax.pcolormesh(x, y, np.ma.masked_invalid(z), shading="nearest", cmap=cmap, norm=norm,
                                **MESH_KW)
        else:
            xx, yy = np.meshgrid(x, y)
            art = ax.scatter(xx.ravel(), yy.ravel(), c=z.ravel(), marker="s", s=200, cmap=cmap, norm=norm)
        xx, yy = np.meshgrid(x, y)
        bad = ~np.isfinite(z)
        if bad.any():
            ax.plot(xx[bad], yy[bad], "x", color="0.5", ms=5)
        if differs is not None and mode in differs and np.any(differs[mode]):
            d = np.asarray(differs[mode], dtype=bool)
            ax.plot(xx[d], yy[d], ".", color="#b00", ms=6, label="JSBSim level differs")
            ax.legend(fontsize=7, loc="lower right")
        ax.set_title(mode.replace("_", " "), fontsize=9, y=1.0)
        ax.set_xlabel("true airspeed [kt]")
        ax.set_ylabel("altitude [km]")
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    if art is not None:
        cax = fig.add_axes((1.0 - 1.1 / w_in, 0.15, 0.18 / w_in, 0.7))
        cb = fig.colorbar(art, cax=cax, ticks=[1, 2, 3, 4])
        cb.ax.set_yticklabels(["Level 1", "Level 2", "Level 3", "worse"])
    fig.suptitle(f"MIL-F-8785C levels of the analytic model, Class {aircraft_class}, Category {category} "
                 f"(x: no trim)", fontsize=10)
    return fig
