"""JSBSim's linearization of the generated RQ-4A against the analytic model (same trim)."""

import json

import numpy as np
import pytest

from rq4verify.compare.cli import main
from rq4verify.compare.linearization import compare_linearization
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.nonlinear.fdm import load_model
from rq4verify.nonlinear.linearize import central_difference, fglinearization
from rq4verify.nonlinear.trim import trim_fdm
from rq4verify.testing import mode_failures


@pytest.fixture(scope="module")
def comparisons(rq4a, tmp_path_factory):
    return {n: compare_linearization(rq4a, FlightCondition.named(rq4a, n),
                                     root_dir=tmp_path_factory.mktemp(n))
            for n in ("seed", "mission")}


@pytest.fixture(scope="module")
def body_fixed_comparisons(rq4a, tmp_path_factory):
    ac = rq4a.with_derivative_frame("body_fixed")
    return {n: compare_linearization(ac, FlightCondition.named(ac, n),
                                     root_dir=tmp_path_factory.mktemp(f"bf-{n}"))
            for n in ("seed", "mission")}


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
@pytest.mark.parametrize("name", ["seed", "mission"])
def test_modes_agree_closely_in_both_frames(comparisons, body_fixed_comparisons, frame, name):
    """The same model at the same state: every mode within 1e-5 relative in both frames.

    Measured: at most 3.1e-6 (phugoid zeta, frame-independent), lateral modes <= 1.2e-6; the
    tolerance of rq4-verify run (0.5 %, spiral 5 %) is far looser. 1e-5 guards a frame whose
    JSBSim axes (frame="STABILITY", stability-axis rates) would not be the analytic model's.
    """
    cmp = (comparisons if frame == "stability" else body_fixed_comparisons)[name]
    for d in cmp.modes + cmp.modes_altitude:
        assert d.rel_diff is not None and abs(d.rel_diff) < 1e-5, _table([d])
    if name == "mission":     # issue 10's table, on the JSBSim side
        m = cmp.jsbsim_modes
        zeta, tau = (0.1121, 2.00e4) if frame == "stability" else (0.1206, -604.0)
        assert m.dutch_roll.zeta == pytest.approx(zeta, abs=5e-5)
        assert m.spiral.tau_s == pytest.approx(tau, rel=5e-3)


def _table(diffs):
    return "\n".join(f"{d.mode}.{d.quantity}: analytic {d.analytic}, JSBSim {d.jsbsim}, "
                     f"diff {d.rel_diff}" for d in diffs)


@pytest.mark.parametrize("name", ["seed", "mission"])
def test_modes_agree(comparisons, name):
    """0.5 % on SP, phugoid, Dutch roll (omega, zeta) and roll tau; 5 % on spiral tau
    (4-state and altitude-coupled models; the table of rq4verify.testing on failure)."""
    cmp = comparisons[name]
    assert len(cmp.modes) == 8 and len(cmp.modes_altitude) == 8
    failures = mode_failures(cmp)
    assert failures is None, failures


@pytest.mark.parametrize("name", ["seed", "mission"])
def test_elements_agree(comparisons, name):
    """A and B element by element: the same model, so equal to FD/trim precision."""
    for e in comparisons[name].elements:
        # 1e-4 relative (central-difference truncation, ISA-constant and trim residuals)
        # plus 2e-6 absolute: elements such as A[beta,p] = sin(alpha_trim) carry the trim
        # alpha itself, which FGTrim fixes only to ~1e-6 rad (w-dot tolerance 1e-3 ft/s^2)
        assert e.abs_diff <= 1e-4 * abs(e.analytic) + 2e-6, e


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
def test_stability_axis_data_at_nonzero_alpha_ref_in_jsbsim(comparisons, body_fixed_comparisons,
                                                            tmp_path, frame):
    """Body axes pitched up 2 deg (stability-axis data and inertias, test_linear_model): JSBSim's
    linearization of the generated aircraft agrees with the analytic model, and its modes are the
    alpha_ref = 0 aircraft's (to FGTrim's tolerance)."""
    from test_linear_model import rotated_body_axes
    ac = rotated_body_axes().with_derivative_frame(frame)
    cmp = compare_linearization(ac, FlightCondition.named(ac, "mission"), root_dir=tmp_path)
    for d in cmp.modes:
        assert abs(d.rel_diff) < 1e-5, _table([d])
    ref = (comparisons if frame == "stability" else body_fixed_comparisons)["mission"].jsbsim_modes
    for mode, m in ref.items():
        # the same physics; each side trimmed by FGTrim to its alpha tolerance (~1e-6 rad), which
        # moves the body-fixed spiral most (measured 7.6e-6; the other modes <= 3e-7)
        rel = 1e-4 if mode == "spiral" else 1e-5
        assert getattr(cmp.jsbsim_modes, mode).eigenvalue == pytest.approx(m.eigenvalue, rel=rel), mode


