"""The vocabulary's naming rule: every name carries its unit, and the unit fits the quantity."""

import pytest

from rq4verify import vocabulary as v


def test_every_declared_column_has_its_unit_in_its_name():
    for c in v.HISTORY_COLUMNS:
        assert v.unit_of(c) == v.COLUMN_UNIT[c], c
        assert v.unit_of(c + v.LINEAR_SUFFIX) == v.COLUMN_UNIT[c]
    assert [v.unit_of(c) for c in v.FREQUENCY_RESPONSE_COLUMNS] == ["rad/s", "dB", "deg", "-", "-", "-"]
    assert set(v.STEP_INFO_NAMES.values()) <= {n for n in v.STEP_INFO_NAMES.values() if v.unit_of(n)}


def test_the_model_names_carry_the_models_si_units():
    for state, name in v.MODEL_NAME_OF.items():
        expected = v.STATE_UNITS.get(state, "rad" if state in v.SURFACES else "-")
        assert v.unit_of(name) == expected, (state, name)
    # speed is u in every file: the history's u_mps is the model's u_mps
    assert v.MODEL_NAME_OF["V"] == v.COLUMN_OF_STATE["V"] == "u_mps"


@pytest.mark.parametrize("name, unit", [("t_s", "s"), ("q_rad_s", "rad/s"), ("q_dps", "deg/s"),
                                        ("analytic_short_period_wn_rad_s", "rad/s"),
                                        ("jsbsim_dutch_roll_zeta", "-"), ("n_checks", "-"),
                                        ("analytic_n_alpha_g_per_rad", "g/rad"), ("speed_kt", "kt"),
                                        ("density_kg_m3", "kg/m^3"), ("status", "label"), ("peak", "channel"),
                                        ("overshoot_pct_linear", "%")])
def test_unit_of(name, unit):
    assert v.unit_of(name) == unit


@pytest.mark.parametrize("name", ["alpha_m", "q_deg", "theta_rad_s", "u_deg", "t_m", "V", "speed",
                                  "magnitude", "phase", "rise_time"])
def test_a_name_without_its_unit_or_with_the_wrong_one_is_refused(name):
    with pytest.raises(KeyError, match=name):
        v.unit_of(name)


def test_the_live_models_carry_the_vocabulary_names():
    """One name per quantity: the python-control models the package builds are labelled as the files
    are (``u_mps``, ``alpha_rad``, ``elevator_rad``, ...), and every method that takes a channel takes
    either name."""
    import numpy as np

    import rq4verify as rq
    from rq4verify.linear.model import build_linear_model

    aircraft = rq.default_aircraft()
    cond = rq.FlightCondition.named(aircraft, "mission")
    lm = build_linear_model(aircraft, cond, altitude_coupled=True, throttle=True)
    lat = build_linear_model(aircraft, cond).lateral
    assert list(lm.longitudinal.state_labels) == ["u_mps", "alpha_rad", "theta_rad", "q_rad_s", "h_m"]
    assert list(lm.longitudinal.input_labels) == ["elevator_rad", "throttle"]
    assert list(lat.state_labels) == ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]
    assert list(lat.input_labels) == ["aileron_rad", "rudder_rad"]
    for sys in (lm.longitudinal, lat):
        for name in (*sys.state_labels, *sys.input_labels, *sys.output_labels):
            assert v.unit_of(name) in ("m/s", "rad", "rad/s", "m", "-"), name
            assert v.model_name(v.short_name(name)) == name
    for short, label in (("alpha", "alpha_rad"), ("u", "u_mps"), ("q", "q_rad_s"), ("h", "h_m")):
        a = lm.transfer_function(short, "elevator")
        b = lm.transfer_function(label, "elevator_rad")
        np.testing.assert_array_equal(a.num[0][0], b.num[0][0])
        assert lm.factored(label, "elevator_rad").name == lm.factored(short, "elevator").name
    assert v.model_name("u") == v.model_name("V") == "u_mps" and v.short_name("u_mps") == "V"
