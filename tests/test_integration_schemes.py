"""JSBSim's integrator sets: what the project applies, where JSBSim resets them, the guard;
the discrete companion model's closed-form cases; the experiment design's step and fit start."""

import cmath
import math

import numpy as np
import pytest

from rq4verify.compare.experiments.design import (BAND_STEP_BOUND, BASE_RATE_HZ, PARASITIC_DECAY, ROOT_STEP_BOUND,
                                      design_experiments, frequency_record_step, integration_step,
                                      largest_eigenvalue_rad_s, record_output_rate_hz, settle_frames)
from rq4verify.compare.time.companion import (companion_matrix, parasitic_radius, predicted_modes,
                                              principal_root)
from rq4verify.compare.time.modefit import euler_root
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.nonlinear.integration import (JSBSIM_DEFAULTS, PROPERTIES, SCHEMES, VALIDATION_INTEGRATORS,
                                             IntegratorError, IntegratorSet)


# --------------------------------------------------------------------------- schemes, closed form
def test_scheme_coefficients_are_consistent_and_of_their_order():
    """sum beta_j = 1 (consistency); the principal root of x' = lambda x errs by C (h lambda)^(p+1)
    per step, so its relative error falls by 2^p when h halves (Hairer, Norsett & Wanner III.2)."""
    lam = -1.0
    for code, s in SCHEMES.items():
        assert sum(s.coefficients) == pytest.approx(1.0, abs=1e-15), s.name
        e1 = abs(principal_root(lam, 0.02, s) / lam - 1)
        e2 = abs(principal_root(lam, 0.01, s) / lam - 1)
        assert math.log2(e1 / e2) == pytest.approx(s.order, abs=0.05), s.name


def test_euler_principal_root_is_the_euler_formula():
    for lam in (-3.48, complex(-0.896, 4.862), complex(-1.96, 7.13)):
        assert principal_root(lam, 1 / 120, 1) == pytest.approx(euler_root(lam, 1 / 120), rel=1e-13)


def test_ab3_error_constant_and_parasitic_roots_at_the_step_bound():
    """The design's reasons for |lambda| dt <= 0.1: AB3's relative root error is 3/8 (h lambda)^3
    to leading order, <= 4.2e-4 at 0.1 in any direction of the stable half plane, and its
    parasitic roots stay below 0.27, which die by 1e-3 within 6 frames."""
    small = abs(principal_root(-1.0, 0.01, 4) / -1.0 - 1.0)
    assert small == pytest.approx(3 / 8 * 0.01 ** 3, rel=0.02)   # next term: +1 % at h = 0.01
    h = ROOT_STEP_BOUND
    for deg in (90, 120, 150, 180):
        lam = cmath.exp(1j * math.radians(deg))
        assert abs(principal_root(lam, h, 4) / lam - 1.0) <= 4.2e-4
        rho = parasitic_radius(lam, h, 4)
        assert rho <= 0.27
        assert rho ** 6 <= PARASITIC_DECAY


def test_companion_of_one_state_and_one_scheme_is_the_principal_root():
    lam, dt = -3.0, 1 / 60
    for code in (1, 3, 4, 5):
        ints = IntegratorSet(code, code, code, code)
        phi = companion_matrix(np.array([[lam]]), [0], ints, dt)
        mus = np.linalg.eigvals(phi)
        s = np.log(mus[np.argmin(np.abs(mus - np.exp(lam * dt)))]) / dt
        assert complex(s) == pytest.approx(principal_root(lam, dt, code), rel=1e-10)


def test_integrator_set_fields_and_holds():
    assert JSBSIM_DEFAULTS.codes == (1, 3, 1, 4)
    assert VALIDATION_INTEGRATORS.codes == (4, 4, 4, 4)
    assert JSBSIM_DEFAULTS.input_hold == "zoh" and VALIDATION_INTEGRATORS.input_hold == "foh"
    assert list(VALIDATION_INTEGRATORS.properties()) == list(PROPERTIES)
    with pytest.raises(ValueError, match="rate_rotational"):
        IntegratorSet(7, 4, 4, 4)


