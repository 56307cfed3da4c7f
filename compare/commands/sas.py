"""``rq4-verify sas``: a stability augmentation system designed, written into JSBSim and verified."""

from __future__ import annotations

import contextlib

from rq4verify._tempdirs import TempDir

from ..constants import DEFAULT_AMPLITUDE_DEG
from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_category_argument,
                      add_condition_arguments, add_output_arguments, add_tolerances_argument, load_aircraft_arg,
                      output_folder, print_json, resolve_condition, tolerances_from_args, verdict_exit)

NAME = "sas"
HELP = ("design yaw/pitch/roll dampers on the linear model, write them into the JSBSim FCS and verify "
        "them in JSBSim: closed-loop modes, closed-loop steps/doublets, broken-loop margins, flying "
        "qualities before/after (exit 0 all checks pass, 1 a check failed, 2 bad input, 3 a check not judged)")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--loops", metavar="LIST", default="yaw,pitch",
                        help="comma-separated loops among yaw (r -> rudder, washout), pitch (q -> "
                             "elevator), roll (p -> aileron) (default yaw,pitch)")
    add_category_argument(parser)
    parser.add_argument("--amplitude-deg", type=float, default=DEFAULT_AMPLITUDE_DEG,
                        help=f"closed-loop step/doublet amplitude [deg] (default {DEFAULT_AMPLITUDE_DEG:g})")
    add_tolerances_argument(parser)
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser, "write report.html, report.md, sas.json (the --json document) and "
                                 "figures into DIR")


def run(args) -> int:
    # imported here, not at the top: the parser stays numpy-free (--help fast)
    from ..report.sas_report import format_sas_text, write_sas_report
    from ..runs.sas import parse_loops, run_sas

    tol = tolerances_from_args(args)
    if isinstance(args.aircraft, str) and args.aircraft.startswith("jsbsim:"):
        from rq4verify.linear.errors import InputError   # numpy-free: keeps --help fast
        raise InputError(f"rq4-verify sas writes its loops into the FCS of the JSBSim model it generates from a data "
                         f"file, and a JSBSim model's FCS is its own; design on the model's extracted derivatives: "
                         f"rq4-verify derive --aircraft {args.aircraft} --out model.toml, then rq4-verify sas "
                         f"--aircraft model.toml")
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    loops = parse_loops(args.loops)
    written = {}
    # --out: locked, and removed again if the job fails (rq4verify._io.output_folder)
    folder = output_folder(args, args.out) if args.out else contextlib.nullcontext()
    with folder as out:
        with TempDir("sas") as work:
            result = run_sas(aircraft, condition, loops, tolerances=tol, category=args.category, work_dir=work,
                             amplitude_deg=args.amplitude_deg)
        if out is not None:
            written = write_sas_report(result, out)
    if args.json:
        print_json(result.to_dict())
        return verdict_exit(args, result.checks)
    print(format_sas_text(result))
    if written:
        print(f"report: {written['html']}")
    return verdict_exit(args, result.checks, print_line=False)
