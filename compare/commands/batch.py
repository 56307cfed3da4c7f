"""``rq4-verify batch CONFIG.toml``: run a list of validation cases, one summary table."""

from __future__ import annotations

import sys

from ._common import (add_allow_not_judged_argument, add_output_arguments, add_static_argument,
                      add_tolerances_argument, output_folder, print_json, tolerances_from_args)
from .sweep import add_executor_arguments, add_verify_reused_argument, executor_from_args, verification_lines

NAME = "batch"
HELP = ("run the validation cases of a TOML file (aircraft x condition x input set x amplitude; "
        "see examples/batch.toml) and write batch.csv/.html and a report folder per case "
        "(exit 0 every case passes, 1 one fails, 2 bad input, 3 one is not judged or outside the "
        "data's envelope)")


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG.toml",
                        help="batch configuration (format: examples/batch.toml and the docstring of "
                             "compare/runs/batch.py)")
    add_executor_arguments(parser)
    add_verify_reused_argument(parser, "cases")
    add_tolerances_argument(parser)
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser, "output folder: batch.csv, batch.json (the --json document), batch.html "
                                 "and cases/<case>/ (default ./batch)", out_default="batch")
    add_static_argument(parser)


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from ..report.batch_report import write_batch
    from ..runs.batch import load_batch_config, run_batch
    from ..flying.executor import probe_scheduler

    # imported when the command runs, not at the top: keeps --help fast
    from ..report.batch_report import case_report_writer

    tol = tolerances_from_args(args)
    config = load_batch_config(args.config, tol)
    executor = executor_from_args(args)
    if executor.kind == "dask":
        probe_scheduler(executor.scheduler)   # before anything is written
    with output_folder(args, args.out) as out:
        result = run_batch(config, out, tolerances=tol, report=case_report_writer(args.static), executor=executor,
                           quiet=args.quiet, verify_reused=args.verify_reused)
        written = write_batch(result, out)
    if args.json:
        print_json({**result.to_dict(), "files": {k: str(v) for k, v in written.items()}})
    else:
        c = result.counts()
        verified, differ = verification_lines(result.n_verified, result.verification_failures)
        print(f"{result.verdict.word}: {len(result.results)} cases: {c['passed']} passed, "
              f"{c['failed']} failed, {c['not_judged']} not judged, {c['outside_data_envelope']} outside "
              f"the data's envelope, {c['no_trim']} no trim, {c['error']} error; computed "
              f"{len(result.results) - result.n_reused}, reused {result.n_reused}{verified} "
              f"({result.wall_time_s:.1f} s on {executor.describe()})")
        for line in differ:
            print(line, file=sys.stderr)
        print(f"table: {written['csv']}")
        print(f"report: {written['html']}")
    for r in result.results:
        if not r.passed:
            print(f"  {r.status.upper()} {r.case.case_id}: {r.reason}", file=sys.stderr)
    return result.verdict.exit_code(args.allow_not_judged)