# --------------------------------------------------------------------------- design
def test_integration_step_rule():
    """dt = 1/(120 k), k the smallest with |lambda| dt <= 0.1 and omega_top dt <= 0.2."""
    assert integration_step(4.944) == (1 / 120, 1)
    assert integration_step(12.0) == (1 / 120, 1)               # 12/120 = 0.1 exactly
    assert integration_step(20.0) == pytest.approx((1 / 240, 2))
    assert integration_step(5.0, omega_top_rad_s=30.0) == pytest.approx((1 / 240, 2))
    dt, k = integration_step(123.0)
    assert 123.0 * dt <= ROOT_STEP_BOUND < 123.0 / (BASE_RATE_HZ * (k - 1))


#: (aircraft, condition): (m of a record up to the 0.5 rad/s split, m at the top of the highest band)
#: from the linear model's largest root (|lambda_max| dt <= 0.1) and the record's top (omega dt <= 0.2).
_RECORD_STEPS = {("rq4a", "mission"): (2, 1),      # |lambda| 4.944: 2/120 -> 0.082; 20 rad/s x 2/120 = 0.33
                 ("rq4a", "seed"): (1, 1),         # |lambda| 7.626: 2/120 -> 0.127
                 ("navion", "sea_level"): (1, 1),  # 8.432
                 ("nt33a", "sea_level"): (5, 2),   # 2.198: 6/120 -> 0.110; 10.99 rad/s x 3/120 = 0.27
                 ("b747", "fc9"): (12, 5),         # 0.959: 12/120 -> 0.096; 4.793 x 5/120 = 0.1997
                 ("b747_fc3", "fc3"): (8, 3)}      # 1.363: 8/120 -> 0.109; 10/120 -> 0.114 fails


@pytest.mark.parametrize("aircraft, condition", list(_RECORD_STEPS))
def test_frequency_record_step_is_the_coarsest_m_over_120_the_roots_allow(aircraft, condition):
    """dt = m/120, m the largest divisor of 120 with |lambda_max| dt <= 0.1 and omega_top dt <= 0.2,
    on the shipped aircraft's own roots and bands; the output rate divides the integration rate
    and a multisine period holds whole steps and whole output samples."""
    from rq4verify.compare.frequency.excitation import channel_band, multisine
    from rq4verify.linear import load_aircraft

    ac = load_aircraft(aircraft)
    lm = build_linear_model(ac, FlightCondition.named(ac, condition), altitude_coupled=True)
    lam = abs(largest_eigenvalue_rad_s(lm))
    top = max(channel_band(lm, s).omega_hi_rad_s for s in ("elevator", "aileron", "rudder"))
    for omega_top, m_expected in zip((0.5, top), _RECORD_STEPS[aircraft, condition]):
        d = frequency_record_step(lam, omega_top)
        m = round(d.value * BASE_RATE_HZ)
        assert m == m_expected and d.value == pytest.approx(m / BASE_RATE_HZ, rel=1e-15)
        assert lam * d.value <= ROOT_STEP_BOUND and omega_top * d.value <= BAND_STEP_BOUND
        coarser = [n for n in range(m + 1, 121) if 120 % n == 0]   # the next divisor breaks a bound
        assert not coarser or (lam * coarser[0] / 120 > ROOT_STEP_BOUND
                               or omega_top * coarser[0] / 120 > BAND_STEP_BOUND)
        assert d.reason.startswith(f"{m}/120, m the largest divisor of 120")
        rate_hz = 120 // m
        out_hz = record_output_rate_hz(d.value, omega_top, lam)
        assert rate_hz % out_hz == 0 and math.pi * out_hz >= 4.0 * max(omega_top, lam) - 1e-9
        sig = multisine("elevator", omega_top / 40.0, omega_top, 1e-3, n_lines=10, dt_s=d.value)
        steps = sig.segment_s / d.value
        assert steps == pytest.approx(round(steps), abs=1e-9)
        assert sig.segment_s * out_hz == pytest.approx(round(sig.segment_s * out_hz), abs=1e-9)


