"""Writes an uncertainty Monte Carlo's output folder: CSV of the draws, JSON summary, figures.

Compute and draw apart: the data come from
:func:`rq4verify.compare.runs.uncertainty.run_uncertainty`; the figures are drawn
here. The folder is written all files or none (:class:`rq4verify._io.OutputSet`: temporary
files, renamed when every one is written).

Files: ``draws.csv`` (one row per draw: status, trim, every mode's eigenvalue,
wn/zeta or tau, level, and the drawn derivatives), ``uncertainty.json`` (the
summary: per mode nominal, mean, 5th/50th/95th percentiles, probability of
instability and of each level; the JSBSim agreement), ``jsbsim.csv`` (with
``--jsbsim``: per checked draw every mode's relative difference),
``figures/mode_histograms.svg``, ``figures/cap_zeta.svg``,
``figures/dutch_roll.svg``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import MaxNLocator

from rq4verify._io import OutputSet
from rq4verify._text import figure_text, json_text
from rq4verify.linear.flying_qualities import assess, model_inputs
from rq4verify.linear.uncertainty import OSCILLATORY, STATUS_OK

from .style import FIGURE_FORMAT, figure_bytes
from .fq_plots import cap_zeta_figure, dutch_roll_figure

__all__ = ["mode_histograms_figure", "uncertainty_figures", "jsbsim_table", "write_uncertainty"]

#: Histogram panels: (mode, draws column, label, column's statistic key in the summary).
_PANELS = (("short_period", "short_period_wn_rad_s", "short period ωn [rad/s]", "wn_rad_s"),
           ("short_period", "short_period_zeta", "short period ζ [-]", "zeta"),
           ("phugoid", "phugoid_wn_rad_s", "phugoid ωn [rad/s]", "wn_rad_s"),
           ("phugoid", "phugoid_zeta", "phugoid ζ [-]", "zeta"),
           ("dutch_roll", "dutch_roll_wn_rad_s", "Dutch roll ωn [rad/s]", "wn_rad_s"),
           ("dutch_roll", "dutch_roll_zeta", "Dutch roll ζ [-]", "zeta"),
           ("roll", "roll_re_per_s", "roll 1/τ [1/s]", "inverse_tau_per_s"),
           ("spiral", "spiral_re_per_s", "spiral 1/τ [1/s] (< 0: unstable)", "inverse_tau_per_s"))


def mode_histograms_figure(result):
    """Histogram of every mode's wn and zeta (oscillatory) or 1/tau (real) over the draws, with the
    nominal value and the 5th/95th percentiles."""
    ok = result.draws[result.draws["status"] == STATUS_OK]
    s = result.summary
    fig, axes = plt.subplots(2, 4, figsize=(15.0, 6.6), constrained_layout=True)
    for ax, (mode, col, label, key) in zip(axes.T.ravel(), _PANELS):
        x = ok[col].to_numpy(dtype=float)
        if col.endswith("_re_per_s"):
            x = -x                          # 1/tau = -Re lambda
        x = x[np.isfinite(x)]
        q = s[mode].quantities[key]
        if len(x):
            ax.hist(x, bins=40, color="tab:blue", alpha=0.75)
        for v, style, lab in ((q.nominal, "-", "nominal"), (q.p5, "--", "5 / 95 %"), (q.p95, "--", None)):
            if v is not None:
                ax.axvline(v, color="k", ls=style, lw=1.0, label=lab)
        title = mode.replace("_", " ")
        if mode not in OSCILLATORY:
            pu = s[mode].probability_unstable
            if pu is not None:
                title += f": P(unstable) = {100.0 * pu:.1f} %"
            if len(x) and x.min() < 0.0 < x.max():
                ax.axvline(0.0, color="#b00", lw=1.2, label="neutral")
        elif q.band_fraction is not None:
            title += f": 5-95 % band {100.0 * q.band_fraction:.3g} % of nominal"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(label, fontsize=9)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.ticklabel_format(axis="x", useOffset=False)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7)
    fig.suptitle(f"{figure_text(result.aircraft.title)}: {len(result.draws)} draws ({result.spread.describe()}), "
                 f"seed {result.seed}; {result.condition.altitude_m:.0f} m, {result.condition.speed_kt:.1f} kt, "
                 f"{result.aircraft.derivative_frame} frame; {s.n_no_trim} draws without a level trim",
                 fontsize=10)
    return fig


def uncertainty_figures(result) -> dict:
    """``{name: callable returning a Figure}`` of the output folder."""
    ok = result.draws[result.draws["status"] == STATUS_OK]
    fq = assess(model_inputs(result.nominal), result.summary.aircraft_class, result.category)
    return {
        "mode_histograms": lambda: mode_histograms_figure(result),
        "cap_zeta": lambda: cap_zeta_figure(fq, cloud=(ok["short_period_zeta"], ok["cap_per_g_s2"])),
        "dutch_roll": lambda: dutch_roll_figure(fq, cloud=(ok["dutch_roll_wn_rad_s"], ok["dutch_roll_zeta"])),
    }


def jsbsim_table(result) -> pd.DataFrame:
    """One row per JSBSim draw: status, reason, and every mode's analytic, JSBSim, relative difference."""
    recs = []
    for j in result.jsbsim:
        rec = {"draw": j.draw, "status": j.status, "reason": j.reason}
        for m, rtol, _ in j.rows():
            k = f"{m.mode}_{m.quantity}"
            rec.update({f"{k}_analytic": m.analytic, f"{k}_jsbsim": m.jsbsim, f"{k}_rel_diff": m.rel_diff,
                        f"{k}_rtol": rtol})
        recs.append(rec)
    return pd.DataFrame(recs)


#: What an uncertainty folder holds (:class:`rq4verify._io.OutputSet`); a re-run removes what it
#: no longer writes (jsbsim.csv without --jsbsim, figures of another format).
UNCERTAINTY_FILES = ("draws.csv", "jsbsim.csv", "uncertainty.json", f"figures/*.{FIGURE_FORMAT}",
                     "figures/*.png")


def write_uncertainty(result, out_dir: str | Path) -> dict:
    """Write the output folder of ``result``, all files or none.

    Parameters
    ----------
    result : UncertaintyResult
        The finished Monte Carlo (:func:`rq4verify.compare.runs.uncertainty.run_uncertainty`).
    out_dir : str or Path
        The output folder (``draws.csv``, ``jsbsim.csv``, ``uncertainty.json``, ``figures/``).

    Returns
    -------
    dict
        ``{kind: path}`` of what was written.
    """
    figures = {name: figure_bytes(draw()) for name, draw in uncertainty_figures(result).items()}
    with OutputSet(out_dir, owned=UNCERTAINTY_FILES, command="uncertainty") as out:
        written = {"csv": out.write_text("draws.csv", result.draws.to_csv(index=False))}
        if result.jsbsim:
            written["jsbsim_csv"] = out.write_text("jsbsim.csv", jsbsim_table(result).to_csv(index=False))
        for name, data in figures.items():     # figure_bytes closed each figure
            written[f"figure:{name}"] = out.write_bytes(f"figures/{name}.{FIGURE_FORMAT}", data)
        written["json"] = out.write_text(
            "uncertainty.json", json_text(result.to_dict()))
    return written
