"""Figures of the main job (compute and plot apart: these take data, return a Figure)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def mode_map_figure(linear_model, comparison):
    """s-plane map of analytic and JSBSim eigenvalues.

    ``comparison`` is a :class:`compare.linearize.LinearizationComparison`.
    """
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    pairs = (([comparison.analytic_modes, comparison.jsbsim_modes], ("short_period", "phugoid"),
              "longitudinal"),
             ([comparison.analytic_modes, comparison.jsbsim_modes], ("roll", "spiral", "dutch_roll"),
              "lateral-directional"))
    for ax, (mm, names, title) in zip(axes, pairs):
        ea, ej = ([np.array([getattr(m, n).eigenvalue for n in names if getattr(m, n)]) for m in mm])
        ea, ej = np.concatenate([ea, ea.conj()]), np.concatenate([ej, ej.conj()])
        ax.plot(ea.real, ea.imag, "o", mfc="none", ms=10, label="analytic")
        ax.plot(ej.real, ej.imag, "x", ms=8, label="JSBSim linearization")
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xscale("symlog", linthresh=1e-3)
        re_all = np.concatenate([ea.real, ej.real])
        ax.set_xlim(min(re_all.min() * 3.0, -1e-2), max(re_all.max() * 3.0, 1e-2))
        ax.set_xlabel("real part [1/s] (symlog)")
        ax.set_ylabel("imaginary part [rad/s]")
        ax.set_title(f"{title} eigenvalues")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best")
    c = linear_model.condition
    fig.suptitle(f"{linear_model.aircraft.title}: {c.altitude_m:.0f} m, {c.speed_kt:.0f} kt TAS")
    return fig


def figure_png_bytes(fig, dpi: int = 110) -> bytes:
    """PNG bytes of a figure (closes it)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()
