"""The ``rq4-verify sas`` job: design a SAS on the linear model, write it into JSBSim, verify it.

:func:`run_sas` computes and returns data (a :class:`SasResult`); the report layer
(:mod:`rq4verify.compare.report.sas_report`) draws and writes. Steps:

1. **Loop delay** of the runs: read from the integrator JSBSim flies
   (:func:`rq4verify.nonlinear.sas.loop_delay_s`, the project's own loaded model).
2. **Design** on the analytic model at the condition (:func:`rq4verify.linear.sas_design.design_sas`)
   with that delay and the actuator of the data file (or the stated default).
3. **Write and load** the SAS aircraft: no JSBSim warning; the XML read back equals the design.
4. **Modes**: the analytic closed loop at JSBSim's trimmed state vs JSBSim's
   linearization (loops open) closed with the XML's FCS, and vs ERA on closed-loop doublets
   flown in JSBSim (:func:`rq4verify.compare.experiments.experiment.closed_loop_experiment`):
   JSBSim executes the FCS itself (wiring, gains and signs, switches, Tustin filters and
   actuators, the loop's place in the frame), the independent check.
5. **Time domain**: closed-loop steps and doublets on every surface (:func:`fly_closed_loop_runs`),
   compared as the open loop is (:func:`rq4verify.compare.time.metrics.compare_run`: the
   closed-loop model offers the interface of a linear model, the same windows, one-frame input
   delay and NRMSE classes); elevator runs against the altitude-coupled closed loop. Doublets,
   and steps whose amplitude the closed-loop rule reduced
   (:func:`rq4verify.compare.experiments.amplitudes.closed_loop_amplitude_deg`), are compared
   after subtracting the run without input.
6. **Frequency**: broken-loop multisines, L(j omega), margins and crossovers
   (:mod:`rq4verify.compare.frequency.broken_loop`).
7. **Flying qualities**: MIL-F-8785C levels of the open loop and of the closed loops
   (analytic and JSBSim's); the modes the loops damp must reach Level 1.

Every verdict is made by :mod:`rq4verify.compare.verdicts` with the job's ``tolerances``. The
analytic reference carries the loop delay JSBSim's integrator implies
(:func:`rq4verify.nonlinear.sas.loop_delay_s`: half a frame with Euler body rates, none with
Adams-Bashforth), as a Pade approximant in state space and exactly in frequency.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from rq4verify._display import CHECK_COLUMNS, check_rows, frame, html_table, result_html, worst_checks
from rq4verify._tempdirs import TempDir
from rq4verify.errors import InputError
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.flying_qualities import DEFAULT_CATEGORY, flying_qualities
from rq4verify.linear.model import build_linear_model, trim_point_at
from rq4verify.linear.sas import LOOP_KINDS, SasDesign, closed_loop_model
from rq4verify.linear.margins import analytic_margins
from rq4verify.linear.sas_design import (SasDesignResult, SasTargets, closed_loop_flying_qualities,
                                         design_sas)
from rq4verify.linear.signals import SURFACES, InputSignal, divisor_output_rate_hz

from ..constants import DEFAULT_AMPLITUDE_DEG
from ..experiments.amplitudes import check_amplitude_deg, closed_loop_amplitude_deg
from ..experiments.closed_loop import KINDS, closed_loop_step, doublet_width_s, loop_excitation
from ..experiments.experiment import closed_loop_experiment
from ..frequency.broken_loop import margin_search_band, measure_broken_loop
from ..time.metrics import compare_run, excitation_ratios
from ..time.modefit import fit_roots, match_mode
from ..time.windows import lateral_duration_s, longitudinal_window
from ..verdicts.checks import Verdict
from ..verdicts.frequency import broken_loop_checks
from ..verdicts.modes import closed_loop_mode_checks, identified_checks
from ..verdicts.sas import design_checks, level_checks, load_warning_check, written_checks
from ..verdicts.time import closed_loop_checks, size_classes, window_rules
from ..verdicts.tolerances import Tolerances, default_tolerances
from .plotting import comparison_axes

__all__ = ["SasResult", "run_sas", "parse_loops", "DEFAULT_LOOPS", "analytic_at_trim", "jsbsim_loop_delay_s",
           "fly_closed_loop_runs"]

#: Loops designed when none are asked for: the yaw and pitch dampers (the roll damper is optional).
DEFAULT_LOOPS = ("yaw", "pitch")


def parse_loops(text: str | Sequence[str] | None) -> tuple:
    """``"yaw,pitch"`` -> ("yaw", "pitch"); InputError naming ``--loops`` for an unknown loop."""
    if text is None:
        return DEFAULT_LOOPS
    items = [s.strip() for s in (text.split(",") if isinstance(text, str) else text) if s.strip()]
    bad = [s for s in items if s not in LOOP_KINDS]
    if not items or bad or len(set(items)) != len(items):
        raise InputError(f"--loops must list distinct loops among {', '.join(LOOP_KINDS)} (comma-separated), "
                         f"got {text!r}")
    return tuple(items)


def jsbsim_loop_delay_s(aircraft: AircraftData, work_dir=None, dt_s: float | None = None) -> tuple:
    """The loop delay [s] (and why) of JSBSim runs of ``aircraft`` at ``dt_s`` (default: the
    default step): read from the project's own loaded model, the integrator set
    :func:`rq4verify.nonlinear.fdm.load_model` applies (:func:`rq4verify.nonlinear.sas.loop_delay_s`)."""
    from rq4verify.nonlinear.fdm import DEFAULT_DT_S, load_model   # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.sas import loop_delay_s                # JSBSim side
    with TempDir("delay") as tmp:
        model = load_model(aircraft, Path(work_dir or tmp) / "plain",
                           dt_s=DEFAULT_DT_S if dt_s is None else dt_s)
        out = loop_delay_s(model.fdm)
        del model
    return out


def analytic_at_trim(aircraft: AircraftData, condition: FlightCondition, trim, altitude_coupled: bool = False):
    """The analytic model linearized at JSBSim's trimmed state, with its density and gravity."""
    cond = FlightCondition.from_isa(condition.altitude_m, condition.speed_kt, density_kg_m3=trim.density_kg_m3,
                                    name=condition.name, gravity_mps2=trim.gravity_mps2)
    at = trim_point_at(aircraft, cond, trim.alpha_rad, trim.theta_rad, trim.elevator_rad, trim.thrust_N)
    return build_linear_model(aircraft, cond, altitude_coupled=altitude_coupled, trim=at)


