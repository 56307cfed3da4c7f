"""Signals (issue 23, findings 5, 6, 13d): SIGTERM in a finalizer, during the final renames, with
128 jobs, at 100 random moments of a run, and kill -9 at 20 moments then a re-run (the long ones
are ``slow``)."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from test_faults import CLI, _env, _one_line, linux_only
from hardening_cases import _snapshot, _temporaries, _whole


# --- findings 5, 6, 13d: signals ----------------------------------------------------------------

#: Runs ``audit`` with a weakref finalizer that receives the SIGTERM (the handler runs inside the
#: finalizer), then 3 s of the command's own work without a safe point.
_SIGTERM_IN_FINALIZER = textwrap.dedent("""
    import os, signal, sys, time, weakref
    import rq4verify.compare.commands.audit as audit
    from rq4verify.compare.cli import main
    real = audit.run

    class Held:
        pass

    def finalizer():
        print("signal at", time.time(), flush=True)
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(100000):   # Python code: the signal's handler runs in here
            pass

    def run(args):
        held = Held()
        weakref.finalize(held, finalizer)
        del held                  # the finalizer runs now
        t0 = time.monotonic()
        while time.monotonic() - t0 < 3.0:
            sum(range(1000))      # the command goes on
        print("the command went on", flush=True)
        return real(args)
    audit.run = run
    sys.exit(main(["audit"]))
""")


@linux_only
def test_f05_a_sigterm_inside_a_finalizer_still_ends_the_command_with_143():
    """1 of 57 random SIGTERMs of `run`: a traceback ending `Terminated: 15`, the run went on 5.6 s
    and exited 0: the signal landed inside a weakref finalizer, where Python ignores an exception
    raised by the handler (and the handler had set SIGTERM to SIG_IGN)."""
    proc = subprocess.run([sys.executable, "-c", _SIGTERM_IN_FINALIZER], capture_output=True, text=True,
                          timeout=60, env=_env())
    ended = time.time()
    _one_line(proc, "audit", "terminated (SIGTERM)", code=143)
    assert "the command went on" not in proc.stdout and "Traceback" not in proc.stderr
    signalled = float(proc.stdout.split("signal at ")[1].split()[0])
    assert ended - signalled < 3.0              # it did not wait for the command's 3 s


_SIGTERM_DURING_THE_RENAMES = textwrap.dedent("""
    import os, signal, sys
    from rq4verify import _shutdown
    from rq4verify._io import OutputSet
    out = sys.argv[1]
    with OutputSet(out) as files:
        for i in range(5):
            files.write_text(f"f{i}.txt", "old")
    real, calls = os.replace, []

    def replace(src, dst):
        real(src, dst)
        calls.append(dst)
        if len(calls) == 2:       # in the middle of the commit's renames
            os.kill(os.getpid(), signal.SIGTERM)
    os.replace = replace
    try:
        with _shutdown.terminating_signals():
            with OutputSet(out) as files:
                for i in range(5):
                    files.write_text(f"f{i}.txt", "new")
            getattr(_shutdown, "check_interrupt", lambda: None)()
    except _shutdown.Terminated as exc:
        print("terminated after", len(calls), "renames", flush=True)
        sys.exit(exc.exit_code)
