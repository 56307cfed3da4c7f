"""A fixed-gain SAS across the flight envelope: where does it stop meeting its targets?

The SAS is designed once (:func:`rq4verify.linear.sas_design.design_sas` at a design
condition) and its gains, washout and actuators are held fixed; at every point of a
sweep's grid the analytic model is trimmed there and closed with that same SAS, and the
closed loop is judged against the design's targets and MIL-F-8785C
(:func:`rq4verify.linear.sas_design.target_checks`,
:func:`rq4verify.linear.sas_design.closed_loop_flying_qualities`). JSBSim's side of the
closed loop is the open-loop linearization the sweep already checks at every point closed
with an FCS that adds no approximation (verified at the design point by ``rq4-verify sas``),
so the columns are the analytic closed loop's. Nothing is stored in the points: the columns
are computed when the table is made (milliseconds per point).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from rq4verify.linear.errors import Rq4VerifyError, TrimError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.sas import closed_loop_model
from rq4verify.linear.sas_design import (SasDesignResult, closed_loop_flying_qualities, design_sas,
                                         target_checks)

__all__ = ["FixedGainPoint", "FixedGainSweep", "fixed_gain_sweep", "COLUMNS"]

#: Columns added to the sweep table (prefix ``sas_``).
COLUMNS = ("sas_targets_met", "sas_failed_targets", "sas_dutch_roll_wn_rad_s", "sas_dutch_roll_zeta",
           "sas_dutch_roll_zeta_wn_rad_s", "sas_short_period_wn_rad_s", "sas_short_period_zeta",
           "sas_roll_tau_s", "sas_spiral_tau_s", "sas_dutch_roll_level", "sas_short_period_level",
           "sas_roll_level")


@dataclass(frozen=True)
class FixedGainPoint:
    """The fixed-gain closed loop at one grid point (None values: no trim there)."""

    altitude_m: float
    speed_kt: float
    targets_met: bool | None
    failed_targets: str
    dutch_roll_wn_rad_s: float | None = None
    dutch_roll_zeta: float | None = None
    short_period_wn_rad_s: float | None = None
    short_period_zeta: float | None = None
    roll_tau_s: float | None = None
    spiral_tau_s: float | None = None
    dutch_roll_level: int | None = None
    short_period_level: int | None = None
    roll_level: int | None = None

    def row(self) -> dict:
        zwn = (None if self.dutch_roll_zeta is None or self.dutch_roll_wn_rad_s is None
               else self.dutch_roll_zeta * self.dutch_roll_wn_rad_s)
        return {"altitude_m": self.altitude_m, "speed_kt": self.speed_kt,
                "sas_targets_met": self.targets_met, "sas_failed_targets": self.failed_targets,
                "sas_dutch_roll_wn_rad_s": self.dutch_roll_wn_rad_s, "sas_dutch_roll_zeta": self.dutch_roll_zeta,
                "sas_dutch_roll_zeta_wn_rad_s": zwn, "sas_short_period_wn_rad_s": self.short_period_wn_rad_s,
                "sas_short_period_zeta": self.short_period_zeta, "sas_roll_tau_s": self.roll_tau_s,
                "sas_spiral_tau_s": self.spiral_tau_s, "sas_dutch_roll_level": self.dutch_roll_level,
                "sas_short_period_level": self.short_period_level, "sas_roll_level": self.roll_level}

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class FixedGainSweep:
    """The design and its closed loop at every grid point (altitude-major, as the sweep)."""

    design: SasDesignResult
    design_condition: FlightCondition
    category: str
    points: tuple

    def columns(self) -> pd.DataFrame:
        df = pd.DataFrame([p.row() for p in self.points])
        for c in ("sas_dutch_roll_level", "sas_short_period_level", "sas_roll_level"):
            df[c] = df[c].astype("Int64")
        for c in COLUMNS:
            if c not in ("sas_targets_met", "sas_failed_targets") and not c.endswith("_level"):
                df[c] = df[c].astype(float)
        df["sas_targets_met"] = df["sas_targets_met"].astype("boolean")
        return df

    def merge(self, table: pd.DataFrame) -> pd.DataFrame:
        """``table`` (the sweep table) with the ``sas_*`` columns, row by row."""
        cols = self.columns()
        if len(cols) != len(table) or not (np.allclose(cols["altitude_m"], table["altitude_m"])
                                           and np.allclose(cols["speed_kt"], table["speed_kt"])):
            raise ValueError("the fixed-gain SAS rows do not match the sweep's grid")
        out = table.copy()
        for c in COLUMNS:
            out[c] = cols[c].array
        return out

    def met_map(self, n_altitudes: int, n_speeds: int) -> np.ndarray:
        """[altitude, speed]: 1 targets met, 0 not met, NaN no trim."""
        m = np.full((n_altitudes, n_speeds), np.nan)
        for k, p in enumerate(self.points):
            if p.targets_met is not None:
                m[k // n_speeds, k % n_speeds] = 1.0 if p.targets_met else 0.0
        return m

    def summary(self) -> dict:
        met = [p.targets_met for p in self.points if p.targets_met is not None]
        c = self.design_condition
        return {"design_condition": {"name": c.name, "altitude_m": c.altitude_m, "speed_kt": c.speed_kt},
                "loops": {lp.name: lp.to_dict() for lp in self.design.design.loops},
                "actuator_time_constant_s": self.design.design.actuator_time_constant_s,
                "frame_delay_s": self.design.design.frame_delay_s,
                "category": self.category, "targets": self.design.targets.to_dict(),
                "points_trimmed": len(met), "points_meeting_targets": int(sum(met))}

    def to_dict(self) -> dict:
        return {**self.summary(), "points": [p.to_dict() for p in self.points]}


def _fin(x):
    return None if x is None or not math.isfinite(x) else float(x)


def _point(aircraft, design: SasDesignResult, h: float, v: float, category: str) -> FixedGainPoint:
    try:
        lm = build_linear_model(aircraft, FlightCondition.from_isa(h, v))
    except (TrimError, Rq4VerifyError) as exc:
        return FixedGainPoint(h, v, None, f"no analytic trim: {exc}")
    cl = closed_loop_model(lm.longitudinal, lm.lateral, design.design, aircraft, lm.trim)
    checks = target_checks(cl, design.targets, category, design.aircraft_class)
    failed = [f"{c.loop}:{c.quantity} {c.kind} {c.bound:.3g}" for c in checks if not c.met]
    fq = closed_loop_flying_qualities(cl, category, design.aircraft_class)
    m = cl.modes

    def osc(mode, q):
        return None if mode is None or mode.wn_rad_s is None else _fin(getattr(mode, q))

    def real(mode):
        return None if mode is None or mode.wn_rad_s is not None else _fin(mode.tau_s)

    return FixedGainPoint(h, v, not failed, "; ".join(failed),
                          dutch_roll_wn_rad_s=osc(m.dutch_roll, "wn_rad_s"),
                          dutch_roll_zeta=osc(m.dutch_roll, "zeta"),
                          short_period_wn_rad_s=osc(m.short_period, "wn_rad_s"),
                          short_period_zeta=osc(m.short_period, "zeta"),
                          roll_tau_s=real(m.roll), spiral_tau_s=real(m.spiral),
                          dutch_roll_level=fq.mode("dutch_roll").level,
                          short_period_level=fq.mode("short_period").level,
                          roll_level=fq.mode("roll").level)


def fixed_gain_sweep(aircraft, altitudes_m, speeds_kt, design_condition: FlightCondition,
                     loops=("yaw", "pitch"), category: str = "B", frame_delay_s: float = 0.0) -> FixedGainSweep:
    """Design at ``design_condition``, then close the same SAS at every grid point (altitude-major)."""
    design = design_sas(build_linear_model(aircraft, design_condition), loops, category=category,
                        frame_delay_s=frame_delay_s)
    pts = tuple(_point(aircraft, design, float(h), float(v), design.category)
                for h in altitudes_m for v in speeds_kt)
    return FixedGainSweep(design=design, design_condition=design_condition, category=design.category,
                          points=pts)
