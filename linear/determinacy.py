"""Eigenvalue sensitivities to the derivatives, and mode signs against the data's precision.

A data file prints every derivative to some precision (half a unit of its last
printed digit, :attr:`rq4verify.linear.aircraft_data.AircraftData.precision`).
A near-neutral root (the RQ-4A's spiral: C_lbeta C_nr - C_nbeta C_lr is 4e-6,
1 % of its terms) can change sign inside that precision; then the data do not
determine whether the mode is stable, and a bare time constant would overstate
what they say.

* :func:`eigenvalue_sensitivities`: first-order sensitivities of every mode's
  eigenvalue to every derivative (or mass property, or reference coefficient:
  :func:`sensitivity_parameters`), from the eigenvectors (Stewart & Sun,
  *Matrix Perturbation Theory*, 1990, ch. IV: for a simple eigenvalue with right
  and left eigenvectors v, w)::

      d lambda / dC = w^H (dA/dC) v / (w^H v)

  with dA/dC the central difference of the state matrix of the model rebuilt
  (and re-trimmed) with C +/- dC; returned with the normalized form
  (C/lambda) d lambda/dC (ranked per mode by
  :mod:`rq4verify.linear.sensitivity`).
* :func:`mode_determinacy`: for each mode, the corner of the precision box
  (every derivative at +/- its half-width) that drives Re lambda towards zero,
  chosen by the signs of d Re lambda/dC, and the model evaluated *exactly* there
  and at the opposite corner. If Re lambda (the larger real part of a pair, or
  of the roots a pair splits into) changes sign at a corner, the mode's
  stability is not determined by the data; ``flipped_by`` lists the derivatives,
  ranked by |d Re lambda/dC| h, whose combined first-order shift exceeds
  |Re lambda| (the shortest leading set).

The models are :func:`rq4verify.linear.model.build_linear_model` (analytic trim at
the condition) in the aircraft's derivative frame; JSBSim-free.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
from scipy.linalg import eig
from scipy.optimize import linear_sum_assignment

from rq4verify.vocabulary import short_names

from .aircraft_data import AircraftData
from .errors import TrimError
from .flight_condition import FlightCondition
from .model import LinearModel, build_linear_model

__all__ = ["Sensitivity", "EigenvalueSensitivities", "ModeDeterminacy", "Determinacy",
           "eigenvalue_sensitivities", "mode_determinacy", "parameter_step", "sensitivity_parameters",
           "MODE_SYSTEMS"]

#: Which subsystem each mode belongs to.
MODE_SYSTEMS = {"short_period": "longitudinal", "phugoid": "longitudinal", "height": "longitudinal",
                "roll": "lateral", "spiral": "lateral", "dutch_roll": "lateral"}
#: Absolute central-difference step of a derivative [1/rad]: the model is affine in most
#: derivatives and smooth (through the trim) in the rest, and 1e-5 keeps the trim solver's
#: 1e-13 relative residual below 1e-7 of the smallest sensitivity that matters.
DERIVATIVE_STEP = 1e-5
#: Relative central-difference step of a mass property (``mass.*``) [-]: the model is a
#: rational function of the mass and inertias, smooth on this scale; 1e-5 keeps the O(h^2)
#: truncation at 1e-10 and the trim residual's 1e-13 at 1e-8 of dA.
RELATIVE_STEP = 1e-5
#: How many leading contributions a ModeDeterminacy keeps.
N_CONTRIBUTIONS = 6


def _state_matrix(lm: LinearModel, system: str) -> np.ndarray:
    """The matrix the modes are taken from (lateral without the ignorable psi)."""
    sys = lm.longitudinal if system == "longitudinal" else lm.lateral
    names = short_names(sys.state_labels)
    keep = [i for i, n in enumerate(names) if n != "psi"]
    return np.asarray(sys.A)[np.ix_(keep, keep)]


@dataclass(frozen=True)
class Sensitivity:
    """The sensitivity of one mode's eigenvalue to one derivative.

    Attributes
    ----------
    mode : str
    derivative : str
        Dotted name of the parameter (``"derivatives.lateral.Cn_beta"``; or a mass
        property ``"mass.Ixx_kg_m2"`` or reference coefficient ``"reference.CL"``,
        :func:`sensitivity_parameters`).
    value : float
        The parameter C [1/rad for derivatives, internal units; SI for mass properties].
    precision : float
        Half-width h of its printed precision [same unit]; 0 where the data file
        records none (mass properties, reference coefficients).
    dlambda_dC : complex
        d lambda / dC [1/s per unit C] (for a pair: its root with Im > 0).
    """

    mode: str
    derivative: str
    value: float
    precision: float
    dlambda_dC: complex

    @property
    def name(self) -> str:
        """The bare parameter name (``"Cn_beta"``, ``"Ixx_kg_m2"``)."""
        return self.derivative.rsplit(".", 1)[-1]

    @property
    def parameter(self) -> str:
        """The dotted parameter name (same as :attr:`derivative`)."""
        return self.derivative

    @property
    def re_shift_per_s(self) -> float:
        """|d Re lambda / dC| h: the first-order shift of Re lambda across the precision [1/s]."""
        return abs(self.dlambda_dC.real) * self.precision

    def normalized(self, eigenvalue: complex) -> complex:
        """(C / lambda) d lambda/dC [-]: relative change of lambda per relative change of C."""
        return self.value / eigenvalue * self.dlambda_dC if eigenvalue != 0 else complex("nan")

    def to_dict(self) -> dict:
        return {"mode": self.mode, "derivative": self.derivative, "value": self.value,
                "precision": self.precision,
                "dlambda_dC": [self.dlambda_dC.real, self.dlambda_dC.imag],
                "re_shift_per_s": self.re_shift_per_s}


@dataclass(frozen=True)
class EigenvalueSensitivities:
    """Sensitivities of every mode's eigenvalue to every derivative at one condition.

    Attributes
    ----------
    condition : FlightCondition
    derivative_frame : str
    eigenvalues : mapping
        ``{mode: lambda}`` [1/s] of the nominal model (pairs: Im > 0).
    rows : tuple of Sensitivity
        Mode-major, derivatives in data-file order.
    """

    condition: FlightCondition
    derivative_frame: str
    eigenvalues: Mapping[str, complex]
    rows: tuple[Sensitivity, ...]

    def for_mode(self, mode: str) -> tuple[Sensitivity, ...]:
        return tuple(r for r in self.rows if r.mode == mode)

    def to_pandas(self):
        """One row per (mode, derivative): value, precision, d lambda/dC, normalized, Re shift."""
        import pandas as pd
        recs = []
        for r in self.rows:
            lam = self.eigenvalues[r.mode]
            n = r.normalized(lam)
            recs.append({"mode": r.mode, "derivative": r.name, "key": r.derivative, "value": r.value,
                         "precision": r.precision, "dlambda_dC_re": r.dlambda_dC.real,
                         "dlambda_dC_im": r.dlambda_dC.imag, "normalized_re": n.real,
                         "normalized_im": n.imag, "re_shift_per_s": r.re_shift_per_s})
        return pd.DataFrame(recs)

    def to_dict(self) -> dict:
        return {"condition": self.condition.to_dict(), "derivative_frame": self.derivative_frame,
                "eigenvalues": {k: [v.real, v.imag] for k, v in self.eigenvalues.items()},
                "rows": [r.to_dict() for r in self.rows]}


def _mode_eigenvalues(lm: LinearModel) -> dict[str, complex]:
    return {name: m.eigenvalue for name, m in lm.modes.items()}


def _derivative_keys(aircraft: AircraftData) -> list[str]:
    return list(aircraft.derivative_keys())


def sensitivity_parameters(aircraft: AircraftData) -> tuple[str, ...]:
    """Every parameter a mode sensitivity is taken to: the derivatives, then the mass properties
    (``mass.mass_kg``, ``mass.Ixx_kg_m2`` ... ``mass.Ixz_kg_m2``, body axes) and the reference
    coefficients (``reference.CL``, ``reference.CD``: C_L and C_D at alpha_ref), dotted names."""
    from .aircraft_data import MASS_PARAMETERS, REFERENCE_PARAMETERS
    return (aircraft.derivative_keys() + tuple(f"mass.{n}" for n in MASS_PARAMETERS)
            + tuple(f"reference.{n}" for n in REFERENCE_PARAMETERS))


def parameter_step(aircraft: AircraftData, key: str) -> float:
    """Central-difference step of a parameter: :data:`DERIVATIVE_STEP` for the dimensionless
    derivatives and reference coefficients, :data:`RELATIVE_STEP` times the value for the
    mass properties (of the larger roll/yaw inertia for a zero Ixz) [parameter unit]."""
    if not key.startswith("mass."):
        return DERIVATIVE_STEP
    value = abs(aircraft.parameter_value(key))
    if value == 0.0:
        value = max(aircraft.mass.Ixx_kg_m2, aircraft.mass.Izz_kg_m2)
    return RELATIVE_STEP * value


def _parameter_key(aircraft: AircraftData, key: str) -> str:
    if key.startswith(("derivatives.", "mass.", "reference.")):
        aircraft.parameter_value(key)      # KeyError for an unknown name
        return key
    return _full_key(aircraft, key)


def _build(aircraft: AircraftData, condition: FlightCondition, altitude_coupled: bool) -> LinearModel:
    return build_linear_model(aircraft, condition, altitude_coupled=altitude_coupled)


def eigenvalue_sensitivities(aircraft: AircraftData, condition: FlightCondition,
                             derivatives: Sequence[str] | None = None, altitude_coupled: bool = False,
                             model: LinearModel | None = None) -> EigenvalueSensitivities:
    """First-order sensitivities d lambda/dC of every mode to every derivative.

    Parameters
    ----------
    aircraft : AircraftData
        In the derivative frame to analyse.
    condition : FlightCondition
        The model is trimmed there (and re-trimmed for each perturbed derivative).
    derivatives : sequence of str, optional
        Dotted or bare derivative names, or mass properties / reference
        coefficients by dotted name (``"mass.Ixx_kg_m2"``, ``"reference.CL"``;
        :func:`sensitivity_parameters` lists them all); default every derivative
        of the data file.
    altitude_coupled : bool
        Use the altitude-coupled longitudinal model.
    model : LinearModel, optional
        The nominal model, if already built (same aircraft, condition, coupling).

    Returns
    -------
    EigenvalueSensitivities
        ``d lambda/dC = w^H (dA/dC) v / (w^H v)`` with dA/dC a central
        difference (step :func:`parameter_step`) of the rebuilt model, one-sided
        where one side has no level trim (the edge of the envelope).

    Raises
    ------
    TrimError
        Neither side of a derivative's step trims.
    """
    lm = model or _build(aircraft, condition, altitude_coupled)
    keys = [_parameter_key(aircraft, k) for k in (derivatives or _derivative_keys(aircraft))]
    lam0 = _mode_eigenvalues(lm)
    # eigen-decompositions of each subsystem, and each mode's index in it
    decomp = {}
    for system in ("longitudinal", "lateral"):
        A = _state_matrix(lm, system)
        w_vals, vl, vr = eig(A, left=True, right=True)
        decomp[system] = (w_vals, vl, vr)
    index = {}
    for mode, lam in lam0.items():
        w_vals = decomp[MODE_SYSTEMS[mode]][0]
        index[mode] = int(np.argmin(np.abs(w_vals - lam)))
    rows = []
    dA = {}
    for key in keys:
        c = aircraft.parameter_value(key)
        h = parameter_step(aircraft, key)
        sides = {}
        for sign in (1.0, -1.0):
            try:
                sides[sign] = _build(aircraft.with_parameters({key: c + sign * h}),
                                     condition, altitude_coupled)
            except TrimError:     # at the edge of the trim envelope: one-sided on the other side
                sides[sign] = None
        if sides[1.0] is None and sides[-1.0] is None:
            raise TrimError(f"no level trim with {key.rsplit('.', 1)[-1]} moved by "
                            f"+/-{h:g}: the condition is at the edge of the trim envelope")
        for system in ("longitudinal", "lateral"):
            hi = sides[1.0] or lm
            lo = sides[-1.0] or lm
            step = h * ((sides[1.0] is not None) + (sides[-1.0] is not None))
            dA[(key, system)] = (_state_matrix(hi, system) - _state_matrix(lo, system)) / step
    for mode, lam in lam0.items():
        system = MODE_SYSTEMS[mode]
        _, vl, vr = decomp[system]
        i = index[mode]
        v, w = vr[:, i], vl[:, i]
        denom = np.vdot(w, v)          # w^H v
        for key in keys:
            d = complex(np.vdot(w, dA[(key, system)] @ v) / denom)
            if lam.imag == 0.0:
                d = complex(d.real, 0.0)
            rows.append(Sensitivity(mode=mode, derivative=key, value=aircraft.parameter_value(key),
                                    precision=float(aircraft.precision.get(key, 0.0)), dlambda_dC=d))
    return EigenvalueSensitivities(condition=lm.condition, derivative_frame=aircraft.derivative_frame,
                                   eigenvalues=lam0, rows=tuple(rows))


def _full_key(aircraft: AircraftData, name: str) -> str:
    group = "longitudinal" if hasattr(aircraft.longitudinal, name) else "lateral"
    if not hasattr(getattr(aircraft, group), name):
        raise KeyError(f"no derivative named {name!r}")
    return f"derivatives.{group}.{name}"


@dataclass(frozen=True)
class ModeDeterminacy:
    """Whether the data's printed precision determines one mode's stability.

    Attributes
    ----------
    mode : str
    eigenvalue : complex
        Nominal eigenvalue [1/s] (pairs: Im > 0).
    sign_determined : bool
        False when Re lambda changes sign at a corner of the precision box.
    flipped_by : tuple of str
        When not determined: every derivative (bare name) that alone, moved by its precision
        towards neutral, changes the sign (evaluated exactly, ties included), ranked by
        |d Re lambda/dC| h; when no single one does, the leading ones whose combined
        first-order shift exceeds |Re lambda|.
    first_order_shift_per_s : float
        Sum of |d Re lambda/dC| h over every derivative [1/s].
    re_range_per_s : (float, float)
        The smallest and largest Re lambda of the nominal model and the two
        corners, evaluated exactly [1/s].
    corners : ((complex, ...), (complex, ...))
        The mode's eigenvalues at the corner towards neutral and at the
        opposite one (two for a pair, or the two real roots it splits into).
    corners_exact : bool
        False when a corner has no level trim; its eigenvalues are then the
        first-order estimate lambda +/- the summed shift.
    contributions : tuple of (str, float)
        The leading derivatives and their |d Re lambda/dC| h [1/s], largest first
        (at most :data:`N_CONTRIBUTIONS`).
    """

    mode: str
    eigenvalue: complex
    sign_determined: bool
    flipped_by: tuple[str, ...]
    first_order_shift_per_s: float
    re_range_per_s: tuple[float, float]
    corners: tuple[tuple[complex, ...], tuple[complex, ...]]
    corners_exact: bool = True
    contributions: tuple[tuple[str, float], ...] = ()

    @property
    def inverse_tau_range_per_s(self) -> tuple[float, float]:
        """The range of 1/tau = -Re lambda over the box [1/s] (negative: unstable)."""
        lo, hi = self.re_range_per_s
        return (-hi, -lo)

    def describe(self) -> str:
        """One line: the verdict, and when not determined the range of 1/tau and of tau."""
        if self.sign_determined:
            return "sign determined by the data"
        lo, hi = self.inverse_tau_range_per_s
        parts = []
        if hi > 0.0:
            parts.append(f"tau > {1.0 / hi:.4g} s (stable)")
        if lo < 0.0:
            parts.append(f"tau < {1.0 / lo:.4g} s (unstable)")
        if not parts:
            parts.append("neutral (1/tau = 0)")
        return (f"sign not determined by the data: 1/tau in [{lo:.3g}, {hi:.3g}] 1/s, i.e. "
                f"{' or '.join(parts)}; flipped by {', '.join(self.flipped_by) or 'no single derivative'}")

    def to_dict(self) -> dict:
        return {"mode": self.mode, "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
                "sign_determined": self.sign_determined, "sign_flipped_by": list(self.flipped_by),
                "first_order_shift_per_s": self.first_order_shift_per_s,
                "re_range_per_s": list(self.re_range_per_s),
                "inverse_tau_range_per_s": list(self.inverse_tau_range_per_s),
                "corner_eigenvalues": [[[z.real, z.imag] for z in c] for c in self.corners],
                "corners_exact": self.corners_exact,
                "contributions_per_s": dict(self.contributions),
                "summary": self.describe()}


@dataclass(frozen=True)
class Determinacy:
    """:class:`ModeDeterminacy` of every mode at one condition, with the sensitivities used."""

    condition: FlightCondition
    derivative_frame: str
    modes: Mapping[str, ModeDeterminacy]
    sensitivities: EigenvalueSensitivities

    def __getitem__(self, mode: str) -> ModeDeterminacy:
        return self.modes[mode]

    def undetermined(self) -> tuple[str, ...]:
        return tuple(m for m, d in self.modes.items() if not d.sign_determined)

    def to_dict(self) -> dict:
        return {"derivative_frame": self.derivative_frame,
                "modes": {k: v.to_dict() for k, v in self.modes.items()}}


def _mode_roots(lam0: complex, nominal: np.ndarray, corner: np.ndarray) -> tuple[complex, ...]:
    """The corner eigenvalues matched (min total distance) to a mode's nominal ones."""
    rows, cols = linear_sum_assignment(np.abs(nominal[:, None] - corner[None, :]))
    match = dict(zip(rows, cols))
    own = [int(np.argmin(np.abs(nominal - lam0)))]
    if lam0.imag != 0.0:
        own.append(int(np.argmin(np.abs(nominal - np.conj(lam0)))))
    return tuple(complex(corner[match[i]]) for i in own)


