"""``rq4-verify linearize``: analytic modes against JSBSim's linearization at the same trim."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_condition_arguments,
                      add_output_arguments, add_tolerances_argument, condition_label, jsbsim_spec_from_args,
                      load_aircraft_arg, print_json, resolve_condition, tolerances_from_args, verdict_exit,
                      write_json_document)

NAME = "linearize"
HELP = ("trim and linearize the JSBSim model and compare its modes with the analytic model "
        "(exit 1 if a mode differs beyond tolerance, 3 if a mode cannot be compared); with --aircraft "
        "jsbsim:NAME: the model of the derivatives extracted from it (+FCS feedback) against "
        "FGLinearization and its reduced rigid-body form, each difference with its measured cause")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--method", default="central_difference",
                        choices=("central_difference", "fglinearization", "fglinearization_raw"),
                        help="JSBSim linearization: our central differences (default), "
                             "FGLinearization with the alpha-dot loop restored, or raw")
    add_tolerances_argument(parser)
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser)


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.linearization import compare_linearization
    from rq4verify.compare.report.tables import format_comparison
    from rq4verify.compare.verdicts.modes import linearization_checks

    tol = tolerances_from_args(args)
    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        return _run_jsbsim(args, spec, tol)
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
    return verdict_exit(args, checks, f"at {condition_label(condition)}", "mode checks")


def jsbsim_comparison(args, spec, tol):
    """Trim, extract, FGLinearization and the comparison of ``spec`` (also for ``export``), with
    the explanation scale of ``tol``'s ``[jsbsim_linearization]``."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.jsbsim_linearization import compare_jsbsim_linearization
    from rq4verify.nonlinear.extract import extract_derivatives   # JSBSim side (keeps --help fast)
    from rq4verify.nonlinear.jsbsim_linearization import fglinearization

    # imported when the command runs, not at the top: keeps --help fast
    from ._jsbsim import jsbsim_session

    with jsbsim_session(args, spec) as ses:
        ext = extract_derivatives(ses.model, ses.trim)
        lin = fglinearization(ses.model)
        cmp = compare_jsbsim_linearization(ses.model, ses.trim, ext, lin,
                                           mode_tolerances=tol.jsbsim_linearization.mode_tolerances(False))
    return ses, cmp


def _fmt_mode(m) -> str:
    if m is None:
        return "-"
    if m.wn_rad_s is not None:
        return f"{m.wn_rad_s:.6g} rad/s, {m.zeta:.5f}"
    return f"tau {m.tau_s:.6g} s"


def _run_jsbsim(args, spec, tol) -> int:
    from rq4verify.compare.verdicts.modes import jsbsim_linearization_checks   # keeps --help fast

    ses, cmp = jsbsim_comparison(args, spec, tol)
    from rq4verify.compare.verdicts.checks import Verdict   # keeps --help fast

    checks = jsbsim_linearization_checks(cmp, tol)
    verdict = Verdict.of(checks)
    passed = verdict.passed
    code = verdict.exit_code(getattr(args, "allow_not_judged", False))
    by_name = {c.name: c for c in checks}
    doc = {"condition_source": ses.condition_source, **cmp.to_dict(), "passed": passed,
           "checks": [c.to_dict() for c in checks], "tolerances": tol.provenance()}
    if args.out:
        write_json_document(args, doc)
    if args.json:
        print_json(doc)
        return code
    t = cmp.trim
    c = t.condition
    lin = cmp.fglinearization
    print(f"{cmp.model}: {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS ({ses.condition_source}); "
          f"FCS class: {cmp.tolerance_class}")
    print("FGLinearization states: " + ", ".join(f"{n} [{u}]" for n, u in zip(lin.states, lin.state_units))
          + "; inputs: " + ", ".join(lin.inputs) + " [normalized commands]")
    print(f"{'mode':<13} {'bare airframe':>24} {'extraction +FCS':>24} {'FGLinearization':>24}")
    for m in ("short_period", "phugoid", "dutch_roll", "roll", "spiral"):
        print(f"{m:<13} {_fmt_mode(getattr(cmp.modes['extraction_bare'], m)):>24} "
              f"{_fmt_mode(getattr(cmp.modes['extraction'], m)):>24} "
              f"{_fmt_mode(getattr(cmp.modes['fglinearization'], m)):>24}")
    print("extraction (+FCS) against FGLinearization:")
    for a in cmp.agreement:
        kind = "abs" if a.quantity == "zeta" else "rel"
        err = "n/a" if a.error is None else f"{a.error:+.2e}"
        k = by_name[f"jsbsim_linearization.{a.mode}.{a.quantity}"]
        limit = k.tolerance / (100.0 if k.unit == "%" else 1.0)
        line = f"  {a.mode:<13} {a.quantity:<9} {err} ({kind}, tolerance {limit:g}) "
        line += "ok" if k.passed else "FAIL"
        if a.cause and (not k.passed or abs(a.error) > 0.1 * limit):
            line += (f"; measured cause: {a.cause}, unexplained after the measured causes "
                     f"{a.unexplained:+.2e}")
        print(line)
    print("attributed causes (largest change of any mode they make):")
    for at in cmp.attributions:
        extra = ""
        if at.cause == "alphadot_row":
            extra = f"; FGLinearization matches: {at.measured['fglinearization_matches']}"
        elif at.cause == "engine_reinitialization":
            extra = (f"; thrust {at.measured['thrust_before_N']:.1f} -> "
                     f"{at.measured['thrust_after_N']:.1f} N")
        elif at.cause == "fcs_with_state":
            extra = f"; largest share {at.measured['largest']:.3g}"
        size = f"{at.largest():.2e}" if at.effect else "-"
        print(f"  {at.cause:<38} {size:>9}  {at.description}{extra}")
    for k in checks:
        if k.not_judged:
            print(f"  not judged: {k.name}: {k.not_judged}")
    print(verdict.line("mode checks"))
    return code
