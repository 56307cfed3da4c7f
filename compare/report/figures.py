"""Figures of the main job and the commands (compute and draw apart: these take data, return a Figure).

No backend is chosen here: the command line selects Agg
(:func:`rq4verify.compare.cli.main`); a script or notebook keeps its own.
"""

from __future__ import annotations

import math
from functools import partial

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["mode_map_figure", "FIGURE_FORMAT", "figure_bytes", "bode_nichols_figure", "response_figure",
           "time_comparison_figure", "validation_figures", "axis_label", "plain_symlog_ticks",
           "plain_log_ticks", "light_minor_ticks", "MESH_KW"]

#: Symbols of the channel names (the part before the unit suffix).
_SYMBOLS = {"alpha": "α", "beta": "β", "theta": "θ", "phi": "φ", "psi": "ψ", "gamma": "γ"}
#: Unit suffixes of the channel names and how an axis writes them (longest first).
_UNIT_SUFFIXES = (("_rad_s", "rad/s"), ("_mps", "m/s"), ("_dps", "deg/s"), ("_deg", "deg"),
                  ("_rad", "rad"), ("_m", "m"), ("_s", "s"), ("_N", "N"))


def axis_label(channel: str) -> str:
    """The axis label of a channel name: ``u_mps`` -> ``u [m/s]``, ``beta_deg`` -> ``β [deg]``."""
    for suffix, unit in _UNIT_SUFFIXES:
        if channel.endswith(suffix):
            base = channel[: -len(suffix)]
            return f"{_SYMBOLS.get(base, base)} [{unit}]"
    return _SYMBOLS.get(channel, channel)


def _plain_tick(x, _pos=None) -> str:
    if x == 0:
        return "0"
    return f"{x:g}".replace("-", "\u2212")


#: Unicode superscripts of an exponent's characters.
_SUPERSCRIPTS = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _decade_tick(x, _pos=None) -> str:
    if not x > 0:
        return ""
    e = round(math.log10(x))
    if abs(math.log10(x) - e) > 1e-9:     # not a decade (an axis spanning less than one)
        return _plain_tick(x)
    return "10" + str(e).translate(_SUPERSCRIPTS)


def plain_log_ticks(ax, axis: str = "x") -> None:
    """Decade tick labels of a log axis as plain text with Unicode superscripts (10⁻¹, 10⁰,
    10¹) instead of matplotlib's mathtext ``$10^{-1}$``: the same labels, but parsing the
    mathtext was about 40 % of a Bode figure's CPU (8 Bode figures, min of 8 runs on a loaded
    machine: 0.94 s with mathtext, 0.53 s without). Call it after the last ``semilogx``
    (setting the scale resets the formatter); axes sharing the axis share the formatter."""
    import matplotlib.ticker as mticker
    target = ax.xaxis if axis == "x" else ax.yaxis
    target.set_major_formatter(mticker.FuncFormatter(_decade_tick))


def plain_symlog_ticks(ax, axis: str = "x", max_ticks: int = 7) -> None:
    """Decimal tick labels on a symlog axis (−1, −0.1, −0.01, 0, 0.01) instead of −10⁰, −10⁻¹;
    call it once the limits are set (more than ``max_ticks`` decades: every other one)."""
    import matplotlib.ticker as mticker
    target = ax.xaxis if axis == "x" else ax.yaxis
    lo, hi = ax.get_xlim() if axis == "x" else ax.get_ylim()
    ticks = [t for t in target.get_majorticklocs() if lo <= t <= hi]
    if len(ticks) > max_ticks:   # crowded decades: zero and every other decade on each side
        neg = [t for t in ticks if t < 0][::-1][::2][::-1]
        pos = [t for t in ticks if t > 0][::2]
        target.set_major_locator(mticker.FixedLocator(neg + [0.0] + pos))
    target.set_major_formatter(mticker.FuncFormatter(_plain_tick))
    target.set_minor_formatter(mticker.NullFormatter())


