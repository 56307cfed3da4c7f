"""``rq4-verify xml --out DIR``: a directory that plain JSBSim flies.

The installed ``jsbsim`` console script (the wheel's ``jsbsim.script:main``) is run in
a fresh process on the directory, as the README shows, and must trim and fly the
elevator doublet without a warning; the logged response must be the linear model's
(the project's small-amplitude NRMSE tolerances). The same script is flown through
the Python API with JSBSim's logger recorded, so a WARN record with text that the
console would print unlabeled is caught too.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rq4verify.aircraft_xml.flight import (JSBSIM_DEFAULT_DT_S, doublet_timing, jsbsim_directory_files,
                                           script_path)
from rq4verify.aircraft_xml.writer import PLANET_GM_M3_S2, PLANET_RADIUS_M
from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.compare.constants import DEFAULT_AMPLITUDE_DEG
from rq4verify.compare.time.simulation import linear_response, model_at_trim
from rq4verify.compare.verdicts.tolerances import Tolerances
from rq4verify.linear import units
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.signals import InputSignal
from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS

pytestmark = pytest.mark.jsbsim


def _console_script() -> str:
    """The wheel's console script: beside this interpreter (the venv's bin/), else on PATH."""
    for name in ("jsbsim", "JSBSim"):
        here = Path(sys.executable).with_name(name)
        if here.exists():
            return str(here)
    found = shutil.which("jsbsim") or shutil.which("JSBSim")
    assert found, "the jsbsim package installs a 'jsbsim' console script; it is missing"
    return found


def _fly(root: Path, cwd: Path) -> subprocess.CompletedProcess:
    """The README's command, in a fresh process: jsbsim --root=DIR --script=scripts/rq4a_doublet.xml."""
    return subprocess.run([_console_script(), f"--root={root}", "--script=scripts/rq4a_doublet.xml"],
                          cwd=cwd, capture_output=True, timeout=300)


def _text(b: bytes) -> str:
    # the console's colour codes are followed by a NUL (jsbsim.script.LogConsole)
    return b.decode("utf-8", errors="replace").replace("\0", "")


@pytest.fixture(scope="module")
def fly(tmp_path_factory):
    """planet -> (planet, root, console output, log) after `rq4-verify xml` and the console
    script (each planet flown once per module)."""
    done = {}

    def _flown(planet):
        if planet not in done:
            root = tmp_path_factory.mktemp(f"jsbsim-{planet}") / "rq4a_jsbsim"
            written = subprocess.run([str(Path(sys.executable).with_name("rq4-verify")), "xml", "--out",
                                      str(root), "--planet", planet], capture_output=True, text=True,
                                     timeout=300)
            assert written.returncode == 0, written.stderr
            assert written.stdout.split() == [str(root / "aircraft/rq4a/rq4a.xml"),
                                              str(root / "aircraft/rq4a/mission_init.xml"),
                                              str(root / "scripts/rq4a_doublet.xml")]
            proc = _fly(root, cwd=tmp_path_factory.mktemp("cwd"))
            out = _text(proc.stdout) + _text(proc.stderr)
            assert proc.returncode == 0, out[-3000:]
            done[planet] = planet, root, out, pd.read_csv(root / "rq4a_doublet.csv")
        return done[planet]
    return _flown


@pytest.mark.parametrize("planet", ["flat", "earth"])
def test_console_script_flies_without_warnings(fly, planet):
    planet, root, out, log = fly(planet)
    assert "Trim successful" in out and "Trim Failed" not in out
    for event in ("trim", "doublet up", "doublet down", "doublet end"):
        assert f"{event}" in out
    # JSBSim's complaints: worded variously ("No property by the name ... You should check your
    # configuration file"), printed in red by the console (LogFormat::RED, ESC[31m)
    bad = [line for line in out.splitlines()
           if re.search(r"warn|error|fail|unknown|not found|no property|check your|could not|cannot",
                        line, re.I) or "\x1b[31m" in line]
    assert not bad, bad
    has_planet = "Planet non-rotating-sphere" in out
    assert has_planet == (planet == "flat")
    # the log: every captioned column, to the script's end time, at its rate
    assert list(log.columns) == ["Time", "elevator_cmd_norm", "elevator_rad", "alpha_rad", "theta_rad",
                                 "q_rad_s", "vt_fps", "h_ft", "beta_rad", "phi_rad", "throttle_cmd_norm"]
    script = ET.parse(root / "scripts/rq4a_doublet.xml").getroot()
    end = float(script.find("run").get("end"))
    rate = float(script.find("output").get("rate"))
    assert log["Time"].iloc[-1] == pytest.approx(end, abs=1.0 / rate)
    assert np.allclose(np.diff(log["Time"]), 1.0 / rate, atol=1e-9)


