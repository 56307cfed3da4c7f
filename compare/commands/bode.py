"""``rq4-verify bode``: frequency-domain validation of the linear model against JSBSim sweeps.

Flies small multisines (and sinestreams at the modal frequencies) on
elevator, aileron and rudder from a JSBSim trim, estimates every channel's
frequency response (H1, coherence), fits the linear model's TF structure to
it and compares with the linear model at the same trimmed condition
(:mod:`rq4verify.compare.frequency.validation`).

JSON (``--json``): one key per channel (``"theta/elevator"``, ...) with
``band_rad_s`` [lo, hi] (gamma^2 >= 0.9), ``max_mag_error_db``,
``max_phase_error_deg`` over that band, ``fit`` (``gain``, ``zeros``,
``poles`` as [re, im], ``delay_s``, ``cost``), ``fitted_modes`` and
``modal_magnitudes``; and ``meta`` with the condition, settings, bands,
records and (at the seed condition) the report's modal magnitudes.
``--out DIR`` writes ``bode.json`` (with the estimates), one CSV of each
estimate and Bode/Nichols figures (SVG), atomically.

With ``--aircraft jsbsim:NAME`` the same records fly through the JSBSim model's own surface
commands, against the linear model of the derivatives extracted at JSBSim's trim, each output
estimated per MEASURED surface with the share of a surface the FCS moves by itself taken out
(:mod:`rq4verify.compare.runs.jsbsim_bode`); ``meta`` then also holds ``jsbsim`` (the model, the
condition's source, the trim, the feedback loops, the notes).
"""

from __future__ import annotations


from rq4verify.errors import InputError

from ._common import (add_aircraft_argument, add_condition_arguments, add_jobs_argument,
                      add_output_arguments, add_tolerances_argument, condition_label, jobs_from_args,
                      jsbsim_spec_from_args, load_aircraft_arg, output_folder, print_json,
                      resolve_condition, tolerances_from_args)

NAME = "bode"
HELP = "frequency sweeps in JSBSim vs the linear model: Bode/Nichols, coherence, TF fits"


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    add_output_arguments(parser, "also write bode.json (the --json document with the estimates), "
                                 "estimate CSVs and Bode/Nichols figures (SVG) into DIR")
    parser.add_argument("--dt-s", type=float, default=None,
                        help="one integration step [s] for every record (default: the design's "
                             "per record, the coarsest m/120 s, or 1/(120 k) if finer is needed, "
                             "that the aircraft's fastest mode and the record's band top allow)")
    from rq4verify.compare.verdicts.tolerances import default_tolerances   # numpy-free: keeps --help fast
    coherence_min = default_tolerances().frequency.coherence_min
    parser.add_argument("--coherence-min", type=float, default=None,
                        help=f"gamma^2 below which points are excluded from fits (default "
                             f"{coherence_min:g}, [frequency] coherence_min of the tolerances)")
    add_tolerances_argument(parser)
    parser.add_argument("--surfaces", default="elevator,aileron,rudder",
                        help="comma-separated surfaces to sweep (default: all three)")
    parser.add_argument("--no-sinestreams", action="store_true",
                        help="read modal magnitudes off the multisine estimate instead of flying "
                             "single sines at the modal frequencies")
    add_jobs_argument(parser, "independent JSBSim records")


def _settings(args):
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.frequency.validation import SweepSettings   # numpy: imported when the command runs
    kw = {"coherence_min": args.coherence_min, "sinestreams": not args.no_sinestreams}
    if args.dt_s is not None:
        if not 0 < args.dt_s <= 0.05:
            raise InputError("--dt-s must be in (0, 0.05] s")
        hz = 1.0 / args.dt_s
        if abs(hz - round(hz)) > 1e-6:
            raise InputError("--dt-s must be 1/N s with N a whole number (each record logs at a whole "
                             "divisor of the integration rate)")
        kw.update(coarse_dt_s=args.dt_s, fine_dt_s=args.dt_s)
    if args.coherence_min is not None and not 0 < args.coherence_min < 1:
        raise InputError("--coherence-min must be between 0 and 1")
    return SweepSettings(**kw)


