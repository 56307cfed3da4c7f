"""The main validation job: audit -> linear -> XML -> trim -> linearization -> records -> checks.

:func:`run_validation` computes and returns data only (a :class:`ValidationResult`:
checks, the comparisons, histories and Bode curves); the report layer
(:func:`rq4verify.compare.report.run_report.write_report`) draws the figures and
writes the files.

One shape, as every job: plan (:mod:`rq4verify.compare.experiments`: the design and the
record plan) -> fly (:mod:`rq4verify.compare.flying`) -> analyse (where flown, and
:mod:`rq4verify.compare.runs.stages`) -> judge (:mod:`rq4verify.compare.verdicts`, with the
job's ``tolerances``) -> result. The JSBSim runs of the time-domain and frequency stages are
one plan of independent records, flown on the executor of ``sweep`` and ``batch`` (``run
--jobs N``), each record analysed in the worker that flew it; the two stages then turn the
flown records into checks. Each
step's wall time is recorded (``ValidationResult.timings_s``: ``design``, ``records``
for the flying, ``time_domain`` and ``frequency`` for the checks) and every record's
JSBSim steps (``ValidationResult.records``) for the benchmark.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from rq4verify._shutdown import check_interrupt
from rq4verify.aircraft_xml import write_aircraft
from rq4verify._display import CHECK_COLUMNS, check_rows, frame, html_table, mode_rows, result_html, worst_checks
from rq4verify.errors import Rq4VerifyError
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.audit import audit_aircraft
from rq4verify.linear.conventions import DERIVATIVE_FRAMES
from rq4verify.linear.determinacy import eigenvalue_sensitivities, mode_determinacy, sensitivity_parameters
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.flying_qualities import (DEFAULT_CATEGORY, FlyingQualities, assess, check_category,
                                               model_inputs, resolve_class)
from rq4verify.linear.model import LinearModel, build_linear_model
from rq4verify.linear.sensitivity import mode_sensitivities

from ..constants import ALL_STAGES
from ..experiments.amplitudes import check_amplitude_deg
from ..experiments.design import design_experiments
from ..experiments.plans import frequency_records, time_domain_records
from ..experiments.rules import Derived
from ..flying.executor import ExecutorSpec
from ..flying.records import FlightSource, RecordFailed, fly_records
from ..linearization import compare_linearization
from ..time.stepinfo import step_metrics
from ..verdicts.checks import Verdict
from ..verdicts.modes import linearization_checks, trim_checks
from ..verdicts.tolerances import Tolerances, default_tolerances
from .plotting import comparison_axes, figure_axes
from .sas import DEFAULT_LOOPS, run_sas
from .stages import MAIN_JOB_SWEEP, frequency_stage, time_domain_stage

__all__ = ["StageError", "ValidationResult", "FrameAnalysis", "analyse_frames", "analyse_linear",
           "run_validation", "versions"]

#: Leading drivers of each mode kept in ``summary.json`` (``sensitivities``) and the report.
SUMMARY_TOP_DRIVERS = 5


class StageError(Rq4VerifyError, RuntimeError):
    """A pipeline stage broke down numerically (e.g. a response diverged); exit code 2."""


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """Everything the main job measured (:mod:`rq4verify.compare.report.run_report` writes it).

    Parameters
    ----------
    aircraft : AircraftData
        What was validated.
    condition : FlightCondition
        Where.
    checks : tuple of Check
        Every pass/fail check, in stage order.
    audit : tuple of AuditFinding
        The data-consistency findings (:func:`rq4verify.linear.audit.audit_aircraft`).
    linear_model : LinearModel
        The analytic model at ``condition``, in ``aircraft.derivative_frame``.
    frames : tuple of FrameAnalysis
        The analytic modes and their sign determinacy in both derivative
        frames, the aircraft's first.
    jsbsim_trim : TrimResult or None
        JSBSim's trim (None if not run).
    jsbsim_modes : Modes or None
        The modes of JSBSim's linearization (None if not run).
    linearization : LinearizationComparison or None
        Analytic vs JSBSim linearization at JSBSim's trim.
    time_comparisons : tuple of RunComparison
        The checked steps and ramps (nonlinear and linear histories).
    bode_curves : dict
        ``{channel key: BodeCurves}`` of the frequency stage.
    histories : dict
        ``{name: DataFrame}`` written as CSV.
    timings_s : dict
        Wall time of each stage [s].
    notes : tuple of str
        What the run did not do, or did differently, in words.
    versions : dict
        Versions of the package and its numerical dependencies.
    flying_qualities : FlyingQualities or None
        MIL-F-8785C levels of the analytic model (:mod:`rq4verify.linear.flying_qualities`).
    identified_flying_qualities : FlyingQualities or None
        The same with the modes identified in the JSBSim runs (time-domain stage);
        n/alpha and |phi/beta| of the analytic model.
    identified_modes : dict
        ``{mode: ModeMatch}`` of the time-domain stage.
    sas : SasResult or None
        The stability-augmentation job (optional stage ``sas``;
        :mod:`rq4verify.compare.runs.sas`), its checks among ``checks``.
    sensitivities : ModeSensitivities or None
        Normalized sensitivities of every analytic mode to every derivative, mass
        property and reference coefficient, ranked (:mod:`rq4verify.linear.sensitivity`).
    design : ExperimentDesign or None
        How the records were flown (integrators, steps, fit starts, lengths, reasons).
    records : tuple of dict
        Every flown record: key, JSBSim steps, step, integrators, worker wall time [s].
    executor : dict
        Where the records flew (:meth:`ExecutorSpec.to_dict`).
    tolerances : Tolerances
        The tolerances the checks used; ``summary()`` states where they came from
        (:meth:`~rq4verify.compare.verdicts.tolerances.Tolerances.provenance`: the file, its
        SHA-256, the keys an override file set).
    """

    aircraft: AircraftData
    condition: FlightCondition
    checks: tuple
    audit: tuple
    linear_model: LinearModel
    jsbsim_trim: object | None
    jsbsim_modes: object | None
    linearization: object | None = None
    time_comparisons: tuple = ()
    bode_curves: dict = field(default_factory=dict)
    histories: dict = field(default_factory=dict)
    timings_s: dict = field(default_factory=dict)
    notes: tuple = ()
    versions: dict = field(default_factory=dict)
    flying_qualities: FlyingQualities | None = None
    identified_flying_qualities: FlyingQualities | None = None
    identified_modes: dict = field(default_factory=dict)
    sas: object | None = None
    frames: tuple = ()
    sensitivities: object | None = None     # rq4verify.linear.sensitivity.ModeSensitivities
    design: object | None = None
    records: tuple = ()
    executor: dict = field(default_factory=dict)
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)

    @property
    def jsbsim_steps(self) -> int:
        """JSBSim steps of every flown record (trim and linearization excluded)."""
        return int(sum(r["n_steps"] for r in self.records))

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def verdict(self):
        """:class:`~rq4verify.compare.verdicts.checks.Verdict`: passed, failed and not-judged counts."""
        return Verdict.of(self.checks)

    @property
    def step_metrics(self) -> tuple:
        """:class:`~rq4verify.compare.time.stepinfo.StepMetrics` of every checked step, channel by
        channel: python-control's ``step_info`` of the linear and the nonlinear response."""
        return tuple(m for c in self.time_comparisons for m in step_metrics(c))

    @property
    def determinacy(self):
        """:class:`~rq4verify.linear.determinacy.Determinacy` of the aircraft's frame (None if not run)."""
        return self.frames[0].determinacy if self.frames else None

    # --- notebook display and figures -------------------------------------------------
    def to_dataframe(self):
        """The checks, one row each.

        Returns
        -------
        pandas.DataFrame
            Columns :data:`rq4verify._display.CHECK_COLUMNS` (name, stage, status, value,
            tolerance, unit, reference, measured, not_judged, note).
        """
        return frame(check_rows(self.checks), CHECK_COLUMNS)

    def modes_dataframe(self):
        """The analytic modes beside those of JSBSim's linearization.

        Returns
        -------
        pandas.DataFrame
            One row a mode: ``wn_rad_s``, ``zeta``, ``tau_s`` and the same with ``_jsbsim``.
        """
        return frame(_modes_side_by_side(self.linear_model.modes, self.jsbsim_modes), _SIDE_BY_SIDE)

    def _repr_html_(self) -> str:
        worst = worst_checks(self.checks)
        return result_html(
            f"rq4-verify: {self.aircraft.title} at {self.condition.label}", self.verdict,
            [("Worst checks", html_table(check_rows(worst), CHECK_COLUMNS[:6])),
             ("Modes (analytic, JSBSim linearization)",
              html_table(_modes_side_by_side(self.linear_model.modes, self.jsbsim_modes), _SIDE_BY_SIDE)),
             ("Step metrics (step_info, linear / nonlinear)", html_table(
                 [{"step": m.record, "channel": m.channel, "rise_time_s": m.linear.rise_time_s,
                   "rise_time_s_nl": m.nonlinear.rise_time_s, "overshoot_pct": m.linear.overshoot_pct,
                   "overshoot_pct_nl": m.nonlinear.overshoot_pct} for m in self.step_metrics]))])

    def plot_step(self, surface: str, kind: str = "step"):
        """The JSBSim and linear histories of a step or ramp, one panel a channel, drawn by the
        report's figure code (:func:`rq4verify.compare.report.figures.time_comparison_figure`).

        Parameters
        ----------
        surface : str
            ``elevator``, ``aileron`` or ``rudder``.
        kind : str
            ``step`` or ``ramp``.

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
            One a channel (KeyError naming those there are if the record is not in the result).
        """
        return comparison_axes(self.time_comparisons, surface, kind)

    def plot_bode(self, output: str, input: str):
        """The Bode figure of ``output/input`` of the frequency stage, drawn by the report's figure
        code (:func:`rq4verify.compare.report.bode_plots.bode_figure`).

        Parameters
        ----------
        output : str
            ``u``, ``alpha``, ``theta``, ``q``, ``p``, ``r`` or ``beta``.
        input : str
            ``elevator``, ``aileron`` or ``rudder``.

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
            Magnitude, phase and coherence (KeyError naming the channels there are).
        """
        key = f"{output}_{input}"
        if key not in self.bode_curves:
            raise KeyError(f"no frequency response {output}/{input} in this result; there are "
                           f"{', '.join(k.replace('_', '/', 1) for k in self.bode_curves) or 'none (stage frequency not run)'}")
        return figure_axes("bode_figure", self.bode_curves[key])

    def summary(self) -> dict:
        """The run as plain data: the document of ``summary.json``.

        Returns
        -------
        dict
            Aircraft and derivative frame, condition and envelope, the verdict, every check,
            the tolerances' provenance, the audit, the analytic and JSBSim trims and modes,
            flying qualities, sensitivities, the experiment design, the records, executor,
            timings, notes and versions.
        """
        c = self.condition
        return {
            "aircraft": self.aircraft.name,
            "derivative_frame": self.aircraft.derivative_frame,
            "condition": {"name": c.name, "altitude_m": c.altitude_m, "speed_kt": c.speed_kt,
                          "speed_mps": c.speed_mps, "density_kg_m3": c.density_kg_m3, "mach": c.mach,
                          "outside_envelope": c.outside_envelope},
            "envelope": self.aircraft.data_envelope.to_dict(),
            "passed": self.passed,
            **self.verdict.to_dict(),
            "checks": [k.to_dict() for k in self.checks],
            "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
            "audit": [a.to_dict() for a in self.audit],
            "analytic": self.linear_model.to_dict(),
            "determinacy": None if self.determinacy is None else self.determinacy.to_dict(),
            "frames": {f.frame: f.to_dict() for f in self.frames},
            "jsbsim": {"trim": None if self.jsbsim_trim is None else self.jsbsim_trim.to_dict(),
                       "modes": None if self.jsbsim_modes is None else self.jsbsim_modes.to_dict()},
            "flying_qualities": {
                "analytic": None if self.flying_qualities is None else self.flying_qualities.to_dict(),
                "jsbsim_identified": (None if self.identified_flying_qualities is None
                                      else self.identified_flying_qualities.to_dict())},
            "identified_modes": {k: m.to_dict() for k, m in self.identified_modes.items()},
            "step_metrics": [m.to_dict() for m in self.step_metrics],
            "sensitivities": (None if self.sensitivities is None
                              else self.sensitivities.to_dict(top=SUMMARY_TOP_DRIVERS)),
            "experiment_design": None if self.design is None else self.design.to_dict(),
            "integrators": None if self.design is None else self.design.integrators.to_dict(),
            "jsbsim_steps": self.jsbsim_steps,
            "records": [dict(r) for r in self.records],
            "executor": dict(self.executor),
            "timings_s": dict(self.timings_s),
            "notes": list(self.notes),
            "versions": dict(self.versions),
            **({} if self.sas is None else {"sas": self.sas.to_dict()}),
        }


