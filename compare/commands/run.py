"""``rq4-verify run``: the main validation job and its report."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ..constants import ALL_STAGES
from ..verdicts.tolerances import default_tolerances
from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_category_argument,
                      add_condition_arguments, add_jobs_argument, add_output_arguments, add_static_argument,
                      add_tolerances_argument, condition_label, jobs_from_args, jsbsim_spec_from_args,
                      load_aircraft_arg, output_folder, print_json,
                      resolve_condition, tolerances_from_args, verdict_exit)

NAME = "run"
HELP = ("audit -> linear -> XML -> trim -> JSBSim linearization -> steps/ramps -> sweeps -> report "
        "(exit 0 all checks pass, 1 a check failed, 2 bad input, 3 a check not judged)")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--amplitude-deg", type=float, default=None,
                        help=f"surface step/ramp/doublet amplitude [deg] on every surface (default: "
                             f"per surface from the linear model, the largest whose response stays "
                             f"small, see the report's experiment design; at most "
                             f"{default_tolerances().envelope.max_amplitude_deg:g}, the top of the "
                             f"measured linearity envelope)")
    add_category_argument(parser)
    add_allow_not_judged_argument(parser)
    parser.add_argument("--sas", metavar="LOOPS", nargs="?", const="yaw,pitch", default=None,
                        help="also design, write and verify a SAS (loops, default yaw,pitch; the "
                             "rq4-verify sas job) and add its section to the report")
    add_tolerances_argument(parser)
    add_jobs_argument(parser, "independent JSBSim records (and report figures) in parallel")
    add_output_arguments(parser, "output folder: report.html, report.md, summary.json (the --json "
                                 "document), figures/, histories/ (default ./results)",
                         out_default="results")
    add_static_argument(parser)


#: The report's modules, imported while the JSBSim records fly (0.08-0.13 s of the parent's
#: time otherwise spent before the records).
REPORT_MODULES = ("rq4verify.compare.report.run_report", "rq4verify.compare.report.bode_plots",
                  "rq4verify.compare.report.fq_plots")


def run(args) -> int:
    # the job's modules imported here, not at the top: the parser stays numpy-free (--help fast)
    from ..experiments.amplitudes import check_amplitude_deg
    from ..flying.executor import ExecutorSpec
    from ..runs.pipeline import run_validation
    from ..runs.sas import parse_loops

    tol = tolerances_from_args(args)
    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        return _run_jsbsim(args, spec, tol)
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    if args.amplitude_deg is not None:
        check_amplitude_deg(args.amplitude_deg, tol)
    stages, loops = None, None
    if args.sas is not None:
        stages, loops = ALL_STAGES + ("sas",), parse_loops(args.sas)
    executor = ExecutorSpec(jobs=jobs_from_args(args))
    with output_folder(args, args.out) as out:   # locked; removed again if the run fails
        with TempDir("run") as work:
            result = run_validation(aircraft, condition, work, tolerances=tol, quiet=args.quiet,
                                    amplitude_deg=args.amplitude_deg, executor=executor,
                                    category=args.category, stages=stages, sas_loops=loops,
                                    import_meanwhile=REPORT_MODULES)
        # imported when the command runs, not at the top: keeps --help fast
        from ..report.run_report import write_report   # the report layer: imported once the job is done
        written = write_report(result, out, executor=executor, quiet=args.quiet, static=args.static)
    if args.json:
        print_json({**result.summary(), "files": {k: str(v) for k, v in written.items()
                                                  if not k.startswith(("figure:", "history:", "plotly"))}})
        return verdict_exit(args, result.checks)
    code = verdict_exit(args, result.checks, f"at {condition_label(condition)}")
    print(f"report: {written['html']}")
    return code


#: The options of the data-file job a JSBSim model's run does not take (what it is not yet).
_JSBSIM_UNSUPPORTED = {"sas": "--sas (a JSBSim model's FCS is its own; the SAS job writes the data-file "
                              "aircraft's XML)"}


def _run_jsbsim(args, spec, tol) -> int:
    """``run --aircraft jsbsim:NAME``: :func:`rq4verify.compare.runs.jsbsim_run.run_jsbsim_validation`."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.errors import InputError

    from ..report.jsbsim_report import write_jsbsim_report   # keeps --help fast
    from ..runs.jsbsim_run import run_jsbsim_validation      # keeps --help fast
    from ._jsbsim import jsbsim_condition_of                 # keeps --help fast

    for opt, what in _JSBSIM_UNSUPPORTED.items():
        if getattr(args, opt, None) is not None:
            raise InputError(f"rq4-verify run --aircraft {args.aircraft} does not take {what} yet")
    condition, source = jsbsim_condition_of(args, spec)
    with output_folder(args, args.out) as out:   # locked; removed again if the run fails
        result = run_jsbsim_validation(spec, condition, condition_source=source, tolerances=tol,
                                       amplitude_deg=args.amplitude_deg)
        written = write_jsbsim_report(result, out)
    if args.json:
        print_json({**result.summary(), "files": {k: str(v) for k, v in written.items()}})
        return verdict_exit(args, result.checks)
    code = verdict_exit(args, result.checks, f"at {condition_label(condition)}")
    print(f"report: {written['html']}")
    return code
