"""``rq4-verify bode --aircraft jsbsim:NAME`` (compare/runs/jsbsim_bode.py): frequency sweeps through a
JSBSim model's own commands, estimated per measured surface.

Reference tests:

* the measured-input path on the JSBSim model this project writes from the RQ-4A's data file gives
  the data-file job's errors (its pure-gain FCS: the measured surface is the command one frame
  late, which is the frame the command-driven reference carries);
* the 737's yaw damper: the rudder it moves in an aileron sweep is taken out with the linear plant's
  response to it, and what is left agrees with the bare airframe (measured 0.006 dB, 0.03 deg; with
  the damper's share left in, 1.26 dB and 14.4 deg);
* :func:`plant_estimate` and :func:`held_fit` on synthetic data.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import control as ct

from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.compare.frequency.bodefit import held_fit
from rq4verify.compare.frequency.freqresp import FrequencyResponseEstimate
from rq4verify.compare.frequency.validation import plant_estimate
from rq4verify.linear import load_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model

RQ4A = load_aircraft("rq4a")
LM = build_linear_model(RQ4A, FlightCondition.named(RQ4A, "mission"))


def _response(output, surface, w):
    return np.asarray(ct.frequency_response(LM.transfer_function(output, surface), w).complex).reshape(-1)


def _estimate(response, w, output="p", surface="aileron"):
    return FrequencyResponseEstimate(output=output, input=surface, omega_rad_s=w, response=response,
                                     coherence=np.ones(w.size), random_error=np.zeros(w.size), n_averages=3,
                                     method="multisine", coherence_min=0.6)


def test_plant_estimate_takes_out_the_share_of_the_surface_the_fcs_moves():
    """y/u_a = G_a + G_r H_r for a rudder moved by H_r per aileron: the plant estimate is G_a."""
    w = np.logspace(-1.5, 1.2, 40)
    h_r = 0.3 * np.exp(-1j * w * 0.2) / (1 + 1j * w / 2.0)          # a lagged interconnect
    measured = _estimate(_response("p", "aileron", w) + _response("p", "rudder", w) * h_r, w)
    rudder = _estimate(h_r, w, output="rudder")
    est, shares = plant_estimate(measured, {"rudder": rudder}, LM, "p")
    np.testing.assert_allclose(est.response, _response("p", "aileron", w), rtol=1e-9)
    assert shares == {"rudder": pytest.approx(np.max(np.abs(h_r)))}
    same, none = plant_estimate(measured, {}, LM, "p")
    assert same is measured and none == {}


def test_a_held_fit_is_the_linear_model_with_every_factor_held():
    tf = LM.factored("p", "aileron")
    fit = held_fit(tf, "p/aileron: only 0 coherent points to fit")
    assert all(f.fixed and "coherent points" in f.why for f in fit.factors)
    assert fit.n_points == 0 and fit.band_rad_s is None and np.isnan(fit.cost)
    w = np.logspace(-1, 1, 7)
    ref = np.asarray(ct.frequency_response(LM.transfer_function("p", "aileron", units="report"), w).complex).reshape(-1)
    np.testing.assert_allclose(fit.frequency_response(w), ref, rtol=1e-9)


def test_bode_on_an_unknown_jsbsim_model_names_the_closest(capsys):
    pytest.importorskip("rq4verify.nonlinear.jsbsim_model")
    assert main(["bode", "--aircraft", "jsbsim:7377"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "737" in err and "Traceback" not in err


@pytest.mark.slow
@pytest.mark.jsbsim
def test_measured_inputs_reproduce_the_data_file_job_on_the_generated_model(tmp_path):
    """The RQ-4A's generated JSBSim model flown as a JSBSim model: the same errors per channel as the
    data-file job (measured: within 0.001 dB and 0.01 deg; u/elevator 0.0858 dB, 0.817 deg both),
    no surface moved by another, every check passed."""
    pytest.importorskip("rq4verify.nonlinear.jsbsim_model")
    from rq4verify.aircraft_xml import write_aircraft
    from rq4verify.compare.runs.bode import validate
    from rq4verify.compare.runs.jsbsim_bode import jsbsim_bode
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    from rq4verify.nonlinear.jsbsim_model import resolve_model

    cond = FlightCondition.named(RQ4A, "mission")
    tol = default_tolerances()
    data_file = validate(RQ4A, cond, tolerances=tol)
    write_aircraft(RQ4A, tmp_path)
    res = jsbsim_bode(resolve_model(f"jsbsim:{RQ4A.name}", tmp_path), cond, tolerances=tol)
    assert all(c.status == "passed" for c in res.checks) and len(res.checks) == len(data_file.checks)
    for name, ch in res.validation.channels.items():
        ref = data_file.channels[name]
        assert ch.input_delay_s == 0.0 and ch.co_inputs == {}
        assert ch.max_mag_error_db == pytest.approx(ref.max_mag_error_db, abs=0.01)
        assert ch.max_phase_error_deg == pytest.approx(ref.max_phase_error_deg, abs=0.05)
    assert res.feedback["loops"] == {}


@pytest.mark.slow
@pytest.mark.jsbsim
def test_bode_on_the_737_takes_its_yaw_damper_out_of_the_aileron_channels(tmp_path, capsys):
    pytest.importorskip("rq4verify.nonlinear.jsbsim_model")
    out = tmp_path / "out"
    assert main(["bode", "--aircraft", "jsbsim:737", "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    meta = d["meta"]
    assert meta["jsbsim"]["aircraft"] == "jsbsim:737"
    assert meta["jsbsim"]["feedback"]["loops"]["rudder"]["r"] == pytest.approx(-0.35, rel=1e-6)
    statuses = [c["status"] for c in meta["checks"]]
    assert len(statuses) >= 30 and set(statuses) == {"passed"}          # measured: 39 of 39
    for ch in ("p/aileron", "r/aileron"):
        assert d[ch]["co_inputs"]["rudder"] > 0.1                       # the damper moved the rudder
        assert d[ch]["max_mag_error_db"] < 0.05 and d[ch]["max_phase_error_deg"] < 0.3
        assert d[ch]["reference_input_delay_s"] == 0.0
        dr = d[ch]["fitted_modes"]["dutch_roll"]                         # the bare airframe's
        assert dr["fitted"]["wn_rad_s"] == pytest.approx(dr["linear"]["wn_rad_s"], rel=0.005)
        assert dr["fitted"]["zeta"] == pytest.approx(dr["linear"]["zeta"], abs=0.005)
    assert (out / "bode.json").is_file() and (out / "p_aileron.csv").is_file()


@pytest.mark.slow
@pytest.mark.jsbsim
def test_a_record_that_diverges_keeps_its_band_not_judged(capsys):
    """The f16 at 9000 m, 364.9 kt (the fleet's cruise point): the 4309 s low-band elevator record
    leaves the atmosphere (its fly-by-wire holds no altitude); the other records are estimated and
    that band's channels keep a not-judged check each, with the reason (never passed by leaving it
    out)."""
    pytest.importorskip("rq4verify.nonlinear.jsbsim_model")
    assert main(["bode", "--aircraft", "jsbsim:f16", "--altitude-m", "9000", "--speed-kt", "364.9",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    nj = {c["name"]: c["not_judged"] for c in d["meta"]["checks"] if c["status"] == "not_judged"}
    for out in ("u", "alpha", "theta", "q"):
        assert "record was not estimated: the run diverged" in nj[f"bode.{out}_elevator.record_0"]
    assert any("not estimated" in n for n in d["meta"]["jsbsim"]["notes"])
    assert d["p/aileron"]["band_rad_s"] is not None                     # the lateral records flew
