"""Frequency-domain validation: JSBSim's multisine sweeps against the linear model (``slow``,
about 25 s per condition, shared by module fixtures), the fitted modes, the integration error
and the records' steps; the estimates themselves: tests/compare/frequency/test_frequency_estimates.py.
"""

import json
import math
from functools import partial

import control as ct
import numpy as np
import pytest

from rq4verify.compare.frequency import excitation as ex
from rq4verify.compare.frequency import freqresp as fr
from rq4verify.compare.frequency.bodefit import fit_transfer_function as _fit
from rq4verify.compare.verdicts.frequency import band_rules
from rq4verify.compare.verdicts.tolerances import default_tolerances
from rq4verify.linear.flight_condition import FlightCondition

TOL = default_tolerances()
CM = TOL.frequency.coherence_min   # lines below it are marked
#: The fit with the packaged cancellation rule (``[frequency] fit_cancellation_rel``).
fit_transfer_function = partial(_fit, cancellation_rel=TOL.frequency.fit_cancellation_rel)

# Acceptance tolerances (issue #5); never loosened silently.
MAG_TOL_DB = 0.5
PHASE_TOL_DEG = 3.0
WN_TOL = 0.02          # relative, short period and Dutch roll
ZETA_TOL = 0.02        # absolute
ROLL_TAU_TOL = 0.03    # relative


# --------------------------------------------------------------------------- JSBSim sweeps
@pytest.fixture(scope="module")
def mission_validation(rq4a):
    from rq4verify.compare.runs.bode import validate
    return validate(rq4a, FlightCondition.named(rq4a, "mission"))


@pytest.fixture(scope="module")
def seed_validation(rq4a):
    from rq4verify.compare.runs.bode import validate
    return validate(rq4a, FlightCondition.named(rq4a, "seed"))


def _table(validation):
    rows = [f"{'channel':<16}{'band [rad/s]':<20}{'|dmag| dB':>10}{'|dphase| deg':>13}"]
    for n, ch in validation.channels.items():
        b = ch.band_rad_s or [float("nan")] * 2
        rows.append(f"{n:<16}{b[0]:8.3g}-{b[1]:<11.3g}{ch.max_mag_error_db:10.3f}"
                    f"{ch.max_phase_error_deg:13.2f}")
    return "\n".join(rows)


@pytest.mark.slow
def test_mission_every_channel_matches_the_linear_model_where_coherent(mission_validation, rq4a):
    from rq4verify.compare.frequency.validation import _response_si
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    from rq4verify.linear.model import build_linear_model
    v = mission_validation
    assert set(v.channels) == {"u/elevator", "alpha/elevator", "theta/elevator", "q/elevator",
                               "p/aileron", "r/aileron", "beta/rudder", "r/rudder"}
    table = _table(v)
    cond = FlightCondition.named(rq4a, "mission")
    lm, lma = build_linear_model(rq4a, cond), build_linear_model(rq4a, cond, altitude_coupled=True)
    dr_db = default_tolerances().frequency.dynamic_range_db
    for name, ch in v.channels.items():
        lo, hi = ch.band_rad_s
        output, surface = name.split("/")
        band = v.bands[surface]
        # the band the physics allows: the designed band, cut where the linear reference falls more
        # than [frequency] dynamic_range_db below its own peak over the excited lines (u/elevator:
        # above ~1.5 rad/s at mission)
        w = ch.estimate.omega_rad_s
        ref = lma if surface == "elevator" else lm
        mag = 20 * np.log10(np.abs(_response_si(ref, output, surface, w)))
        top = min(band.omega_hi_rad_s, float(w[mag >= mag.max() - dr_db].max()))
        # coherent over (nearly) the whole of that band
        assert lo <= 2.5 * band.omega_lo_rad_s and hi >= 0.75 * top, table
        assert ch.max_mag_error_db <= MAG_TOL_DB, f"{name} magnitude\n{table}"
        assert ch.max_phase_error_deg <= PHASE_TOL_DEG, f"{name} phase\n{table}"


