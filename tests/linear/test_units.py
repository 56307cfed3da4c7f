"""The unit factors of rq4verify.linear.units: written out, the same doubles as their definitions."""

import math

import pytest
from scipy import constants

from rq4verify.linear import units


@pytest.mark.parametrize("ours, scipys", [
    (units.MPS_PER_KT, constants.knot),
    (units.G0_MPS2, constants.g),
    (1.0 / units.LBF_PER_N, constants.lbf),
    (units.RAD_PER_DEG, constants.degree),
])
def test_written_out_factors_are_scipys_doubles(ours, scipys):
    assert ours == scipys      # bit for bit: nothing moved when the import went


def test_the_definitions_where_scipy_is_a_digit_off():
    assert units.M_PER_FT == 0.3048 and constants.foot != 0.3048
    assert 1.0 / units.LB_PER_KG == 0.45359237
    assert units.KT_PER_MPS * units.MPS_PER_KT == pytest.approx(1.0, abs=1e-16)
    assert units.DEG_PER_RAD == 180.0 / math.pi


def test_units_imports_no_scipy():
    import subprocess
    import sys
    code = "import sys, rq4verify.linear.units; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
