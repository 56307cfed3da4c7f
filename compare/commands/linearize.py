"""``rq4-verify linearize``: analytic modes against JSBSim's linearization at the same trim."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ._common import (add_aircraft_argument, add_allow_not_judged_argument, add_condition_arguments,
                      add_output_arguments, condition_label, jsbsim_spec_from_args, load_aircraft_arg,
                      print_json, resolve_condition, verdict_exit, write_json_document)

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
    add_allow_not_judged_argument(parser)
    add_output_arguments(parser)


def run(args) -> int:
    from rq4verify.compare.linearization import compare_linearization

    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        return _run_jsbsim(args, spec)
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


def jsbsim_comparison(args, spec):
    """Trim, extract, FGLinearization and the comparison of ``spec`` (also for ``export``)."""
    from rq4verify.compare.jsbsim_linearization import compare_jsbsim_linearization
    from rq4verify.nonlinear.extract import extract_derivatives
    from rq4verify.nonlinear.jsbsim_linearization import fglinearization

    from ._jsbsim import jsbsim_session

    with jsbsim_session(args, spec) as ses:
        ext = extract_derivatives(ses.model, ses.trim)
        lin = fglinearization(ses.model)
        cmp = compare_jsbsim_linearization(ses.model, ses.trim, ext, lin)
    return ses, cmp


def _fmt_mode(m) -> str:
    if m is None:
        return "-"
    if m.wn_rad_s is not None:
        return f"{m.wn_rad_s:.6g} rad/s, {m.zeta:.5f}"
    return f"tau {m.tau_s:.6g} s"


def _run_jsbsim(args, spec) -> int:
    ses, cmp = jsbsim_comparison(args, spec)
    doc = {"condition_source": ses.condition_source, **cmp.to_dict()}
    if args.out:
        write_json_document(args, doc)
    if args.json:
        print_json(doc)
        return 0 if cmp.ok else 1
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
        line = f"  {a.mode:<13} {a.quantity:<9} {err} ({kind}, tolerance {a.tolerance:g}) "
        line += "ok" if a.ok else "FAIL"
        if a.cause and (not a.ok or abs(a.error) > 0.1 * a.tolerance):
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
    return 0 if cmp.ok else 1
