"""Gain and phase margins of a loop transfer function from its frequency response.

Works on any sampled L(j omega) (an analytic loop, or one measured in JSBSim at
multisine lines), negative-feedback convention (the closed loop is 1/(1 + L), the
critical point is -1):

* **gain crossovers**: |L| = 1; the phase margin there is the angular distance of
  L from -1, PM = 180 deg - |wrap(arg L)|, wrap into (-180, 180] deg;
* **phase crossovers**: arg L = -180 deg (mod 360); the gain margin there is
  GM = -20 log10 |L| [dB] (positive: the gain may rise by GM before |L| = 1 there;
  negative: it may fall by |GM|).

The loop's margins are the smallest |PM| over its gain crossovers and the smallest
|GM| over its phase crossovers, with the frequencies where they occur (Skogestad &
Postlethwaite, *Multivariable Feedback Control*, 2nd ed., 2005, sec. 2.4.3). A
crossover between two samples is located by linear interpolation in log frequency
of |L| [dB] and of the unwrapped phase [deg]; for an analytic loop,
:func:`analytic_margins` then refines it on the exact response (Brent's method).
Nothing here imports JSBSim.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import brentq

__all__ = ["Crossover", "LoopMargins", "loop_margins", "analytic_margins", "wrap_deg"]


def wrap_deg(phase_deg):
    """Phase wrapped into (-180, 180] [deg]."""
    p = np.mod(np.asarray(phase_deg, dtype=float) + 180.0, 360.0) - 180.0
    return np.where(p == -180.0, 180.0, p)


@dataclass(frozen=True)
class Crossover:
    """One crossing of |L| = 1 (``kind="gain"``) or arg L = -180 deg (``kind="phase"``).

    Attributes
    ----------
    kind : {"gain", "phase"}
    omega_rad_s : float
        Where [rad/s].
    magnitude_db, phase_deg : float
        |L| [dB] and arg L [deg] (unwrapped along frequency) there.
    margin : float
        PM [deg] at a gain crossover, GM [dB] at a phase crossover.
    """

    kind: str
    omega_rad_s: float
    magnitude_db: float
    phase_deg: float
    margin: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one loop over a frequency band.

    Attributes
    ----------
    gain_margin_db : float or None
        Smallest |GM| [dB] over the phase crossovers, with its sign; None: no phase
        crossover in the band (GM infinite there).
    gain_margin_omega_rad_s : float or None
        Phase-crossover frequency of that GM [rad/s].
    phase_margin_deg : float or None
        Smallest PM [deg] over the gain crossovers; None: no gain crossover in the band.
    crossover_omega_rad_s : float or None
        Gain-crossover frequency of that PM [rad/s].
    crossovers : tuple of Crossover
        Every crossing found, by frequency.
    band_rad_s : tuple of float
        The band searched [rad/s].
    """

    gain_margin_db: float | None
    gain_margin_omega_rad_s: float | None
    phase_margin_deg: float | None
    crossover_omega_rad_s: float | None
    crossovers: tuple = ()
    band_rad_s: tuple = ()

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["crossovers"] = [c.to_dict() for c in self.crossovers]
        d["band_rad_s"] = list(self.band_rad_s)
        return d


def _crossings(x, f):
    """Indices i with f[i], f[i+1] of opposite sign (or f[i] == 0), and the interpolated x."""
    out = []
    for i in range(len(f) - 1):
        a, b = f[i], f[i + 1]
        if a == 0.0:
            out.append((i, x[i]))
        elif a * b < 0.0:
            out.append((i, x[i] + (x[i + 1] - x[i]) * a / (a - b)))
    return out