""")


@linux_only
def test_f06_a_sigterm_during_the_final_renames_leaves_the_whole_new_set(tmp_path):
    """SIGTERM during the final renames (the commit runs inside __exit__) left old and new files
    side by side, plus temporaries, while the CLI said "nothing half-written"."""
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", _SIGTERM_DURING_THE_RENAMES, str(out)], capture_output=True,
                          text=True, timeout=60, env=_env())
    assert proc.returncode == 143, proc.stderr
    files = {p.name: p.read_text() for p in out.iterdir() if p.name.startswith("f")}
    assert files == {f"f{i}.txt": "new" for i in range(5)}      # all renamed, then terminated
    assert not [p for p in out.rglob("*") if p.name.startswith(".rq4verify-tmp-") or p.suffix == ".tmp"]


def test_stopped_workers_leave_no_call_queue_for_the_exit_to_wait_on():
    """1 of 11 random SIGTERMs of `run` hung at exit: multiprocessing's exit handler joined the call
    queue's feeder thread, blocked writing tasks for workers already gone. stop_workers cancelled that
    join on pool._call_queue -- after shutdown(), which sets it to None: it never did."""
    import concurrent.futures as cf
    import multiprocessing

    from rq4verify.compare.flying.executor import stop_workers

    pool = cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork"))
    assert pool.submit(abs, -1).result() == 1
    call_queue = pool._call_queue
    stop_workers(pool, grace_s=5.0)
    assert call_queue._joincancelled


def _children(pid: int) -> list[int]:
    from test_faults import _children as children
    return children(pid)


@linux_only
@pytest.mark.slow
def test_f13d_sigterm_with_128_jobs_ends_without_the_grace_kill_and_leaves_no_temporary(tmp_path):
    """SIGTERM of a sweep with --jobs 128 took 5.5 s (the workers sat out the stop's 5 s grace)
    and left a 0-byte temporary file."""
    from rq4verify.compare.flying.executor import WORKER_GRACE_S

    out, tmp_dir = tmp_path / "out", tmp_path / "tmp"
    for delay_s in (0.0, 2.0):                  # while the workers start, and once all run
        proc = subprocess.Popen(CLI + ["sweep", "--altitude-m", "3000:15000:500", "--speed-kt", "200:400:10",
                                       "--jobs", "128", "--quiet", "--out", str(out)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(tmp_dir))
        deadline = time.monotonic() + 120
        while not _children(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(delay_s)
        kids = _children(proc.pid)
        t0 = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        waited_s = time.monotonic() - t0
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 143, err
        assert waited_s < WORKER_GRACE_S, f"{waited_s:.2f} s with {len(kids)} workers"
        from test_faults import _wait_gone
        assert _wait_gone(kids) == []
        assert not [p for p in out.rglob("*") if p.is_file() and (p.stat().st_size == 0 or
                                                                  p.name.startswith(".rq4verify-tmp-"))]
        assert not list(tmp_dir.iterdir())


def _caught_sigterm(pid: int) -> bool:
    """Whether process ``pid`` has a handler for SIGTERM (its /proc status SigCgt mask)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) & (1 << (signal.SIGTERM - 1)))
    except OSError:
        pass
    return False


#: Random SIGTERMs of `run` (issue 23's "Done when"): how many, the seed of their moments.
SIGTERM_SAMPLES, SIGTERM_SEED = 100, 23


@linux_only
@pytest.mark.slow
def test_100_random_sigterms_of_run_all_exit_143_within_1_s_with_the_previous_results_intact(tmp_path):
    """The moments are random fractions (fixed seed) of the command's life, counted from the moment
    its handler is in place (/proc SigCgt; before that, in the interpreter's first ~0.2 s, the
    default action ends it, with nothing written) to 95 % of the shortest uninterrupted run seen (a
    run that ends before its signal, the machine being quicker than before, sets a shorter one and
    the moment is drawn again). After each: exit 143 within 1 s, one line, no temporary file or
    folder, and --out holds the previous results byte for byte -- or, when the signal came after
    the commit, a whole new set."""
    import random

    out, tmp_dir = tmp_path / "out", tmp_path / "tmp"
    t0 = time.monotonic()
    first = subprocess.run(CLI + ["run", "--quiet", "--out", str(out)], capture_output=True, text=True,
                           timeout=900, env=_env(tmp_dir))
    run_s = time.monotonic() - t0
    assert first.returncode == 0, first.stderr[-2000:]
    before = _snapshot(out)
    rng = random.Random(SIGTERM_SEED)
    exits_s, after_commit, redrawn = [], 0, 0
    for k in range(SIGTERM_SAMPLES):
        fraction = rng.random()
        while True:
            at_s = 0.95 * fraction * run_s
            proc = subprocess.Popen(CLI + ["run", "--quiet", "--out", str(out)], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True, env=_env(tmp_dir))
            while not _caught_sigterm(proc.pid) and proc.poll() is None:
                time.sleep(0.001)
            t_handler = time.monotonic()
            time.sleep(at_s)
            if proc.poll() is None:
                t_signal = time.monotonic()
                # Popen.send_signal polls first and sends nothing to a process that has ended (its
                # returncode is then set at once): one that ended between the poll above and this
                # call ended first too
                proc.send_signal(signal.SIGTERM)
                if proc.returncode is None:
                    proc.wait(timeout=60)
                    break
            else:
                proc.communicate()
            # it ended first: a quicker run than the shortest seen, its results whole
            assert proc.returncode == 0 and _whole(out), proc.communicate()[1][-2000:]
            run_s, redrawn = min(run_s, time.monotonic() - t_handler), redrawn + 1
            before = _snapshot(out)             # its results are the previous ones now
        exits_s.append(time.monotonic() - t_signal)
        _, err = proc.communicate(timeout=60)
        where = f"signal {k} at {at_s:.2f} s of {run_s:.1f} s"
        _one_line(subprocess.CompletedProcess(proc.args, proc.returncode, "", err), "run",
                  "terminated (SIGTERM); nothing half-written is left", code=143)
        assert exits_s[-1] < 1.0, f"{where}: exit after {exits_s[-1]:.3f} s"
        assert _temporaries(out) == [] and list(tmp_dir.iterdir()) == [], where
        now = _snapshot(out)
        if now != before:                       # the signal came after the commit: a whole new set
            assert _whole(out), where
            after_commit += 1
            before = now
    print(f"\n{SIGTERM_SAMPLES} SIGTERMs over a run of {run_s:.1f} s (shortest seen; {redrawn} moments drawn "
          f"again): exit after {min(exits_s):.3f} .. {max(exits_s):.3f} s (median "
          f"{sorted(exits_s)[len(exits_s) // 2]:.3f} s); {after_commit} after the commit")


