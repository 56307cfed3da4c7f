"""The verdict rules of the seed-report comparison and the model they are computed with.

A recomputed value is a ``match`` when it is within half a unit of the last
printed digit (:func:`rq4verify.compare.reference.tables.printed_tolerance`) or
within ``[seed_report] value_rel`` of ``tolerances.toml``; an ``erratum`` when the
report is wrong and the note gives the verified explanation; a ``mismatch``
otherwise (the note records the investigation).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property

import control as ct

from rq4verify.linear.model import build_linear_model, reference_model
from rq4verify.linear.responses import response_metrics

from ..constants import REPORT_RAMP_TIME_S
from ..verdicts.tolerances import default_tolerances
from .tables import SeedEntry, load_seed_tables

__all__ = ["VERDICTS", "FUNCTIONS", "SeedCheck", "SeedContext", "verdict", "close", "close_printed",
           "fmt", "sci", "printed_cell", "evalfr_db"]

VERDICTS = ("match", "erratum", "mismatch")

FUNCTIONS = {"u/elevator": ("u", "elevator"), "alpha/elevator": ("alpha", "elevator"),
              "theta/elevator": ("theta", "elevator"), "q/elevator": ("q", "elevator"),
              "p/aileron": ("p", "aileron"), "r/aileron": ("r", "aileron"),
              "beta/rudder": ("beta", "rudder"), "r/rudder": ("r", "rudder")}


@dataclass(frozen=True)
class SeedCheck:
    """One report value against ours.

    Attributes
    ----------
    table, quantity : str
        Report table ("4.1") and the entry's machine key.
    seed_value : str
        The value as printed.
    value : float or None
        Ours, in ``unit`` (for an erratum: our value of the quantity the table claims).
    unit : str
    verdict : str
        ``match``, ``erratum`` or ``mismatch``.
    note : str
    """

    table: str
    quantity: str
    seed_value: str
    value: float | None
    unit: str
    verdict: str
    note: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def fmt(x: float, sig: int = 4) -> str:
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return f"{x:.{sig}g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def sci(x: float, sig: int) -> str:
    """``x`` in the report's scientific notation with ``sig`` significant digits ("3.96e-4")."""
    return f"{x:.{sig - 1}e}".replace("e-0", "e-").replace("e+0", "e").replace("e+", "e")


def close(ours: float, e: SeedEntry) -> bool:
    """Within half a unit of the last printed digit, or within ``[seed_report] value_rel`` (0.5 %).

    The relative margin exists because the report's own numerics differ from
    ours in the fourth or fifth digit (see ``tolerances.toml``).
    """
    rel = default_tolerances().seed_report.value_rel
    return close_printed(ours, e) or abs(ours - e.value) <= rel * abs(e.value)


def close_printed(ours: float, e: SeedEntry) -> bool:
    return abs(ours - e.value) <= e.tolerance * (1 + 1e-9)


def printed_cell(table: str, quantity: str, function: str | None = None) -> str:
    """The report's printed cell (as printed) of ``table`` / ``quantity`` (and ``function``)."""
    return next(e.printed for e in load_seed_tables() if e.table == table and e.quantity == quantity
                and (function is None or e.function == function))


def evalfr_db(tf: ct.TransferFunction, s: complex) -> float:
    return float(20.0 * math.log10(abs(tf(s))))


class SeedContext:
    """Our model at the seed condition and everything derived from it (cached)."""

    def __init__(self, aircraft, condition, model: str):
        self.aircraft = aircraft
        self.condition = condition
        builder = reference_model if model == "reference" else build_linear_model
        self.lm = builder(aircraft, condition)
        self.modes = self.lm.modes
        self._tf, self._fac, self._met = {}, {}, {}

    def tf(self, function: str) -> ct.TransferFunction:
        if function not in self._tf:
            self._tf[function] = self.lm.transfer_function(*FUNCTIONS[function], units="report")
        return self._tf[function]

    def factored(self, function: str):
        if function not in self._fac:
            self._fac[function] = self.lm.factored(*FUNCTIONS[function])
        return self._fac[function]

    def metrics(self, function: str, kind: str):
        key = (function, kind)
        if key not in self._met:
            self._met[key] = response_metrics(self.tf(function), kind=kind, ramp_time_s=REPORT_RAMP_TIME_S)
        return self._met[key]

    @cached_property
    def lateral_tau_R_s(self) -> float:
        return self.modes.roll.tau_s

    @cached_property
    def lateral_tau_S_s(self) -> float:
        return self.modes.spiral.tau_s


def verdict(e: SeedEntry, ours: float, note: str = "", explain_fail: str | None = None) -> SeedCheck:
    if close_printed(ours, e):
        return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "match", note)
    if close(ours, e):
        rel = 100 * abs(ours - e.value) / abs(e.value)
        return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "match",
                         f"within {100 * default_tolerances().seed_report.value_rel:g} % ({rel:.2f} %), "
                         f"not to the last printed digit (ours "
                         f"{fmt(ours, 5)}){'; ' + note if note else ''}")
    text = f"ours {fmt(ours, 5)} vs printed {e.printed} (tolerance +-{fmt(e.tolerance, 2)})"
    if explain_fail:
        return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "erratum",
                         f"ERRATUM: {explain_fail}")
    return SeedCheck(e.table, e.quantity, e.printed, ours, e.unit, "mismatch",
                     f"{text}{'; ' + note if note else ''}")
