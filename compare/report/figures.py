"""Figures of the main job and the commands (compute and draw apart: these take data, return a Figure).

The look (labels, ticks, format) is :mod:`.style`'s; the main job's list of figures is
:func:`rq4verify.compare.report.run_report.validation_figures`.
"""

from __future__ import annotations


import matplotlib.pyplot as plt
import numpy as np

from rq4verify._text import figure_text

from .style import axis_label, light_minor_ticks, plain_log_ticks, plain_symlog_ticks, reusable_figure

__all__ = ["mode_map_figure", "bode_nichols_figure", "response_figure", "time_comparison_figure", "margins_figure"]


def mode_map_figure(linear_model, comparison, title: str | None = None):
    """s-plane map of analytic and JSBSim eigenvalues.

    Parameters
    ----------
    linear_model : LinearModel or None
        Only names the figure.
    comparison : LinearizationComparison
        The eigenvalues of both sides (:func:`rq4verify.compare.linearization.compare_linearization`).
    title : str, optional
        Instead of ``linear_model``'s name (the report renders figures in worker processes,
        and a LinearModel does not pickle).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, longitudinal and lateral-directional: real and imaginary parts [1/s].
    """
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    pairs = (([comparison.analytic_modes, comparison.jsbsim_modes], ("short_period", "phugoid"),
              "longitudinal"),
             ([comparison.analytic_modes, comparison.jsbsim_modes], ("roll", "spiral", "dutch_roll"),
              "lateral-directional"))
    for ax, (mm, names, group) in zip(axes, pairs):
        ea, ej = ([np.array([getattr(m, n).eigenvalue for n in names if getattr(m, n)]) for m in mm])
        ea, ej = np.concatenate([ea, ea.conj()]), np.concatenate([ej, ej.conj()])
        ax.plot(ea.real, ea.imag, "o", mfc="none", ms=10, label="analytic")
        ax.plot(ej.real, ej.imag, "x", ms=8, label="JSBSim linearization")
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xscale("symlog", linthresh=1e-3)
        re_all = np.concatenate([ea.real, ej.real])
        ax.set_xlim(min(re_all.min() * 3.0, -1e-2), max(re_all.max() * 3.0, 1e-2))
        plain_symlog_ticks(ax)
        ax.set_xlabel("real part [1/s] (symlog: linear within ±0.001)")
        ax.set_ylabel("imaginary part [rad/s]")
        ax.set_title(f"{group} eigenvalues", y=1.0)
        ax.grid(True, alpha=0.3)
        light_minor_ticks(ax, "x", grid_kw={"alpha": 0.3})
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    if title is None:
        c = linear_model.condition
        title = f"{figure_text(linear_model.aircraft.title)}: {c.altitude_m:.0f} m, {c.speed_kt:.0f} kt TAS"
    fig.suptitle(title)
    return fig


def bode_nichols_figure(factored_name: str, bode, modal_marks: dict | None = None):
    """Bode magnitude/phase and Nichols chart of one transfer function.

    Parameters
    ----------
    bode : pandas.DataFrame
        :func:`rq4verify.linear.frequency.bode_data` output (omega_rad_s, magnitude_db, phase_deg).
    modal_marks : dict, optional
        ``{label: omega_rad_s}`` frequencies to mark (modal frequencies).
    """
    fig = plt.figure(figsize=(11, 4.5), constrained_layout=True)
    gs = fig.add_gridspec(2, 2, width_ratios=(1.4, 1))
    ax_m, ax_p, ax_n = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[:, 1])
    w = bode["omega_rad_s"].to_numpy()
    ax_m.semilogx(w, bode["magnitude_db"], color="C0")
    ax_p.semilogx(w, bode["phase_deg"], color="C0")
    ax_n.plot(bode["phase_deg"], bode["magnitude_db"], color="C0")
    for label, wm in (modal_marks or {}).items():
        if w[0] <= wm <= w[-1]:
            mag = np.interp(np.log(wm), np.log(w), bode["magnitude_db"])
            ph = np.interp(np.log(wm), np.log(w), bode["phase_deg"])
            ax_m.axvline(wm, color="0.6", ls=":", lw=0.8)
            ax_m.annotate(label, (wm, mag), textcoords="offset points", xytext=(3, 4), fontsize=8)
            ax_n.plot(ph, mag, "o", color="C1", ms=4)
            ax_n.annotate(label, (ph, mag), textcoords="offset points", xytext=(3, 3), fontsize=8)
    ax_m.set_ylabel("magnitude [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [rad/s]")
    ax_n.set_xlabel("phase [deg]")
    ax_n.set_ylabel("magnitude [dB]")
    ax_n.set_title("Nichols")
    for ax in (ax_m, ax_p, ax_n):
        ax.grid(True, which="both", alpha=0.3)
    plain_log_ticks(ax_m)
    plain_log_ticks(ax_p)
    ax_m.set_title(f"Bode: {factored_name}")
    return fig


