"""Nonlinear (JSBSim) steps, ramps and doublets against the linear model (issue #4).

Tolerances come from ``compare/data/tolerances.toml`` only. Failing
time-history comparisons print the worst channels.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rq4verify.compare.constants import REPORT_RAMP_TIME_S
from rq4verify.compare.reference.steps import seed_table_reproduction
from rq4verify.compare.report.tables import format_table
from rq4verify.compare.time.envelope import linearity_envelope
from rq4verify.compare.time.gains import lateral_gains_unreachable, longitudinal_gains
from rq4verify.compare.time.metrics import compare_run
from rq4verify.compare.experiments.design import design_experiments
from rq4verify.compare.time.companion import predicted_modes
from rq4verify.compare.runs.flights import identify_modes_nonlinear
from rq4verify.compare.time.modefit import euler_root
from rq4verify.compare.time.simulation import model_at_trim
from rq4verify.compare.verdicts.time import channel_tolerance, size_classes, window_rules
from rq4verify.compare.verdicts.tolerances import Tolerances
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import reference_model
from rq4verify.linear.units import isa_density_kg_m3
from rq4verify.nonlinear.fdm import DEFAULT_DT_S
from rq4verify.nonlinear.integration import JSBSIM_DEFAULTS, VALIDATION_INTEGRATORS
from rq4verify.nonlinear.runner import InputSignal, Simulator
from rq4verify.testing import time_response_failures

pytestmark = pytest.mark.jsbsim
TOL = Tolerances.load()
#: The comparisons' size classes and windows, from TOL.
RULES = (size_classes(TOL), window_rules(TOL))
SURFACES = ("elevator", "aileron", "rudder")


class Flight:
    def __init__(self, aircraft, name, tmp):
        self.condition = FlightCondition.named(aircraft, name)
        self.sim = Simulator(aircraft, self.condition, root_dir=tmp)
        tr = self.sim.trim
        self.models = {c: model_at_trim(aircraft, self.condition, tr.density_kg_m3,
                                        tr.gravity_mps2, c) for c in (False, True)}
        self._runs = {}

    def run(self, surface, kind, amp_deg):
        key = (surface, kind, amp_deg)
        if key not in self._runs:
            inp = InputSignal.from_degrees(surface, kind, amp_deg, ramp_time_s=REPORT_RAMP_TIME_S)
            dur = 300.0 if surface == "elevator" else 62.0
            try:
                run = self.sim.run([inp], dur, 40.0)
            except InputError:   # 1 deg aileron at seed spirals into the ground at 48 s
                run = self.sim.run([inp], 30.0, 40.0)
            self._runs[key] = (inp, run)
        return self._runs[key]

    def compare(self, surface, kind, amp_deg, coupled=True, model=None, label=None):
        inp, run = self.run(surface, kind, amp_deg)
        m = model or self.models[coupled]
        return compare_run(run.history, self.sim.dt_s, [inp], m,
                           label or ("altitude-coupled" if coupled else "4-state"), *RULES,
                           condition_name=self.condition.name)


@pytest.fixture(scope="module")
def mission(rq4a, tmp_path_factory):
    return Flight(rq4a, "mission", tmp_path_factory.mktemp("mission"))


@pytest.fixture(scope="module")
def seed(rq4a, tmp_path_factory):
    return Flight(rq4a, "seed", tmp_path_factory.mktemp("seed"))


def _assert_within(cmp_, skip=()):
    failures = time_response_failures([cmp_], worst=len(cmp_.channels), skip=skip)
    assert failures is None, "NRMSE above tolerance; worst channels:\n" + failures


# ---------------------------------------------------------------- NRMSE acceptance
@pytest.mark.parametrize("flight", ["mission", "seed"])
@pytest.mark.parametrize("kind", ["step", "ramp"])
@pytest.mark.parametrize("surface", SURFACES)
def test_small_inputs_within_one_percent(request, flight, surface, kind):
    """0.1 deg: every channel <= 1 % NRMSE against the altitude-coupled model."""
    f = request.getfixturevalue(flight)
    _assert_within(f.compare(surface, kind, 0.1))


@pytest.mark.parametrize("flight", ["mission", "seed"])
@pytest.mark.parametrize("kind", ["step", "ramp"])
@pytest.mark.parametrize("surface", SURFACES)
def test_one_degree_inputs_within_three_percent(request, flight, surface, kind):
    """1 deg: every channel <= 3 % except altitude (see test_altitude_error_is_second_order)."""
    f = request.getfixturevalue(flight)
    _assert_within(f.compare(surface, kind, 1.0), skip=("h_m",))


@pytest.mark.parametrize("flight", ["mission", "seed"])
def test_altitude_error_is_second_order(request, flight):
    """h after a 1 deg elevator step: NRMSE 4.5 % (mission) / 6.8 % (seed) > 3 %.

    Not loosened: h integrates V sin(gamma) over a ~300-900 m descent, so the
    neglected products (u gamma, the curvature of rho(h)) are second order: the
    relative error grows in proportion to the amplitude (x10 from 0.1 to 1 deg),
    the signature of a quadratic term, not of a wrong derivative.
    """
    f = request.getfixturevalue(flight)
    cmp_ = f.compare("elevator", "step", 0.1)
    small = cmp_.channel("h_m")
    big = f.compare("elevator", "step", 1.0).channel("h_m")
    assert small.nrmse <= channel_tolerance(TOL, cmp_.size_class, "h_m"), format_table([cmp_], TOL)
    ratio = big.nrmse / small.nrmse
    assert 7.0 < ratio < 13.0, f"h NRMSE 0.1 deg {small.nrmse:.4f}, 1 deg {big.nrmse:.4f}"


@pytest.mark.parametrize("flight", ["mission", "seed"])
def test_four_state_model_misses_the_phugoid_by_the_density_gradient(request, flight):
    """The constant-density 4-state model cannot reach 1 %: u NRMSE ~21 % (phugoid 3-5 % slow)."""
    f = request.getfixturevalue(flight)
    four = f.compare("elevator", "step", 0.1, coupled=False)
    coupled = f.compare("elevator", "step", 0.1, coupled=True)
    assert four.channel("u_mps").nrmse > 0.15
    assert coupled.channel("u_mps").nrmse < TOL.nrmse("small", "u_mps")
    w4 = f.models[False].modes.phugoid.wn_rad_s
    wh = f.models[True].modes.phugoid.wn_rad_s
    assert 0.02 < (wh - w4) / w4 < 0.07


def test_one_frame_input_delay_improves_fast_channels(mission):
    """JSBSim's input acts one frame late: the shifted linear response fits p and q better."""
    for surface, col in (("aileron", "p_dps"), ("elevator", "q_dps")):
        inp, run = mission.run(surface, "step", 0.1)
        e = [compare_run(run.history, mission.sim.dt_s, [inp], mission.models[True], "x", *RULES,
                         input_delay_steps=k).channel(col).nrmse for k in (0, 1)]
        assert e[1] < e[0], f"{col}: delay 0 -> {e[0]:.5f}, delay 1 -> {e[1]:.5f}"