def _closed(lm, design: SasDesign):
    return closed_loop_model(lm.longitudinal, lm.lateral, design, lm.aircraft, lm.trim, lm.altitude_coupled)


@dataclass(frozen=True, eq=False)
class SasResult:
    """Everything the SAS job computed (:func:`run_sas`).

    Parameters
    ----------
    aircraft : AircraftData
        The aircraft augmented.
    condition : FlightCondition
        Where it was designed and flown.
    category : str
        MIL-F-8785C Flight Phase Category of the levels (A, B, C).
    design : SasDesignResult
        The design on the analytic model at the condition (with the loop delay).
    loop_delay_s : float
        The loop delay of the JSBSim runs at ``dt_s`` [s].
    loop_delay_note : str
        Why the delay is what it is.
    written : SasDesign
        The SAS read back from the generated XML.
    jsbsim_trim : TrimResult
        JSBSim's trim of the SAS aircraft (loops open).
    analytic_closed_loop, jsbsim_closed_loop : ClosedLoopModel
        At JSBSim's trimmed state: the analytic airframe, JSBSim's linearized airframe
        (each closed with the written SAS and the loop delay).
    identified : dict
        loop -> ModeMatch (ERA on closed-loop JSBSim doublets).
    time_comparisons : tuple of RunComparison
        The closed-loop steps and doublets in JSBSim against the analytic closed loop.
    broken_loops : dict
        loop -> BrokenLoopResult (the margins measured with the loop broken in JSBSim).
    fq_open, fq_closed, fq_closed_jsbsim : FlyingQualities
        MIL-F-8785C levels: analytic open loop at the condition, the design's closed loop,
        JSBSim's linearization closed loop.
    checks : tuple of Check
        Every check of the job (``sas.*``).
    timings_s : dict
        Wall time of each step [s].
    notes : tuple of str
        What the result does not cover, in words.
    dt_s : float
        Integration step of the closed-loop time-domain and identification runs [s]
        (:func:`rq4verify.compare.experiments.closed_loop.closed_loop_step`).
    tolerances : Tolerances
        Which tolerances the checks used and where they came from.
    """

    aircraft: AircraftData
    condition: FlightCondition
    category: str
    design: SasDesignResult
    loop_delay_s: float
    loop_delay_note: str
    written: SasDesign
    jsbsim_trim: object
    analytic_closed_loop: object
    jsbsim_closed_loop: object
    identified: dict
    time_comparisons: tuple
    broken_loops: dict
    fq_open: object
    fq_closed: object
    fq_closed_jsbsim: object
    checks: tuple
    timings_s: dict = field(default_factory=dict)
    notes: tuple = ()
    dt_s: float = 1.0 / 120.0
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def loops(self) -> tuple:
        return self.design.design.loop_names

    @property
    def goals_not_reachable(self) -> tuple:
        """Design goals out of reach of the loops as built (not checks; :func:`_design_checks`)."""
        return self.design.goals_not_reachable

    def loop_summary(self, name: str) -> dict:
        """One loop's summary, as plain data (``sas.json``'s ``loops``).

        Parameters
        ----------
        name : str
            The loop (``"yaw"``, ``"pitch"``, ``"roll"``).

        Returns
        -------
        dict
            Gain [rad per rad/s], sensor, surface, washout [s], the mode open loop, analytic
            and JSBSim closed loop and identified, design and broken-loop margins, the
            flying-qualities level before and after, its failed and not-judged checks.
        """
        kind = LOOP_KINDS[name]
        lp = self.design.design.loop(name)
        mode = kind.mode

        def m(modes):
            x = getattr(modes, mode)
            return None if x is None else x.to_dict()

        bl = self.broken_loops.get(name)
        ident = self.identified.get(name)
        return {
            "gain_rad_per_rad_s": lp.gain_rad_per_rad_s, "sensor": kind.sensor, "surface": kind.surface,
            "washout_time_constant_s": lp.washout_time_constant_s,
            "gain_interval_rad_per_rad_s": (None if lp.gain_interval_rad_per_rad_s is None
                                            else list(lp.gain_interval_rad_per_rad_s)),
            "target_margin_db": self.design.loops[name].target_margin_db,
            "mode": mode,
            "open_loop": m(self.analytic_closed_loop.open_loop_modes),
            "analytic_closed_loop": m(self.analytic_closed_loop.modes),
            "jsbsim_closed_loop": m(self.jsbsim_closed_loop.modes),
            "jsbsim_identified": None if ident is None else ident.identified.to_dict(),
            "jsbsim_identified_reference": None if ident is None else ident.linear.to_dict(),
            "design_margins": self.design_margins(name).to_dict(),
            "margins": None if bl is None else {
                "linear": bl.margins_linear.to_dict(), "linear_at_lines": bl.margins_linear_lines.to_dict(),
                "jsbsim": bl.margins_measured.to_dict()},
            "flying_qualities": {"before": self.fq_open.mode(mode).level,
                                 "after": self.fq_closed.mode(mode).level,
                                 "after_jsbsim": self.fq_closed_jsbsim.mode(mode).level},
            "checks_failed": [c.name for c in self.checks if c.status == "failed" and f".{name}." in f".{c.name}."],
            "checks_not_judged": [c.name for c in self.checks
                                  if c.status == "not_judged" and f".{name}." in f".{c.name}."],
            "goals_not_reachable": [g.to_dict() for g in self.goals_not_reachable if g.loop == name],
        }

    def design_margins(self, name: str):
        """Exact margins of one loop of the design's closed loop.

        Parameters
        ----------
        name : str
            The loop (``"yaw"``, ``"pitch"``, ``"roll"``).

        Returns
        -------
        LoopMargins
            Gain [dB] and phase [deg] margins of the condition's analytic model with the loop
            delay of the runs, over the search band of the runs' step
            (:func:`rq4verify.linear.margins.analytic_margins`).
        """
        cl = self.design.closed_loop
        lo, hi = margin_search_band(self.dt_s)
        return analytic_margins(lambda w: cl.loop_frequency_response(name, w), lo, hi)

    def to_dataframe(self):
        """The checks, one row each.

        Returns
        -------
        pandas.DataFrame
            Columns :data:`rq4verify._display.CHECK_COLUMNS`.
        """
        return frame(check_rows(self.checks), CHECK_COLUMNS)

    def _repr_html_(self) -> str:
        loops = []
        for n in self.loops:
            d = self.loop_summary(n)
            row = {"loop": n, "gain_rad_per_rad_s": d["gain_rad_per_rad_s"], "mode": d["mode"]}
            for side in ("open_loop", "analytic_closed_loop", "jsbsim_closed_loop"):
                m = d[side] or {}
                row[f"{side}_zeta"] = m.get("zeta")
                row[f"{side}_wn_rad_s"] = m.get("wn_rad_s")
            loops.append(row)
        return result_html(f"rq4-verify SAS: {self.aircraft.title} at {self.condition.label}",
                           Verdict.of(self.checks),
                           [("Worst checks", html_table(check_rows(worst_checks(self.checks)), CHECK_COLUMNS[:6])),
                            ("Loops and their modes", html_table(loops))])

    def plot_step(self, surface: str, kind: str = "step"):
        """The closed-loop JSBSim and linear histories on ``surface``, drawn by the report's figure
        code (:func:`rq4verify.compare.runs.plotting.comparison_axes`).

        Parameters
        ----------
        surface : str
            ``elevator``, ``aileron`` or ``rudder``.
        kind : str
            The input's kind (``step``, ``doublet``, ...).

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
            One a channel.
        """
        return comparison_axes(self.time_comparisons, surface, kind)

    def to_dict(self) -> dict:
        """The job as plain data: the document of ``sas.json``.

        Returns
        -------
        dict
            Aircraft, condition, verdict, the loops (:meth:`loop_summary`), the loop delay, the
            design, the checks and the tolerances' provenance.
        """
        c = self.condition
        return {
            "aircraft": self.aircraft.name,
            "condition": {"name": c.name, "altitude_m": c.altitude_m, "speed_kt": c.speed_kt},
            "category": self.category, "passed": self.passed,
            **Verdict.of(self.checks).to_dict(),
            "goals_not_reachable": [g.to_dict() for g in self.goals_not_reachable],
            "loops": {n: self.loop_summary(n) for n in self.loops},
            "loop_delay_s": self.loop_delay_s, "loop_delay_note": self.loop_delay_note, "dt_s": self.dt_s,
            "design": self.design.to_dict(),
            "written_design": self.written.to_dict(),
            "jsbsim_trim": self.jsbsim_trim.to_dict(),
            "closed_loop": {"analytic": self.analytic_closed_loop.to_dict(),
                            "jsbsim_linearization": self.jsbsim_closed_loop.to_dict()},
            "identified": {k: v.to_dict() for k, v in self.identified.items()},
            "time_domain": [cmp.to_dict() for cmp in self.time_comparisons],
            "broken_loops": {k: v.to_dict() for k, v in self.broken_loops.items()},
            "flying_qualities": {"open_loop": self.fq_open.to_dict(), "closed_loop": self.fq_closed.to_dict(),
                                 "closed_loop_jsbsim": self.fq_closed_jsbsim.to_dict()},
            "checks": [k.to_dict() for k in self.checks],
            "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
            "timings_s": dict(self.timings_s), "notes": list(self.notes),
        }


