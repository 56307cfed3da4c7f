"""Progress bars: weighted by work, on a terminal only, silent when piped, with --quiet or CI."""

from __future__ import annotations

import io
import subprocess
import sys

import pytest

from rq4verify.compare.flying.executor import ExecutorSpec, progress_bar, run_tasks


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _square(x):
    return x * x


def test_bar_advances_by_the_weights_on_a_terminal(monkeypatch):
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    monkeypatch.delenv("CI", raising=False)
    seen = []
    out = run_tasks(_square, [1, 2, 3], ExecutorSpec(), quiet=False, weights=[10, 20, 70],
                    unit="step", desc="records", on_result=lambda i, r: seen.append(i))
    assert out == [1, 4, 9] and seen == [0, 1, 2]
    text = term.getvalue()   # tqdm draws at most every 0.1 s: the total is the sum of the weights
    assert "records" in text and "/100 " in text and "step/s" in text


def test_no_bar_when_quiet_or_ci(monkeypatch):
    monkeypatch.setattr(sys, "stderr", _Terminal())
    monkeypatch.delenv("CI", raising=False)
    assert progress_bar(10, "x", quiet=True) is None
    monkeypatch.setenv("CI", "1")
    assert progress_bar(10, "x", quiet=False) is None


def test_bar_disables_itself_off_a_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())   # not a TTY: piped or redirected
    monkeypatch.delenv("CI", raising=False)
    bar = progress_bar(10, "x", quiet=False)
    assert bar is not None and bar.disable
    bar.update(10)
    bar.close()
    assert sys.stderr.getvalue() == ""


@pytest.mark.parametrize("command", ["run", "steps", "bode", "sweep", "batch"])
def test_every_long_command_has_quiet_and_jobs(command):
    out = subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", command, "--help"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "--quiet" in out.stdout and "--jobs" in out.stdout