def bode_report(validation, tol, jsbsim=None) -> dict:
    """The ``bode --json`` document (``jsbsim``: a JSBSim model's JsbsimBodeResult, in ``meta``)."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.reference.magnitudes import seed_comparison   # numpy: when the command runs
    doc = {name: ch.to_dict() for name, ch in validation.channels.items()}
    meta = validation.to_dict()
    meta.pop("channels")
    if validation.condition.name == "seed" and jsbsim is None:
        meta["seed_modal_magnitudes"] = [r.to_dict() for r in seed_comparison(validation, tol)]
    if jsbsim is not None:
        meta["jsbsim"] = jsbsim.to_dict()
    doc["meta"] = meta
    return doc


def write_outputs(validation, out_dir, tol, jsbsim=None) -> list:
    """bode.json, <channel>.csv, <channel>_bode.svg, <channel>_nichols.svg in ``out_dir``
    (:data:`rq4verify.compare.report.style.FIGURE_FORMAT`)."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.frequency.curves import bode_curves
    from rq4verify._io import OutputSet
    from rq4verify._text import json_text
    from rq4verify.compare.report.bode_plots import bode_figure, nichols_figure
    from rq4verify.compare.report.style import FIGURE_FORMAT, figure_bytes
    doc = bode_report(validation, tol, jsbsim=jsbsim)
    for name, ch in validation.channels.items():
        doc[name]["estimate"] = ch.estimate.to_dict()
    with OutputSet(out_dir, command="bode") as out:   # all or none; every path checked to stay inside out_dir
        written = [out.write_text("bode.json", json_text(doc))]
        for name, ch in validation.channels.items():
            stem = name.replace("/", "_")
            written.append(out.write_text(f"{stem}.csv", ch.estimate.to_pandas().to_csv(index=False)))
            alt = ch.reference == "altitude_coupled"
            curves = bode_curves(ch, validation.linear_alt if alt else validation.linear,
                                 constant_density_model=validation.linear if alt else None)
            written.append(out.write_bytes(f"{stem}_bode.{FIGURE_FORMAT}", figure_bytes(bode_figure(curves))))
            written.append(out.write_bytes(f"{stem}_nichols.{FIGURE_FORMAT}",
                                           figure_bytes(nichols_figure(curves))))
    return written


def _f(x, fmt):
    return "-" if x is None else format(x, fmt)


def _surfaces(args) -> tuple:
    from rq4verify.vocabulary import SURFACES   # numpy-free: keeps --help fast
    surfaces = tuple(s.strip() for s in args.surfaces.split(",") if s.strip())
    bad = [s for s in surfaces if s not in SURFACES]
    if bad or not surfaces:
        raise InputError(f"--surfaces takes a comma-separated subset of {', '.join(SURFACES)}")
    return surfaces


def run(args) -> int:
    tol = tolerances_from_args(args)
    surfaces = _surfaces(args)
    spec = jsbsim_spec_from_args(args)
    if spec is not None:
        return _bode_jsbsim(args, spec, tol, surfaces)
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.runs.bode import validate   # numpy: imported when the command runs
    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.flying.executor import ExecutorSpec
    validation = validate(aircraft, condition, _settings(args), tolerances=tol, surfaces=surfaces,
                          executor=ExecutorSpec(jobs=jobs_from_args(args)), quiet=args.quiet)
    c = condition
    return _report(args, validation, tol, f"{aircraft.title}: {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS; "
                                          f"linear models at JSBSim's trim")


def _bode_jsbsim(args, spec, tol, surfaces) -> int:
    """``bode --aircraft jsbsim:NAME``: the records through the model's commands, estimated per
    measured surface, against the extracted model (:func:`rq4verify.compare.runs.jsbsim_bode.jsbsim_bode`).
    Records fly in this process (``--jobs`` is not used: a model's records share its trim)."""
    # imported when the command runs, not at the top: keeps --help fast
    from rq4verify.compare.runs.jsbsim_bode import jsbsim_bode

    from ._jsbsim import jsbsim_condition_of   # keeps --help fast (it pulls in JSBSim)
    condition, source = jsbsim_condition_of(args, spec)
    result = jsbsim_bode(spec, condition, _settings(args), tolerances=tol, surfaces=surfaces,
                         condition_source=source)
    title = (f"{result.model} at {condition_label(condition)} ({source}); the extracted bare airframe at "
             f"JSBSim's trim against estimates per measured surface")
    return _report(args, result.validation, tol, title, jsbsim=result)


