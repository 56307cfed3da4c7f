"""The main job's stages as checks: trim, linearization, time domain, frequency domain.

Each check function turns a comparison into :class:`~rq4verify.compare.verdicts.checks.Check`
objects with the tolerances of ``compare/data/tolerances.toml``; the two flying
stages return a :class:`StageResult` (checks, histories, notes and the data the
report draws: the checked time comparisons and the Bode curves). The
computations live in :mod:`rq4verify.compare.time`,
:mod:`rq4verify.compare.frequency` and :mod:`rq4verify.compare.linearization`;
nothing here draws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS

from .checks import Check, absolute_check, not_judged_check, relative_check
from .tolerances import Tolerances, default_tolerances

__all__ = ["StageResult", "mode_checks", "nrmse_checks", "trim_checks", "time_domain_records", "time_domain_stage",
           "frequency_records", "frequency_stage", "BIAS_MODES"]


@dataclass(frozen=True, eq=False)
class StageResult:
    """What a stage adds to the main job's result.

    Attributes
    ----------
    checks : tuple of Check
    histories : dict
        ``{name: DataFrame}`` written as CSV by the report.
    notes : tuple of str
    comparisons : tuple of RunComparison
        The checked time-domain comparisons (one figure each in the report).
    bode_curves : dict
        ``{channel key: BodeCurves}`` (a Bode and a Nichols figure each).
    identified_modes : dict
        ``{mode: ModeMatch}`` of the modes identified in JSBSim runs
        (:func:`rq4verify.compare.time.modefit.identify_modes_nonlinear`).
    """

    checks: tuple = ()
    histories: dict = field(default_factory=dict)
    notes: tuple = ()
    comparisons: tuple = ()
    bode_curves: dict = field(default_factory=dict)
    identified_modes: dict = field(default_factory=dict)


def mode_checks(analytic, jsbsim, stage: str = "linearization", label: str = "") -> list[Check]:
    """Mode-by-mode relative checks of two :class:`rq4verify.linear.modes.Modes`.

    Uses :func:`rq4verify.compare.linearization.compare_modes` and its tolerances
    (``[linearization] mode_rtol`` of ``tolerances.toml``).
    """
    from ..linearization import compare_modes

    checks = []
    note = "JSBSim linearization vs analytic model at the same trim"
    for d in compare_modes(analytic, jsbsim):
        name = f"modes{label}.{d.mode}.{d.quantity}"
        if d.analytic is None and d.jsbsim is None:
            checks.append(not_judged_check(
                name, stage, "%", f"neither model has a {d.mode.replace('_', ' ')} mode with a "
                f"{d.quantity} at this condition (its roots are of another kind): nothing to compare",
                tolerance=d.rtol * 100.0, note=note))
            continue
        value = None if d.rel_diff is None else abs(d.rel_diff) * 100.0
        checks.append(Check(name=name, stage=stage, value=value,
                            tolerance=d.rtol * 100.0, unit="%", passed=bool(d.ok),
                            reference=d.analytic, measured=d.jsbsim, note=note))
    return checks


def trim_checks(analytic_trim, jsbsim_trim, stage: str = "trim",
                tol: Tolerances | None = None) -> list[Check]:
    """JSBSim's FGTrim against the analytic level trim: alpha, elevator [deg], thrust [%] (``[trim]``)."""
    a, j = analytic_trim, jsbsim_trim
    t = (tol or default_tolerances()).trim
    note = "JSBSim FGTrim vs analytic level trim"
    return [
        absolute_check("trim.alpha_deg", stage, j.alpha_deg, a.alpha_deg, t.angle_deg, "deg", note),
        absolute_check("trim.elevator_deg", stage, j.elevator_deg, a.elevator_deg, t.angle_deg,
                       "deg", note),
        relative_check("trim.thrust_N", stage, j.thrust_N, a.thrust_N, t.thrust_pct, note),
    ]


