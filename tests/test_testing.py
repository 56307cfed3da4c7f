"""rq4verify.testing and the pytest plugin: assertions that pass on agreement and name the worst channels."""

import subprocess
import sys
from importlib import resources

import pytest

from rq4verify.aircraft_xml import write_aircraft
from rq4verify.linear.aircraft_data import parse_aircraft
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.testing import (assert_frequency_responses_agree, assert_modes_agree,
                               assert_time_responses_agree, mode_failures)

pytestmark = pytest.mark.jsbsim


@pytest.fixture(scope="module")
def stiffer_xml(tmp_path_factory):
    """A JSBSim root whose XML has C_m_alpha 10 % stronger than the RQ-4A data (a model error)."""
    import tomllib

    doc = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text())
    doc["derivatives"]["longitudinal"]["Cm_alpha"]["value"] *= 1.1
    root = tmp_path_factory.mktemp("stiffer")
    write_aircraft(parse_aircraft(doc, "stiffer"), root)
    return root


def test_modes_agree_on_the_generated_model(rq4a):
    cmp = assert_modes_agree(rq4a, FlightCondition.named(rq4a, "seed"))
    assert mode_failures(cmp) is None and len(cmp.modes) == 8


def test_modes_fail_with_the_worst_modes_first(rq4a, stiffer_xml):
    with pytest.raises(AssertionError) as err:
        assert_modes_agree(rq4a, FlightCondition.named(rq4a, "mission"), jsbsim_root=stiffer_xml)
    lines = str(err.value).splitlines()
    assert lines[0] == "modes differ beyond tolerance"
    assert lines[1].startswith("FAIL: ") and " not judged of 16 mode checks at mission (10000 m" in lines[1]
    assert lines[4].split()[1] == "short_period" and lines[4].endswith("FAIL")   # the stiffness mode
    # issue 22: the worst matrix elements, and the derivative behind each
    causes = lines[lines.index("worst matrix elements (JSBSim/analytic) and the derivative behind each:") + 1:]
    qa = next(c for c in causes if "A[q,alpha]" in c)
    assert "ratio 1.1" in qa and "<- Cm_alpha" in qa and "a +10.0" in qa, qa


def test_a_tighter_rtol_is_applied_to_every_mode(rq4a):
    cmp = assert_modes_agree(rq4a, FlightCondition.named(rq4a, "seed"))
    table = mode_failures(cmp, rtol=1e-12)         # tighter than FGTrim's residual: everything fails
    assert table is not None and sum(line.endswith("FAIL") for line in table.splitlines()) == 8


def test_time_responses_fail_on_a_model_error(rq4a, stiffer_xml):
    with pytest.raises(AssertionError) as err:
        assert_time_responses_agree(rq4a, FlightCondition.named(rq4a, "mission"), jsbsim_root=stiffer_xml)
    text = str(err.value)
    assert text.startswith("time responses differ beyond tolerance (0.1 deg inputs)")
    assert text.splitlines()[1].startswith("FAIL: ") and "checked channels" in text.splitlines()[1]
    assert "elevator" in text.splitlines()[3] and "FAIL" in text      # worst row: an elevator input


def test_time_responses_agree_on_the_generated_model(rq4a):
    checked = assert_time_responses_agree(rq4a, FlightCondition.named(rq4a, "mission"))
    assert {c.model_label for c in checked} == {"altitude-coupled", "lateral"} and len(checked) == 6


def test_jsbsim_root_must_be_a_directory(rq4a, tmp_path):
    with pytest.raises(InputError, match="jsbsim_root .* is not a directory"):
        assert_modes_agree(rq4a, FlightCondition.named(rq4a, "seed"), jsbsim_root=tmp_path / "missing")


@pytest.mark.slow
def test_frequency_responses_agree_and_fail_with_a_table(rq4a):
    cond = FlightCondition.named(rq4a, "mission")
    v = assert_frequency_responses_agree(rq4a, cond, surfaces=("aileron",))
    assert set(v.channels) == {"p/aileron", "r/aileron"}
    with pytest.raises(AssertionError, match=r"(?s)frequency responses differ.*p/aileron.*FAIL"):
        assert_frequency_responses_agree(rq4a, cond, magnitude_db=1e-6, surfaces=("aileron",))


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
def test_plugin_fixtures_read_the_ini_file(tmp_path):
    """The entry-point plugin: rq4_condition from pytest.ini, rq4_simulator trimmed there."""
    (tmp_path / "pytest.ini").write_text("[pytest]\nrq4_condition = seed\n")
    (tmp_path / "test_fixtures.py").write_text(
        "def test_it(rq4_aircraft, rq4_condition, rq4_jsbsim_root, rq4_simulator):\n"
        "    assert rq4_aircraft.name == 'rq4a' and rq4_condition.name == 'seed'\n"
        "    assert rq4_jsbsim_root is None and rq4_simulator.trim.converged\n"
        "    assert abs(rq4_simulator.condition.altitude_m - 3048.0) < 1e-9\n")
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
