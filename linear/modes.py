"""Classical modes from the eigenvalues of longitudinal and lateral models.

Works on any pair of state-space models with the project's state names (the
analytic ones, or JSBSim's linearization reduced to the same states), so both
sides are keyed identically.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from rq4verify.vocabulary import short_names


@dataclass(frozen=True)
class Mode:
    """One mode of motion.

    Attributes
    ----------
    name : str
    eigenvalue : complex
        [1/s]; for an oscillatory mode the root with positive imaginary part.
    wn_rad_s, zeta : float or None
        Natural frequency [rad/s] and damping ratio [-] (oscillatory modes).
    tau_s : float
        Time constant [s]: -1/lambda for a real root, 1/(zeta wn) for a pair
        (negative when unstable).
    period_s : float or None
        Damped period 2 pi / omega_d [s] (oscillatory modes).
    time_to_half_s, time_to_double_s : float or None
        ln 2 / |Re lambda| [s] for a stable / unstable mode.
    """

    name: str
    eigenvalue: complex
    wn_rad_s: float | None
    zeta: float | None
    tau_s: float | None
    period_s: float | None
    time_to_half_s: float | None
    time_to_double_s: float | None

    @classmethod
    def from_eigenvalue(cls, name: str, lam: complex) -> "Mode":
        lam = complex(lam)
        re, im = lam.real, abs(lam.imag)
        oscillatory = im > 0.0
        wn = abs(lam) if oscillatory else None
        zeta = -re / abs(lam) if oscillatory else None
        tau = -1.0 / re if re != 0.0 else math.inf
        period = 2.0 * math.pi / im if oscillatory else None
        half = math.log(2.0) / -re if re < 0.0 else None
        double = math.log(2.0) / re if re > 0.0 else None
        return cls(name, complex(re, im), wn, zeta, tau, period, half, double)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["eigenvalue"] = [self.eigenvalue.real, self.eigenvalue.imag]
        return d


@dataclass(frozen=True)
class Modes:
    """Longitudinal and lateral-directional modes (None where a mode does not exist).

    ``height`` is the extra real root of an altitude-coupled longitudinal model.
    """

    short_period: Mode | None
    phugoid: Mode | None
    roll: Mode | None
    spiral: Mode | None
    dutch_roll: Mode | None
    height: Mode | None = None

    def to_dict(self) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            mode = getattr(self, f.name)
            if mode is None and f.name == "height":
                continue
            out[f.name] = None if mode is None else mode.to_dict()
        return out

    def items(self):
        return [(f.name, getattr(self, f.name)) for f in dataclasses.fields(self)
                if getattr(self, f.name) is not None]


def _reduced_a(sys: ct.StateSpace, drop: tuple[str, ...]) -> np.ndarray:
    """A matrix without the ignorable states in ``drop`` (by name)."""
    names = short_names(sys.state_labels)
    keep = [i for i, n in enumerate(names) if n not in drop]
    return np.asarray(sys.A)[np.ix_(keep, keep)]


def _pairs_and_reals(eig: np.ndarray):
    pairs = sorted((l for l in eig if l.imag > 1e-12), key=abs, reverse=True)
    reals = sorted((l.real for l in eig if abs(l.imag) <= 1e-12), key=abs, reverse=True)
    return pairs, reals


def identify_modes(longitudinal: ct.StateSpace, lateral: ct.StateSpace) -> Modes:
    """Classify eigenvalues into the classical modes.

    Longitudinal: the two complex pairs, faster = short period, slower =
    phugoid; a remaining real root of an altitude-coupled model = height mode.
    Lateral (psi dropped, it is ignorable): the complex pair = Dutch roll; of
    the real roots the fastest = roll subsidence, the slowest = spiral.
    Non-classical root patterns leave the missing modes as None.
    """
    lon_eig = np.linalg.eigvals(_reduced_a(longitudinal, ()))
    pairs, reals = _pairs_and_reals(lon_eig)
    sp = Mode.from_eigenvalue("short_period", pairs[0]) if len(pairs) >= 2 else None
    ph = Mode.from_eigenvalue("phugoid", pairs[-1]) if len(pairs) >= 2 else None
    if len(pairs) == 1:   # short period degenerated into two real roots
        ph = Mode.from_eigenvalue("phugoid", pairs[0])
    height = Mode.from_eigenvalue("height", reals[-1]) if len(reals) % 2 == 1 else None

    # psi by its short name (the labels are read through rq4verify.vocabulary.short_names)
    lat_eig = np.linalg.eigvals(_reduced_a(lateral, ("psi",)))
    pairs, reals = _pairs_and_reals(lat_eig)
    dr = Mode.from_eigenvalue("dutch_roll", pairs[0]) if pairs else None
    roll = Mode.from_eigenvalue("roll", reals[0]) if len(reals) >= 2 else None
    spiral = Mode.from_eigenvalue("spiral", reals[-1]) if len(reals) >= 2 else None
    return Modes(short_period=sp, phugoid=ph, roll=roll, spiral=spiral, dutch_roll=dr, height=height)