def fly_closed_loop_runs(sim, models: dict, amplitude_deg: float, tol: Tolerances, condition_name: str,
                         output_rate_hz: float = 40.0) -> tuple:
    """Fly every surface x :data:`KINDS` in ``sim`` (a Simulator on the SAS aircraft, loops
    closed) and compare with ``models`` (``{"altitude-coupled": ..., "lateral": ...}``
    closed loops at ``sim``'s trim). Returns ``(comparisons, ratios)``: the RunComparisons
    and, per doublet comparison (by index), :func:`excitation_ratios`, and per run
    ``"surface.kind"`` its amplitude [deg] and why
    (:func:`rq4verify.compare.experiments.amplitudes.closed_loop_amplitude_deg`)."""
    classes, rules = size_classes(tol), window_rules(tol)
    u_tolerance = tol.nrmse(classes[0].name, "u_mps")
    out = []
    ratios = {}
    amplitudes = {}
    lon, lat = models["altitude-coupled"], models["lateral"]
    for surf in SURFACES:
        model = lon if surf == "elevator" else lat
        label = "closed loop, altitude-coupled" if surf == "elevator" else "closed loop, lateral"
        for kind in KINDS:
            kw = {"width_s": doublet_width_s(model, surf)} if kind == "doublet" else {}
            if surf == "elevator":
                duration = longitudinal_window(model, rules).end_s
            else:
                duration = lateral_duration_s(model, rules)
            amp, why = closed_loop_amplitude_deg(model, InputSignal.from_degrees(surf, kind, 1.0, **kw), duration,
                                                 sim.dt_s, amplitude_deg, u_tolerance, tol)
            amplitudes[f"{surf}.{kind}"] = (amp, why)
            inp = InputSignal.from_degrees(surf, kind, amp, **kw)
            # a doublet leaves the slow channels (u, h) almost where they were, and a step brought
            # down to a few hundredths of a degree (run_amplitude_deg) moves them little: FGTrim's
            # residual drift (growing as 1/amplitude) would be a sizeable part of them, so the
            # no-input baseline is subtracted (measured: Navion closed-loop elevator step at
            # 0.0077 deg, h NRMSE 1.67 % with the drift)
            base = kind == "doublet" or amp < amplitude_deg
            try:
                run = sim.run([inp], duration, output_rate_hz, subtract_baseline=base)
            except InputError:   # diverged: keep the part before the divergence
                run = sim.run([inp], duration / 4.0, output_rate_hz, subtract_baseline=base)
            cmp = compare_run(run.history, sim.dt_s, [inp], model, label, classes, rules,
                              condition_name=condition_name)
            if kind == "doublet":
                ratios[len(out)] = excitation_ratios(cmp, model, sim.dt_s)
            out.append(cmp)
    return tuple(out), ratios, amplitudes


