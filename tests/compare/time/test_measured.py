"""Measurements of a JSBSim model's run (compare/time/measured.py) on closed-form histories."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from rq4verify.compare.time.measured import excited_ranges, extra_surface_share, measured_inputs


def _history():
    t = np.arange(0.0, 2.0 + 1e-9, 0.5)
    return pd.DataFrame({"t_s": t, "elevator_deg": [0.0, 1.0, 1.0, 0.5, 0.5],
                         "aileron_deg": [0.0, 0.2, 0.4, 0.4, 0.4], "rudder_deg": [0.0, -0.1, 0.0, 0.0, 0.0],
                         "lef_pos_rad": [0.0, 0.001, 0.002, 0.002, 0.002],
                         "alpha_deg": [0.0, -1.0, 2.0, 0.0, 0.0], "u_mps": [0.0, 0.5, -0.2, 0.0, 0.0]})


def test_measured_inputs_are_the_logged_surfaces_of_the_subsystem():
    h = _history()
    (elev,) = measured_inputs(h, "longitudinal")
    assert elev.surface == "elevator" and elev.kind == "sampled"
    np.testing.assert_allclose(elev.value_rad(h["t_s"].to_numpy()), np.radians(h["elevator_deg"]))
    lat = measured_inputs(h, "lateral")
    assert [i.surface for i in lat] == ["aileron", "rudder"]
    assert lat[1].value_rad(0.5) == pytest.approx(math.radians(-0.1))


def test_extra_surface_share_is_the_ratio_of_the_largest_moments():
    h = _history()
    # reference: Cm_de = -1 /rad on 1 deg at most; the leading-edge flap: dCm/dlef 2 /rad on 0.002 rad
    share = extra_surface_share(h, {"lef_pos_rad": 2.0}, "elevator_deg", -1.0)
    assert share == pytest.approx(0.004 / math.radians(1.0), rel=1e-12)
    assert extra_surface_share(h, {}, "elevator_deg", -1.0) == 0.0


def test_excited_ranges_over_the_window():
    ranges = excited_ranges(_history(), 0.5, 200.0)
    assert ranges["alpha"] == pytest.approx((math.radians(-1.0), 0.0))
    assert ranges["V"] == pytest.approx((0.0, 0.5))
    assert excited_ranges(_history(), 2.0, 200.0)["alpha"] == pytest.approx((math.radians(-1.0), math.radians(2.0)))
