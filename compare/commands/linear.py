"""``rq4-verify linear``: modes and factored transfer functions at a flight condition."""

from __future__ import annotations

from rq4verify.linear.flight_phase import DEFAULT_CATEGORY

from ._common import (add_aircraft_argument, add_category_argument, add_condition_arguments,
                      add_output_arguments, jsbsim_spec_from_args, load_aircraft_arg, output_folder,
                      print_json, resolve_condition, write_json_document)

NAME = "linear"
HELP = "analytic trim, modes and factored transfer functions at a condition"


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser)
    parser.add_argument("--altitude-coupled", action="store_true",
                        help="add the altitude state (density gradient) to the longitudinal model")
    add_category_argument(parser)
    add_output_arguments(parser, "also write linear.json (the --json document) and Bode/Nichols and "
                                 "step/ramp figures (SVG) of the report's eight transfer functions "
                                 "into DIR")


def linear_report(aircraft, condition, altitude_coupled: bool = False,
                  category: str = DEFAULT_CATEGORY) -> dict:
    """The ``linear --json`` document.

    ``modes.<mode>`` carries ``sign_determined`` and ``sign_flipped_by``
    (:func:`rq4verify.linear.determinacy.mode_determinacy`: can the printed
    precision of the derivatives change the mode's stability?); ``determinacy``
    has the details (range of 1/tau over the precision box, leading derivatives);
    ``flying_qualities`` the MIL-F-8785C levels for ``category``.
    """
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.determinacy import mode_determinacy
    from rq4verify.linear.flying_qualities import flying_qualities
    from rq4verify.linear.model import build_linear_model
    from rq4verify.linear.transfer import ALL_PAIRS

    lm = build_linear_model(aircraft, condition, altitude_coupled=altitude_coupled)
    det = mode_determinacy(aircraft, condition, altitude_coupled=altitude_coupled, model=lm)
    c = condition
    tfs = {}
    for out, inp in ALL_PAIRS:
        f = lm.factored(out, inp)
        tfs[f.name] = f.to_dict()
    modes = lm.modes.to_dict()
    for name, m in modes.items():
        if m is not None and name in det.modes:
            m["sign_determined"] = det[name].sign_determined
            m["sign_flipped_by"] = list(det[name].flipped_by)
    return {
        "aircraft": aircraft.name,
        "derivative_frame": aircraft.derivative_frame,
        "condition": {"name": c.name, "altitude_m": c.altitude_m, "density_kg_m3": c.density_kg_m3,
                      "speed_mps": c.speed_mps, "speed_kt": c.speed_kt, "mach": c.mach,
                      "CL": lm.trim.CL, "density_is_isa": c.density_is_isa},
        "trim": lm.trim.to_dict(),
        "modes": modes,
        "determinacy": det.to_dict(),
        "transfer_functions": tfs,
        "flying_qualities": flying_qualities(lm, category).to_dict(),
    }


def _fmt(x, nd=4):
    return "-" if x is None else f"{x:.{nd}g}"