def run_sas(aircraft: AircraftData, condition: FlightCondition, loops: Sequence[str] = DEFAULT_LOOPS, *,
            tolerances: Tolerances | None = None, category: str = DEFAULT_CATEGORY,
            targets: SasTargets | None = None, work_dir=None, amplitude_deg: float = DEFAULT_AMPLITUDE_DEG,
            stages: Sequence[str] = ("modes", "identified", "time_domain", "frequency")) -> SasResult:
    """Design, write and verify a SAS at ``condition`` (see the module docstring).

    Parameters
    ----------
    aircraft : AircraftData
        The aircraft to augment.
    condition : FlightCondition
        Where the SAS is designed and flown.
    loops : sequence of {"yaw", "pitch", "roll"}
        The loops to design and verify.
    tolerances : Tolerances, optional
        The checks' tolerances (default: the packaged ones); the result states which.
    category : {"A", "B", "C"}
        MIL-F-8785C Flight Phase Category.
    targets : SasTargets, optional
        The design targets (default ``SasTargets()``).
    work_dir : path, optional
        JSBSim root directories are written under it (a temporary directory if None).
    amplitude_deg : float
        Amplitude of the closed-loop steps and doublets [deg].
    stages : sequence of str
        Verification stages to run after the design and the XML: ``modes`` (always:
        the JSBSim linearization), ``identified``, ``time_domain``, ``frequency``.

    Returns
    -------
    SasResult
        The design, the written SAS read back, the closed loops on both sides and every
        check; :func:`rq4verify.compare.report.sas_report.write_sas_report` writes it.
    """
    from rq4verify.nonlinear.fdm import DEFAULT_DT_S, LogRecorder   # JSBSim side: compare/ imports without JSBSim
    from rq4verify.nonlinear.sas import (SasSimulator, airframe_linearization, load_sas_model,  # JSBSim side
                                         loop_delay_s, written_design)

    tol = tolerances or default_tolerances()
    st = tol.sas
    check_amplitude_deg(amplitude_deg, tol)
    loops = parse_loops(loops)
    timings = {}
    notes = []
    holder = TempDir("sas") if work_dir is None else None
    work = holder.path if holder is not None else Path(work_dir)
    try:
        t0 = time.perf_counter()
        # the runs' step from the closed loop's fastest root (closed_loop_step); the loop delay
        # read at that step from the loaded model (its integrators); with a delay (Euler body
        # rates) the design and so the step depend on it: designed again at the new step
        lm = build_linear_model(aircraft, condition)
        dt_s, delay_s, dres = DEFAULT_DT_S, None, None
        for _ in range(3):
            d_s, delay_note = jsbsim_loop_delay_s(aircraft, work, dt_s)
            if dres is not None and d_s == delay_s:
                break
            delay_s = d_s
            # a gain kept the closed-loop agreement tolerance off a requirement's boundary: a
            # design on a Level 1 boundary changes level on a 3e-7 difference in the closed loop
            dres = design_sas(lm, loops, targets, category, frame_delay_s=delay_s,
                              gain_margin=st.closed_loop_mode_rtol)
            step = closed_loop_step(dres.closed_loop)
            dt_s = step.value
        design = dres.design
        checks = design_checks(dres)
        notes.append(f"closed-loop runs at dt = {dt_s:.6g} s: {step.reason}")
        timings["design"] = time.perf_counter() - t0

        t0 = time.perf_counter()
        sas_dir = work / "sas"
        model = load_sas_model(aircraft, design, sas_dir, dt_s=dt_s)
        rec = LogRecorder()
        rec.records = model.log
        warn = rec.warnings()
        checks.append(load_warning_check(warn))
        written = written_design(aircraft, sas_dir)
        checks += written_checks(design, written, tol)
        written = dataclasses.replace(written, frame_delay_s=delay_s, delay_pade_order=design.delay_pade_order,
                                      condition_name=condition.name)
        lin = airframe_linearization(model, condition, design.loop_names)
        tr = lin.trim
        lm_t = analytic_at_trim(aircraft, condition, tr)
        cl_a = _closed(lm_t, design)
        cl_j = closed_loop_model(lin.longitudinal, lin.lateral, written, aircraft, lm_t.trim)
        checks += closed_loop_mode_checks(cl_a.modes, cl_j.modes, tol, "sas_modes", "jsbsim_linearization")
        timings["xml_and_linearization"] = time.perf_counter() - t0

        identified = {}
        dt_id = dt_s
        if "identified" in stages:
            t0 = time.perf_counter()
            sim = SasSimulator(aircraft, condition, sas_dir, dt_s=dt_id)
            d_id, d_note = loop_delay_s(sim.model.fdm)
            ref = _closed(analytic_at_trim(aircraft, condition, sim.trim, altitude_coupled=False),
                          dataclasses.replace(design, frame_delay_s=d_id))
            for name in design.loop_names:
                ex = closed_loop_experiment(ref, name)
                inp = InputSignal.from_degrees(ex.surface, "doublet", amplitude_deg, width_s=ex.width_s)
                rate = divisor_output_rate_hz(dt_id, ex.output_rate_hz)
                run = sim.run([inp], ex.duration_s, rate)
                t0_fit, t1_fit = ex.fit_window_s()
                roots = fit_roots(run.history, ex.channels, t0_fit, t1_fit, ex.fit_rate_hz, ex.order)
                match = match_mode(ex.mode, roots, getattr(ref.modes, ex.mode), dt_id, ex.describe(amplitude_deg))
                identified[name] = match
                checks += identified_checks({name: match}, tol, prefix=f"sas.{name}.identified",
                                            stage="sas_identified", note=lambda m: m.experiment)
            notes.append(f"identification runs at dt = {dt_id:.6g} s; loop delay there: {d_note}")
            timings["identified"] = time.perf_counter() - t0

        comparisons = ()
        if "time_domain" in stages:
            t0 = time.perf_counter()
            sim = SasSimulator(aircraft, condition, sas_dir, dt_s=dt_s)
            models = {"altitude-coupled": _closed(analytic_at_trim(aircraft, condition, sim.trim, True), design),
                      "lateral": _closed(analytic_at_trim(aircraft, condition, sim.trim, False), design)}
            comparisons, ratios, amps = fly_closed_loop_runs(sim, models, amplitude_deg, tol, condition.name)
            reduced = [f"{k} {why}" for k, (amp, why) in amps.items() if amp != amplitude_deg]
            if reduced:
                notes.append("closed-loop run amplitudes: " + "; ".join(reduced))
            time_c, unexcited = closed_loop_checks(comparisons, ratios, tol)
            checks += time_c
            if unexcited:
                notes.append("doublet channels not checked (the doublet moves them less than the "
                             "tolerance times a step does): " + "; ".join(unexcited))
            timings["time_domain"] = time.perf_counter() - t0

        broken = {}
        if "frequency" in stages:
            t0 = time.perf_counter()
            for name in design.loop_names:
                coupled = LOOP_KINDS[name].subsystem == "longitudinal"
                # the record's step also keeps the top of its band within the design bound
                exc = loop_excitation(dres.closed_loop, name, dt_s, tol)
                f_step = closed_loop_step(dres.closed_loop, float(max(exc.excitation.omega_rad_s)))
                fresh = load_sas_model(aircraft, None, sas_dir, dt_s=f_step.value)
                d_f, d_note_f = loop_delay_s(fresh.fdm)
                d_design = dataclasses.replace(design, frame_delay_s=d_f)

                def reference(trim, coupled=coupled, d_design=d_design):
                    return _closed(analytic_at_trim(aircraft, condition, trim or tr, coupled), d_design)

                res = measure_broken_loop(fresh, condition, reference, name, design.loop_names,
                                          loop_excitation(reference(None), name, float(fresh.fdm.get_delta_t()), tol),
                                          coherence_band=tol.frequency.coherence_band,
                                          coherence_min=tol.frequency.coherence_min)
                broken[name] = res
                checks += broken_loop_checks(res, tol)
                notes.append(f"{name} loop-break run at dt = {f_step.value:.6g} s: {f_step.reason}; "
                             f"loop delay there: {d_note_f}")
            timings["frequency"] = time.perf_counter() - t0

        fq_open = flying_qualities(lm, category)
        fq_closed = closed_loop_flying_qualities(dres.closed_loop, category)
        fq_jsb = closed_loop_flying_qualities(cl_j, category, source="JSBSim linearization, closed loop")
        checks += level_checks(fq_closed, design.loop_names, "analytic")
        checks += level_checks(fq_jsb, design.loop_names, "jsbsim_linearization")
        notes.append(f"loop delay of the runs: {delay_note}")
        notes.append(f"actuators: {design.actuator_source}")
        return SasResult(aircraft=aircraft, condition=condition, category=dres.category, design=dres,
                         loop_delay_s=delay_s, loop_delay_note=delay_note, written=written, jsbsim_trim=tr,
                         analytic_closed_loop=cl_a, jsbsim_closed_loop=cl_j, identified=identified,
                         time_comparisons=comparisons, broken_loops=broken, fq_open=fq_open,
                         fq_closed=fq_closed, fq_closed_jsbsim=fq_jsb, checks=tuple(checks),
                         timings_s=timings, notes=tuple(notes), dt_s=dt_s, tolerances=tol)
    finally:
        if holder is not None:
            holder.cleanup()
