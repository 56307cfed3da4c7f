"""``rq4-verify uncertainty``: Monte Carlo of the modes over the derivatives' uncertainty."""

from __future__ import annotations

import contextlib
import sys

from ._common import (add_aircraft_argument, add_category_argument, add_condition_arguments,
                      add_output_arguments, load_aircraft_arg, output_folder, print_json,
                      resolve_condition)

NAME = "uncertainty"
HELP = ("Monte Carlo of the modes and MIL-F-8785C levels over the derivatives' printed precision (or a "
        "relative spread), optionally confirmed in JSBSim on some draws (exit 0, 1 if a JSBSim draw "
        "disagrees, 2 bad input)")

#: Default number of draws.
DEFAULT_SAMPLES = 2000
#: Below this many draws the default --jobs is 1: a draw costs ~1 ms of CPU and starting a fork
#: pool of two and collecting its tables ~0.1 s (measured), so under ~200 draws (0.2 s of work)
#: a second process saves less than it costs.
SERIAL_BELOW_DRAWS = 200


def add_arguments(parser):
    from .sweep import add_executor_arguments
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, metavar="N",
                        help=f"number of drawn aircraft (default {DEFAULT_SAMPLES})")
    parser.add_argument("--model", default="printed", metavar="printed|relative:P",
                        help="how the derivatives are drawn: 'printed' (default: uniform within each "
                             "one's printed precision, half a unit of its last digit) or 'relative:P' "
                             "(Gaussian, 1-sigma P times the value, e.g. relative:0.05)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="random seed (default 0); draw i depends only on (S, i)")
    parser.add_argument("--jsbsim", type=int, default=0, metavar="K",
                        help="also write, trim and linearize the first K drawn aircraft in JSBSim and "
                             "compare their modes with the analytic model (default 0)")
    add_category_argument(parser)
    add_executor_arguments(parser)
    add_output_arguments(parser, "also write draws.csv, uncertainty.json (the --json document), "
                                 "jsbsim.csv and figures/ (mode histograms, CAP-zeta and Dutch-roll "
                                 "scatter) into DIR")


def _executor(args):
    from ..flying.executor import ExecutorSpec, default_jobs
    jobs = args.jobs
    if jobs is None:
        jobs = 1 if args.samples < SERIAL_BELOW_DRAWS else default_jobs()
    return ExecutorSpec(jobs=jobs, scheduler=args.scheduler)


def _g(x, nd=5) -> str:
    return "-" if x is None else f"{x:.{nd}g}"


def uncertainty_lines(doc: dict) -> list[str]:
    """The text summary of an ``uncertainty`` document."""
    c, counts = doc["condition"], doc["counts"]
    lines = [f"{doc['aircraft']}: {c['altitude_m']:.0f} m, {c['speed_kt']:.1f} kt TAS; derivative frame "
             f"{doc['derivative_frame']}; {counts['samples']} draws, {doc['spread']['description']}, "
             f"seed {doc['seed']}",
             f"draws with a level trim {counts['ok']}, without {counts['no_trim']}, failed {counts['error']}"]
    lines += [f"  {r}" for r in doc["no_trim_or_error_reasons"]]
    lines += ["", f"{'mode':<13} {'quantity':<18} {'nominal':>11} {'mean':>11} {'5 %':>11} {'95 %':>11} "
                  f"{'band/nom':>9}"]
    for mode, m in doc["modes"].items():
        for q, v in m["quantities"].items():
            band = v["band_5_95_fraction"]
            lines.append(f"{mode:<13} {q:<18} {_g(v['nominal']):>11} {_g(v['mean']):>11} {_g(v['p5']):>11} "
                         f"{_g(v['p95']):>11} {'-' if band is None else f'{100 * band:.3g} %':>9}")
    lines += ["", f"{'mode':<13} {'P(unstable)':>11}  P(Level 1 / 2 / 3 / worse / not assessed), "
                  f"category {doc['category']}, class {doc['class']}"]
    for mode, m in doc["modes"].items():
        p = m["level_probabilities"]
        pu = m["probability_unstable"]
        lines.append(f"{mode:<13} {'-' if pu is None else f'{100 * pu:.1f} %':>11}  "
                     + " / ".join(f"{100 * p[k]:.1f}" for k in ("1", "2", "3", "4", "not_assessed"))
                     + f" %; nominal level {m['nominal_level']}; named otherwise by proximity to "
                       f"the nominal roots: {m['n_identity_conflicts']} draws")
    j = doc["jsbsim"]
    if j["draws"]:
        n = j["counts"]
        lines += ["", f"JSBSim, first {j['draws']} draws (write, trim, linearize; modes vs the analytic model "
                      f"at JSBSim's trim): {n['validated']} agree, {n['mismatch']} differ, "
                      f"{n['no_trim']} no trim, {n['error']} failed"]
        for w in j["worst"]:
            lines.append(f"  largest {w['mode']} {w['quantity']}: {w['rel_diff']:+.3g} relative (draw "
                         f"{w['draw']}; tolerance {w['rtol']:g})")
        for r in j["results"]:
            if r["status"] != "validated":
                lines.append(f"  draw {r['draw']}: {r['status'].upper()} {r['reason']}")
    return lines


def run(args) -> int:
    from rq4verify.linear.uncertainty import SpreadModel

    from ..runs.uncertainty import check_counts, check_seed, run_uncertainty

    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    spread = SpreadModel.parse(args.model)
    check_counts(args.samples, args.jsbsim)
    check_seed(args.seed)
    executor = _executor(args)
    written = {}
    # --out: locked, and removed again if the job fails (rq4verify._io.output_folder), as sas and run
    folder = output_folder(args, args.out) if args.out else contextlib.nullcontext()
    with folder as out:
        result = run_uncertainty(aircraft, condition, args.samples, spread, seed=args.seed,
                                 executor=executor, jsbsim=args.jsbsim, category=args.category,
                                 quiet=args.quiet)
        if out is not None:
            from ..report.uncertainty_report import write_uncertainty
            written = write_uncertainty(result, out)
    doc = result.to_dict()
    if args.json:
        print_json(doc)
    else:
        print("\n".join(uncertainty_lines(doc)))
        print(f"\n{args.samples} draws in {result.wall_time_s:.2f} s on {executor.describe()}"
              + (f"; JSBSim draws {result.jsbsim_wall_time_s:.2f} s" if args.jsbsim else ""))
        for kind in ("csv", "json"):
            if kind in written:
                print(f"{kind}: {written[kind]}")
        bad = [j for j in result.jsbsim if not j.ok]
        for j in bad:
            print(f"  JSBSim draw {j.draw}: {j.status} {j.reason}", file=sys.stderr)
        if args.jsbsim:   # the only judged part (README, Exit codes: FAIL printed <=> exit 1)
            print(f"{'PASS' if result.passed else 'FAIL'}: {args.jsbsim - len(bad)} of {args.jsbsim} "
                  f"JSBSim draws agree with the analytic model")
    return 0 if result.passed else 1
