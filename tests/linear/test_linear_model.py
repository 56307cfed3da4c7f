"""The closed-form linear models: Jacobians, approximations, trims, consistency."""

import math

import control as ct
import numpy as np
import pytest

from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, reference_model, trim_analytic
from rq4verify.linear.errors import TrimError
from rq4verify.linear.transfer import ALL_PAIRS
from rq4verify.linear.units import isa_density_kg_m3
from rq4verify.vocabulary import model_name

from eom_reference import jacobian, lateral_rates, longitudinal_rates

CONDITIONS = [("seed", 3048.0, 320.0), ("mission", 10000.0, 320.0), ("low_slow", 6000.0, 220.0)]


@pytest.fixture(scope="module", params=CONDITIONS, ids=[c[0] for c in CONDITIONS])
def model(request, rq4a):
    _, h, v = request.param
    return build_linear_model(rq4a, FlightCondition.from_isa(h, v))


def test_trim_is_an_equilibrium(rq4a, model):
    t = model.trim
    x = [t.condition.speed_mps, t.alpha_rad, t.theta_rad, 0.0]
    rates = longitudinal_rates(rq4a, t, x, t.elevator_rad)
    # accelerations of a converged trim: far below anything a mode would show
    np.testing.assert_allclose(rates, 0.0, atol=1e-9, err_msg="V', alpha', theta', q' at trim")


@pytest.mark.parametrize("coupled", [False, True], ids=["4-state", "altitude-coupled"])
def test_longitudinal_jacobian_matches_central_differences(rq4a, model, coupled):
    t = model.trim
    lm = build_linear_model(rq4a, t.condition, altitude_coupled=coupled)
    x0 = [t.condition.speed_mps, t.alpha_rad, t.theta_rad, 0.0] + ([t.condition.altitude_m] if coupled else [])
    f = lambda x, u: longitudinal_rates(rq4a, t, x, u[0], altitude_coupled=coupled)
    A, B = jacobian(f, x0, [t.elevator_rad], steps=[1e-3, 1e-6, 1e-6, 1e-6, 1.0][:len(x0)])
    # central differences of a smooth function: truncation ~h^2, rounding ~eps/h
    np.testing.assert_allclose(lm.longitudinal.A, A, rtol=1e-6, atol=1e-9, err_msg="A_lon")
    np.testing.assert_allclose(lm.longitudinal.B, B, rtol=1e-6, atol=1e-9, err_msg="B_lon")


def _variant(rq4a, alpha_ref_deg, axes):
    """The RQ-4A data with another reference alpha and derivative axes (same numbers)."""
    import copy
    import tomllib
    from importlib import resources

    from rq4verify.linear.aircraft_data import parse_aircraft
    doc = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml")
                        .read_text(encoding="utf-8"))
    doc = copy.deepcopy(doc)
    doc["reference"]["alpha_deg"]["value"] = alpha_ref_deg
    doc["derivatives"]["axes"] = axes
    del doc["derivatives"]["frame"]
    return parse_aircraft(doc, f"rq4a alpha_ref {alpha_ref_deg} deg, {axes} axes")


VARIANTS = {"rq4a": None, "alpha_ref_2deg_stability_axes": (2.0, "stability"),
            "alpha_ref_2deg_body_axes": (2.0, "body")}


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_lateral_jacobian_matches_central_differences(rq4a, model, frame, variant):
    """Both derivative frames, stability- and body-axis data, alpha_ref = 0 and 2 deg."""
    ac = rq4a if VARIANTS[variant] is None else _variant(rq4a, *VARIANTS[variant])
    ac = ac.with_derivative_frame(frame)
    lm = build_linear_model(ac, model.trim.condition)
    t = lm.trim
    f = lambda x, u: lateral_rates(ac, t, x, u[0], u[1], frame=frame)
    A, B = jacobian(f, np.zeros(5), np.zeros(2), steps=[1e-6] * 5)
    np.testing.assert_allclose(lm.lateral.A, A, rtol=1e-6, atol=1e-10, err_msg="A_lat")
    np.testing.assert_allclose(lm.lateral.B, B, rtol=1e-6, atol=1e-10, err_msg="B_lat")


