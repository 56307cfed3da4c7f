"""Frequency sweeps on a JSBSim model (``rq4-verify bode --aircraft jsbsim:NAME``): its extracted linear
model against the H1 estimates of multisines flown through the model's own surface commands.

One shape, as every job: plan -> fly -> analyse -> judge -> result.

1. **trim and extract** (:mod:`rq4verify.nonlinear`): FGTrim with the model's own controls, the
   bare-airframe derivatives from JSBSim's own forces
   (:func:`~rq4verify.nonlinear.extract.extract_derivatives`); the linear models (constant-density
   lateral, altitude-coupled longitudinal) at JSBSim's trim, as the time-domain job builds them
   (:mod:`rq4verify.compare.runs.jsbsim_run`);
2. **plan** (:func:`rq4verify.compare.experiments.plans.frequency_records`): the same multisine and
   sinestream records as the data-file job, from the extracted model's modes, each scaled to the
   response limits of the small class;
3. **fly** (:class:`~rq4verify.nonlinear.jsbsim_runner.JsbsimSimulator`): every record through the
   surface command, the measured surface positions logged (``fcs/*-pos-rad``);
4. **analyse** (:func:`rq4verify.compare.frequency.validation.validation_from_records`): H1 of each
   output per **measured** surface, so gearing, actuator lags and rate limits are outside the plant
   comparison; where the FCS moves the subsystem's other surface with the excited one (a yaw
   damper's rudder in an aileron sweep) that surface's share, its measured motion times the
   linear plant's response to it, is taken out
   (:func:`~rq4verify.compare.frequency.validation.plant_estimate`): the checks and the Bode fits
   see the open-loop plant;
5. **judge** (:func:`rq4verify.compare.verdicts.frequency.bode_checks`): the same ``[frequency]``
   tolerances, bands and fits as the data-file job.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

from rq4verify.errors import InputError
from rq4verify.linear.model import build_linear_model, trim_point_at
from rq4verify.linear.signals import SUBSYSTEM_OF_SURFACE
from rq4verify.vocabulary import FREQUENCY_CHANNELS as CHANNELS
from rq4verify.vocabulary import SURFACES

from ..experiments.design import design_experiments
from ..experiments.plans import frequency_records
from ..flying.records import FlownRecord
from ..frequency import excitation as ex
from ..frequency.validation import BodeValidation, SweepSettings, validation_from_records
from .jsbsim_run import matched_command
from ..time.measured import SURFACE_COLUMN
from ..verdicts.checks import not_judged_check
from ..verdicts.frequency import band_rules, bode_checks
from ..verdicts.tolerances import Tolerances

__all__ = ["JsbsimBodeResult", "jsbsim_bode", "INPUT_MODE"]

#: What the estimates take as input (the result and ``bode --json`` state it).
INPUT_MODE = ("the measured surface positions (fcs/*-pos-rad of each control's reference surface): gearing, "
              "actuators and rate limits are outside the plant comparison; the share of a surface the FCS "
              "moves with the excited one (a yaw damper) is taken out with the linear plant's response to "
              "its measured motion")


@dataclass(frozen=True, eq=False)
class JsbsimBodeResult:
    """The frequency-domain validation of a JSBSim model's extracted linear model.

    Attributes
    ----------
    model : str
        ``jsbsim:NAME`` (and its root).
    condition_source : str
        Where the condition came from.
    trim : JsbsimTrim
    validation : BodeValidation
        Per channel the estimate (of the plant per measured surface), the fit and the checks.
    feedback : dict
        ``loops``: control -> {state: gain} the FCS closes, measured by the extraction; ``input``:
        :data:`INPUT_MODE`.
    notes : tuple of str
        Records whose excitation was matched to an FCS element that swallowed it.
    timings_s : dict
        ``extraction``, ``records``, ``analysis`` [s].
    """

    model: str
    condition_source: str
    trim: object
    validation: BodeValidation
    feedback: dict = field(default_factory=dict)
    notes: tuple = ()
    timings_s: dict = field(default_factory=dict)

    @property
    def checks(self) -> tuple:
        return self.validation.checks

    def to_dict(self) -> dict:
        return {"aircraft": self.model, "condition_source": self.condition_source,
                "trim": self.trim.to_dict(), "feedback": dict(self.feedback), "notes": list(self.notes),
                "timings_s": dict(self.timings_s)}


def _fly_records(spec_model, condition, ext, specs, lm) -> tuple:
    """Every record of ``specs`` flown through the model's commands: ``({key: FlownRecord}, notes,
    {key: why}``): each flown record's ``context`` is the scaled excitation and its spec names the
    measured input columns; a record that diverges is left out, with the reason."""
    # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.jsbsim_runner import JsbsimSimulator

    flown, notes, failed = {}, [], {}
    by_step: dict = {}
    for s in specs:
        by_step.setdefault((s.dt_s, s.integrators), []).append(s)
    for (dt_s, integrators), group in by_step.items():
        with JsbsimSimulator(spec_model, condition, controls=ext.controls, dt_s=dt_s,
                             integrators=integrators) as sim:
            for s in group:
                t0 = time.perf_counter()
                sig = ex.scale_to_limits(s.params["excitation"], lm, s.params["speed_rel"],
                                         sample_rate_hz=s.output_rate_hz)
                sig, note = _matched_excitation(sim, sig, dt_s)
                if note:
                    notes.append(f"{s.key}: {note}")
                try:
                    run = sim.run([sig.to_input_signal()], s.duration_s, s.output_rate_hz,
                                  subtract_baseline=s.subtract_baseline)
                except InputError as exc:   # diverged: its band is not estimated (the note says why)
                    failed[s.key] = str(exc)
                    notes.append(f"{s.key}: not estimated: {exc}")
                    continue
                surface = sig.surface
                co = {o: SURFACE_COLUMN[o] for o in SURFACES
                      if o != surface and SUBSYSTEM_OF_SURFACE[o] == SUBSYSTEM_OF_SURFACE[surface]}
                measured = dataclasses.replace(s, params={**s.params, "input_column": SURFACE_COLUMN[surface],
                                                          "co_inputs": co})
                flown[s.key] = FlownRecord(measured, run, analysis=None, context=sig,
                                           n_steps=int(round(s.duration_s / dt_s)),
                                           wall_s=time.perf_counter() - t0)
    return flown, notes, failed


def _matched_excitation(sim, sig, dt_s: float):
    """The excitation with its command offset by what an FCS element swallows, and a note.

    A hysteresis or dead zone between the command and the surface (the c172x's elevator actuator:
    0.05 rad wide) can hold the surface still through a whole multisine of a few tenths of a degree:
    nothing to estimate. The step matcher of the time-domain job
    (:func:`~rq4verify.compare.runs.jsbsim_run.matched_command`, probes of a quarter second)
    finds the command that moves the measured surface by the excitation's peak; the excitation is
    scaled by that command over the peak, so the measured surface swings about as designed (a
    backlash of width w passes a peak P + w/2 as P). The measured surface is the estimates' input,
    so the distortion the element leaves stays outside the plant comparison."""
    peak_deg = math.degrees(sig.peak_rad)
    try:
        c, measured, note = matched_command(sim, sig.surface, peak_deg, 1.0 / dt_s)
    except InputError as exc:     # a feedback law holds the surface: flown as designed
        return sig, f"flown as designed: matching the measured {sig.surface} to the designed peak failed ({exc})"
    if not note:
        return sig, ""
    return sig.scaled(c / peak_deg), (f"{note}; the excitation scaled by {c / peak_deg:.4g}")


def jsbsim_bode(spec, condition, settings: SweepSettings | None = None, *, tolerances: Tolerances,
                surfaces=SURFACES, channels=CHANNELS, condition_source: str = "") -> JsbsimBodeResult:
    """Fly the frequency records on JSBSim model ``spec`` at ``condition`` and judge its extracted
    linear model (module docstring).

    Parameters
    ----------
    spec : JsbsimModelSpec
        The model (:func:`rq4verify.nonlinear.jsbsim_model.resolve_model`).
    condition : FlightCondition
        Geometric altitude and true airspeed of the level trim (ISA).
    settings : SweepSettings, optional
        As the data-file job's (default ``SweepSettings()``).
    tolerances : Tolerances
        The bands, fits and checks (``[frequency]``).
    surfaces, channels
        Swept surfaces and compared channels (default all).
    condition_source : str
        Where the condition came from, for the record.

    Returns
    -------
    JsbsimBodeResult

    Raises
    ------
    InputError
        The model does not load, cannot be driven, does not trim, or no multisine record can be
        designed or flown (a surface that cannot, or a record that diverges, keeps its checks, not
        judged).
    """
    # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.extract import extract_derivatives
    from rq4verify.nonlinear.jsbsim_model import load_jsbsim_aircraft, trim_jsbsim

    tol = tolerances
    settings = settings or SweepSettings()
    timings = {}
    t0 = time.perf_counter()
    with load_jsbsim_aircraft(spec) as model:
        trim = trim_jsbsim(model, condition)
        ext = extract_derivatives(model, trim)
    ac = ext.aircraft
    cond = trim.effective_condition()
    at = trim_point_at(ac, cond, trim.alpha_rad, trim.theta_rad, 0.0, trim.thrust_N)
    lm = build_linear_model(ac, cond, trim=at)
    lma = build_linear_model(ac, cond, trim=at, altitude_coupled=True)
    design = design_experiments(lma, tol)
    # a JSBSim model's FCS, actuators and engines are discretized at the step it is flown at: every
    # record flies the time-domain job's step (design.dt_s, JSBSim's own 1/120 s unless the model
    # needs finer), never the coarser low-band step of the data-file job (at 1/20 s the global5000's
    # gear no longer retracts in FGTrim); --dt-s still fixes both
    settings = dataclasses.replace(
        settings, coarse_dt_s=design.dt_s if settings.coarse_dt_s is None else settings.coarse_dt_s,
        fine_dt_s=design.dt_s if settings.fine_dt_s is None else settings.fine_dt_s)
    bands, specs, unplanned = {}, [], {}
    for surface in surfaces:      # a surface whose band the extracted modes cannot set: its channels not judged
        try:
            b, sp = frequency_records(lm, settings, design, tol, (surface,), channels)
        except InputError as exc:
            unplanned[surface] = str(exc)
            continue
        bands.update(b)
        specs += sp
    if not specs:
        raise InputError("no frequency record can be designed from the extracted model's modes: "
                         + "; ".join(f"{k}: {v}" for k, v in unplanned.items()))
    timings["extraction"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    flown, notes, failed = _fly_records(spec, condition, ext, specs, lm)
    for surface in surfaces:      # every multisine of a surface diverged: its channels not judged
        keys = [k for k in failed if k.startswith(f"frequency/{surface}/")]
        if keys and not any(k.startswith(f"frequency/{surface}/") for k in flown):
            unplanned[surface] = "every multisine record diverged: " + "; ".join(failed[k] for k in keys)
    if not any(k.startswith("frequency/") for k in flown):
        raise InputError("no frequency record could be flown: " + "; ".join(f"{k}: {v}" for k, v in failed.items()))
    timings["records"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    planned = tuple((o, s) for o, s in channels if s not in unplanned)
    v = validation_from_records(ac, cond, settings, band_rules(tol, settings), design.integrators, flown, bands,
                                planned, models=(lm, lma))
    checks = [c for name, ch in v.channels.items() for c in bode_checks(name, ch, tol)]
    for output, surface in channels:      # kept, not judged: a check is never passed by leaving it out
        if surface in unplanned:
            key = f"{output}_{surface}"
            checks += [not_judged_check(f"bode.{key}.max_mag_error_db", "frequency", "dB", unplanned[surface],
                                        tolerance=tol.frequency.magnitude_db),
                       not_judged_check(f"bode.{key}.max_phase_error_deg", "frequency", "deg", unplanned[surface],
                                        tolerance=tol.frequency.phase_deg)]
    ranges = {sp.key: sp.params["range"] for sp in specs}
    for key, why in failed.items():      # a band not estimated keeps a check, not judged
        kind, surface, i = key.split("/", 2)
        if kind != "frequency" or surface in unplanned:
            continue
        lo, hi = ranges[key]
        for output, s_ in channels:
            if s_ == surface:
                checks.append(not_judged_check(f"bode.{output}_{surface}.record_{i}", "frequency", "",
                                               f"its {lo:.3g}-{hi:.3g} rad/s record was not estimated: {why}"))
    v = dataclasses.replace(v, checks=tuple(checks), tolerances=tol)
    timings["analysis"] = time.perf_counter() - t0
    loops = {k: {s: g for s, g in ext.controls[k].fcs_gain.items() if abs(g) > 1e-9} for k in SURFACES}
    feedback = {"input": INPUT_MODE, "loops": {k: g for k, g in loops.items() if g},
                "fcs_dynamic": dict(ext.fcs_dynamic)}
    return JsbsimBodeResult(model=spec.label, condition_source=condition_source, trim=trim, validation=v,
                            feedback=feedback, notes=tuple(notes), timings_s=timings)
