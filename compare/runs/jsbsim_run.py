"""The main job on a JSBSim model (``rq4-verify run --aircraft jsbsim:NAME``): is its linear model good
enough, and up to what amplitude?

One shape, as every job: plan -> fly -> analyse -> judge -> result.

1. **trim and extract** (:mod:`rq4verify.nonlinear`): FGTrim with the model's own controls, the
   derivatives extracted from JSBSim's own forces (:func:`~rq4verify.nonlinear.extract.extract_derivatives`),
   FGLinearization, the three linear models compared mode by mode
   (:mod:`rq4verify.compare.jsbsim_linearization`, judged by
   :func:`~rq4verify.compare.verdicts.modes.jsbsim_linearization_checks`);
2. **plan** (:mod:`rq4verify.compare.experiments`): the experiment design of the extracted model
   (integrators, step, the per-surface amplitudes of the small class);
3. **fly**: a step on each surface command through the model's FCS
   (:class:`~rq4verify.nonlinear.jsbsim_runner.JsbsimSimulator`), FGTrim's residual drift removed by
   a no-input baseline, logged at every step;
4. **analyse**: each run against the extracted bare-airframe model driven by the **measured**
   surface positions (:mod:`rq4verify.compare.time.measured`): gearing, actuators, rate limits and
   the FCS's feedback are outside the plant comparison. Feedback loops inside the model (a yaw
   damper, a fly-by-wire law) are left in: the plant is compared open loop against the measured
   surfaces (``feedback`` of the result says which loops the FCS closes, measured). The candidates
   of a disagreement are measured too: the coefficients over the excited range
   (:func:`~rq4verify.nonlinear.excited_range.range_slopes`), the thrust against its steady-state
   law, the surfaces the FCS moves by itself;
5. **judge** (:mod:`rq4verify.compare.verdicts`): the NRMSE of every channel against its size
   class (:func:`~rq4verify.compare.verdicts.time.run_checks`), each failed check with its measured
   cause (:mod:`rq4verify.compare.verdicts.causes`);
6. **envelope**: steps at the ``[envelope] amplitudes_deg`` of ``tolerances.toml`` on each surface,
   windows fixed at the designed step's; per surface and channel the largest amplitude at which
   the 1 % (``[nrmse.small]``) and the 3 % (``[nrmse.one_degree]``) classes still hold; and the
   designed step's mirror image and the same step at a tenth of its size (:data:`SCALED_STEP`),
   flown for a step with a failed check (with or without the envelope), which measure the part of
   each response, and of the linear model's error, not linear in the input (the ``amplitude``
   candidates).

The frequency sweeps of the data-file job are not flown on a JSBSim model yet (``not_run`` says so).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from rq4verify.errors import InputError
from rq4verify.linear.aero import thrust_per_throttle_N
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, trim_point_at
from rq4verify.linear.rigid_body import rigid_body_statespace
from rq4verify.linear.signals import STATE_COLUMNS, SUBSYSTEM_OF_SURFACE, SURFACES, InputSignal
from rq4verify.vocabulary import MODES
from rq4verify.vocabulary import short_names

from ..experiments.amplitudes import check_amplitude_deg
from ..experiments.design import design_experiments
from ..jsbsim_linearization import compare_jsbsim_linearization
from ..time.measured import (SURFACE_COLUMN, compare_measured, coupled_nrmse, excited_ranges,
                             extra_surface_share, thrust_corrected_nrmse)
from ..time.windows import Window, lateral_duration_s, longitudinal_window
from ..verdicts.causes import Cause, envelope_limit, with_causes
from ..verdicts.checks import Verdict, not_judged_check
from ..verdicts.modes import jsbsim_linearization_checks
from ..verdicts.time import run_checks, size_classes, window_rules
from ..verdicts.tolerances import Tolerances, default_tolerances

__all__ = ["JsbsimRunResult", "EnvelopeEntry", "run_jsbsim_validation", "fly_jsbsim_model", "FEEDBACK_MODE", "NOT_RUN",
           "RANGE_PAIRS", "matched_command"]

#: How feedback inside a JSBSim model is treated (the report and summary.json state it).
FEEDBACK_MODE = ("left in: the plant is compared open loop against the measured surfaces (the linear "
                 "reference is the bare airframe driven by the logged fcs/*-pos-rad)")
#: The data-file job's stages not flown on a JSBSim model, with the reason.
NOT_RUN = {"frequency": ("the multisine sweeps are flown by rq4-verify bode --aircraft jsbsim:NAME (the same "
                         "records and checks, estimated per measured surface), not inside run"),
           "sas": "the SAS job writes into the data-file aircraft's own XML; a JSBSim model's FCS is its own"}
#: Per subsystem: the (variable, coefficients) whose behaviour over the excited range is measured:
#: the states and coefficients each subsystem's modes are governed by (short period: alpha, q with
#: CL, Cm; phugoid: the speed, i.e. Mach at constant altitude, with CL, CD, Cm; Dutch roll, roll,
#: spiral: beta, p, r with CY, Cl, Cn).
RANGE_PAIRS = {"longitudinal": {"alpha": ("CL", "CD", "Cm"), "V": ("CL", "CD", "Cm"), "q": ("CL", "Cm")},
               "lateral": {"beta": ("CY", "Cl", "Cn"), "p": ("Cl", "Cn"), "r": ("Cl", "Cn")}}
#: The coefficients of a surface over its own excited range, per subsystem.
_SURFACE_COEFFS = {"longitudinal": ("CL", "Cm"), "lateral": ("CY", "Cl", "Cn")}
#: The primary moment of each surface (the FCS-surface share is measured on it).
_PRIMARY = {"elevator": "Cm", "aileron": "Cl", "rudder": "Cn"}
#: The linearity envelope's classes: name in the result -> ``[nrmse]`` class of tolerances.toml.
ENVELOPE_CLASSES = {"1%": "small", "3%": "one_degree"}


@dataclass(frozen=True)
class EnvelopeEntry:
    """The linearity envelope of one surface and channel.

    ``amplitudes_deg`` / ``nrmse``: the flown steps and their NRMSE [-] (windows fixed at the
    designed step's); ``limits_deg``: per class of :data:`ENVELOPE_CLASSES` the largest flown
    amplitude up to which the NRMSE stays within that class's tolerance of the channel (None:
    already beyond at the smallest); ``tolerances``: those tolerances [-]; ``stopped``: why larger
    amplitudes were not flown ("" when all were).
    """

    surface: str
    channel: str
    amplitudes_deg: tuple
    nrmse: tuple
    limits_deg: dict
    tolerances: dict
    stopped: str = ""

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class JsbsimRunResult:
    """Everything the JSBSim model's job measured (module docstring).

    Attributes
    ----------
    model : str
        ``jsbsim:NAME`` (and its root).
    condition : FlightCondition
    condition_source : str
    trim : JsbsimTrim
    linearization : JsbsimLinearizationComparison
        The three linear models (its ``extraction`` the derivatives).
    checks : tuple of Check
    comparisons : tuple of RunComparison
        The designed steps against the measured-surface model.
    causes : dict
        check name -> tuple of :class:`~rq4verify.compare.verdicts.causes.Cause` (failed checks only).
    candidates : dict
        comparison key -> every measured candidate (named or not).
    range_slopes : dict
        comparison key -> tuple of RangeSlope.
    envelope : tuple of EnvelopeEntry
    feedback : dict
        ``mode`` (:data:`FEEDBACK_MODE`), ``loops`` (control -> {state: gain [rad per SI unit]}
        the FCS closes, measured), ``fcs_with_state``.
    design : ExperimentDesign
    not_run : dict
    timings_s : dict
    tolerances : Tolerances
    """

    model: str
    condition: FlightCondition
    condition_source: str
    trim: object
    linearization: object
    checks: tuple
    comparisons: tuple = ()
    causes: dict = field(default_factory=dict)
    candidates: dict = field(default_factory=dict)
    range_slopes: dict = field(default_factory=dict)
    envelope: tuple = ()
    feedback: dict = field(default_factory=dict)
    design: object = None
    notes: tuple = ()
    not_run: dict = field(default_factory=dict)
    timings_s: dict = field(default_factory=dict)
    tolerances: object = None

    @property
    def verdict(self) -> Verdict:
        return Verdict.of(self.checks)

    @property
    def passed(self) -> bool:
        return self.verdict.passed

    def summary(self) -> dict:
        c = self.condition
        return {
            "aircraft": self.model, "condition_source": self.condition_source,
            "condition": {"name": c.name, "altitude_m": c.altitude_m, "speed_kt": c.speed_kt,
                          "speed_mps": c.speed_mps, "mach": c.mach},
            "passed": self.passed, **self.verdict.to_dict(),
            "checks": [k.to_dict() for k in self.checks],
            "causes": {k: [x.to_dict() for x in v] for k, v in self.causes.items()},
            "candidates": {k: [x.to_dict() for x in v] for k, v in self.candidates.items()},
            "linearity_envelope": [e.to_dict() for e in self.envelope],
            "envelope_classes": dict(ENVELOPE_CLASSES),
            "feedback": self.feedback,
            "trim": self.trim.to_dict(),
            "modes": {k: {m: _mode_dict(getattr(v, m)) for m in MODES}
                      for k, v in self.linearization.modes.items()
                      if k in ("extraction_bare", "extraction", "fglinearization")},
            "comparisons": [x.to_dict() for x in self.comparisons],
            "range_slopes": {k: [s.to_dict() for s in v] for k, v in self.range_slopes.items()},
            "experiment_design": None if self.design is None else self.design.to_dict(),
            "notes": list(self.notes), "not_run": dict(self.not_run), "timings_s": dict(self.timings_s),
            "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
        }


def _mode_dict(m):
    return None if m is None else m.to_dict()


def run_jsbsim_validation(spec, condition: FlightCondition, *, condition_source: str = "",
                          tolerances: Tolerances | None = None, amplitude_deg: float | None = None,
                          envelope: bool = True) -> JsbsimRunResult:
    """Verify the linear model of a JSBSim model at ``condition`` (module docstring).

    Parameters
    ----------
    spec : JsbsimModelSpec
        The model (:func:`rq4verify.nonlinear.jsbsim_model.resolve_model`).
    condition : FlightCondition
        Geometric altitude and true airspeed of the level trim (ISA).
    condition_source : str
        Where the condition came from, for the record.
    tolerances : Tolerances, optional
        Default: the packaged ones.
    amplitude_deg : float, optional
        The step amplitude on every surface [deg] (default: the experiment design's per surface).
    envelope : bool
        Also fly the linearity envelope.

    Returns
    -------
    JsbsimRunResult

    Raises
    ------
    InputError
        The model does not load, cannot be driven (the property named), or does not trim.
    """
    # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.extract import extract_derivatives
    from rq4verify.nonlinear.jsbsim_linearization import fglinearization
    from rq4verify.nonlinear.jsbsim_model import load_jsbsim_aircraft, trim_jsbsim

    tol = tolerances or default_tolerances()
    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg, tol)
    t0 = time.perf_counter()
    with load_jsbsim_aircraft(spec) as model:
        trim = trim_jsbsim(model, condition)
        ext = extract_derivatives(model, trim)
        lin = fglinearization(model)
        cmp = compare_jsbsim_linearization(model, trim, ext, lin,
                                           mode_tolerances=tol.jsbsim_linearization.mode_tolerances(False))
        return fly_jsbsim_model(spec, condition, model, trim, ext, cmp, condition_source=condition_source,
                                tolerances=tol, amplitude_deg=amplitude_deg, envelope=envelope,
                                timings_s={"extraction": time.perf_counter() - t0})


def fly_jsbsim_model(spec, condition: FlightCondition, model, trim, ext, cmp, *, tolerances: Tolerances,
                     condition_source: str = "", amplitude_deg: float | None = None,
                     envelope: bool = True, timings_s: dict | None = None) -> JsbsimRunResult:
    """Steps 2-6 of the module docstring on a model already trimmed, extracted and compared with
    FGLinearization (the fleet's row, :mod:`rq4verify.compare.runs.fleet`, and
    :func:`run_jsbsim_validation`).

    Parameters
    ----------
    spec : JsbsimModelSpec
    condition : FlightCondition
        The trim's condition (the steps are flown from a new trim at it).
    model : JsbsimAircraft
        The loaded model, trimmed at ``condition`` (the range evaluations start from its trim).
    trim : JsbsimTrim
    ext : Extraction
    cmp : JsbsimLinearizationComparison
        The extraction against FGLinearization at ``trim``: its checks come first.
    tolerances : Tolerances
        The job's (this function reads no default: its callers start the job).
    condition_source, amplitude_deg, envelope
        As :func:`run_jsbsim_validation`.
    timings_s : dict, optional
        Stage times already measured [s], kept in the result's.

    Returns
    -------
    JsbsimRunResult
    """
    # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.jsbsim_model import trim_jsbsim

    tol = tolerances
    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg, tol)
    timings = dict(timings_s or {})
    checks = list(jsbsim_linearization_checks(cmp, tol))
    t0 = time.perf_counter()
    ac = ext.aircraft
    cond = trim.effective_condition()
    at = trim_point_at(ac, cond, trim.alpha_rad, trim.theta_rad, 0.0, trim.thrust_N)
    models = {"longitudinal": build_linear_model(ac, cond, trim=at, altitude_coupled=True, throttle=True),
              "lateral": build_linear_model(ac, cond, trim=at)}
    design = design_experiments(models["longitudinal"], tol, amplitude_deg=amplitude_deg)
    timings["design"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    flown = _fly(spec, condition, ext, design, models, tol, amplitude_deg, envelope)
    timings["records"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    trim_jsbsim(model, condition)      # the range evaluations start from the trim
    judged, causes, candidates, slopes = _judge(model, ext, trim, flown, models, tol, cmp)
    checks += judged
    timings["causes"] = time.perf_counter() - t0
    loops = {k: {s: g for s, g in ext.controls[k].fcs_gain.items() if abs(g) > 1e-9}
             for k in SURFACES}
    feedback = {"mode": FEEDBACK_MODE, "loops": {k: v for k, v in loops.items() if v},
                "fcs_with_state": cmp.dynamic_fcs,
                "fcs_dynamic": dict(ext.fcs_dynamic)}
    return JsbsimRunResult(
        model=spec.label, condition=condition, condition_source=condition_source, trim=trim,
        linearization=cmp, checks=tuple(checks),
        comparisons=tuple(f.comparison for f in flown["steps"] if f.comparison is not None),
        causes=causes, candidates=candidates, range_slopes=slopes,
        envelope=_envelope_entries(flown["envelope"], tol), feedback=feedback, design=design,
        notes=tuple(flown["notes"]),
        not_run=dict(NOT_RUN), timings_s=timings, tolerances=tol)


@dataclass(frozen=True, eq=False)
class _Flown:
    surface: str
    command: InputSignal
    comparison: object | None
    history: object | None
    failure: str = ""
    note: str = ""
    mirror: object | None = None      # the mirrored step's history (_fly_like), when a check failed
    scaled: object | None = None      # the RunComparison of the step at 1/SCALED_STEP, when a check failed


def _duration_s(surface: str, models: dict, rules) -> float:
    if SUBSYSTEM_OF_SURFACE[surface] == "longitudinal":
        return longitudinal_window(models["longitudinal"], rules).end_s
    return lateral_duration_s(models["lateral"], rules)


#: How long a probe step flies before its measured surface is read [s]: 30 frames at 120 Hz, past
#: any actuator's rate limit for a step of a degree (the fleet's slowest, 1.57 rad/s, takes 11 ms).
PROBE_S = 0.25
#: A probe that moves the measured surface by less than this share of the designed step is
#: re-flown with a matched command (a dead zone or hysteresis swallowed it).
MOVED_SHARE = 0.5
#: Matched surface steps: within this share of the designed step [-], in at most this many probes.
MATCH_RTOL, MATCH_PROBES = 0.02, 16


def matched_command(sim, surface: str, amp_deg: float, rate: float) -> tuple[float, float, str]:
    """The command step [deg, this project's surface units] that moves the MEASURED surface by
    about ``amp_deg``; (command, measured surface step, note).

    An FCS element between the command and the surface (a hysteresis or a dead zone: the c172x's
    aileron actuators have a 0.005 rad hysteresis) can swallow a designed step of 0.01-0.1 deg: the
    surface does not move and there is nothing to compare. Such a step is matched: doubled until the
    surface moves, then the secant on (command, surface) pairs (exact for a hysteresis, c - w/2, and
    for a gearing, g c). A probe that moves the surface by at least :data:`MOVED_SHARE` of the
    design is flown as designed (a feedback law moves it further by itself)."""
    col = SURFACE_COLUMN[surface]

    def probe(c):
        r = sim.run([InputSignal.from_degrees(surface, "step", c)], PROBE_S, rate)
        return float(r.history[col].iloc[-1])
    c, s = amp_deg, probe(amp_deg)
    if abs(s) >= MOVED_SHARE * abs(amp_deg):
        return amp_deg, s, ""
    pts = [(c, s)]
    for _ in range(MATCH_PROBES):
        moved = [(ci, si) for ci, si in pts if abs(si) > 1e-6 * abs(amp_deg)]
        if len(moved) >= 2 and moved[-1][1] != moved[-2][1]:
            (c1, s1), (c2, s2) = moved[-2], moved[-1]
            c = c2 + (amp_deg - s2) * (c2 - c1) / (s2 - s1)
        else:
            c = 2.0 * pts[-1][0]
        s = probe(c)
        pts.append((c, s))
        if abs(s - amp_deg) <= MATCH_RTOL * abs(amp_deg):
            break
    note = (f"the commanded {amp_deg:g} deg moved the measured {surface} by {pts[0][1]:.3g} deg (an FCS "
            f"element between command and surface: a hysteresis, a dead zone or a feedback law); commanded {c:.4g} deg for a "
            f"measured {s:.4g} deg")
    return c, s, note


def _fly_step(sim, surface: str, amp_deg: float, duration: float, rate: float):
    """A matched step of ``amp_deg`` flown for ``duration`` [s] with the baseline removed, flown again
    for a quarter when it diverges (a model unstable in another axis leaves the atmosphere's range
    over a long phugoid window); (command InputSignal, run, matching note, shortened)."""
    c, _, note = matched_command(sim, surface, amp_deg, rate)
    cmd = InputSignal.from_degrees(surface, "step", c)
    try:
        return cmd, sim.run([cmd], duration, rate, subtract_baseline=True), note, False
    except InputError:
        return cmd, sim.run([cmd], duration / 4.0, rate, subtract_baseline=True), note, True


#: The designed step is flown again at 1/SCALED_STEP of its size (the ``amplitude`` candidate of
#: the error's homogeneity): a nonlinear part of order n >= 2 in the input shows in the difference of
#: the two errors per degree with at least 1 - SCALED_STEP**(1 - n) = 90 % of its size, and a tenth
#: of the smallest designed step (0.002 deg) still moves the states far above double precision.
SCALED_STEP = 10.0


def _fly_like(sim, surface: str, amp_deg: float, run, rate: float):
    """A step of ``amp_deg`` (matched on the measured surface) flown as long as the designed ``run``
    was: the designed step's mirror image (``amp_deg`` its negative) or its scaled copy; its history, or None
    when it diverges first (the ``amplitude`` candidates of
    :mod:`rq4verify.compare.verdicts.causes`)."""
    duration = float(run.history["t_s"].iloc[-1])
    try:
        c, _, _ = matched_command(sim, surface, amp_deg, rate)
        return sim.run([InputSignal.from_degrees(surface, "step", c)], duration, rate,
                       subtract_baseline=True).history
    except InputError:
        return None


def _surface_step_deg(history, surface: str) -> float:
    """The measured surface step of a run [deg]: its value :data:`PROBE_S` after the step, where
    :func:`matched_command` matched it."""
    return float(np.interp(PROBE_S, history["t_s"].to_numpy(), history[SURFACE_COLUMN[surface]].to_numpy()))


def _amplitude_causes(f, c) -> list:
    """The ``amplitude`` candidates of comparison ``c`` (:mod:`rq4verify.compare.verdicts.causes`):
    the mirrored step's (:func:`_mirror_causes`) and the scaled step's (:func:`_homogeneity_causes`)."""
    return _mirror_causes(f, c) + _homogeneity_causes(f, c)


def _mirror_causes(f, c) -> list:
    """Per channel of comparison ``c``, the part of the response not linear in the input, measured
    with the mirrored step ``f.mirror``: RMS of half the difference of the two responses per degree
    of measured surface, times the designed step, over the channel's window, against the linear
    response's peak-to-peak (zero under superposition: the even part)."""
    if f.mirror is None:
        return []
    s_pos, s_neg = _surface_step_deg(f.history, f.surface), _surface_step_deg(f.mirror, f.surface)
    if not (s_pos * s_neg < 0.0):
        return []
    n = min(len(f.history), len(f.mirror))
    t = f.history["t_s"].to_numpy()[:n]
    out = []
    for ch in c.channels:
        pp = ch.peak_to_peak_linear
        if not pp or ch.channel not in f.mirror:
            continue
        keep = t <= ch.window.end_s + 1e-9
        pos = f.history[ch.channel].to_numpy()[:n][keep] / s_pos
        neg = f.mirror[ch.channel].to_numpy()[:n][keep] / s_neg
        share = float(np.sqrt(np.mean((0.5 * (pos - neg) * s_pos) ** 2)) / pp)
        out.append(Cause("amplitude", share,
                         f"the response is not linear in the input: with the mirrored step (measured {f.surface} "
                         f"{s_neg:+.4g} deg against {s_pos:+.4g} deg), half the difference of the two responses "
                         f"per degree, zero under superposition, is {100 * share:.2f} % of the linear "
                         f"peak-to-peak (RMS over the window)", (ch.channel,)))
    return out


def _homogeneity_causes(f, c) -> list:
    """Per channel of comparison ``c``, the part of the linear model's error not proportional to the
    input, measured with the step flown at 1/:data:`SCALED_STEP` (``f.scaled``, its own comparison
    with the same model driven by its own measured surfaces): RMS over the channel's window of the
    difference of the two errors (nonlinear - linear) per degree of measured surface, times the
    designed step, against the linear response's peak-to-peak.

    A linear model's error is proportional to the input, whatever the model, so this part is one
    no linear model can remove. Unlike the mirror it also holds the odd parts, and it measures the
    plant, not the closed loop: where the FCS feeds a state back, the model's own nonlinearity
    moves the measured surfaces, which the linear reference follows, and the flown response stays
    nearly proportional while the error does not."""
    if f.scaled is None:
        return []
    big, small = c, f.scaled
    s_big = _surface_step_deg(big.nonlinear, f.surface)
    s_small = _surface_step_deg(small.nonlinear, f.surface)
    if not (s_big * s_small > 0.0):
        return []
    n = min(len(big.nonlinear), len(small.nonlinear), len(big.linear), len(small.linear))
    t = big.nonlinear["t_s"].to_numpy()[:n]
    out = []
    for ch in c.channels:
        pp, col = ch.peak_to_peak_linear, ch.channel
        if not pp or col not in small.nonlinear or col not in small.linear:
            continue
        keep = t <= ch.window.end_s + 1e-9
        e_big = (big.nonlinear[col].to_numpy()[:n] - big.linear[col].to_numpy()[:n])[keep] / s_big
        e_small = (small.nonlinear[col].to_numpy()[:n] - small.linear[col].to_numpy()[:n])[keep] / s_small
        share = float(np.sqrt(np.mean(((e_big - e_small) * s_big) ** 2)) / pp)
        out.append(Cause("amplitude", share,
                         f"the linear model's error is not proportional to the input: its error per degree "
                         f"of measured {f.surface} at {s_big:+.4g} deg and at {s_small:+.4g} deg (the step "
                         f"at 1/{SCALED_STEP:g}) differs by {100 * share:.2f} % of the linear peak-to-peak "
                         f"(RMS over the window); a linear model's error is proportional to the input, so "
                         f"no linear model can remove this part", (col,)))
    return out


def _window_of(run, model, sub: str, classes, rules, shortened: bool):
    """The comparison window of ``sub`` for a flown run: the phugoid window of a longitudinal run
    ends earlier where the NONLINEAR run's bank or sideslip first exceeds the strictest class's
    small-angle bound (the longitudinal model holds neither; beyond it 1 - cos a is no longer small,
    the [window] rule), or at the end of a shortened run; None: the physics' own windows."""
    if sub != "longitudinal":
        return None
    h = run.history
    t = h["t_s"].to_numpy()
    base = longitudinal_window(model, rules)
    end, by, detail = base.end_s, base.limited_by, base.detail
    if shortened or t[-1] < end:
        end, by, detail = float(t[-1]), "run_shortened", f"the run diverged over {base.end_s:.0f} s; flown {t[-1]:.0f} s"
    a_max = min(c.angle_rad for c in classes if c.name is not None)
    for col in ("phi_deg", "beta_deg"):
        over = np.nonzero(np.abs(np.radians(h[col].to_numpy())) > a_max)[0]
        if over.size and t[over[0]] < end:
            end, by = float(t[over[0]]), f"nonlinear_{col.split('_')[0]}"
            detail = (f"the nonlinear {col.split('_')[0]} reaches {math.degrees(a_max):.2f} deg (off-axis "
                      f"motion the longitudinal model does not hold)")
    if by == base.limited_by:
        return None
    return {sub: Window(0.0, end, by, detail)}


def _fly(spec, condition, ext, design, models, tol, amplitude_deg, envelope: bool) -> dict:
    """The designed step on every surface and the envelope's steps, compared with the measured
    surfaces driving the model."""
    # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.jsbsim_runner import JsbsimSimulator

    classes, rules = size_classes(tol), window_rules(tol)
    refs = {cm.reference for k, cm in ext.controls.items() if k in SURFACES}
    extra = tuple(p for p in ext.surface_derivatives if p not in refs)
    dt = design.dt_s
    steps, env, notes = [], {}, []
    with JsbsimSimulator(spec, condition, controls=ext.controls, dt_s=dt, integrators=design.integrators,
                         diagnostics=True, extra_properties=extra) as sim:
        rate = 1.0 / dt
        for surface in SURFACES:
            sub = SUBSYSTEM_OF_SURFACE[surface]
            amp = amplitude_deg
            try:      # a surface the design could not size (no Dutch roll) is not flown, with the reason
                amp = design.amplitude_of(surface) if amplitude_deg is None else amplitude_deg
                duration = _duration_s(surface, models, rules)
                cmd, run, note, short = _fly_step(sim, surface, amp, duration, rate)
            except InputError as exc:
                steps.append(_Flown(surface, InputSignal.from_degrees(surface, "step", amp or 0.0), None, None,
                                    str(exc)))
                continue
            if note:
                notes.append(note)
            label = ("altitude-coupled (measured surfaces)" if sub == "longitudinal"
                     else "lateral (measured surfaces)")
            c = compare_measured(run.history, dt, cmd, models[sub], label, classes, rules,
                                 condition_name=condition.name, input_hold=run.integrators.input_hold,
                                 windows=_window_of(run, models[sub], sub, classes, rules, short))
            windows = {sub: c.channels[0].window}
            mirror = scaled = None
            if any(k.status == "failed" for k in run_checks(c, f"{surface}_step", tol)):
                # the amplitude candidates of a failed check (_amplitude_causes): flown when one fails
                mirror = _fly_like(sim, surface, -amp, run, rate)
                small = _fly_like(sim, surface, amp / SCALED_STEP, run, rate)
                scaled = None if small is None else compare_measured(
                    small, dt, InputSignal.from_degrees(surface, "step", amp / SCALED_STEP), models[sub],
                    "scaled", classes, rules, windows=windows, input_hold=run.integrators.input_hold)
            steps.append(_Flown(surface, cmd, c, run.history, note=note, mirror=mirror, scaled=scaled))
            if not envelope:
                continue
            pts, stopped = [], ""
            for a in sorted(set(tol.envelope.amplitudes_deg) | {amp}):
                try:
                    inp, r, _, short = _fly_step(sim, surface, a, windows[sub].end_s, rate)
                except InputError as exc:
                    stopped = f"{a:g} deg: {exc}"
                    break
                if short:
                    stopped = f"{a:g} deg: the run diverged within the designed step's window"
                    break
                ce = compare_measured(r.history, dt, inp, models[sub], "envelope", classes, rules,
                                      windows=windows, input_hold=r.integrators.input_hold)
                pts.append((a, {ch.channel: ch.nrmse for ch in ce.channels}))
            env[surface] = (pts, stopped)
    return {"steps": steps, "envelope": env, "extra_properties": extra, "notes": notes}


def _envelope_entries(env: dict, tol: Tolerances) -> tuple:
    out = []
    for surface, (pts, stopped) in env.items():
        if not pts:
            continue
        for ch in pts[0][1]:
            series = [(a, e[ch]) for a, e in pts]
            tols = {name: tol.nrmse(cls, ch) for name, cls in ENVELOPE_CLASSES.items()}
            out.append(EnvelopeEntry(surface, ch, tuple(a for a, _ in series), tuple(e for _, e in series),
                                     {name: envelope_limit(series, t) for name, t in tols.items()}, tols,
                                     stopped))
    return tuple(out)


def _judge(model, ext, trim, flown: dict, models: dict, tol: Tolerances, lin_cmp):
    """The NRMSE checks of the designed steps, each failed one with its measured cause."""
    # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.excited_range import range_slopes
    from rq4verify.nonlinear.jsbsim_runner import THRUST_COLUMN, property_column

    checks, causes, candidates, slopes = [], {}, {}, {}
    for f in flown["steps"]:
        key = f"{f.surface}_step"
        sub = SUBSYSTEM_OF_SURFACE[f.surface]
        if f.comparison is None:
            for state_col in _channels(models[sub], sub):
                why = (f"the step was not flown: {f.failure}" if "amplitude is not designed" in f.failure
                       else f"the step was not flown to its end: {f.failure}")
                checks.append(not_judged_check(f"time.{key}.{state_col}.nrmse", "time_domain", "%", why))
            continue
        c = f.comparison
        mine = [_judgeable(k) for k in run_checks(c, key, tol)]
        if all(k.passed or k.not_judged for k in mine):
            checks += mine
            continue
        window_end = max(ch.window.end_s for ch in c.channels)
        ranges = excited_ranges(f.history, window_end, trim.speed_mps)
        pairs = dict(RANGE_PAIRS[sub])
        surf_ranges = {}
        for s in SURFACES:
            if SUBSYSTEM_OF_SURFACE[s] != sub:
                continue
            cm = ext.controls[s]
            v = np.radians(f.history[SURFACE_COLUMN[s]].to_numpy()) * cm.sign / cm.reference_unit_rad
            if np.ptp(v) > 0:
                surf_ranges[cm.reference] = (float(np.min(v)), float(np.max(v)))
                pairs[cm.reference] = _SURFACE_COEFFS[sub]
        rs = range_slopes(model, {**ranges, **surf_ranges}, pairs)
        slopes[key] = rs
        spans = {}
        for s in rs:
            spans[s.coefficient] = spans.get(s.coefficient, 0.0) + s.tangent_change
        cands = [_range_cause(s, spans[s.coefficient]) for s in rs]
        cands += _fcs_surface_causes(f, ext, sub, flown["extra_properties"], property_column)
        if sub == "longitudinal":
            cands += _engine_causes(f, ext, models[sub], trim, tol, THRUST_COLUMN)
        cands += _outside_schema_causes(lin_cmp, sub)
        if sub == "longitudinal":
            cands += _altitude_model_causes(c, lin_cmp)
        cands += _coupling_causes(c, ext, tol)
        cands += _unstable_plant_causes(c, models[sub], sub, lin_cmp)
        cands += _amplitude_causes(f, c)
        candidates[key] = tuple(cands)
        for k in mine:
            channel = k.name.split(".")[2]
            k2, named = with_causes(k, channel, cands)
            checks.append(k2)
            if named:
                causes[k2.name] = named
    return checks, causes, candidates, slopes


def _judgeable(check):
    """A check whose NRMSE is undefined (the linear response does not move: the measured surfaces
    did not move either) is not judged, with that reason."""
    if check.value is None or math.isfinite(check.value):
        return check
    return not_judged_check(check.name, check.stage, check.unit,
                            "the linear response is zero over the window (the measured surfaces did not move)",
                            tolerance=check.tolerance, note=check.note)


def _channels(model, sub: str) -> list:
    sys = model.longitudinal if sub == "longitudinal" else model.lateral
    return [STATE_COLUMNS[s][0] for s in short_names(sys.output_labels)]


def _fmt_var(var: str, x: float) -> str:
    if var in ("alpha", "beta"):
        return f"{math.degrees(x):.3f} deg"
    if var in ("p", "q", "r"):
        return f"{math.degrees(x):.3f} deg/s"
    if var == "V":
        return f"{x:.2f} m/s"
    return f"{x:.5g} {var.rsplit('-', 1)[-1]}"


def _range_cause(s, span: float) -> Cause:
    """The candidate a RangeSlope makes: a breakpoint, the Mach dependence, or curvature.

    Its share is the coefficient's departure from the linear model over the range relative to
    ``span``, the coefficient's whole linear change in the flight (the sum over the measured
    variables of slope x half-range): what share of the coefficient's excursion the linear
    model gets wrong. A breakpoint's: the slope jump times the half-range over ``span``.
    """
    share_dep = s.max_departure / span if span > 0 else 0.0
    where = f"{_fmt_var(s.variable, s.lower)}..{_fmt_var(s.variable, s.upper)}"
    name = f"d{s.coefficient}/d{s.variable}"
    if s.kink_at is not None:
        jump = abs(s.slope_above - s.slope_below) * s.half_range
        return Cause("breakpoint", max(share_dep, jump / span if span > 0 else 0.0),
                     f"table breakpoint of {s.coefficient}({s.variable}) at {_fmt_var(s.variable, s.kink_at)} "
                     f"inside the excited range {where}: one-sided derivatives {s.slope_below:.4g} and "
                     f"{s.slope_above:.4g} differ by {100 * s.kink_difference:.1f} %, "
                     f"{100 * jump / span if span > 0 else 0.0:.1f} % of {s.coefficient}'s linear change in the flight")
    if s.variable == "V" and s.mach_range is not None:
        return Cause("mach", share_dep,
                     f"Mach dependence over the excited speed range (Mach {s.mach_range[0]:.4f}.."
                     f"{s.mach_range[1]:.4f}): {s.coefficient} departs from its trim tangent {name} "
                     f"{s.slope_trim:.4g} by {s.max_departure:.3g}, {100 * share_dep:.1f} % of "
                     f"{s.coefficient}'s linear change in the flight")
    return Cause("curvature", share_dep,
                 f"{s.coefficient}({s.variable}) over the excited range {where} departs from its trim "
                 f"tangent {name} {s.slope_trim:.4g} by {s.max_departure:.3g}, {100 * share_dep:.1f} % of "
                 f"{s.coefficient}'s linear change in the flight")


#: The modes of each subsystem (the outside-schema terms and the plant's stability are read on them).
_SUBSYSTEM_MODES = {"longitudinal": ("short_period", "phugoid"), "lateral": ("dutch_roll", "roll", "spiral")}
#: Smallest relative mismatch of a plant model the unstable-plant rule assumes [-]: the integration
#: error of the validation integrators at the design's step (AB3: 4e-4 relative on the fastest
#: roots, [nrmse.small] of tolerances.toml).
PLANT_MISMATCH_FLOOR = 4e-4


def _outside_schema_causes(lin_cmp, sub: str) -> list:
    """Terms the data file cannot hold, measured on the complete force Jacobian: the largest change
    of the subsystem's modes each makes (relative in omega and tau, absolute in zeta)."""
    out = []
    for at in lin_cmp.attributions:
        if not at.cause.startswith("outside_schema."):
            continue
        vals = [(m, q, v) for m in _SUBSYSTEM_MODES[sub] for q, v in at.effect.get(m, {}).items() if v is not None]
        if not vals:
            continue
        m, q, v = max(vals, key=lambda x: abs(x[2]))
        out.append(Cause("outside_schema", abs(v),
                         f"terms the data file cannot hold ({at.description}): they move the {m} "
                         f"{q} by {100 * v:+.2f} %" if q != "zeta" else
                         f"terms the data file cannot hold ({at.description}): they move the {m} zeta by {v:+.4f}"))
    return out


def _coupling_causes(c, ext, tol: Tolerances) -> list:
    """The coupling of the subsystems (:func:`~rq4verify.compare.time.measured.coupled_nrmse`, the
    extraction's complete force Jacobian with the surfaces held); the share is the part of the
    check's excess over the tolerance that adding the coupling removes."""
    if ext.jacobian is None:
        return []
    dt = float(c.nonlinear["t_s"].iloc[1] - c.nonlinear["t_s"].iloc[0])
    corrected = coupled_nrmse(c, rigid_body_statespace(ext.jacobian), dt, ext.jacobian.speed_mps)
    return _removal_causes(c, tol, corrected, "coupling",
                           "coupling of the longitudinal and lateral motion (the complete force Jacobian: an "
                           "asymmetric mass, propulsive moments, cross derivatives): with the coupling's "
                           "response to the measured surfaces added")


#: NRMSE per radian of accumulated phase [-]: a sinusoid whose phase error grows linearly from 0 to
#: phi over the window differs from the linear one by RMS A phi / sqrt(6) against a peak-to-peak of
#: 2 A, i.e. NRMSE = phi / (2 sqrt 6) ~ 0.2 phi (a damping error: the same with its amplitude error).
NRMSE_PER_PHASE_RAD = 1.0 / (2.0 * math.sqrt(6.0))


def _altitude_model_causes(c, lin_cmp) -> list:
    """The altitude dependence the data file cannot hold: the extraction's altitude-coupled phugoid
    (ISA density gradient on forces and thrust) against FGLinearization's with its Alt column (also
    gravity's gradient and the coefficients' Mach change with the temperature lapse at constant true
    airspeed); the share is the NRMSE that phugoid difference accumulates over the window,
    :data:`NRMSE_PER_PHASE_RAD` x (|d omega / omega| + |d zeta|) omega T."""
    at = next((a for a in lin_cmp.attributions if a.cause == "altitude_coupling"), None)
    if at is None:
        return []
    e, f = at.measured.get("extraction_phugoid") or {}, at.measured.get("fglinearization_phugoid") or {}
    if not (e.get("wn_rad_s") and f.get("wn_rad_s")):
        return []
    T = max(ch.window.end_s for ch in c.channels)
    d_w = abs(e["wn_rad_s"] / f["wn_rad_s"] - 1.0)
    d_z = abs(e["zeta"] - f["zeta"])
    share = NRMSE_PER_PHASE_RAD * (d_w + d_z) * f["wn_rad_s"] * T
    return [Cause("altitude_model", share,
                  f"the altitude dependence the data file cannot hold (gravity's gradient, Mach with the "
                  f"temperature lapse): the extraction's altitude-coupled phugoid {e['wn_rad_s']:.5g} rad/s, "
                  f"zeta {e['zeta']:.4f} against FGLinearization's {f['wn_rad_s']:.5g} rad/s, zeta "
                  f"{f['zeta']:.4f} ({100 * d_w:.2f} %), accumulated over the {T:.0f} s window: NRMSE about "
                  f"{100 * share:.2f} %")]


def _unstable_plant_causes(c, model, sub: str, lin_cmp) -> list:
    """An open-loop plant unstable over the window: the measured surfaces hold the real airplane
    (its FCS stabilizes it), the linear plant driven by them is open loop, so a relative mismatch
    eps of the plant grows as eps e^{sigma T} against a bounded response. eps: the largest relative
    difference of the subsystem's modes between the extraction (+FCS) and FGLinearization, at least
    :data:`PLANT_MISMATCH_FLOOR`; the share is eps e^{sigma T}."""
    sys = model.longitudinal if sub == "longitudinal" else model.lateral
    labels = short_names(sys.state_labels)
    keep = [i for i, s in enumerate(labels) if s not in ("psi", "h")]
    A = np.asarray(sys.A)[np.ix_(keep, keep)]
    sigma = float(np.max(np.linalg.eigvals(A).real))
    T = max(ch.window.end_s for ch in c.channels)
    if sigma <= 0.0:
        return []
    errs = [abs(a.error) for a in lin_cmp.agreement if a.mode in _SUBSYSTEM_MODES[sub] and a.error is not None]
    eps = max(errs + [PLANT_MISMATCH_FLOOR])
    growth = math.exp(min(sigma * T, 700.0))
    return [Cause("unstable_plant", eps * growth,
                  f"the open-loop plant is unstable (largest real part {sigma:.4g} 1/s, time to double "
                  f"{math.log(2) / sigma:.1f} s): over the {T:.0f} s window a plant mismatch of {100 * eps:.2g} % "
                  f"(extraction +FCS against FGLinearization) grows {growth:.3g} x against the FCS-held airplane")]


def _fcs_surface_causes(f: _Flown, ext, sub: str, extra: tuple, property_column) -> list:
    out = []
    for s in SURFACES:
        if SUBSYSTEM_OF_SURFACE[s] != sub or s != f.surface:
            continue
        cm = ext.controls[s]
        coef = _PRIMARY[s]
        ref_d = ext.surface_derivatives.get(cm.reference, {}).get(coef)
        if ref_d is None or not ref_d.value:
            continue
        cols = {property_column(p): ext.surface_derivatives[p][coef].value for p in extra
                if coef in ext.surface_derivatives.get(p, {})}
        moved = {c: d for c, d in cols.items() if c in f.history and np.ptp(f.history[c].to_numpy()) > 0}
        if not moved:
            continue
        share = extra_surface_share(f.history, moved, SURFACE_COLUMN[s],
                                    ref_d.value * cm.sign / cm.reference_unit_rad)
        out.append(Cause("fcs_surface", share,
                         f"an FCS element: the FCS moves {', '.join(sorted(moved))} by itself during the "
                         f"{s} step; their {coef} reaches {100 * share:.1f} % of the {s}'s (the linear "
                         f"plant has no input for them)"))
    return out


def _engine_causes(f: _Flown, ext, model, trim, tol: Tolerances, thrust_column: str) -> list:
    """The engine's own dynamics: the measured thrust against the steady-state thrust law."""
    h = f.history
    if thrust_column not in h:
        return []
    prop = ext.propulsion
    law = prop["dT_dV_N_per_mps"] * h["u_mps"].to_numpy() + prop["dT_dh_N_per_m"] * h["h_m"].to_numpy()
    err = h[thrust_column].to_numpy() - law
    ac = ext.aircraft
    dT = thrust_per_throttle_N(ac, trim.speed_mps, trim.density_kg_m3)
    c = f.comparison
    corrected = thrust_corrected_nrmse(c, model, c.nonlinear["t_s"].iloc[1] - c.nonlinear["t_s"].iloc[0],
                                       err, dT)
    rms = float(np.sqrt(np.mean(err ** 2)))
    return _removal_causes(c, tol, corrected, "engine",
                           f"engine dynamics: the thrust departs from the steady-state law (dT/dV "
                           f"{prop['dT_dV_N_per_mps']:.4g} N/(m/s), dT/dh {prop['dT_dh_N_per_m']:.4g} N/m) by "
                           f"RMS {rms:.4g} N; with the measured thrust")


def _removal_causes(c, tol: Tolerances, corrected: dict, kind: str, what: str) -> list:
    """One candidate per failed channel of ``c`` that a measured correction changes
    (``corrected``: channel -> NRMSE with it): the share of the excess over the tolerance it removes."""
    out = []
    for ch in c.channels:
        t = tol.nrmse(c.size_class, ch.channel)
        new = corrected.get(ch.channel)
        if t is None or new is None or not ch.nrmse > t:
            continue
        share = max(0.0, (ch.nrmse - new) / (ch.nrmse - t))
        out.append(Cause(kind, share, f"{what}, the {ch.channel} NRMSE goes {100 * ch.nrmse:.2f} % -> "
                                      f"{100 * new:.2f} %", (ch.channel,)))
    return out
