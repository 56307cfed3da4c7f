"""The analytic linear model against JSBSim's linearization at the same trim.

:func:`compare_linearization` trims the generated aircraft in JSBSim,
linearizes it (:mod:`rq4verify.nonlinear.linearize`) and builds the analytic model
(:func:`rq4verify.linear.model.build_linear_model`) at the *same* condition: the
altitude and TAS asked for, with the density and gravity JSBSim actually
used (``match_atmosphere=True``; JSBSim's ISA constants differ from
:mod:`rq4verify.linear.units` by ~7e-6 in density, its gravity on the generated planet
by ~1e-6), linearized at JSBSim's trimmed state (alpha, theta, elevator,
thrust) so both are taken at the same point. Both sets of matrices are classified with
:func:`rq4verify.linear.modes.identify_modes`, so the modes are keyed identically,
and compared mode by mode (relative differences) and element by element.

Measurements only: the relative difference of each modal quantity. Its verdict (``[linearization]
mode_rtol`` of ``compare/data/tolerances.toml``: 0.5 % for short period, phugoid and Dutch
roll (omega, zeta) and the roll time constant; 5 % for the near-cancellation spiral root) is
:func:`rq4verify.compare.verdicts.modes.linearization_checks`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, trim_analytic, trim_point_at
from rq4verify.linear.modes import Modes, identify_modes
from rq4verify.vocabulary import MODE_QUANTITIES
from rq4verify.vocabulary import short_names

__all__ = ["ModeDifference", "ElementDifference", "LinearizationComparison", "compare_modes",
           "compare_elements", "compare_linearization", "compare_with_jsbsim", "MODE_QUANTITY_PAIRS"]

#: Every (mode, quantity) compared, in report order.
MODE_QUANTITY_PAIRS = tuple((m, q) for m, qs in MODE_QUANTITIES.items() for q in qs)


@dataclass(frozen=True)
class ModeDifference:
    """One modal quantity on both sides."""

    mode: str
    quantity: str
    analytic: float | None
    jsbsim: float | None
    rel_diff: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class ElementDifference:
    """One state-space matrix element on both sides (SI units)."""

    system: str
    matrix: str
    row: str
    column: str
    analytic: float
    jsbsim: float
    abs_diff: float
    ratio: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


#: Elements within this relative difference [-] are not explained (:meth:`element_causes`): the two
#: linearizations agree to ~3e-6 at the same trim (FGTrim's residual), so 1e-4 is a real difference.
ELEMENT_CAUSE_MIN_REL = 1e-4


@dataclass(frozen=True)
class ElementCause:
    """A matrix element and the derivative behind it (:meth:`LinearizationComparison.element_causes`).

    Attributes
    ----------
    element : ElementDifference
    derivative : str or None
        The derivative with the largest normalized sensitivity S = (C/a) da/dC (None: none moves it).
    sensitivity : float or None
        That S [-].
    implied_change_rel : float or None
        (ratio - 1) / S: the relative change of the derivative that alone explains the difference [-].
    """

    element: ElementDifference
    derivative: str | None
    sensitivity: float | None
    implied_change_rel: float | None

    def describe(self) -> str:
        """``"longitudinal A[q,alpha] ratio 1.1003 <- Cm_alpha (S +1.00: a +10.03 % change of it)"``."""
        e = self.element
        ratio = "n/a" if e.ratio is None else f"{e.ratio:.5g}"
        text = f"{e.system} {e.matrix}[{e.row},{e.column}] ratio {ratio}"
        if self.derivative is None:
            return text + " (no derivative of the data file moves it)"
        why = f"S {self.sensitivity:+.3g}"
        if self.implied_change_rel is not None:
            why += f": a {100 * self.implied_change_rel:+.2f} % change of it alone"
        return f"{text} <- {self.derivative} ({why})"

    def to_dict(self) -> dict:
        return {"element": self.element.to_dict(), "derivative": self.derivative,
                "sensitivity": self.sensitivity, "implied_change_rel": self.implied_change_rel}


@dataclass(frozen=True, eq=False)
class LinearizationComparison:
    """Analytic vs JSBSim linearization at one condition: measurements, no verdict
    (:func:`rq4verify.compare.verdicts.modes.linearization_checks` judges it).

    Parameters
    ----------
    condition : FlightCondition
        The condition asked for.
    jsbsim_trim : TrimResult
        FGTrim's state, where both sides are linearized.
    analytic_trim : TrimPoint
        The analytic model's own level trim at the condition (for the trim comparison).
    analytic_modes, jsbsim_modes : Modes
        The modes of the 4-state (constant-density) models of both sides.
    analytic_modes_altitude, jsbsim_modes_altitude : Modes
        The modes of the altitude-coupled (5-state) longitudinal models with the lateral one.
    modes : tuple of ModeDifference
        The 4-state models compared mode by mode (:func:`compare_modes`).
    modes_altitude : tuple of ModeDifference
        The altitude-coupled models compared.
    elements : tuple of ElementDifference
        A and B compared element by element, matched by state and input names.
    method : str
        JSBSim's linearization method (:func:`rq4verify.nonlinear.linearize.linearize`).
    aircraft : AircraftData, optional
        The data file: what :meth:`element_causes` perturbs (None on a hand-made comparison).
    analytic_condition : FlightCondition, optional
        The condition in JSBSim's atmosphere the analytic model was linearized at.
    analytic_trim_point : TrimPoint, optional
        JSBSim's trimmed state as an analytic trim point.
    """

    condition: FlightCondition
    jsbsim_trim: object
    analytic_trim: object
    analytic_modes: Modes
    jsbsim_modes: Modes
    analytic_modes_altitude: Modes
    jsbsim_modes_altitude: Modes
    modes: tuple[ModeDifference, ...]
    modes_altitude: tuple[ModeDifference, ...]
    elements: tuple[ElementDifference, ...]
    method: str
    #: The aircraft, the condition (JSBSim's atmosphere) and the trim point the analytic model
    #: was linearized at: what :meth:`element_causes` perturbs (None on a hand-made comparison).
    aircraft: object = None
    analytic_condition: object = None
    analytic_trim_point: object = None

    def element_causes(self, n: int = 4, elements=None) -> list["ElementCause"]:
        """The worst elements (:meth:`worst_elements`) and the derivative behind each.

        For every derivative C of the data file, the analytic A and B are rebuilt at the same
        trim state with C moved by 0.1 %: the normalized sensitivity S = (C/a) da/dC of the
        element a. The derivative with the largest |S| is the one the element is built from
        (A[q,alpha] <- Cm_alpha); (ratio - 1)/S is the relative change of it that alone would
        explain the difference (JSBSim's C_m_alpha 10 % larger: ratio 1.1, S 1: +10 %).

        Parameters
        ----------
        n : int
            How many of the worst elements (those off by more than
            :data:`ELEMENT_CAUSE_MIN_REL`).
        elements : sequence of ElementDifference, optional
            These elements instead of the worst ones.

        Returns
        -------
        list of ElementCause
            Each element with its derivative, its sensitivity S [-] and the implied relative
            change [-]; empty without :attr:`aircraft`.
        """
        if self.aircraft is None:
            return []
        worst = list(elements) if elements is not None else [
            e for e in self.worst_elements(n) if abs(e.ratio - 1.0) > ELEMENT_CAUSE_MIN_REL]
        if not worst:
            return []
        at, cond, ac = self.analytic_trim_point, self.analytic_condition, self.aircraft

        def matrices(aircraft):
            tp = trim_point_at(aircraft, cond, at.alpha_rad, at.theta_rad, at.elevator_rad, at.thrust_N)
            lm = build_linear_model(aircraft, cond, trim=tp, throttle=True)   # B holds every input
            return {"longitudinal": lm.longitudinal, "lateral": lm.lateral}

        def value(sys_map, e):
            sys = sys_map[e.system]
            cols = short_names(sys.state_labels) if e.matrix == "A" else short_names(sys.input_labels)
            M = np.asarray(getattr(sys, e.matrix))
            return float(M[short_names(sys.state_labels).index(e.row), cols.index(e.column)])

        base = matrices(ac)
        best = {id(e): (None, 0.0) for e in worst}
        for key in ac.derivative_keys():
            c = ac.derivative_value(key)
            if c == 0.0:
                continue
            h = 1e-3
            moved = matrices(ac.with_derivatives({key: c * (1.0 + h)}))
            for e in worst:
                a0 = value(base, e)
                if a0 == 0.0:
                    continue
                sens = (value(moved, e) - a0) / (a0 * h)
                if abs(sens) > abs(best[id(e)][1]):
                    best[id(e)] = (key.rsplit(".", 1)[-1], sens)
        out = []
        for e in worst:
            name, sens = best[id(e)]
            implied = None if (name is None or e.ratio is None or sens == 0.0) else (e.ratio - 1.0) / sens
            out.append(ElementCause(e, name, sens if name else None, implied))
        return out

    def worst_elements(self, n: int = 8) -> list[ElementDifference]:
        """The elements with the largest abs(ratio - 1), among elements above 1e-9 in size.

        Parameters
        ----------
        n : int
            How many.

        Returns
        -------
        list of ElementDifference
            Worst first.
        """
        sized = [e for e in self.elements if e.ratio is not None and abs(e.analytic) > 1e-9]
        return sorted(sized, key=lambda e: abs(e.ratio - 1.0), reverse=True)[:n]

    def to_dict(self) -> dict:
        """The comparison as plain data (``linearize --json``).

        Returns
        -------
        dict
            Condition, method, both trims, both sides' modes and the mode and element
            comparisons.
        """
        return {
            "condition": self.condition.to_dict(),
            "method": self.method,
            "trim": {"jsbsim": self.jsbsim_trim.to_dict(), "analytic": self.analytic_trim.to_dict()},
            "analytic": {"modes": self.analytic_modes.to_dict(),
                         "modes_altitude_coupled": self.analytic_modes_altitude.to_dict()},
            "jsbsim": {"modes": self.jsbsim_modes.to_dict(),
                       "modes_altitude_coupled": self.jsbsim_modes_altitude.to_dict()},
            "comparison": {"modes": [m.to_dict() for m in self.modes],
                           "modes_altitude_coupled": [m.to_dict() for m in self.modes_altitude],
                           "elements": [e.to_dict() for e in self.elements]},
        }


def _quantity(modes: Modes, mode: str, quantity: str) -> float | None:
    m = getattr(modes, mode)
    return None if m is None else getattr(m, quantity)


def compare_modes(analytic: Modes, jsbsim: Modes, quantities=MODE_QUANTITY_PAIRS) -> tuple[ModeDifference, ...]:
    """Mode-by-mode relative differences (jsbsim / analytic - 1).

    Parameters
    ----------
    analytic, jsbsim : Modes
        The two sides' modes (:func:`rq4verify.linear.modes.identify_modes`).
    quantities : sequence of (str, str)
        ``(mode, quantity)`` pairs, the order of the result; default every one.

    Returns
    -------
    tuple of ModeDifference
        Both values and ``rel_diff`` [-], None where a side lacks the mode, a value is not
        finite or the analytic one is zero.
    """
    out = []
    for mode, q in quantities:
        a, j = _quantity(analytic, mode, q), _quantity(jsbsim, mode, q)
        if a is None or j is None or not (math.isfinite(a) and math.isfinite(j)) or a == 0.0:
            out.append(ModeDifference(mode, q, a, j, None))
            continue
        out.append(ModeDifference(mode, q, a, j, j / a - 1.0))
    return tuple(out)


def compare_elements(system: str, analytic, jsbsim) -> list[ElementDifference]:
    """A and B element by element, matched by state and input names."""
    out = []
    a_states, j_states = short_names(analytic.state_labels), short_names(jsbsim.state_labels)
    a_in, j_in = short_names(analytic.input_labels), short_names(jsbsim.input_labels)
    for mat, cols_a, cols_j in (("A", a_states, j_states), ("B", a_in, j_in)):
        Ma, Mj = np.asarray(getattr(analytic, mat)), np.asarray(getattr(jsbsim, mat))
        for r in a_states:
            for c in cols_a:
                va = float(Ma[a_states.index(r), cols_a.index(c)])
                vj = float(Mj[j_states.index(r), cols_j.index(c)])
                ratio = vj / va if abs(va) > 1e-12 else None
                out.append(ElementDifference(system, mat, r, c, va, vj, abs(vj - va), ratio))
    return out


def compare_linearization(aircraft: AircraftData, condition: FlightCondition, *,
                          method: str = "central_difference", root_dir=None,
                          match_atmosphere: bool = True, write: bool = True) -> LinearizationComparison:
    """Trim and linearize in JSBSim, build the analytic model there, compare.

    Parameters
    ----------
    aircraft : AircraftData
        The data file.
    condition : FlightCondition
        Where JSBSim is trimmed.
    method : str
        :func:`rq4verify.nonlinear.linearize.linearize` method.
    root_dir : path, optional
        JSBSim root directory (a temporary one if None).
    match_atmosphere : bool
        Build the analytic model with JSBSim's trim density and gravity
        (default) instead of the nominal ISA ones of ``condition``.
    write : bool
        Generate the JSBSim aircraft from the data file into ``root_dir``
        (default); False linearizes the aircraft XML already there.

    Returns
    -------
    LinearizationComparison
        Both sides linearized at JSBSim's trimmed state, compared mode by mode and element
        by element.
    """
    from rq4verify.nonlinear.linearize import linearize   # JSBSim side

    return compare_with_jsbsim(aircraft, condition,
                               linearize(aircraft, condition, root_dir=root_dir, method=method,
                                         write=write),
                               match_atmosphere)


def compare_with_jsbsim(aircraft: AircraftData, condition: FlightCondition, lin,
                        match_atmosphere: bool = True) -> LinearizationComparison:
    """Compare a JSBSim :class:`~rq4verify.nonlinear.linearize.Linearization` with the analytic model.

    The analytic model is linearized at JSBSim's trimmed state (and, with
    ``match_atmosphere``, with JSBSim's density and gravity); see
    :func:`compare_linearization`.
    """
    trim = lin.trim
    cond = condition
    if match_atmosphere:
        cond = FlightCondition.from_isa(condition.altitude_m, condition.speed_kt,
                                        density_kg_m3=trim.density_kg_m3, name=condition.name,
                                        gravity_mps2=trim.gravity_mps2)
    # linearize the analytic model at JSBSim's trimmed state itself: FGTrim stops at
    # |w'| < 1e-3 ft/s^2, i.e. alpha up to ~1e-6 rad from the exact equilibrium, which
    # moves a near-neutral spiral root by ~5e-8 1/s (7 % of tau at 7000 m, 360 kt)
    analytic_trim = trim_analytic(aircraft, cond)
    at = trim_point_at(aircraft, cond, trim.alpha_rad, trim.theta_rad, trim.elevator_rad, trim.thrust_N)
    lm = build_linear_model(aircraft, cond, trim=at)
    lm_h = build_linear_model(aircraft, cond, altitude_coupled=True, trim=at)
    j_modes = identify_modes(lin.longitudinal, lin.lateral)
    j_modes_h = identify_modes(lin.longitudinal_altitude, lin.lateral)
    elements = (compare_elements("longitudinal", lm.longitudinal, lin.longitudinal)
                + compare_elements("lateral", lm.lateral, lin.lateral))
    if getattr(lin, "longitudinal_throttle", None) is not None:
        # the throttle input (issue 26): B's throttle column, thrust per throttle of the thrust law
        thr = build_linear_model(aircraft, cond, trim=at, throttle=True).longitudinal
        elements += [e for e in compare_elements("longitudinal", thr, lin.longitudinal_throttle)
                     if e.matrix == "B" and e.column == "throttle"]
    return LinearizationComparison(
        condition=condition, jsbsim_trim=trim, analytic_trim=analytic_trim,
        analytic_modes=lm.modes, jsbsim_modes=j_modes,
        analytic_modes_altitude=lm_h.modes, jsbsim_modes_altitude=j_modes_h,
        modes=compare_modes(lm.modes, j_modes), modes_altitude=compare_modes(lm_h.modes, j_modes_h),
        elements=tuple(elements), method=lin.method, aircraft=aircraft, analytic_condition=cond,
        analytic_trim_point=at)
