#!/usr/bin/env python
"""Benchmark of rq4-verify (issue #7): JSBSim floor, runner overhead, main job, sweep scaling.

Usage::

    python bench/run_bench.py [--quick] [--out FILE]

Prints a table and writes ``bench/local/results.json`` (ignored by git: a quick run leaves the
checkout clean; ``--out bench/results.json`` updates the published numbers the README quotes),
atomically: a temporary file in the same folder, then ``os.replace``. Not a test: the test suite never runs
it. Only public tools are used (stdlib, ``/usr/bin/time -v`` when present,
else ``resource.getrusage(RUSAGE_CHILDREN)``).

What is measured
----------------
1. **Floor**: a bare ``fdm.run()`` loop on the generated RQ-4A trimmed at the
   mission condition, 300 s simulated at dt = 1/120 s, no property reads; and
   the same loop doing exactly the JSBSim work the runner does: the properties
   of :data:`rq4verify.nonlinear.runner.LOGGED` read at 20 Hz, the elevator command set
   when it changes (once, at t = 0, for a step; as the runner does), through
   property nodes looked up once (as the runner does); variants with ``fdm[p]``
   reads and with the command set at every step. A second scenario flies a
   sampled input that changes every step, logged at 60 Hz (the pattern of the
   main job's frequency sweeps). The floor's samples are checked equal to the
   runner's.
2. **Runner**: ``Simulator.run([1 deg elevator step], 300 s, output_rate_hz=20)``.
   The trim is *included in both* the floor and the runner timings
   (``Simulator.run`` re-trims before every run, so the floor calls
   ``trim_fdm`` + ``set_dt`` first too); the model load is excluded from both.
   The trim time is measured on its own as well, so the ratio without it is
   reported too. The variants run interleaved (A B C A B C ...) in one process;
   medians and ratios of medians are quoted, plus the ratio's spread over the
   rounds.
3. **Main job**: ``rq4-verify run --quiet --out <tmp>`` as a subprocess (default
   ``--jobs``: the usable CPUs): wall time, peak RSS, the share of each stage from
   its ``summary.json`` ``timings_s``, its JSBSim steps (``jsbsim_steps``, every
   record's in ``records``) and the **ratio** (wall - start-up) / (steps x bare-floor
   us/step / jobs), start-up being a fresh interpreter importing what the job
   imports (issue 12: wall <= 1.5 x steps x floor / jobs + start-up; drive the ratio
   toward 1); also wall / (steps x floor / jobs + start-up), the looser figure earlier
   runs reported as the ratio. A breakdown run of the same
   job first imports the modules the job imported (timed), so that its stage
   times are computation only. The default page is interactive (issue 25: the time, Bode
   and Nichols figures drawn in the browser); the same job with ``--static`` (every figure
   an SVG drawn in Python, as before) is measured beside it. For both, the page's weight
   (report.html, plus the plotly.min.js it loads) and its load time in headless Chromium at
   1400 x 900 when one is installed: DOMContentLoaded, load, the first screen's figures
   drawn, every figure drawn (median of 3).
4. **--help**: ``rq4-verify --help``, ``run --help``, ``sweep --help`` in fresh
   interpreters (target 0.3 s).
5. **Sweep 6 x 6**: the README's grid as a whole command (target 2.5 s); and
   ``rq4-verify sweep`` at ``--jobs 1`` and ``--jobs 2`` over larger grids: points
   per second, parallel efficiency t1 / (2 t2), time against the number of points.
6. **Uncertainty**: the 2000-draw linear Monte Carlo of issue 13 (printed
   precision, seed condition) at ``--jobs 1`` and ``2`` (its own wall time;
   target under 10 s on 2 cores), CPU per draw, and the whole command with
   ``--out`` as a subprocess.
7. **Batch memory**: ``rq4-verify batch`` over 200 ``modes`` cases as a subprocess (default
   ``--jobs``): the command's own RSS when 10 cases are done and when all are (issue 23: within
   20 MB, each case written as it arrives), sampled every 0.1 s (``--batch-cases N``;
   ``--only-batch`` measures just this and prints it).
8. **Fleet**: ``rq4-verify fleet --jobs 2`` over the whole installed jsbsim fleet as a
   subprocess (issue 26: target <= 15 min on 2 cores), then the same command again in the same
   folder (every model reused: the cost of a re-run); the statuses counted. ``--only-fleet``
   measures it alone, ``--no-fleet`` skips it.

Full run: 9 interleaved floor/runner rounds, 3 main jobs (+1 for the breakdown),
7 of each --help, 3 sweeps 6 x 6, sweeps of 64/256/1024 points at --jobs 1 and 2
(2 rounds) plus a warm fork-pool reference, 3 rounds of the Monte Carlo: about 5
minutes on 2 vCPUs. ``--quick``: 3 rounds, 1 main job (no breakdown), 3 --help, one
6 x 6 sweep, a 36-point sweep at --jobs 1 and 2, one Monte Carlo round: about a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
if str(REPO) not in sys.path:            # a fresh clone works with or without the editable install
    sys.path.insert(0, str(REPO))

DURATION_S = 300.0
OUTPUT_RATE_HZ = 20.0
STEP_DEG = 1.0
SAMPLED_DURATION_S = 120.0
SAMPLED_RATE_HZ = 60.0


# --------------------------------------------------------------------------- helpers

def median(xs):
    return statistics.median(xs) if xs else None


def spread(xs):
    """(min, max) and relative half-range of a sample."""
    if not xs:
        return None
    m = statistics.median(xs)
    return {"min": min(xs), "max": max(xs), "median": m, "n": len(xs),
            "rel_half_range": (max(xs) - min(xs)) / (2 * m) if m else None}


def loadavg():
    try:
        return list(os.getloadavg())
    except OSError:
        return None


def machine_info() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    from importlib import metadata

    def ver(dist):
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return None

    mem_gb = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                mem_gb = int(line.split()[1]) / 1024 ** 2
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, timeout=10).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    return {"cpu_model": cpu, "logical_cpus": os.cpu_count(), "usable_cpus": usable,
            "memory_gb": mem_gb, "platform": platform.platform(),
            "python": platform.python_version(), "python_implementation": platform.python_implementation(),
            "jsbsim": ver("jsbsim"), "numpy": ver("numpy"), "pandas": ver("pandas"),
            "rq4_verify": ver("rq4-verify"), "git_commit": commit}


def write_json_atomic(path: Path, obj) -> None:
    """``obj`` as JSON, written atomically (:func:`rq4verify._io.atomic_write_text`)."""
    from rq4verify._io import atomic_write_text

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(obj, indent=2, allow_nan=False, default=_jsonable) + "\n")


def _jsonable(o):
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serializable: {type(o)}")


def _finite(obj):
    """Replace non-finite floats by None (allow_nan=False in the JSON)."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


# --------------------------------------------------------------------------- 1 + 2: floor, runner

