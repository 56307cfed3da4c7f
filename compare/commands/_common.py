"""Arguments shared by several subcommands: aircraft file, derivative frame, flight condition, jobs.

Building the parser imports nothing numerical (``rq4-verify --help`` and every
``rq4-verify <cmd> --help`` stay instant; tested): the numerical stack is imported
by the functions below and by each command's ``run``.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from rq4verify.linear.packaged import PACKAGED_AIRCRAFT
from rq4verify.linear.conventions import DERIVATIVE_FRAMES

if TYPE_CHECKING:   # annotations only: importing them pulls in numpy
    from rq4verify.linear.aircraft_data import AircraftData
    from rq4verify.linear.flight_condition import FlightCondition


#: Commands that take ``--aircraft jsbsim:NAME`` (a JSBSim model; README, "Any JSBSim aircraft").
JSBSIM_COMMANDS = ("trim", "derive", "linearize", "linear", "export")


def add_aircraft_argument(parser: argparse.ArgumentParser) -> None:
    """``--aircraft NAME|FILE|jsbsim:NAME``, ``--jsbsim-root`` and ``--derivative-frame``."""
    parser.add_argument("--aircraft", metavar="NAME|FILE", default=None,
                        help=f"a packaged aircraft ({', '.join(PACKAGED_AIRCRAFT)}), an aircraft "
                             f"data file (TOML), or jsbsim:NAME, a JSBSim model (of the installed "
                             f"jsbsim package's fleet, or of --jsbsim-root; commands "
                             f"{', '.join(JSBSIM_COMMANDS)}); default: the embedded RQ-4A")
    parser.add_argument("--jsbsim-root", metavar="DIR", default=None,
                        help="with --aircraft jsbsim:NAME: a JSBSim root of one's own "
                             "(DIR/aircraft/NAME/NAME.xml, engines in DIR/engine or the model's "
                             "folder); default: the installed jsbsim package's")
    add_derivative_frame_argument(parser)


def jsbsim_spec_from_args(args):
    """The :class:`~rq4verify.nonlinear.jsbsim_model.JsbsimModelSpec` ``--aircraft jsbsim:NAME``
    names, or None for a data file; InputError for ``--jsbsim-root`` without a JSBSim model."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.errors import InputError
    text = getattr(args, "aircraft", None)
    root = getattr(args, "jsbsim_root", None)
    if not (isinstance(text, str) and text.startswith("jsbsim:")):
        if root is not None:
            raise InputError("--jsbsim-root needs --aircraft jsbsim:NAME (the model in that root)")
        return None
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.nonlinear.jsbsim_model import resolve_model
    return resolve_model(text, root)


def add_derivative_frame_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--derivative-frame", choices=DERIVATIVE_FRAMES, default=None,
                        help="where the lateral moment derivatives live away from the reference "
                             "alpha: 'stability' (the stability axes of the current alpha, "
                             "JSBSim frame=\"STABILITY\") or 'body_fixed' (fixed in body axes); "
                             "default: the data file's [derivatives] frame (stability for "
                             "stability-axis data)")


#: What ``--condition`` accepts (the help text; the data file decides, :meth:`AircraftData.condition`).
CONDITION_HELP = ("a named condition of the data file: 'reference' (its [reference] condition, in every "
                  "file) or any of its [conditions.NAME]; the embedded RQ-4A has mission (10,000 m, "
                  "320 kt TAS), seed (10,000 ft, 320 kt TAS, where the report's tables hold) and "
                  "reference (the report's printed 10,000 m, 320 kt); an unknown name lists the "
                  "file's. With --aircraft jsbsim:NAME: one of the model's own airborne "
                  "initialization files (aircraft/NAME/*.xml, e.g. 737's cruise_init; an unknown "
                  "name lists them), default its first airborne one")


def add_condition_arguments(parser: argparse.ArgumentParser, density: bool = True) -> None:
    g = parser.add_argument_group("flight condition (default: --condition mission)")
    g.add_argument("--condition", metavar="NAME", default=None, help=CONDITION_HELP)
    g.add_argument("--altitude-m", type=float, default=None, help="geometric altitude [m]")
    g.add_argument("--speed-kt", type=float, default=None, help="true airspeed [kt]")
    if density:
        g.add_argument("--density-kg-m3", type=float, default=None,
                       help="air density [kg/m^3] (default: ISA at the altitude)")


