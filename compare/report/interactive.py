"""Interactive figures of the report pages: Plotly.js figure specifications built from the data.

Compute and draw apart, as for the matplotlib figures: these functions take the same data
(:class:`~rq4verify.compare.time.metrics.RunComparison`,
:class:`~rq4verify.compare.frequency.curves.BodeCurves`, the checks) and return a plain
``{"data": [...], "layout": {...}, "config": {...}}`` dict, the JSON Plotly.js draws in the
browser. Nothing is drawn in Python (the Plotly Python package is used only for the
``plotly.min.js`` it ships): the main job's 22 time, Bode and Nichols figures cost it no
matplotlib CPU in the default, interactive page; ``--static`` draws today's SVGs instead.

The library is bundled offline: ``plotly.min.js`` is copied beside the page (one copy per
batch folder, for all its case pages), never fetched from a CDN.

Time figures open on the fast transient (:func:`transient_window_s`: a few time constants of
the subsystem's fastest mode), with a "whole record" button one click away; all panels share
the time axis (zoom one, all follow); a legend click toggles a trace in every panel.
"""

from __future__ import annotations

import json
import math
from importlib import resources

import numpy as np

from rq4verify._text import html_text
from rq4verify.vocabulary import MODES_OF_SUBSYSTEM, OSCILLATORY_MODES, SUBSYSTEM_OF_SURFACE

from .style import axis_label

__all__ = ["PLOTLY_JS", "plotly_js_bytes", "transient_window_s", "decimate", "time_comparison_spec",
           "bode_spec", "nichols_spec", "margins_spec", "spec_json", "spec_texts",
           "TRANSIENT_TIME_CONSTANTS", "TRANSIENT_PERIODS"]

#: File name of the bundled library beside the page (one per folder of pages).
PLOTLY_JS = "plotly.min.js"

#: The time figures open on this many time constants of the fastest mode of the input's
#: subsystem (5 tau: the mode has decayed to e^-5 < 1 % of its initial size) ...
TRANSIENT_TIME_CONSTANTS = 5.0
#: ... or on this many damped periods of its fastest-decaying oscillatory mode (short period,
#: Dutch roll), whichever is longer: its first overshoot and return are in view.
TRANSIENT_PERIODS = 2.0

#: Samples per trace beyond the full-resolution transient (min-max buckets keep every peak) ...
MAX_TAIL_POINTS = 600
#: ... which lasts this many opening windows (a zoom out of the opening view stays sharp).
FULL_RESOLUTION_WINDOWS = 1.5
#: Every n-th point of the linear models' 400-point frequency curves (smooth on a log grid).
MODEL_CURVE_STRIDE = 2

#: Significant digits of the numbers in a figure's JSON (the CSVs keep full precision).
DIGITS = 5

#: Colours (matplotlib's C0..C3, as in the static figures).
C0, C1, C2, C3 = "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"
#: Axis-title and tick font sizes [px]: the issue's legibility floor is 11 px.
TITLE_PX, TICK_PX = 14, 12
_FONT = {"family": "system-ui, sans-serif", "size": TICK_PX, "color": "#222"}
#: The legend: one row (or two) under the axis title, at the figure's bottom, where it covers no data
#: and no panel's annotation; the bottom margin [px] leaves it room.
_LEGEND = {"orientation": "h", "x": 0.0, "xanchor": "left", "y": 0.0, "yanchor": "bottom", "yref": "container",
           "font": {"size": TICK_PX}}
_BOTTOM_PX = 96
_CONFIG = {"displaylogo": False, "responsive": True,
           "modeBarButtonsToRemove": ["select2d", "lasso2d"],
           "toImageButtonOptions": {"format": "svg"}}


def plotly_js_bytes() -> bytes:
    """The ``plotly.min.js`` the Plotly package ships (its ``package_data``), read from the installation."""
    try:
        return (resources.files("plotly") / "package_data" / PLOTLY_JS).read_bytes()
    except (ModuleNotFoundError, FileNotFoundError) as exc:
        raise RuntimeError("the interactive report needs the 'plotly' package (pip install plotly), "
                           "or pass --static for the SVG-only page") from exc


