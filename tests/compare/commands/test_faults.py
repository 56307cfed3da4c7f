"""Fault injection: what a careless or hostile user tries, and how each attempt ends (issue 17).

Each test runs the real command line (``python -m rq4verify.compare.cli``) in a
subprocess, injects one fault -- a name that climbs out of ``--out``, a port
that is not a Dask scheduler, SIGTERM in the middle of a sweep, a full disk, a
corrupt point file, two sweeps into one folder -- and checks the end state the
README's "Reliability" table promises: exit 2 (or 143/130) with one line on
stderr and no traceback, nothing written outside ``--out``, no worker process
or temporary folder left, no stale or half-written file beside new results.

Linux-only parts (``/proc`` to find worker processes, ``/proc/self/fd`` to
inject ENOSPC) are skipped elsewhere. The long runs (the main job, batch
cases that fly) are marked ``slow``.
"""

from __future__ import annotations

import copy
import http.server
import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time
import tomllib
from importlib import resources
from pathlib import Path

import pandas as pd
import pytest

from test_aircraft_data_writer import dumps

CLI = [sys.executable, "-m", "rq4verify.compare.cli"]
RQ4A_DOC = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8"))
LINUX = sys.platform.startswith("linux")
linux_only = pytest.mark.skipif(not LINUX, reason="reads /proc")


# --- helpers --------------------------------------------------------------------------------

def _env(tmp_dir: Path | None = None, **extra) -> dict:
    env = {**os.environ, "CI": "1", **extra}
    if tmp_dir is not None:
        tmp_dir.mkdir(parents=True, exist_ok=True)
        env["TMPDIR"] = str(tmp_dir)
    return env


def _run(*argv, timeout=180, env=None, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(CLI + [str(a) for a in argv], capture_output=True, text=True, timeout=timeout,
                          env=env or _env(), cwd=cwd)


def _main(capsys, *argv) -> subprocess.CompletedProcess:
    """The command line in this process (no interpreter start-up): for the many quick cases."""
    from rq4verify.compare.cli import main

    capsys.readouterr()
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(argv, code, out, err)


def _one_line(proc, command: str, *fragments: str, code: int = 2) -> str:
    """Exit ``code``, exactly one line on stderr starting with the command, no traceback."""
    assert proc.returncode == code, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"rq4-verify {command}: "), lines[0]
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


def _files(d: Path) -> list[str]:
    return sorted(str(p.relative_to(d)) for p in d.rglob("*")) if d.exists() else []


def _data_file(tmp_path: Path, name: str, edit) -> Path:
    doc = copy.deepcopy(RQ4A_DOC)
    edit(doc)
    p = tmp_path / name
    p.write_text(dumps(doc), encoding="utf-8")
    return p


def _children(pid: int) -> list[int]:
    """Live child processes of ``pid`` (from /proc)."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _wait_gone(pids, timeout_s=15.0) -> list[int]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        alive = [p for p in pids if _alive(p)]
        if not alive:
            return []
        time.sleep(0.1)
    return [p for p in pids if _alive(p)]


def _temp_dirs(tmp_dir: Path) -> list[str]:
    return sorted(p.name for p in tmp_dir.iterdir() if p.name.startswith("rq4verify-"))


# --- 1. names that reach paths: nothing written outside --out -------------------------------

BAD_NAMES = {"dotdot": "../../esc", "absolute": "/tmp/rq4-abs", "separator": "a/b", "backslash": "a\\b",
             "nul": "a\x00b", "control": "a\x1bb", "newline": "a\nb", "long": "x" * 5000, "dot": "."}


def test_condition_name_climbing_out_of_out_is_refused(tmp_path, capsys):
    """The issue's case: ``steps --condition ../../esc --out DIR/a/b`` wrote 16 files into DIR/."""
    f = _data_file(tmp_path, "esc.toml",
                   lambda d: d["conditions"].__setitem__("../../esc", {"altitude_m": 3000.0, "speed_kt": 300.0}))
    proc = _main(capsys, "steps", "--aircraft", f, "--condition", "../../esc", "--out", tmp_path / "a" / "b")
    _one_line(proc, "steps", "field 'conditions'", "'../../esc' is not a safe name")
    assert _files(tmp_path) == ["esc.toml"]


