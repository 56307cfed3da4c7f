"""Trim sweeps: grid ranges, per-point results, the resumable point store, the CLI.

The resumability test kills a real ``rq4-verify sweep`` subprocess halfway
(SIGKILL: no clean-up handler runs) and re-runs it: the points saved before
the kill must be reused untouched (same mtime and bytes), every point file
must parse, and the final table must be complete.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from rq4verify.compare.flying.executor import ExecutorSpec
from rq4verify.compare.constants import ALTITUDE_RANGE_M, SPEED_RANGE_KT
from rq4verify.compare.report.sweep_report import write_sweep
from rq4verify.compare.runs.points import PointResult, PointStore, point_key
from rq4verify.compare.runs.ranges import parse_range
from rq4verify.compare.runs.source import AircraftSource
from rq4verify.compare.runs.sweep import compute_point, run_sweep, sweep_tasks
from rq4verify.compare.verdicts.tolerances import default_tolerances
from rq4verify.linear.errors import InputError

CLI = [sys.executable, "-m", "rq4verify.compare.cli"]


@pytest.fixture(scope="module")
def source():
    return AircraftSource.load(None)


# --- ranges -------------------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    ("200:1400:100", tuple(float(v) for v in range(200, 1401, 100))),
    ("200:400:40", (200.0, 240.0, 280.0, 320.0, 360.0, 400.0)),
    ("1000", (1000.0,)),
    ("300:300:5", (300.0,)),
    ("0.1:0.3:0.1", (0.1, 0.2, 0.3)),          # no 0.30000000000000004
    (" 250 : 260 : 5 ", (250.0, 255.0, 260.0)),
])
def test_parse_range(text, expected):
    assert parse_range(text, "--speed-kt", SPEED_RANGE_KT, "kt", open_interval=True) == expected


@pytest.mark.parametrize("text, message", [
    ("200:400", "expected START:STOP:STEP"),
    ("200:400:20:1", "expected START:STOP:STEP"),
    ("a:400:20", "not a number"),
    ("200:400:0", "STEP must be positive"),
    ("200:400:-20", "STEP must be positive"),
    ("400:200:20", "is below START"),
    ("200:410:20", "not reached from START 200 in whole steps of 20"),
    ("200:nan:20", "must be finite"),
    ("0:400:20", "0 kt is not strictly inside 0..2000 kt"),
    ("1000:3000:1000", "2000 kt is not strictly inside 0..2000 kt"),
    ("", "not a number"),
])
def test_parse_range_rejects_bad_ranges_naming_the_option(text, message):
    with pytest.raises(InputError, match="--speed-kt") as info:
        parse_range(text, "--speed-kt", SPEED_RANGE_KT, "kt", open_interval=True)
    assert message in str(info.value)


def test_parse_range_altitude_bounds():
    with pytest.raises(InputError, match=r"--altitude-m .*40000 m is outside -500..30000 m"):
        parse_range("10000:40000:10000", "--altitude-m", ALTITUDE_RANGE_M, "m")


# --- keys ---------------------------------------------------------------------

def test_point_key_depends_on_every_input(source):
    k = point_key(source.sha256, 10000.0, 320.0, "1.0")
    assert k == point_key(source.sha256, 10000.0, 320.0, "1.0")
    assert len({k, point_key(source.sha256, 10001.0, 320.0, "1.0"),
                point_key(source.sha256, 10000.0, 321.0, "1.0"),
                point_key(source.sha256, 10000.0, 320.0, "1.1"),
                point_key("0" * 64, 10000.0, 320.0, "1.0"),
                point_key(source.sha256, 10000.0, 320.0, "1.0", derivative_frame="body_fixed"),
                point_key(source.sha256, 10000.0, 320.0, "1.0", tolerances_sha256="0" * 64)}) == 7


def test_the_derivative_frame_is_part_of_the_point_key(source):
    """The same data file in the other frame is another point (not reused from a saved sweep)."""
    other = AircraftSource.load(None, "body_fixed")
    assert other.sha256 == source.sha256
    a, b = _task(source, 10000.0, 320.0), _task(other, 10000.0, 320.0)
    assert a.key != b.key
    assert (a.aircraft.derivative_frame, b.aircraft.derivative_frame) == ("stability", "body_fixed")


def test_aircraft_hash_is_of_the_file_bytes(tmp_path, source):
    from importlib import resources
    text = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
    same = tmp_path / "same.toml"
    same.write_text(text, encoding="utf-8")
    assert AircraftSource.load(same).sha256 == source.sha256
    edited = tmp_path / "edited.toml"
    edited.write_text(text + "\n# a comment changes the bytes\n", encoding="utf-8")
    assert AircraftSource.load(edited).sha256 != source.sha256


# --- one point ----------------------------------------------------------------

def _task(source, h, v):
    return sweep_tasks(source, (h,), (v,), default_tolerances())[0]


@pytest.mark.parametrize("frame, zeta_dr, tau_spiral_s", [("stability", 0.1121, 2.00e4),
                                                          ("body_fixed", 0.1206, -604.0)])
def test_mission_point_validates_with_the_headline_numbers(source, frame, zeta_dr, tau_spiral_s):
    p = compute_point(_task(AircraftSource.load(None, frame), 10000.0, 320.0))
    assert p.status == "validated", p.reason
    assert p.derivative_frame == frame
    assert p.passed and p.n_failed == 0 and p.n_checks == 11 and p.reason == ""
    # README headline: mission trim alpha 1.76 deg, delta_e -7.08 deg; short period 4.944 rad/s
    assert p.analytic_trim.alpha_deg == pytest.approx(1.76, abs=0.005)
    assert p.analytic_trim.elevator_deg == pytest.approx(-7.08, abs=0.005)
    assert p.jsbsim_modes.short_period_wn_rad_s == pytest.approx(4.944, abs=5e-4)
    assert p.jsbsim_modes.dutch_roll_zeta == pytest.approx(zeta_dr, abs=5e-5)
    assert p.jsbsim_modes.spiral_tau_s == pytest.approx(tau_spiral_s, rel=0.01)
    # 0.5 % is the mode tolerance of rq4-verify run; the README measures < 0.001 % (spiral 0.02 %)
    assert 0.0 < p.max_mode_discrepancy_pct < 0.05


def test_point_outside_the_envelope_is_a_row_with_both_trim_errors(source):
    p = compute_point(_task(source, 15000.0, 200.0))
    assert p.status == "no_trim" and not p.passed
    assert p.reason.startswith("analytic: no level trim at 15000 m, 200.0 kt TAS")
    assert "; JSBSim: no level trim at (15000 m, 200.0 kt TAS)" in p.reason
    assert p.analytic_trim is None and p.jsbsim_trim is None and p.jsbsim_modes is None


def test_thrust_limited_point_names_the_thrust(source):
    p = compute_point(_task(source, 3000.0, 400.0))
    assert p.status == "no_trim"
    assert "needs thrust 37.8 kN, available 0..27.7 kN" in p.reason


# found by the sweep: trim_analytic's fsolve used to stop ('not making good progress') at
# 12000 m, 350 kt (also 4000/325, 5500/325, 7500/330, 9000/335, 11000/345); it now
# accepts a solution by its residual
def test_analytic_trim_converges_where_jsbsim_trims(source):
    p = compute_point(_task(source, 12000.0, 350.0))
    assert p.jsbsim_trim is not None and p.jsbsim_trim.alpha_deg == pytest.approx(1.914, abs=1e-3)
    assert p.status == "validated", p.reason


def test_point_result_json_round_trip(source, tmp_path):
    p = compute_point(_task(source, 5000.0, 300.0))
    store = PointStore(tmp_path)
    path = store.save(p)
    back = PointResult.from_dict(json.loads(path.read_text()))
    assert back == p      # exact: JSON floats round-trip through repr


def test_eigenvalues_rebuilt_from_modes(source):
    p = compute_point(_task(source, 10000.0, 320.0))
    eig = p.jsbsim_modes.eigenvalues()
    sp = eig["short_period"][0]
    assert abs(sp) == pytest.approx(p.jsbsim_modes.short_period_wn_rad_s, rel=1e-12)
    assert -sp.real / abs(sp) == pytest.approx(p.jsbsim_modes.short_period_zeta, rel=1e-12)
    assert eig["spiral"][0].real == pytest.approx(-1.0 / p.jsbsim_modes.spiral_tau_s, rel=1e-12)


# --- the sweep ----------------------------------------------------------------

def test_sweep_reuses_saved_points_and_recomputes_corrupt_ones(source, tmp_path):
    alts, speeds = (5000.0, 15000.0), (240.0, 360.0)
    first = run_sweep(source, alts, speeds, tmp_path)
    assert (first.n_computed, first.n_reused) == (4, 0)
    assert [p.status for p in first.points] == ["validated", "validated", "no_trim", "validated"]
    files = sorted((tmp_path / "points").glob("*.json"))
    assert len(files) == 4
    stamps = {f.name: f.stat().st_mtime_ns for f in files}

    second = run_sweep(source, alts, speeds, tmp_path)
    assert (second.n_computed, second.n_reused) == (0, 4)
    assert second.points == first.points
    assert {f.name: f.stat().st_mtime_ns for f in files} == stamps

    files[0].write_text('{"key": "truncated', encoding="utf-8")      # not our writer's doing
    # a killed sweep's temporary goes (this tool's prefix); a hidden file of another name stays
    (tmp_path / "points" / ".rq4verify-tmp-h3000_v300.json.0123456789abcdef.tmp").write_text("{", encoding="utf-8")
    (tmp_path / "points" / ".someone-else.tmp").write_text("{", encoding="utf-8")
    third = run_sweep(source, alts, speeds, tmp_path)
    assert (third.n_computed, third.n_reused) == (1, 3)
    assert third.points == first.points
    assert [p.name for p in (tmp_path / "points").glob(".*.tmp")] == [".someone-else.tmp"]


def test_changed_data_file_recomputes(source, tmp_path):
    from importlib import resources
    run_sweep(source, (10000.0,), (320.0,), tmp_path)
    edited = tmp_path / "edited.toml"
    edited.write_text(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text() + "\n# edit\n")
    other = run_sweep(AircraftSource.load(edited), (10000.0,), (320.0,), tmp_path)
    assert other.n_computed == 1 and len(list((tmp_path / "points").glob("*.json"))) == 2


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_write_sweep_outputs(source, tmp_path):
    res = run_sweep(source, (3000.0, 10000.0, 15000.0), (200.0, 320.0), tmp_path)
    written = write_sweep(res, tmp_path)
    df = pd.read_csv(written["csv"])
    assert list(df["altitude_m"]) == [3000.0, 3000.0, 10000.0, 10000.0, 15000.0, 15000.0]
    assert list(df["speed_kt"]) == [200.0, 320.0] * 3
    # 3000 m, 200 kt: Mach 0.313, below the RQ-4A data's envelope (0.372 .. 0.651): computed, never validated
    assert list(df["status"]) == ["outside_data_envelope", "validated", "no_trim", "validated", "no_trim",
                                  "no_trim"]
    assert {"jsbsim_alpha_deg", "analytic_throttle", "jsbsim_dutch_roll_zeta", "analytic_spiral_tau_s",
            "max_mode_discrepancy_pct", "reason"} <= set(df.columns)
    assert "wall_time_s" not in df.columns
    from figure_checks import svg_texts
    for name in ("mode_maps", "root_locus", "trim_curves", "level_maps"):
        assert (tmp_path / "figures" / f"{name}.svg").stat().st_size > 10_000
        assert len(svg_texts(tmp_path / "figures" / f"{name}.svg")) > 10    # labels and ticks as text
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == [
        "level_maps.svg", "mode_maps.svg", "root_locus.svg", "trim_curves.svg"]
    html = (tmp_path / "sweep.html").read_text()
    assert html.rstrip().endswith("</html>") and html.count("<img alt=") == 4
    assert html.count("src='data:image/svg+xml;base64,") == 4
    summary = json.loads((tmp_path / "sweep.json").read_text())
    assert summary["counts"] == {"validated": 2, "mismatch": 0, "no_trim": 3, "error": 0, "not_judged": 0,
                                 "outside_data_envelope": 1}
    assert summary["verdict"] == {"n_checks": 3, "n_passed": 2, "n_failed": 0, "n_not_judged": 1,
                                  "verdict": "NOT JUDGED"}
    assert "○" in html and "outside the data&#x27;s envelope" in html
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_sweep_flying_qualities_columns_and_maps(rq4a, source, tmp_path):
    """Level columns of both sides match linear.flying_qualities of the model at each point."""
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.linear.flying_qualities import MODES, flying_qualities
    from rq4verify.linear.model import build_linear_model

    res = run_sweep(source, (3048.0, 10000.0), (320.0,), tmp_path)
    written = write_sweep(res, tmp_path)
    df = pd.read_csv(written["csv"])
    assert set(df["fq_category"]) == {"B"} and set(df["fq_class"]) == {"II-L"}
    for (_, row), (h, name) in zip(df.iterrows(), ((3048.0, "seed"), (10000.0, "mission"))):
        fq = flying_qualities(build_linear_model(rq4a, FlightCondition.from_isa(h, 320.0)), "B")
        for mode in MODES:
            assert row[f"analytic_{mode}_level"] == fq.mode(mode).level, (name, mode)
            # JSBSim's linearization agrees to ~1e-6: the same level
            assert row[f"jsbsim_{mode}_level"] == fq.mode(mode).level, (name, mode)
        assert row["analytic_cap_per_g_s2"] == pytest.approx(fq.inputs.cap_per_g_s2, rel=1e-12)
    # the levels: seed short period 2, Dutch roll 1; mission 3 and 2
    assert list(df["analytic_short_period_level"]) == [2, 3]
    assert list(df["analytic_dutch_roll_level"]) == [1, 2]
    assert (tmp_path / "figures" / "level_maps.svg").stat().st_size > 10_000
    assert json.loads((tmp_path / "sweep.json").read_text())["flying_qualities"]["category"] == "B"
    # the category is not part of the point keys: Category A reuses the points
    res_a = run_sweep(source, (3048.0, 10000.0), (320.0,), tmp_path, category="A")
    assert res_a.n_reused == 2
    assert list(res_a.to_pandas()["analytic_dutch_roll_level"]) == [2, 2]   # zeta wn < 0.35


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_sweep_cli_small_grid(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run(CLI + ["sweep", "--altitude-m", "3000:10000:7000", "--speed-kt", "250:350:100",
                                 "--out", str(out), "--jobs", "1"],
                          capture_output=True, text=True, timeout=180, env={**os.environ, "CI": "1"})
    assert proc.returncode == 0, proc.stderr
    assert "4 points (2 altitudes x 2 speeds): 4 validated" in proc.stdout
    assert proc.stderr == ""          # CI set: no progress bar
    assert len(pd.read_csv(out / "sweep.csv")) == 4


@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_sweep_killed_halfway_resumes_without_redoing_points(tmp_path):
    out = tmp_path / "out"
    argv = CLI + ["sweep", "--altitude-m", "3000:15000:1000", "--speed-kt", "250:340:10",
                  "--out", str(out), "--jobs", "1", "--quiet"]
    n_total = 13 * 10
    own_tmp = tmp_path / "tmp"           # SIGKILL leaves the point in flight's temporary directory
    own_tmp.mkdir()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "TMPDIR": str(own_tmp)})
    points = out / "points"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            if points.is_dir() and len(list(points.glob("*.json"))) >= 10:
                break
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    saved = {f.name: (f.stat().st_mtime_ns, f.read_bytes()) for f in points.glob("*.json")}
    assert 10 <= len(saved) < n_total, "the sweep was not interrupted halfway"
    for name, (_, data) in saved.items():
        json.loads(data)              # no half-written point
    assert not (out / "sweep.csv").exists()

    proc = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["n_reused"] == len(saved)
    assert summary["n_computed"] == n_total - len(saved)
    for name, (mtime, data) in saved.items():
        f = points / name
        assert f.stat().st_mtime_ns == mtime, f"{name} was recomputed"
        assert f.read_bytes() == data
    df = pd.read_csv(out / "sweep.csv")
    assert len(df) == n_total and df["status"].notna().all()
    assert len(list(points.glob("*.json"))) == n_total
    assert not list(points.glob(".*.tmp"))


def test_executor_spec_validation():
    for bad in (0, -1, 10_000, 1.5, True):
        with pytest.raises(InputError, match="--jobs"):
            ExecutorSpec(jobs=bad)
    assert ExecutorSpec(jobs=2).kind == "processes"
    assert ExecutorSpec(jobs=1).kind == "serial"
    assert ExecutorSpec(jobs=3, scheduler="tcp://h:1").kind == "dask"


def test_every_saved_value_is_finite_or_none(source, tmp_path):
    res = run_sweep(source, (10000.0,), (320.0,), tmp_path)
    d = json.loads(next((tmp_path / "points").glob("*.json")).read_text())
    for side in ("analytic_modes", "jsbsim_modes"):
        assert all(v is None or math.isfinite(v) for v in d[side].values())
    assert res.points[0].passed


def _drawn(log, name):
    log.append(name)
    return name.encode()


def test_render_figures_hands_out_the_costliest_first_and_keeps_the_report_order():
    """``costs`` orders the drawing only (longest first, stable among equals); the result keeps the
    order of the figures, on one process and on two."""
    from functools import partial

    from rq4verify.compare.report.style import render_figures
    from rq4verify.compare.flying.executor import ExecutorSpec

    log = []
    figs = {n: partial(_drawn, log, n) for n in ("a", "b", "c", "d")}
    out = render_figures(figs, costs={"c": 3.0, "b": 2.0})
    assert list(out) == ["a", "b", "c", "d"] and out == {n: n.encode() for n in figs}
    assert log == ["c", "b", "a", "d"]
    assert render_figures({n: partial(_drawn, [], n) for n in figs}, ExecutorSpec(jobs=2),
                       costs={"d": 5.0}) == out


_MEANWHILE = """
import sys
from rq4verify.compare.flying.executor import ExecutorSpec, run_tasks
def probe(_):
    return "tabnanny" in sys.modules