def _flipped_alone(aircraft, condition, altitude_coupled, mode, lam, nominal, ranked, toward) -> list:
    """Every derivative that alone, moved by its precision towards neutral, changes the sign of
    Re lambda (evaluated exactly; ties included: each is tried on its own), in ranked order.
    Derivatives whose first-order shift is below half of |Re lambda| cannot and are not tried."""
    r0 = lam.real
    out = []
    for r in ranked:
        if r.re_shift_per_s < 0.5 * abs(r0) or r.dlambda_dC.real == 0.0:
            continue
        changes = {r.derivative: r.value + toward * math.copysign(r.precision, r.dlambda_dC.real)}
        try:
            clm = _build(aircraft.with_parameters(changes), condition, altitude_coupled)
        except TrimError:
            moved = r0 + toward * r.re_shift_per_s   # first order where the corner has no trim
        else:
            system = MODE_SYSTEMS[mode]
            moved = max(z.real for z in _mode_roots(lam, nominal[system],
                                                    np.linalg.eigvals(_state_matrix(clm, system))))
        if moved == 0.0 or math.copysign(1.0, moved) != math.copysign(1.0, r0):
            out.append(r.name)
    return out


def mode_determinacy(aircraft: AircraftData, condition: FlightCondition, altitude_coupled: bool = False,
                     model: LinearModel | None = None,
                     sensitivities: EigenvalueSensitivities | None = None) -> Determinacy:
    """Whether each mode's stability is determined by the derivatives' printed precision.

    See the module docstring. Derivatives without a precision (none known, or
    ``precision = 0``) stay at their values.

    Returns
    -------
    Determinacy
    """
    lm = model or _build(aircraft, condition, altitude_coupled)
    sens = sensitivities or eigenvalue_sensitivities(aircraft, condition,
                                                     altitude_coupled=altitude_coupled, model=lm)
    nominal = {s: np.linalg.eigvals(_state_matrix(lm, s)) for s in ("longitudinal", "lateral")}
    out = {}
    for mode, lam in sens.eigenvalues.items():
        rows = [r for r in sens.for_mode(mode) if r.precision > 0.0]
        r0 = lam.real
        toward = 1.0 if r0 < 0.0 else -1.0          # the direction that moves Re lambda to zero
        total = sum(r.re_shift_per_s for r in rows)
        corners, exact = [], True
        for sign in (toward, -toward):
            changes = {r.derivative: r.value + sign * math.copysign(r.precision, r.dlambda_dC.real)
                       for r in rows if r.dlambda_dC.real != 0.0}
            try:
                clm = _build(aircraft.with_parameters(changes), condition, altitude_coupled)
            except TrimError:
                # a corner without a level trim (e.g. the elevator limit): first order there
                exact = False
                corners.append(tuple(z + sign * total for z in
                                     ((lam, lam.conjugate()) if lam.imag else (lam,))))
                continue
            system = MODE_SYSTEMS[mode]
            corners.append(_mode_roots(lam, nominal[system], np.linalg.eigvals(_state_matrix(clm, system))))
        res = [max(z.real for z in c) for c in corners]
        determined = r0 != 0.0 and all(math.copysign(1.0, x) == math.copysign(1.0, r0) and x != 0.0
                                       for x in res)
        ranked = sorted(rows, key=lambda r: r.re_shift_per_s, reverse=True)
        flipped = []
        if not determined:
            flipped = _flipped_alone(aircraft, condition, altitude_coupled, mode, lam, nominal, ranked,
                                     toward)
            if not flipped:   # no single one does: the leading ones whose combined shift does
                acc = 0.0
                for r in ranked:
                    if r.re_shift_per_s == 0.0:
                        break
                    flipped.append(r.name)
                    acc += r.re_shift_per_s
                    if acc > abs(r0):
                        break
        out[mode] = ModeDeterminacy(mode=mode, eigenvalue=lam, sign_determined=determined,
                                    flipped_by=tuple(flipped), first_order_shift_per_s=total,
                                    re_range_per_s=(min(r0, *res), max(r0, *res)),
                                    corners=(corners[0], corners[1]), corners_exact=exact,
                                    contributions=tuple((r.name, r.re_shift_per_s)
                                                        for r in ranked[:N_CONTRIBUTIONS]))
    return Determinacy(condition=lm.condition, derivative_frame=aircraft.derivative_frame, modes=out,
                       sensitivities=sens)