@pytest.mark.parametrize("kind", sorted(BAD_NAMES))
@pytest.mark.parametrize("where", ["aircraft.name", "condition"])
def test_unsafe_names_in_the_data_file_exit_2_and_write_nothing(tmp_path, capsys, where, kind):
    bad = BAD_NAMES[kind]
    if where == "aircraft.name":
        f = _data_file(tmp_path, "bad.toml", lambda d: d["aircraft"].__setitem__("name", bad))
        field = "aircraft.name"
    else:
        f = _data_file(tmp_path, "bad.toml",
                       lambda d: d["conditions"].__setitem__(bad, {"altitude_m": 3000.0, "speed_kt": 300.0}))
        field = "conditions"
    out = tmp_path / "deep" / "out"
    proc = _main(capsys, "xml", "--aircraft", f, "--out", out)
    _one_line(proc, "xml", f"field '{field}'", "1 to 120 ASCII letters")
    assert _files(tmp_path) == ["bad.toml"]
    assert not Path("/tmp/rq4-abs").exists()


@pytest.mark.parametrize("kind", sorted(BAD_NAMES))
def test_unsafe_batch_case_ids_exit_2_before_anything_runs(tmp_path, capsys, kind):
    cfg = tmp_path / "batch.toml"
    cfg.write_text(f'[[case]]\nid = {json.dumps(BAD_NAMES[kind])}\ncondition = "mission"\n'
                   f'input_set = "modes"\n', encoding="utf-8")
    proc = _main(capsys, "batch", cfg, "--out", tmp_path / "out")
    _one_line(proc, "batch", "field 'case[1].id'", "1 to 120 ASCII letters")
    assert _files(tmp_path) == ["batch.toml"]


def test_output_paths_are_checked_to_stay_inside_the_folder(tmp_path):
    """The second line of defence: every written path is resolved against --out."""
    from rq4verify._io import OutputSet
    from rq4verify._names import inside
    from rq4verify.linear.errors import InputError

    root = tmp_path / "out"
    root.mkdir()
    (root / "link").symlink_to(tmp_path)          # a link inside pointing outside
    assert inside(root, "figures/a.svg") == (root / "figures" / "a.svg").resolve()
    for rel in ("../x", "/etc/passwd", "a/../../x", "link/x", "a\x00b"):
        with pytest.raises(InputError, match="outside the output folder|NUL"):
            inside(root, rel)
    with pytest.raises(InputError):
        with OutputSet(root) as out:
            out.write_text("ok.txt", "fine")
            out.write_text("../escaped.txt", "no")
    assert _files(root) == ["link"] and not (tmp_path / "escaped.txt").exists()


def test_xml_writer_refuses_a_name_that_bypassed_the_loader(tmp_path, rq4a):
    import dataclasses

    from rq4verify.aircraft_xml import write_aircraft
    from rq4verify.linear.errors import InputError

    evil = dataclasses.replace(rq4a, name="../../evil")
    with pytest.raises(InputError, match="outside the output folder"):
        write_aircraft(evil, tmp_path / "a" / "b")
    assert not (tmp_path / "evil").exists() and not list(tmp_path.rglob("*.xml"))


# --- 2. --scheduler: bounded handshake, one line, no traceback ------------------------------