#: Columns of :meth:`ValidationResult.modes_dataframe`.
_SIDE_BY_SIDE = ("mode", "wn_rad_s", "wn_rad_s_jsbsim", "zeta", "zeta_jsbsim", "tau_s", "tau_s_jsbsim")


def _modes_side_by_side(analytic, jsbsim) -> list[dict]:
    other = {r["mode"]: r for r in (mode_rows(jsbsim) if jsbsim is not None else [])}
    return [{"mode": r["mode"], **{k + sfx: src.get(k) for k in ("wn_rad_s", "zeta", "tau_s")
                                   for sfx, src in (("", r), ("_jsbsim", other.get(r["mode"], {})))}}
            for r in mode_rows(analytic)]


@dataclass(frozen=True, eq=False)
class FrameAnalysis:
    """The analytic model's modes in one derivative frame and whether the data fix their signs."""

    frame: str
    modes: object          # rq4verify.linear.modes.Modes
    determinacy: object    # rq4verify.linear.determinacy.Determinacy

    def to_dict(self) -> dict:
        return {"frame": self.frame, "modes": self.modes.to_dict(),
                "determinacy": self.determinacy.to_dict()}


def analyse_frames(aircraft: AircraftData, condition: FlightCondition,
                   model: LinearModel | None = None, sensitivities=None) -> tuple[FrameAnalysis, ...]:
    """Modes and sign determinacy in the aircraft's derivative frame and in the other one.

    ``model`` and ``sensitivities`` (:class:`~rq4verify.linear.determinacy.EigenvalueSensitivities`),
    when given, are those of the aircraft's own frame and are reused there.
    """
    out = []
    for frame in sorted(DERIVATIVE_FRAMES, key=lambda f: f != aircraft.derivative_frame):
        ac = aircraft.with_derivative_frame(frame)
        own = frame == aircraft.derivative_frame
        lm = model if (model is not None and own) else build_linear_model(ac, condition)
        out.append(FrameAnalysis(frame, lm.modes, mode_determinacy(
            ac, condition, model=lm, sensitivities=sensitivities if own else None)))
    return tuple(out)