def _identified_mode_checks(matches: dict, tol: Tolerances) -> list[Check]:
    """Checks of the ERA-identified modes against the linear eigenvalues (``[modes]``)."""
    ti = tol.identification
    om_tol, z_tol, tau_tol = ti.omega_rel, ti.zeta_abs, ti.roll_tau_rel
    checks = []
    for name, m in matches.items():
        why = (f"ERA fit of the free response after the {m.experiment}; JSBSim dt {m.dt_s:.5f} s; "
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
    return checks


#: Modes whose identified bias under JSBSim's default integrators is checked against the
#: prediction: the fast ones, where Euler's error shows (the slow ones move by < 1e-4).
BIAS_MODES = ("short_period", "roll")


def time_domain_records(aircraft, condition, design, trim,
                        amplitude_deg: float | None = None, tol: Tolerances | None = None) -> list:
    """The time-domain stage's records: steps and ramps, the four identification experiments
    (design step and integrators) and the default-integrator bias experiments (JSBSim's
    defaults at its default 1/120 s)."""
    from ..time.modefit import EXPERIMENTS, mode_record
    from ..time.steps import step_records

    tol = tol or default_tolerances()
    specs = step_records(aircraft, condition, amplitude_deg, trim, design, tol, output_rate_hz=20.0)
    experiments = design.experiments or EXPERIMENTS

    def amp(mode):
        return design.amplitude_of(experiments[mode].surface) if amplitude_deg is None else amplitude_deg

    specs += [mode_record(m, amp(m), design.dt_s, design.integrators, design.fit_start_s[m].value,
                          experiment=e) for m, e in experiments.items()]
    specs += [mode_record(m, amp(m), design.bias_dt.value, JSBSIM_DEFAULTS,
                          design.bias_fit_start_s[m].value, key=f"bias/{m}",
                          experiment=design.experiments.get(m)) for m in BIAS_MODES if m in experiments]
    return specs


def _bias_checks(flown: dict, model, tol: Tolerances) -> list[Check]:
    """The identified bias of JSBSim's default integrators against the companion model's prediction.

    Users fly the model with JSBSim's defaults (Euler on the body rates and the attitude) at
    1/120 s: this states what that does to the fast modes, and checks that the discrete
    companion model (:mod:`rq4verify.compare.time.companion`) predicts it.
    """
    from ..time.companion import predicted_modes
    from ..time.modefit import match_record

    ti = tol.identification
    checks = []
    for mode in BIAS_MODES:
        f = flown.get(f"bias/{mode}")
        if f is None:
            continue
        lin = getattr(model.modes, mode)
        pred = predicted_modes(model, f.spec.integrators, f.spec.dt_s)[mode]
        m = match_record(f, lin, expected=pred.eigenvalue)   # the root the run shows, not the linear one
        where = (f"JSBSim's default integrators {f.spec.integrators.label} at dt {f.spec.dt_s:.5f} s: "
                 f"{m.experiment}; predicted by the discrete companion model")
        if lin.wn_rad_s is not None:
            err = m.identified.zeta - pred.zeta
            checks.append(Check(f"integrator_bias.{mode}.zeta", "time_domain", abs(err),
                                ti.euler_prediction_zeta_abs, "-",
                                abs(err) <= ti.euler_prediction_zeta_abs, pred.zeta, m.identified.zeta,
                                f"{where}; bias vs the linear zeta {lin.zeta:.4f}: identified "
                                f"{m.identified.zeta - lin.zeta:+.5f}, predicted {pred.zeta - lin.zeta:+.5f}"))
        else:
            rel = m.identified.tau_s / pred.tau_s - 1.0
            checks.append(Check(f"integrator_bias.{mode}.tau_s", "time_domain", 100 * abs(rel),
                                100 * ti.euler_prediction_tau_rel, "%",
                                abs(rel) <= ti.euler_prediction_tau_rel, pred.tau_s, m.identified.tau_s,
                                f"{where}; bias vs the linear tau {lin.tau_s:.4f} s: identified "
                                f"{100 * (m.identified.tau_s / lin.tau_s - 1):+.3f} %, predicted "
                                f"{100 * (pred.tau_s / lin.tau_s - 1):+.3f} %"))
    return checks


def time_domain_stage(aircraft, condition, design, flown: dict, trim,
                      amplitude_deg: float | None = None) -> StageResult:
    """Checks of the flown :func:`time_domain_records`.

    Steps and ramps on every surface against the linear model at JSBSim's trim:
    longitudinal channels against the altitude-coupled model (the constant-density
    4-state model cannot follow the phugoid of a run through a density gradient: its
    NRMSE is reported in the notes, not checked); lateral channels against the lateral
    model. Tolerances per amplitude class from ``tolerances.toml``. Then the identified
    modes, and the default-integrator bias against its prediction.
    """
    from ..time.modefit import EXPERIMENTS, match_record
    from ..time.steps import steps_flight

    tol = default_tolerances()
    flight = steps_flight(aircraft, condition, trim, flown)
    model_h = flight.models["altitude-coupled"]
    checks, histories, notes, checked = [], {}, [], []
    for cmp in flight.comparisons:
        key = f"{cmp.surface}_{cmp.kind}"
        if cmp.model_label == "4-state":
            worst = max(cmp.channels, key=lambda c: c.nrmse)
            notes.append(f"{cmp.surface} {cmp.kind}: the constant-density 4-state model misses the "
                         f"phugoid of the run (worst {worst.channel} NRMSE {100 * worst.nrmse:.1f} %): "
                         f"JSBSim flies through the density gradient; the altitude-coupled "
                         f"model is the one checked")
            continue
        histories[key] = cmp.nonlinear.merge(cmp.linear, on="t_s", suffixes=("", "_linear"))
        checked.append(cmp)
        checks += nrmse_checks(cmp)
    matches = {m: match_record(flown[f"modes/{m}"], getattr(model_h.modes, m))
               for m in EXPERIMENTS if f"modes/{m}" in flown}
    checks += _identified_mode_checks(matches, tol)
    checks += _bias_checks(flown, model_h, tol)
    classes = sorted({c.size_class or "beyond every class (not judged)" for c in checked})
    if classes != ["small"]:
        notes.append(f"time-domain checks use the response-size classes {', '.join(classes)} of "
                     f"tolerances.toml")
    return StageResult(tuple(checks), histories, tuple(notes), comparisons=tuple(checked),
                       identified_modes=dict(matches))


def nrmse_checks(cmp) -> list[Check]:
    """One NRMSE check per channel of a checked :class:`~rq4verify.compare.time.metrics.RunComparison`
    (``time.<surface>_<kind>.<channel>.nrmse``): judged against its size class's tolerance, or
    not judged, with the size, when the response is beyond every class (``[nrmse]``)."""
    key = f"{cmp.surface}_{cmp.kind}"
    size = cmp.response_size
    out = []
    for c in cmp.channels:
        note = (f"{cmp.amplitude_deg:g} deg {cmp.kind} ({cmp.size_class or 'no class'}: "
                f"abs(dV/V) {100 * size.get('speed_rel', 0.0):.3g} %, abs(alpha/beta) "
                f"{math.degrees(size.get('angle_rad', 0.0)):.3g} deg); "
                f"RMS error / peak-to-peak of the linear "
                f"({cmp.model_label}, {cmp.input_hold.upper()} + {cmp.input_delay_steps} frame) "
                f"response over {c.window.start_s:.0f}-{c.window.end_s:.0f} s "
                f"({c.window.limited_by})")
        name = f"time.{key}.{c.channel}.nrmse"
        if c.tolerance is None:
            out.append(not_judged_check(name, "time_domain", "%", cmp.not_judged or
                                        "no NRMSE class holds for this response",
                                        value=100 * c.nrmse, note=note))
        else:
            out.append(Check(name=name, stage="time_domain", value=100 * c.nrmse,
                             tolerance=100 * c.tolerance, unit="%", passed=bool(c.ok), note=note))
    return out


def _bode_checks(name: str, ch, tol: Tolerances) -> list[Check]:
    """Magnitude/phase over the coherent band and the fitted modes of one channel (``[frequency]``)."""
    ft = tol.frequency
    key = name.replace("/", "_")
    band = ch.band_rad_s
    where = (f"over {band[0]:.3g}-{band[1]:.3g} rad/s (gamma^2 >= {ft.coherence_band:g}, linear magnitude "
             f"within {ft.dynamic_range_db:g} dB of its peak) vs the "
             f"{ch.reference.replace('_', '-')} linear model") if band else "no coherent band"
    ie = ch.integration_error
    if ie and band:
        where += (f"; estimated integration error ({ie['integrators']} at "
                  f"{', '.join(f'1/{1 / dt:.0f}' for dt in ie['dt_s'])} s, companion model) "
                  f"<= {ie['max_mag_db']:.2g} dB, {ie['max_phase_deg']:.2g} deg over the band "
                  f"(largest at {ie['at_omega_rad_s']:.3g} rad/s; lines above "
                  f"{ie['limit_db']:g} dB or {ie['limit_deg']:g} deg dropped: {ie['n_dropped']})")
    ee = getattr(ch, "estimate_error", None)
    if ee and band:
        where += (f"; estimate random error (Bendat & Piersol) <= {ee['max_mag_db']:.2g} dB, "
                  f"{ee['max_phase_deg']:.2g} deg over the band (lines above {ee['limit_db']:g} dB or "
                  f"{ee['limit_deg']:g} deg dropped: {ee['n_dropped']})")
    no_band = ("no compared band: no run of lines with gamma^2 >= "
               f"{ft.coherence_band:g} within {ft.dynamic_range_db:g} dB of the channel's linear peak")
    checks = []
    for what, value, tol_v, unit in (("max_mag_error_db", ch.max_mag_error_db, ft.magnitude_db, "dB"),
                                     ("max_phase_error_deg", ch.max_phase_error_deg, ft.phase_deg, "deg")):
        if value is None:
            checks.append(not_judged_check(f"bode.{key}.{what}", "frequency", unit, no_band,
                                           tolerance=tol_v, note=where))
        else:
            checks.append(Check(f"bode.{key}.{what}", "frequency", value, tol_v, unit,
                                abs(value) <= tol_v, note=where))
    model_band = getattr(ch, "model_band_rad_s", None) or band
    for mode, d in ch.fitted_modes.items():
        if mode == "spiral" or d["fitted"].get("cancelled"):
            continue   # not a fitted-mode criterion; or cancelled by a zero in the model's structure
        # the phugoid is checked like the short period: the elevator fits take the altitude-coupled
        # structure (the height root held below the band), so the fit sees the phugoid the run flies
        lin = d["linear"]
        w_mode = lin.get("wn_rad_s") or (1.0 / abs(lin["tau_s"]) if lin.get("tau_s") else None)
        if model_band is None or w_mode is None or not model_band[0] <= w_mode <= model_band[1]:
            continue   # the model's own band (never the measured coherence) leaves it out: not planned
        note = (f"{name} Bode fit (CIFER-style cost {ch.fit.cost:.2f}, the "
                f"{ch.reference.replace('_', '-')} model's structure) vs its linear eigenvalue")
        names = ((f"bode_fit.{key}.{mode}.wn_rad_s", "%", ft.fit_wn_pct),
                 (f"bode_fit.{key}.{mode}.zeta", "-", ft.fit_zeta_abs)) if "wn_error_pct" in d \
            else ((f"bode_fit.{key}.{mode}.tau_s", "%", ft.fit_tau_pct),)
        if band is None or d["fitted"].get("fixed") or not band[0] <= w_mode <= band[1]:
            why = (f"the mode at {w_mode:.3g} rad/s lies outside the compared band "
                   + (f"{band[0]:.3g}-{band[1]:.3g} rad/s" if band else "(none)")
                   + f" (gamma^2 >= {ft.coherence_band:g}): the fit holds it at the model's value")
            checks += [not_judged_check(n, "frequency", u, why, tolerance=t, note=note)
                       for n, u, t in names]
            continue
        if "wn_error_pct" in d:
            checks.append(Check(f"bode_fit.{key}.{mode}.wn_rad_s", "frequency",
                                abs(d["wn_error_pct"]), ft.fit_wn_pct, "%",
                                abs(d["wn_error_pct"]) <= ft.fit_wn_pct,
                                d["linear"]["wn_rad_s"], d["fitted"]["wn_rad_s"], note))
            checks.append(Check(f"bode_fit.{key}.{mode}.zeta", "frequency", abs(d["zeta_error"]),
                                ft.fit_zeta_abs, "-", abs(d["zeta_error"]) <= ft.fit_zeta_abs,
                                d["linear"]["zeta"], d["fitted"]["zeta"], note))
        else:
            checks.append(Check(f"bode_fit.{key}.{mode}.tau_s", "frequency",
                                abs(d["tau_error_pct"]), ft.fit_tau_pct, "%",
                                abs(d["tau_error_pct"]) <= ft.fit_tau_pct,
                                d["linear"]["tau_s"], d["fitted"]["tau_s"], note))
    return checks


def frequency_records(aircraft, condition, design, settings=None) -> tuple:
    """(bands, RecordSpecs) of the frequency stage: the multisines of every surface, each at the
    design's step for its band top (:meth:`ExperimentDesign.frequency_step`). The main job flies no sinestreams: they give the exact modal
    magnitudes of ``rq4-verify bode`` and the seed comparison, which it does not check."""
    from rq4verify.linear.model import build_linear_model

    from ..frequency.validation import SweepSettings
    from ..frequency.validation import frequency_records as records

    settings = settings or SweepSettings(sinestreams=False)
    return records(build_linear_model(aircraft, condition), settings, design)


def frequency_stage(aircraft, condition, design, flown: dict, bands: dict, settings=None) -> StageResult:
    """Checks of the flown :func:`frequency_records`: H1 estimates, Bode fits (:mod:`rq4verify.compare.frequency`)."""
    import pandas as pd

    from ..frequency.curves import bode_curves
    from ..frequency.validation import SweepSettings, validation_from_records

    settings = settings or SweepSettings(sinestreams=False)
    mine = {k: f for k, f in flown.items() if k.startswith(("frequency/", "sinestream/"))}
    v = validation_from_records(aircraft, condition, settings, design, mine, bands)
    tol = default_tolerances()
    checks, curves, histories = [], {}, {}
    for name, ch in v.channels.items():
        key = name.replace("/", "_")
        checks += _bode_checks(name, ch, tol)
        ref = v.linear_alt if ch.reference == "altitude_coupled" else v.linear
        curves[key] = bode_curves(ch, ref, constant_density_model=v.linear if ref is not v.linear else None)
        est = ch.estimate
        histories[f"frequency_response_{key}"] = pd.DataFrame({
            "omega_rad_s": est.omega_rad_s, "magnitude_db": est.magnitude_db(),
            "coherence": est.coherence, "usable": est.usable})
    notes = ("elevator channels are compared with the altitude-coupled model: the constant-density "
             "model misses the nonlinear phugoid (density gradient) by a few dB near omega_P",
             "frequency responses are compared with the linear model delayed by one integration "
             "step (e^{-j omega dt}): JSBSim integrates a command in the frame after it is set")
    return StageResult(tuple(checks), histories, notes, bode_curves=curves)