def test_report_model_at_mission_disagrees(rq4a, mission):
    """The report's model (10,000 ft density) against the 10,000 m runs: far outside 1 %."""
    seed_c = FlightCondition.named(rq4a, "seed")
    ref = reference_model(rq4a, FlightCondition.from_isa(
        seed_c.altitude_m, seed_c.speed_kt, density_kg_m3=isa_density_kg_m3(3048, geopotential=True)))
    lon = mission.compare("elevator", "step", 0.1, model=ref, label="report")
    lat = mission.compare("aileron", "step", 0.1, model=ref, label="report")
    # measured: u 33 %, theta 24 %, alpha 11 %, q 5 %; beta 32 %, r 13 %, p 9 %, phi 2 %
    assert all(c.nrmse > channel_tolerance(TOL, cmp_.size_class, c.channel)
               for cmp_ in (lon, lat) for c in cmp_.channels), format_table([lon, lat], TOL)
    assert lon.channel("u_mps").nrmse > 0.2 and lat.channel("beta_deg").nrmse > 0.2


# ---------------------------------------------------------------- windows
def test_lateral_window_bounded_by_small_angles(mission):
    cmp_ = mission.compare("aileron", "step", 1.0)
    w = cmp_.channels[0].window
    assert w.limited_by == "small_angle_phi"
    # a 1 deg aileron step's beta stays small (0.36 deg per 0.1 deg ... 3.6 deg < 5.73): the
    # response is in the small class, whose window ends where phi reaches sqrt(2 x 0.5 x 1 %)
    assert cmp_.size_class == "small"
    a_max = math.degrees(TOL.small_angle_bound_rad(TOL.nrmse("small", "phi_deg")))
    lin_phi = cmp_.linear.loc[cmp_.linear.t_s <= w.end_s, "phi_deg"].abs().max()
    assert lin_phi == pytest.approx(a_max, abs=0.1)