def test_doublet_response_is_the_linear_models(fly, rq4a):
    """On the generated (flat) planet the console script's doublet response is the linear model's
    at JSBSim's trim within the 0.1 deg NRMSE tolerances (alpha, q, theta).

    u and h are not compared: a doublet has no net input and excites the phugoid by 1.4 mm/s
    and 2 cm, the size of the drift that FGTrim's accepted residuals (|u'| 7e-5, |w'| 6.5e-4
    ft/s^2) leave over the minute of flight."""
    _, root, _, log = fly("flat")
    cond = FlightCondition.named(rq4a, "mission")
    t = log["Time"].to_numpy()
    timing = doublet_timing(build_linear_model(rq4a, cond))
    trim_row = log[t < timing.start_s - 1e-9].iloc[-1]            # trimmed, just before the doublet
    assert log["elevator_cmd_norm"][t < timing.start_s - 1e-9].abs().max() == 0.0
    # the generated planet's gravity at the trim altitude (GM = g0 R^2, R = 1000 R_E)
    g = PLANET_GM_M3_S2 / (PLANET_RADIUS_M + trim_row["h_ft"] * units.M_PER_FT) ** 2
    linear = model_at_trim(rq4a, cond, cond.density_kg_m3, g, altitude_coupled=True)
    dt = JSBSIM_DEFAULT_DT_S
    doublet = InputSignal.from_degrees("elevator", "doublet", DEFAULT_AMPLITUDE_DEG, start_s=timing.start_s,
                                       width_s=timing.half_width_s)
    keep = t > 0.0                                   # row 0 is the initial condition before the trim
    tt = np.round(t[keep] / dt) * dt
    # the console script does not run our load_model: it flies JSBSim's default integrators
    # (Euler on the body rates), which see the sampled command as a zero-order hold, one frame
    # late; the reference models exactly that (not the FOH of the validation's AB3 runs)
    lin = linear_response(linear, [doublet], tt, dt, hold=JSBSIM_DEFAULTS.input_hold)
    tol = Tolerances.load()
    nonlinear = {"alpha_deg": np.degrees(log["alpha_rad"] - trim_row["alpha_rad"]),
                 "q_dps": np.degrees(log["q_rad_s"] - trim_row["q_rad_s"]),
                 "theta_deg": np.degrees(log["theta_rad"] - trim_row["theta_rad"])}
    for col, y_nl in nonlinear.items():
        y_lin = lin[col].to_numpy()
        # NRMSE as compare.time.metrics: RMS(y_nl - y_lin) / (max y_lin - min y_lin)
        nrmse = math.sqrt(np.mean((y_nl.to_numpy()[keep] - y_lin) ** 2)) / np.ptp(y_lin)
        assert nrmse <= tol.nrmse("small", col), (col, nrmse)
    # the elevator logged is the trim plus the doublet
    de = log["elevator_rad"].to_numpy()[keep] - trim_row["elevator_rad"]
    assert np.max(de) == pytest.approx(math.radians(DEFAULT_AMPLITUDE_DEG), rel=1e-9)
    assert np.min(de) == pytest.approx(-math.radians(DEFAULT_AMPLITUDE_DEG), rel=1e-9)


def test_script_flown_through_the_api_logs_no_warning_record(rq4a, tmp_path):
    """The same files loaded with FGFDMExec.load_script and JSBSim's logger recorded: no WARN/ERROR text."""
    import jsbsim

    from rq4verify.nonlinear.fdm import recording_log
    root = tmp_path / "d"
    assert main(["xml", "--out", str(root)]) == 0
    with recording_log() as rec:
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(1)
        fdm.set_output_path(str(tmp_path))
        assert fdm.load_script(script_path(rq4a))
        fdm.run_ic()
        while fdm.run():
            pass
    assert rec.warnings() == []
    assert "Trim successful" in rec.text()
    assert fdm.get_sim_time() > doublet_timing(build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))).end_s - 0.1


def test_timing_follows_the_modes(rq4a):
    """Doublet half-width 2.3311/omega_sp (energy peak at omega_sp), start one short-period period,
    end one phugoid period after the doublet, >= 20 log samples per short-period period."""
    for name in ("mission", "seed"):
        model = build_linear_model(rq4a, FlightCondition.named(rq4a, name))
        t = doublet_timing(model)
        w_sp, w_ph = model.modes.short_period.wn_rad_s, model.modes.phugoid.wn_rad_s
        dt = JSBSIM_DEFAULT_DT_S
        assert t.half_width_s == pytest.approx(2.3311 / w_sp, abs=dt)
        # |U(w)| ~ sin^2(w T/2)/w of the doublet peaks at the short period
        w = np.linspace(0.2 * w_sp, 3 * w_sp, 20001)
        spectrum = np.sin(w * t.half_width_s / 2) ** 2 / w
        assert w[np.argmax(spectrum)] == pytest.approx(w_sp, rel=dt / t.half_width_s + 1e-3)
        assert t.start_s == pytest.approx(2 * math.pi / w_sp, abs=dt)
        assert t.end_s - t.start_s - 2 * t.half_width_s == pytest.approx(2 * math.pi / w_ph)
        assert t.output_rate_hz * 2 * math.pi / w_sp >= 20
        assert (1.0 / dt / t.output_rate_hz) == round(1.0 / dt / t.output_rate_hz)   # a divisor of 120 Hz
        for x in (t.start_s, t.half_width_s):
            assert x / dt == pytest.approx(round(x / dt), abs=1e-9)               # whole frames


def test_xml_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "d"
    with pytest.raises(SystemExit) as exc:
        main(["xml", "--out", str(out), "--planet", "mars"])
    assert exc.value.code == EXIT_BAD_INPUT and "invalid choice: 'mars'" in capsys.readouterr().err
    for argv, said in ((["--amplitude-deg", "0"], "--amplitude-deg"),
                       (["--amplitude-deg", "11"], "--amplitude-deg"),
                       (["--altitude-m", "15000", "--speed-kt", "200"], "no level trim")):
        assert main(["xml", "--out", str(out), *argv]) == EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert said in err and err.count("\n") == 1, err
    assert not out.exists()


def test_doublet_must_fit_the_elevator_range(rq4a):
    """From the mission trim (elevator -7.08 deg of +/-20) a 13 deg doublet would saturate."""
    cond = FlightCondition.named(rq4a, "mission")
    jsbsim_directory_files(rq4a, cond, 12.9)
    with pytest.raises(InputError, match="does not fit"):
        jsbsim_directory_files(rq4a, cond, 13.0)
