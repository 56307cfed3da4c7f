"""The report's step and ramp tables (4.4-4.19, 5.3-5.16) against 1 deg JSBSim runs at the seed condition.

The report's printed characteristic values (peak, peak time, steady value,
overshoot, settling time) of its unit steps and 10 s ramps, judged against the
same inputs flown nonlinearly (JSBSim) at the seed condition: ``reproduced``
within ``[seed_tables]`` of ``tolerances.toml`` (relative, plus half a unit of
the last printed digit: :func:`rq4verify.compare.reference.tables.printed_tolerance`),
``differs`` (and why), or ``unreachable`` (the quantity does not exist in a
small-perturbation nonlinear run, and why).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rq4verify.linear.model import LinearModel
from rq4verify.linear.signals import SUBSYSTEM_OF_SURFACE, SURFACES, InputSignal, column_of

from ..constants import REPORT_RAMP_TIME_S
from ..time.metrics import SETTLING_BAND
from ..time.simulation import model_at_trim, steady_value
from ..time.windows import input_window
from ..verdicts.tolerances import Tolerances
from .tables import seed_entries

__all__ = ["SeedReproduction", "seed_table_reproduction"]


@dataclass(frozen=True)
class SeedReproduction:
    """One step/ramp cell of the report's Tables 4.4-4.19, 5.3-5.16 against the nonlinear run.

    ``verdict``: ``reproduced`` (within ``[seed_tables]`` tolerances), ``differs``
    (within reach but outside them; ``reason`` says by how much and why) or
    ``unreachable`` (the quantity does not exist in a small-perturbation
    nonlinear run; ``reason`` says why). ``nonlinear`` is in the printed unit.
    """

    table: str
    function: str
    kind: str
    quantity: str
    printed: float
    nonlinear: float | None
    verdict: str
    reason: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def seed_table_reproduction(sim, model: LinearModel, tol: Tolerances) -> tuple[SeedReproduction, ...]:
    """Fly the report's 1 deg steps and 10 s ramps at the seed condition and judge every cell.

    ``model`` is the linear model at JSBSim's seed trim (altitude-coupled, for
    the windows and the explanations); ``sim`` a trimmed
    :class:`~rq4verify.nonlinear.runner.Simulator` at the seed condition.
    """
    entries = seed_entries("step", "ramp")
    st = tol.seed_steps
    tv, tr, ta = st.value_rel, st.time_rel, st.time_abs_s
    model4 = model_at_trim(sim.aircraft, sim.condition, sim.trim.density_kg_m3, sim.trim.gravity_mps2)
    h_drop_m = abs(steady_value(model.longitudinal, "h", "elevator", math.radians(1.0)) or math.nan)
    runs, windows = {}, {}
    for surf in SURFACES:
        for kind in ("step", "ramp"):
            inp = InputSignal.from_degrees(surf, kind, 1.0, ramp_time_s=REPORT_RAMP_TIME_S)
            w = input_window(model, inp, tol.nrmse("one_degree", "phi_deg"), tol, sim.dt_s, 120.0,
                             hold=sim.integrators.input_hold)
            runs[(surf, kind)] = sim.run([inp], max(w.end_s, 1.0), 120.0).history
            windows[(surf, kind)] = w
    spiral = model.modes.spiral
    tau_h = model.modes.height.tau_s
    out = []
    for e in entries:
        out_name, surf = e.function.split("/")
        col = column_of(out_name)
        h, w = runs[(surf, e.kind)], windows[(surf, e.kind)]
        printed = e.value
        q = e.quantity
        t = h["t_s"].to_numpy()
        y = h[col].to_numpy()
        inside = t <= w.end_s + 1e-9
        lateral = SUBSYSTEM_OF_SURFACE[surf] == "lateral"
        key = dict(table=e.table, function=e.function, kind=e.kind, quantity=q, printed=printed)
        if q in ("peak", "t_peak_s"):
            peak_entry = next(x for x in entries if x.table == e.table and x.quantity == "peak")
            t_entry = next((x for x in entries if x.table == e.table and x.quantity == "t_peak_s"), None)
            t_printed = t_entry.value if t_entry else None
            if t_printed is not None and t_printed > w.end_s:
                why = (f"printed t_p = {t_printed:g} s is past the small-perturbation window "
                       f"({w.end_s:.1f} s: {w.detail})")
                if lateral:
                    why += f"; near-neutral spiral (tau {spiral.tau_s:.3g} s) keeps rolling"
                out.append(SeedReproduction(**key, nonlinear=None, verdict="unreachable", reason=why))
                continue
            sense = math.copysign(1.0, peak_entry.value)
            i = int(np.argmax(sense * y[inside]))
            val = float(y[i]) if q == "peak" else float(t[i])
            lim = (tv * abs(printed) + e.tolerance if q == "peak"
                   else tr * abs(printed) + ta)
            err = val - printed
            ok = abs(err) <= lim
            out.append(SeedReproduction(
                **key, nonlinear=val, verdict="reproduced" if ok else "differs",
                reason=(f"nonlinear {val:.4g} vs printed {printed:g} (error {err:+.3g}, allowed "
                        f"{lim:.3g})" + ("" if ok else _seed_why(e, model4, model)))))
            continue
        if q == "steady" and printed == 0.0 and not lateral:
            last = t >= w.end_s - model.modes.phugoid.period_s
            pk = float(np.max(np.abs(y[inside])))
            val = float(np.mean(y[last & inside]))
            ok = abs(val) <= SETTLING_BAND * pk
            out.append(SeedReproduction(**key, nonlinear=val, verdict="reproduced" if ok else "differs",
                                        reason=f"mean over the last phugoid period of the window "
                                               f"{val:.3g} (2 % of the peak {pk:.3g} allowed)"))
            continue
        if lateral:
            why = (f"spiral tau {spiral.tau_s:.3g} s: the steady state (static gain "
                   f"10^3-10^5 per deg) takes ~10^5 s and lies at bank/sideslip far beyond "
                   f"small perturbations; a 1 deg input leaves the window at {w.end_s:.1f} s")
        else:
            why = (f"4-state (constant-density) steady state; the nonlinear aircraft descends into "
                   f"denser air and drifts on along the height mode (tau {tau_h:.0f} s) to the "
                   f"altitude-coupled steady state, {h_drop_m:.0f} m lower for 1 deg: neither the printed "
                   f"{q} nor the overshoot defined on it exists in the run")
        out.append(SeedReproduction(**key, nonlinear=None, verdict="unreachable", reason=why))
    return tuple(out)


def _seed_why(e, model4: LinearModel, model_h: LinearModel) -> str:
    """Why a peak cell differs: the 4-state phugoid (elevator) or the report's coarse grid (lateral)."""
    if e.function.split("/")[1] == "elevator" and e.quantity in ("peak", "t_peak_s"):
        return (f"; cause: the report's constant-density model, phugoid omega "
                f"{model4.modes.phugoid.wn_rad_s:.4f} vs {model_h.modes.phugoid.wn_rad_s:.4f} rad/s "
                f"with the density gradient (the altitude-coupled model reproduces the run)")
    return "; the report reads its lateral peaks off a coarse time grid (seed-findings.md)"