@pytest.mark.slow
def test_mission_fitted_modes_match_the_linear_model(mission_validation):
    v = mission_validation
    for name, ch in v.channels.items():
        modes = ch.fitted_modes
        key = "short_period" if name.endswith("elevator") else "dutch_roll"
        m = modes[key]
        lo, hi = ch.band_rad_s
        if not lo <= m["linear"]["wn_rad_s"] <= hi:
            # outside the compared band (u/elevator: the band ends 60 dB below u's peak, under the
            # short period): held at the linear value, not fitted and not checked
            assert m["fitted"]["fixed"], f"{name} {key}: {m}"
            continue
        assert not m["fitted"]["fixed"]
        assert abs(m["wn_error_pct"]) <= 100 * WN_TOL, f"{name} {key} wn: {m}"
        assert abs(m["zeta_error"]) <= ZETA_TOL, f"{name} {key} zeta: {m}"
        roll = modes.get("roll")
        if roll is not None and not roll["fitted"]["fixed"]:
            assert abs(roll["tau_error_pct"]) <= 100 * ROLL_TAU_TOL, f"{name} roll: {roll}"
    # the roll pole is fitted (not cancelled) in both aileron channels
    for name in ("p/aileron", "r/aileron"):
        assert not v.channels[name].fitted_modes["roll"]["fitted"]["fixed"]
    # the spiral (0.0017 rad/s) lies below every lateral record: held, not fitted
    assert v.channels["p/aileron"].fitted_modes["spiral"]["fitted"]["fixed"]


@pytest.mark.slow
def test_mission_phugoid_is_the_altitude_coupled_one(mission_validation):
    """Physics, not a bug: the constant-density model misses the phugoid by ~5 % (3-4 dB)."""
    v = mission_validation
    alt = v.linear_alt.modes.phugoid
    for name in ("u/elevator", "alpha/elevator", "theta/elevator", "q/elevator"):
        ch = v.channels[name]
        ph = ch.fitted_modes["phugoid"]["fitted"]
        assert ph["wn_rad_s"] == pytest.approx(alt.wn_rad_s, rel=0.01)
        assert ph["zeta"] == pytest.approx(alt.zeta, abs=0.005)
        cd = ch.vs_constant_density
        assert cd["max_mag_error_db"] > 2.0 and 0.09 < cd["at_omega_rad_s"] < 0.13, cd


@pytest.mark.slow
def test_seed_modal_magnitudes_reproduce_the_report(seed_validation):
    from rq4verify.compare.reference.magnitudes import seed_comparison
    from rq4verify.compare.verdicts.tolerances import default_tolerances

    tol_db = default_tolerances().seed_report.modal_magnitude_db
    rows = seed_comparison(seed_validation, default_tolerances())
    expected_exceptions = {
        # ERRATUM: printed column is |G(s)| at the real point s = tau_R, not a frequency response
        ("p/aileron", "mag_at_inv_tau_R_dB"): "erratum", ("r/aileron", "mag_at_inv_tau_R_dB"): "erratum",
        ("beta/rudder", "mag_at_inv_tau_R_dB"): "erratum", ("r/rudder", "mag_at_inv_tau_R_dB"): "erratum",
        # ERRATUM (|G| at omega = tau_S) and out of reach either way
        ("p/aileron", "mag_at_inv_tau_S_dB"): "unreachable",
        ("r/aileron", "mag_at_inv_tau_S_dB"): "unreachable",
        ("beta/rudder", "mag_at_inv_tau_S_dB"): "unreachable",
        ("r/rudder", "mag_at_inv_tau_S_dB"): "unreachable",
        # density gradient: the nonlinear phugoid is the altitude-coupled one (+2.9 % in wn);
        # alpha/de at omega_P moves 0.9 dB (the other three stay within 0.2 dB)
        ("alpha/elevator", "mag_at_omega_P_dB"): "physics",
    }
    report = "\n".join(f"{r.table:<5} {r.function:<15} {r.quantity:<22} printed {r.printed_db:8.2f} "
                       f"estimate {r.estimate_db if r.estimate_db is None else round(r.estimate_db, 2)}"
                       f" {r.verdict}" for r in rows)
    assert len(rows) == 20
    for r in rows:
        want = expected_exceptions.get((r.function, r.quantity), "match")
        assert r.verdict == want, report
        if want == "match":
            assert abs(r.error_db) <= tol_db, report
        if want == "physics":
            assert abs(r.estimate_db - r.linear_alt_db) <= tol_db, report