def bench_floor_runner(rounds: int, duration_s: float = DURATION_S) -> dict:
    """Interleaved floor / floor-with-reads / runner timings in this process."""
    import numpy as np

    from rq4verify.linear import load_aircraft
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear.fdm import DEFAULT_DT_S, load_model
    from rq4verify.nonlinear.runner import _CMD, LOGGED, InputSignal, Simulator, _history
    from rq4verify.nonlinear.trim import trim_fdm

    aircraft = load_aircraft(None)
    condition = FlightCondition.named(aircraft, "mission")
    dt = DEFAULT_DT_S
    n_steps = int(round(duration_s / dt))
    per_sample = int(round(1.0 / (OUTPUT_RATE_HZ * dt)))
    n_samples = n_steps // per_sample + 1
    props = [p for _, p, _ in LOGGED]
    elevator_cmd = _CMD["elevator"]
    step_norm = math.radians(STEP_DEG) / aircraft.controls.elevator_limit_rad

    t0 = time.perf_counter()
    work = tempfile.TemporaryDirectory(prefix="rq4bench-floor-")
    model = load_model(aircraft, Path(work.name) / "floor")   # the floor's own FGFDMExec
    load_s = time.perf_counter() - t0
    fdm = model.fdm
    t0 = time.perf_counter()
    sim = Simulator(aircraft, condition, root_dir=Path(work.name) / "sim")  # excluded from the timings
    sim_init_s = time.perf_counter() - t0
    inputs = [InputSignal.from_degrees("elevator", "step", STEP_DEG)]

    def trim():
        trim_fdm(model, condition)
        fdm.set_dt(dt)

    def floor_bare():
        t = time.perf_counter()
        trim()
        run = fdm.run
        for _ in range(n_steps):
            run()
        return time.perf_counter() - t, None

    pm = fdm.get_property_manager()

    def floor_reads():
        """The runner's JSBSim work, nothing else: cmd set on change, LOGGED read at 20 Hz.

        Reads and writes go through property nodes looked up once per run, as the
        runner does (``node.get_double_value`` is ``fdm[p]`` without the name lookup).
        """
        t = time.perf_counter()
        trim()
        run = fdm.run
        getters = [pm.get_node(p, False).get_double_value for p in props]
        rows = [None] * n_samples
        cmd_node = pm.get_node(elevator_cmd, False)
        cmd_node.set_double_value(cmd_node.get_double_value() + step_norm)   # step at t = 0
        rng = range(per_sample)
        for i in range(n_samples - 1):
            rows[i] = [g() for g in getters]
            for _ in rng:
                run()
        rows[-1] = [g() for g in getters]
        return time.perf_counter() - t, rows

    def floor_reads_getitem():
        """As floor_reads, with ``fdm[p]`` for every read and write."""
        t = time.perf_counter()
        trim()
        run = fdm.run
        get = fdm.__getitem__
        rows = [None] * n_samples
        fdm[elevator_cmd] = fdm[elevator_cmd] + step_norm
        rng = range(per_sample)
        for i in range(n_samples - 1):
            rows[i] = [get(p) for p in props]
            for _ in rng:
                run()
        rows[-1] = [get(p) for p in props]
        return time.perf_counter() - t, rows

    def floor_reads_cmd_every_step():
        t = time.perf_counter()
        trim()
        run = fdm.run
        getters = [pm.get_node(p, False).get_double_value for p in props]
        set_cmd = pm.get_node(elevator_cmd, False).set_double_value
        rows = [None] * n_samples
        cmd = fdm[elevator_cmd] + step_norm
        rng = range(per_sample)
        for i in range(n_samples - 1):
            rows[i] = [g() for g in getters]
            for _ in rng:
                set_cmd(cmd)
                run()
        rows[-1] = [g() for g in getters]
        return time.perf_counter() - t, rows

    # second scenario, the main job's frequency-stage pattern: a sampled (sinusoidal)
    # elevator input that changes every step, logged at 60 Hz
    sampled_T = SAMPLED_DURATION_S
    sampled_n = int(round(sampled_T / dt))
    sampled_sps = int(round(1.0 / (SAMPLED_RATE_HZ * dt)))
    t_in = np.arange(sampled_n + 1) * dt
    v_in = math.radians(0.1) * np.sin(0.5 * t_in)
    sampled_inputs = [InputSignal("elevator", "sampled", times_s=tuple(t_in.tolist()),
                                  values_rad=tuple(v_in.tolist()))]
    trim()
    sampled_cmd = (fdm[elevator_cmd] + v_in / aircraft.controls.elevator_limit_rad).tolist()

    def floor_sampled():
        """Command set every step, LOGGED read at 60 Hz: the runner's work for a sampled input."""
        t = time.perf_counter()
        trim()
        run = fdm.run
        getters = [pm.get_node(p, False).get_double_value for p in props]
        set_cmd = pm.get_node(elevator_cmd, False).set_double_value
        rows = []
        for k in range(sampled_n + 1):
            set_cmd(sampled_cmd[k])
            if k % sampled_sps == 0:
                rows.append([g() for g in getters])
            if k < sampled_n:
                run()
        return time.perf_counter() - t, rows

    def runner_sampled():
        t = time.perf_counter()
        res = sim.run(sampled_inputs, sampled_T, output_rate_hz=SAMPLED_RATE_HZ)
        return time.perf_counter() - t, res

    def runner():
        t = time.perf_counter()
        res = sim.run(inputs, duration_s, output_rate_hz=OUTPUT_RATE_HZ)
        return time.perf_counter() - t, res

    def trim_only():
        t = time.perf_counter()
        trim()
        return time.perf_counter() - t, None

    variants = {"floor_bare": floor_bare, "floor_reads": floor_reads,
                "floor_reads_getitem": floor_reads_getitem,
                "floor_reads_cmd_every_step": floor_reads_cmd_every_step,
                "runner": runner, "trim_only": trim_only,
                "floor_sampled": floor_sampled, "runner_sampled": runner_sampled}
    # warm-up (first-call costs, caches), not recorded
    last = {name: fn()[1] for name, fn in variants.items()}
    raw = {name: [] for name in variants}
    for _ in range(rounds):
        for name, fn in variants.items():          # A B C D E A B C D E ...
            dt_s, out = fn()
            raw[name].append(dt_s)
            last[name] = out

    # the floor with reads did the runner's JSBSim work: same samples. The floor's rows go through
    # the runner's own conversion (_history: units, deviations from the trim, psi unwrapped -- a
    # heading near 0/360 deg wraps, and the raw rows then differ by exactly 360 deg), so that only
    # the JSBSim samples are compared.
    cols = [c for c, _, _ in LOGGED]

    def as_history(rows, steps_per_sample):
        return _history(rows, steps_per_sample, dt)[cols].to_numpy()

    floor_hist = as_history(last["floor_reads"], per_sample)
    run_hist = last["runner"].history[cols].to_numpy()
    same = floor_hist.shape == run_hist.shape
    max_diff = float(np.max(np.abs(floor_hist - run_hist))) if same else None
    fs = as_history(last["floor_sampled"], sampled_sps)
    rs = last["runner_sampled"].history[cols].to_numpy()
    same_s = fs.shape == rs.shape
    max_diff_s = float(np.max(np.abs(fs - rs))) if same_s else None

    work.cleanup()
    med = {k: median(v) for k, v in raw.items()}
    ratio_rounds = [r / f for r, f in zip(raw["runner"], raw["floor_reads"])]
    ratio_no_trim_rounds = [(r - t) / (f - t) for r, f, t in
                            zip(raw["runner"], raw["floor_reads"], raw["trim_only"])]
    return {
        "settings": {"duration_s": duration_s, "dt_s": dt, "n_steps": n_steps,
                     "output_rate_hz": OUTPUT_RATE_HZ, "n_samples": n_samples,
                     "n_logged_properties": len(props), "input": f"{STEP_DEG} deg elevator step at t = 0",
                     "rounds": rounds, "order": list(variants),
                     "trim": "included in the floor and the runner timings (Simulator.run re-trims); "
                             "model load excluded from both"},
        "load_model_s": load_s, "simulator_init_s": sim_init_s,
        "raw_s": raw, "median_s": med,
        "spread": {k: spread(v) for k, v in raw.items()},
        "floor_us_per_step": med["floor_bare"] / n_steps * 1e6,
        "floor_reads_us_per_step": med["floor_reads"] / n_steps * 1e6,
        "floor_us_per_step_without_trim": (med["floor_bare"] - med["trim_only"]) / n_steps * 1e6,
        "runner_us_per_step": med["runner"] / n_steps * 1e6,
        "reads_cost_us_per_sample": (med["floor_reads"] - med["floor_bare"]) / n_samples * 1e6,
        "runner_overhead_ratio": med["runner"] / med["floor_reads"],
        "runner_overhead_ratio_per_round": spread(ratio_rounds),
        "runner_overhead_ratio_without_trim": ((med["runner"] - med["trim_only"])
                                               / (med["floor_reads"] - med["trim_only"])),
        "runner_overhead_ratio_without_trim_per_round": spread(ratio_no_trim_rounds),
        "runner_vs_floor_bare_ratio": med["runner"] / med["floor_bare"],
        "runner_vs_floor_cmd_every_step_ratio": med["runner"] / med["floor_reads_cmd_every_step"],
        # equal up to rounding of the trim-row subtraction (column units: m, deg, deg/s)
        "floor_matches_runner_samples": bool(same and max_diff is not None and max_diff <= 1e-9),
        "floor_vs_runner_max_abs_diff": max_diff,
        "sampled_input": {
            "settings": {"duration_s": sampled_T, "n_steps": sampled_n, "output_rate_hz": SAMPLED_RATE_HZ,
                         "input": "elevator 0.1 deg sin(0.5 t), sampled every step"},
            "floor_us_per_step": med["floor_sampled"] / sampled_n * 1e6,
            "runner_us_per_step": med["runner_sampled"] / sampled_n * 1e6,
            "runner_overhead_ratio": med["runner_sampled"] / med["floor_sampled"],
            "runner_overhead_ratio_per_round": spread([r / f for r, f in zip(raw["runner_sampled"],
                                                                             raw["floor_sampled"])]),
            "floor_matches_runner_samples": bool(same_s and max_diff_s is not None and max_diff_s <= 1e-9),
            "floor_vs_runner_max_abs_diff": max_diff_s},
        "runner_vs_floor_getitem_ratio": med["runner"] / med["floor_reads_getitem"],
    }