def write_figures(aircraft, condition, out_dir) -> list:
    """Bode/Nichols and step/ramp figures of the report's functions
    (:data:`rq4verify.compare.report.style.FIGURE_FORMAT`); returns the paths."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.conventions import PRESENTATION_UNITS
    from rq4verify.linear.frequency import bode_data
    from rq4verify.linear.model import build_linear_model
    from rq4verify.linear.responses import simulate
    from rq4verify._io import OutputSet
    from rq4verify.linear.transfer import REPORT_PAIRS

    # imported when the command runs, not at the top: keeps --help fast
    from ..report.figures import bode_nichols_figure, response_figure

    # imported when the command runs, not at the top: keeps --help fast
    from ..report.style import FIGURE_FORMAT, figure_bytes

    lm = build_linear_model(aircraft, condition)
    m = lm.modes
    marks = {"w_P": m.phugoid and m.phugoid.wn_rad_s, "w_SP": m.short_period and m.short_period.wn_rad_s,
             "w_DR": m.dutch_roll and m.dutch_roll.wn_rad_s, "1/tau_R": m.roll and 1.0 / m.roll.tau_s,
             "1/|tau_S|": m.spiral and 1.0 / abs(m.spiral.tau_s)}
    paths = []
    with OutputSet(out_dir, command="linear") as out:   # all or none (a full disk leaves no partial set of figures)
        for o, i in REPORT_PAIRS:
            tf = lm.transfer_function(o, i, units="report")
            lon = i == "elevator"
            keep = ("w_P", "w_SP") if lon else ("w_DR", "1/tau_R", "1/|tau_S|")
            fig = bode_nichols_figure(f"{o}/{i} [{lm.factored(o, i).gain_unit}]", bode_data(tf),
                                      {k: v for k, v in marks.items() if k in keep and v})
            paths.append(out.write_bytes(f"bode_{o}_{i}.{FIGURE_FORMAT}", figure_bytes(fig)))
            t_final = None if lon else 120.0   # lateral: the early response (spiral ~1e4 s)
            unit = PRESENTATION_UNITS["u" if o == "u" else o]
            fig = response_figure(f"{o}/{i}", simulate(tf, "step", t_final_s=t_final),
                                  simulate(tf, "ramp", t_final_s=t_final), unit)
            paths.append(out.write_bytes(f"response_{o}_{i}.{FIGURE_FORMAT}", figure_bytes(fig)))
    return paths


def extracted_aircraft(args, spec):
    """The data of a JSBSim model (``derive``'s extraction) and its trim condition (``mission``)."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear.extract import extract_derivatives

    # imported when the command runs, not at the top: keeps --help fast
    from ._jsbsim import jsbsim_session

    with jsbsim_session(args, spec) as ses:
        ext = extract_derivatives(ses.model, ses.trim)
    aircraft = ext.aircraft.with_derivative_frame(getattr(args, "derivative_frame", None))
    return aircraft, FlightCondition.named(aircraft, "mission"), ext


def run(args) -> int:
    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        aircraft, condition, _ = extracted_aircraft(args, spec)
    else:
        aircraft = load_aircraft_arg(args)
        condition = resolve_condition(args, aircraft)
    doc = linear_report(aircraft, condition, args.altitude_coupled, args.category)
    if args.out:
        with output_folder(args, args.out) as out:
            write_figures(aircraft, condition, out)
            write_json_document(args, doc, out)
    if args.json:
        print_json(doc)
        return 0
    c, t = doc["condition"], doc["trim"]
    print(f"{aircraft.title}: {c['altitude_m']:.0f} m, {c['speed_kt']:.1f} kt TAS, "
          f"rho {c['density_kg_m3']:.5f} kg/m^3, Mach {c['mach']:.3f}; derivative frame "
          f"{doc['derivative_frame']}")
    print(f"trim: alpha {t['alpha_deg']:.4f} deg, elevator {t['elevator_deg']:.4f} deg, "
          f"thrust {t['thrust_N']:.1f} N, C_L {t['CL']:.5f}, C_D {t['CD']:.5f}")
    print("\nmode           wn [rad/s]   zeta      tau [s]    period [s]")
    for name, m in doc["modes"].items():
        if m is None:
            print(f"{name:<14} (none)")
            continue
        if m.get("sign_determined", True):
            print(f"{name:<14} {_fmt(m['wn_rad_s']):>10}   {_fmt(m['zeta']):>7}   {_fmt(m['tau_s']):>9}"
                  f"   {_fmt(m['period_s']):>9}")
        else:
            print(f"{name:<14} {_fmt(m['wn_rad_s']):>10}   {_fmt(m['zeta']):>7}   "
                  f"sign not determined by the data (nominal tau {_fmt(m['tau_s'])} s)")
    for name, d in doc["determinacy"]["modes"].items():
        if not d["sign_determined"]:
            print(f"  {name}: {d['summary']}")
    print("\ntransfer function    gain               zeros (tau [s] | wn [rad/s], zeta)")
    for name, f in doc["transfer_functions"].items():
        zs = []
        for x in f["factors"]:
            if x["role"] != "zero":
                continue
            if x["kind"] == "origin":
                zs.append("s")
            elif x["kind"] == "real":
                zs.append(f"tau {x['tau_s']:.4g}{' (NMP)' if x['nonminimum_phase'] else ''}")
            else:
                zs.append(f"[{x['wn_rad_s']:.4g}, {x['zeta']:.3g}]")
        print(f"{name:<20} {f['gain']:>10.5g} {f['gain_unit']:<12} {'; '.join(zs)}")
    print()
    print_flying_qualities(doc["flying_qualities"])
    return 0


#: Criterion values shown per mode in the text table: (key, label, format).
_FQ_COLUMNS = {
    "short_period": (("zeta", "zeta", ".3f"), ("cap_per_g_s2", "CAP [1/(g s^2)]", ".3f"),
                     ("n_alpha_g_per_rad", "n/alpha [g/rad]", ".2f")),
    "phugoid": (("zeta", "zeta", ".4f"), ("time_to_double_s", "T2 [s]", ".1f")),
    "dutch_roll": (("zeta", "zeta", ".4f"), ("zeta_wn_rad_s", "zeta*wn [rad/s]", ".4f"),
                   ("wn_rad_s", "wn [rad/s]", ".4f")),
    "roll": (("tau_s", "tau_R [s]", ".4f"),),
    "spiral": (("tau_s", "tau [s]", ".5g"), ("time_to_double_s", "T2 [s]", ".1f")),
}


def flying_qualities_lines(fq: dict) -> list[str]:
    """The text table of a ``flying_qualities`` document (one line a mode)."""
    lines = [f"flying qualities ({fq['standard']}, class {fq['class']} ({fq['class_source']}), "
             f"category {fq['category']}; n/alpha per 6.2.5, constant-speed steady state)",
             f"{'mode':<13} {'level':<19} {'paragraph':<20} criterion values; governing"]
    for mode, m in fq["modes"].items():
        vals = []
        for key, label, fmt in _FQ_COLUMNS.get(mode, ()):
            v = m["values"].get(key)
            if v is None:
                continue
            vals.append(f"{label} {'never' if v == float('inf') else format(v, fmt)}")
        lines.append(f"{mode:<13} {m['level_text']:<19} {m['paragraph']:<20} {', '.join(vals)}; "
                     f"{m['governing']}")
    return lines


def print_flying_qualities(fq: dict) -> None:
    for line in flying_qualities_lines(fq):
        print(line)