@pytest.mark.slow
def test_seed_channels_match_the_linear_model(seed_validation):
    table = _table(seed_validation)
    for name, ch in seed_validation.channels.items():
        assert ch.max_mag_error_db <= MAG_TOL_DB, f"{name}\n{table}"
        assert ch.max_phase_error_deg <= PHASE_TOL_DEG, f"{name}\n{table}"


@pytest.mark.slow
def test_default_integrators_err_at_the_default_step_and_ab3_does_not(rq4a):
    """Why the validation flies AB3: with JSBSim's default integrators (Euler on the body rates)
    at its default 1/120 s the short-period resonance is ~1 dB high and the error halves with
    dt; AB3 at 1/120 s is within 0.05 dB (issue 12 study: <= 0.02 dB), the phase within 0.5 deg
    once the one-frame input delay is modelled."""
    from rq4verify.compare.frequency.validation import input_delay
    from rq4verify.linear.model import build_linear_model
    from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS, VALIDATION_INTEGRATORS
    from rq4verify.nonlinear.runner import Simulator

    cond = FlightCondition.named(rq4a, "mission")
    lm = build_linear_model(rq4a, cond, altitude_coupled=True)
    err = {}
    for label, ints, hz in (("euler", JSBSIM_DEFAULTS, 120), ("euler", JSBSIM_DEFAULTS, 240),
                            ("ab3", VALIDATION_INTEGRATORS, 120)):
        sig = ex.multisine("elevator", 0.5, 20.0, math.radians(0.3), n_lines=30, n_periods=3,
                           settle_periods=4, fade_periods=3, dt_s=1.0 / hz)
        sim = Simulator(rq4a, cond, dt_s=1.0 / hz, integrators=ints)
        h = sim.run([sig.to_input_signal()], sig.duration_s, output_rate_hz=60.0).history
        t = h["t_s"].to_numpy()
        est = fr.estimate_h1(t, np.interp(t, sig.t_s, sig.values_rad),
                             np.radians(h["theta_deg"].to_numpy()), sig, "theta", "elevator", coherence_min=CM)
        g = np.asarray(ct.frequency_response(lm.transfer_function("theta", "elevator"),
                                             est.omega_rad_s).complex).ravel()
        ratio = est.response / (g * input_delay(est.omega_rad_s, 1.0 / hz))
        err[(label, hz)] = (np.max(20 * np.log10(np.abs(ratio))), np.max(np.abs(np.degrees(np.angle(ratio)))))
    assert 0.7 < err[("euler", 120)][0] < 1.3, err
    assert err[("euler", 240)][0] == pytest.approx(err[("euler", 120)][0] / 2, rel=0.2), err
    assert err[("ab3", 120)][0] < 0.05 and err[("ab3", 120)][1] < 0.5, err


@pytest.mark.slow
def test_cli_bode_json_and_files(tmp_path, capsys):
    from rq4verify.compare.cli import main
    rc = main(["bode", "--condition", "mission", "--surfaces", "rudder", "--json",
               "--out", str(tmp_path)])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    for name in ("beta/rudder", "r/rudder"):
        ch = doc[name]
        assert len(ch["band_rad_s"]) == 2 and ch["band_rad_s"][0] < ch["band_rad_s"][1]
        assert ch["max_mag_error_db"] <= MAG_TOL_DB
        assert ch["max_phase_error_deg"] <= PHASE_TOL_DEG
        assert {"gain", "zeros", "poles"} <= set(ch["fit"])
        assert all(len(p) == 2 for p in ch["fit"]["poles"])
    assert "meta" in doc and doc["meta"]["condition"]["name"] == "mission"
    for f in ("bode.json", "beta_rudder.csv", "beta_rudder_bode.svg", "r_rudder_nichols.svg"):
        assert (tmp_path / f).stat().st_size > 0
    from figure_checks import svg_texts
    assert "r/rudder: Nichols" in svg_texts(tmp_path / "r_rudder_nichols.svg")
    assert not list(tmp_path.glob(".*.tmp")), "atomic writes leave no temporaries"