def test_frequency_record_step_finer_than_120_hz_when_the_roots_need_it():
    """m = 1 too coarse: 1/(120 k) as integration_step (the RQ-4A's root with a 30 rad/s top; the
    closed-loop actuator's 20.2 1/s root)."""
    d = frequency_record_step(4.944, 30.0)
    assert d.value == pytest.approx(1 / 240) and d.reason.startswith("1/(120 x 2)")
    assert frequency_record_step(20.2, 0.5).value == pytest.approx(1 / 240)     # 20.2/240 = 0.084
    assert frequency_record_step(4.944, None).value == pytest.approx(2 / 120)   # the root bound alone
    assert frequency_record_step(12.0, 0.5).value == pytest.approx(1 / 120)     # 0.1 exactly


def test_frequency_record_step_never_coarser_than_120_hz_above_the_split():
    """coarser=False (a record through the modes' resonances): 1/120 s where m = 2 would meet both
    bounds, still 1/(120 k) where the roots need finer."""
    assert frequency_record_step(4.944, 2.0).value == pytest.approx(2 / 120)
    d = frequency_record_step(4.944, 2.0, coarser=False)
    assert d.value == pytest.approx(1 / 120) and "never flown coarser" in d.reason
    assert frequency_record_step(4.944, 30.0, coarser=False).value == pytest.approx(1 / 240)


def test_settle_frames_counts_delay_history_and_parasitic_decay():
    euler = IntegratorSet(1, 1, 1, 1)
    assert settle_frames(euler, [-3.0, complex(-1, 5)], 1 / 120) == 1     # no history, no parasites
    n = settle_frames(VALIDATION_INTEGRATORS, [-3.48, complex(-0.896, 4.862)], 1 / 120)
    rho = parasitic_radius(complex(-0.896, 4.862), 1 / 120, 4)
    assert n == 1 + 2 + math.ceil(math.log(PARASITIC_DECAY) / math.log(rho))
    assert n <= 9   # the study's bound for AB3 at |lambda| dt <= 0.1


@pytest.mark.parametrize("name", ["mission", "seed"])
def test_design_of_the_rq4a(rq4a, name):
    lm = build_linear_model(rq4a, FlightCondition.named(rq4a, name), altitude_coupled=True)
    d = design_experiments(lm)
    assert d.integrators == VALIDATION_INTEGRATORS
    assert d.dt_s == d.frequency_dt_s == 1 / 120             # |lambda_max| dt 0.041 / 0.064
    # a low record (up to the 0.5 rad/s split) at the coarsest step the short period allows
    assert d.frequency_step(0.5).value == pytest.approx({"mission": 1 / 60, "seed": 1 / 120}[name])
    assert design_experiments(lm, fixed_dt_s=1 / 240).frequency_step(0.5).value == 1 / 240
    assert abs(d.lambda_max_rad_s) * d.dt_s <= ROOT_STEP_BOUND
    for mode in ("short_period", "roll"):                  # the former fixed 0.02/0.05 s, derived
        rate = d.experiments[mode].output_rate_hz          # on the fitted samples' grid
        assert d.fit_start_s[mode].value == pytest.approx(
            math.ceil(d.settle_frames.value * d.dt_s * rate - 1e-9) / rate)
    # the physics start is the later one: the short period decayed by 1e-3, on the fit's sample grid
    sp = lm.modes.short_period
    rate = d.experiments["phugoid"].output_rate_hz
    assert d.fit_start_s["phugoid"].value == math.ceil(math.log(1e3) / -sp.eigenvalue.real * rate) / rate
    assert d.fit_start_s["phugoid"].value == {"mission": 8.0, "seed": 4.0}[name]
    doc = d.to_dict()
    assert doc["integrators"]["codes"] == [4, 4, 4, 4] and doc["dt_s"]["reason"]


