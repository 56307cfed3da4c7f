"""``rq4-verify steps``: nonlinear steps and ramps against the linear transfer functions."""

from __future__ import annotations

from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_condition_arguments,
                      add_jobs_argument, add_output_arguments, add_tolerances_argument, condition_label,
                      jobs_from_args, jsbsim_spec_from_args, load_aircraft_arg, output_folder, print_json,
                      resolve_condition, tolerances_from_args, verdict_exit, write_json_document)

NAME = "steps"
HELP = ("JSBSim step/ramp responses vs the linear models: NRMSE, peak, steady value per channel "
        "(exit 0 every checked channel within its tolerance, 1 one is not (FAIL rows), 2 bad input, "
        "3 a channel not judged: its response is beyond every NRMSE class)")

def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--amplitude-deg", type=float, default=None,
                        help="input amplitude [deg] (step height, ramp plateau at 10 s); default: per "
                             "surface from the linear model, as rq4-verify run chooses it")
    add_output_arguments(parser, "also write steps.json (the --json document), CSV histories and SVG "
                                 "comparison plots into DIR")
    add_tolerances_argument(parser)
    add_jobs_argument(parser, "independent JSBSim runs")
    add_allow_not_judged_argument(parser)


def write_outputs(comparisons, out_dir) -> list:
    """CSV histories and comparison figures (:data:`rq4verify.compare.report.style.FIGURE_FORMAT`),
    written atomically; returns the paths."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify._io import OutputSet
    from rq4verify.compare.report.figures import time_comparison_figure
    from rq4verify.compare.report.style import FIGURE_FORMAT, figure_bytes

    paths = []
    with OutputSet(out_dir, command="steps") as files:   # all or none; every path checked to stay inside out_dir
        for c in comparisons:
            stem = f"{c.condition_name}_{c.label.replace(' ', '_')}_{c.model_label}"
            merged = c.nonlinear.merge(c.linear, on="t_s", suffixes=("", "_linear"))
            paths.append(files.write_text(f"{stem}.csv", merged.to_csv(index=False)))
            paths.append(files.write_bytes(f"{stem}.{FIGURE_FORMAT}",
                                            figure_bytes(time_comparison_figure(c))))
    return paths


def _document(condition, comparisons, checks, tol, **extra) -> tuple:
    """The ``--json`` document (``extra``, a JSBSim model's aircraft, causes and feedback, before
    the comparisons) and the amplitude per surface [deg]."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.verdicts.checks import Verdict
    verdict = Verdict.of(checks)
    amps = {c.surface: c.amplitude_deg for c in comparisons}
    doc = {"condition": condition.to_dict(), "amplitude_deg": amps, "passed": verdict.passed,
           **verdict.to_dict(), "tolerances": tol.provenance(), "checks": [k.to_dict() for k in checks],
           **extra, "comparisons": [c.to_dict() for c in comparisons]}
    return doc, amps


def _written(args, doc, comparisons) -> bool:
    """Write ``--out`` (histories, figures, steps.json) and print ``--json``; True when the
    document was printed (the caller returns the exit code)."""
    if args.out:
        with output_folder(args, args.out) as out:
            write_outputs(comparisons, out)
            write_json_document(args, doc, out)
    if args.json:
        print_json(doc)
        return True
    return False


def run(args) -> int:
    # imported here, not at the top: the parser stays numpy-free (--help fast)
    from rq4verify.compare.flying.executor import ExecutorSpec
    from rq4verify.compare.report.tables import format_table
    from rq4verify.compare.runs.flights import fly_steps
    from rq4verify.compare.time.steps import UNCHECKED_MODELS

    tol = tolerances_from_args(args)
    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        return _steps_jsbsim(args, spec, tol)
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    flight = fly_steps(aircraft, condition, args.amplitude_deg, tolerances=tol,
                       executor=ExecutorSpec(jobs=jobs_from_args(args)), quiet=args.quiet)
    comparisons = flight.comparisons
    checks = list(flight.checks)
    doc, amps = _document(condition, comparisons, checks, tol)
    if _written(args, doc, comparisons):
        return verdict_exit(args, checks)
    print(f"{aircraft.title} at {condition_label(condition)}, "
          "inputs " + ", ".join(f"{s} {a:g} deg" for s, a in amps.items()) + " (ramps reach it at 10 s)")
    print("NRMSE = RMS(nonlinear - linear) / peak-to-peak(linear) over the window\n")
    print(format_table(comparisons, tol, unchecked_models=UNCHECKED_MODELS))
    print(f"\n{', '.join(UNCHECKED_MODELS)} rows: shown for comparison, not checked (the constant-"
          f"density model misses the phugoid of a run through the density gradient; the "
          f"elevator channels are checked against the altitude-coupled model, as in run)\n")
    return verdict_exit(args, checks, f"at {condition_label(condition)}", "checked channels")


def _steps_jsbsim(args, spec, tol) -> int:
    """``steps --aircraft jsbsim:NAME``: the designed step on each surface command of the model, as
    ``run`` flies it (:func:`rq4verify.compare.runs.jsbsim_run.run_jsbsim_validation`, without the
    linearity envelope), against the extracted bare airframe driven by the measured surfaces; each
    failed channel with its measured cause. The channel checks decide the exit code."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.report.tables import format_table
    from rq4verify.compare.runs.jsbsim_run import run_jsbsim_validation

    from ._jsbsim import jsbsim_condition_of   # keeps --help fast (it pulls in JSBSim)
    condition, source = jsbsim_condition_of(args, spec)
    result = run_jsbsim_validation(spec, condition, condition_source=source, tolerances=tol,
                                   amplitude_deg=args.amplitude_deg, envelope=False)
    comparisons = result.comparisons
    checks = [k for k in result.checks if k.stage == "time_domain"]
    doc, amps = _document(condition, comparisons, checks, tol, aircraft=result.model, condition_source=source,
                          causes={k: [x.to_dict() for x in v] for k, v in result.causes.items()},
                          feedback=result.feedback, notes=list(result.notes))
    if _written(args, doc, comparisons):
        return verdict_exit(args, checks)
    print(f"{result.model} at {condition_label(condition)} ({source}), commanded steps "
          + ", ".join(f"{s} {a:g} deg" for s, a in amps.items()) + " through the model's FCS")
    print("NRMSE = RMS(nonlinear - linear) / peak-to-peak(linear) over the window; the linear model is "
          "the extracted bare airframe driven by the measured surfaces\n")
    print(format_table(comparisons, tol))
    for note in result.notes:
        print(f"note: {note}")
    print()
    return verdict_exit(args, checks, f"at {condition_label(condition)}", "checked channels")
