"""The main job's time- and frequency-domain stages, as checks for the report.

Each stage returns a :class:`StageResult` (checks, histories, figures, notes);
the computations live in :mod:`compare.timeseries`, :mod:`compare.modefit` and
the frequency modules, the tolerances in ``compare/data/tolerances.toml``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .checks import Check

#: Surfaces and input kinds flown by the main job.
SURFACES = ("elevator", "aileron", "rudder")
KINDS = ("step", "ramp")


@dataclass(frozen=True, eq=False)
class StageResult:
    """What a stage adds to the report."""

    checks: tuple = ()
    histories: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    notes: tuple = ()


def time_domain_stage(aircraft, condition, jsb_dir, amplitude_deg: float = 0.1) -> StageResult:
    """Steps and ramps on every surface vs the linear model at JSBSim's trim, and mode fits.

    Longitudinal channels are checked against the altitude-coupled model (the
    constant-density 4-state model cannot follow the phugoid of a run through
    a density gradient: its NRMSE is reported in the notes, not checked);
    lateral channels against the lateral model. Tolerances per amplitude class
    from ``tolerances.toml``.
    """
    from nonlinear.runner import InputSignal, Simulator

    from .commands.steps import plot_comparison
    from .modefit import identify_modes_nonlinear
    from .timeseries import (REPORT_RAMP_TIME_S, Tolerances, compare_run, lateral_duration_s,
                             longitudinal_window, model_at_trim)

    tol = Tolerances.load()
    sim = Simulator(aircraft, condition, root_dir=jsb_dir)
    tr = sim.trim
    model_h = model_at_trim(aircraft, condition, tr.density_kg_m3, tr.gravity_mps2, True)
    model_4 = model_at_trim(aircraft, condition, tr.density_kg_m3, tr.gravity_mps2, False)
    checks, histories, figures, notes = [], {}, {}, []
    for surf in SURFACES:
        for kind in KINDS:
            inp = InputSignal.from_degrees(surf, kind, amplitude_deg, ramp_time_s=REPORT_RAMP_TIME_S)
            lon = surf == "elevator"
            duration = longitudinal_window(model_h, tol).end_s if lon else lateral_duration_s(model_4, tol)
            run = sim.run([inp], duration, 20.0)
            cmp = compare_run(run.history, sim.dt_s, [inp], model_h if lon else model_4,
                              "altitude-coupled" if lon else "lateral", tol, condition.name)
            key = f"{surf}_{kind}"
            histories[key] = cmp.nonlinear.merge(cmp.linear, on="t_s", suffixes=("", "_linear"))
            figures[f"time_{key}"] = plot_comparison(cmp)
            for c in cmp.channels:
                if c.tolerance is None:
                    continue
                checks.append(Check(
                    name=f"time.{key}.{c.channel}.nrmse", stage="time_domain", value=100 * c.nrmse,
                    tolerance=100 * c.tolerance, unit="%", passed=bool(c.ok),
                    note=f"{amplitude_deg:g} deg {kind}; RMS error / peak-to-peak of the linear "
                         f"({cmp.model_label}) response over {c.window.start_s:.0f}-{c.window.end_s:.0f} s "
                         f"({c.window.limited_by})"))
            if lon:
                c4 = compare_run(run.history, sim.dt_s, [inp], model_4, "4-state", tol, condition.name)
                worst = max(c4.channels, key=lambda c: c.nrmse)
                notes.append(f"{surf} {kind}: the constant-density 4-state model misses the phugoid "
                             f"of the run (worst {worst.channel} NRMSE {100 * worst.nrmse:.1f} %): "
                             f"JSBSim flies through the density gradient; the altitude-coupled "
                             f"model is the one checked")
    matches = identify_modes_nonlinear(aircraft, condition, model_h, tol, amplitude_deg=amplitude_deg)
    om_tol, z_tol = tol.get("modes", "omega_rel"), tol.get("modes", "zeta_abs")
    tau_tol = tol.get("modes", "roll_tau_rel")
    for name, m in matches.items():
        why = (f"ERA fit of the free response after the {m.experiment}, JSBSim dt {m.dt_s:.5f} s, "
               f"vs the linear eigenvalue")
        if m.omega_error_rel is not None:
            checks.append(Check(f"identified.{name}.wn_rad_s", "time_domain",
                                100 * abs(m.omega_error_rel), 100 * om_tol, "%",
                                abs(m.omega_error_rel) <= om_tol, m.linear.wn_rad_s,
                                m.identified.wn_rad_s, why))
            checks.append(Check(f"identified.{name}.zeta", "time_domain", abs(m.zeta_error), z_tol, "-",
                                abs(m.zeta_error) <= z_tol, m.linear.zeta, m.identified.zeta, why))
        elif m.tau_error_rel is not None:
            checks.append(Check(f"identified.{name}.tau_s", "time_domain", 100 * abs(m.tau_error_rel),
                                100 * tau_tol, "%", abs(m.tau_error_rel) <= tau_tol, m.linear.tau_s,
                                m.identified.tau_s, why))
    if not math.isclose(amplitude_deg, 0.1):
        notes.append(f"time-domain checks use the {amplitude_deg:g} deg tolerance class of tolerances.toml")
    return StageResult(tuple(checks), histories, figures, tuple(notes))


def frequency_stage(aircraft, condition, jsb_dir) -> StageResult | None:
    """Frequency sweeps and Bode fits (see the frequency-validation modules)."""
    try:
        from . import bode_validation
    except ImportError:
        return None
    fn = getattr(bode_validation, "pipeline_stage", None)
    return None if fn is None else fn(aircraft, condition, jsb_dir)