@pytest.mark.parametrize("name", ["mission", "seed"])
def test_companion_model_predicts_the_study_measurements(rq4a, name):
    """The companion model's biases at 1/120 s, against the identified JSBSim values of the
    issue 12 study (measured there; here the prediction must stay where JSBSim put them):
    defaults SP zeta -0.02009 / -0.02919, roll tau -1.459 % / -3.211 %; AB3 SP zeta +0.00008 /
    +0.00025. In the default stability frame: the study flew the body-fixed frame, where JSBSim's
    mission roll tau bias is -1.457 % (prediction -1.456 %); in the stability frame the main job
    identifies -1.459 % (0.28222 s against the linear 0.28640 s)."""
    measured = {"mission": (-0.02009, -1.459, 0.00008), "seed": (-0.02919, -3.211, 0.00025)}[name]
    lm = build_linear_model(rq4a, FlightCondition.named(rq4a, name), altitude_coupled=True)
    m = lm.modes
    d = predicted_modes(lm, JSBSIM_DEFAULTS, 1 / 120)
    a = predicted_modes(lm, VALIDATION_INTEGRATORS, 1 / 120)
    assert d["short_period"].zeta - m.short_period.zeta == pytest.approx(measured[0], abs=2e-5)
    assert 100 * (d["roll"].tau_s / m.roll.tau_s - 1) == pytest.approx(measured[1], abs=2e-3)
    assert a["short_period"].zeta - m.short_period.zeta == pytest.approx(measured[2], abs=2e-5)


# --------------------------------------------------------------------------- JSBSim
@pytest.mark.jsbsim
def test_load_model_applies_the_set_and_jsbsim_resets_it(rq4a, tmp_path):
    """Loading puts JSBSim's defaults; load_model applies the set after it; trim, set_dt and
    run keep it; reset_to_initial_conditions puts the defaults back, and the guard says so."""
    import jsbsim

    from rq4verify.aircraft_xml import write_aircraft
    from rq4verify.nonlinear.fdm import load_model
    from rq4verify.nonlinear.integration import check_integrators, read_integrators
    from rq4verify.nonlinear.trim import trim_fdm

    write_aircraft(rq4a, tmp_path)
    bare = jsbsim.FGFDMExec(str(tmp_path))
    bare.set_debug_level(0)
    assert bare.load_model(rq4a.name)
    assert read_integrators(bare) == JSBSIM_DEFAULTS
    model = load_model(rq4a, tmp_path, write=False)
    fdm = model.fdm
    assert model.integrators == VALIDATION_INTEGRATORS
    trim_fdm(model, FlightCondition.named(rq4a, "mission"))
    fdm.set_dt(1 / 120)
    for _ in range(10):
        fdm.run()
    assert check_integrators(fdm, VALIDATION_INTEGRATORS) == VALIDATION_INTEGRATORS
    fdm.reset_to_initial_conditions(0)
    assert read_integrators(fdm) == JSBSIM_DEFAULTS
    with pytest.raises(IntegratorError, match="reset"):
        check_integrators(fdm, VALIDATION_INTEGRATORS)


@pytest.mark.jsbsim
def test_simulator_flies_and_reports_its_set(rq4a, tmp_path):
    from rq4verify.nonlinear.runner import InputSignal, Simulator

    cond = FlightCondition.named(rq4a, "seed")
    sim = Simulator(rq4a, cond, root_dir=tmp_path, integrators=JSBSIM_DEFAULTS)
    run = sim.run([InputSignal.from_degrees("aileron", "doublet", 0.1, width_s=0.5)], 2.0, 20.0)
    assert run.integrators == JSBSIM_DEFAULTS
    assert run.to_dict()["integrators"]["codes"] == [1, 3, 1, 4]
    assert run.n_steps == 240
