"""``rq4-verify fleet``: every model of a JSBSim root, each at its own airborne condition, one table."""

from __future__ import annotations

import sys

from ._common import (add_allow_not_judged_argument, add_output_arguments, add_tolerances_argument,
                      output_folder, print_json, tolerances_from_args)
from .sweep import add_executor_arguments, add_verify_reused_argument, executor_from_args, verification_lines

NAME = "fleet"
HELP = ("verify every model of the installed jsbsim package (or of --jsbsim-root) at its own airborne "
        "condition: load, trim, the extraction against FGLinearization, the checks; write "
        "fleet.csv, .html, .json and .md (exit 0 every model passed, 1 one failed, 2 bad input, 3 one is "
        "not judged or was not verified, with its reason)")


def add_arguments(parser):
    parser.add_argument("--jsbsim-root", metavar="DIR", default=None,
                        help="a JSBSim root of one's own (the folder holding aircraft/NAME/NAME.xml); "
                             "default: the installed jsbsim package's fleet")
    parser.add_argument("--models", metavar="A,B,...", default=None,
                        help="only these models of the root (comma-separated; an unknown name is "
                             "refused with the closest names)")
    add_executor_arguments(parser)
    add_verify_reused_argument(parser, "models")
    add_tolerances_argument(parser)
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser, "output folder: fleet.csv, fleet.json (the --json document), fleet.html, "
                                 "fleet.md (the short table) and models/<name>/model.json, what a re-run "
                                 "reuses (default ./fleet)", out_default="fleet")


def _names(text):
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        # imported when the command runs, not at the top: keeps --help fast
        from rq4verify.linear.errors import InputError
        raise InputError(f"--models {text!r}: give model names separated by commas (e.g. 737,c172x)")
    return names


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from ..flying.executor import probe_scheduler
    from ..report.fleet_report import write_fleet
    from ..runs.fleet import fleet_models, reason_histogram, run_fleet

    tol = tolerances_from_args(args)
    models = fleet_models(args.jsbsim_root, _names(args.models))   # bad names: exit 2 before any write
    executor = executor_from_args(args)
    if executor.kind == "dask":
        probe_scheduler(executor.scheduler)   # before anything is written
    with output_folder(args, args.out) as out:
        result = run_fleet(models, out, tolerances=tol, executor=executor, quiet=args.quiet,
                           verify_reused=args.verify_reused)
        written = write_fleet(result, out)
    if args.json:
        print_json({**result.to_dict(), "files": {k: str(v) for k, v in written.items()}})
    else:
        c = result.counts()
        verified, differ = verification_lines(result.n_verified, result.verification_failures)
        print(f"{result.verdict.word}: {len(result.results)} models: "
              + ", ".join(f"{n} {s.replace('_', ' ')}" for s, n in c.items() if n)
              + f"; computed {len(result.results) - result.n_reused}, reused {result.n_reused}{verified} "
              f"({result.wall_time_s:.1f} s on {executor.describe()}; JSBSim {result.jsbsim_version})")
        for line in differ:
            print(line, file=sys.stderr)
        for h in reason_histogram(result.results):
            if h.status != "passed":
                print(f"  {len(h.models):3d} {h.status}: {h.reason}")
        print(f"table: {written['csv']}")
        print(f"report: {written['html']}")
    for r in result.results:
        if r.status != "passed":
            print(f"  {r.status.upper()} {r.model.name}: {r.reason}", file=sys.stderr)
    return result.verdict.exit_code(args.allow_not_judged)