def analyse_linear(aircraft: AircraftData, condition: FlightCondition):
    """The main job's linear stage: the analytic model, both frames (:func:`analyse_frames`) and
    the ranked mode sensitivities (:func:`rq4verify.linear.sensitivity.mode_sensitivities`), one
    set of eigenvalue sensitivities serving the determinacy and the ranking."""
    model = build_linear_model(aircraft, condition)
    sens = eigenvalue_sensitivities(aircraft, condition, derivatives=sensitivity_parameters(aircraft),
                                    model=model)
    return (model, analyse_frames(aircraft, condition, model, sensitivities=sens),
            mode_sensitivities(aircraft, condition, sensitivities=sens))


def versions() -> dict:
    """Versions of the package and its numerical dependencies."""
    from importlib import metadata

    out = {"python": sys.version.split()[0]}
    for dist in ("rq4-verify", "jsbsim", "control", "numpy", "scipy", "pandas", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


class _StageRunner:
    """Runs the selected stages: times each and turns numerical breakdowns into StageError."""

    def __init__(self, selected: tuple[str, ...], condition: FlightCondition):
        self.selected = selected
        self.condition = condition
        self.timings_s: dict[str, float] = {}

    def __call__(self, name: str, fn: Callable[[], object], always: bool = False):
        """``fn()`` if stage ``name`` is selected or ``always`` (else None)."""
        if name not in self.selected and not always:
            return None
        check_interrupt()       # a safe point between stages (rq4verify._shutdown)
        t0 = time.perf_counter()
        try:
            with np.errstate(over="raise"):   # an overflow means a diverged response: fail cleanly
                return fn()
        except Rq4VerifyError:
            raise
        except (ArithmeticError, ValueError) as exc:   # numerical breakdown, e.g. a diverged response
            if isinstance(exc, RecordFailed):   # the stage the record belongs to
                name = _stage_of_record(exc.key)
            c = self.condition
            raise StageError(f"stage '{name}' failed at {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt "
                             f"({type(exc).__name__}: {exc}); the response may have diverged: try a "
                             f"smaller --amplitude-deg") from exc
        finally:
            self.timings_s[name] = self.timings_s.get(name, 0.0) + time.perf_counter() - t0


def _stage_of_record(key: str) -> str:
    """The stage a record of the plan belongs to, from its key's prefix."""
    return "frequency" if key.startswith(("frequency/", "sinestream/")) else "time_domain"


def _write_xml(aircraft: AircraftData, jsb_dir: Path):
    return write_aircraft(aircraft, jsb_dir)


def _jsbsim_trim(aircraft: AircraftData, condition: FlightCondition, jsb_dir: Path):
    from rq4verify.nonlinear.fdm import load_model   # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.trim import trim_fdm    # JSBSim side
    model = load_model(aircraft, jsb_dir, write=not (jsb_dir / "aircraft").exists())
    return trim_fdm(model, condition)


def _linearization(aircraft: AircraftData, condition: FlightCondition, jsb_dir: Path):
    return compare_linearization(aircraft, condition, root_dir=jsb_dir)


def _record_lengths(specs) -> dict:
    return {s.key: Derived(s.duration_s, "s", s.params.get("length_reason", "")) for s in specs}


def _record_steps(specs) -> dict:
    """``{key: Derived}``: the integration step of each frequency record, with its reason."""
    return {s.key: s.params["step"] for s in specs if "step" in s.params}


def run_validation(aircraft: AircraftData, condition: FlightCondition, work_dir: str | Path, *,
                   tolerances: Tolerances | None = None, quiet: bool = True, amplitude_deg: float | None = None,
                   stages: tuple[str, ...] | None = None, executor=None,
                   category: str = DEFAULT_CATEGORY, sas_loops: tuple[str, ...] | None = None,
                   import_meanwhile: tuple[str, ...] = ()) -> ValidationResult:
    """Run the whole validation at one condition.

    Parameters
    ----------
    aircraft : AircraftData
        The data file (:func:`~rq4verify.linear.aircraft_data.load_aircraft`).
    condition : FlightCondition
        Where to validate, inside the data's envelope (or marked outside it).
    work_dir : path
        Where the JSBSim aircraft is written (``work_dir/jsbsim``).
    tolerances : Tolerances, optional
        Every acceptance number of the checks, and the size classes and windows the
        comparisons are measured with (default: the packaged ``compare/data/tolerances.toml``;
        ``Tolerances.load_overrides(path)`` for a partial file of your own). The result states
        which were used (``ValidationResult.tolerances``).
    quiet : bool
        No progress bar.
    amplitude_deg : float, optional
        Amplitude of the surface steps, ramps and doublets [deg] on every surface
        (default: per surface from the linear model,
        :func:`rq4verify.compare.experiments.amplitudes.input_amplitudes`); the NRMSE class follows the
        size of the response (``[nrmse]`` of ``compare/data/tolerances.toml``).
    stages : tuple of str, optional
        Subset of :data:`rq4verify.compare.constants.KNOWN_STAGES` (default: ALL_STAGES; the
        optional ``sas`` stage runs the stability-augmentation job with ``sas_loops``).
    executor : ExecutorSpec, optional
        Where the JSBSim records fly (default: this process); the results do not depend
        on it.
    category : str
        MIL-F-8785C Flight Phase Category of the flying-qualities levels (A, B, C).
    sas_loops : tuple of str, optional
        The loops of the optional ``sas`` stage (``"yaw"``, ``"pitch"``, ``"roll"``;
        default :data:`rq4verify.compare.runs.sas.DEFAULT_LOOPS`).
    import_meanwhile : tuple of str
        Modules the caller needs afterwards (the report's), imported while local workers fly
        the records (:func:`rq4verify.compare.flying.executor.run_tasks`).

    Returns
    -------
    ValidationResult
        Data only; :func:`rq4verify.compare.report.run_report.write_report` writes
        the report and its figures.
    """
    tol = tolerances or default_tolerances()
    category = check_category(category)
    if amplitude_deg is not None:
        check_amplitude_deg(amplitude_deg, tol)
    selected = stages or ALL_STAGES
    executor = executor or ExecutorSpec()
    run = _StageRunner(selected, condition)
    jsb_dir = Path(work_dir) / "jsbsim"
    checks, notes, histories = [], [], {}
    audit = run("audit", lambda: audit_aircraft(aircraft, condition)) or []
    lm, frames, sens = (run("linear", lambda: analyse_linear(aircraft, condition))
                        or (build_linear_model(aircraft, condition), (), None))
    run("xml", lambda: _write_xml(aircraft, jsb_dir))
    jtrim = run("trim", lambda: _jsbsim_trim(aircraft, condition, jsb_dir))
    if jtrim is not None:
        checks += trim_checks(lm.trim, jtrim, tol)
    lin = run("linearization", lambda: _linearization(aircraft, condition, jsb_dir))
    if lin is not None:
        checks += linearization_checks(lin, tol)
    flying = [s for s in ("time_domain", "frequency") if s in selected]
    design, flown_records, time_res, freq_res = None, {}, None, None
    if flying:
        design = run("design", lambda: design_experiments(
            build_linear_model(aircraft, condition, altitude_coupled=True), tol, amplitude_deg=amplitude_deg),
            always=True)
        if jtrim is None and "time_domain" in flying:
            jtrim = _jsbsim_trim(aircraft, condition, jsb_dir)
        specs, bands, deferred = [], {}, None
        if "time_domain" in flying:
            specs += run("time_domain", lambda: time_domain_records(aircraft, condition, design, jtrim,
                                                                    amplitude_deg, tol))
        if "frequency" in flying:
            try:
                bands, fspecs = run("frequency", lambda: frequency_records(
                    build_linear_model(aircraft, condition), MAIN_JOB_SWEEP, design, tol))
                specs += fspecs
            except Rq4VerifyError as exc:   # reported after the time-domain stage, in stage order
                deferred, flying = exc, [s for s in flying if s != "frequency"]
        design = dataclasses.replace(design, record_length_s=_record_lengths(specs),
                                     frequency_record_dt=_record_steps(specs))
        source = FlightSource(aircraft, condition, str(jsb_dir))
        flown_records = run("records", lambda: fly_records(specs, source, executor, quiet=quiet,
                                                           desc="rq4-verify run",
                                                           import_meanwhile=import_meanwhile),
                            always=True)
        time_res = run("time_domain", lambda: time_domain_stage(aircraft, condition, design, flown_records,
                                                                jtrim, tol))
        if deferred is not None:
            raise deferred
        if "frequency" in flying:
            freq_res = run("frequency", lambda: frequency_stage(aircraft, condition, design,
                                                                flown_records, bands, tol))
        for res in (time_res, freq_res):
            if res is not None:
                checks += list(res.checks)
                histories.update(res.histories)
                notes += list(res.notes)
    records = tuple({"key": f.spec.key, "n_steps": f.n_steps, "dt_s": f.spec.dt_s,
                     "integrators": list(f.spec.integrators.codes), "duration_s": f.spec.duration_s,
                     "shortened": f.shortened, "wall_s": f.wall_s, "started_at": f.started_at,
                     "pid": f.pid}
                    for f in flown_records.values())
    sas = run("sas", lambda: _sas(aircraft, condition, Path(work_dir) / "sas", sas_loops, category,
                                  amplitude_deg, tol))
    if sas is not None:
        checks += list(sas.checks)
    identified = {} if time_res is None else dict(time_res.identified_modes)
    fq, fq_id = _flying_qualities(lm, category, identified)
    return ValidationResult(
        aircraft=aircraft, condition=condition, checks=tuple(checks), audit=tuple(audit),
        linear_model=lm, jsbsim_trim=jtrim, jsbsim_modes=None if lin is None else lin.jsbsim_modes,
        linearization=lin, time_comparisons=() if time_res is None else time_res.comparisons,
        bode_curves={} if freq_res is None else freq_res.bode_curves, histories=histories,
        timings_s=run.timings_s, notes=tuple(notes), versions=versions(), design=design,
        records=records, executor=executor.to_dict(), flying_qualities=fq,
        identified_flying_qualities=fq_id, identified_modes=identified, frames=frames,
        sensitivities=sens, sas=sas, tolerances=tol)


def _sas(aircraft, condition, work: Path, loops, category: str, amplitude_deg: float | None, tol: Tolerances):
    """The optional ``sas`` stage: :func:`rq4verify.compare.runs.sas.run_sas`."""
    kw = {} if amplitude_deg is None else {"amplitude_deg": amplitude_deg}
    return run_sas(aircraft, condition, loops or DEFAULT_LOOPS, category=category, work_dir=work,
                   tolerances=tol, **kw)


def _flying_qualities(lm: LinearModel, category: str, identified: dict):
    """MIL-F-8785C levels of the analytic model and of the modes identified in the JSBSim runs.

    The identified short period, phugoid, Dutch roll and roll replace the model's
    (the spiral is not identified: the model's stays); n/alpha and |phi/beta| are the
    analytic model's, which JSBSim's linearization matches to 3e-6.
    """
    cls = resolve_class(lm.aircraft)
    inputs = model_inputs(lm)
    fq = assess(inputs, cls, category)
    if not identified:
        return fq, None
    ident = inputs.with_modes({k: m.identified for k, m in identified.items()},
                              source="modes identified in JSBSim runs (ERA; the phugoid flies through "
                                     "the density gradient); n/alpha, |phi/beta| and the spiral of the "
                                     "analytic model")
    return fq, assess(ident, cls, category)