def test_seed_modes_match_report_tables(comparisons):
    """Report Tables 4.1/5.1 at printed precision (tau_S at 3 significant figures, see below)."""
    m = comparisons["seed"].jsbsim_modes
    assert round(m.short_period.wn_rad_s, 2) == 7.39
    assert round(m.short_period.zeta, 2) == 0.26
    assert round(m.phugoid.wn_rad_s, 2) == 0.13
    assert round(m.phugoid.zeta, 2) == 0.15
    assert round(m.roll.tau_s, 3) == 0.131
    assert round(m.dutch_roll.wn_rad_s, 3) == 0.913
    assert round(m.dutch_roll.zeta, 3) == 0.176
    # ERRATA-style note: printed 19730 s; JSBSim gives 19720 s in the stability frame (19712 s
    # with body-fixed derivatives, more sensitive to FGTrim's alpha) and the analytic model
    # 19720 s (0.05 % below): the spiral root is a near-cancellation whose 4th digit is below the
    # printing precision of the derivatives (3 decimals), so it is checked to 3 figures.
    assert float(f"{m.spiral.tau_s:.3g}") == float(f"{19730:.3g}")
    assert m.spiral.tau_s == pytest.approx(19730.0, rel=2e-3)


def test_altitude_coupling_raises_phugoid_frequency(comparisons):
    """Density gradient: the 5-state phugoid is faster than the 4-state one (physics notes)."""
    for name, lo, hi in (("seed", 0.02, 0.04), ("mission", 0.04, 0.07)):
        c = comparisons[name]
        shift = c.jsbsim_modes_altitude.phugoid.wn_rad_s / c.jsbsim_modes.phugoid.wn_rad_s - 1
        assert lo < shift < hi, (name, shift)
        assert c.jsbsim_modes_altitude.height is not None


@pytest.fixture(scope="module")
def seed_model(rq4a, tmp_path_factory):
    model = load_model(rq4a, tmp_path_factory.mktemp("fglin"))
    trim = trim_fdm(model, FlightCondition.named(rq4a, "seed"))
    return model, trim