def rotated_body_axes(alpha_ref_deg: float = 2.0):
    """The RQ-4A with its body axes pitched up by alpha_ref: the same aircraft, described differently.

    The derivatives stay stability-axis ones (relative to the velocity), the inertias are given
    in those stability axes (rotated to the new body axes by the loader) and the thrust line is
    tilted back by the same angle, so relative to the air nothing changes.
    """
    import tomllib
    from importlib import resources

    from rq4verify.linear.aircraft_data import parse_aircraft
    doc = tomllib.loads(resources.files("rq4verify.linear").joinpath("data/rq4a.toml")
                        .read_text(encoding="utf-8"))
    doc["reference"]["alpha_deg"]["value"] = alpha_ref_deg
    doc["mass"]["axes"] = "stability"
    doc["propulsion"]["thrust_angle_deg"]["value"] = -alpha_ref_deg
    return parse_aircraft(doc, f"rq4a, body axes pitched up {alpha_ref_deg} deg")


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
@pytest.mark.parametrize("name", ["seed", "mission"])
def test_rotating_the_body_axes_changes_nothing(rq4a, frame, name):
    """Stability-axis data at alpha_ref = 2 deg with stability-axis inertias, rotated by the loader
    and the model: the modes are those of the alpha_ref = 0 file to rounding (measured 4e-13)."""
    c = FlightCondition.named(rq4a, name)
    a = build_linear_model(rq4a.with_derivative_frame(frame), c)
    b = build_linear_model(rotated_body_axes().with_derivative_frame(frame), c)
    assert b.trim.alpha_rad == pytest.approx(a.trim.alpha_rad + math.radians(2.0), abs=1e-12)
    for mode, m in a.modes.items():
        assert getattr(b.modes, mode).eigenvalue == pytest.approx(m.eigenvalue, rel=1e-10), mode


