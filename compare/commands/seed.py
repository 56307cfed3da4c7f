"""``rq4-verify seed``: the seed report's Tables 4.1-5.16 against our model, value by value."""

from __future__ import annotations

import argparse

from ._common import add_output_arguments, print_json, write_json_document

NAME = "seed"
HELP = ("recompute every value of the seed report's Tables 4.1-5.16 at the seed condition "
        "(10,000 ft, 320 kt TAS) and give a verdict: match, erratum or mismatch (a finding about "
        "the report, not a failed check: exit 0 unless --fail-on mismatch)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", choices=("reference", "trim"), default="reference",
                        help="reference: the report's construction (data C_L, C_D as the trim, "
                             "default); trim: the analytically trimmed model")
    parser.add_argument("--verdict", choices=("match", "erratum", "mismatch"), default=None,
                        help="show only checks with this verdict")
    parser.add_argument("--no-notes", action="store_true", help="table without the note column")
    parser.add_argument("--fail-on", choices=("never", "mismatch"), default="never",
                        help="exit 1 if a value's verdict is mismatch (default: never; like audit, "
                             "the comparison is a report on the data source)")
    parser.add_argument("--step-info", action="store_true",
                        help="instead: the step tables' cells against python-control's step_info (MATLAB "
                             "stepinfo, as the runs' step metrics) beside the exact recomputation")
    add_output_arguments(parser, "also write the JSON list of {table, quantity, seed_value, value, "
                                 "unit, verdict, note} into DIR as seed.json")


def _value(v) -> str:
    if v is None:
        return "-"
    return f"{v:.5g}"


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.reference.seed import seed_checks, verdict_counts

    if args.step_info:
        return _step_info(args)
    checks = seed_checks(model=args.model)
    shown = [c for c in checks if args.verdict is None or c.verdict == args.verdict]
    doc = [c.to_dict() for c in shown]
    if args.out:
        write_json_document(args, doc)
    failed = 1 if args.fail_on == "mismatch" and any(c.verdict == "mismatch" for c in checks) else 0
    if args.json:
        print_json(doc)
        return failed
    rows = [("table", "quantity", "seed", "ours", "unit", "verdict")]
    rows += [(c.table, c.quantity, c.seed_value, _value(c.value), c.unit, c.verdict) for c in shown]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for k, r in enumerate(rows):
        line = "  ".join(x.ljust(w) for x, w in zip(r, widths))
        if not args.no_notes and k > 0 and shown[k - 1].note:
            line += "  " + shown[k - 1].note
        print(line.rstrip())
    counts = verdict_counts(checks)
    print(f"\n{len(checks)} values: " + ", ".join(f"{n} {v}" for v, n in counts.items())
          + f" (model: {args.model}, seed condition 3048 m, 320 kt TAS)")
    return failed


def _step_info(args) -> int:
    """``seed --step-info``: :func:`rq4verify.compare.reference.stepinfo.seed_step_info`."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.reference.stepinfo import seed_step_info

    rows = seed_step_info(model=args.model)
    doc = [r.to_dict() for r in rows]
    if args.out:
        write_json_document(args, doc)
    if args.json:
        print_json(doc)
        return 0
    print(f"{'table':<6} {'function':<15} {'quantity':<11} {'printed':>8} {'step_info':>11} {'exact':>11} "
          f"{'exact verdict':<13} step_info agrees")
    for r in rows:
        print(f"{r.table:<6} {r.function:<15} {r.quantity:<11} {r.printed:>8} {_value(r.step_info):>11} "
              f"{_value(r.exact):>11} {r.exact_verdict:<13} {'yes' if r.agrees else 'no'}")
    print(f"\n{sum(r.agrees for r in rows)} of {len(rows)} step-table cells reproduced by step_info "
          f"(model: {args.model})")
    return 0
