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


# --------------------------------------------------------------------------- injected tolerances

def test_a_partial_file_is_merged_over_the_packaged_one(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text("[frequency]\nmagnitude_db = 0.3\n\n[nrmse.small]\nq_dps = 0.02\n")
    tol = Tolerances.load_overrides(p)
    base = default_tolerances()
    assert tol.frequency.magnitude_db == 0.3 and tol.nrmse("small", "q_dps") == 0.02
    assert tol.frequency.phase_deg == base.frequency.phase_deg          # everything else as packaged
    assert tol.trim == base.trim and tol.sas == base.sas
    prov = tol.provenance()
    assert prov["source"] == f"{p} over compare/data/tolerances.toml"
    assert prov["overrides"] == {"frequency.magnitude_db": 0.3, "nrmse.small.q_dps": 0.02}
    assert len(prov["file_sha256"]) == 64 and prov["sha256"] != base.sha256
    assert base.provenance() == {"source": "compare/data/tolerances.toml", "file_sha256": base.file_sha256,
                                 "sha256": base.sha256, "overrides": {}}


@pytest.mark.parametrize("text, field", [
    ("[frequency]\nmagnitud_db = 0.3\n", "frequency.magnitud_db"),          # misspelt key
    ("[peak]\nvalue_rel = 0.01\n", "peak.value_rel"),                       # a table nothing reads
    ("magnitude_db = 0.3\n", "magnitude_db"),                               # outside its table
    ("[frequency]\nmagnitude_db = -1\n", "frequency.magnitude_db"),         # not positive
    ("[frequency]\nmagnitude_db = \"0.3\"\n", "frequency.magnitude_db"),    # not a number
    ("[linearization]\nmode_rtol = 0.01\n", "linearization.mode_rtol"),     # a table, not a value
    ("[envelope]\namplitudes_deg = []\n", "envelope.amplitudes_deg"),
])
def test_a_bad_override_names_the_key_and_the_file(tmp_path, text, field):
    p = tmp_path / "mine.toml"
    p.write_text(text)
    with pytest.raises(ToleranceFileError, match=rf"{p}: field '{field}'") as err:
        Tolerances.load_overrides(p)
    assert isinstance(err.value, Rq4VerifyError)


def test_a_whole_file_with_an_unknown_key_is_refused(tmp_path):
    text = resources.files("rq4verify.compare").joinpath("data/tolerances.toml").read_text()
    p = tmp_path / "whole.toml"
    p.write_text(text + "\n[steady]\nvalue_rel = 0.02\n")
    with pytest.raises(ToleranceFileError, match="field 'steady.value_rel'"):
        Tolerances.load(p)


def test_moved_acceptance_numbers_are_in_the_file():
    """The numbers that lived in code (issue 24) are read from the file, with their reasons."""
    tol = Tolerances.load()
    assert tol.sas.nrmse_per_speed_excursion == 2.0 and tol.sas.speed_excursion_share == 1.0 / 3.0
    assert tol.frequency.fit_cancellation_rel == 0.05 and tol.sas.xml_readback_rel == 1e-12
    assert tol.envelope.max_amplitude_deg == 10.0
    assert "peak" not in RAW and "steady" not in RAW          # read by nothing: removed
    text = resources.files("rq4verify.compare").joinpath("data/tolerances.toml").read_text()
    for key in ("nrmse_per_speed_excursion", "speed_excursion_share", "fit_cancellation_rel", "xml_readback_rel"):
        i = text.index(f"\n{key} =")
        assert text[:i].rstrip().splitlines()[-1].startswith("#"), f"{key} has no reason above it"


def test_freqresp_freezes_no_tolerance_at_import():
    import rq4verify.compare.frequency.freqresp as fr
    assert not hasattr(fr, "COHERENCE_MIN") and not hasattr(fr, "COHERENCE_BAND")


def test_no_default_tolerances_below_the_job_entry_points():
    """default_tolerances() is called only where a job (or the command line, the testing helpers,
    the plugin) starts: every other function takes the tolerances it is given."""
    import ast
    import pathlib

    import import_graph as g
    allowed = {"rq4verify.compare.verdicts.tolerances", "rq4verify.compare.commands._common",
               "rq4verify.compare.commands.bode", "rq4verify.compare.commands.run", "rq4verify.compare.commands.xml",
               "rq4verify.compare.report.sweep_plots", "rq4verify.testing", "rq4verify.pytest_plugin"}
    entry = {"run_validation", "run_sas", "run_sweep", "run_batch", "run_fleet", "run_uncertainty", "fly_steps", "validate",
             "identify_modes_nonlinear", "seed_checks", "seed_step_info", "load_batch_config", "compute_point", "compute_jsbsim_draw",
             "run_jsbsim_validation"}
    for name, path in g.modules().items():
        if not name.startswith("rq4verify.compare") or name in allowed:
            continue
        tree = ast.parse(pathlib.Path(path).read_text(encoding="utf-8"))
        for fn in ast.walk(tree):
            if isinstance(fn, ast.FunctionDef):
                calls = [c for c in ast.walk(fn) if isinstance(c, ast.Call)
                         and getattr(c.func, "id", None) == "default_tolerances"]
                assert not calls or fn.name in entry, f"{name}.{fn.name} reads the default tolerances"
