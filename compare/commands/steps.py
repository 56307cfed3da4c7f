"""``rq4-verify steps``: nonlinear steps and ramps against the linear transfer functions."""

from __future__ import annotations

import math

from linear.errors import InputError

from ._common import (add_aircraft_argument, add_condition_arguments, load_aircraft_arg,
                      print_json, resolve_condition)

NAME = "steps"
HELP = "JSBSim step/ramp responses vs the linear model: NRMSE, peak, steady value per channel"

SURFACES = ("elevator", "aileron", "rudder")
KINDS = ("step", "ramp")


def add_arguments(parser):
    add_aircraft_argument(parser)
    add_condition_arguments(parser, density=False)
    parser.add_argument("--amplitude-deg", type=float, default=1.0,
                        help="input amplitude [deg] (step height, ramp plateau at 10 s); default 1")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="write CSV histories and PNG comparison plots into DIR")


def compute_steps(aircraft, condition, amplitude_deg: float, tol=None):
    """Fly every surface x {step, ramp} and compare with the 4-state and altitude-coupled models.

    Returns
    -------
    list of compare.timeseries.RunComparison
    """
    from compare.timeseries import (REPORT_RAMP_TIME_S, Tolerances, compare_run,
                                    lateral_duration_s, longitudinal_window, model_at_trim)
    from nonlinear.runner import InputSignal, Simulator

    if not (math.isfinite(amplitude_deg) and 0.0 < abs(amplitude_deg) <= 15.0):
        raise InputError(f"--amplitude-deg must be non-zero and at most 15 deg, got {amplitude_deg}")
    tol = tol or Tolerances.load()
    sim = Simulator(aircraft, condition)
    tr = sim.trim
    models = {label: model_at_trim(aircraft, condition, tr.density_kg_m3, tr.gravity_mps2, coupled)
              for label, coupled in (("4-state", False), ("altitude-coupled", True))}
    out = []
    for surf in SURFACES:
        for kind in KINDS:
            inp = InputSignal.from_degrees(surf, kind, amplitude_deg, ramp_time_s=REPORT_RAMP_TIME_S)
            if surf == "elevator":
                duration = max(longitudinal_window(m, tol).end_s for m in models.values())
            else:
                duration = lateral_duration_s(models["4-state"], tol)
            try:
                run = sim.run([inp], duration, 40.0)
            except InputError:   # diverged: keep the part before the divergence
                run = sim.run([inp], duration / 4.0, 40.0)
            for label, m in models.items():
                if surf != "elevator" and label != "4-state":
                    continue   # the lateral model is the same in both
                out.append(compare_run(run.history, sim.dt_s, [inp], m,
                                       label if surf == "elevator" else "lateral", tol,
                                       condition.name))
    return out


def plot_comparison(comparison):
    """Figure of the linear vs nonlinear histories of one comparison (matplotlib, Agg)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    chans = comparison.channels
    fig, axes = plt.subplots(len(chans), 1, figsize=(8, 1.9 * len(chans)), sharex=True)
    lin, nl = comparison.linear, comparison.nonlinear
    for ax, c in zip(axes, chans):
        ax.plot(nl["t_s"], nl[c.channel], label="JSBSim", lw=1.4)
        ax.plot(lin["t_s"], lin[c.channel], "--", label=f"linear ({comparison.model_label})", lw=1.1)
        ax.axvline(c.window.end_s, color="0.6", lw=0.8)
        ax.set_ylabel(c.channel)
        ax.set_title(f"NRMSE {100 * c.nrmse:.2f} %", fontsize=8, loc="right")
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{comparison.condition_name}: {comparison.label}")
    fig.tight_layout()
    return fig


def write_outputs(comparisons, out_dir) -> list:
    """CSV histories and PNG plots, written atomically; returns the paths."""
    from compare.io import atomic_write_bytes, atomic_write_text, ensure_dir
    from compare.plots import figure_png_bytes

    d = ensure_dir(out_dir)
    paths = []
    for c in comparisons:
        stem = f"{c.condition_name}_{c.label.replace(' ', '_')}_{c.model_label}"
        merged = c.nonlinear.merge(c.linear, on="t_s", suffixes=("", "_linear"))
        paths.append(atomic_write_text(d / f"{stem}.csv", merged.to_csv(index=False)))
        paths.append(atomic_write_bytes(d / f"{stem}.png", figure_png_bytes(plot_comparison(c))))
    return paths


def run(args) -> int:
    from compare.timeseries import format_table

    aircraft = load_aircraft_arg(args)
    condition = resolve_condition(args, aircraft)
    comparisons = compute_steps(aircraft, condition, args.amplitude_deg)
    if args.out:
        write_outputs(comparisons, args.out)
    if args.json:
        print_json({"condition": condition.to_dict(), "amplitude_deg": args.amplitude_deg,
                    "comparisons": [c.to_dict() for c in comparisons]})
    else:
        print(f"{aircraft.title}: {condition.altitude_m:.0f} m, {condition.speed_kt:.1f} kt TAS, "
              f"inputs {args.amplitude_deg:g} deg (ramps reach it at 10 s)")
        print("NRMSE = RMS(nonlinear - linear) / peak-to-peak(linear) over the window\n")
        print(format_table(comparisons))
    return 0