@pytest.mark.parametrize("output", ["u", "alpha", "q"])
def test_elevator_fit_with_the_altitude_coupled_structure_recovers_its_phugoid(rq4a, output):
    """The RQ-4A's altitude-coupled u, alpha, q/elevator at the mission condition, sampled over the
    run's compared band (0.0109-20.3 rad/s, one frame late at 1/120 s): its own structure gives
    back its phugoid (the height root, 0.0013 rad/s, held below the band). The constant-density
    structure finds the same phugoid pair (it is free) but leaves the slow root/zero out (a larger
    cost), and its reference, the 4-state eigenvalue, is 4.8 % slower than the flown phugoid:
    checked against it the phugoid would fail, which is why it was not checked before."""
    from rq4verify.compare.frequency.validation import fitted_modes
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    from rq4verify.linear.model import build_linear_model

    cond = FlightCondition.named(rq4a, "mission")
    lma = build_linear_model(rq4a, cond, altitude_coupled=True)
    lm = build_linear_model(rq4a, cond)
    tol = default_tolerances().frequency
    w = np.geomspace(0.0109, 20.3 if output != "u" else 1.45, 120)
    h = np.asarray(ct.frequency_response(lma.transfer_function(output, "elevator"), w).complex).ravel()
    est = fr.FrequencyResponseEstimate(output, "elevator", w, h * np.exp(-1j * w / 120.0)
                                       / fr.report_factor(output), np.ones_like(w),
                                       np.zeros_like(w), 10, "synthetic", CM)
    alt = lma.modes.phugoid
    fit = fit_transfer_function(est, lma.factored(output, "elevator"), initial_scale=1.05)
    ph = fitted_modes(fit, lma, "elevator")["phugoid"]
    assert not ph["fitted"]["fixed"]
    assert abs(ph["wn_error_pct"]) < 1e-3 and abs(ph["zeta_error"]) < 1e-5
    height = next(f for f in fit.factors if f.role == "pole" and f.kind == "real")
    assert height.fixed and "outside the fitted band" in height.why
    assert abs(height.root.real) == pytest.approx(0.001322, rel=1e-3)
    assert fit.delay_s == pytest.approx(1.0 / 120.0, rel=1e-3)
    # the 4-state structure: the flown phugoid again, but the 4-state reference misses it
    fit4 = fit_transfer_function(est, lm.factored(output, "elevator"))
    ph4 = fitted_modes(fit4, lm, "elevator")["phugoid"]
    assert ph4["fitted"]["wn_rad_s"] == pytest.approx(alt.wn_rad_s, rel=2e-3)
    assert abs(ph4["wn_error_pct"]) > tol.fit_wn_pct
    assert fit4.cost > fit.cost


