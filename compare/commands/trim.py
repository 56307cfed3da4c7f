"""``rq4-verify trim``: level-flight trim of the generated aircraft in JSBSim."""

from __future__ import annotations

from rq4verify._tempdirs import TempDir

from ._common import (add_aircraft_argument, add_condition_arguments, add_output_arguments,
                      jsbsim_spec_from_args, load_aircraft_arg, print_json, resolve_condition,
                      write_json_document)

NAME = "trim"
HELP = ("trim the JSBSim model in level flight (FGTrim full trim) at a condition: the one generated "
        "from the data file, or a JSBSim model (--aircraft jsbsim:NAME) through its own controls")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    add_output_arguments(parser)


def run(args) -> int:
    from rq4verify.nonlinear.trim import trim_level

    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        return _run_jsbsim(args, spec)
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    with TempDir("trim") as tmp:
        t = trim_level(aircraft, condition, root_dir=tmp)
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


def _run_jsbsim(args, spec) -> int:
    import math

    from ._jsbsim import jsbsim_session

    with jsbsim_session(args, spec) as ses:
        t = ses.trim
        d = {"model": spec.to_dict(), "condition_source": ses.condition_source, **t.to_dict()}
    if args.out:
        write_json_document(args, d)
    if args.json:
        print_json(d)
        return 0
    c = t.condition
    print(f"{spec.label}: {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS ({ses.condition_source}); "
          f"Mach {t.mach:.3f}, density {t.density_kg_m3:.6f} kg/m^3")
    print(f"  gravitation {t.gravity_mps2:.5f} m/s^2, specific force of level flight "
          f"{t.specific_force_mps2:.5f} m/s^2 (JSBSim's rotating Earth)")
    print(f"  converged: alpha {math.degrees(t.alpha_rad):.5f} deg, theta {math.degrees(t.theta_rad):.5f} "
          f"deg, phi {math.degrees(t.phi_rad):.4f} deg, beta {math.degrees(t.beta_rad):.4f} deg")
    print("  trim controls: " + ", ".join(f"{k} {v:+.5f}" for k, v in t.commands.items()))
    print("  engines: " + "; ".join(f"{e.index} {e.kind}/{e.thruster} "
                                     f"{'running' if e.running else 'NOT running'}, thrust "
                                     f"{e.thrust_N:.1f} N" + (f", {e.rpm:.0f} rpm" if e.rpm else "")
                                     for e in t.engines))
    print("  surfaces [deg]: " + ", ".join(f"{k.split('/')[-1]} {math.degrees(v):+.4f}"
                                           for k, v in t.positions.items() if v != 0.0))
    print("  configuration: " + "; ".join(t.configuration))
    print("  residuals: " + ", ".join(f"{k} {v:.2e}" for k, v in t.residuals.items()))
    return 0
