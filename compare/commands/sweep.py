"""``rq4-verify sweep``: trim, linearize and compare modes over an altitude x speed grid."""

from __future__ import annotations

import sys

from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_category_argument,
                      add_output_arguments, add_tolerances_argument, jsbsim_spec_from_args, output_folder,
                      print_json, refuse_jsbsim_model, tolerances_from_args)

NAME = "sweep"
HELP = ("trim sweep over an altitude x speed grid: analytic and JSBSim trim, linearization and "
        "modes at every point; sweep.csv/.html and figures; resumable "
        "(exit 0 every trimmed point validated, 1 one fails a check, 2 bad input, 3 one is not "
        "judged or outside the data's envelope)")


def add_executor_arguments(parser) -> None:
    """--jobs and --scheduler (shared with ``batch`` and ``uncertainty``)."""
    # imported when the command runs, not at the top: keeps --help fast
    from ..flying.executor import default_jobs
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help=f"local worker processes (default {default_jobs()}: the usable CPUs, at most 8; "
                             f"for sweeps of fewer than {SERIAL_BELOW_POINTS} points 1, as starting "
                             f"workers costs more than it saves)")
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="run on the Dask cluster of this scheduler (tcp://host:8786) instead")


def add_verify_reused_argument(parser, what: str) -> None:
    """``--verify-reused N`` (sweep and batch: their caches)."""
    parser.add_argument("--verify-reused", type=_count, default=0, metavar="N",
                        help=f"compute N of the reused {what}, drawn at random, again and fail (exit 1) "
                             f"if one differs from what was stored (default 0; a reused {what[:-1]}'s "
                             f"verdict is always derived again from its values)")


def _count(text: str) -> int:
    import argparse
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}")
    return n


def verification_lines(n_verified: int, failures) -> tuple[str, list[str]]:
    """The summary's words on ``--verify-reused`` and the stderr lines of the differences."""
    if not n_verified:
        return "", []
    if not failures:
        return f"; {n_verified} reused computed again: all the same", []
    return (f"; {n_verified} reused computed again: {len(failures)} DIFFER",
            [f"  REUSED DIFFERS {f}" for f in failures])


#: Below this many grid points the default --jobs is 1. Workers are forked from the command
#: after it has imported what a point needs (the executor's ``preload``), so starting them costs
#: tens of milliseconds, about two points' worth (10-20 ms each); measured on 2 shared CPUs,
#: 6 x 6 grid: 1.84 s in one process, 1.23 s on two (the sweep's own wall time, imports included).
SERIAL_BELOW_POINTS = 4


def executor_from_args(args, n_tasks: int | None = None):
    # imported when the command runs, not at the top: keeps --help fast
    from ..flying.executor import ExecutorSpec, default_jobs
    jobs = args.jobs
    if jobs is None:
        jobs = 1 if n_tasks is not None and n_tasks < SERIAL_BELOW_POINTS else default_jobs()
    return ExecutorSpec(jobs=jobs, scheduler=args.scheduler)


def add_arguments(parser):
    add_aircraft_argument(parser)
    parser.add_argument("--altitude-m", metavar="START:STOP:STEP", default="3000:15000:1000",
                        help="geometric altitudes [m], inclusive range (default 3000:15000:1000)")
    parser.add_argument("--speed-kt", metavar="START:STOP:STEP", default="200:400:20",
                        help="true airspeeds [kt], inclusive range (default 200:400:20)")
    add_category_argument(parser)
    parser.add_argument("--sas", metavar="LOOPS", nargs="?", const="yaw,pitch", default=None,
                        help="add the closed-loop columns of a SAS (loops, default yaw,pitch) designed at "
                             "--sas-condition and held fixed over the grid: where it stops meeting its targets")
    parser.add_argument("--sas-condition", metavar="NAME", default=None,
                        help="named condition of the data file the --sas gains are designed at (default: "
                             "the file's own reference condition, the RQ-4A's mission)")
    add_tolerances_argument(parser)
    add_executor_arguments(parser)
    add_verify_reused_argument(parser, "points")
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser, "output folder: sweep.csv, sweep.json (the --json document), sweep.html, "
                                 "figures/ and the resume cache points/ (default ./sweep)",
                         out_default="sweep")