def test_integration_error_is_the_measured_one_and_limits_the_band(rq4a):
    """The companion model's H_d / (H e^-j omega dt) at the RQ-4A mission condition, 1/120 s,
    against the estimate / model ratios measured in JSBSim (issue 12 study, section 2: AB3
    q/elevator +0.008 dB / +0.115 deg at 20 rad/s; JSBSim's Euler defaults +0.95 dB measured,
    +1.03 dB predicted at the short period): AB3 leaves every line of the band in, the defaults
    would lose the short-period region (a 1 dB resonance against the 0.125 dB share)."""
    from rq4verify.compare.frequency.validation import compared_band, integration_limited
    from rq4verify.compare.time.companion import integration_error
    from rq4verify.linear.model import build_linear_model
    from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS, VALIDATION_INTEGRATORS

    lma = build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"), altitude_coupled=True)
    db, deg = integration_error(lma, VALIDATION_INTEGRATORS, 1 / 120, "q", "elevator", [20.0])
    assert db[0] == pytest.approx(0.008, abs=5e-4) and deg[0] == pytest.approx(0.115, abs=5e-4)
    db, _ = integration_error(lma, JSBSIM_DEFAULTS, 1 / 120, "q", "elevator", [4.94])
    assert db[0] == pytest.approx(1.032, abs=5e-3)
    w = np.geomspace(0.0109, 20.3, 200)
    lim = TOL.frequency.integration_limits()
    ab3 = integration_limited(lma, VALIDATION_INTEGRATORS, "alpha", "elevator", w, 1 / 120, *lim)
    assert ab3["limit_db"] == pytest.approx(0.125) and ab3["limit_deg"] == pytest.approx(0.75)
    assert ab3["keep"].all() and 0.2 < np.max(np.abs(ab3["phase_deg"])) < 0.25
    euler = integration_limited(lma, JSBSIM_DEFAULTS, "alpha", "elevator", w, 1 / 120, *lim)
    assert not euler["keep"][np.argmin(np.abs(w - 4.94))]
    h = np.asarray(ct.frequency_response(lma.transfer_function("alpha", "elevator"), w).complex).ravel()
    est = fr.FrequencyResponseEstimate("alpha", "elevator", w, h / fr.report_factor("alpha"),
                                       np.ones_like(w), np.zeros_like(w), 10, "synthetic", CM)
    dr = TOL.frequency.dynamic_range_db
    assert compared_band(est, h, 0.9, dr, keep=ab3["keep"])[1] == [w[0], w[-1]]
    _, band = compared_band(est, h, 0.9, dr, keep=euler["keep"])
    assert band[1] < 4.94 or band[0] > 4.94


# --------------------------------------------------------------------------- per-record steps
def test_records_fly_the_coarsest_step_their_band_top_allows(rq4a):
    """RQ-4A mission (|lambda_max| 4.944 1/s): the low records (up to the 0.5 rad/s split) at
    2/120 s (|lambda| dt 0.082, omega_top dt 0.008), the high ones (up to 17.5-20 rad/s) and the
    sinestreams above the split at JSBSim's 1/120 s (never coarser there, although 1/60 s would meet
    both bounds at the short period: 4.94 x 1/60 = 0.082); each logs at a whole divisor of its own
    integration rate over whole multisine periods."""
    from rq4verify.compare.experiments.design import design_experiments
    from rq4verify.compare.experiments.plans import frequency_records
    from rq4verify.compare.frequency.validation import SweepSettings
    from rq4verify.linear.model import build_linear_model

    cond = FlightCondition.named(rq4a, "mission")
    lm = build_linear_model(rq4a, cond)
    design = design_experiments(build_linear_model(rq4a, cond, altitude_coupled=True), TOL)
    _, specs = frequency_records(lm, SweepSettings(), design, TOL)
    steps = {s.key: s.dt_s for s in specs}
    for surface in ("elevator", "aileron", "rudder"):
        assert steps[f"frequency/{surface}/0"] == pytest.approx(1 / 60)
        assert steps[f"frequency/{surface}/1"] == pytest.approx(1 / 120)
    assert steps["sinestream/elevator/phugoid"] == pytest.approx(1 / 60)        # 0.114 rad/s
    assert steps["sinestream/elevator/short_period"] == pytest.approx(1 / 120)  # above the split
    for s in specs:
        sig = s.params["excitation"]
        assert sig.dt_s == s.dt_s and s.params["step"].value == s.dt_s and s.params["step"].reason
        rate = round(1 / s.dt_s)
        assert rate % s.output_rate_hz == 0
        if sig.kind == "multisine":   # whole-second periods: whole steps and whole output samples
            assert sig.segment_s == pytest.approx(round(sig.segment_s), abs=1e-9)
            assert sig.segment_s * s.output_rate_hz == pytest.approx(round(sig.segment_s * s.output_rate_hz))
        assert f"flown at dt = 1/{rate}" in s.params["length_reason"]
    # the bode command's --dt-s still flies every record at one step
    _, fixed = frequency_records(lm, SweepSettings(coarse_dt_s=1 / 240, fine_dt_s=1 / 240), design, TOL)
    assert {s.dt_s for s in fixed} == {1 / 240}