def loop_margins(omega_rad_s, response, refine: Callable | None = None) -> LoopMargins:
    """Margins of the sampled loop ``response`` = L(j omega) (see the module docstring).

    Parameters
    ----------
    omega_rad_s : array_like
        Increasing frequencies [rad/s].
    response : array_like of complex
        L(j omega) [-].
    refine : callable, optional
        ``refine(omega) -> L(j omega)`` of the exact loop: crossovers are then refined
        on it by Brent's method inside the bracketing samples.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    L = np.asarray(response, dtype=complex)
    if w.size < 2 or np.any(np.diff(w) <= 0):
        raise ValueError("loop_margins needs increasing frequencies (at least two)")
    lw = np.log10(w)
    mag_db = 20.0 * np.log10(np.abs(L))
    phase = np.degrees(np.unwrap(np.angle(L)))
    found = []
    for i, x in _crossings(lw, mag_db):
        om = 10.0 ** x
        if refine is not None and mag_db[i] != 0.0:
            g = lambda lo: 20.0 * math.log10(abs(refine(np.array([10.0 ** lo]))[0]))  # noqa: E731
            om = 10.0 ** brentq(g, lw[i], lw[i + 1], xtol=1e-12)
        ph = _phase_at(om, w, L, phase, refine)
        found.append(Crossover("gain", float(om), 0.0, float(ph), float(180.0 - abs(wrap_deg(ph)))))
    # phase crossovers: unwrapped phase crossing -180 + 360 k
    lo_k = math.floor((phase.min() + 180.0) / 360.0)
    hi_k = math.ceil((phase.max() + 180.0) / 360.0)
    for k in range(lo_k, hi_k + 1):
        level = -180.0 + 360.0 * k
        for i, x in _crossings(lw, phase - level):
            om = 10.0 ** x
            if refine is not None and phase[i] != level:
                ref_ph = phase[i]

                def h(lo, ref_ph=ref_ph, level=level):
                    z = refine(np.array([10.0 ** lo]))[0]
                    p = math.degrees(math.atan2(z.imag, z.real))
                    p += 360.0 * round((ref_ph - p) / 360.0)      # the branch of the samples
                    return p - level
                try:
                    om = 10.0 ** brentq(h, lw[i], lw[i + 1], xtol=1e-12)
                except ValueError:
                    pass
            m = _mag_db_at(om, w, mag_db, refine)
            found.append(Crossover("phase", float(om), float(m), float(level), float(-m)))
    found.sort(key=lambda c: c.omega_rad_s)
    gains = [c for c in found if c.kind == "gain"]
    phases = [c for c in found if c.kind == "phase"]
    pm = min(gains, key=lambda c: abs(c.margin)) if gains else None
    gm = min(phases, key=lambda c: abs(c.margin)) if phases else None
    return LoopMargins(gain_margin_db=None if gm is None else gm.margin,
                       gain_margin_omega_rad_s=None if gm is None else gm.omega_rad_s,
                       phase_margin_deg=None if pm is None else pm.margin,
                       crossover_omega_rad_s=None if pm is None else pm.omega_rad_s,
                       crossovers=tuple(found), band_rad_s=(float(w[0]), float(w[-1])))


def _phase_at(om, w, L, phase, refine):
    if refine is None:
        return float(np.interp(math.log10(om), np.log10(w), phase))
    z = refine(np.array([om]))[0]
    p = math.degrees(math.atan2(z.imag, z.real))
    ref = float(np.interp(math.log10(om), np.log10(w), phase))
    return p + 360.0 * round((ref - p) / 360.0)


def _mag_db_at(om, w, mag_db, refine):
    if refine is None:
        return float(np.interp(math.log10(om), np.log10(w), mag_db))
    return float(20.0 * math.log10(abs(refine(np.array([om]))[0])))


def analytic_margins(loop: Callable, omega_lo_rad_s: float, omega_hi_rad_s: float,
                     n_points: int = 2000) -> LoopMargins:
    """Margins of an exact loop ``loop(omega) -> L(j omega)`` over [lo, hi] [rad/s], refined."""
    w = np.geomspace(omega_lo_rad_s, omega_hi_rad_s, n_points)
    return loop_margins(w, loop(w), refine=loop)