@pytest.fixture
def silent_port():
    """A loopback port that accepts TCP connections and never says anything."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    held = []
    stop = threading.Event()

    def accept():
        srv.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(srv.accept()[0])
            except OSError:
                pass
    t = threading.Thread(target=accept, daemon=True)
    t.start()
    yield srv.getsockname()[1]
    stop.set()
    t.join()
    for c in held:
        c.close()
    srv.close()


@pytest.fixture
def http_port():
    """A loopback HTTP server (like the Dask dashboard port)."""
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    t = threading.Thread(target=httpd.serve_forever, daemon=True)
    t.start()
    yield httpd.server_address[1]
    httpd.shutdown()
    httpd.server_close()


def _sweep_on(address, tmp_path, **kw):
    return _run("sweep", "--altitude-m", 10000, "--speed-kt", 320, "--scheduler", address,
                "--out", tmp_path / "out", **kw)


@pytest.mark.parametrize("address, fragment", [
    ("garbage", "--scheduler 'garbage' is not a Dask scheduler address; give tcp://HOST:PORT"),
    ("tcp://127.0.0.1", "is not a Dask scheduler address"),
    ("tcp://127.0.0.1:99999", "is not a Dask scheduler address"),
    pytest.param("tcp://127.0.0.1:9", "cannot connect to the Dask scheduler at 'tcp://127.0.0.1:9' "
                 "(Connection refused)", marks=pytest.mark.dask),
    pytest.param("tcp://no-such-host.invalid:8786", "cannot connect to the Dask scheduler",
                 marks=pytest.mark.dask),
])
@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_bad_scheduler_addresses_exit_2_at_once(tmp_path, address, fragment):
    """``--scheduler garbage`` printed the line and then, 20 s later, a Client.__del__ traceback."""
    t0 = time.monotonic()
    proc = _sweep_on(address, tmp_path, timeout=60)
    _one_line(proc, "sweep", fragment)
    assert time.monotonic() - t0 < 30
    assert not (tmp_path / "out").exists()


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
@pytest.mark.dask
def test_port_that_accepts_tcp_but_says_nothing_exits_2_within_the_bound(tmp_path, silent_port):
    """It hung with no output (killed at 450 s); now: connect *and* identify within 10 s."""
    from rq4verify.compare.flying.executor import SCHEDULER_TIMEOUT_S

    t0 = time.monotonic()
    proc = _sweep_on(f"tcp://127.0.0.1:{silent_port}", tmp_path, timeout=120)
    _one_line(proc, "sweep", f"no Dask scheduler answered at 'tcp://127.0.0.1:{silent_port}' within "
                             f"{SCHEDULER_TIMEOUT_S:g} s (connect and identify)")
    assert time.monotonic() - t0 < SCHEDULER_TIMEOUT_S + 20
    assert not (tmp_path / "out").exists()


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
@pytest.mark.dask
def test_probe_of_an_http_server_and_a_silent_port_is_bounded(http_port, silent_port):
    from rq4verify.compare.flying.executor import probe_scheduler
    from rq4verify.linear.errors import InputError

    for port in (http_port, silent_port):
        t0 = time.monotonic()
        with pytest.raises(InputError, match="not a Dask scheduler|no Dask scheduler answered"):
            probe_scheduler(f"tcp://127.0.0.1:{port}", timeout_s=2.0)
        assert time.monotonic() - t0 < 5.0


@pytest.mark.slow
@pytest.mark.dask
def test_http_server_and_silent_address_exit_2_on_the_command_line(tmp_path, http_port, silent_port):
    """The dashboard-like HTTP port, and an address that accepts and never answers (a loopback port
    standing in for an unroutable address: a timeout; the test sends nothing off this machine)."""
    for address in (f"tcp://127.0.0.1:{http_port}", f"tcp://127.0.0.1:{silent_port}"):
        proc = _sweep_on(address, tmp_path, timeout=120)
        _one_line(proc, "sweep", address)
        assert "MemoryError" not in proc.stderr.split("(")[0]


@pytest.mark.dask
def test_scheduler_without_workers_is_refused():
    distributed = pytest.importorskip("distributed")
    from rq4verify.compare.flying.executor import probe_scheduler
    from rq4verify.linear.errors import InputError

    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp",
                                  dashboard_address=None) as cluster:
        with pytest.raises(InputError, match="has no workers; start some with 'dask worker"):
            probe_scheduler(cluster.scheduler_address, timeout_s=5.0)


# --- 3. sea level and below ----------------------------------------------------------------

@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_sweep_from_below_sea_level_to_3000_m_validates(tmp_path):
    """At 0 m and -500 m JSBSim's terrain (at 0 m) and the gear made every point a mismatch;
    the terrain now lies 10 km below the lowest allowed altitude. A leading '-' needs no '='."""
    proc = _run("sweep", "--altitude-m", "-500:3000:500", "--speed-kt", "250:350:50", "--out",
                tmp_path / "out", "--jobs", "1", "--quiet")
    assert proc.returncode == 0, proc.stderr
    df = pd.read_csv(tmp_path / "out" / "sweep.csv")
    assert len(df) == 8 * 3 and set(df["status"]) == {"validated"}, df[["altitude_m", "speed_kt", "reason"]]
    sea = df[df["altitude_m"] == 0.0]
    assert (sea["jsbsim_alpha_deg"] - sea["analytic_alpha_deg"]).abs().max() < 1e-3


def test_trim_in_ground_contact_says_so(rq4a):
    from rq4verify.linear.errors import TrimError
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.trim import TERRAIN_ELEVATION_M, trim_fdm

    assert TERRAIN_ELEVATION_M == -10500.0
    with load_model(rq4a) as model:
        with pytest.raises(TrimError, match="ground contact at the initial condition, gear unit"):
            trim_fdm(model, FlightCondition.from_isa(0.0, 320.0), terrain_elevation_m=0.0)
        trim = trim_fdm(model, FlightCondition.from_isa(0.0, 320.0))   # the default terrain
        assert trim.converged and abs(trim.altitude_m) < 1e-3


# --- 4. two sweeps into one --out -----------------------------------------------------------

@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_two_sweeps_into_one_folder_both_finish_with_the_same_table(tmp_path):
    """Each deleted the other's points/.*.tmp mid-write (FileNotFoundError, exit 1); now the
    folder is locked: the second waits, then reuses the first one's points."""
    grid = ["--altitude-m", "3000:15000:500", "--speed-kt", "240:360:20"]      # 25 x 7 points
    argv = CLI + ["sweep", *grid, "--jobs", "1", "--out", str(tmp_path / "shared")]
    first = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    points = tmp_path / "shared" / "points"
    deadline = time.monotonic() + 120
    while not list(points.glob("*.json")) and time.monotonic() < deadline:   # it holds the folder
        time.sleep(0.01)
    second = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    outs = [p.communicate(timeout=300) for p in (first, second)]
    for p, (out, err) in zip((first, second), outs):
        assert p.returncode == 0, err
        assert "Traceback" not in err
    assert "computed 175, reused 0" in outs[0][0]
    assert "computed 0, reused 175" in outs[1][0]    # it waited, then reused every point
    assert "waiting for another rq4-verify command writing into" in outs[1][1]
    solo = _run("sweep", *grid, "--jobs", "1", "--quiet", "--out", tmp_path / "solo")
    assert solo.returncode == 0, solo.stderr
    assert (tmp_path / "shared" / "sweep.csv").read_bytes() == (tmp_path / "solo" / "sweep.csv").read_bytes()
    assert not list((tmp_path / "shared" / "points").glob(".*.tmp"))