# ---------------------------------------------------------------- gains
@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_longitudinal_gains_reach_the_altitude_coupled_steady_state(seed):
    gains = longitudinal_gains(seed.sim, seed.models[False], seed.models[True], TOL.gains.height_time_constants)
    rel = TOL.get("gains", "value_rel")
    for g in gains:
        assert abs(g.error_rel_altitude_coupled) <= rel, g
    u = next(g for g in gains if g.channel == "u_mps")
    assert u.gain_4state > 0 > u.gain_altitude_coupled   # density gradient flips the speed gain


@pytest.mark.parametrize("flight", ["mission", "seed"])
def test_lateral_gains_are_reported_unreachable(request, flight):
    f = request.getfixturevalue(flight)
    checks = lateral_gains_unreachable(f.models[True])
    assert checks and all(not c.reachable and "spiral" in c.reason for c in checks)


# ---------------------------------------------------------------- modes
@pytest.mark.parametrize("flight", ["mission", pytest.param("seed", marks=pytest.mark.slow)])
def test_identified_modes_match_linear(request, rq4a, flight):
    f = request.getfixturevalue(flight)
    res = identify_modes_nonlinear(rq4a, f.condition, f.models[True])
    msgs = []
    for name, m in res.items():
        if name == "roll":
            if abs(m.tau_error_rel) > TOL.get("modes", "roll_tau_rel"):
                msgs.append(f"roll tau {m.identified.tau_s:.4f} vs {m.linear.tau_s:.4f}")
        elif (abs(m.omega_error_rel) > TOL.get("modes", "omega_rel")
              or abs(m.zeta_error) > TOL.get("modes", "zeta_abs")):
            msgs.append(f"{name} wn {m.identified.wn_rad_s:.4f} vs {m.linear.wn_rad_s:.4f}, "
                        f"zeta {m.identified.zeta:.4f} vs {m.linear.zeta:.4f}")
    assert not msgs, "; ".join(msgs)


def test_default_integrators_bias_is_predicted(rq4a, mission):
    """JSBSim's defaults (Euler on body rates and attitude) at 1/120 s: the short-period zeta
    comes out 0.02 low and roll tau 1.5 % short, as the discrete companion model predicts
    (and the scalar Euler root ln(1 + lambda dt)/dt, to its own accuracy)."""
    lm = mission.models[True]
    dt = DEFAULT_DT_S
    res = identify_modes_nonlinear(rq4a, mission.condition, lm, integrators=JSBSIM_DEFAULTS, dt_s=dt,
                                   modes=("short_period", "roll"))
    pred = predicted_modes(lm, JSBSIM_DEFAULTS, dt)
    sp, roll = res["short_period"], res["roll"]
    z_tol = TOL.get("modes", "euler_prediction_zeta_abs")
    tau_tol = TOL.get("modes", "euler_prediction_tau_rel")
    assert sp.zeta_error < -TOL.get("modes", "zeta_abs")   # the bias is real ...
    assert sp.identified.zeta == pytest.approx(pred["short_period"].zeta, abs=z_tol)   # ... and predicted
    assert roll.identified.tau_s == pytest.approx(pred["roll"].tau_s, rel=tau_tol)
    e = euler_root(lm.modes.short_period.eigenvalue, dt)
    assert sp.identified.zeta == pytest.approx(-e.real / abs(e), abs=z_tol)
    er = euler_root(lm.modes.roll.eigenvalue, dt)
    assert roll.identified.tau_s == pytest.approx(-1.0 / er.real, rel=tau_tol)


def test_validation_integrators_bias_is_small_and_predicted(rq4a, mission):
    """AB3 at the design's step: the fast modes within 1/25 of the acceptance (the design's
    reason for |lambda_max| dt <= 0.1), and where the companion model puts them."""
    lm = mission.models[True]
    design = design_experiments(lm, TOL)
    assert design.integrators == VALIDATION_INTEGRATORS
    res = identify_modes_nonlinear(rq4a, mission.condition, lm, design=design,
                                   modes=("short_period", "roll"))
    pred = predicted_modes(lm, design.integrators, design.dt_s)
    sp, roll = res["short_period"], res["roll"]
    assert abs(sp.zeta_error) <= TOL.get("modes", "zeta_abs") / 25
    assert abs(roll.tau_error_rel) <= TOL.get("modes", "roll_tau_rel") / 25
    assert sp.identified.zeta == pytest.approx(pred["short_period"].zeta,
                                               abs=TOL.get("modes", "euler_prediction_zeta_abs"))
    assert roll.identified.tau_s == pytest.approx(pred["roll"].tau_s,
                                                  rel=TOL.get("modes", "euler_prediction_tau_rel"))