def test_records_at_two_steps_carry_their_own_delay_in_the_reference_and_the_fit(rq4a):
    """A synthetic channel whose low record lags one 1/60 s frame and its high record one 1/120 s
    frame: the reference carries each record's delay (errors ~0), the fit sees one delay (the
    finest record's) and recovers the short period and phugoid, and the integration-error limit
    is evaluated at both steps."""
    from rq4verify.compare.frequency.validation import (SweepRecord, SweepSettings, _validate_channel,
                                                        input_delay)
    from rq4verify.linear.model import build_linear_model
    from rq4verify.nonlinear.integration import VALIDATION_INTEGRATORS

    cond = FlightCondition.named(rq4a, "mission")
    lm, lma = build_linear_model(rq4a, cond), build_linear_model(rq4a, cond, altitude_coupled=True)
    records = []
    for (lo, hi), dt, w in (((0.0, 0.5), 1 / 60, np.geomspace(0.0114, 0.49, 40)),
                            ((0.5, np.inf), 1 / 120, np.geomspace(0.5, 20.0, 40))):
        h = np.asarray(ct.frequency_response(lma.transfer_function("theta", "elevator"), w).complex).ravel()
        est = fr.FrequencyResponseEstimate("theta", "elevator", w, h * input_delay(w, dt),
                                           np.ones_like(w), np.zeros_like(w), 3, "synthetic", CM)
        records.append(SweepRecord(None, None, dt, (lo, hi), estimates={"theta": est}))
    ch = _validate_channel(lm, lma, "theta", "elevator", records, {}, SweepSettings(), band_rules(TOL),
                           VALIDATION_INTEGRATORS)
    assert ch.max_mag_error_db < 1e-9 and ch.max_phase_error_deg < 1e-7
    assert np.isnan(ch.input_delay_s)
    assert ch.input_delay_at([0.1, 0.5, 10.0]) == pytest.approx([1 / 60, 1 / 120, 1 / 120])
    assert ch.fit.delay_s == pytest.approx(1 / 120, rel=1e-3)
    for mode in ("short_period", "phugoid"):
        m = ch.fitted_modes[mode]
        assert abs(m["wn_error_pct"]) < 1e-3 and abs(m["zeta_error"]) < 1e-5, (mode, m)
    assert ch.integration_error["dt_s"] == [1 / 120, 1 / 60]


def test_log_frequency_ticks_are_plain_text_decades():
    """The Bode figures label their decades 10⁻¹, 10⁰, 10¹ as plain text (no mathtext to parse),
    at matplotlib's own decade ticks; a value between decades keeps its number."""
    from rq4verify.compare.report.style import _decade_tick, figure_bytes
    from rq4verify.compare.report.bode_plots import bode_figure
    from rq4verify.compare.frequency.curves import BodeCurves
    from figure_checks import svg_texts

    assert [_decade_tick(x) for x in (0.001, 0.1, 1.0, 10.0, 100.0)] == ["10⁻³", "10⁻¹", "10⁰", "10¹", "10²"]
    assert _decade_tick(0.2) == "0.2" and _decade_tick(0.0) == ""
    w = np.geomspace(0.01, 30, 40)
    mag, ph = -20 * np.log10(np.sqrt(1 + w ** 2)), -np.degrees(np.arctan(w))
    c = BodeCurves("q/elevator", "(deg/s)/deg", w, mag, ph, mag, ph, w[::4], mag[::4], ph[::4],
                   np.ones(10), np.ones(10, bool), [0.02, 20.0], "linear", None, None)
    fig = bode_figure(c)
    ticks = [t.get_text() for t in fig.axes[2].get_xticklabels()]
    assert {"10⁻²", "10⁻¹", "10⁰", "10¹"} <= set(ticks) and not any("$" in t for t in ticks)
    texts = svg_texts(figure_bytes(fig))
    assert {"10⁻²", "10⁻¹", "10⁰", "10¹"} <= set(texts)
