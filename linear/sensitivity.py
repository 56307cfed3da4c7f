"""What drives each mode: normalized eigenvalue sensitivities, ranked.

For every mode and every parameter C of the model (each derivative, the mass and
body-axis inertias, the reference C_L and C_D: :func:`rq4verify.linear.determinacy.sensitivity_parameters`)
the normalized sensitivity of the eigenvalue lambda,

    S = (C / lambda) d lambda / dC = d ln(lambda) / d ln(C)   [-]

from the eigenvectors (:func:`rq4verify.linear.determinacy.eigenvalue_sensitivities`:
d lambda/dC = w^H (dA/dC) v / (w^H v), Stewart & Sun, *Matrix Perturbation Theory*,
1990, ch. IV; dA/dC by central differences of the re-trimmed model), read the way a
flight-dynamics engineer reads a mode:

* oscillatory modes (lambda = wn (-zeta + i sqrt(1 - zeta^2))): ln(lambda) = ln(wn) + i arg(lambda)
  and zeta = -cos(arg lambda), so

      d ln(wn) / d ln(C) = Re S,     d zeta / d ln(C) = sqrt(1 - zeta^2) Im S

  (a 1 % increase of C changes wn by Re S %, and zeta by 0.01 sqrt(1 - zeta^2) Im S);
* real modes (lambda = -1/tau): d ln|1/tau| / d ln(C) = Re S (= -d ln|tau| / d ln C while
  the root keeps its sign).

Drivers are ranked by |S| (the relative change of the eigenvalue per relative change of
the parameter, whatever its direction in the plane). A normalized sensitivity is zero for
a parameter whose value is zero (e.g. C_Yp = 0.000 of the RQ-4A), however much it matters;
the :attr:`Driver.relative_shift_over_precision` column, |d lambda/dC| h / |lambda| with h
the printed precision, shows what the data's own uncertainty does.

JSBSim-free; the models are :func:`rq4verify.linear.model.build_linear_model` at the
condition in the aircraft's derivative frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Sequence

if TYPE_CHECKING:   # annotations only; the modules below import numpy, which this one does not
    from .aircraft_data import AircraftData  # noqa: F401
    from .determinacy import EigenvalueSensitivities, Sensitivity  # noqa: F401
    from .flight_condition import FlightCondition  # noqa: F401
    from .model import LinearModel  # noqa: F401

__all__ = ["Driver", "ModeSensitivity", "ModeSensitivities", "mode_sensitivities", "DEFAULT_TOP",
           "QUANTITY_TEXT"]

#: Drivers shown per mode unless asked otherwise.
DEFAULT_TOP = 5
#: What the numbers are, per kind of mode.
QUANTITY_TEXT = {"oscillatory": "d ln(wn)/d ln(C) and d zeta/d ln(C)",
                 "real": "d ln|1/tau|/d ln(C)"}


@dataclass(frozen=True)
class Driver:
    """One parameter's normalized effect on one mode.

    Attributes
    ----------
    mode : str
    parameter : str
        Dotted name (``"derivatives.lateral.Cn_beta"``, ``"mass.Izz_kg_m2"``, ``"reference.CL"``).
    value : float
        C [1/rad for derivatives; kg, kg m^2 for mass properties; - for coefficients].
    precision : float
        Half-width h of its printed precision [unit of C] (0: none recorded).
    normalized : complex
        S = (C/lambda) d lambda/dC [-] (for a pair: its root with Im > 0).
    dlambda_dC : complex
        d lambda/dC [1/s per unit of C].
    oscillatory : bool
    zeta : float or None
        The mode's damping ratio (oscillatory modes) [-].
    eigenvalue_abs_per_s : float
        |lambda| [1/s].
    """

    mode: str
    parameter: str
    value: float
    precision: float
    normalized: complex
    dlambda_dC: complex
    oscillatory: bool
    zeta: float | None
    eigenvalue_abs_per_s: float

    @property
    def name(self) -> str:
        """The bare parameter name (``"Cn_beta"``)."""
        return self.parameter.rsplit(".", 1)[-1]

    @property
    def magnitude(self) -> float:
        """|S| [-]: the ranking key."""
        return abs(self.normalized)

    @property
    def dln_wn_dln_C(self) -> float | None:
        """d ln(wn) / d ln(C) [-] (oscillatory modes)."""
        return self.normalized.real if self.oscillatory else None

    @property
    def dzeta_dln_C(self) -> float | None:
        """d zeta / d ln(C) [-] (oscillatory modes): sqrt(1 - zeta^2) Im S."""
        if not self.oscillatory:
            return None
        return math.sqrt(max(0.0, 1.0 - self.zeta ** 2)) * self.normalized.imag

    @property
    def dln_inverse_tau_dln_C(self) -> float | None:
        """d ln|1/tau| / d ln(C) [-] (real modes): Re S."""
        return None if self.oscillatory else self.normalized.real

    @property
    def relative_shift_over_precision(self) -> float | None:
        """|d lambda/dC| h / |lambda| [-]: the eigenvalue's relative first-order change when C
        moves by its printed precision h (None where none is recorded: mass properties,
        reference coefficients, a ``precision = 0`` derivative)."""
        if self.precision == 0.0 or self.eigenvalue_abs_per_s == 0.0:
            return None
        return abs(self.dlambda_dC) * self.precision / self.eigenvalue_abs_per_s

    def to_dict(self) -> dict:
        d = {"parameter": self.parameter, "name": self.name, "value": self.value,
             "precision": self.precision, "normalized": [self.normalized.real, self.normalized.imag],
             "magnitude": self.magnitude,
             "relative_shift_over_precision": self.relative_shift_over_precision}
        if self.oscillatory:
            d.update(dln_wn_dln_C=self.dln_wn_dln_C, dzeta_dln_C=self.dzeta_dln_C)
        else:
            d.update(dln_inverse_tau_dln_C=self.dln_inverse_tau_dln_C)
        return d


@dataclass(frozen=True)
class ModeSensitivity:
    """The ranked drivers of one mode.

    Attributes
    ----------
    mode : str
    eigenvalue : complex
        [1/s] (pairs: Im > 0).
    drivers : tuple of Driver
        Every parameter, largest |S| first.
    """

    mode: str
    eigenvalue: complex
    drivers: tuple[Driver, ...]

    @property
    def oscillatory(self) -> bool:
        return self.eigenvalue.imag != 0.0

    @property
    def quantity(self) -> str:
        """What the numbers are (:data:`QUANTITY_TEXT`)."""
        return QUANTITY_TEXT["oscillatory" if self.oscillatory else "real"]

    @property
    def wn_rad_s(self) -> float | None:
        return abs(self.eigenvalue) if self.oscillatory else None

    @property
    def zeta(self) -> float | None:
        return -self.eigenvalue.real / abs(self.eigenvalue) if self.oscillatory else None

    @property
    def tau_s(self) -> float | None:
        """-1/lambda [s] (real modes; negative: divergent)."""
        if self.oscillatory:
            return None
        return -1.0 / self.eigenvalue.real if self.eigenvalue.real != 0.0 else math.inf

    def top(self, n: int | None = DEFAULT_TOP) -> tuple[Driver, ...]:
        """The ``n`` leading drivers (all with ``None`` or 0)."""
        return self.drivers if not n else self.drivers[:n]

    def driver(self, name: str) -> Driver:
        """A driver by bare or dotted name; KeyError if absent."""
        for d in self.drivers:
            if name in (d.name, d.parameter):
                return d
        raise KeyError(f"no parameter {name!r} among the drivers of {self.mode}")

    def rank(self, name: str) -> int:
        """1-based rank of a parameter."""
        return 1 + self.drivers.index(self.driver(name))

    def to_dict(self, top: int | None = None) -> dict:
        d = {"mode": self.mode, "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
             "quantity": self.quantity}
        if self.oscillatory:
            d.update(wn_rad_s=self.wn_rad_s, zeta=self.zeta)
        else:
            d.update(tau_s=self.tau_s)
        d["drivers"] = [x.to_dict() for x in self.top(top)]
        return d


@dataclass(frozen=True)
class ModeSensitivities:
    """:class:`ModeSensitivity` of every mode at one condition.

    Attributes
    ----------
    condition : FlightCondition
    derivative_frame : str
    modes : mapping
        ``{mode: ModeSensitivity}`` in the model's mode order.
    eigenvalue_sensitivities : EigenvalueSensitivities
        The d lambda/dC they were made from.
    """

    condition: FlightCondition
    derivative_frame: str
    modes: Mapping[str, ModeSensitivity]
    eigenvalue_sensitivities: EigenvalueSensitivities

    def __getitem__(self, mode: str) -> ModeSensitivity:
        return self.modes[mode]

    def to_pandas(self):
        """One row per (mode, parameter) in rank order: S, its engineering reading, shift over h."""
        import pandas as pd
        recs = []
        for mode, ms in self.modes.items():
            for k, d in enumerate(ms.drivers, 1):
                recs.append({"mode": mode, "rank": k, "parameter": d.name, "key": d.parameter,
                             "value": d.value, "precision": d.precision,
                             "normalized_re": d.normalized.real, "normalized_im": d.normalized.imag,
                             "magnitude": d.magnitude, "dln_wn_dln_C": d.dln_wn_dln_C,
                             "dzeta_dln_C": d.dzeta_dln_C, "dln_inverse_tau_dln_C": d.dln_inverse_tau_dln_C,
                             "relative_shift_over_precision": d.relative_shift_over_precision})
        return pd.DataFrame(recs)

    def to_dict(self, top: int | None = DEFAULT_TOP) -> dict:
        return {"condition": self.condition.to_dict(), "derivative_frame": self.derivative_frame,
                "definition": "S = (C/lambda) d lambda/dC = d ln(lambda)/d ln(C), eigenvector-based; "
                              "oscillatory modes: d ln(wn)/d ln(C) = Re S, d zeta/d ln(C) = "
                              "sqrt(1 - zeta^2) Im S; real modes: d ln|1/tau|/d ln(C) = Re S; ranked by |S|",
                "top": top, "modes": {k: v.to_dict(top) for k, v in self.modes.items()}}


def _driver(row: Sensitivity, lam: complex) -> Driver:
    osc = lam.imag != 0.0
    return Driver(mode=row.mode, parameter=row.derivative, value=row.value, precision=row.precision,
                  normalized=row.normalized(lam), dlambda_dC=row.dlambda_dC, oscillatory=osc,
                  zeta=(-lam.real / abs(lam)) if osc else None, eigenvalue_abs_per_s=abs(lam))


def _rank_key(d: Driver):
    m = d.magnitude
    return (-(m if math.isfinite(m) else 0.0), d.parameter)


def mode_sensitivities(aircraft: AircraftData, condition: FlightCondition,
                       parameters: Sequence[str] | None = None, model: LinearModel | None = None,
                       sensitivities: EigenvalueSensitivities | None = None) -> ModeSensitivities:
    """Normalized sensitivities of every mode to every parameter, ranked per mode.

    Parameters
    ----------
    aircraft : AircraftData
        In the derivative frame to analyse.
    condition : FlightCondition
        Where the analytic model is trimmed and linearized.
    parameters : sequence of str, optional
        Dotted names (:func:`~rq4verify.linear.determinacy.sensitivity_parameters`, the
        default: every derivative, mass property and reference coefficient).
    model : LinearModel, optional
        The nominal model at ``condition``, if already built.
    sensitivities : EigenvalueSensitivities, optional
        Already computed d lambda/dC (then ``parameters`` is ignored).

    Returns
    -------
    ModeSensitivities
        Per mode, its eigenvalue and the parameters ranked by normalized sensitivity
        (C/lambda) d lambda/dC [-].
    """
    if sensitivities is None:
        from .determinacy import eigenvalue_sensitivities, sensitivity_parameters
        from .model import build_linear_model

        lm = model or build_linear_model(aircraft, condition)
        sensitivities = eigenvalue_sensitivities(
            aircraft, condition, derivatives=list(parameters or sensitivity_parameters(aircraft)), model=lm)
    modes = {}
    for mode, lam in sensitivities.eigenvalues.items():
        drivers = sorted((_driver(r, lam) for r in sensitivities.for_mode(mode)), key=_rank_key)
        modes[mode] = ModeSensitivity(mode=mode, eigenvalue=lam, drivers=tuple(drivers))
    return ModeSensitivities(condition=sensitivities.condition,
                             derivative_frame=sensitivities.derivative_frame, modes=modes,
                             eigenvalue_sensitivities=sensitivities)
