"""``rq4-verify linearize``: analytic modes against JSBSim's linearization at the same trim."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      add_tolerances_argument, load_aircraft_arg, print_json, resolve_condition,
                      tolerances_from_args, write_json_document)

NAME = "linearize"
HELP = ("trim and linearize the JSBSim model and compare its modes with the analytic model "
        "(exit 1 if a mode differs beyond tolerance)")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--method", default="central_difference",
                        choices=("central_difference", "fglinearization", "fglinearization_raw"),
                        help="JSBSim linearization: our central differences (default), "
                             "FGLinearization with the alpha-dot loop restored, or raw")
    add_tolerances_argument(parser)
    add_output_arguments(parser)


def run(args) -> int:
    # imported here, not at the top: the parser stays numpy-free (--help fast)
    from rq4verify.compare.linearization import compare_linearization
    from rq4verify.compare.report.tables import format_comparison
    from rq4verify.compare.verdicts.modes import linearization_checks
    tol = tolerances_from_args(args)
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    with TempDir("lin") as tmp:
        cmp = compare_linearization(aircraft, condition, method=args.method, root_dir=tmp)
    checks = linearization_checks(cmp, tol)
    passed = all(c.passed for c in checks)
    doc = {**cmp.to_dict(), "passed": passed, "checks": [c.to_dict() for c in checks],
           "tolerances": tol.provenance()}
    if args.out:
        write_json_document(args, doc)
    if args.json:
        print_json(doc)
    else:
        print(format_comparison(cmp, tol))
    return 0 if passed else 1
