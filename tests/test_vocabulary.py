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