#: kill -9 moments per command (issue 23's "Done when": 20 moments of run, sweep and batch).
KILL_MOMENTS = 20


@linux_only
@pytest.mark.slow
@pytest.mark.parametrize("command", ["run", "sweep", "batch"])
def test_kill_9_at_20_moments_then_a_rerun_leaves_no_temporary_file(tmp_path, command):
    """kill -9 while outputs are staged left hidden .NAME.XXXX.tmp files forever (up to 42 files,
    8 MB, in run, sweep (report) and batch folders; reruns never removed them). Each command is
    killed at 20 moments spread over an uninterrupted run's duration; after each kill it runs
    again to the end, which must leave no temporary file in --out and every file its manifest
    lists."""
    out = tmp_path / "out"
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[defaults]\ninput_set = "modes"\n[[case]]\nid = "c"\naltitude_m = [3000, 9000]\n'
                   'speed_kt = [260, 320]\n', encoding="utf-8")
    argv = {"run": ["run"], "sweep": ["sweep", "--altitude-m", "3000:12000:3000", "--speed-kt", "250:350:50"],
            "batch": ["batch", str(cfg)]}[command] + ["--quiet", "--out", str(out)]
    tmp_dir = tmp_path / "tmp"                  # kill -9 leaves the killed process's temporary folder
    t0 = time.monotonic()
    assert subprocess.run(CLI + argv, capture_output=True, timeout=900, env=_env(tmp_dir)).returncode == 0
    run_s = time.monotonic() - t0
    left_by_kills = 0
    for k in range(KILL_MOMENTS):
        # half the moments over the whole run, half over its last third (where the reports stage)
        half = KILL_MOMENTS // 2
        at_s = (run_s * (k + 0.5) / half if k < half else run_s * (2 / 3 + (k - half + 0.5) / (3 * half)))
        if command == "sweep":                  # its points are reused: make it compute again
            for p in (out / "points").glob("*.json"):
                p.unlink()
        proc = subprocess.Popen(CLI + argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                env=_env(tmp_dir))
        time.sleep(at_s)
        proc.kill()
        proc.wait(timeout=60)
        left_by_kills += bool(_temporaries(out))
        again = subprocess.run(CLI + argv, capture_output=True, text=True, timeout=900, env=_env(tmp_dir))
        assert again.returncode == 0, again.stderr[-2000:]
        assert _temporaries(out) == [], f"kill {k} at {at_s:.2f} s: {_temporaries(out)}"
        assert _whole(out, only=command == "run")
    # how many kills caught a command staging its files (a report's window is short: 1 of 20 for run
    # and sweep in a measured run); the clean-up itself is also tested head-on by test_f07
    print(f"\n{command}: {KILL_MOMENTS} kills over {run_s:.1f} s, {left_by_kills} left temporaries that the "
          f"rerun removed")
