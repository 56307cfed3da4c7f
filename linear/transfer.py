"""Transfer functions of a :class:`rq4verify.linear.model.LinearModel` and their factored form.

Factored form (the report's, eq. 4.1)::

    G(s) = K s^k  prod(tau_i s + 1) prod[(s/wn_j)^2 + 2 zeta_j s/wn_j + 1]
                  -----------------------------------------------------
                  prod(tau_l s + 1) prod[(s/wn_m)^2 + 2 zeta_m s/wn_m + 1]

A real root r appears as (tau s + 1) with tau = -1/r [s]: a right-half-plane
zero (non-minimum phase) has tau < 0 (the report's lateral tables print it as
(-tau s + 1) with tau > 0). K = lim s->0 G(s)/s^k is the static gain of the
function without its origin roots; with k = 1 (p/da, q/de) it is the static gain
of the integrated output (phi/da, theta/de), as in the report.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control as ct
import numpy as np
from rq4verify.vocabulary import model_name, short_name, short_names

from . import conventions as cv

#: |root| below this fraction of the largest |root| (and below 1e-9 rad/s) is
#: an exact origin root that rounding moved off zero.
_ORIGIN_ATOL_RAD_S = 1e-9

_INPUT_OF = {"elevator": "longitudinal", "aileron": "lateral", "rudder": "lateral"}
_ALIASES = {"u": "V"}


def transfer_function(model, output: str, input: str, units: str = "si") -> ct.TransferFunction:
    """Transfer function ``output/input`` of a linear model.

    Parameters
    ----------
    model : linear.model.LinearModel
    output : str
        ``u`` (= V), ``alpha``, ``theta``, ``q``, ``h`` (altitude-coupled model),
        ``beta``, ``p``, ``r``, ``phi``, ``psi``, or the model's label of one (``u_mps``,
        ``alpha_rad``, ...: :func:`rq4verify.vocabulary.model_name`).
    input : str
        ``elevator``, ``aileron`` or ``rudder`` (or ``elevator_rad``, ...).
    units : {"si", "report"}
        ``si``: output in m/s, rad, rad/s, m per rad of input. ``report``: per
        degree of input with angles in deg, rates in deg/s, speed in m/s.
    """
    output = "u" if output == model_name("u") else short_name(output)    # u_mps: the output u
    input = short_name(input)
    if input not in _INPUT_OF:
        raise ValueError(f"unknown input '{input}'; use one of {', '.join(_INPUT_OF)}")
    sys = getattr(model, _INPUT_OF[input])
    state = _ALIASES.get(output, output)
    if state not in short_names(sys.output_labels):
        raise ValueError(f"output '{output}' is not in the {sys.name} model "
                         f"({', '.join(sys.output_labels)})")
    sub = sys[model_name(state), model_name(input)]
    if state == "psi" or (state != "h" and "psi" in short_names(sys.state_labels)):
        # psi is ignorable: drop it (its pole at the origin cancels) except for psi itself
        keep = [i for i, n in enumerate(short_names(sys.state_labels)) if n != "psi" or state == "psi"]
        A = np.asarray(sub.A)[np.ix_(keep, keep)]
        sub = ct.ss(A, np.asarray(sub.B)[keep], np.asarray(sub.C)[:, keep], sub.D)
    tf = ct.ss2tf(sub)
    if units == "report":
        factor = cv.PRESENTATION_FACTORS.get(state, 1.0) / cv.PRESENTATION_FACTORS["alpha"]
        tf = tf * factor
    elif units != "si":
        raise ValueError("units must be 'si' or 'report'")
    tf = _trim_leading(tf)
    return ct.tf(tf.num[0][0], tf.den[0][0], inputs=[input], outputs=[output],
                 name=f"{output}/{input}")


def _trim_leading(tf: ct.TransferFunction) -> ct.TransferFunction:
    """Drop numerator leading coefficients that are rounding noise."""
    num = np.atleast_1d(np.asarray(tf.num[0][0], dtype=float))
    den = np.atleast_1d(np.asarray(tf.den[0][0], dtype=float))
    scale = np.max(np.abs(num)) if num.size else 0.0
    while num.size > 1 and abs(num[0]) <= 1e-12 * scale:
        num = num[1:]
    return ct.tf(num, den)


@dataclass(frozen=True)
class Factor:
    """One factor of a factored transfer function.

    role: ``zero`` or ``pole``; kind: ``origin``, ``real`` or ``complex``.
    tau_s [s] for real roots (-1/root; negative: right half plane);
    wn_rad_s [rad/s], zeta [-] for complex pairs; ``root`` the root itself
    [1/s] (positive imaginary part for pairs).
    """

    role: str
    kind: str
    root: complex
    tau_s: float | None = None
    wn_rad_s: float | None = None
    zeta: float | None = None
    nonminimum_phase: bool = False

    @property
    def break_frequency_rad_s(self) -> float:
        """Corner frequency [rad/s] (0 for an origin root)."""
        if self.kind == "origin":
            return 0.0
        return abs(1.0 / self.tau_s) if self.kind == "real" else self.wn_rad_s

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["root"] = [self.root.real, self.root.imag]
        return d


@dataclass(frozen=True)
class FactoredTF:
    """A transfer function in the report's factored form (report units).

    Attributes
    ----------
    name : str
        ``output/input``.
    gain : float
        K, static gain without the origin roots, in ``gain_unit``.
    gain_unit : str
    origin_order : int
        Number of zeros (positive) or poles (negative) at the origin.
    zeros, poles : ndarray of complex
        All roots [1/s] (origin roots included).
    factors : tuple of Factor
    """

    name: str
    gain: float
    gain_unit: str
    origin_order: int
    zeros: np.ndarray
    poles: np.ndarray
    factors: tuple

    @property
    def nonminimum_phase(self) -> bool:
        return any(f.nonminimum_phase for f in self.factors)

    def zero_factors(self):
        return [f for f in self.factors if f.role == "zero"]

    def pole_factors(self):
        return [f for f in self.factors if f.role == "pole"]

    def to_dict(self) -> dict:
        return {"name": self.name, "gain": self.gain, "gain_unit": self.gain_unit,
                "origin_order": self.origin_order,
                "zeros": [[z.real, z.imag] for z in self.zeros],
                "poles": [[p.real, p.imag] for p in self.poles],
                "factors": [f.to_dict() for f in self.factors],
                "nonminimum_phase": self.nonminimum_phase}


def _split_roots(roots: np.ndarray):
    """Origin count, real roots, complex roots (positive imaginary part)."""
    roots = np.asarray(roots, dtype=complex)
    scale = max(np.max(np.abs(roots)), 1.0) if roots.size else 1.0
    origin = [r for r in roots if abs(r) < _ORIGIN_ATOL_RAD_S * scale]
    rest = [r for r in roots if abs(r) >= _ORIGIN_ATOL_RAD_S * scale]
    real = sorted((r.real for r in rest if abs(r.imag) <= 1e-9 * max(abs(r), 1e-300)), key=abs)
    cplx = sorted((r for r in rest if r.imag > 1e-9 * abs(r)), key=abs)
    return len(origin), real, cplx


def _gain_unit(output: str, input: str) -> str:
    unit = cv.PRESENTATION_UNITS.get(_ALIASES.get(output, output), "-")
    if unit == "deg":
        return "deg/deg"
    if unit == "deg/s":
        return "(deg/s)/deg"
    return f"({unit})/deg"


def factor(tf: ct.TransferFunction, output: str, input: str) -> FactoredTF:
    """Factor a SISO transfer function (see the module docstring)."""
    num = np.atleast_1d(np.asarray(tf.num[0][0], dtype=float))
    den = np.atleast_1d(np.asarray(tf.den[0][0], dtype=float))
    zeros = np.roots(num) if num.size > 1 else np.array([], dtype=complex)
    poles = np.roots(den) if den.size > 1 else np.array([], dtype=complex)
    nz0, zr, zc = _split_roots(zeros)
    np0, pr, pc = _split_roots(poles)
    # K = (b_lead / a_lead) prod(-z) / prod(-p) over the non-origin roots
    gain = num[0] / den[0]
    for r in zr:
        gain *= -r
    for r in zc:
        gain *= abs(r) ** 2
    for r in pr:
        gain /= -r
    for r in pc:
        gain /= abs(r) ** 2
    factors = []
    for role, n0, real, cplx in (("zero", nz0, zr, zc), ("pole", np0, pr, pc)):
        factors += [Factor(role, "origin", 0j) for _ in range(n0)]
        for r in real:
            factors.append(Factor(role, "real", complex(r), tau_s=-1.0 / r,
                                  nonminimum_phase=(role == "zero" and r > 0.0)))
        for r in cplx:
            wn = abs(r)
            factors.append(Factor(role, "complex", complex(r), wn_rad_s=wn, zeta=-r.real / wn,
                                  nonminimum_phase=(role == "zero" and r.real > 0.0)))
    name = f"{output}/{input}"
    return FactoredTF(name=name, gain=float(np.real(gain)), gain_unit=_gain_unit(output, input),
                      origin_order=nz0 - np0, zeros=np.sort_complex(zeros),
                      poles=np.sort_complex(poles), factors=tuple(factors))


#: Every (output, input) pair of the models.
LONGITUDINAL_PAIRS = tuple((o, "elevator") for o in ("u", "alpha", "theta", "q"))
LATERAL_PAIRS = tuple((o, i) for i in ("aileron", "rudder") for o in ("beta", "p", "r", "phi", "psi"))
ALL_PAIRS = LONGITUDINAL_PAIRS + LATERAL_PAIRS
#: The report's eight functions (chapters 4 and 5).
REPORT_PAIRS = (("u", "elevator"), ("alpha", "elevator"), ("theta", "elevator"), ("q", "elevator"),
                ("p", "aileron"), ("r", "aileron"), ("beta", "rudder"), ("r", "rudder"))
