"""compare.tolerances: the one typed reader of compare/data/tolerances.toml."""

import tomllib
from importlib import resources

import pytest

from rq4verify.compare.verdicts.tolerances import ToleranceFileError, Tolerances, default_tolerances
from rq4verify.linear.errors import Rq4VerifyError

RAW = tomllib.loads(resources.files("rq4verify.compare").joinpath("data/tolerances.toml").read_text())


def test_typed_sections_read_the_file():
    tol = Tolerances.load()
    assert tol.trim.angle_deg == RAW["trim"]["angle_deg"]
    assert tol.frequency.magnitude_db == RAW["frequency"]["magnitude_db"]
    assert tol.identification.omega_rel == RAW["modes"]["omega_rel"]
    assert tol.seed_steps.time_abs_s == RAW["seed_tables"]["time_abs_s"]
    assert tol.envelope.amplitudes_deg == tuple(RAW["envelope"]["amplitudes_deg"])
    assert default_tolerances() is default_tolerances()          # read once per process


def test_mode_tolerances_keep_the_file_order():
    """The linearization checks come out in the file's order (summary.json is ordered by it)."""
    rtol = Tolerances.load().linearization.mode_rtol
    assert list(rtol) == [("short_period", "wn_rad_s"), ("short_period", "zeta"), ("phugoid", "wn_rad_s"),
                          ("phugoid", "zeta"), ("dutch_roll", "wn_rad_s"), ("dutch_roll", "zeta"),
                          ("roll", "tau_s"), ("spiral", "tau_s")]
    assert rtol["spiral", "tau_s"] == RAW["linearization"]["mode_rtol"]["spiral"]["tau_s"]


@pytest.mark.parametrize("section, key", [("trim", "thrust_pct"), ("frequency", "coherence_band"),
                                          ("window", "phugoid_periods")])
def test_a_missing_key_is_named(tmp_path, section, key):
    text = resources.files("rq4verify.compare").joinpath("data/tolerances.toml").read_text()
    lines = [ln for ln in text.splitlines()
             if not ln.startswith(f"{key} =")]
    p = tmp_path / "tolerances.toml"
    p.write_text("\n".join(lines))
    with pytest.raises(ToleranceFileError, match=rf"\[{section}\] {key}; add it with its reason") as err:
        Tolerances.load(p)
    assert isinstance(err.value, Rq4VerifyError)     # the CLI turns it into one line, exit 2