def _report(args, validation, tol, title: str, jsbsim=None) -> int:
    """Write ``--out``, print ``--json`` or the table; the exit code (0: the command measures)."""
    if args.out:
        with output_folder(args, args.out) as out:
            write_outputs(validation, out, tol, jsbsim=jsbsim)
    doc = bode_report(validation, tol, jsbsim=jsbsim)
    if args.json:
        print_json(doc)
        return 0
    print(title)
    print("|dmag|, |dphase|: the JSBSim estimate against the reference model of each channel "
          "('vs': alt = altitude-coupled 5-state, 4st = constant-density 4-state), over the "
          "coherent band")
    print("fitted modes: the Bode fit's (the reference model's structure: elevator channels the "
          "altitude-coupled model's, height root held) against the reference model's, in brackets; "
          "the phugoid also against the constant-density 4-state model's [4st]")
    cd_phugoid = validation.linear.modes.phugoid
    print(f"{'channel':<16} {'vs':<4} {'band [rad/s]':<18} {'|dmag| dB':>9} {'|dphase| deg':>12} "
          f"{'J fit':>7} {'delay ms':>8}  fitted modes (reference) [4st]")
    for name, ch in validation.channels.items():
        b = ch.band_rad_s
        band = "-" if b is None else f"{b[0]:.3g}-{b[1]:.3g}"
        modes = []
        for m, d in ch.fitted_modes.items():
            if d["fitted"].get("fixed"):
                continue
            if "wn_rad_s" in d["fitted"]:
                alt = (f" [{cd_phugoid.wn_rad_s:.4g}, z {cd_phugoid.zeta:.3f}]"
                       if m == "phugoid" and ch.reference == "altitude_coupled" else "")
                modes.append(f"{m} {d['fitted']['wn_rad_s']:.4g} ({d['linear']['wn_rad_s']:.4g}) "
                             f"z {d['fitted']['zeta']:.3f} ({d['linear']['zeta']:.3f}){alt}")
            else:
                modes.append(f"{m} tau {d['fitted']['tau_s']:.4g} ({d['linear']['tau_s']:.4g}) s")
        vs = "alt" if ch.reference == "altitude_coupled" else "4st"
        print(f"{name:<16} {vs:<4} {band:<18} {_f(ch.max_mag_error_db, '9.3f')} "
              f"{_f(ch.max_phase_error_deg, '12.2f')} {ch.fit.cost:7.2f} "
              f"{1e3 * ch.fit.delay_s:8.2f}  {'; '.join(modes)}")
    seed = doc["meta"].get("seed_modal_magnitudes")
    if seed:
        print("\nreport modal magnitudes [dB]: printed / nonlinear estimate / verdict")
        for r in seed:
            print(f"  Table {r['table']:<5} {r['function']:<16} {r['quantity']:<22} "
                  f"{r['printed_db']:8.2f} {_f(r['estimate_db'], '8.2f')}  {r['verdict']}")
    if jsbsim is not None:
        # imported when the command runs, not at the top: keeps --help fast
        from rq4verify.compare.verdicts.checks import Verdict
        v = Verdict.of(validation.checks)
        loops = jsbsim.feedback.get("loops") or {}
        print(f"\nchecks ([frequency] tolerances): {v.n_passed} passed, {v.n_failed} failed, "
              f"{v.n_not_judged} not judged of {v.n_checks}")
        print("FCS loops (taken out of the estimates where they move another surface): "
              + (", ".join(f"{k} <- {', '.join(f'{s} {g:.3g}' for s, g in d.items())}" for k, d in loops.items())
                 or "none"))
        for note in jsbsim.notes:
            print(f"note: {note}")
    if args.out:
        print(f"\nwrote {args.out}")
    return 0