def transient_window_s(modes, surface: str, record_end_s: float) -> float:
    """End [s] of the window a time figure opens on: the fast transient of ``surface``'s subsystem.

    ``modes``: ``{name: Mode}`` of the linear model. The longer of
    :data:`TRANSIENT_TIME_CONSTANTS` time constants of the subsystem's fastest stable mode and
    :data:`TRANSIENT_PERIODS` damped periods of its fastest-decaying oscillatory mode; at most
    the record. The RQ-4A at 10000 m, 320 kt: short period tau 1.12 s, period 1.29 s -> 5.6 s
    of a 290 s elevator record.
    """
    names = MODES_OF_SUBSYSTEM[SUBSYSTEM_OF_SURFACE[surface]]
    ms = [getattr(modes, n, None) for n in names]
    stable = [m for m in ms if m is not None and m.tau_s is not None and m.tau_s > 0]
    if not stable:
        return float(record_end_s)
    fast = min(stable, key=lambda m: m.tau_s)
    window = TRANSIENT_TIME_CONSTANTS * fast.tau_s
    osc = [m for m in stable if m.name in OSCILLATORY_MODES and m.period_s]
    if osc:
        window = max(window, TRANSIENT_PERIODS * min(osc, key=lambda m: m.tau_s).period_s)
    return float(min(window, record_end_s))


