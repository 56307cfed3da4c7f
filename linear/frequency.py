"""Frequency responses: Bode and Nichols data, modal magnitudes, asymptotic break-point tables.

Frequencies are always in rad/s, magnitudes in dB (20 log10), phases in deg.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np
import pandas as pd

from .transfer import FactoredTF


def magnitude_db(tf, omega_rad_s):
    """|G(j omega)| [dB] at ``omega_rad_s`` [rad/s] (scalar or array)."""
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    resp = ct.frequency_response(tf, w)
    mag = 20.0 * np.log10(np.abs(np.asarray(resp.complex).reshape(-1)))
    return float(mag[0]) if np.ndim(omega_rad_s) == 0 else mag


def bode_data(tf, omega_rad_s=None, n_points: int = 2000) -> pd.DataFrame:
    """Bode/Nichols data: DataFrame with ``omega_rad_s``, ``magnitude_db``, ``phase_deg`` (unwrapped).

    Default frequencies: log-spaced over three decades beyond the outermost
    break frequencies (minimum 1e-5 rad/s).
    """
    if omega_rad_s is None:
        roots = np.concatenate([np.asarray(tf.poles()), np.asarray(tf.zeros())])
        roots = np.abs(roots[np.abs(roots) > 1e-12])
        lo = max(1e-6, roots.min() / 100.0) if roots.size else 1e-3
        hi = roots.max() * 100.0 if roots.size else 1e3
        omega_rad_s = np.logspace(math.log10(lo), math.log10(hi), n_points)
    w = np.asarray(omega_rad_s, dtype=float)
    g = np.asarray(ct.frequency_response(tf, w).complex).reshape(-1)
    phase = np.degrees(np.unwrap(np.angle(g)))
    return pd.DataFrame({"omega_rad_s": w, "magnitude_db": 20.0 * np.log10(np.abs(g)),
                         "phase_deg": phase})


@dataclass(frozen=True)
class AsymptoteRow:
    """One row of the asymptotic Bode table: a factor and the asymptotes around its break.

    slope_below/above_db_dec: asymptotic slope [dB/dec] of the *whole* function
    just below / above the break; phase_below/above_deg: asymptotic phase [deg]
    there (the gain's sign contributes -180 deg, matching the report's tables).
    """

    factor: str
    break_rad_s: float
    slope_below_db_dec: float
    slope_above_db_dec: float
    phase_below_deg: float
    phase_above_deg: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def asymptote_table(f: FactoredTF) -> tuple[float, list[AsymptoteRow]]:
    """Gain in dB (20 log10 |K|) and the asymptotic break-point table of a factored TF.

    Each real factor changes the slope by +-20 dB/dec and the phase by +-90 deg
    (sign: zero +, pole -, reversed phase for right-half-plane roots); each
    complex pair by +-40 dB/dec and +-180 deg. Origin roots set the initial
    slope (20 k dB/dec) and phase (90 k deg).
    """
    gain_db = 20.0 * math.log10(abs(f.gain))
    slope = 20.0 * f.origin_order
    phase = 90.0 * f.origin_order + (-180.0 if f.gain < 0 else 0.0)
    rows = []
    breaks = sorted((x for x in f.factors if x.kind != "origin"), key=lambda x: x.break_frequency_rad_s)
    for x in breaks:
        sign = 1.0 if x.role == "zero" else -1.0
        order = 2.0 if x.kind == "complex" else 1.0
        rhp = x.root.real > 0.0
        d_slope = 20.0 * order * sign
        d_phase = 90.0 * order * sign * (-1.0 if rhp else 1.0)
        label = (f"{x.role} {'pair' if x.kind == 'complex' else 'real'}"
                 f"{' (RHP)' if rhp else ''}")
        rows.append(AsymptoteRow(label, x.break_frequency_rad_s, slope, slope + d_slope, phase,
                                 phase + d_phase))
        slope += d_slope
        phase += d_phase
    return gain_db, rows