def test_four_state_phugoid_is_not_the_nonlinear_one(rq4a, mission):
    lm4 = mission.models[False]
    res = identify_modes_nonlinear(rq4a, mission.condition, lm4)
    assert res["phugoid"].omega_error_rel > 0.03   # +4.8 %: density gradient


# ---------------------------------------------------------------- envelope
@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_linearity_envelope(mission):
    points, limits = linearity_envelope(mission.sim, mission.models[True], TOL.envelope.amplitudes_deg,
                                        TOL.envelope.nrmse, size_classes(TOL)[-1], *RULES)
    by = {}
    for p in points:
        by.setdefault((p.surface, p.channel), []).append(p)
    for key, ps in by.items():
        if ps[0].amplitude_deg == 0.1:
            assert ps[0].nrmse <= TOL.nrmse("small", key[1]), key
    # the longitudinal speed channel leaves 3 % somewhere between 1 and 10 deg
    u = next(l for l in limits if l.surface == "elevator" and l.channel == "u_mps")
    assert u.amplitude_limit_deg is None or u.amplitude_limit_deg > 1.0


# ---------------------------------------------------------------- seed tables
def test_seed_tables_reproduced_where_small_perturbation(seed):
    rows = seed_table_reproduction(seed.sim, seed.models[True], TOL)
    by = {(r.table, r.quantity): r for r in rows}
    for key in [("4.9", "peak"), ("4.9", "t_peak_s"), ("4.10", "peak"), ("4.14", "peak"),
                ("4.15", "peak"), ("4.18", "peak"), ("4.18", "t_peak_s"), ("4.19", "peak"),
                ("5.7", "peak"), ("5.8", "peak"), ("5.8", "t_peak_s"), ("5.11", "peak"),
                ("5.12", "peak"), ("5.12", "t_peak_s")]:
        assert by[key].verdict == "reproduced", by[key]
    for r in rows:
        assert r.verdict in ("reproduced", "differs", "unreachable")
        if r.verdict != "reproduced":
            assert r.reason, r
        if r.table.startswith("5.") and r.quantity in ("steady", "t_settle_s"):
            assert r.verdict == "unreachable" and "spiral" in r.reason
    # the u/de phugoid peak differs by the density gradient, and the linear
    # altitude-coupled model reproduces the nonlinear value instead
    assert by[("4.4", "peak")].verdict == "differs"
    cmp_ = seed.compare("elevator", "step", 1.0)
    assert cmp_.channel("u_mps").peak_linear == pytest.approx(by[("4.4", "peak")].nonlinear, rel=0.02)


def _two_mode_free_response():
    """alpha/q-like free response of a 4.9 rad/s and a 0.9 rad/s damped pair at 120 Hz, 3 s."""
    t = np.arange(0.0, 3.0 + 1e-12, 1.0 / 120.0)
    l1, l2 = complex(-1.3, 4.9), complex(-0.2, 0.9)
    y1 = np.exp(l1.real * t) * np.cos(l1.imag * t) + 0.3 * np.exp(l2.real * t) * np.sin(l2.imag * t)
    y2 = 0.5 * np.exp(l1.real * t) * np.sin(l1.imag * t + 0.4) - 0.8 * np.exp(l2.real * t) * np.cos(l2.imag * t)
    exact = np.sort_complex(np.array([l1, l1.conjugate(), l2, l2.conjugate()]))
    return t, np.vstack([y1, y2]), exact


def test_era_roots_are_exact_on_a_closed_form_free_response():
    from rq4verify.compare.time.modefit import era_roots

    t, y, exact = _two_mode_free_response()
    roots = np.sort_complex(era_roots(t, y, 4))
    np.testing.assert_allclose(roots, exact, rtol=1e-12, err_msg="ERA roots vs the exact eigenvalues")


def test_era_roots_agree_with_control_eigensys_realization():
    """The same realization from python-control, fed the free response as an impulse response
    (a leading sample it takes as feedthrough; the same Hankel block sizes): the roots agree
    to the rounding of the Hankel SVD (1.4e-13 measured, see era_roots' Notes)."""
    import control as ct

    from rq4verify.compare.time.modefit import era_roots

    t, y, _ = _two_mode_free_response()
    ys = y / np.sqrt(np.mean(y ** 2, axis=1, keepdims=True))     # era_roots scales to unit RMS
    r = t.size // 3
    yy = np.concatenate([np.zeros((2, 1)), ys], axis=1)[:, None, :]
    sysd, _ = ct.eigensys_realization(yy, 4, m=r, n=t.size - r - 1)
    theirs = np.sort_complex(np.log(np.linalg.eigvals(sysd.A).astype(complex)) / (t[1] - t[0]))
    ours = np.sort_complex(era_roots(t, y, 4))
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, err_msg="era_roots vs control.eigensys_realization")