# --- 5. SIGTERM and the parent's death --------------------------------------------------------

def _start(argv, tmp_dir: Path) -> subprocess.Popen:
    return subprocess.Popen(CLI + [str(a) for a in argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=_env(tmp_dir))


def _wait_for_workers(proc, n: int, timeout_s: float = 120.0) -> list[int]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        kids = _children(proc.pid)
        if len(kids) >= n:
            return kids
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("the workers did not start")


def _signal(proc, sig, command: str, fragment: str, code: int, kids=()) -> None:
    """Send ``sig``; the command ends with ``code`` and one line, its workers are gone."""
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    _one_line(subprocess.CompletedProcess(proc.args, proc.returncode, out, err), command, fragment,
              code=code)
    assert _wait_gone(kids) == [], "a worker survived"


SWEEP_ARGV = ["sweep", "--altitude-m", "3000:15000:100", "--speed-kt", "200:400:10", "--jobs", "2", "--quiet"]


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
@linux_only
def test_sigterm_of_a_parallel_sweep(tmp_path):
    """It exited -15 with no message and both workers lived on (140-200 MB each)."""
    tmp_dir = tmp_path / "tmp"
    proc = _start(SWEEP_ARGV + ["--out", tmp_path / "out"], tmp_dir)
    kids = _wait_for_workers(proc, 2)
    time.sleep(1.0)                                     # points in flight
    _signal(proc, signal.SIGTERM, "sweep", "terminated (SIGTERM)", 143, kids)
    assert _temp_dirs(tmp_dir) == []
    assert not (tmp_path / "out" / "sweep.csv").exists()
    points = tmp_path / "out" / "points"
    assert not list(points.glob(".*.tmp"))
    for p in points.glob("*.json"):
        json.loads(p.read_text())                      # every saved point is whole


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
@linux_only
def test_sigkill_of_the_command_ends_its_workers(tmp_path):
    """The parent's death: the workers get SIGTERM from the kernel (PR_SET_PDEATHSIG), remove
    their temporary directories and exit."""
    tmp_dir = tmp_path / "tmp"
    proc = _start(SWEEP_ARGV + ["--out", tmp_path / "out"], tmp_dir)
    kids = _wait_for_workers(proc, 2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert _wait_gone(kids) == [], "a worker outlived its parent"
    assert _temp_dirs(tmp_dir) == []


@linux_only
@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_sigint_of_a_parallel_sweep_exits_130(tmp_path):
    tmp_dir = tmp_path / "tmp"
    proc = _start(SWEEP_ARGV + ["--out", tmp_path / "out"], tmp_dir)
    kids = _wait_for_workers(proc, 2)
    time.sleep(0.5)
    _signal(proc, signal.SIGINT, "sweep", "interrupted (SIGINT)", 130, kids)
    assert _temp_dirs(tmp_dir) == []


@linux_only
@pytest.mark.slow
def test_sigterm_of_a_parallel_batch(tmp_path):
    """Batch workers kept computing after the command was gone."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[defaults]\ninput_set = "steps"\n[[case]]\nid = "a"\n'
                   'altitude_m = [5000, 8000, 10000, 12000]\nspeed_kt = 320\n', encoding="utf-8")
    tmp_dir = tmp_path / "tmp"
    proc = _start(["batch", cfg, "--jobs", "2", "--quiet", "--out", tmp_path / "out"], tmp_dir)
    kids = _wait_for_workers(proc, 2)
    time.sleep(3.0)
    _signal(proc, signal.SIGTERM, "batch", "terminated (SIGTERM)", 143, kids)
    assert _temp_dirs(tmp_dir) == []
    assert not (tmp_path / "out" / "batch.csv").exists()


@linux_only
@pytest.mark.slow
def test_sigterm_of_the_main_job_leaves_no_temporary_folder(tmp_path):
    """``run`` left rq4verify-run-* folders in the system temporary folder."""
    tmp_dir = tmp_path / "tmp"
    proc = _start(["run", "--quiet", "--out", tmp_path / "out"], tmp_dir)
    deadline = time.monotonic() + 60
    while not _temp_dirs(tmp_dir) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(3.0)                                     # inside the JSBSim stages
    _signal(proc, signal.SIGTERM, "run", "terminated (SIGTERM)", 143)
    assert _temp_dirs(tmp_dir) == []
    assert not (tmp_path / "out").exists()             # it made --out and wrote nothing: removed


# --- 6. batch limits before expansion ----------------------------------------------------------

@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_a_huge_batch_product_is_counted_not_expanded(tmp_path):
    """10^8 combinations ended in a MemoryError traceback after 16 s."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "huge"\ninput_set = "modes"\n'
                   f'altitude_m = [{", ".join(["3000"] * 10000)}]\n'
                   f'speed_kt = [{", ".join(["300"] * 10000)}]\n', encoding="utf-8")
    proc = _run("batch", cfg, "--out", tmp_path / "out")
    _one_line(proc, "batch", "field 'case[1]'", "expands to 100,000,000 cases (10000 x 10000)",
              "more than 10,000")
    assert not (tmp_path / "out").exists()
    # counted, not expanded: the loader's peak allocation stays that of parsing the file (a few MB;
    # expanding 10^8 cases needs tens of GB). Memory, not wall time: load-independent.
    import tracemalloc

    from rq4verify.compare.runs.batch import BatchConfigError, load_batch_config
    tracemalloc.start()
    try:
        with pytest.raises(BatchConfigError, match="expands to 100,000,000 cases"):
            load_batch_config(cfg)
        peak_bytes = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak_bytes < 64e6, f"the batch loader allocated {peak_bytes / 1e6:.0f} MB"


# --- 7. every error path: exit 2, one line ------------------------------------------------------

def test_control_character_in_the_title_is_refused_by_every_command(tmp_path, capsys):
    """``xml`` wrote malformed XML (exit 0); ``trim``/``run`` ended in 'not well-formed' (exit 1)."""
    f = _data_file(tmp_path, "bell.toml", lambda d: d["aircraft"].__setitem__("title", "RQ-4A\x07"))
    for argv in (["xml", "--out", tmp_path / "x"], ["trim"], ["run", "--out", tmp_path / "r"]):
        proc = _main(capsys, *argv, "--aircraft", f)
        _one_line(proc, argv[0], "field 'aircraft.title'", "U+0007 (a control character)")
    assert _files(tmp_path) == ["bell.toml"]


#: Makes the process's disk "full" for the files whose name starts with FULL_FOR (through
#: os.fsync, which every report file calls before its rename), then runs the command line.
_ENOSPC_RUNNER = textwrap.dedent("""
    import errno, os, sys
    real = os.fsync
    from rq4verify._io import TEMP_PREFIX
    prefix = TEMP_PREFIX + os.environ["FULL_FOR"]
    def fsync(fd):
        if os.path.basename(os.readlink(f"/proc/self/fd/{fd}")).startswith(prefix):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)
    os.fsync = fsync
    from rq4verify.compare.cli import main
    sys.exit(main(sys.argv[1:]))
""")


def _run_disk_full(full_for: str, *argv, timeout=300):
    return subprocess.run([sys.executable, "-c", _ENOSPC_RUNNER, *map(str, argv)], capture_output=True,
                          text=True, timeout=timeout, env=_env(FULL_FOR=full_for))


def _snapshot(d: Path) -> dict:
    return {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}


@linux_only
@pytest.mark.slow
def test_disk_full_during_linear_figures_leaves_no_partial_set(tmp_path):
    """``linear --out`` left 4 of 16 figures and an OSError traceback."""
    out = tmp_path / "out"
    proc = _run_disk_full("bode_theta_elevator.svg", "linear", "--out", out)
    _one_line(proc, "linear", "cannot write", "bode_theta_elevator.svg", "No space left on device",
              "free some space or choose another --out")
    assert not out.exists()                             # no figure; and the folder it made is gone
    assert _run("linear", "--out", out).returncode == 0
    before = _snapshot(out)
    assert len([k for k in before if k.endswith(".svg")]) == 16 and "linear.json" in before
    assert len(before) == 18 and ".rq4verify-manifest.json" in before   # 16 figures, linear.json, manifest
    proc = _run_disk_full("response_r_rudder.svg", "linear", "--condition", "seed", "--out", out)
    _one_line(proc, "linear", "No space left on device")
    assert _snapshot(out) == before                     # the previous set, untouched


@linux_only
@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_disk_full_during_the_sweep_report_keeps_the_previous_report(tmp_path):
    """``sweep`` left sweep.csv without sweep.html."""
    out = tmp_path / "out"
    assert _run("sweep", "--altitude-m", "3000:6000:3000", "--speed-kt", "250:300:50", "--jobs", "1",
                "--quiet", "--out", out).returncode == 0
    before = {k: v for k, v in _snapshot(out).items() if not k.startswith("points/")}
    proc = _run_disk_full("sweep.html", "sweep", "--altitude-m", "3000:9000:3000", "--speed-kt", "250:300:50",
                          "--jobs", "1", "--quiet", "--out", out)
    _one_line(proc, "sweep", "sweep.html", "No space left on device")
    after = {k: v for k, v in _snapshot(out).items() if not k.startswith("points/")}
    assert after == before
    assert not [p for p in out.rglob(".*.tmp")]


def test_a_step_that_overflows_the_range_exits_2(tmp_path, capsys):
    proc = _main(capsys, "sweep", "--altitude-m", "3000:15000:1e-320", "--out", tmp_path / "out")
    _one_line(proc, "sweep", "--altitude-m '3000:15000:1e-320': more than 20000 values")
    assert not (tmp_path / "out").exists()


@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_wrong_typed_point_files_are_recomputed(tmp_path):
    """``"reason": 5`` raised AttributeError on resume; ``"altitude_m": "x"`` reached sweep.csv."""
    out = tmp_path / "out"
    argv = ["sweep", "--altitude-m", "3000:10000:7000", "--speed-kt", "300", "--jobs", "1", "--quiet",
            "--out", out]
    assert _run(*argv).returncode == 0
    first = (out / "sweep.csv").read_bytes()
    files = sorted((out / "points").glob("*.json"))
    for f, (k, v) in zip(files, (("reason", 5), ("altitude_m", "x"))):
        d = json.loads(f.read_text())
        d[k] = v
        f.write_text(json.dumps(d))
    proc = _run(*argv[:-1], out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "sweep.json").read_text())["n_computed"] == 2
    assert (out / "sweep.csv").read_bytes() == first


