"""``rq4-verify xml``: write a JSBSim root directory that plain JSBSim can fly."""

from __future__ import annotations

from rq4verify.aircraft_xml.planets import PLANETS
from rq4verify.compare.constants import DEFAULT_AMPLITUDE_DEG

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      load_aircraft_arg, output_folder, print_json, resolve_condition)

NAME = "xml"
HELP = ("write a JSBSim root directory: the aircraft generated from the data file "
        "(<out>/aircraft/<name>/<name>.xml, engine and thruster in <out>/aircraft/<name>/engine/), "
        "an initialization file at the condition (<out>/aircraft/<name>/<condition>_init.xml) and a "
        "script that trims and flies an elevator doublet (<out>/scripts/<name>_doublet.xml): "
        "jsbsim --root=<out> --script=scripts/<name>_doublet.xml")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--planet", choices=PLANETS, default="flat",
                        help="flat (default): a non-rotating sphere of 1000 Earth radii with "
                             "g = 9.80665 m/s^2 at sea level, the linear model's gravity and no "
                             "Earth rotation; earth: JSBSim's standard rotating WGS84 Earth "
                             "(no <planet> element)")
    parser.add_argument("--amplitude-deg", type=float, default=DEFAULT_AMPLITUDE_DEG,
                        help=f"elevator doublet amplitude of the script [deg] (default "
                             f"{DEFAULT_AMPLITUDE_DEG:g})")
    parser.add_argument("--actuator-lag-s", type=float, default=None,
                        help="first-order actuator time constant [s] (default: none)")
    add_output_arguments(parser, "JSBSim root directory to write into (created if needed)",
                         out_required=True)


def run(args) -> int:
    # imported here, not at the top: the parser stays numpy-free (--help fast)
    from rq4verify.aircraft_xml import write_jsbsim_directory
    from rq4verify.compare.experiments.amplitudes import check_amplitude_deg
    from rq4verify.compare.verdicts.tolerances import default_tolerances

    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    amplitude = check_amplitude_deg(args.amplitude_deg, default_tolerances())
    with output_folder(args, args.out) as out:
        paths = write_jsbsim_directory(aircraft, out, condition, amplitude, planet=args.planet,
                                       actuator_lag_s=args.actuator_lag_s)
    if args.json:
        print_json({"aircraft": aircraft.name, "condition": condition.to_dict(), "planet": args.planet,
                    "amplitude_deg": amplitude, "files": {k: str(v) for k, v in paths.items()}})
        return 0
    for key in ("aircraft", "init", "script"):
        print(paths[key])
    return 0