def test_linear_response_is_scipy_dlsim_of_the_zoh_model(rq4a):
    """linear_response's recursion (hold="zoh", JSBSim's Euler) against scipy.signal.dlsim on the
    same c2d(zoh) model, input one frame late (the documented JSBSim delay)."""
    import control as ct
    from scipy import signal as sps

    from rq4verify.compare.time.simulation import linear_response
    from rq4verify.linear.model import build_linear_model
    from rq4verify.linear.signals import column_of

    m = build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))
    dt = 1.0 / 120.0
    t = np.arange(0.0, 30.0 + 1e-9, 1.0 / 20.0)
    inp = InputSignal.from_degrees("aileron", "doublet", 0.5, width_s=2.0)
    ours = linear_response(m, [inp], t, dt, hold="zoh")
    k = np.arange(int(round(t[-1] / dt)) + 1)
    u = np.zeros((k.size, 2))
    u[:, 0] = inp.value_rad((k - 1) * dt)
    sysd = ct.c2d(m.lateral, dt, method="zoh")
    _, y, _ = sps.dlsim((sysd.A, sysd.B, sysd.C, sysd.D, dt), u)
    idx = np.rint(t / dt).astype(int)
    for j, state in enumerate(m.lateral.output_labels):
        col = column_of(state)
        np.testing.assert_allclose(ours[col].to_numpy(), np.degrees(y[idx, j]), rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(ours[col])), err_msg=col)


def test_linear_response_foh_is_scipy_lsim_of_the_interpolated_input(rq4a):
    """hold="foh" (JSBSim's AB schemes) is the exact response to the input samples joined by
    straight lines, one frame late: scipy.signal.lsim with interp=True on the same samples."""
    from scipy import signal as sps

    from rq4verify.compare.time.simulation import linear_response
    from rq4verify.linear.model import build_linear_model
    from rq4verify.linear.signals import column_of

    m = build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))
    dt = 1.0 / 120.0
    k = np.arange(2401)
    t = k * dt
    inp = InputSignal.from_degrees("aileron", "doublet", 0.5, width_s=2.0)
    ours = linear_response(m, [inp], t, dt, hold="foh")
    u = np.zeros((t.size, 2))
    u[:, 0] = inp.value_rad((k - 1) * dt)   # the runner's sample times, k dt (not t - dt)
    sys = m.lateral
    _, y, _ = sps.lsim((np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)),
                       u, t, interp=True)
    for j, state in enumerate(sys.output_labels):
        col = column_of(state)
        np.testing.assert_allclose(ours[col].to_numpy(), np.degrees(y[:, j]), rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(ours[col])), err_msg=col)


def test_first_order_hold_fits_ab3_better_than_zero_order(mission):
    """With AB3 JSBSim sees the input samples joined by straight lines (issue 12 study 2b:
    aileron-step p 0.271 % against ZOH + 1 frame, 0.083 % against FOH + 1 frame)."""
    assert mission.sim.integrators.input_hold == "foh"
    for surface, col in (("aileron", "p_dps"), ("aileron", "r_dps"), ("elevator", "q_dps")):
        inp, run = mission.run(surface, "step", 0.1)
        e = {h: compare_run(run.history, mission.sim.dt_s, [inp], mission.models[True], "x", *RULES,
                            input_hold=h).channel(col).nrmse for h in ("zoh", "foh")}
        assert e["foh"] < e["zoh"], f"{col}: {e}"


def test_windows_of_a_model_without_the_oscillatory_mode_that_sizes_them_are_refused():
    """A trim where the Dutch roll's (or the phugoid's) two roots are real (the fleet's XB-70 at
    9000 m, 311 kt): nothing sizes the window, an InputError that says so, never an AttributeError."""
    from types import SimpleNamespace

    from rq4verify.compare.time.windows import WindowRules, lateral_duration_s, longitudinal_window
    from rq4verify.errors import InputError
    rules = WindowRules(phugoid_periods=2.0, dutch_roll_periods=6.0)
    real = SimpleNamespace(modes=SimpleNamespace(dutch_roll=None, phugoid=None))
    with pytest.raises(InputError, match="no Dutch roll to size the window"):
        lateral_duration_s(real, rules)
    with pytest.raises(InputError, match="no oscillatory phugoid"):
        longitudinal_window(real, rules)
    dr = SimpleNamespace(period_s=2.5)
    assert lateral_duration_s(SimpleNamespace(modes=SimpleNamespace(dutch_roll=dr)), rules) == 15.0
