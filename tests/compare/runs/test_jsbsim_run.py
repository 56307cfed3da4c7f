"""``rq4-verify run --aircraft jsbsim:NAME`` (compare/runs/jsbsim_run.py): a fleet model's whole job
(slow) and the bad input it refuses."""

from __future__ import annotations

import json

import pytest

from rq4verify.compare.cli import EXIT_BAD_INPUT, main

pytestmark = pytest.mark.jsbsim
pytest.importorskip("rq4verify.nonlinear.jsbsim_model")


@pytest.mark.slow
def test_737_run_end_to_end(tmp_path, capsys):
    """The 737 at its cruise_init file: trim, extraction, FGLinearization, the designed steps
    through its commands against the bare airframe driven by the measured surfaces (its yaw
    damper left in), the linearity envelope; every check passes (measured: 23 of 23)."""
    out = tmp_path / "out"
    assert main(["run", "--aircraft", "jsbsim:737", "--out", str(out)]) == 0
    assert "PASS: 23 passed, 0 failed, 0 not judged of 23 checks" in capsys.readouterr().out
    d = json.loads((out / "summary.json").read_text())
    assert d["feedback"]["mode"].startswith("left in")
    assert d["feedback"]["loops"]["rudder"]["r"] == pytest.approx(-0.35, rel=1e-6)   # the yaw damper
    names = [c["name"] for c in d["checks"]]
    for surface, channels in (("elevator", ("u_mps", "alpha_deg", "theta_deg", "q_dps", "h_m")),
                              ("aileron", ("beta_deg", "p_dps", "r_dps", "phi_deg", "psi_deg")),
                              ("rudder", ("beta_deg", "p_dps", "r_dps", "phi_deg", "psi_deg"))):
        for ch in channels:
            assert f"time.{surface}_step.{ch}.nrmse" in names
    # the rudder the plant saw is the measured one (command less the damper's 0.35 r): its history
    # differs from the commanded step, and the comparison is driven by it
    rud = next(c for c in d["comparisons"] if c["surface"] == "rudder")
    assert "measured surfaces" in rud["label"] and rud["input_delay_steps"] == 0
    env = {(e["surface"], e["channel"]): e for e in d["linearity_envelope"]}
    assert len(env) == 15
    for e in env.values():
        lim1, lim3 = e["limits_deg"]["1%"], e["limits_deg"]["3%"]
        assert lim1 is None or lim3 is None or lim1 <= lim3        # the 3 % class holds at least as far
        assert e["tolerances"] == {"1%": 0.01, "3%": 0.03}
    assert env[("aileron", "p_dps")]["limits_deg"]["1%"] >= 0.3
    assert (out / "report.html").is_file() and "Linearity envelope" in (out / "report.md").read_text()


def test_run_on_a_model_whose_controls_cannot_be_driven_names_the_property(undrivable_root, capsys):
    """The generated RQ-4A without its pitch channel: exit 2 naming the pitch-trim command,
    nothing written."""
    out = undrivable_root / "out"
    code = main(["run", "--aircraft", "jsbsim:rq4a", "--jsbsim-root", str(undrivable_root), "--altitude-m", "10000",
                 "--speed-kt", "320", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert "'fcs/pitch-trim-cmd-norm'" in err and "Traceback" not in err
    assert not out.exists()


def test_run_refuses_the_sas_stage_on_a_jsbsim_model(capsys):
    assert main(["run", "--aircraft", "jsbsim:737", "--sas"]) == EXIT_BAD_INPUT
    assert "does not take --sas" in capsys.readouterr().err
