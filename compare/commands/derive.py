"""``rq4-verify derive``: stability and control derivatives extracted from a JSBSim model at its trim."""

from __future__ import annotations

from ._common import (add_aircraft_argument, add_condition_arguments,
                      add_output_arguments, jsbsim_spec_from_args, load_aircraft_arg, print_json,
                      resolve_condition)

NAME = "derive"
HELP = ("trim a JSBSim model (--aircraft jsbsim:NAME; or the one generated from a data file) and "
        "extract its stability and control derivatives by finite differences of JSBSim's own "
        "forces and moments (surfaces held, error estimate per derivative); --out FILE writes them "
        "as an aircraft data file (TOML) that every command reads")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    add_output_arguments(parser, "the aircraft data file to write (TOML, atomically; see "
                                 "docs/data-file.md)", out_metavar="FILE")


def extraction_summary(ext, condition_source: str) -> list[str]:
    """The text report of an :class:`~rq4verify.nonlinear.extract.Extraction`."""
    import math
    t = ext.trim
    c = t.condition
    lines = [f"{t.model}: {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS ({condition_source}); trim "
             f"alpha {math.degrees(t.alpha_rad):.4f} deg, Mach {t.mach:.3f}, {ext.evaluations} JSBSim "
             f"evaluations",
             "derivative        value        error estimate  (per rad; u per u_hat = dV/V; rates per "
             "unit c/(2V), b/(2V); body axes, this project's signs)"]
    for name, d in ext.derivatives.items():
        flag = (f"  BREAKPOINT: one-sided {d.slope_minus:.6g} / {d.slope_plus:.6g}" if d.breakpoint
                else "")
        lines.append(f"  {name:<14} {d.value:+12.6g}   {d.error:.1e}{flag}")
    lines.append("controls (reference surface, sign to this project's convention, gearing per unit "
                 "command; FCS feedback d(delta)/d(state)):")
    for k in ("elevator", "aileron", "rudder"):
        cm = ext.controls[k]
        gains = ", ".join(f"{s} {v:+.4g}" for s, v in cm.fcs_gain.items() if v != 0.0) or "none"
        others = ", ".join(p for p in cm.surfaces if p != cm.reference)
        lines.append(f"  {k:<9} {cm.reference} ({cm.convention}, sign {cm.sign:+.0f}), "
                     f"{math.degrees(cm.gearing_rad):.4g} deg per unit {cm.command}"
                     f"{'; also moves ' + others if others else ''}; FCS feedback: {gains}")
    p = ext.propulsion
    lines.append(f"propulsion: thrust {p['thrust_N']:.1f} N at {math.degrees(p['thrust_angle_rad']):.3f} "
                 f"deg, {p['thrust_offset_m']:+.4f} m above the CG; n = {p['speed_exponent']:.5f} "
                 f"(T ~ V^n), density exponent {p['density_exponent_measured']:.4f}; "
                 f"dT/d(throttle) {p['thrust_per_throttle_N']:.1f} N, full throttle "
                 f"{p['full_throttle_thrust_N']:.1f} N")
    m = ext.mass
    lines.append(f"mass {m['mass_kg']:.2f} kg; Ixx {m['Ixx_kg_m2']:.6g}, Iyy {m['Iyy_kg_m2']:.6g}, Izz "
                 f"{m['Izz_kg_m2']:.6g}, Ixz {m['Ixz_kg_m2']:+.6g} (+integral x z dm), Ixy "
                 f"{m['Ixy_kg_m2']:+.4g}, Iyz {m['Iyz_kg_m2']:+.4g} kg m^2; S {m['wing_area_m2']:.4f} m^2, "
                 f"b {m['span_m']:.4f} m, c {m['chord_m']:.4f} m")
    big = sorted(((k, v) for k, v in ext.outside_schema.items() if v != 0.0), key=lambda kv: -abs(kv[1]))
    if big:
        lines.append("outside the data file's schema (largest): "
                     + ", ".join(f"{k} {v:+.3g}" for k, v in big[:8]))
    dyn = {k: v for k, v in ext.fcs_dynamic.items() if v > 1e-6}
    if dyn:
        lines.append("FCS with state (a repeated evaluation moves the surfaces again): "
                     + ", ".join(f"{k} {v:.3g}" for k, v in dyn.items()))
    if ext.breakpoints:
        lines.append(f"table breakpoints inside the stencil: {', '.join(ext.breakpoints)}")
    return lines


def run(args) -> int:
    import time
    from pathlib import Path

    from rq4verify._io import atomic_write_text
    from rq4verify.linear.errors import InputError
    from rq4verify.nonlinear.extract import extract_derivatives

    from ._jsbsim import generated_session, jsbsim_session

    if args.out and Path(args.out).is_dir():
        raise InputError(f"--out '{args.out}' is a directory; give the data file to write "
                         f"(e.g. {Path(args.out) / 'derived.toml'})")
    spec = jsbsim_spec_from_args(args)
    t0 = time.perf_counter()
    if spec is not None:
        session = jsbsim_session(args, spec)
    else:
        aircraft = load_aircraft_arg(args)
        session = generated_session(args, aircraft, resolve_condition(args, aircraft))
    with session as ses:
        ext = extract_derivatives(ses.model, ses.trim)
    wall = time.perf_counter() - t0
    path = None
    if args.out:
        try:
            path = atomic_write_text(args.out, ext.data_file_text)
        except OSError as exc:
            raise InputError(f"cannot write --out '{args.out}': {exc.strerror or exc}") from None
    if args.json:
        print_json({"path": None if path is None else str(path), "condition_source": ses.condition_source,
                    "wall_time_s": wall, **ext.to_dict()})
        return 0
    for line in extraction_summary(ext, ses.condition_source):
        print(line)
    print(f"{'written ' + str(path) if path else 'no --out: nothing written'} ({wall:.2f} s)")
    return 0
