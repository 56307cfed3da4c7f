"""The seed report's step tables (4.4, 4.9, 4.14, 4.18, 5.3, 5.7, 5.11, 5.15) measured the way the
runs are: python-control's :func:`control.step_info` (MATLAB ``stepinfo``).

The report's unit-step responses of our model at the seed condition (:class:`SeedContext`'s
transfer functions in the report's units), evaluated exactly (:func:`response_at`) on a grid of
1 ms to 60 s and geometric beyond, to ten slowest time constants; ``step_info``'s final value
is the static gain. Each printed cell is set beside ``step_info``'s number and beside the exact
recomputation of :func:`rq4verify.compare.reference.seed.seed_checks` with its verdict, so the
two step-metric definitions are compared on the report's own numbers:

* ``peak`` <-> ``Peak`` (largest |y|, compared with |printed|), ``t_peak_s`` <-> ``PeakTime``,
  ``Mp_pct`` <-> ``Overshoot``, ``t_settle_s`` <-> ``SettlingTime`` (2 %), ``steady`` <->
  ``SteadyStateValue``.
* ``agrees``: within the report's printed precision or ``[seed_report] value_rel``
  (:func:`rq4verify.compare.reference.verdicts.close`), the rule of the seed checks.

Where they differ the definitions differ (the report's "peak" of a non-minimum-phase response
is its initial opposite extreme; ``step_info``'s is the largest |y|) or the report read a coarse
grid (the seed checks' errata): ``note`` says which.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rq4verify.linear.aircraft_data import default_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.responses import default_final_time_s

from ..verdicts.tolerances import Tolerances, default_tolerances
from .responses import check_response, response_at
from .tables import load_seed_tables
from .verdicts import SeedContext, close, fmt

__all__ = ["SeedStepInfo", "seed_step_info"]

#: The printed quantity -> the key of control.step_info.
_STEP_INFO_KEY = {"peak": "Peak", "t_peak_s": "PeakTime", "Mp_pct": "Overshoot",
                  "t_settle_s": "SettlingTime", "steady": "SteadyStateValue"}


@dataclass(frozen=True)
class SeedStepInfo:
    """One printed cell of a seed step table against ``step_info`` and the exact recomputation.

    Attributes
    ----------
    table, function, quantity, printed, unit : str
        The cell (``printed`` as printed, ``unit`` its unit).
    step_info : float or None
        ``control.step_info``'s value of the quantity, in ``unit``.
    exact : float or None
        The seed check's value (:func:`~rq4verify.compare.reference.seed.seed_checks`).
    exact_verdict : str
        Its verdict: ``match``, ``erratum`` or ``mismatch``.
    agrees : bool
        ``step_info`` reproduces the printed value (the seed checks' rule).
    note : str
    """

    table: str
    function: str
    quantity: str
    printed: str
    unit: str
    step_info: float | None
    exact: float | None
    exact_verdict: str
    agrees: bool
    note: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _grid(tf) -> np.ndarray:
    t_end = default_final_time_s(tf)
    fine = np.linspace(0.0, min(60.0, t_end), 60_001)
    return fine if t_end <= 60.0 else np.concatenate([fine, np.geomspace(60.0, t_end, 20_001)[1:]])


def seed_step_info(aircraft=None, condition: FlightCondition | None = None, model: str = "reference", *,
                   tolerances: Tolerances | None = None) -> tuple[SeedStepInfo, ...]:
    """Every printed cell of the seed's step tables against ``control.step_info`` (module docstring).

    Parameters as :func:`rq4verify.compare.reference.seed.seed_checks`.
    """
    import control as ct   # imported when used: python-control is slow to import

    aircraft = aircraft or default_aircraft()
    condition = condition or FlightCondition.named(aircraft, "seed")
    ctx = SeedContext(aircraft, condition, model, tolerances or default_tolerances())
    entries = load_seed_tables()
    infos, out = {}, []
    for e in entries:
        if not (e.given and e.kind == "step"):
            continue
        if e.function not in infos:
            tf = ctx.tf(e.function)
            t = _grid(tf)
            steady = ctx.metrics(e.function, "step").steady
            infos[e.function] = ct.step_info(response_at(tf, t, "step"), T=t, yfinal=steady)
        info = infos[e.function]
        ours = float(info[_STEP_INFO_KEY[e.quantity]])
        exact = check_response(ctx, e, entries)
        compared = abs(ours) if e.quantity == "peak" else ours
        target = dataclasses.replace(e, printed=e.printed.replace("-", "")) if e.quantity == "peak" else e
        agrees = bool(np.isfinite(ours) and close(ctx, compared, target))
        note = f"step_info {fmt(ours, 5)} {e.unit}, exact {fmt(exact.value, 5)} ({exact.verdict})"
        if e.quantity == "peak" and exact.value is not None and abs(abs(exact.value) - ours) > target.tolerance:
            note += ("; step_info's Peak is the largest |y|, the report's peak of this response is "
                     "not (" + (exact.note.split(":")[0] if exact.note else "see rq4-verify seed") + ")")
        out.append(SeedStepInfo(e.table, e.function, e.quantity, e.printed, e.unit, ours, exact.value,
                                exact.verdict, agrees, note))
    return tuple(out)