# --------------------------------------------------------------------------- 3: main job

def _cli_cmd(*args) -> list[str]:
    return [sys.executable, "-c", "from rq4verify.compare.cli import console_main; console_main()", *args]


def _timed_subprocess(cmd, cwd) -> dict:
    """Wall time, peak RSS [MB] and exit code of ``cmd`` (``/usr/bin/time -v`` if present)."""
    gnu_time = shutil.which("time", path="/usr/bin")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]), CI="1")
    if gnu_time:
        with tempfile.NamedTemporaryFile("r", suffix=".time", delete=False) as tf:
            tfile = tf.name
        full = [gnu_time, "-v", "-o", tfile, *cmd]
    else:
        full = cmd
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    proc = subprocess.run(full, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    out = {"wall_s": wall, "returncode": proc.returncode, "stderr_tail": proc.stderr[-2000:]}
    if gnu_time:
        txt = Path(tfile).read_text()
        os.unlink(tfile)
        for line in txt.splitlines():
            line = line.strip()
            if line.startswith("Maximum resident set size"):
                out["peak_rss_mb"] = int(line.rsplit(":", 1)[1]) / 1024
            elif line.startswith("Elapsed (wall clock) time"):
                out["time_v_elapsed"] = line.rsplit(": ", 1)[1]
            elif line.startswith("User time"):
                out["user_s"] = float(line.rsplit(":", 1)[1])
            elif line.startswith("System time"):
                out["sys_s"] = float(line.rsplit(":", 1)[1])
        out["rss_source"] = "/usr/bin/time -v"
    else:
        after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        # ru_maxrss of children is the max over all waited-for children [KiB on Linux]
        out["peak_rss_mb"] = max(after, before) / 1024
        out["rss_source"] = ("resource.getrusage(RUSAGE_CHILDREN) (max over children so far; "
                             "an upper bound)")
    return out


#: Runs ``compare.cli.main`` and ``exit_process`` (what the ``rq4-verify`` console script,
#: ``compare.cli.console_main``, does) and records its own timings. argv: timing-file, replay-file-or-"-", then the CLI arguments.
#: Without a replay file it runs the job as is and saves the modules it imported;
#: with one it first imports those modules (timed), so the stage timings of that
#: run are computation only and the import cost is measured in the same process.
_MAIN_WRAPPER = r"""
import importlib, json, sys, time
t0 = time.perf_counter()
timing_file, replay = sys.argv[1], sys.argv[2]
before = set(sys.modules)
if replay != "-":
    for name in json.load(open(replay)):
        try:
            importlib.import_module(name)
        except Exception:
            pass
t1 = time.perf_counter()
from rq4verify.compare.cli import exit_process, main
if len(sys.argv) > 3 and sys.argv[3] == "--imports-only":   # start-up: interpreter + the job's imports
    with open(timing_file, "w") as f:
        json.dump({"imports_s": t1 - t0}, f)
    exit_process(0)                                          # and the console script's exit
rc = main(sys.argv[3:])
t2 = time.perf_counter()
mods = [m for m in sys.modules if m not in before and m != "__main__"]
with open(timing_file, "w") as f:
    json.dump({"imports_s": t1 - t0, "main_s": t2 - t1, "modules": mods}, f)
exit_process(rc)
"""


#: Headless Chromium for the page measurement (skipped without one).
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

#: Measures a report page after load: DOMContentLoaded and load [ms from navigation], then the
#: first screen's interactive figures drawn (``rq4Draw``; Plotly draws synchronously), then all.
_PAGE_PROBE = """<script>window.addEventListener('load', function () {
 var n = performance.getEntriesByType('navigation')[0], out = {dcl_ms: n.domContentLoadedEventEnd,
   load_ms: n.loadEventStart, plots: document.querySelectorAll('div.plot').length};
 if (window.rq4Draw) {
   document.querySelectorAll('.keyfigs div.plot').forEach(function (d) { window.rq4Draw(d); });
   out.first_screen_drawn_ms = performance.now();
   window.rq4DrawAll(); out.all_drawn_ms = performance.now();
 } else { out.first_screen_drawn_ms = out.all_drawn_ms = out.load_ms; }
 var pre = document.createElement('pre'); pre.id = 'rq4-load'; pre.textContent = JSON.stringify(out);
 document.body.appendChild(pre);});</script>"""


def measure_page(out_dir: Path, rounds: int = 3) -> dict:
    """Weight of ``out_dir``'s report page (report.html, plus plotly.min.js when it loads it) and
    its load time in headless Chromium at 1400 x 900 (median of ``rounds``; none without a browser)."""
    page = out_dir / "report.html"
    lib = out_dir / "plotly.min.js"
    text = page.read_text(encoding="utf-8")
    uses_lib = "src='plotly.min.js'" in text
    out = {"report_html_bytes": page.stat().st_size, "plotly_js_bytes": lib.stat().st_size if uses_lib else 0,
           "scripts": text.count("<script")}
    out["page_weight_bytes"] = out["report_html_bytes"] + out["plotly_js_bytes"]
    browser = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
    if browser is None:
        return out
    probe = out_dir / "probe_load.html"
    probe.write_text(text.replace("</body>", _PAGE_PROBE + "</body>"), encoding="utf-8")
    samples = []
    for _ in range(rounds):
        r = subprocess.run([browser, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                            "--window-size=1400,900", "--dump-dom", probe.as_uri()],
                           capture_output=True, text=True, timeout=300)
        i = r.stdout.find('<pre id="rq4-load">')
        if i >= 0:
            samples.append(json.loads(r.stdout[i + 19:r.stdout.index("</pre>", i)].replace("&quot;", '"')))
    probe.unlink()
    if samples:
        out["load"] = {k: median([s[k] for s in samples]) for k in
                       ("dcl_ms", "load_ms", "first_screen_drawn_ms", "all_drawn_ms")}
        out["load"]["rounds"], out["load"]["loadavg"] = len(samples), loadavg()
        out["load"]["browser"] = Path(browser).name
    return out


def bench_main_job(reps: int, breakdown_reps: int, extra_args: tuple = ()) -> dict:
    """``rq4-verify run --quiet --out <tmp> [extra_args]``: wall, peak RSS, where the time goes,
    and the page's weight and load time (:func:`measure_page`, the first run's folder)."""
    runs, replays = [], []
    page = None
    with tempfile.TemporaryDirectory(prefix="rq4bench-main-") as tmp:
        modules_file = Path(tmp) / "modules.json"

        def one(i, replay):
            out_dir = Path(tmp) / f"out{i}{'_replay' if replay else ''}"
            tfile = Path(tmp) / f"timing{i}{'_replay' if replay else ''}.json"
            cmd = [sys.executable, "-c", _MAIN_WRAPPER, str(tfile),
                   str(modules_file) if replay else "-", "run", "--quiet", "--out", str(out_dir), *extra_args]
            r = _timed_subprocess(cmd, cwd=tmp)
            if tfile.exists():
                t = json.loads(tfile.read_text())
                r["in_process_imports_s"] = t["imports_s"]
                r["in_process_main_s"] = t["main_s"]
                r["n_modules_imported"] = len(t["modules"])
                if not replay and not modules_file.exists():
                    modules_file.write_text(json.dumps(t["modules"]))
            summary = out_dir / "summary.json"
            if summary.exists():
                d = json.loads(summary.read_text())
                r["timings_s"] = d.get("timings_s", {})
                r["passed"] = d.get("passed")
                r["n_checks"], r["n_failed"] = d.get("n_checks"), d.get("n_failed")
                r["notes"] = d.get("notes", [])
                r["jsbsim_steps"] = d.get("jsbsim_steps")
                r["jobs"] = (d.get("executor") or {}).get("jobs")
                r["records"] = [{k: x[k] for k in ("key", "n_steps", "wall_s")} for x in d.get("records", [])]
            r["loadavg_after"] = loadavg()
            return r

        for i in range(max(reps, breakdown_reps)):      # interleaved: plain, replay, plain, ...
            if i < reps:
                runs.append(one(i, False))
            if i < breakdown_reps and modules_file.exists():
                replays.append(one(i, True))
        if runs and (Path(tmp) / "out0" / "report.html").is_file():
            page = measure_page(Path(tmp) / "out0")
        startups = []
        for i in range(max(3, reps)):   # interpreter start + the job's imports, nothing else
            tfile = Path(tmp) / f"startup{i}.json"
            r = _timed_subprocess([sys.executable, "-c", _MAIN_WRAPPER, str(tfile), str(modules_file),
                                   "--imports-only"], cwd=tmp)
            startups.append(r["wall_s"])
    wall = median([r["wall_s"] for r in runs])
    out = {"command": "rq4-verify run --quiet --out <tmp>" + "".join(f" {a}" for a in extra_args)
                      + " (compare.cli.console_main in a fresh interpreter, as the console script runs it)",
           "reps": reps, "runs": runs, "breakdown_runs": replays, "page": page,
           "wall_s_median": wall, "wall_s_spread": spread([r["wall_s"] for r in runs]),
           "startup_s_median": median(startups), "startup_s_spread": spread(startups),
           "startup_method": "a fresh interpreter importing the modules the job imported, then exiting as "
                             "the console script does (compare.cli.exit_process)",
           "jsbsim_steps": runs[0].get("jsbsim_steps") if runs else None,
           "jobs": runs[0].get("jobs") if runs else None,
           "all_checks_pass": all(r.get("n_failed") == 0 for r in runs),
           "peak_rss_mb_max": max(r.get("peak_rss_mb", 0.0) for r in runs),
           "all_exit_0": all(r["returncode"] == 0 for r in runs),
           "stage_s_median_plain": {k: median([r["timings_s"].get(k, 0.0) for r in runs if "timings_s" in r])
                                    for k in sorted({k for r in runs for k in r.get("timings_s", {})})}}
    sp = out["stage_s_median_plain"]
    if sp and wall:
        plain = {**{f"stage:{k}": v for k, v in sp.items()},
                 "interpreter start, imports not inside a stage, report writing": wall - sum(sp.values())}
        out.update({"parts_s": plain, "shares": {k: v / wall for k, v in plain.items()},
                    "dominant_part": max(plain, key=plain.get), "dominant_stage": max(sp, key=sp.get),
                    "breakdown_method": "stage timings of the plain runs (they include the imports "
                                        "done lazily inside each stage)"})
    ok = [r for r in replays if "timings_s" in r and "in_process_main_s" in r]
    if ok:
        stages = sorted({k for r in ok for k in r["timings_s"]})
        stage_med = {k: median([r["timings_s"].get(k, 0.0) for r in ok]) for k in stages}
        b_wall = median([r["wall_s"] for r in ok])
        imports_s = median([r["in_process_imports_s"] for r in ok])
        main_s = median([r["in_process_main_s"] for r in ok])
        stage_sum = sum(stage_med.values())
        parts = {**{f"stage:{k}": v for k, v in stage_med.items()},
                 "imports (numpy, scipy, control, pandas, matplotlib, jsbsim, project)": imports_s,
                 "report writing, arg parsing, temp dirs": main_s - stage_sum,
                 "interpreter start and exit": b_wall - imports_s - main_s}
        out.update({"breakdown_wall_s_median": b_wall, "stage_s_median": stage_med,
                    "stages_sum_s": stage_sum, "imports_s_median": imports_s,
                    "parts_s": parts, "shares": {k: v / b_wall for k, v in parts.items()},
                    "dominant_part": max(parts, key=parts.get),
                    "dominant_stage": max(stage_med, key=stage_med.get) if stage_med else None,
                    "breakdown_method": "same job with its own imported modules imported first "
                                        "(timed in-process): stage times are then compute only"})
    return out


def main_job_ratio(mj: dict, floor_us_per_step: float) -> dict:
    """Wall against the JSBSim work of the job (issue 12's figure).

    The issue's target reads ``wall <= 1.5 x (JSBSim steps x floor us/step) / jobs + fixed start-up``:
    the factor multiplies the JSBSim term only, so its ratio is ``(wall - start-up) / (steps x floor /
    jobs)`` (``ratio``, the one the target is checked on). ``ratio_incl_startup`` is the looser
    ``wall / (steps x floor / jobs + start-up)`` that earlier runs of this script reported as the ratio.
    """
    steps, jobs, wall, start = mj.get("jsbsim_steps"), mj.get("jobs") or 1, mj.get("wall_s_median"), \
        mj.get("startup_s_median")
    if not (steps and wall and start is not None):
        return {}
    work = steps * floor_us_per_step * 1e-6 / jobs
    ideal = work + start
    return {"ideal_s": ideal, "ratio": (wall - start) / work, "ratio_incl_startup": wall / ideal,
            "allowed_wall_s": 1.5 * work + start, "steps_x_floor_s": steps * floor_us_per_step * 1e-6,
            "formula": "(wall - start-up) / (JSBSim steps x bare-floor us/step / jobs); "
                       "ratio_incl_startup: wall / (JSBSim steps x bare-floor us/step / jobs + start-up)"}


def bench_help(reps: int) -> dict:
    """``rq4-verify --help`` and ``rq4-verify run --help``: fresh interpreters, wall medians."""
    out = {}
    for label, args in (("--help", ["--help"]), ("run --help", ["run", "--help"]),
                        ("sweep --help", ["sweep", "--help"])):
        walls = []
        for _ in range(reps):
            r = _timed_subprocess(_cli_cmd(*args), cwd=REPO)
            if r["returncode"] == 0:
                walls.append(r["wall_s"])
        out[label] = {"median_s": median(walls), "spread": spread(walls)}
    return {"runs": out, "help_s_max_median": max((v["median_s"] or 0.0) for v in out.values())}


#: The README's 6 x 6 grid (22 points trim, 14 do not), the sweep command as a user runs it.
SWEEP_66 = ["--altitude-m", "3000:15000:2400", "--speed-kt", "200:400:40", "--quiet"]


def bench_sweep_66(reps: int) -> dict:
    """``rq4-verify sweep`` on the README's 6 x 6 grid, default --jobs, fresh --out each: wall."""
    walls, runs = [], []
    with tempfile.TemporaryDirectory(prefix="rq4bench-sweep66-") as tmp:
        for i in range(reps):
            r = _timed_subprocess(_cli_cmd("sweep", *SWEEP_66, "--out", str(Path(tmp) / f"s{i}")), cwd=tmp)
            r["loadavg_after"] = loadavg()
            summary = Path(tmp) / f"s{i}" / "sweep.json"
            if summary.exists():
                d = json.loads(summary.read_text())
                r["internal_wall_s"], r["counts"] = d.get("wall_time_s"), d.get("counts")
                r["executor"] = d.get("executor")
            runs.append(r)
            if r["returncode"] in (0, 1):
                walls.append(r["wall_s"])
    return {"command": "rq4-verify sweep " + " ".join(SWEEP_66) + " --out <tmp>", "runs": runs,
            "wall_s_median": median(walls), "wall_s_spread": spread(walls)}


# --------------------------------------------------------------------------- 4: sweep

def _sweep_point(alt_speed):
    """One local sweep point: load, trim and linearize the RQ-4A (fallback measurement)."""
    altitude_m, speed_kt = alt_speed
    from rq4verify.linear import load_aircraft
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear.linearize import linearize
    aircraft = load_aircraft(None)
    cond = FlightCondition.from_isa(altitude_m, speed_kt)
    with tempfile.TemporaryDirectory(prefix="rq4bench-pt-") as root:
        lin = linearize(aircraft, cond, root_dir=root)
        return lin.modes() is not None


def _warm_worker(_i=None):
    import rq4verify.nonlinear.linearize  # noqa: F401  (imports paid once per worker, like a real pool)
    return os.getpid()


def _grid(n: int) -> list[tuple[float, float]]:
    """n conditions around the mission point (all trimmable)."""
    return [(8000.0 + 4000.0 * (i % 5) / 4, 280.0 + 80.0 * (i // 5 % 5) / 4) for i in range(n)]


def sweep_command_help() -> str | None:
    try:
        p = subprocess.run(_cli_cmd("sweep", "--help"), capture_output=True, text=True, timeout=120,
                           cwd=REPO, env=dict(os.environ, CI="1"))
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout if p.returncode == 0 and "--jobs" in p.stdout else None


def bench_sweep_local(sizes, jobs_list, rounds, reference: bool = False) -> dict:
    """ProcessPoolExecutor over trim + linearize points (the sweep command is absent)."""
    raw = {f"jobs{j}": {str(n): [] for n in sizes} for j in jobs_list}
    pools = {j: ProcessPoolExecutor(max_workers=j) for j in jobs_list}
    try:
        for j, pool in pools.items():       # workers started and warmed up outside the timings
            list(pool.map(_warm_worker, range(j)))
            list(pool.map(_sweep_point, _grid(j)))
        for _ in range(rounds):
            for n in sizes:
                for j, pool in pools.items():   # interleaved jobs 1 / jobs 2
                    pts = _grid(n)
                    t0 = time.perf_counter()
                    ok = list(pool.map(_sweep_point, pts, chunksize=1))
                    raw[f"jobs{j}"][str(n)].append(time.perf_counter() - t0)
                    assert all(ok)
    finally:
        for pool in pools.values():
            pool.shutdown()
    why = ("the same kind of work on warm workers" if reference
           else "rq4-verify sweep not available")
    return _sweep_summary(raw, sizes, jobs_list, "local fork ProcessPoolExecutor over load+trim+linearize "
                          f"points ({why}); worker start-up excluded")


def bench_sweep_command(sizes, jobs_list, rounds, help_text, jobs2_sizes=None) -> dict:
    """``rq4-verify sweep`` subprocesses, fresh output folder each (the sweep resumes from it).

    ``jobs2_sizes``: the sizes run with more than one job (default: all).
    """
    plan = [(n, j) for n in sizes for j in jobs_list
            if j == 1 or jobs2_sizes is None or n in jobs2_sizes]
    raw = {f"jobs{j}": {str(n): [] for n, jj in plan if jj == j} for j in jobs_list}
    internal = {f"jobs{j}": {str(n): [] for n, jj in plan if jj == j} for j in jobs_list}
    runs = []
    with tempfile.TemporaryDirectory(prefix="rq4bench-sweep-") as tmp:
        for r_i in range(rounds):
            for n, j in plan:                  # interleaved: jobs 1, jobs 2, jobs 1, ...
                out = Path(tmp) / f"r{r_i}_n{n}_j{j}"
                args = _sweep_args(help_text, n, j, out)
                r = _timed_subprocess(_cli_cmd("sweep", *args), cwd=tmp)
                r["args"] = args
                r["loadavg_after"] = loadavg()
                summary = out / "sweep.json"
                if summary.exists():
                    d = json.loads(summary.read_text())
                    r["n_points"] = d.get("n_points")
                    r["n_computed"] = d.get("n_computed")
                    r["counts"] = d.get("counts")
                    r["internal_wall_s"] = d.get("wall_time_s")
                    if r["internal_wall_s"] is not None:
                        internal[f"jobs{j}"][str(n)].append(r["internal_wall_s"])
                runs.append(r)
                raw[f"jobs{j}"][str(n)].append(r["wall_s"])
    res = _sweep_summary(raw, sizes, jobs_list, "rq4-verify sweep as a subprocess, fresh --out each "
                         "(wall time incl. interpreter start, imports, worker spawn, writing)")
    res["internal"] = _sweep_summary(internal, sizes, jobs_list,
                                     "the sweep's own wall_time_s from sweep.json (run_sweep only: "
                                     "worker spawn included, parent start-up and writing excluded)")
    res["runs"] = runs
    res["peak_rss_mb_max"] = max(r.get("peak_rss_mb", 0.0) for r in runs)
    res["all_exit_0_or_1"] = all(r["returncode"] in (0, 1) for r in runs)
    res["all_points_computed"] = all(r.get("n_computed") == r.get("n_points") for r in runs)
    return res


def _grid_shape(n: int) -> tuple[int, int]:
    """(altitudes, speeds) with product n, as square as possible, altitudes >= speeds."""
    ns = max(d for d in range(1, int(math.isqrt(n)) + 1) if n % d == 0)
    return n // ns, ns


def _sweep_args(help_text: str, n: int, jobs: int, out: Path) -> list[str]:
    """Arguments of ``rq4-verify sweep`` for an n-point grid around the mission condition."""
    args = ["--jobs", str(jobs), "--out", str(out)]
    if "--quiet" in help_text:
        args.append("--quiet")
    na, ns = _grid_shape(n)
    # 6000 m + 250 m steps, 290 kt + 10 kt steps: all trimmable, near the mission point
    args += ["--altitude-m", f"6000:{6000 + 250 * (na - 1)}:250",
             "--speed-kt", f"290:{290 + 10 * (ns - 1)}:10"]
    return args


def _sweep_summary(raw, sizes, jobs_list, method) -> dict:
    med = {jk: {n: median(v) for n, v in d.items() if v} for jk, d in raw.items()}
    big = str(max(sizes))
    t1 = med.get("jobs1", {}).get(big)
    t2 = med.get("jobs2", {}).get(big)
    eff = t1 / (2 * t2) if t1 and t2 else None
    eff_rounds = None
    if "jobs1" in raw and "jobs2" in raw:
        eff_rounds = spread([a / (2 * b) for a, b in zip(raw["jobs1"][big], raw["jobs2"][big])])
    pps = {jk: {n: int(n) / t for n, t in d.items()} for jk, d in med.items()}
    # time against points: least-squares t = a + b n per jobs setting
    fits = {}
    for jk, d in med.items():
        xs = [int(n) for n in d]
        ys = [d[n] for n in d]
        if len(xs) >= 2:
            xm, ym = statistics.fmean(xs), statistics.fmean(ys)
            b = sum((x - xm) * (y - ym) for x, y in zip(xs, ys)) / sum((x - xm) ** 2 for x in xs)
            a = ym - b * xm
            fits[jk] = {"fixed_s": a, "per_point_s": b,
                        "max_rel_residual": max(abs(a + b * x - y) / y for x, y in zip(xs, ys))}
    marginal = None
    n_for_target = None
    if "jobs1" in fits and "jobs2" in fits and fits["jobs2"]["per_point_s"] > 0:
        marginal = fits["jobs1"]["per_point_s"] / (2 * fits["jobs2"]["per_point_s"])
        # (a1 + b1 n) / (2 (a2 + b2 n)) >= 0.85  <=>  n (b1 - 1.7 b2) >= 1.7 a2 - a1
        a1, b1 = fits["jobs1"]["fixed_s"], fits["jobs1"]["per_point_s"]
        a2, b2 = fits["jobs2"]["fixed_s"], fits["jobs2"]["per_point_s"]
        if b1 - 1.7 * b2 > 0:
            n_for_target = max(0.0, (1.7 * a2 - a1) / (b1 - 1.7 * b2))
    return {"method": method, "sizes": list(sizes), "jobs": list(jobs_list), "raw_s": raw,
            "marginal_parallel_efficiency": marginal,
            "points_for_efficiency_0_85_from_fit": n_for_target,
            "median_s": med, "points_per_s": pps, "efficiency_at_size": int(big),
            "sweep_parallel_efficiency": eff, "sweep_parallel_efficiency_per_round": eff_rounds,
            "efficiency_by_size": {n: med["jobs1"][n] / (2 * med["jobs2"][n])
                                   for n in med.get("jobs1", {})
                                   if med["jobs1"][n] and med.get("jobs2", {}).get(n)},
            "linear_fit": fits}


# --------------------------------------------------------------------------- 6: uncertainty

#: The uncertainty Monte Carlo measured: issue 13's 2000 printed-precision draws at the seed condition.
MC_SAMPLES = 2000
MC_ARGS = ("uncertainty", "--condition", "seed", "--samples", str(MC_SAMPLES), "--model", "printed",
           "--seed", "1", "--quiet")


def bench_uncertainty(rounds: int, jobs_list=(1, 2)) -> dict:
    """The 2000-draw linear Monte Carlo: ``run_uncertainty`` in this process at each --jobs
    (its own wall time: the draws, worker start-up included; interleaved rounds), the CPU time
    per draw of the serial run, and the whole command (``--out``: CSV, JSON and figures) as a
    subprocess at --jobs 2."""
    from rq4verify.compare.flying.executor import ExecutorSpec
    from rq4verify.compare.runs.uncertainty import run_uncertainty
    from rq4verify.linear import default_aircraft
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.linear.uncertainty import SpreadModel

    ac = default_aircraft()
    cond = FlightCondition.named(ac, "seed")
    spread = SpreadModel.parse("printed")
    raw = {f"jobs{j}": [] for j in jobs_list}
    cpu_per_draw = []
    checks = []
    for _ in range(rounds):
        for j in jobs_list:
            c0 = time.process_time()
            r = run_uncertainty(ac, cond, MC_SAMPLES, spread, seed=1, executor=ExecutorSpec(jobs=j))
            if j == 1:
                cpu_per_draw.append((time.process_time() - c0) / MC_SAMPLES)
            raw[f"jobs{j}"].append(r.wall_time_s)
            checks.append((r.summary["spiral"].probability_unstable,
                           r.summary["short_period"].quantities["wn_rad_s"].band_fraction))
    command = []
    with tempfile.TemporaryDirectory(prefix="rq4bench-mc-") as tmp:
        for i in range(rounds):
            r = _timed_subprocess([sys.executable, "-m", "rq4verify.compare.cli", *MC_ARGS, "--jobs", "2",
                                   "--out", str(Path(tmp) / f"r{i}")], cwd=tmp)
            r["loadavg_after"] = loadavg()
            command.append(r)
    med = {k: median(v) for k, v in raw.items()}
    return {"method": f"run_uncertainty, {MC_SAMPLES} printed-precision draws at the seed condition, "
                      f"seed 1 (its wall_time_s: the draws and the worker start-up, not the nominal "
                      f"model or the summary); the command with --out as a subprocess at --jobs 2",
            "samples": MC_SAMPLES, "raw_s": raw, "median_s": med,
            "ms_per_draw": {k: 1e3 * v / MC_SAMPLES for k, v in med.items()},
            "cpu_ms_per_draw_serial": 1e3 * median(cpu_per_draw),
            "parallel_efficiency": (med["jobs1"] / (2 * med["jobs2"])
                                    if "jobs1" in med and "jobs2" in med else None),
            "command_wall_s": median([r["wall_s"] for r in command]), "command_runs": command,
            "spiral_probability_unstable": checks[0][0], "short_period_wn_band_fraction": checks[0][1],
            "same_result_every_round": len(set(checks)) == 1}


# --------------------------------------------------------------------------- 8: fleet

#: ``--jobs`` of the fleet measurement: the 2 cores the target is stated for (issue 26).
FLEET_JOBS = 2


def bench_fleet(jobs: int = FLEET_JOBS) -> dict:
    """``rq4-verify fleet --jobs 2 --quiet --out <tmp>`` over the whole installed fleet, as a
    subprocess: a cold run (every model computed; target <= 15 min on 2 cores), then the same
    command again in the same folder (every model reused: what a re-run costs); the statuses and
    the reasons counted from its ``fleet.json``."""
    runs = []
    with tempfile.TemporaryDirectory(prefix="rq4bench-fleet-") as tmp:
        out = Path(tmp) / "fleet"
        for label in ("cold", "rerun"):
            r = _timed_subprocess(_cli_cmd("fleet", "--jobs", str(jobs), "--quiet", "--out", str(out)), cwd=tmp)
            r["run"], r["loadavg_after"] = label, loadavg()
            summary = out / "fleet.json"
            if summary.exists():
                d = json.loads(summary.read_text())
                r.update(internal_wall_s=d.get("wall_time_s"), n_reused=d.get("n_reused"),
                         counts=d.get("counts"), jsbsim=d.get("jsbsim_version"),
                         n_models=len(d.get("models", [])),
                         reasons=[(h["status"], h["reason"], h["n_models"]) for h in d.get("reasons", [])],
                         model_wall_s={m["model"]["name"]: m["wall_time_s"] for m in d.get("models", [])})
            runs.append(r)
    cold, rerun = runs
    ok = all(r["returncode"] in (0, 1, 3) for r in runs)
    return {"command": f"rq4-verify fleet --jobs {jobs} --quiet --out <tmp> (twice: cold, then re-run)",
            "jobs": jobs, "runs": runs, "all_exit_ok": ok,
            "wall_s": cold["wall_s"] if ok else None, "rerun_wall_s": rerun["wall_s"] if ok else None,
            "n_models": cold.get("n_models"), "counts": cold.get("counts"), "reasons": cold.get("reasons"),
            "rerun_reused": rerun.get("n_reused")}


# --------------------------------------------------------------------------- table + main

def _rss_mb(pid: int) -> float | None:
    """Resident set size [MB] of process ``pid`` (/proc/<pid>/status VmRSS), or None."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return None


def bench_batch_rss(n_cases: int = 200, early: int = 10, poll_s: float = 0.1) -> dict:
    """Parent RSS of ``rq4-verify batch`` over ``n_cases`` ``modes`` cases (issue 23).

    The command runs as a subprocess at its default ``--jobs``; its own process's VmRSS is read
    every ``poll_s`` s and the finished cases counted (``cases/*/case.json``). Reported: the RSS
    when ``early`` cases are done, when all are, their difference (target: at most 20 MB, i.e.
    flat in the number of cases: each case is written as it arrives and the parent keeps its
    summary row) and the RSS at every tenth of the cases.
    """
    speeds = [260 + 4 * k for k in range(20)]
    altitudes = [6000 + 500 * k for k in range(max(1, n_cases // len(speeds)))]
    with tempfile.TemporaryDirectory(prefix="rq4bench-batch-") as tmp:
        cfg = Path(tmp) / "batch.toml"
        cfg.write_text('[defaults]\ninput_set = "modes"\n[[case]]\nid = "c"\n'
                       f'altitude_m = {altitudes}\nspeed_kt = {speeds}\n', encoding="utf-8")
        n = len(altitudes) * len(speeds)
        out = Path(tmp) / "out"
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(REPO)] + [q for q in os.environ.get("PYTHONPATH", "").split(os.pathsep) if q]), CI="1")
        t0 = time.perf_counter()
        proc = subprocess.Popen(_cli_cmd("batch", str(cfg), "--quiet", "--out", str(out)), env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        trace, at_early, last = [], None, None
        while proc.poll() is None:
            rss = _rss_mb(proc.pid)
            done = len(list(out.glob("cases/*/case.json"))) if out.is_dir() else 0
            if rss is not None:
                last = (done, rss)
                if at_early is None and done >= early:
                    at_early = (done, rss)
                if not trace or done >= trace[-1][0] + max(1, n // 10):
                    trace.append((done, rss))
            time.sleep(poll_s)
        err = proc.stderr.read()
        wall = time.perf_counter() - t0
    end = last if last is not None else (0, None)
    delta = None if at_early is None or end[1] is None else end[1] - at_early[1]
    return {"n_cases": n, "early_cases": early, "returncode": proc.returncode, "wall_s": wall,
            "rss_at_early_mb": None if at_early is None else at_early[1],
            "cases_at_early": None if at_early is None else at_early[0],
            "rss_at_end_mb": end[1], "cases_at_end": end[0], "rss_growth_mb": delta,
            "trace_cases_rss_mb": trace, "stderr_tail": err[-1000:],
            "method": f"VmRSS of the command's own process every {poll_s:g} s; cases counted by "
                      f"their case.json; default --jobs"}


def _load_line(res: dict) -> str:
    la = [x[0] for x in (res.get("loadavg_start"), res.get("loadavg_end")) if x]
    if not la:
        return "load average: n/a"
    busy = max(la) > 0.5 * (res["machine"]["usable_cpus"] or 1)
    return (f"1-min load average at start/end: {', '.join(f'{x:.2f}' for x in la)}"
            + ("  (busy: other processes compete for the CPUs; rerun when quiet)" if busy else ""))


def print_table(res: dict) -> None:
    fr = res["floor_runner"]
    sp = fr["spread"]
    lines = [f"machine: {res['machine']['cpu_model']}, {res['machine']['usable_cpus']} CPUs, "
             f"Python {res['machine']['python']}, JSBSim {res['machine']['jsbsim']}",
             _load_line(res),
             f"{'measure':<46} {'median':>10} {'min':>10} {'max':>10}"]

    def row(name, key, unit="s"):
        s = sp[key]
        lines.append(f"{name:<46} {s['median']:>9.4f}{unit} {s['min']:>9.4f}{unit} {s['max']:>9.4f}{unit}")

    row("floor: trim + bare run() x %d" % fr["settings"]["n_steps"], "floor_bare")
    row("floor: + LOGGED reads @20 Hz, cmd on change", "floor_reads")
    row("floor: same with fdm[p] reads", "floor_reads_getitem")
    row("floor: + LOGGED reads, cmd every step", "floor_reads_cmd_every_step")
    row("runner: Simulator.run (1 deg elevator step)", "runner")
    row("trim_fdm + set_dt alone", "trim_only")
    row("floor: sampled input, 120 s, 60 Hz reads", "floor_sampled")
    row("runner: sampled input, 120 s, 60 Hz", "runner_sampled")
    r = fr["runner_overhead_ratio_per_round"]
    lines += [f"floor {fr['floor_us_per_step']:.2f} us/step (with reads {fr['floor_reads_us_per_step']:.2f}); "
              f"runner {fr['runner_us_per_step']:.2f} us/step",
              f"runner overhead ratio (vs floor with reads, trim in both): {res['runner_overhead_ratio']:.3f} "
              f"[per round {r['min']:.3f}..{r['max']:.3f}]  target <= 1.3",
              f"  sampled input (cmd every step, 60 Hz): ratio {fr['sampled_input']['runner_overhead_ratio']:.3f}, "
              f"floor {fr['sampled_input']['floor_us_per_step']:.2f} us/step, runner "
              f"{fr['sampled_input']['runner_us_per_step']:.2f}; samples equal: "
              f"{fr['sampled_input']['floor_matches_runner_samples']}",
              f"  without trim in either: {fr['runner_overhead_ratio_without_trim']:.3f}; "
              f"vs bare floor: {fr['runner_vs_floor_bare_ratio']:.3f}; floor samples == runner samples: "
              f"{fr['floor_matches_runner_samples']}"]
    mj = res.get("main_job")
    if mj:
        lines.append(f"main job: wall {mj['wall_s_median']:.2f} s (median of {mj['reps']}), "
                     f"peak RSS {mj['peak_rss_mb_max']:.0f} MB, exit 0: {mj['all_exit_0']}; "
                     f"breakdown: {mj.get('breakdown_method', 'n/a')}")
        ratio = mj.get("ratio") or {}
        if ratio:
            lines.append(f"  {mj['jsbsim_steps']:,} JSBSim steps on {mj['jobs']} jobs; start-up "
                         f"{mj['startup_s_median']:.2f} s; ideal {ratio['ideal_s']:.2f} s; "
                         f"ratio (wall - start-up) / (steps x floor / jobs) {ratio['ratio']:.2f}  target "
                         f"<= 1.5 (wall <= {ratio['allowed_wall_s']:.2f} s); wall / ideal "
                         f"{ratio['ratio_incl_startup']:.2f}")
        for k, v in sorted(mj.get("parts_s", {}).items(), key=lambda kv: -kv[1]):
            lines.append(f"  {k:<66} {v:7.3f} s {100 * mj['shares'][k]:5.1f} %")
    st = res.get("main_job_static")
    if st:
        ratio = st.get("ratio") or {}
        lines.append(f"main job --static: wall {st['wall_s_median']:.2f} s (median of {st['reps']})"
                     + (f"; ratio {ratio['ratio']:.2f} (wall <= {ratio['allowed_wall_s']:.2f} s for 1.5)"
                        if ratio else ""))
    for label, m in (("interactive", mj), ("--static", st)):
        pg = (m or {}).get("page")
        if pg:
            ld = pg.get("load") or {}
            lines.append(f"  page ({label}): report.html {pg['report_html_bytes'] / 1e6:.2f} MB + plotly.min.js "
                         f"{pg['plotly_js_bytes'] / 1e6:.2f} MB = {pg['page_weight_bytes'] / 1e6:.2f} MB"
                         + (f"; DOMContentLoaded {ld['dcl_ms']:.0f} ms, load {ld['load_ms']:.0f} ms, first screen "
                            f"drawn {ld['first_screen_drawn_ms']:.0f} ms, all figures {ld['all_drawn_ms']:.0f} ms "
                            f"({ld['browser']}, load average {ld['loadavg'][0]:.2f})" if ld else ""))
    hp = res.get("help")
    if hp:
        lines.append("help: " + ", ".join(f"rq4-verify {k} {v['median_s']:.3f} s" for k, v in hp["runs"].items()
                                          if v["median_s"] is not None) + "  target <= 0.3")
    s66 = res.get("sweep_66")
    if s66 and s66.get("wall_s_median"):
        lines.append(f"sweep 6 x 6 whole command: {s66['wall_s_median']:.2f} s  target <= 2.5")
    sw = res.get("sweep")
    if sw:
        lines.append(f"sweep ({sw['method']}):")
        for jk, d in sw["median_s"].items():
            lines.append("  " + jk + ": " + ", ".join(f"{n} pts {t:.2f} s ({sw['points_per_s'][jk][n]:.1f}/s)"
                                                     for n, t in d.items()))
        e = sw["sweep_parallel_efficiency"]
        lines.append(f"  parallel efficiency t1/(2 t2) at {sw['efficiency_at_size']} points: "
                     f"{e:.3f}  target >= 0.85" if e else "  parallel efficiency: n/a")
        for jk, f in sw["linear_fit"].items():
            lines.append(f"  {jk}: t = {f['fixed_s']:.2f} s + {1e3 * f['per_point_s']:.1f} ms x points")
        if sw.get("marginal_parallel_efficiency"):
            lines.append(f"  marginal (per-point) efficiency: {sw['marginal_parallel_efficiency']:.3f}; "
                         f"points needed for 0.85 (from the fits): "
                         f"{sw['points_for_efficiency_0_85_from_fit'] or float('nan'):.0f}")
        if "internal" in sw:
            i = sw["internal"]
            lines.append("  sweep's own wall_time_s: " + "; ".join(
                jk + ": " + ", ".join(f"{n}: {t:.2f} s" for n, t in d.items()) for jk, d in i["median_s"].items()))
            for jk, f in i["linear_fit"].items():
                lines.append(f"    {jk}: t = {f['fixed_s']:.2f} s + {1e3 * f['per_point_s']:.1f} ms x points")
            if i["sweep_parallel_efficiency"]:
                lines.append(f"    efficiency (own time) at {i['efficiency_at_size']}: "
                             f"{i['sweep_parallel_efficiency']:.3f}, marginal "
                             f"{i['marginal_parallel_efficiency'] or float('nan'):.3f}")
    ref = (sw or {}).get("reference_warm_pool")
    if ref:
        lines.append(f"  reference, {ref['method']}:")
        for jk, d in ref["median_s"].items():
            lines.append("    " + jk + ": " + ", ".join(f"{n} pts {t:.2f} s" for n, t in d.items()))
        lines.append(f"    efficiency at {ref['efficiency_at_size']} points: "
                     f"{ref['sweep_parallel_efficiency']:.3f}")
    mc = res.get("uncertainty")
    if mc:
        lines.append(f"uncertainty Monte Carlo ({mc['samples']} draws, seed condition): "
                     + ", ".join(f"{k} {t:.2f} s ({mc['ms_per_draw'][k]:.2f} ms/draw)"
                                 for k, t in mc["median_s"].items())
                     + f"  target <= 10 s on 2 cores; serial CPU {mc['cpu_ms_per_draw_serial']:.2f} ms/draw")
        lines.append(f"  whole command with --out (figures, CSV, JSON), --jobs 2: {mc['command_wall_s']:.2f} s; "
                     f"P(spiral unstable) {100 * mc['spiral_probability_unstable']:.1f} %, short-period "
                     f"wn band {100 * mc['short_period_wn_band_fraction']:.3f} %")
    b = res.get("batch_rss")
    if b and b.get("rss_growth_mb") is not None:
        lines.append(f"batch ({b['n_cases']} modes cases, default --jobs): parent RSS "
                     f"{b['rss_at_early_mb']:.1f} MB at {b['cases_at_early']} cases, {b['rss_at_end_mb']:.1f} MB "
                     f"at {b['cases_at_end']}: +{b['rss_growth_mb']:.1f} MB (target <= 20 MB), {b['wall_s']:.0f} s")
    fl = res.get("fleet")
    if fl and fl.get("wall_s") is not None:
        lines.append(f"fleet ({fl['n_models']} models, --jobs {fl['jobs']}): {fl['wall_s']:.1f} s  target <= 900 s "
                     f"on 2 cores; re-run {fl['rerun_wall_s']:.1f} s ({fl['rerun_reused']} reused); "
                     + ", ".join(f"{n} {s}" for s, n in (fl["counts"] or {}).items() if n))
    print("\n".join(lines), flush=True)


def _measure_fleet(quick: bool) -> dict:
    print("fleet ...", file=sys.stderr, flush=True)
    fl = bench_fleet()
    return {"fleet": fl, "fleet_wall_s": fl["wall_s"]}


def _measure_uncertainty(quick: bool) -> dict:
    print("uncertainty Monte Carlo ...", file=sys.stderr, flush=True)
    mc = bench_uncertainty(rounds=1 if quick else 3)
    return {"uncertainty": mc, "uncertainty_2000_wall_s": mc["median_s"].get("jobs2")}


def _parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (under a minute)")
    ap.add_argument("--out", default=str(REPO / "bench" / "local" / "results.json"),
                    help="results JSON path (default bench/local/results.json, outside the tracked tree; "
                         "bench/results.json holds the published numbers)")
    ap.add_argument("--no-sweep", action="store_true", help="skip the sweep measurement")
    ap.add_argument("--no-main-job", action="store_true", help="skip the main-job measurement")
    ap.add_argument("--no-uncertainty", action="store_true", help="skip the uncertainty Monte Carlo")
    ap.add_argument("--no-batch", action="store_true", help="skip the batch's parent-RSS measurement")
    ap.add_argument("--batch-cases", type=int, default=200,
                    help="cases of the batch RSS measurement (default 200; --quick: 40)")
    ap.add_argument("--only-batch", action="store_true", help="measure only the batch's parent RSS")
    ap.add_argument("--no-fleet", action="store_true", help="skip the fleet table (the whole installed fleet)")
    ap.add_argument("--only-fleet", action="store_true", help="measure only the fleet table (printed and written)")
    return ap.parse_args(argv)


def _measure_batch(quick: bool, n_cases: int) -> dict:
    n = min(n_cases, 40) if quick else n_cases
    print(f"batch parent RSS over {n} cases ...", file=sys.stderr, flush=True)
    b = bench_batch_rss(n_cases=n)
    return {"batch_rss": b, "batch_rss_growth_mb": b["rss_growth_mb"]}


def _measure_floor_runner(quick: bool) -> dict:
    print("floor / runner ...", file=sys.stderr, flush=True)
    fr = bench_floor_runner(rounds=3 if quick else 9)
    return {"floor_runner": fr, "runner_overhead_ratio": fr["runner_overhead_ratio"],
            "floor_us_per_step": fr["floor_us_per_step"]}


def _compile_project() -> None:
    """Byte-compile the project once (a fresh clone would otherwise pay it in the first timed run)."""
    import compileall
    for pkg in ("rq4verify", "linear", "nonlinear", "compare", "aircraft_xml"):
        compileall.compile_dir(str(REPO / pkg), quiet=1)


def _measure_main_job(quick: bool) -> dict:
    print("main job ...", file=sys.stderr, flush=True)
    mj = bench_main_job(reps=1 if quick else 3, breakdown_reps=0 if quick else 1)
    print("main job --static ...", file=sys.stderr, flush=True)
    static = bench_main_job(reps=1 if quick else 2, breakdown_reps=0, extra_args=("--static",))
    return {"main_job": mj, "main_job_wall_s": mj["wall_s_median"],
            "main_job_peak_rss_mb": mj["peak_rss_mb_max"], "main_job_static": static}


def _measure_help(quick: bool) -> dict:
    print("--help ...", file=sys.stderr, flush=True)
    hp = bench_help(reps=3 if quick else 7)
    return {"help": hp, "help_s": hp["help_s_max_median"]}


def _measure_sweep_66(quick: bool) -> dict:
    print("sweep 6 x 6 ...", file=sys.stderr, flush=True)
    s66 = bench_sweep_66(reps=1 if quick else 3)
    return {"sweep_66": s66, "sweep_66_wall_s": s66["wall_s_median"]}


def _measure_sweep(quick: bool) -> dict:
    print("sweep ...", file=sys.stderr, flush=True)
    help_text = sweep_command_help()
    rounds = 1 if quick else 2
    if help_text:
        # --quick: one size at --jobs 1 and 2 (2 command runs)
        sw = bench_sweep_command((36,) if quick else (64, 256, 1024), (1, 2), rounds, help_text)
        if not quick:   # the same kind of work on a warm fork pool: what the work itself scales like
            sw["reference_warm_pool"] = bench_sweep_local((16, 32, 64), (1, 2), rounds, reference=True)
    else:
        sw = bench_sweep_local((4, 8, 16) if quick else (16, 32, 64), (1, 2), rounds)
    # headline: the sweep's own time (run_sweep: worker start-up included; the
    # interpreter start, imports and report writing of the command, which are the
    # same at any --jobs, excluded); the whole-command figure is kept beside it
    internal = sw.get("internal", {}).get("sweep_parallel_efficiency")
    return {"sweep": sw,
            "sweep_parallel_efficiency": internal if internal is not None else sw["sweep_parallel_efficiency"],
            "sweep_parallel_efficiency_basis": ("sweep wall_time_s (run_sweep)" if internal is not None
                                                else sw["method"]),
            "sweep_parallel_efficiency_command": sw["sweep_parallel_efficiency"]}


def _targets(res: dict) -> dict:
    """The speed and memory targets of the project and whether this run met them."""
    def at_most(key, limit):
        return None if res.get(key) is None else res[key] <= limit

    mc = res.get("uncertainty_2000_wall_s")
    return {"targets": {"runner_overhead_ratio_max": 1.3, "sweep_parallel_efficiency_min": 0.85,
                        "main_job_peak_rss_mb_max": 1024, "main_job_wall_s_max": 8.0,
                        "main_job_ratio_max": 1.5, "help_s_max": 0.3, "sweep_66_wall_s_max": 2.5,
                        "uncertainty_2000_wall_s_max": 10.0, "batch_rss_growth_mb_max": 20.0,
                        "fleet_wall_s_max": 900.0},
            "targets_met": {
                "main_job_wall_s": at_most("main_job_wall_s", 8.0),
                "main_job_ratio": at_most("main_job_ratio", 1.5),
                "help_s": at_most("help_s", 0.3),
                "sweep_66_wall_s": at_most("sweep_66_wall_s", 2.5),
                "runner_overhead_ratio": res["runner_overhead_ratio"] <= 1.3,
                "sweep_parallel_efficiency": (None if res["sweep_parallel_efficiency"] is None
                                              else res["sweep_parallel_efficiency"] >= 0.85),
                "main_job_peak_rss_mb": (None if res["main_job_peak_rss_mb"] is None
                                         else res["main_job_peak_rss_mb"] < 1024),
                "uncertainty_2000_wall_s": None if mc is None else mc <= 10.0,
                "batch_rss_growth_mb": at_most("batch_rss_growth_mb", 20.0),
                "fleet_wall_s": at_most("fleet_wall_s", 900.0)}}


def main(argv=None) -> int:
    args = _parse_args(argv)
    t_start = time.perf_counter()
    res = {"quick": args.quick, "machine": machine_info(), "loadavg_start": loadavg(),
           "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if args.only_batch:                  # the batch's memory alone (issue 23): printed, not written
        res.update(_measure_batch(args.quick, args.batch_cases))
        res["loadavg_end"] = loadavg()
        print(json.dumps(_finite(res), indent=1))
        return 0
    if args.only_fleet:
        _compile_project()
        res.update(_measure_fleet(args.quick))
        res["loadavg_end"] = loadavg()
        res["bench_wall_s"] = time.perf_counter() - t_start
        fl = res["fleet"]
        print(f"fleet ({fl['n_models']} models, --jobs {fl['jobs']}): {fl['wall_s']} s  target <= 900 s; "
              f"re-run {fl['rerun_wall_s']} s ({fl['rerun_reused']} reused); {fl['counts']}", flush=True)
        out = Path(args.out)
        write_json_atomic(out, _finite(res))
        print(f"wrote {out} in {res['bench_wall_s']:.0f} s", file=sys.stderr)
        return 0
    res.update(_measure_floor_runner(args.quick))
    _compile_project()
    res.update(_measure_help(args.quick))
    if args.no_main_job:
        res["main_job_wall_s"] = res["main_job_peak_rss_mb"] = None
    else:
        res.update(_measure_main_job(args.quick))
        res["main_job"]["ratio"] = main_job_ratio(res["main_job"], res["floor_us_per_step"])
        res["main_job_ratio"] = res["main_job"]["ratio"].get("ratio")
        res["main_job_static"]["ratio"] = main_job_ratio(res["main_job_static"], res["floor_us_per_step"])
    res.update(_measure_sweep_66(args.quick))
    if args.no_sweep:
        res["sweep_parallel_efficiency"] = res["sweep_parallel_efficiency_command"] = None
    else:
        res.update(_measure_sweep(args.quick))
    if not args.no_uncertainty:
        res.update(_measure_uncertainty(args.quick))
    if not args.no_batch:
        res.update(_measure_batch(args.quick, args.batch_cases))
    if not args.no_fleet:
        res.update(_measure_fleet(args.quick))
    res["loadavg_end"] = loadavg()
    res["bench_wall_s"] = time.perf_counter() - t_start
    res.update(_targets(res))
    print_table(res)
    out = Path(args.out)
    write_json_atomic(out, _finite(res))
    print(f"wrote {out} in {res['bench_wall_s']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
