"""``rq4-verify linearize``: analytic modes against JSBSim's linearization at the same trim."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_condition_arguments,
                      add_output_arguments, condition_label, load_aircraft_arg, print_json,
                      resolve_condition, verdict_exit, write_json_document)

NAME = "linearize"
HELP = ("trim and linearize the JSBSim model and compare its modes with the analytic model "
        "(exit 1 if a mode differs beyond tolerance, 3 if a mode cannot be compared)")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--method", default="central_difference",
                        choices=("central_difference", "fglinearization", "fglinearization_raw"),
                        help="JSBSim linearization: our central differences (default), "
                             "FGLinearization with the alpha-dot loop restored, or raw")
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser)


def run(args) -> int:
    from rq4verify.compare.linearization import compare_linearization
    from rq4verify.compare.report.tables import format_comparison

    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    with TempDir("lin") as tmp:
        cmp = compare_linearization(aircraft, condition, method=args.method, root_dir=tmp)
    if args.out:
        write_json_document(args, cmp.to_dict())
    from ..verdicts.stages import mode_checks

    checks = (mode_checks(cmp.analytic_modes, cmp.jsbsim_modes)
              + mode_checks(cmp.analytic_modes_altitude, cmp.jsbsim_modes_altitude,
                            label="_altitude_coupled"))
    if args.json:
        print_json(cmp.to_dict())
    else:
        print(format_comparison(cmp))
    return verdict_exit(args, checks, f"at {condition_label(condition)}", "mode checks")