def response_figure(name: str, step, ramp, unit: str, t_max_s: float | None = None):
    """Unit-step and saturated-ramp responses (DataFrames with t_s, input, output)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True, sharey=True)
    for ax, df, title in ((axes[0], step, "unit step"), (axes[1], ramp, "saturated ramp 0→1 in 10 s")):
        d = df if t_max_s is None else df[df.t_s <= t_max_s]
        ax.plot(d.t_s, d.output, color="C0", label=name)
        ax.plot(d.t_s, d.input, color="0.5", ls="-.", lw=0.8, label="input [deg]")
        ax.set_xlabel("time [s]")
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(f"response [{unit}]")
    axes[0].legend(loc="best")
    return fig


def time_comparison_figure(comparison):
    """Linear vs JSBSim histories of a time comparison, one panel a channel.

    Parameters
    ----------
    comparison : RunComparison
        A run compared channel by channel (:func:`rq4verify.compare.time.metrics.compare_run`).

    Returns
    -------
    matplotlib.figure.Figure
        Each channel's deviation from trim (in its column's unit) against time [s], JSBSim
        and linear, with the end of the compared window.
    """
    chans = comparison.channels

    def build():
        fig, axes = plt.subplots(len(chans), 1, figsize=(7.5, 1.9 * len(chans)), sharex=True)
        return fig, np.atleast_1d(axes)

    fig, axes = reusable_figure(("time_comparison", len(chans)), build)
    lin, nl = comparison.linear, comparison.nonlinear
    for ax, c in zip(axes, chans):
        ax.plot(nl["t_s"], nl[c.channel], label="JSBSim", lw=1.4)
        ax.plot(lin["t_s"], lin[c.channel], "--", label=f"linear ({comparison.model_label})", lw=1.1)
        ax.axvline(c.window.end_s, color="0.45", lw=0.9, ls=":",
                   label=f"end of the compared window ({c.window.limited_by})")
        ax.annotate("window end", (c.window.end_s, 0.97), xycoords=("data", "axes fraction"),
                    ha="right", va="top", fontsize=7, color="0.35", xytext=(-2, 0),
                    textcoords="offset points")
        ax.set_ylabel(axis_label(c.channel))
        ax.set_title(f"NRMSE {100 * c.nrmse:.2f} %", fontsize=8, loc="right", y=1.0)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(f"{comparison.condition_name}: {comparison.label}")
    h_in = fig.get_figheight()
    handles, labels = axes[0].get_legend_handles_labels()
    # the legend above the panels, below the title: it covers no data
    fig.legend(handles, labels, loc="upper center", ncol=3, fontsize=7, frameon=False,
               bbox_to_anchor=(0.5, 1.0 - 0.32 / h_in))
    # fixed margins: tight_layout draws the figure twice to measure it
    fig.subplots_adjust(left=0.13, right=0.97, top=1.0 - 0.75 / h_in, bottom=0.45 / h_in, hspace=0.45)
    return fig


#: Marker colour and symbol of each check status (the margins figure).
_STATUS_MARKS = {"passed": ("#2b8a2b", "o"), "failed": ("#c00000", "x")}


def margins_figure(rows):
    """Every check's |value| / tolerance [%] on a log axis, in report order, stages apart.

    ``rows``: :func:`rq4verify.compare.report.gallery.margin_rows` (stage, name, percent or
    None, status); the dashed line is the tolerance (100 %); not-judged checks are counted in
    the title.
    """
    fig, ax = plt.subplots(figsize=(10, 4.0), constrained_layout=True)
    for status, (color, marker) in _STATUS_MARKS.items():
        pts = [(i, max(r[2], 1e-3)) for i, r in enumerate(rows) if r[3] == status and r[2] is not None]
        if pts:
            x, y = zip(*pts)
            ax.plot(x, y, marker, color=color, ms=5, ls="none", label=status)
    ax.axhline(100.0, color="#c00000", ls="--", lw=1.0, label="tolerance")
    stages = list(dict.fromkeys(r[0] for r in rows))
    for s in stages:
        start = next(i for i, r in enumerate(rows) if r[0] == s)
        if start:
            ax.axvline(start - 0.5, color="0.7", lw=0.8)
        ax.annotate(s.replace("_", " "), (start - 0.4, 1.0), xycoords=("data", "axes fraction"),
                    va="bottom", fontsize=9)
    ax.set_yscale("log")
    plain_log_ticks(ax, "y")
    ax.set_xlim(-1, max(len(rows), 1))
    ax.set_xlabel("check (report order)")
    ax.set_ylabel("|value| / tolerance [%]")
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    n_nj = sum(r[3] == "not_judged" for r in rows)
    ax.set_title("Every check against its tolerance" + (f" ({n_nj} not judged, not shown)" if n_nj else ""),
                 pad=16)
    return fig