def add_category_argument(parser: argparse.ArgumentParser) -> None:
    """``--category A|B|C``: the MIL-F-8785C Flight Phase Category of the flying-qualities levels."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.flight_phase import CATEGORIES, DEFAULT_CATEGORY   # numpy-free
    parser.add_argument("--category", type=str.upper, choices=CATEGORIES, default=DEFAULT_CATEGORY,
                        help=f"MIL-F-8785C Flight Phase Category of the flying-qualities levels (1.4): A "
                             f"precision maneuvering, B cruise/climb/loiter, C takeoff/approach/landing "
                             f"(default {DEFAULT_CATEGORY})")


def add_jobs_argument(parser: argparse.ArgumentParser, what: str) -> None:
    """``--jobs N`` (default: the usable CPUs, at most 8)."""
    # imported when the command runs, not at the top: keeps --help fast
    from ..flying.executor import default_jobs
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help=f"local worker processes for the {what} (default {default_jobs()}: "
                             f"the usable CPUs, at most 8; the results do not depend on it)")


def jobs_from_args(args) -> int:
    """``--jobs``, or the default (:func:`rq4verify.compare.flying.executor.default_jobs`)."""
    # imported when the command runs, not at the top: keeps --help fast
    from ..flying.executor import default_jobs
    return default_jobs() if args.jobs is None else args.jobs


def add_tolerances_argument(parser: argparse.ArgumentParser) -> None:
    """``--tolerances FILE``: a partial tolerances file merged over the packaged one."""
    parser.add_argument("--tolerances", metavar="FILE", default=None,
                        help="a TOML file of tolerances to use instead of the packaged ones "
                             "(compare/data/tolerances.toml): only the keys to change, in its tables, "
                             "e.g. '[frequency]' 'magnitude_db = 0.3'; an unknown key or a bad value is "
                             "an error naming it (exit 2). The report and the JSON say which were used")


def tolerances_from_args(args):
    """The tolerances ``--tolerances`` asks for (the packaged ones without it); numpy-free."""
    from ..verdicts.tolerances import Tolerances, default_tolerances   # numpy-free: keeps --help fast
    path = getattr(args, "tolerances", None)
    return default_tolerances() if path is None else Tolerances.load_overrides(path)


def load_aircraft_arg(args) -> "AircraftData":
    """The ``--aircraft`` data file with ``--derivative-frame`` applied (the one place it is)."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear import load_aircraft
    from rq4verify.linear.errors import InputError
    if isinstance(args.aircraft, str) and args.aircraft.startswith("jsbsim:"):
        raise InputError(f"rq4-verify {args.command} does not take a JSBSim model yet (--aircraft "
                         f"{args.aircraft}); the commands that do: {', '.join(JSBSIM_COMMANDS)}")
    if getattr(args, "jsbsim_root", None) is not None:
        raise InputError("--jsbsim-root needs --aircraft jsbsim:NAME (the model in that root)")
    return load_aircraft(args.aircraft).with_derivative_frame(getattr(args, "derivative_frame", None))


def resolve_condition(args, aircraft: "AircraftData") -> "FlightCondition":
    """The FlightCondition the arguments ask for; InputError if they conflict."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.errors import InputError
    from rq4verify.linear.flight_condition import FlightCondition

    explicit = args.altitude_m is not None or args.speed_kt is not None
    density = getattr(args, "density_kg_m3", None)
    if args.condition is not None and explicit:
        raise InputError("give either --condition or --altitude-m/--speed-kt, not both")
    if explicit:
        if args.altitude_m is None or args.speed_kt is None:
            raise InputError("give both --altitude-m and --speed-kt (or --condition NAME)")
        return FlightCondition.from_isa(args.altitude_m, args.speed_kt, density_kg_m3=density)
    cond = FlightCondition.named(aircraft, args.condition or "mission")
    if density is not None:
        cond = FlightCondition.from_isa(cond.altitude_m, cond.speed_kt, density_kg_m3=density,
                                        name=cond.name)
    return cond


def output_folder(args, path):
    """``rq4verify._io.output_folder(path)`` saying on stderr when it waits for another command."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify._io import output_folder as _folder

    def waiting(p):
        print(f"rq4-verify {args.command}: waiting for another rq4-verify command writing into '{p}'",
              file=sys.stderr, flush=True)
    return _folder(path, on_wait=waiting)


#: The three options of every command, one meaning each (README, "Commands"; tested over all commands).
JSON_HELP = "print the result as one JSON document on stdout instead of text (nothing else on stdout)"
QUIET_HELP = ("no progress bar (none either off a terminal or with CI set); the result is printed "
              "all the same")


def add_output_arguments(parser: argparse.ArgumentParser, out_help: str | None = None, *,
                         out_default: str | None = None, out_required: bool = False,
                         out_metavar: str = "DIR") -> None:
    """``--json``, ``--out`` and ``--quiet``, with the same meaning on every command.

    ``--json``: the result as one JSON document on stdout. ``--out``: where the command's files
    go (a folder, written atomically; ``export``: a file); without ``out_help`` the folder gets
    ``<command>.json``, the ``--json`` document. ``--quiet``: no progress bar, nothing else.
    """
    parser.add_argument("--json", action="store_true", help=JSON_HELP)
    if out_help is None:
        out_help = ("also write the result into DIR as <command>.json (the --json document; "
                    "created if needed, written atomically)")
    parser.add_argument("--out", metavar=out_metavar, default=out_default, required=out_required,
                        help=out_help)
    parser.add_argument("--quiet", action="store_true", help=QUIET_HELP)


def write_json_document(args, doc, out_dir=None) -> "object":
    """``<out>/<command>.json`` holding ``doc`` (atomically, in the locked folder ``out_dir`` or
    ``args.out``); the path written."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify._io import OutputSet

    # imported when the command runs, not at the top: keeps --help fast
    from ..io import to_jsonable
    text = json.dumps(to_jsonable(doc), indent=2, allow_nan=False) + "\n"
    if out_dir is not None:
        with OutputSet(out_dir, owned=(f"{args.command}.json",)) as out:
            return out.write_text(f"{args.command}.json", text)
    with output_folder(args, args.out) as folder:
        with OutputSet(folder, owned=(f"{args.command}.json",)) as out:
            return out.write_text(f"{args.command}.json", text)


def print_json(obj) -> None:
    """Print ``obj`` as JSON: complex numbers as [re, im], non-finite floats as null."""
    # imported when the command runs, not at the top: keeps --help fast
    from ..io import to_jsonable
    json.dump(to_jsonable(obj), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