# --- 8. stale files beside new results; 9. resumable batches -----------------------------------

@pytest.mark.slow
def test_batch_case_rerun_with_fewer_stages_leaves_no_stale_file(tmp_path):
    """A case re-run with input_set = "modes" over an earlier "steps" run kept the old figures and
    histories beside the new summary.json; a case the configuration no longer lists stayed."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "m"\ncondition = "mission"\ninput_set = "steps"\n'
                   '[[case]]\nid = "gone"\ncondition = "seed"\ninput_set = "modes"\n', encoding="utf-8")
    out = tmp_path / "out"
    assert _run("batch", cfg, "--jobs", "1", "--quiet", "--out", out, timeout=600).returncode == 0
    assert (out / "cases" / "m" / "histories").is_dir()
    cfg.write_text('[[case]]\nid = "m"\ncondition = "mission"\ninput_set = "modes"\n', encoding="utf-8")
    assert _run("batch", cfg, "--jobs", "1", "--quiet", "--out", out).returncode == 0
    case = out / "cases" / "m"
    record = json.loads((case / "case.json").read_text())
    assert sorted(_f for _f in _files(case) if (case / _f).is_file()) == sorted(
        record["report_files"] + ["case.json"])
    assert not (case / "histories").exists()
    assert sorted(p.name for p in (out / "cases").iterdir()) == ["m"]


@pytest.mark.slow   # issue 22: the fast suite within 3 min on 2 cores
def test_killed_batch_finishes_by_running_it_again(tmp_path):
    """Batches resume like sweeps: done cases are reused, the table is the uninterrupted one's."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[defaults]\ninput_set = "modes"\n[[case]]\nid = "c"\n'
                   'altitude_m = [3000, 6000, 9000, 12000]\nspeed_kt = 300\n', encoding="utf-8")
    out = tmp_path / "out"
    own_tmp = tmp_path / "tmp"                          # SIGKILL leaves the case in flight's folder
    proc = _start(["batch", cfg, "--jobs", "1", "--quiet", "--out", out], own_tmp)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(out.glob("cases/*/case.json"))) < 2:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("cases/*/case.json")}
    assert 2 <= len(done) < 4 and not (out / "batch.csv").exists()
    again = _run("batch", cfg, "--jobs", "1", "--out", out)
    assert again.returncode == 0, again.stderr
    assert f"computed {4 - len(done)}, reused {len(done)}" in again.stdout
    for case_id, mtime in done.items():
        assert (out / "cases" / case_id / "case.json").stat().st_mtime_ns == mtime
    clean = _run("batch", cfg, "--jobs", "1", "--quiet", "--out", tmp_path / "clean")
    assert clean.returncode == 0
    table = lambda d: pd.read_csv(d / "batch.csv").drop(columns=["wall_time_s"])   # noqa: E731
    pd.testing.assert_frame_equal(table(out), table(tmp_path / "clean"))
    assert not [p.name for p in (out / "cases").iterdir() if p.name.startswith(".")]