#: Figure templates of this process, reused while :func:`reusing_figures` is active
#: (``{key: (figure, axes)}``): see :func:`reusable_figure`.
_TEMPLATES: dict = {}
_REUSE = [False]


class reusing_figures:
    """Context in which :func:`reusable_figure` hands back one figure per kind, emptied.

    Building a figure's axes, ticks and labels is about half of drawing it; the report
    renders 6 time comparisons and 8 Bode and 8 Nichols charts of identical layout, so
    :func:`render_figures` draws each kind into one figure per process, saved
    (:func:`figure_bytes`) before the next one reuses it (the bytes are the same as from a new
    figure: tested).
    Outside this context (a script, a notebook) every call returns a new figure.
    """

    def __enter__(self):
        self._was = _REUSE[0]
        _REUSE[0] = True
        return self

    def __exit__(self, *exc):
        _REUSE[0] = self._was
        return False


def _empty(fig, axes) -> None:
    """Remove what a figure function drew (artists, legends, titles), keep axes and ticks."""
    for leg in list(fig.legends):
        leg.remove()
    for ax in axes:
        for group in (ax.lines, ax.collections, ax.patches, ax.texts, ax.images, ax.artists):
            for art in list(group):
                art.remove()
        if ax.legend_ is not None:
            ax.legend_.remove()
        for loc in ("left", "center", "right"):
            ax.set_title("", loc=loc)
        ax.set_prop_cycle(None)       # colours restart at C0
        ax.relim()
        ax.autoscale(True)
        for which in ("x", "y"):      # light_minor_ticks set NullLocator: give the scale's back
            target = ax.xaxis if which == "x" else ax.yaxis
            saved = getattr(target, "_rq4_minor_locator", None)
            if saved is not None:
                target.set_minor_locator(saved)


def reusable_figure(key, build):
    """``build()`` -> ``(figure, axes)``; inside :func:`reusing_figures` the figure built
    for ``key`` before in this process, emptied (:func:`_empty`), instead of a new one."""
    if not _REUSE[0]:
        return build()
    made = _TEMPLATES.get(key)
    if made is None:
        made = _TEMPLATES[key] = build()
    else:
        _empty(*made)
    return made


def light_minor_ticks(axes, axis: str = "x", grid_kw: dict | None = None) -> None:
    """Draw the minor ticks (and, with ``grid_kw``, the minor grid) of log/symlog axes as two
    artists per axes instead of a Tick (three lines, two texts) per minor tick.

    The same marks in the same places: matplotlib's own minor locations inside the view
    (call it once the limits are set), tick marks of the rc minor size/width/colour, grid
    lines of ``grid_kw`` (the keywords ``ax.grid`` would get). Drawing cost: a Bode figure's
    three log axes carry about 120 minor ticks; building them was 40 % of its CPU.
    ``axes`` sharing the axis share its locator: pass them together.
    """
    import matplotlib as mpl
    import matplotlib.ticker as mticker
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.markers import TICKDOWN, TICKLEFT

    axes = list(np.atleast_1d(axes))
    first = axes[0].xaxis if axis == "x" else axes[0].yaxis
    lo, hi = sorted(axes[0].get_xlim() if axis == "x" else axes[0].get_ylim())
    locs = np.array([t for t in first.get_minorticklocs() if lo <= t <= hi])
    rc = mpl.rcParams
    pre = "xtick" if axis == "x" else "ytick"
    for ax in axes:
        target = ax.xaxis if axis == "x" else ax.yaxis
        if not isinstance(target.get_minor_locator(), mticker.NullLocator):
            target._rq4_minor_locator = target.get_minor_locator()   # for a reused figure
        target.set_minor_locator(mticker.NullLocator())
        if not len(locs):
            continue
        trans = ax.get_xaxis_transform() if axis == "x" else ax.get_yaxis_transform()
        zero = np.zeros_like(locs)
        xy = (locs, zero) if axis == "x" else (zero, locs)
        # added as plain artists: they must not enter the data limits (autoscaling would widen the view)
        marks = Line2D(*xy, ls="none", marker=TICKDOWN if axis == "x" else TICKLEFT,
                       ms=rc[f"{pre}.minor.size"], mew=rc[f"{pre}.minor.width"],
                       color=rc[f"{pre}.color"], transform=trans, clip_on=False, zorder=2.01)
        marks.set_in_layout(False)     # as tick marks: not in the layout's bounding boxes
        ax.add_artist(marks)
        if grid_kw is not None:
            kw = {"color": rc["grid.color"], "linestyle": rc["grid.linestyle"],
                  "linewidth": rc["grid.linewidth"], "alpha": rc["grid.alpha"], "zorder": 1.5}
            kw.update({{"lw": "linewidth", "ls": "linestyle", "c": "color"}.get(k, k): v
                       for k, v in grid_kw.items()})
            segs = [((v, 0.0), (v, 1.0)) if axis == "x" else ((0.0, v), (1.0, v)) for v in locs]
            lines = LineCollection(segs, transform=trans, **kw)
            lines.set_in_layout(False)
            ax.add_collection(lines, autolim=False)


