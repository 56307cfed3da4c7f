"""``rq4-verify sensitivity``: what drives each mode (normalized eigenvalue sensitivities, ranked)."""

from __future__ import annotations

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      load_aircraft_arg, print_json, resolve_condition, write_json_document)

NAME = "sensitivity"
HELP = ("normalized sensitivity (C/lambda) d lambda/dC of every mode to every derivative, mass "
        "property and reference coefficient of the analytic model, ranked per mode")


def add_arguments(parser):
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.sensitivity import DEFAULT_TOP
    add_aircraft_argument(parser)
    add_condition_arguments(parser)
    parser.add_argument("--top", type=int, default=DEFAULT_TOP, metavar="N",
                        help=f"drivers shown per mode (default {DEFAULT_TOP}; 0: all)")
    add_output_arguments(parser)


def sensitivity_document(aircraft, condition, top: int | None) -> dict:
    """The ``sensitivity --json`` document."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.sensitivity import mode_sensitivities
    sens = mode_sensitivities(aircraft, condition)
    return {"aircraft": aircraft.name, **sens.to_dict(top or None)}


def _g(x, nd=4) -> str:
    return "-" if x is None else f"{x:.{nd}g}"


def sensitivity_lines(doc: dict) -> list[str]:
    """The text tables of a ``sensitivity`` document."""
    c = doc["condition"]
    lines = [f"{doc['aircraft']}: {c['altitude_m']:.0f} m, {c['speed_kt']:.1f} kt TAS; derivative frame "
             f"{doc['derivative_frame']}",
             "S = (C/lambda) d lambda/dC, eigenvector-based, ranked by |S|; oscillatory modes: "
             "d ln wn/d ln C = Re S, d zeta/d ln C = sqrt(1 - zeta^2) Im S; real modes: "
             "d ln|1/tau|/d ln C = Re S;",
             "over h: |d lambda/dC| h / |lambda|, the eigenvalue's relative change across the printed "
             "precision h of the parameter"]
    for mode, m in doc["modes"].items():
        lines.append("")
        if "wn_rad_s" in m:
            lines.append(f"{mode}: wn {m['wn_rad_s']:.4g} rad/s, zeta {m['zeta']:.4g}")
            lines.append(f"  {'rank':<4} {'parameter':<14} {'value':>11} {'d ln wn/d ln C':>15} "
                         f"{'d zeta/d ln C':>14} {'|S|':>9} {'over h':>9}")
            for k, d in enumerate(m["drivers"], 1):
                lines.append(f"  {k:<4} {d['name']:<14} {d['value']:>11.5g} {d['dln_wn_dln_C']:>15.4g} "
                             f"{d['dzeta_dln_C']:>14.4g} {d['magnitude']:>9.4g} "
                             f"{_g(d['relative_shift_over_precision'], 3):>9}")
        else:
            lines.append(f"{mode}: tau {m['tau_s']:.5g} s")
            lines.append(f"  {'rank':<4} {'parameter':<14} {'value':>11} {'d ln|1/tau|/d ln C':>19} "
                         f"{'over h':>9}")
            for k, d in enumerate(m["drivers"], 1):
                lines.append(f"  {k:<4} {d['name']:<14} {d['value']:>11.5g} "
                             f"{d['dln_inverse_tau_dln_C']:>19.4g} "
                             f"{_g(d['relative_shift_over_precision'], 3):>9}")
    return lines


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.errors import InputError
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    if args.top < 0:
        raise InputError(f"--top must be 0 (all) or a positive number of drivers, got {args.top}")
    doc = sensitivity_document(aircraft, condition, args.top)
    if args.out:
        write_json_document(args, doc)
    if args.json:
        print_json(doc)
    else:
        print("\n".join(sensitivity_lines(doc)))
    return 0
