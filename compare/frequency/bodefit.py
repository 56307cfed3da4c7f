"""Transfer-function fits to frequency-response estimates (CIFER/NAVFIT-style).

The structure comes from the linear model: the factored transfer function
(:class:`rq4verify.linear.transfer.FactoredTF`) gives the number of zeros and poles,
real or complex, the zeros at the origin the kinematics demand (q = s theta),
the side of the imaginary axis of every real root (non-minimum-phase zeros
stay non-minimum-phase, an unstable spiral stays unstable) and the sign of
the gain. The fit adjusts

* |K| (static gain without the origin roots, report units),
* each real root's break frequency |1/tau| and each complex pair's (wn, zeta),
* optionally an input time delay tau_d >= 0 [s],

minimizing the coherence-weighted cost (Tischler & Remple, *Aircraft and
Rotorcraft System Identification*, 2nd ed., 2012, ch. 11)::

    J = 20/n  sum_i  W_gamma,i [ (|T_c| - |T|)^2 + 0.01745 (angle T_c - angle T)^2 ]
    W_gamma = [1.58 (1 - exp(-gamma^2))]^2

with magnitudes in dB, phases in deg (the phase difference wrapped to
+-180 deg), over the points with gamma^2 >= the estimate's coherence_min.
(The weight is CIFER's; written as 1.58 (1 - e^-gamma^2)^2 it differs by the
constant factor 1.58, which does not move the minimum.) J <= 100 is an
acceptable fit, J <= 50 an excellent one (Tischler & Remple's guideline).

Roots the band cannot see are held at the linear model's values and marked
``fixed``: breaks more than :data:`OUTSIDE_FACTOR_LO` below or
:data:`OUTSIDE_FACTOR_HI` above the fitted band (the spiral, the alpha/de
zero at 1/0.0049 s), and real pole/zero pairs closer than
``cancellation_rel`` (relative; ``[frequency] fit_cancellation_rel`` of
``tolerances.toml`` in the jobs) that cancel each other (the roll pole against the r/dr and
beta/dr zeros).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import least_squares

from rq4verify.errors import InputError
from rq4verify.linear.transfer import FactoredTF

from .freqresp import FrequencyResponseEstimate

#: A break below band_lo / OUTSIDE_FACTOR_LO or above band_hi * OUTSIDE_FACTOR_HI is not fitted.
OUTSIDE_FACTOR_LO, OUTSIDE_FACTOR_HI = 2.0, 3.0
#: Phase weight of the cost [dB^2/deg^2] (CIFER).
PHASE_WEIGHT = 0.01745
#: Upper bound of the fitted time delay [s].
MAX_DELAY_S = 0.1


def coherence_weight(coherence) -> np.ndarray:
    """W_gamma = [1.58 (1 - exp(-gamma^2))]^2 (CIFER; 1.0 at gamma^2 = 1)."""
    g2 = np.asarray(coherence, dtype=float)
    return (1.58 * (1.0 - np.exp(-g2))) ** 2


@dataclass(frozen=True)
class FitFactor:
    """One fitted factor.

    role: ``zero`` or ``pole``; kind: ``origin``, ``real`` or ``complex``;
    root [1/s] (positive imaginary part for a pair); tau_s [s] (real, -1/root);
    wn_rad_s [rad/s], zeta [-] (pairs); fixed: held at the linear model's value
    (``why`` says why); linear_root: the linear model's root it started from.
    """

    role: str
    kind: str
    root: complex
    tau_s: float | None
    wn_rad_s: float | None
    zeta: float | None
    fixed: bool
    linear_root: complex
    why: str = ""

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["root"] = [self.root.real, self.root.imag]
        d["linear_root"] = [self.linear_root.real, self.linear_root.imag]
        return d


@dataclass(frozen=True, eq=False)
class BodeFit:
    """A fitted transfer function ``K s^k prod(zero factors)/prod(pole factors) e^(-s tau_d)``.

    Attributes
    ----------
    name : str
        ``output/input``.
    gain : float
        K in report units (``gain_unit``), as :attr:`rq4verify.linear.transfer.FactoredTF.gain`.
    origin_order : int
    factors : tuple of FitFactor
    delay_s : float
        Fitted input delay tau_d [s] (0 when not fitted).
    cost : float
        J (module docstring) at the solution [-].
    n_points : int
        Points fitted.
    band_rad_s : list
        [lo, hi] of the fitted points [rad/s].
    linear_cost : float
        J of the linear model's own transfer function on the same points.
    """

    name: str
    gain: float
    gain_unit: str
    origin_order: int
    factors: tuple
    delay_s: float
    cost: float
    n_points: int
    band_rad_s: list
    linear_cost: float
    fit_delay: bool

    @property
    def zeros(self) -> np.ndarray:
        """All zeros [1/s] (pairs as both conjugates, origin zeros included)."""
        return _roots(self.factors, "zero")

    @property
    def poles(self) -> np.ndarray:
        return _roots(self.factors, "pole")

    def transfer_function(self) -> ct.TransferFunction:
        """The fitted rational part (report units), without the delay."""
        return _tf_from(self.gain, self.factors)

    def frequency_response(self, omega_rad_s) -> np.ndarray:
        """T_c(j omega) including the delay (report units)."""
        w = np.asarray(omega_rad_s, dtype=float)
        return _eval(self.gain, self.factors, w) * np.exp(-1j * w * self.delay_s)

    def to_dict(self) -> dict:
        return {"name": self.name, "gain": self.gain, "gain_unit": self.gain_unit,
                "origin_order": self.origin_order,
                "zeros": [[z.real, z.imag] for z in self.zeros],
                "poles": [[p.real, p.imag] for p in self.poles],
                "delay_s": self.delay_s, "fit_delay": self.fit_delay, "cost": self.cost,
                "linear_cost": self.linear_cost, "n_points": self.n_points,
                "band_rad_s": self.band_rad_s, "factors": [f.to_dict() for f in self.factors]}


def _roots(factors, role) -> np.ndarray:
    out = []
    for f in factors:
        if f.role != role:
            continue
        if f.kind == "complex":
            out += [f.root, f.root.conjugate()]
        else:
            out.append(f.root)
    return np.sort_complex(np.array(out, dtype=complex))


def _factor_value(f_kind, root, s):
    if f_kind == "origin":
        return s
    if f_kind == "real":
        return 1.0 - s / root.real                      # (tau s + 1), tau = -1/root
    wn = abs(root)
    zeta = -root.real / wn
    return (s / wn) ** 2 + 2.0 * zeta * s / wn + 1.0


def _eval(gain, factors, w):
    s = 1j * np.asarray(w, dtype=float)
    val = np.full(s.shape, gain, dtype=complex)
    for f in factors:
        v = _factor_value(f.kind, f.root, s)
        val = val * v if f.role == "zero" else val / v
    return val


def _tf_from(gain, factors) -> ct.TransferFunction:
    num, den = np.array([gain], dtype=float), np.array([1.0])
    for f in factors:
        if f.kind == "origin":
            poly = np.array([1.0, 0.0])
        elif f.kind == "real":
            poly = np.array([-1.0 / f.root.real, 1.0])
        else:
            wn = abs(f.root)
            zeta = -f.root.real / wn
            poly = np.array([1.0 / wn ** 2, 2.0 * zeta / wn, 1.0])
        if f.role == "zero":
            num = np.polymul(num, poly)
        else:
            den = np.polymul(den, poly)
    return ct.tf(num, den)


def _cost_terms(model, measured, weight):
    dm = 20.0 * np.log10(np.abs(model)) - 20.0 * np.log10(np.abs(measured))
    dp = np.degrees(np.angle(model / measured))
    return dm, dp, weight


def fit_cost(model, measured, coherence) -> float:
    """J = 20/n sum W_gamma [dm^2 + 0.01745 dp^2] (dB, deg)."""
    dm, dp, w = _cost_terms(model, measured, coherence_weight(coherence))
    return float(20.0 / dm.size * np.sum(w * (dm ** 2 + PHASE_WEIGHT * dp ** 2)))


def fit_transfer_function(estimate: FrequencyResponseEstimate, linear: FactoredTF,
                          band_rad_s=None, fit_delay: bool = True,
                          initial_scale: float = 1.0, *, cancellation_rel: float) -> BodeFit:
    """Fit the structure of ``linear`` to ``estimate`` (see the module docstring).

    Parameters
    ----------
    estimate : FrequencyResponseEstimate
        The nonlinear estimate; its points with gamma^2 >= coherence_min are fitted.
    linear : FactoredTF
        The linear model's factored TF of the same channel (report units).
    band_rad_s : [lo, hi], optional
        Fit only inside this band [rad/s] (default: all usable points).
    fit_delay : bool
        Fit an input delay tau_d in [0, 0.1] s.
    initial_scale : float
        Start the free break frequencies at ``initial_scale`` times the linear
        values (1: start from the linear model). Tests use a different start to
        show the solution does not depend on it.
    cancellation_rel : float
        A real zero and pole whose roots differ by less than this fraction cancel: both are
        held at the linear values.
    """
    sel = estimate.usable.copy()
    if band_rad_s is not None:
        sel &= (estimate.omega_rad_s >= band_rad_s[0]) & (estimate.omega_rad_s <= band_rad_s[1])
    if sel.sum() < 4:
        raise InputError(f"{estimate.name}: only {int(sel.sum())} coherent points to fit; "
                         f"excite the channel longer or lower coherence_min")
    w = estimate.omega_rad_s[sel]
    measured = estimate.response_report()[sel]
    weight = coherence_weight(estimate.coherence[sel])
    lo, hi = float(w.min()), float(w.max())

    # structure from the linear model
    base = []   # (role, kind, root, fixed, why)
    for x in linear.factors:
        if x.kind == "origin":
            base.append([x.role, "origin", 0j, True, "origin root (kinematics)"])
            continue
        wb = x.break_frequency_rad_s
        outside = wb < lo / OUTSIDE_FACTOR_LO or wb > hi * OUTSIDE_FACTOR_HI
        why = (f"break {wb:.3g} rad/s outside the fitted band {lo:.3g}..{hi:.3g} rad/s"
               if outside else "")
        base.append([x.role, x.kind, complex(x.root), outside, why])
    reals = [b for b in base if b[1] == "real"]
    for zb in (b for b in reals if b[0] == "zero"):
        for pb in (b for b in reals if b[0] == "pole"):
            if abs(zb[2] - pb[2]) < cancellation_rel * abs(pb[2]):
                why = (f"cancels: zero {zb[2].real:.4g} and pole {pb[2].real:.4g} 1/s within "
                       f"{cancellation_rel:.0%}")
                for b in (zb, pb):
                    b[3], b[4] = True, b[4] or why
    free = [i for i, b in enumerate(base) if not b[3]]

    # parameters: log|K|, per free real log|r|, per free pair (log wn, zeta), delay
    sign_k = 1.0 if linear.gain >= 0 else -1.0
    p0, lb, ub = [math.log(abs(linear.gain))], [-np.inf], [np.inf]
    for i in free:
        r = base[i][2]
        if base[i][1] == "real":
            p0.append(math.log(abs(r.real) * initial_scale))
            lb.append(-np.inf)
            ub.append(np.inf)
        else:
            wn, zeta = abs(r), -r.real / abs(r)
            p0 += [math.log(wn * initial_scale), zeta]
            lb += [-np.inf, -0.99]
            ub += [np.inf, 0.99]
    if fit_delay:
        p0.append(0.0)
        lb.append(0.0)
        ub.append(MAX_DELAY_S)
    p0 = np.clip(np.array(p0), np.array(lb) + 1e-12, np.array(ub) - 1e-12)

    def unpack(p):
        gain = sign_k * math.exp(p[0])
        j = 1
        factors = []
        for i, (role, kind, root, fixed, why) in enumerate(base):
            if fixed:
                new = root
            elif kind == "real":
                new = complex(math.copysign(math.exp(p[j]), root.real), 0.0)
                j += 1
            else:
                wn, zeta = math.exp(p[j]), p[j + 1]
                new = complex(-zeta * wn, wn * math.sqrt(max(1.0 - zeta ** 2, 0.0)))
                j += 2
            factors.append(FitFactor(
                role=role, kind=kind, root=new,
                tau_s=(-1.0 / new.real) if kind == "real" else None,
                wn_rad_s=abs(new) if kind == "complex" else None,
                zeta=(-new.real / abs(new)) if kind == "complex" else None,
                fixed=fixed, linear_root=root, why=why))
        delay = float(p[j]) if fit_delay else 0.0
        return gain, tuple(factors), delay

    def residuals(p):
        gain, factors, delay = unpack(p)
        model = _eval(gain, factors, w) * np.exp(-1j * w * delay)
        dm, dp, _ = _cost_terms(model, measured, weight)
        scale = np.sqrt(20.0 / w.size * weight)
        return np.concatenate([scale * dm, scale * math.sqrt(PHASE_WEIGHT) * dp])

    sol = least_squares(residuals, p0, bounds=(lb, ub), x_scale="jac", xtol=1e-12, ftol=1e-12,
                        gtol=1e-12, max_nfev=5000)
    gain, factors, delay = unpack(sol.x)
    model = _eval(gain, factors, w) * np.exp(-1j * w * delay)
    lin_model = _eval(linear.gain, tuple(FitFactor(b[0], b[1], b[2], None, None, None, True, b[2])
                                         for b in base), w)
    return BodeFit(name=linear.name, gain=float(gain), gain_unit=linear.gain_unit,
                   origin_order=linear.origin_order, factors=factors, delay_s=delay,
                   cost=fit_cost(model, measured, estimate.coherence[sel]), n_points=int(w.size),
                   band_rad_s=[lo, hi], linear_cost=fit_cost(lin_model, measured,
                                                             estimate.coherence[sel]),
                   fit_delay=fit_delay)


def held_fit(linear: FactoredTF, why: str) -> BodeFit:
    """The "fit" of a channel with too few coherent points to fit: the linear model's own
    structure, every factor held at its value (``why`` on each), no delay, cost and band unset.
    Its modes are then not judged (:func:`rq4verify.compare.verdicts.frequency.bode_checks`:
    a held mode is never a measurement)."""
    factors = tuple(FitFactor(role=x.role, kind=x.kind, root=complex(x.root),
                              tau_s=(-1.0 / x.root.real) if x.kind == "real" else None,
                              wn_rad_s=abs(x.root) if x.kind == "complex" else None,
                              zeta=(-x.root.real / abs(x.root)) if x.kind == "complex" else None,
                              fixed=True, linear_root=complex(x.root), why=why)
                    for x in linear.factors)
    return BodeFit(name=linear.name, gain=float(linear.gain), gain_unit=linear.gain_unit,
                   origin_order=linear.origin_order, factors=factors, delay_s=0.0, cost=float("nan"),
                   n_points=0, band_rad_s=None, linear_cost=float("nan"), fit_delay=False)


def pole_near(fit: BodeFit, target: complex, kind: str):
    """The fitted pole factor of ``kind`` whose linear root is ``target`` (closest), or None."""
    cands = [f for f in fit.factors if f.role == "pole" and f.kind == kind]
    if not cands:
        return None
    return min(cands, key=lambda f: abs(f.linear_root - target))
