"""What the commands that take ``--aircraft jsbsim:NAME`` share: the model, its condition, its trim.

Imported by those commands' ``run`` only (it pulls in JSBSim through :mod:`rq4verify.nonlinear`).
A data-file aircraft can go the same way (``derive``): its generated JSBSim model
(:func:`rq4verify.aircraft_xml.write_aircraft`) is loaded from a temporary root like any other.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

from rq4verify.linear.errors import InputError   # numpy-free: the parser imports this module


@dataclass
class JsbsimSession:
    """A loaded, trimmed JSBSim model and where its condition came from."""

    model: object
    condition: object
    condition_source: str
    trim: object


def _condition(args, spec):
    """The FlightCondition of the arguments (or an initialization file) and where it came from."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear.jsbsim_model import jsbsim_condition
    explicit = args.altitude_m is not None or args.speed_kt is not None
    if getattr(args, "density_kg_m3", None) is not None:
        raise InputError("JSBSim uses ISA density; drop --density-kg-m3 with --aircraft jsbsim:NAME")
    if args.condition is not None and explicit:
        raise InputError("give either --condition or --altitude-m/--speed-kt, not both")
    if explicit:
        if args.altitude_m is None or args.speed_kt is None:
            raise InputError("give both --altitude-m and --speed-kt (or --condition NAME)")
        return FlightCondition.from_isa(args.altitude_m, args.speed_kt), "--altitude-m/--speed-kt"
    return jsbsim_condition(spec, args.condition)


def jsbsim_condition_of(args, spec):
    """The FlightCondition of the arguments (or an initialization file) and where it came from."""
    return _condition(args, spec)


@contextlib.contextmanager
def jsbsim_session(args, spec):
    """Load ``spec``, resolve the condition (arguments or initialization file) and trim."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.nonlinear.jsbsim_model import load_jsbsim_aircraft, trim_jsbsim
    condition, source = _condition(args, spec)
    with load_jsbsim_aircraft(spec) as model:
        trim = trim_jsbsim(model, condition)
        yield JsbsimSession(model, condition, source, trim)


@contextlib.contextmanager
def generated_session(args, aircraft, condition):
    """A data-file aircraft through its generated JSBSim model (a temporary root), trimmed."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify._tempdirs import TempDir
    from rq4verify.aircraft_xml import write_aircraft
    from rq4verify.nonlinear.jsbsim_model import load_jsbsim_aircraft, resolve_model, trim_jsbsim
    with TempDir("derive") as root:
        write_aircraft(aircraft, root)
        spec = resolve_model(f"jsbsim:{aircraft.name}", root)
        with load_jsbsim_aircraft(spec) as model:
            trim = trim_jsbsim(model, condition)
            yield JsbsimSession(model, condition, f"the data file's condition {condition.name}", trim)