def decimate(t, y, full_until_s: float, max_tail: int = MAX_TAIL_POINTS):
    """``(t, y)`` with every sample up to ``full_until_s`` and, after it, the first, smallest
    and largest sample of each of ``max_tail / 3`` equal buckets (every peak and trough stays)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    head = int(np.searchsorted(t, full_until_s, side="right"))
    n_tail = len(t) - head
    if n_tail <= max_tail:
        return t, y
    size = -(-n_tail // (max_tail // 3))                 # samples per bucket (ceil)
    n_b = -(-n_tail // size)
    tail = np.full(n_b * size, np.nan)
    tail[:n_tail] = y[head:]
    buckets = tail.reshape(n_b, size)
    starts = head + size * np.arange(n_b)
    finite = np.isfinite(buckets).any(axis=1)
    lo = np.where(np.isfinite(buckets), buckets, np.inf).argmin(axis=1)
    hi = np.where(np.isfinite(buckets), buckets, -np.inf).argmax(axis=1)
    picks = [starts, (starts + lo)[finite], (starts + hi)[finite], [len(t) - 1]]
    idx = np.unique(np.concatenate([np.arange(head)] + [np.asarray(p, int) for p in picks]))
    return t[idx], y[idx]


def _nums(a) -> list:
    """Numbers for JSON: :data:`DIGITS` significant digits, NaN and inf as null (a gap)."""
    out = []
    for v in np.asarray(a, float).tolist():
        out.append(float(f"{v:.{DIGITS}g}") if math.isfinite(v) else None)
    return out


def _range(values, pad: float = 0.08) -> list:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not v.size:
        return [-1.0, 1.0]
    lo, hi = float(v.min()), float(v.max())
    span = hi - lo or max(abs(hi), 1e-12)
    return [lo - pad * span, hi + pad * span]


#: A log axis labelled at the decades only (Plotly prints the 2 and 5 between them at 3/4 of the
#: tick font: 9 px, under the floor), minor ticks and grid between them.
_LOG_AXIS = {"type": "log", "dtick": 1, "minor": {"ticks": "outside", "showgrid": True, "gridcolor": "#f2f2f2"}}


def _axis(title: str, **kw) -> dict:
    return {"title": {"text": title, "font": {"size": TITLE_PX}}, "tickfont": {"size": TICK_PX},
            "showline": True, "linecolor": "#888", "mirror": True, "gridcolor": "#e6e6e6",
            "zeroline": False, **kw}


def _domains(n: int, gap: float = 0.045):
    """Vertical domains of ``n`` stacked panels, top first."""
    h = (1.0 - gap * (n - 1)) / n
    return [[round(max(0.0, 1.0 - (i + 1) * h - i * gap), 6), round(min(1.0, 1.0 - i * h - i * gap), 6)]
            for i in range(n)]


def time_comparison_spec(cmp, window_s: float) -> dict:
    """JSBSim against the linear model, one panel per channel, shared time axis, opening on [0, window_s].

    ``cmp``: a :class:`~rq4verify.compare.time.metrics.RunComparison`. The panels' y ranges
    fit the opening window; the "whole record" button autoscales every axis.
    """
    chans = cmp.channels
    n = len(chans)
    lin, nl = cmp.linear, cmp.nonlinear
    data, layout, shapes, notes = [], {}, [], []
    win_ranges = []
    for i, (c, dom) in enumerate(zip(chans, _domains(n))):
        ya = "y" if i == 0 else f"y{i + 1}"
        yk = "yaxis" if i == 0 else f"yaxis{i + 1}"
        tn, yn = decimate(nl["t_s"], nl[c.channel], window_s * FULL_RESOLUTION_WINDOWS)
        tl, yl = decimate(lin["t_s"], lin[c.channel], window_s * FULL_RESOLUTION_WINDOWS)
        data.append({"type": "scatter", "mode": "lines", "x": _nums(tn), "y": _nums(yn), "yaxis": ya,
                     "name": "JSBSim", "legendgroup": "jsbsim", "showlegend": i == 0,
                     "line": {"color": C0, "width": 1.8},
                     "hovertemplate": f"JSBSim<br>t %{{x:.3f}} s<br>{axis_label(c.channel)} %{{y:.5g}}<extra></extra>"})
        data.append({"type": "scatter", "mode": "lines", "x": _nums(tl), "y": _nums(yl), "yaxis": ya,
                     "name": html_text(f"linear ({cmp.model_label})"), "legendgroup": "linear", "showlegend": i == 0,
                     "line": {"color": C1, "width": 1.5, "dash": "dash"},
                     "hovertemplate": f"linear<br>t %{{x:.3f}} s<br>{axis_label(c.channel)} %{{y:.5g}}<extra></extra>"})
        win_ranges.append(_range(np.concatenate([yn[tn <= window_s], yl[tl <= window_s]])))
        layout[yk] = _axis(axis_label(c.channel), domain=dom, range=win_ranges[-1], autorange=False)
        layout[yk]["title"]["standoff"] = 4
        shapes.append({"type": "line", "xref": "x", "yref": f"{ya} domain", "x0": c.window.end_s,
                       "x1": c.window.end_s, "y0": 0, "y1": 1, "line": {"color": "#777", "width": 1, "dash": "dot"}})
        notes.append({"xref": "paper", "yref": f"{ya} domain", "x": 1.0, "y": 1.0, "xanchor": "right",
                      "yanchor": "bottom", "showarrow": False, "font": {"size": TICK_PX},
                      "text": f"NRMSE {100 * c.nrmse:.2f} %"})
        notes.append({"xref": "x", "yref": f"{ya} domain", "x": c.window.end_s, "y": 0.98, "xanchor": "right",
                      "yanchor": "top", "showarrow": False, "font": {"size": 11, "color": "#555"},
                      "text": f"window end ({c.window.limited_by})"})
    # Plotly reads its texts as a subset of HTML: names from a data file go in as text (html_text)
    title = html_text(f"{cmp.condition_name}: {cmp.label}" if cmp.condition_name else cmp.label)
    relayout_window = {"xaxis.range": [0.0, window_s], "xaxis.autorange": False}
    relayout_all = {"xaxis.autorange": True}
    for i, r in enumerate(win_ranges):
        k = "yaxis" if i == 0 else f"yaxis{i + 1}"
        relayout_window[f"{k}.range"] = r
        relayout_window[f"{k}.autorange"] = False
        relayout_all[f"{k}.autorange"] = True
    layout.update({
        "title": {"text": title, "font": {"size": 15}, "x": 0.01, "xanchor": "left"},
        "font": _FONT, "height": 150 * n + 150, "margin": {"l": 72, "r": 16, "t": 86, "b": _BOTTOM_PX},
        "xaxis": _axis("time t [s]", range=[0.0, window_s], autorange=False, anchor=f"y{n}" if n > 1 else "y"),
        "legend": _LEGEND,
        "hovermode": "x", "shapes": shapes, "annotations": notes, "plot_bgcolor": "white",
        "updatemenus": [{"type": "buttons", "direction": "right", "x": 0.0, "xanchor": "left", "y": 1.0,
                         "yanchor": "bottom", "pad": {"t": 4, "b": 4},
                         "showactive": True, "active": 0, "font": {"size": TICK_PX},
                         "buttons": [{"label": f"transient 0–{window_s:.3g} s", "method": "relayout",
                                      "args": [relayout_window]},
                                     {"label": "whole record", "method": "relayout", "args": [relayout_all]}]}],
    })
    return {"data": data, "layout": layout, "config": _CONFIG}


def _band_shapes(c) -> list:
    if not c.band_rad_s:
        return []
    return [{"type": "rect", "xref": "x", "yref": "paper", "x0": c.band_rad_s[0], "x1": c.band_rad_s[1],
             "y0": 0, "y1": 1, "fillcolor": "#ececec", "line": {"width": 0}, "layer": "below"}]


def bode_spec(c) -> dict:
    """Magnitude, phase and coherence of one channel (:class:`~rq4verify.compare.frequency.curves.BodeCurves`)
    against log frequency: the linear model, the fit, the nonlinear estimate (hollow: low coherence)."""
    ok, bad = np.asarray(c.usable, bool), ~np.asarray(c.usable, bool)
    k = MODEL_CURVE_STRIDE
    wm, we = c.omega_model_rad_s[::k], c.omega_estimate_rad_s
    unit = f"dB re 1 {c.unit}"
    data = []

    def line(x, y, ya, name, group, color, dash="solid", show=True, width=1.6):
        y = np.asarray(y)[::k]
        data.append({"type": "scatter", "mode": "lines", "x": _nums(x), "y": _nums(y), "yaxis": ya,
                     "name": name, "legendgroup": group, "showlegend": show,
                     "line": {"color": color, "width": width, "dash": dash}})

    def points(x, y, ya, name, group, symbol, show=True):
        data.append({"type": "scatter", "mode": "markers", "x": _nums(x), "y": _nums(y), "yaxis": ya,
                     "name": name, "legendgroup": group, "showlegend": show,
                     "marker": {"color": C0, "size": 7, "symbol": symbol, "line": {"color": C0, "width": 1.2}}})

    for ya, y_lin, y_cd, y_fit, y_est, first in (
            ("y", c.magnitude_linear_db, c.magnitude_constant_density_db, c.magnitude_fit_db,
             c.magnitude_estimate_db, True),
            ("y2", c.phase_linear_deg, c.phase_constant_density_deg, c.phase_fit_deg, c.phase_estimate_deg, False)):
        line(wm, y_lin, ya, html_text(c.reference_label), "linear", "#111", show=first)
        if y_cd is not None:
            line(wm, y_cd, ya, "linear, constant density (4-state)", "cd", "#888", dash="dot", show=first)
        line(wm, y_fit, ya, "fit", "fit", C1, dash="dash", show=first)
        points(np.asarray(we)[ok], np.asarray(y_est)[ok], ya, "nonlinear estimate (H1)", "est", "circle", first)
        if bad.any():
            points(np.asarray(we)[bad], np.asarray(y_est)[bad], ya, "estimate, low coherence", "low",
                   "circle-open", first)
    data.append({"type": "scatter", "mode": "lines+markers", "x": _nums(we), "y": _nums(c.coherence),
                 "yaxis": "y3", "name": "coherence γ²", "line": {"color": C2, "width": 1},
                 "marker": {"size": 4, "color": C2}})
    layout = {
        "title": {"text": html_text(f"{c.name}: Bode (shaded: γ² ≥ 0.9)"), "font": {"size": 15}, "x": 0.01, "xanchor": "left"},
        "font": _FONT, "height": 760, "margin": {"l": 76, "r": 16, "t": 60, "b": _BOTTOM_PX + 20}, "plot_bgcolor": "white",
        "xaxis": _axis("frequency ω [rad/s]", anchor="y3", **_LOG_AXIS),
        "yaxis": _axis(f"magnitude [{unit}]", domain=[0.5, 1.0]),
        "yaxis2": _axis("phase [deg]", domain=[0.17, 0.46]),
        "yaxis3": _axis("γ² [-]", domain=[0.0, 0.12], range=[0, 1.05]),
        "legend": _LEGEND,
        "hovermode": "closest", "shapes": _band_shapes(c),
    }
    return {"data": data, "layout": layout, "config": _CONFIG}


def nichols_spec(c) -> dict:
    """Magnitude [dB] against phase [deg]; estimate points inside the coherent band filled."""
    we = np.asarray(c.omega_estimate_rad_s)
    inband = np.zeros(len(we), bool)
    if c.band_rad_s:
        inband = (we >= c.band_rad_s[0]) & (we <= c.band_rad_s[1])
    hover = "ω %{text} rad/s<br>phase %{x:.4g} deg<br>magnitude %{y:.4g} dB<extra></extra>"
    k = MODEL_CURVE_STRIDE
    data = [{"type": "scatter", "mode": "lines", "x": _nums(c.phase_linear_deg[::k]),
             "y": _nums(c.magnitude_linear_db[::k]), "name": html_text(c.reference_label), "line": {"color": "#111", "width": 1.6},
             "text": [f"{w:.4g}" for w in c.omega_model_rad_s[::k]], "hovertemplate": hover}]
    if c.magnitude_constant_density_db is not None:
        data.append({"type": "scatter", "mode": "lines", "x": _nums(c.phase_constant_density_deg[::k]),
                     "y": _nums(c.magnitude_constant_density_db[::k]), "name": "linear, constant density (4-state)",
                     "line": {"color": "#888", "dash": "dot"}})
    data.append({"type": "scatter", "mode": "lines", "x": _nums(c.phase_fit_deg[::k]),
                 "y": _nums(c.magnitude_fit_db[::k]), "name": "fit", "line": {"color": C1, "dash": "dash"}})
    for mask, name, sym in ((inband, "nonlinear estimate, coherent band", "circle"),
                            (~inband, "nonlinear estimate, outside band", "circle-open")):
        if mask.any():
            data.append({"type": "scatter", "mode": "markers", "x": _nums(np.asarray(c.phase_estimate_deg)[mask]),
                         "y": _nums(np.asarray(c.magnitude_estimate_db)[mask]), "name": name,
                         "text": [f"{w:.4g}" for w in we[mask]], "hovertemplate": hover,
                         "marker": {"color": C0, "size": 7, "symbol": sym, "line": {"color": C0, "width": 1.2}}})
    layout = {"title": {"text": html_text(f"{c.name}: Nichols"), "font": {"size": 15}, "x": 0.01, "xanchor": "left"},
              "font": _FONT, "height": 560, "margin": {"l": 76, "r": 16, "t": 60, "b": _BOTTOM_PX + 20}, "plot_bgcolor": "white",
              "xaxis": _axis("phase [deg]"), "yaxis": _axis(f"magnitude [dB re 1 {c.unit}]"),
              "legend": _LEGEND, "hovermode": "closest"}
    return {"data": data, "layout": layout, "config": _CONFIG}


#: Marker colour of each check status.
_STATUS_COLOR = {"passed": "#2b8a2b", "failed": "#c00000", "not_judged": "#b07800"}


def margins_spec(rows) -> dict:
    """Every check's |value| / tolerance [%] (log axis), one marker per check in report order.

    ``rows``: :func:`rq4verify.compare.report.checkmap.margin_rows` (stage, name, percent,
    status); not-judged checks have no value and are listed in the title only.
    """
    data = []
    stages = list(dict.fromkeys(r[0] for r in rows))
    for status in ("passed", "failed"):
        pick = [(i, r) for i, r in enumerate(rows) if r[3] == status and r[2] is not None]
        if not pick:
            continue
        data.append({"type": "scatter", "mode": "markers", "x": [i for i, _ in pick],
                     "y": _nums([max(r[2], 1e-3) for _, r in pick]), "name": status,
                     "text": [f"{r[1]} ({r[0]})" for _, r in pick],
                     "hovertemplate": "%{text}<br>%{y:.3g} % of tolerance<extra></extra>",
                     "marker": {"color": _STATUS_COLOR[status], "size": 8,
                                "symbol": "circle" if status == "passed" else "x"}})
    starts = [next(i for i, r in enumerate(rows) if r[0] == s) for s in stages]
    shapes = [{"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 100, "y1": 100,
               "line": {"color": "#c00000", "width": 1.2, "dash": "dash"}}]
    shapes += [{"type": "line", "xref": "x", "yref": "paper", "x0": s - 0.5, "x1": s - 0.5, "y0": 0, "y1": 1,
                "line": {"color": "#aaa", "width": 1}} for s in starts[1:]]
    notes = [{"xref": "x", "yref": "paper", "x": s - 0.4, "y": 1.0, "xanchor": "left", "yanchor": "bottom",
              "showarrow": False, "text": st.replace("_", " "), "font": {"size": TICK_PX}}
             for s, st in zip(starts, stages)]
    n_nj = sum(r[3] == "not_judged" for r in rows)
    title = "Every check against its tolerance (100 %: the tolerance)" + (
        f"; {n_nj} not judged, not shown" if n_nj else "")
    layout = {"title": {"text": title, "font": {"size": 15}, "x": 0.01, "xanchor": "left"},
              "font": _FONT, "height": 480, "margin": {"l": 76, "r": 16, "t": 80, "b": _BOTTOM_PX}, "plot_bgcolor": "white",
              "xaxis": _axis("check (report order)", range=[-1, len(rows)]),
              "yaxis": _axis("|value| / tolerance [%]", **_LOG_AXIS),
              "shapes": shapes, "annotations": notes, "hovermode": "closest",
              "legend": _LEGEND}
    return {"data": data, "layout": layout, "config": _CONFIG}


def spec_json(spec: dict) -> str:
    """A spec as JSON safe inside ``<script type="application/json">`` (no ``</`` in it)."""
    return json.dumps(spec, separators=(",", ":"), allow_nan=False, ensure_ascii=False).replace("</", "<\\/")


def spec_texts(spec: dict) -> list[str]:
    """The texts a figure shows besides its data (its title and annotations, e.g. each panel's
    ``NRMSE 0.15 %``): drawn as SVG text the page's search finds (:data:`.html.CSS` keeps
    them selectable)."""
    lay = spec["layout"]
    out = [lay.get("title", {}).get("text", "")]
    out += [a["text"] for a in lay.get("annotations", ())]
    return [t for t in out if t]
