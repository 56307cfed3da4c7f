"""``rq4-verify batch CONFIG.toml``: run a list of validation cases, one summary table."""

from __future__ import annotations

import sys

from ._common import add_output_arguments, output_folder, print_json
from .sweep import add_executor_arguments, executor_from_args

NAME = "batch"
HELP = ("run the validation cases of a TOML file (aircraft x condition x input set x amplitude; "
        "see examples/batch.toml) and write batch.csv/.html and a report folder per case "
        "(exit 0 every case passes, 1 one does not, 2 bad input)")


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG.toml", help="batch configuration (format: compare/batch.py)")
    add_executor_arguments(parser)
    add_output_arguments(parser, "output folder: batch.csv, batch.json (the --json document), batch.html "
                                 "and cases/<case>/ (default ./batch)", out_default="batch")


def run(args) -> int:
    from ..report.batch_report import write_batch
    from ..runs.batch import load_batch_config, run_batch
    from ..flying.executor import probe_scheduler

    config = load_batch_config(args.config)
    executor = executor_from_args(args)
    if executor.kind == "dask":
        probe_scheduler(executor.scheduler)   # before anything is written
    with output_folder(args, args.out) as out:
        result = run_batch(config, out, executor=executor, quiet=args.quiet)
        written = write_batch(result, out)
    if args.json:
        print_json({**result.to_dict(), "files": {k: str(v) for k, v in written.items()}})
    else:
        c = result.counts()
        print(f"{'PASS' if result.passed else 'FAIL'}: {len(result.results)} cases: {c['passed']} passed, "
              f"{c['failed']} failed, {c['no_trim']} no trim, {c['error']} error; computed "
              f"{len(result.results) - result.n_reused}, reused {result.n_reused} "
              f"({result.wall_time_s:.1f} s on {executor.describe()})")
        print(f"table: {written['csv']}")
        print(f"report: {written['html']}")
        for r in result.results:
            if not r.passed:
                print(f"  {r.status.upper()} {r.case.case_id}: {r.reason}", file=sys.stderr)
    return 0 if result.passed else 1