# --- 10. temporary folders -----------------------------------------------------------------------

@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_steps_leaves_no_temporary_folder(tmp_path):
    """Every ``steps`` run left an rq4verify-<name>-XXXX folder (about 120 had built up)."""
    tmp_dir = tmp_path / "tmp"
    proc = _run("steps", "--amplitude-deg", "0.1", "--json", env=_env(tmp_dir), timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert _temp_dirs(tmp_dir) == []


def test_library_objects_remove_their_temporary_folders(rq4a):
    import gc

    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.linearize import linearize
    from rq4verify.nonlinear.runner import Simulator
    from rq4verify.nonlinear.trim import trim_in_jsbsim

    cond = FlightCondition.named(rq4a, "mission")
    model = load_model(rq4a)
    root = model.root_dir
    assert root.is_dir() and root.name.startswith("rq4verify-rq4a-")
    model.close()
    assert not root.exists()
    with Simulator(rq4a, cond) as sim:
        root = sim.model.root_dir
        sim.run([], 1.0)
    assert not root.exists()
    dropped = load_model(rq4a).root_dir                 # never closed: the finalizer removes it
    gc.collect()
    assert not dropped.exists()
    before = set(Path(os.environ.get("TMPDIR", "/tmp")).glob("rq4verify-*"))
    linearize(rq4a, cond)
    trim_in_jsbsim(rq4a, cond)
    assert set(Path(os.environ.get("TMPDIR", "/tmp")).glob("rq4verify-*")) == before


# --- 11. late failures, and the nits ------------------------------------------------------------

def test_a_5000_character_aircraft_name_fails_at_load(tmp_path, capsys):
    """It passed validation and failed later as "choose a writable output directory"."""
    f = _data_file(tmp_path, "long.toml", lambda d: d["aircraft"].__setitem__("name", "x" * 5000))
    proc = _main(capsys, "run", "--aircraft", f, "--out", tmp_path / "out")
    _one_line(proc, "run", "field 'aircraft.name'", "is 5000 characters long, more than 120")
    assert not (tmp_path / "out").exists()


def test_an_expanded_id_too_long_for_a_folder_fails_before_any_case_runs(tmp_path, capsys):
    """An expanded id over 255 bytes failed after running the case."""
    cfg = tmp_path / "batch.toml"
    cfg.write_text(f'[[case]]\nid = "{"k" * 100}"\ninput_set = "modes"\naltitude_m = [3000, 6000]\n'
                   f'speed_kt = [300, 320]\n', encoding="utf-8")
    proc = _main(capsys, "batch", cfg, "--out", tmp_path / "out")
    _one_line(proc, "batch", "field 'case[1].id'", "the expanded id is", "more than 120")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o027, 0o640)])