def test_frames_agree_at_the_reference_alpha(rq4a):
    """At alpha = alpha_ref the two frames are the same model (seed: trim alpha = alpha_ref = 0)."""
    c = FlightCondition.named(rq4a, "seed")
    a = build_linear_model(rq4a.with_derivative_frame("stability"), c)
    b = build_linear_model(rq4a.with_derivative_frame("body_fixed"), c)
    np.testing.assert_allclose(a.lateral.A, b.lateral.A, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(a.lateral.B, b.lateral.B, rtol=1e-12, atol=1e-15)


def test_frames_differ_away_from_the_reference_alpha(rq4a):
    """Mission condition, trim alpha 1.76 deg: the frame decides the spiral (issue 10's table)."""
    c = FlightCondition.named(rq4a, "mission")
    s = build_linear_model(rq4a.with_derivative_frame("stability"), c).modes
    b = build_linear_model(rq4a.with_derivative_frame("body_fixed"), c).modes
    assert s.dutch_roll.wn_rad_s == pytest.approx(0.6216, abs=5e-5)
    assert s.dutch_roll.zeta == pytest.approx(0.1121, abs=5e-5)
    assert s.spiral.tau_s == pytest.approx(2.00e4, rel=5e-3)
    assert b.dutch_roll.wn_rad_s == pytest.approx(0.6223, abs=5e-5)
    assert b.dutch_roll.zeta == pytest.approx(0.1206, abs=5e-5)
    assert b.spiral.tau_s == pytest.approx(-604.0, abs=0.5)
    # the longitudinal model does not depend on the frame
    assert s.short_period.eigenvalue == b.short_period.eigenvalue
    assert s.phugoid.eigenvalue == b.phugoid.eigenvalue


def test_seed_condition_trims_exactly_at_reference(rq4a):
    t = trim_analytic(rq4a, FlightCondition.named(rq4a, "seed"))
    assert abs(t.alpha_rad - rq4a.reference.alpha_rad) < 1e-12
    assert abs(t.elevator_rad) < 1e-12
    assert t.CL == pytest.approx(0.154, abs=1e-3)
    assert t.CL == pytest.approx(0.15405, abs=1e-5)   # W/(q S) at 10,000 ft, 320 kt TAS


def test_mission_condition_needs_twice_the_lift_coefficient(rq4a):
    t = trim_analytic(rq4a, FlightCondition.named(rq4a, "mission"))
    assert t.CL == pytest.approx(0.336, abs=2e-3)
    # the trim elevator (nose-up, negative) costs lift that alpha must make up:
    # alpha - alpha_ref = (C_L - C_L,ref - C_Lde de) / C_Lalpha at V = V_ref
    lon = rq4a.longitudinal
    expected = (t.CL - 0.15405 - lon.CL_de * t.elevator_rad) / lon.CL_alpha
    assert t.alpha_rad == pytest.approx(expected, abs=2e-6)
    assert math.degrees(t.alpha_rad) == pytest.approx(1.76, abs=0.01)
    assert math.degrees(t.elevator_rad) == pytest.approx(-7.08, abs=0.01)


@pytest.mark.parametrize("altitude_m,speed_kt,reason", [
    (10000.0, 60.0, "C_L"), (10000.0, 600.0, "thrust")])
def test_impossible_trims_fail_with_a_reason(rq4a, altitude_m, speed_kt, reason):
    with pytest.raises(TrimError, match=reason):
        trim_analytic(rq4a, FlightCondition.from_isa(altitude_m, speed_kt))


def test_reference_model_equals_trimmed_model_where_weight_balances(rq4a):
    """At the anchor (seed) condition both linearization points coincide."""
    c = FlightCondition.named(rq4a, "seed")
    a, b = build_linear_model(rq4a, c), reference_model(rq4a, c)
    for name, m in a.modes.items():
        ref = getattr(b.modes, name)
        # only C_L differs: 0.15405 (anchored) vs 0.154 printed, 0.03 %
        assert m.eigenvalue.real == pytest.approx(ref.eigenvalue.real, rel=3e-3), name
        assert m.eigenvalue.imag == pytest.approx(ref.eigenvalue.imag, rel=1e-3), name


def test_short_period_approximation(model):
    """Two-state (alpha, q) short-period approximation: error of order (w_p/w_sp)^2."""
    A = np.asarray(model.longitudinal.A)
    sp = np.linalg.eigvals(A[1:4:2, 1:4:2])     # alpha, q rows/cols
    wn = abs(sp[0])
    zeta = -sp[0].real / wn
    full = model.modes.short_period
    ratio = (model.modes.phugoid.wn_rad_s / full.wn_rad_s) ** 2
    assert wn == pytest.approx(full.wn_rad_s, rel=max(20 * ratio, 2e-3))
    assert zeta == pytest.approx(full.zeta, rel=0.02)


def test_phugoid_residualized_approximation(model):
    """Quasi-static short period (alpha', q' = 0) leaves the phugoid in (V, theta)."""
    A = np.asarray(model.longitudinal.A)
    slow, fast = [0, 2], [1, 3]
    Ar = A[np.ix_(slow, slow)] - A[np.ix_(slow, fast)] @ np.linalg.solve(A[np.ix_(fast, fast)],
                                                                       A[np.ix_(fast, slow)])
    lam = np.linalg.eigvals(Ar)
    full = model.modes.phugoid
    assert abs(lam[0]) == pytest.approx(full.wn_rad_s, rel=0.02)
    assert -lam[0].real / abs(lam[0]) == pytest.approx(full.zeta, abs=0.02)


def test_roll_mode_single_degree_of_freedom(rq4a, model):
    """tau_R ~ -I_x-hat/C_lp * b/(2U) = -Ix/L_p; Dutch-roll coupling and Ixz make it a few % off."""
    c = model.condition
    Lp = c.dynamic_pressure_Pa * rq4a.geometry.wing_area_m2 * rq4a.geometry.span_m * rq4a.lateral.Cl_p \
        * rq4a.geometry.span_m / (2 * c.speed_mps)
    tau = -rq4a.mass.Ixx_kg_m2 / Lp
    assert tau == pytest.approx(model.modes.roll.tau_s, rel=0.05)


@pytest.mark.parametrize("output,input", ALL_PAIRS)
def test_transfer_function_equals_state_space(model, output, input):
    sys = model.longitudinal if input == "elevator" else model.lateral
    state = "V" if output == "u" else output
    tf = model.transfer_function(output, input)
    i, j = sys.output_labels.index(model_name(state)), sys.input_labels.index(model_name(input))
    for s in (0.05j, 0.7j, 3.0 + 2.0j, 20.0j):
        g_ss = (np.asarray(sys.C) @ np.linalg.solve(s * np.eye(sys.nstates) - np.asarray(sys.A),
                                                    np.asarray(sys.B)))[i, j]
        assert complex(tf(s)) == pytest.approx(g_ss, rel=1e-7, abs=1e-12), f"{output}/{input} at s={s}"


@pytest.mark.parametrize("output,input", ALL_PAIRS)
def test_factored_form_rebuilds_the_function(model, output, input):
    f = model.factored(output, input)
    tf = model.transfer_function(output, input, units="report")

    def product(role, s):
        val = 1.0 + 0j
        for x in f.factors:
            if x.role != role:
                continue
            if x.kind == "origin":
                val *= s
            elif x.kind == "real":
                val *= x.tau_s * s + 1.0
            else:
                val *= (s / x.wn_rad_s) ** 2 + 2 * x.zeta * s / x.wn_rad_s + 1.0
        return val

    for s in (0.01j, 0.5j, 5.0j):
        rebuilt = f.gain * product("zero", s) / product("pole", s)
        assert rebuilt == pytest.approx(complex(tf(s)), rel=1e-6), f"{f.name} at s={s}"


def test_altitude_coupling_raises_phugoid_frequency(rq4a):
    """Density gradient stiffens the phugoid (shared/notes/physics-notes.md: a few %)."""
    for name, low, high in (("seed", 0.02, 0.05), ("mission", 0.035, 0.07)):
        c = FlightCondition.named(rq4a, name)
        w4 = build_linear_model(rq4a, c).modes.phugoid.wn_rad_s
        w5 = build_linear_model(rq4a, c, altitude_coupled=True).modes.phugoid.wn_rad_s
        assert low < w5 / w4 - 1.0 < high, name


def test_printed_table_density_at_10000_ft():
    # ISA tables list geopotential altitude: 0.9046 kg/m^3 at 10,000 ft (report's value)
    assert isa_density_kg_m3(3048.0, geopotential=True) == pytest.approx(0.9046, abs=5e-5)
    # geometric altitude as JSBSim: 0.413510 here, 0.4135122 in JSBSim (its rounder constants)
    assert isa_density_kg_m3(10000.0) == pytest.approx(0.413512, abs=3e-6)
