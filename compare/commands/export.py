"""``rq4-verify export``: the linear models as a JSON, MATLAB .mat or Python file."""

from __future__ import annotations

from rq4verify.linear.export_formats import EXPORT_FORMATS, format_from_path

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      jsbsim_spec_from_args, load_aircraft_arg, print_json, resolve_condition)

NAME = "export"
HELP = ("write A, B, C, D of the longitudinal (inputs elevator and throttle), altitude-coupled "
        "longitudinal and lateral models (names, units), the trim, the modes and the mode "
        "approximations to a .json, .mat (MATLAB/scipy) or .py (python-control) file; with --aircraft "
        "jsbsim:NAME the models of the derivatives extracted from it and, beside them, JSBSim's "
        "FGLinearization (jsbsim_fglinearization, every state named) and its reduced rigid-body form "
        "(jsbsim_rigid_body)")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser)
    parser.add_argument("--format", choices=EXPORT_FORMATS, default=None,
                        help="json (names, units, null for undefined values), mat (MATLAB 5: one "
                             "struct per model with ss() property names; scipy.io.loadmat reads "
                             "it) or py (a module of literal values rebuilding "
                             "control.StateSpace objects); default: from the --out suffix")
    parser.add_argument("--run", metavar="DIR", default=None,
                        help="instead of the linear models: the time histories, frequency responses "
                             "and step metrics of the folder 'rq4-verify run --out DIR' wrote, as "
                             ".json or .mat (one struct per table: columns, units, data); read as "
                             "CSV and JSON only")
    add_output_arguments(parser, "file to write (atomically); .json, .mat or .py picks the format",
                         out_required=True, out_metavar="FILE")


def _row(a) -> str:
    ap, full = a.approximate, a.full
    if full.wn_rad_s is not None and ap.wn_rad_s is not None:
        got = (f"wn {ap.wn_rad_s:9.4g} rad/s  zeta {ap.zeta:7.4f}   full {full.wn_rad_s:9.4g}, "
               f"{full.zeta:7.4f}   d_wn {100 * a.wn_error_rel:+7.2f} %  d_zeta {a.zeta_error:+.4f}")
    elif full.wn_rad_s is None:
        got = (f"tau {ap.tau_s:9.4g} s                  full {full.tau_s:9.4g}           "
               f"d_tau {100 * a.tau_error_rel:+7.2f} %")
    else:
        got = f"lambda {ap.eigenvalue.real:.4g} (not oscillatory)   full wn {full.wn_rad_s:.4g}"
    return f"  {a.mode:<13} {a.name:<27} {got}   |d_lambda|/|lambda| {a.eigenvalue_error_rel:.2%}"


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.export import build_export, write_export

    fmt = format_from_path(args.out, args.format)     # before any work: a bad name fails fast
    if args.run is not None:
        return _run_export(args, fmt)
    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        aircraft, condition, export = _jsbsim_export(args, spec)
    else:
        aircraft = load_aircraft_arg(args)
        condition = resolve_condition(args, aircraft)
        export = build_export(aircraft, condition)
    path = write_export(export, args.out, fmt)
    if args.json:
        print_json({"path": str(path), "file_format": fmt, **export.to_dict()})
        return 0
    c = condition
    print(f"{path} ({fmt}): {', '.join(f'{m.name} {len(m.states)} states' for m in export.models)}; "
          f"{aircraft.name} at {c.altitude_m:g} m, {c.speed_kt:.1f} kt TAS")
    print("mode approximations against the full (4-state longitudinal, lateral) model:")
    for a in export.approximations:
        print(_row(a))
    return 0


def _jsbsim_export(args, spec):
    """The extraction's models and JSBSim's own linearization (full and reduced) at its trim."""
    import numpy as np

    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.jsbsim_linearization import rigid_body_modes
    from rq4verify.linear.export import ExportedStateSpace, build_export
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.linear.rigid_body import RIGID_BODY_STATES
    from rq4verify.nonlinear.jsbsim_linearization import COMMAND_INPUTS
    from rq4verify.vocabulary import MODEL_NAME_OF, unit_of

    # imported when the command runs, not at the top: keeps --help fast
    from ._common import tolerances_from_args
    from .linearize import jsbsim_comparison

    ses, cmp = jsbsim_comparison(args, spec, tolerances_from_args(args))
    aircraft = cmp.extraction.aircraft
    condition = FlightCondition.named(aircraft, "mission")
    lin = cmp.fglinearization
    A9, B9 = lin.rigid_body()
    modes = rigid_body_modes(A9)
    units9 = tuple(lin.state_units[lin.states.index(s)] for s in RIGID_BODY_STATES)
    # the states under the export's names (u_mps, alpha_rad, ...) where the unit agrees; others as JSBSim's
    def named(states, units):
        return tuple(MODEL_NAME_OF[s] if s in MODEL_NAME_OF and unit_of(MODEL_NAME_OF[s]) == u else s
                     for s, u in zip(states, units))

    full = ExportedStateSpace.from_arrays(
        "jsbsim_fglinearization",
        f"JSBSim {spec.label} FGLinearization at the trim: native states {', '.join(lin.native_states)} "
        f"in SI (Vt, Alt in m/s, m; rpm per propeller engine), inputs the normalized commands "
        f"through the model's FCS",
        lin.A, lin.B, lin.C, lin.D, named(lin.states, lin.state_units), lin.state_units, lin.inputs,
        lin.input_units, modes)
    reduced = ExportedStateSpace.from_arrays(
        "jsbsim_rigid_body", "FGLinearization reduced to the rigid-body states (latitude, longitude, "
        "altitude and the rpm states out: their columns are zero), inputs the normalized commands",
        A9, B9, np.eye(9), np.zeros((9, len(COMMAND_INPUTS))), named(RIGID_BODY_STATES, units9), units9,
        COMMAND_INPUTS, tuple("-" for _ in COMMAND_INPUTS), modes)
    return aircraft, condition, build_export(aircraft, condition, extra_models=(full, reduced))


def _run_export(args, fmt: str) -> int:
    """``export --run DIR``: a run's tables (:mod:`rq4verify.compare.report.run_export`)."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.report.run_export import RUN_EXPORT_FORMATS, read_run, write_run_export
    from rq4verify.linear.errors import InputError

    given = [o for o, v in (("--aircraft", args.aircraft), ("--condition", args.condition),
                            ("--altitude-m", args.altitude_m), ("--speed-kt", args.speed_kt)) if v is not None]
    if given:
        raise InputError(f"export --run takes the aircraft and condition of the run; drop {', '.join(given)}")
    if fmt not in RUN_EXPORT_FORMATS:     # before reading the folder
        raise InputError(f"export --run writes {' or '.join(RUN_EXPORT_FORMATS)}, not '{fmt}' (a .py "
                         f"module is for the linear models: export without --run)")
    run = read_run(args.run)
    path = write_run_export(run, args.out, fmt)
    if args.json:
        print_json({"path": str(path), "file_format": fmt, "time_histories": sorted(run["time_histories"]),
                    "frequency_responses": sorted(run["frequency_responses"]),
                    "step_metrics": 0 if run["step_metrics"] is None else len(run["step_metrics"]["data"]["record"])})
        return 0
    print(f"{path} ({fmt}): {len(run['time_histories'])} time histories "
          f"({', '.join(sorted(run['time_histories']))}), {len(run['frequency_responses'])} frequency "
          f"responses, from {args.run}")
    return 0