def test_output_files_get_the_umask_mode(tmp_path, umask, mode):
    """Every output file was mode 0600 whatever the umask (mkstemp's mode)."""
    code = (f"import os, sys; os.umask({umask}); from rq4verify.compare.cli import main; "
            f"sys.exit(main(['xml', '--out', {str(tmp_path / 'out')!r}]))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=_env())
    assert proc.returncode == 0, proc.stderr
    modes = {p.stat().st_mode & 0o777 for p in (tmp_path / "out").rglob("*") if p.is_file()}
    assert modes == {mode}


def test_amplitude_below_the_trim_residual_floor_exits_2(tmp_path, capsys):
    """``--amplitude-deg 1e-300`` was accepted (NRMSE 1e298 %)."""
    proc = _main(capsys, "run", "--amplitude-deg", "1e-300", "--out", tmp_path / "out")
    _one_line(proc, "run", "--amplitude-deg 1e-300 must be at least 0.001 deg")
    assert not (tmp_path / "out").exists()


def test_directory_and_fifo_as_the_data_file(tmp_path):
    proc = _run("audit", "--aircraft", tmp_path)
    _one_line(proc, "audit", "is a directory")
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    proc = _run("audit", "--aircraft", fifo, timeout=30)    # opening it would block
    _one_line(proc, "audit", "is not a regular file")


def test_a_byte_order_mark_is_accepted(tmp_path):
    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + dumps(RQ4A_DOC).encode("utf-8"))
    proc = _run("audit", "--aircraft", f)
    assert proc.returncode == 0, proc.stderr


def test_run_at_a_condition_that_does_not_trim_leaves_no_out(tmp_path, capsys):
    out = tmp_path / "a" / "out"
    proc = _main(capsys, "run", "--altitude-m", 15000, "--speed-kt", 150, "--out", out)
    _one_line(proc, "run", "no level trim at 15000 m, 150.0 kt TAS")
    assert _files(tmp_path) == []


def test_a_batch_whose_stages_check_nothing_exits_2(tmp_path, capsys):
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[[case]]\nid = "a"\ncondition = "mission"\nstages = ["audit"]\n', encoding="utf-8")
    proc = _main(capsys, "batch", cfg, "--out", tmp_path / "out")
    _one_line(proc, "batch", "field 'case[1].stages'", "runs no check")


def test_an_internal_error_is_one_line_not_a_traceback_with_exit_1(tmp_path):
    code = ("import sys; import rq4verify.compare.commands.audit as a\n"
            "def boom(args): raise KeyError('injected')\n"
            "a.run = boom\n"
            "from rq4verify.compare.cli import main; sys.exit(main(['audit']))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=_env())
    _one_line(proc, "audit", "internal error: KeyError: 'injected'", "RQ4VERIFY_TRACEBACK=1")