#: The sweep report's modules, imported while the points are computed (pandas: the table;
#: 0.26 s that the report's first table otherwise spends importing it).
REPORT_MODULES = ("rq4verify.compare.report.sweep_report", "pandas")


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from ..constants import ALTITUDE_RANGE_M, SPEED_RANGE_KT
    from ..flying.executor import ExecutorSpec, default_jobs, probe_scheduler
    from ..runs.points import STATUS_OUTSIDE_ENVELOPE
    from ..runs.ranges import parse_range
    from ..runs.source import AircraftSource
    from ..runs.sweep import run_sweep

    tol = tolerances_from_args(args)
    spec = jsbsim_spec_from_args(args)
    altitudes = parse_range(args.altitude_m, "--altitude-m", ALTITUDE_RANGE_M, "m")
    speeds = parse_range(args.speed_kt, "--speed-kt", SPEED_RANGE_KT, "kt", open_interval=True)
    if spec is not None:
        return _sweep_jsbsim(args, spec, tol, altitudes, speeds)
    refuse_jsbsim_model(args)
    source = AircraftSource.load(args.aircraft, args.derivative_frame)
    executor = executor_from_args(args, n_tasks=len(altitudes) * len(speeds))
    if executor.kind == "dask":
        probe_scheduler(executor.scheduler)   # before anything is written
    # the figures are drawn on local processes (a Dask cluster's workers have the points, not them)
    figures_on = ExecutorSpec(jobs=executor.jobs if executor.kind != "dask" else default_jobs())
    with output_folder(args, args.out) as out:
        # the report's modules (pandas, the figures) are imported while the workers compute
        result = run_sweep(source, altitudes, speeds, out, tolerances=tol, executor=executor, quiet=args.quiet,
                           category=args.category, import_meanwhile=REPORT_MODULES,
                           verify_reused=args.verify_reused)
        if args.sas is not None:          # fixed-gain SAS columns (compare/runs/fixed_gain.py)
            import dataclasses

            # imported when the command runs, not at the top: keeps --help fast
            from rq4verify.linear.flight_condition import FlightCondition

            # imported when the command runs, not at the top: keeps --help fast
            from ..runs.sas import jsbsim_loop_delay_s, parse_loops
            from ..runs.fixed_gain import fixed_gain_sweep
            loops = parse_loops(args.sas)
            design_condition = FlightCondition.named(source.aircraft, args.sas_condition
                                                     or source.aircraft.default_condition)
            result = dataclasses.replace(result, sas=fixed_gain_sweep(
                source.aircraft, altitudes, speeds, design_condition, loops, result.category,
                frame_delay_s=jsbsim_loop_delay_s(source.aircraft)[0]))
        # imported when the command runs, not at the top: keeps --help fast
        from ..report.sweep_report import write_sweep
        written = write_sweep(result, out, executor=figures_on)
    if args.json:
        print_json({**result.to_dict(), "files": {k: str(v) for k, v in written.items()
                                                  if not k.startswith("figure:")}})
        return _exit(args, result)
    c = result.counts()
    verified, differ = verification_lines(result.n_verified, result.verification_failures)
    print(f"{result.verdict.word}: {len(result.points)} points ({len(altitudes)} altitudes x "
          f"{len(speeds)} speeds): {c['validated']} validated, {c['mismatch']} mismatch, "
          f"{c['not_judged']} not judged, {c[STATUS_OUTSIDE_ENVELOPE]} outside the data's envelope, "
          f"{c['no_trim']} no trim, {c['error']} error; computed {result.n_computed}, reused "
          f"{result.n_reused}{verified} ({result.wall_time_s:.1f} s on {executor.describe()})")
    for line in differ:
        print(line, file=sys.stderr)
    print(f"table: {written['csv']}")
    print(f"report: {written['html']}")
    return _exit(args, result)


