"""``rq4-verify audit``: data-consistency report of an aircraft data file.

Prints one line per finding (severity, check, message), or with ``--json``
an object ``{"aircraft": ..., "source": ..., "summary": {...}, "findings": [...]}``.

Exit status: 0 whatever the findings (the audit is a report on the data file, and prints
severities, never FAIL), unless ``--fail-on warning`` or ``--fail-on error`` is given, in
which case findings of that severity or worse exit 1. A data file that does not load exits 2.
"""

from __future__ import annotations

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      load_aircraft_arg, print_json, resolve_condition, write_json_document)

NAME = "audit"
HELP = ("check an aircraft data file for internal consistency (level-flight density, thrust, "
        "derivative signs, static margin, Mach, roll mode, physical plausibility) and the flown "
        "condition (the data's envelope, C_L and thrust at its trim); exits 0 unless --fail-on is given")


def add_arguments(parser) -> None:
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--fail-on", choices=("never", "warning", "error"), default="never",
                        help="exit 1 if a finding of this severity or worse is present "
                             "(default: never; the audit is a report)")
    parser.add_argument("--hide-ok", action="store_true",
                        help="text output: omit findings with severity 'ok'")
    add_output_arguments(parser)


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.audit import SEVERITIES, audit_aircraft, summarize

    aircraft = load_aircraft_arg(args)
    args.outside_envelope = True   # the audit reports a condition outside the envelope, as an error
    findings = audit_aircraft(aircraft, resolve_condition(args, aircraft))
    summary = summarize(findings)
    doc = {"aircraft": aircraft.name, "source": aircraft.source_path,
           "summary": summary, "findings": [f.to_dict() for f in findings]}
    if args.out:
        write_json_document(args, doc)
    if args.json:
        print_json(doc)
    else:
        print(f"audit of {aircraft.title} ({aircraft.source_path})")
        width = max(len(f.check) for f in findings)
        for f in findings:
            if args.hide_ok and f.severity == "ok":
                continue
            print(f"{f.severity.upper():8s} {f.check:{width}s}  {f.message}")
        print("summary: " + ", ".join(f"{summary[s]} {s}" for s in SEVERITIES))
    if args.fail_on != "never":
        threshold = SEVERITIES.index(args.fail_on)
        if SEVERITIES.index(summary["worst"]) >= threshold:
            return 1
    return 0