def test_fglinearization_alphadot_correction(seed_model):
    """Raw FGLinearization misses the alpha-dot loop in the alpha row; corrected it equals ours."""
    model, trim = seed_model
    cd = central_difference(model, trim)
    raw = fglinearization(model, trim, correct_alphadot=False)
    fixed = fglinearization(model, trim, correct_alphadot=True)
    ia = list(cd.longitudinal.state_labels).index("alpha_rad")
    # the raw alpha row is (1 + k) too large, k = Z_alphadot/(m V) ~ 8e-4 at the seed condition
    k = raw.longitudinal.A[ia, ia] / cd.longitudinal.A[ia, ia] - 1.0
    assert 7e-4 < k < 9e-4
    np.testing.assert_allclose(fixed.longitudinal.A, cd.longitudinal.A, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(fixed.lateral.A, cd.lateral.A, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(fixed.longitudinal.B, cd.longitudinal.B, rtol=1e-5, atol=1e-8)
    # the simulation is not left frozen (issue #989)
    assert model.fdm.get_delta_t() > 0.0


def test_finite_difference_step_insensitive(seed_model):
    """Quadrupling every step changes no mode by more than 1e-6 relative (spiral: 1e-5)."""
    from rq4verify.nonlinear.linearize import DEFAULT_STEPS
    model, trim = seed_model
    a = central_difference(model, trim).modes()
    b = central_difference(model, trim, steps={k: 4 * v for k, v in DEFAULT_STEPS.items()}).modes()
    for name, m in a.items():
        other = getattr(b, name)
        for q in ("wn_rad_s", "zeta", "tau_s"):
            va, vb = getattr(m, q), getattr(other, q)
            if va is not None:
                assert vb == pytest.approx(va, rel=1e-5 if name == "spiral" else 1e-6), (name, q)


def test_state_names_and_units(seed_model):
    model, trim = seed_model
    lin = central_difference(model, trim)
    assert list(lin.longitudinal.state_labels) == ["u_mps", "alpha_rad", "theta_rad", "q_rad_s"]
    assert list(lin.longitudinal_altitude.state_labels) == ["u_mps", "alpha_rad", "theta_rad", "q_rad_s", "h_m"]
    assert list(lin.lateral.state_labels) == ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]
    assert list(lin.lateral.input_labels) == ["aileron_rad", "rudder_rad"]
    # SI: the V row's theta entry is -g [m/s^2]
    assert lin.longitudinal.A[0, 2] == pytest.approx(-trim.gravity_mps2, rel=1e-6)


def test_cli_linearize_json(capsys):
    assert main(["linearize", "--condition", "seed", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(("condition", "trim", "analytic", "jsbsim")) <= set(d)
    assert set(d["analytic"]["modes"]) == set(d["jsbsim"]["modes"])
    assert d["jsbsim"]["modes"]["short_period"]["wn_rad_s"] == pytest.approx(7.394, abs=1e-3)


#: WGS84 rotation rate [rad/s] (JSBSim's FGInertial default planet).
WGS84_OMEGA_RAD_S = 7.292115e-5


@pytest.fixture(scope="module")
def earth_vs_flat(rq4a, tmp_path_factory):
    """(frame, planet, condition) -> (trim, JSBSim modes, radius to the vehicle [m]); planet True =
    generated. Both derivative frames: the spiral's shift depends on the frame."""
    from rq4verify.linear import units
    out = {}
    for frame in ("stability", "body_fixed"):
        ac = rq4a.with_derivative_frame(frame)
        for planet in (True, False):
            for name in ("seed", "mission"):
                with load_model(ac, tmp_path_factory.mktemp(f"{frame}-{name}-{planet}"),
                                planet=planet) as model:
                    trim = trim_fdm(model, FlightCondition.named(ac, name))
                    r_m = model.fdm["position/radius-to-vehicle-ft"] * units.M_PER_FT
                    out[frame, planet, name] = (trim, central_difference(model, trim).modes(), r_m)
    return out


def test_rotating_earth_shift_is_measurable(earth_vs_flat):
    """JSBSim's default rotating WGS84 Earth moves the mission trim alpha by -1.07 % and the spiral
    by +1.7 % (mission) and -9.1 % (seed) with body-fixed derivatives; in the stability frame, whose
    derivatives turn with alpha, the spiral hardly depends on the trim alpha (mission +0.6 %,
    seed +0.4 %). The README's table (Planet section) prints these numbers."""
    out = {k[1:]: v for k, v in earth_vs_flat.items() if k[0] == "body_fixed"}
    stab = {k[1:]: v for k, v in earth_vs_flat.items() if k[0] == "stability"}
    t_flat, t_rot = out[True, "mission"][0], out[False, "mission"][0]
    assert t_rot.gravity_mps2 == pytest.approx(9.7834, abs=1e-4)     # gravitation at 10 km, equator
    assert t_flat.gravity_mps2 == pytest.approx(9.8066, abs=1e-4)
    assert 100 * (t_rot.alpha_rad / t_flat.alpha_rad - 1.0) == pytest.approx(-1.07, abs=0.005)

    def shift(name, mode, q, side=out):
        a, b = getattr(side[True, name][1], mode), getattr(side[False, name][1], mode)
        return 100 * (getattr(b, q) / getattr(a, q) - 1.0)

    # (condition, mode, quantity, change [%] printed in the README, its last digit)
    for name, mode, q, pct, digit in (
            ("mission", "phugoid", "wn_rad_s", -0.46, 0.01), ("seed", "phugoid", "wn_rad_s", -0.25, 0.01),
            ("mission", "dutch_roll", "wn_rad_s", -0.018, 0.001),
            ("seed", "dutch_roll", "wn_rad_s", -0.005, 0.001),
            ("mission", "spiral", "tau_s", +1.7, 0.1), ("seed", "spiral", "tau_s", -9.1, 0.1)):
        assert shift(name, mode, q) == pytest.approx(pct, abs=digit / 2), (name, mode)
    # the stability frame (the README's unmarked cells)
    for name, mode, q, pct, digit in (
            ("mission", "phugoid", "wn_rad_s", -0.46, 0.01), ("seed", "phugoid", "wn_rad_s", -0.25, 0.01),
            ("mission", "dutch_roll", "wn_rad_s", -0.016, 0.001),
            ("seed", "dutch_roll", "wn_rad_s", -0.005, 0.001),
            ("mission", "roll", "tau_s", -0.000, 0.001), ("seed", "roll", "tau_s", -0.000, 0.001)):
        assert shift(name, mode, q, stab) == pytest.approx(pct, abs=digit / 2), (name, mode)
    for name in ("seed", "mission"):
        dz = out[False, name][1].phugoid.zeta - out[True, name][1].phugoid.zeta
        assert dz == pytest.approx(0.0004, abs=0.00005)
        assert abs(shift(name, "short_period", "wn_rad_s")) < 1e-4
        assert abs(shift(name, "roll", "tau_s")) < 0.005
    for name, pct, digit in (("mission", +0.6, 0.1), ("seed", +0.4, 0.1)):
        a, b = stab[True, name][1].spiral.tau_s, stab[False, name][1].spiral.tau_s
        assert 100 * (b / a - 1.0) == pytest.approx(pct, abs=digit / 2), name


def test_rotating_earth_effect_is_its_effective_gravity(rq4a, earth_vs_flat):
    """Over the equator heading north (the generated initial condition) the rotating Earth adds no
    Coriolis term (velocity parallel to the rotation axis): its whole effect on the modes is the
    effective gravity, gravitation (WGS84 with J2) minus the centrifugal Omega^2 r. The analytic
    model at that g reproduces JSBSim's modes on the rotating Earth as closely as it does on the
    generated planet (same trim: < 3e-6; here the analytic trim: the spiral, a near-neutral root,
    moves by FGTrim's tolerance, 0.04 % in the flat-planet comparison)."""
    from rq4verify.compare.time.simulation import model_at_trim
    for name in ("seed", "mission"):
        trim, modes, r_m = earth_vs_flat["stability", False, name]
        cond = FlightCondition.named(rq4a, name)
        g_eff = trim.gravity_mps2 - WGS84_OMEGA_RAD_S ** 2 * r_m
        assert 0.0339 < trim.gravity_mps2 - g_eff < 0.0340               # Omega^2 r [m/s^2]
        analytic = model_at_trim(rq4a, cond, trim.density_kg_m3, g_eff).modes
        for mode in ("short_period", "phugoid", "dutch_roll", "roll", "spiral"):
            a, j = getattr(analytic, mode), getattr(modes, mode)
            rel = abs(j.eigenvalue - a.eigenvalue) / abs(a.eigenvalue)
            assert rel < (1e-3 if mode == "spiral" else 1e-5), (name, mode, rel)
