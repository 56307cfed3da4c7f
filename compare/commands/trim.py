"""``rq4-verify trim``: level-flight trim of the generated aircraft in JSBSim."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      load_aircraft_arg, print_json, resolve_condition, write_json_document)

NAME = "trim"
HELP = "trim the JSBSim model in level flight (FGTrim full trim) at a condition"


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    add_output_arguments(parser)


def run(args) -> int:
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.nonlinear.trim import trim_jsbsim

    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    with TempDir("trim") as tmp:
        t = trim_jsbsim(aircraft, condition, root_dir=tmp)
    d = t.to_dict()
    d["condition"] = condition.to_dict()
    if args.out:
        write_json_document(args, d)
    if args.json:
        print_json(d)
        return 0
    print(f"condition {condition.name}: {condition.altitude_m:.0f} m, {condition.speed_kt:.1f} kt TAS")
    print(f"  {t.altitude_statement}; density {t.density_kg_m3:.6f} kg/m^3, "
          f"g {t.gravity_mps2:.6f} m/s^2")
    print(f"  converged {t.converged}: alpha {t.alpha_deg:.5f} deg, theta {t.theta_deg:.5f} deg, "
          f"elevator {t.elevator_deg:.4f} deg, throttle {t.throttle:.5f}, thrust {t.thrust_N:.1f} N")
    print(f"  CL {t.CL:.5f}, CD {t.CD:.5f}")
    print(f"  residuals: udot {t.udot_mps2:.2e} vdot {t.vdot_mps2:.2e} wdot {t.wdot_mps2:.2e} m/s^2; "
          f"pdot {t.pdot_rad_s2:.2e} qdot {t.qdot_rad_s2:.2e} rdot {t.rdot_rad_s2:.2e} rad/s^2")
    return 0
