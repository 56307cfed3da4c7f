"""Figures of the main job (compute and plot apart: these take data, return a Figure)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def mode_map_figure(linear_model, linearization):
    """s-plane map of the analytic and JSBSim eigenvalues (longitudinal and lateral)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    pairs = ((linear_model.longitudinal, linearization.longitudinal, "longitudinal"),
             (linear_model.lateral, linearization.lateral, "lateral-directional"))
    for ax, (a, j, title) in zip(axes, pairs):
        ea = np.linalg.eigvals(np.asarray(a.A))
        ej = np.linalg.eigvals(np.asarray(j.A))
        ax.plot(ea.real, ea.imag, "o", mfc="none", ms=10, label="analytic")
        ax.plot(ej.real, ej.imag, "x", ms=8, label="JSBSim linearization")
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xscale("symlog", linthresh=1e-3)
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
