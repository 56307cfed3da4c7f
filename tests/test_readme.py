"""The examples of the README and of the user guide (docs/user-guide.md) run as they stand: the
Python API scripts and the user-side pytest file."""

import os
import re
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
USER_GUIDE = (ROOT / "docs" / "user-guide.md").read_text(encoding="utf-8")

pytestmark = pytest.mark.jsbsim


def _block(heading: str, lang: str, index: int = 0, page: str = USER_GUIDE) -> str:
    """The ``index``-th ```lang code block of the section ``## heading`` of ``page`` (the user guide)."""
    section = page.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(rf"```{lang}\n(.*?)```", section, flags=re.S)
    return blocks[index]


def _run(argv, cwd, timeout=600):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_python_api_script_runs_and_prints_the_mode_comparison(tmp_path):
    script = tmp_path / "api.py"
    script.write_text(_block("Python API", "python"))
    out = _run([sys.executable, str(script)], tmp_path)
    assert out.returncode == 0, out.stderr
    modes = [ln for ln in out.stdout.splitlines() if " analytic " in ln and " JSBSim " in ln]
    assert len(modes) == 16 and all(ln.endswith("passed True") for ln in modes), out.stdout   # 4-state, 5-state
    nrmse = [ln for ln in out.stdout.splitlines() if "NRMSE" in ln]
    assert [ln.split()[0] for ln in nrmse] == [f"time.elevator_step.{c}.nrmse"
                                               for c in ("u_mps", "alpha_deg", "theta_deg", "q_dps", "h_m")]
    assert all(float(ln.split()[2]) < 1.0 for ln in nrmse), out.stdout      # [%], the 1 % class
    assert (tmp_path / "elevator_step.png").stat().st_size > 10_000


@pytest.mark.slow
def test_readme_python_api_runs_the_main_job(tmp_path):
    """The README's ten lines: the analytic model, then the main job and its report folder."""
    script = tmp_path / "readme_api.py"
    script.write_text(_block("Python API", "python", page=README))
    out = _run([sys.executable, str(script)], tmp_path, timeout=1800)
    assert out.returncode == 0, out.stderr
    wn, labels = out.stdout.splitlines()[0].split(" ", 1)
    assert abs(float(wn) - 4.944) < 5e-4 and "alpha" in labels, out.stdout   # README: 4.944 rad/s
    assert (tmp_path / "results" / "report.html").stat().st_size > 10_000
    assert (tmp_path / "results" / "summary.json").is_file()


def test_readme_pytest_example_is_the_user_guides():
    """The README's five-line test file is the one the user guide runs (below)."""
    assert _block("Checking your own aircraft in pytest", "python", page=README) == \
        _block("Checking your own aircraft in pytest", "python")


def _user_test_file(tmp_path) -> Path:
    p = tmp_path / "test_my_aircraft.py"
    p.write_text(_block("Checking your own aircraft in pytest", "python"))
    return p


def _pytest(tmp_path, *args):
    return _run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args], tmp_path)


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_user_pytest_example_passes_on_the_rq4a(tmp_path):
    """With the plugin installed and no option: the embedded RQ-4A, its JSBSim model generated."""
    _user_test_file(tmp_path)
    out = _pytest(tmp_path, "test_my_aircraft.py")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "1 passed" in out.stdout


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_user_pytest_example_fails_with_the_worst_channels_on_a_model_error(tmp_path):
    """The user's JSBSim XML (generated from the RQ-4A, C_m_alpha -2.701) and their linear data
    (a copy with C_m_alpha -2.971) disagree: the test fails and prints the worst-mode table the
    user guide shows."""
    from rq4verify.aircraft_xml import write_aircraft
    from rq4verify.linear import default_aircraft

    _user_test_file(tmp_path)
    text = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
    edited = text.replace("Cm_alpha = { value = -2.701", "Cm_alpha = { value = -2.971")
    assert edited != text
    (tmp_path / "my_aircraft.toml").write_text(edited, encoding="utf-8")
    write_aircraft(default_aircraft(), tmp_path / "my_jsbsim")
    (tmp_path / "pytest.ini").write_text(_block("Checking your own aircraft in pytest", "ini"))
    out = _pytest(tmp_path, "test_my_aircraft.py")
    assert out.returncode == 1, out.stdout + out.stderr
    assert "modes differ beyond tolerance" in out.stdout
    shown = _block("Checking your own aircraft in pytest", "text")
    got = {" ".join(ln.lstrip("E").split()) for ln in out.stdout.splitlines() if ln.startswith("E ")}
    for line in shown.strip().splitlines():
        assert " ".join(line.lstrip("E").split()) in got, (line, out.stdout)
