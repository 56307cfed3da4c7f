"""The shipped published aircraft against their sources, and JSBSim against them.

Three published aircraft are packaged beside the RQ-4A (README, "Published aircraft"):

* ``navion``: Ryan Navion, Nelson (1998) App. B, sea level, 176 ft/s;
* ``nt33a``: NT-33A, NASA CR-2144 FC1, sea level, M 0.204 (the jet fighter/trainer);
* ``b747`` (FC9, 40,000 ft, M 0.8: the jet transport) and ``b747_fc3`` (FC3, sea level),
  NASA CR-2144 Section IX.

Every comparison with a published number allows half a unit of its last printed digit plus
the *input envelope*: the first-order spread of our value when every derivative of the data
file moves by its own precision (its printed half-unit; :attr:`AircraftData.precision`),
sum_C |dq/dC| h_C. The printed inputs are rounded, so a published value computed from
unrounded ones can sit anywhere inside that envelope; where it mattered, the research notes
of issue 11 found the difference there (e.g. the NT-33A's Dutch-roll zeta, -0.56 % against a
0.08 % printed precision and an 8 % envelope). Mode values are full-model roots
(:func:`rq4verify.build_linear_model`, analytic trim at the condition) unless a test says it
uses the source's own model form, and then it says why.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import control as ct
import numpy as np
import pytest

from rq4verify.linear import load_aircraft
from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT, DataFileError, packaged_aircraft_name
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, trim_point_at
from rq4verify.linear.modes import identify_modes

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import cr2144  # noqa: E402  (tests/cr2144.py: the 747's printed values and their conversion)
from rq4verify.vocabulary import short_names
from golden import text_difference  # noqa: E402  (tests/golden.py: golden files at a stated precision)


# ----------------------------------------------------------------------------------------------
# packaged files and names
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(PACKAGED_AIRCRAFT))
def test_packaged_aircraft_load_by_name(name):
    """``--aircraft NAME`` loads the packaged file: the same data as its path, every number with a source."""
    by_name = load_aircraft(name)
    path = Path(__file__).resolve().parents[2] / "linear" / PACKAGED_AIRCRAFT[name]
    by_path = load_aircraft(path)
    assert by_name.name == name and by_name.source_path == f"{name} (embedded)"
    assert by_name.longitudinal == by_path.longitudinal and by_name.lateral == by_path.lateral
    assert by_name.precision == by_path.precision
    if name != "rq4a":     # the published aircraft: a source on every number, a note where resolved
        text = path.read_text(encoding="utf-8")
        for line in text.splitlines():
            if "{ value =" in line:
                assert 'source = "' in line, line


def test_unknown_aircraft_name_lists_the_packaged_ones(tmp_path):
    with pytest.raises(DataFileError) as exc:
        load_aircraft("f104a")
    assert "f104a" in str(exc.value)
    for name in PACKAGED_AIRCRAFT:
        assert name in str(exc.value)
    assert packaged_aircraft_name(None) == "rq4a"
    assert packaged_aircraft_name("navion.toml") is None        # a path, not a name
    proc = subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", "audit", "--aircraft", "f104a"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "navion, nt33a, b747" in proc.stderr, proc.stderr


def test_a_file_named_like_a_packaged_aircraft_wins(tmp_path, monkeypatch):
    """--aircraft FILE still reads that file, even when its name is a packaged name."""
    text = (Path(__file__).resolve().parents[2] / "linear" / "data" / "navion.toml").read_text()
    (tmp_path / "nt33a").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert load_aircraft("nt33a").name == "navion"


def test_pytest_plugin_takes_a_packaged_name(tmp_path):
    """``rq4_aircraft = navion`` in pytest.ini: no such file beside it, so the packaged Navion."""
    (tmp_path / "pytest.ini").write_text("[pytest]\nrq4_aircraft = navion\nrq4_condition = h500\n")
    (tmp_path / "test_fixtures.py").write_text(
        "def test_it(rq4_aircraft, rq4_condition):\n"
        "    assert rq4_aircraft.name == 'navion' and rq4_condition.name == 'h500'\n")
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("key", sorted(cr2144.DATA_FILES))
def test_cr2144_b747_data_files_are_the_generator_output(key):
    """linear/data/b747*.toml are what tests/cr2144.py writes from the printed tables now
    (regenerate: python tests/cr2144.py --write)."""
    shipped = cr2144.DATA_FILES[key].read_text(encoding="utf-8")
    diff = text_difference(shipped, cr2144.data_file_text(key))   # at golden.GOLDEN_RTOL
    assert diff is None, f"{cr2144.DATA_FILES[key].name} is stale ({diff})"


# ----------------------------------------------------------------------------------------------
# JSBSim: every published aircraft writes, loads cleanly, trims and linearizes at its conditions
# ----------------------------------------------------------------------------------------------
#: (aircraft, condition): the published conditions, and the low ones that must trim.
PUBLISHED_CONDITIONS = [("navion", "sea_level"), ("navion", "h500"), ("nt33a", "sea_level"),
                        ("b747", "cr2144_density"), ("b747", "fc9"), ("b747_fc3", "cr2144_density")]
#: Mode agreement between JSBSim's linearization and the analytic model at the same state, once
#: FGTrim's residual normal acceleration is accounted for (see the test) [-].
JSBSIM_MODE_RTOL = 3e-6


def _residual_corrected_modes(lm, trim):
    """The analytic modes with FGTrim's residual in d(alpha')/dV.

    FGTrim stops at |w'| < 1e-3 ft/s^2, so the trimmed state has a residual normal acceleration
    a_n = -u' sin(alpha) + w' cos(alpha). JSBSim's Jacobian there contains its part of
    alpha' = a_n/V + ..., d(alpha')/dV = -a_n/V^2, which the analytic model (linearized about the
    equilibrium it assumes) omits. For the slow Navion at sea level (a_n = -2.6e-4 m/s^2) that term
    is 1.3e-5 of d(alpha')/dV and moves the phugoid zeta by 9.6e-6.
    """
    a, V = trim.alpha_rad, trim.speed_mps
    a_n = -trim.udot_mps2 * math.sin(a) + trim.wdot_mps2 * math.cos(a)
    lon = lm.longitudinal
    names = short_names(lon.state_labels)
    A = np.array(lon.A, dtype=float)
    A[names.index("alpha"), names.index("V")] -= a_n / V**2
    corrected = ct.ss(A, lon.B, lon.C, lon.D, states=list(lon.state_labels), inputs=list(lon.input_labels),
                      outputs=list(lon.output_labels))
    return identify_modes(corrected, lm.lateral), a_n


@pytest.mark.jsbsim
@pytest.mark.parametrize("name,condition", PUBLISHED_CONDITIONS)
def test_jsbsim_flies_the_published_aircraft(name, condition, tmp_path):
    """Write, load with no warning, trim free of the ground, linearize: modes agree with the analytic model.

    The check of ``rq4-verify linearize`` (every mode within ``[linearization] mode_rtol``) in the
    file's default frame, and every mode within 3e-6 relative once FGTrim's residual is accounted
    for (:func:`_residual_corrected_modes`; without it the largest is the Navion's sea-level phugoid
    zeta, 9.6e-6).
    """
    from rq4verify.compare.linearization import compare_modes, compare_with_jsbsim
    from rq4verify.nonlinear.fdm import LogRecorder, load_model
    from rq4verify.nonlinear.linearize import central_difference
    from rq4verify.nonlinear.trim import trim_fdm

    ac = load_aircraft(name)
    cond = FlightCondition.named(ac, condition)
    model = load_model(ac, tmp_path, debug_level=1)
    rec = LogRecorder()
    rec.records = model.log
    assert len(model.log) > 20 and rec.warnings() == []
    trim = trim_fdm(model, cond)
    fdm = model.fdm
    assert not any(fdm[f"gear/unit[{i}]/WOW"] for i in range(int(fdm["gear/num-units"])))
    assert all(fdm[f"gear/unit[{i}]/compression-ft"] == 0.0 for i in range(int(fdm["gear/num-units"])))
    cmp = compare_with_jsbsim(ac, cond, central_difference(model, trim))
    from rq4verify.compare.verdicts.modes import mode_checks
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    checks = mode_checks(cmp.analytic_modes, cmp.jsbsim_modes, default_tolerances())
    assert all(k.passed for k in checks), [k for k in checks if not k.passed]
    c = FlightCondition.from_isa(cond.altitude_m, cond.speed_kt, density_kg_m3=trim.density_kg_m3,
                                 gravity_mps2=trim.gravity_mps2)
    at = trim_point_at(ac, c, trim.alpha_rad, trim.theta_rad, trim.elevator_rad, trim.thrust_N)
    corrected, a_n = _residual_corrected_modes(build_linear_model(ac, c, trim=at), trim)
    diffs = compare_modes(corrected, cmp.jsbsim_modes)
    worst = max(diffs, key=lambda d: abs(d.rel_diff))
    assert all(abs(d.rel_diff) <= JSBSIM_MODE_RTOL for d in diffs), (
        f"residual a_n = {a_n:.3g} m/s^2; worst {worst.mode} {worst.quantity} {worst.rel_diff:.3g}")
