"""The user's layout: linear/ and aircraft_xml/ never import JSBSim; only nonlinear/ talks to it."""

import subprocess
import sys

import pytest

PURE = ["linear", "linear.aircraft_data", "linear.aero", "linear.model", "linear.modes",
        "linear.transfer", "linear.responses", "linear.frequency", "linear.units",
        "linear.conventions", "linear.flight_condition", "aircraft_xml", "aircraft_xml.writer"]


@pytest.mark.parametrize("module", PURE)
def test_module_does_not_import_jsbsim(module):
    code = (f"import sys, importlib; importlib.import_module({module!r}); "
            f"print('jsbsim' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False", f"{module} pulls in jsbsim"


def test_linear_model_and_xml_work_without_jsbsim(tmp_path):
    """With jsbsim made unimportable, the linear side and the XML writer still run."""
    code = ("import sys; sys.modules['jsbsim'] = None\n"
            "from linear import default_aircraft\n"
            "from linear.flight_condition import FlightCondition\n"
            "from linear.model import build_linear_model\n"
            "from aircraft_xml import write_aircraft\n"
            "a = default_aircraft()\n"
            "m = build_linear_model(a, FlightCondition.named(a, 'seed')).modes\n"
            f"write_aircraft(a, {str(tmp_path)!r})\n"
            "print(round(m.short_period.wn_rad_s, 3))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "7.394"