def mode_map_figure(linear_model, comparison, title: str | None = None):
    """s-plane map of analytic and JSBSim eigenvalues.

    ``comparison`` is a :class:`rq4verify.compare.linearization.LinearizationComparison`;
    ``linear_model`` only names the figure (``title`` instead, if given: the report renders
    figures in worker processes, and a LinearModel does not pickle).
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
        title = f"{linear_model.aircraft.title}: {c.altitude_m:.0f} m, {c.speed_kt:.0f} kt TAS"
    fig.suptitle(title)
    return fig


#: The format of every figure the report layer writes or embeds (run, sweep, batch, sas and
#: uncertainty reports, and the figure folders of ``linear``, ``steps`` and ``bode --out``).
#: SVG, with the text kept as ``<text>`` (:data:`SVG_RC`) and rendered by the browser: vector
#: figures stay crisp at any zoom, their text is searchable, and they are cheaper to make than
#: PNG (no rasterisation, glyph rendering or zlib). Measured on main at 45ba63d, warm, in one
#: process: the main job's 25 figures 2.34 s of CPU as PNG, 1.64 s as SVG (cold first figures
#: 3.3 s vs 1.65 s); time histories 115-140 kB -> 44-76 kB, Bode charts 83-98 -> 64-87 kB;
#: the sweep's mode_maps 0.55 -> 0.43 s, root_locus 0.23 -> 0.15 s, trim_curves 0.30 -> 0.25 s,
#: level_maps 0.39 -> 0.35 s.
FIGURE_FORMAT = "svg"

#: ``pcolormesh`` keywords of the cell maps (sweep, flying-qualities and SAS maps): each cell's
#: edge stroked in its own colour (0.5 pt), which hides the hairline seams a browser's
#: anti-aliasing leaves between adjacent SVG cells (equal neighbours showed faint grid lines;
#: ``antialiased=False`` does not remove them).
MESH_KW = {"edgecolors": "face", "linewidth": 0.5}

#: rcParams while a figure is saved. ``svg.fonttype = "none"``: text as text, not paths;
#: ``svg.hashsalt``: the ids matplotlib derives for clip paths and the like are hashes salted
#: with this string instead of a random one, so the same figure gives the same bytes (with the
#: date left out of the metadata: :func:`figure_bytes`).
SVG_RC = {"svg.fonttype": "none", "svg.hashsalt": "rq4verify"}


def figure_bytes(fig) -> bytes:
    """The bytes of a figure in :data:`FIGURE_FORMAT`, closing it; bytes pass through unchanged.

    Deterministic: the same figure gives the same bytes (no date in the metadata, the SVG ids
    salted with :data:`SVG_RC`'s fixed string).
    """
    import io

    if isinstance(fig, (bytes, bytearray)):
        return bytes(fig)
    buf = io.BytesIO()
    with plt.rc_context(SVG_RC):
        fig.savefig(buf, format=FIGURE_FORMAT, metadata={"Date": None})
    plt.close(fig)
    return buf.getvalue()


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
    """Linear vs JSBSim histories of a :class:`rq4verify.compare.time.metrics.RunComparison`, one panel a channel."""
    chans = comparison.channels

    def build():
        fig, axes = plt.subplots(len(chans), 1, figsize=(8, 1.9 * len(chans)), sharex=True)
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


def validation_figures(result) -> dict:
    """``{name: draw}`` of every figure of a main-job result, in report order; ``draw()`` returns it.

    ``modes`` (the eigenvalue map, when the linearization ran), the flying-qualities charts
    ``flying_qualities_cap_zeta`` and ``flying_qualities_dutch_roll``, ``time_<surface>_<kind>``
    (each checked step and ramp), then ``bode_<channel>`` and ``nichols_<channel>``
    (each frequency-domain channel). Figures are drawn only when called, one at a
    time, so writing a report never holds them all; every ``draw`` pickles (a module-level
    function and plain data), so :func:`render_figures` can draw them in worker processes.
    """
    from .bode_plots import bode_figure, nichols_figure
    from .fq_plots import cap_zeta_figure, dutch_roll_figure

    out = {}
    if result.linearization is not None:
        c = result.condition
        out["modes"] = partial(mode_map_figure, None, result.linearization,
                               title=f"{result.aircraft.title}: {c.altitude_m:.0f} m, {c.speed_kt:.0f} kt TAS")
    fq = result.flying_qualities
    if fq is not None:
        ident = result.identified_flying_qualities
        if fq.mode("short_period").level is not None and fq.inputs.cap_per_g_s2 is not None:
            out["flying_qualities_cap_zeta"] = partial(cap_zeta_figure, fq, ident)
        if fq.mode("dutch_roll").level is not None:
            out["flying_qualities_dutch_roll"] = partial(dutch_roll_figure, fq, ident)
    for cmp in result.time_comparisons:
        out[f"time_{cmp.surface}_{cmp.kind}"] = partial(time_comparison_figure, cmp)
    for key, curves in result.bode_curves.items():
        out[f"bode_{key}"] = partial(bode_figure, curves)
        out[f"nichols_{key}"] = partial(nichols_figure, curves)
    if getattr(result, "sas", None) is not None:      # the optional sas stage
        from .sas_report import sas_figures
        out.update(sas_figures(result.sas))
    return out


def _render(draw):
    with reusing_figures():
        made = draw()
    return made if isinstance(made, (bytes, str)) else figure_bytes(made)


def render_figures(figures: dict, executor=None, quiet: bool = True, desc: str = "figures",
                   costs: dict | None = None) -> dict:
    """``{name: bytes}`` (:func:`figure_bytes`, :data:`FIGURE_FORMAT`) of ``{name: draw}``
    (:func:`validation_figures`), drawn on ``executor``.

    The figures are independent: on N worker processes (the executor of ``run --jobs``)
    they take 1/N of the time; the bytes do not depend on where they were drawn. A ``draw``
    that returns bytes or text (a formatted table) passes it through. ``costs``: the relative
    drawing cost of figures (``{name: weight}``, 1 for those not named): they are handed out
    most expensive first, so that the longest does not start last and leave the other
    workers idle; the result keeps the order of ``figures``.
    """
    from ..flying.executor import ExecutorSpec, run_tasks

    names = list(figures)
    costs = costs or {}
    order = sorted(names, key=lambda n: -costs.get(n, 1.0))   # stable: equal costs keep their order
    drawn = run_tasks(_render, [figures[n] for n in order], executor or ExecutorSpec(), quiet=quiet,
                      desc=desc)
    made = dict(zip(order, drawn))
    return {n: made[n] for n in names}