def _sweep_jsbsim(args, spec, tol, altitudes, speeds) -> int:
    """``sweep --aircraft jsbsim:NAME``: at every point the model trimmed, its derivatives extracted and
    compared with FGLinearization mode by mode (:func:`rq4verify.compare.runs.jsbsim_sweep.jsbsim_sweep`);
    sweep.csv and sweep.json into ``--out``. The points are not cached."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify._io import OutputSet                  # keeps --help fast
    from rq4verify._text import json_text                # keeps --help fast
    from rq4verify.linear.errors import InputError       # keeps --help fast

    from ..flying.executor import probe_scheduler        # keeps --help fast
    from ..runs.jsbsim_sweep import jsbsim_sweep         # keeps --help fast
    for flag, given in (("--sas", args.sas is not None), ("--sas-condition", args.sas_condition is not None),
                        ("--verify-reused", args.verify_reused)):
        if given:
            raise InputError(f"{flag} takes a data file: a JSBSim model's sweep designs no SAS and keeps no "
                             f"cache of points (drop {flag} with --aircraft {args.aircraft})")
    executor = executor_from_args(args, n_tasks=len(altitudes) * len(speeds))
    if executor.kind == "dask":
        probe_scheduler(executor.scheduler)   # before anything is written
    result = jsbsim_sweep(spec, altitudes, speeds, tolerances=tol, executor=executor, quiet=args.quiet)
    doc = result.to_dict()
    with output_folder(args, args.out) as out:
        with OutputSet(out, command="sweep") as files:   # all or none; every path checked to stay inside out
            csv = files.write_text("sweep.csv", result.to_pandas().to_csv(index=False, lineterminator="\n"))
            js = files.write_text("sweep.json", json_text(doc))
    if args.json:
        print_json({**doc, "files": {"csv": str(csv), "json": str(js)}})
    else:
        c = result.counts()
        print(f"{result.verdict.word}: {len(result.points)} points of {result.model} ({len(altitudes)} altitudes x "
              f"{len(speeds)} speeds): {c['validated']} validated, {c['mismatch']} mismatch, {c['not_judged']} not "
              f"judged, {c['no_trim']} no trim, {c['error']} error; the extraction against FGLinearization "
              f"({result.wall_time_s:.1f} s on {executor.describe()})")
        print(f"{'altitude m':>10} {'speed kt':>8} {'status':<10} {'alpha deg':>9} {'SP wn':>7} {'DR wn':>7} "
              f"{'DR zeta':>7}  worst check / reason")
        for p in result.points:
            ext = p.modes.get("extraction", {})
            sp, dr = ext.get("short_period", {}), ext.get("dutch_roll", {})
            print(f"{p.altitude_m:10.0f} {p.speed_kt:8.1f} {p.status:<10} "
                  f"{_num(p.alpha_deg, '9.3f')} {_num(sp.get('wn_rad_s'), '7.4f')} {_num(dr.get('wn_rad_s'), '7.4f')} "
                  f"{_num(dr.get('zeta'), '7.4f')}  {p.worst_check if p.status == 'validated' else p.cause or p.reason[:90]}")
        print(f"table: {csv}")
    for p in result.points:
        if p.status not in ("validated", "no_trim"):
            print(f"  {p.status.upper()} {p.altitude_m:g} m, {p.speed_kt:g} kt: {p.reason}", file=sys.stderr)
    return result.verdict.exit_code(args.allow_not_judged)


def _num(x, fmt: str) -> str:
    return format("-", f">{fmt.split('.')[0]}") if x is None else format(x, fmt)


def _exit(args, result) -> int:
    """The points that are not validated on stderr (no_trim excepted: neither side trims), and the
    exit code of the sweep's verdict (:attr:`SweepResult.verdict`, ``--allow-not-judged``)."""
    # imported when the command runs, not at the top: keeps --help fast
    from ..runs.points import STATUS_NO_TRIM, STATUS_VALIDATED

    for p in result.points:
        if p.status not in (STATUS_VALIDATED, STATUS_NO_TRIM):
            print(f"  {p.status.upper()} {p.altitude_m:g} m, {p.speed_kt:g} kt: {p.reason}", file=sys.stderr)
    return result.verdict.exit_code(args.allow_not_judged)