jobs = int(sys.argv[1])
seen = run_tasks(probe, [0, 1, 2, 3], ExecutorSpec(jobs=jobs), import_meanwhile=("tabnanny",))
print(any(seen), "tabnanny" in sys.modules)
"""


@pytest.mark.parametrize("jobs, expected", [(2, "False True"), (1, "False False")])
def test_import_meanwhile_imports_in_the_parent_after_the_workers_forked(jobs, expected):
    """Local processes: the parent imports the modules while the workers run, and the workers,
    forked before, never see them; one process imports nothing (the caller's import does it)."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _MEANWHILE, str(jobs)], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == expected


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_the_sweep_reaches_its_workers_without_pandas():
    """What the sweep command imports before its workers start holds no pandas (it is the report's,
    imported while the points are computed: ``import_meanwhile``)."""
    import subprocess
    import sys

    code = ("import sys, rq4verify.compare.commands.sweep, rq4verify.compare.runs.sweep, "
            "rq4verify.compare.runs.points, rq4verify.compare.runs.source, rq4verify.compare.flying.executor\n"
            "from rq4verify.compare.runs.sweep import POINT_MODULES\n"
            "import importlib\n"
            "[importlib.import_module(m) for m in POINT_MODULES]\n"
            "print('pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert out.stdout.strip() == "False"
