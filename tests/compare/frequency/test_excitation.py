"""Excitation signals: multisines (Schroeder phases), chirps, sinestreams, bands from the modes."""

import math

import numpy as np
import pytest

from rq4verify.compare.frequency import excitation as ex
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.vocabulary import short_names


@pytest.fixture(scope="module")
def mission_model(rq4a):
    return build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))


def test_schroeder_phases_flat_spectrum_closed_form():
    # Schroeder (1970) eq. 11 for equal shares: phi_k = -pi k (k - 1) / N
    n = 12
    k = np.arange(1, n + 1)
    expected = np.mod(-np.pi * k * (k - 1) / n, 2 * np.pi)
    np.testing.assert_allclose(ex.schroeder_phases(np.ones(n)), expected, atol=1e-12)


def test_schroeder_multisine_has_low_crest_factor():
    def crest(sig):
        x = sig.values_rad[:-1]
        return np.max(np.abs(x)) / np.sqrt(np.mean(x ** 2))
    # contiguous harmonics: Schroeder's classic case, crest factor ~1.7
    # (equal phases: sqrt(2 N) = 7.7)
    dense = ex.multisine("elevator", 0.1, 3.0, 0.01, n_lines=200, n_periods=1, settle_periods=0)
    assert dense.omega_rad_s.size == 31       # period rounded up to 63 s: lines 1..31
    assert crest(dense) < 2.0, f"crest factor {crest(dense):.2f}"
    # sparse log-spaced lines: Schroeder's formula is no longer optimal (~3.2, like random
    # phases) but still far below equal phases (7.6 for these 29 lines)
    sparse = ex.multisine("elevator", 0.1, 10.0, 0.01, n_lines=40, n_periods=1, settle_periods=0)
    assert crest(sparse) < 3.5, f"crest factor {crest(sparse):.2f}"


def test_multisine_is_periodic_on_harmonic_lines_with_peak_and_fade():
    sig = ex.multisine("aileron", 0.2, 15.0, math.radians(0.3), n_lines=25, n_periods=3,
                       settle_periods=2)
    n_per = int(round(sig.segment_s / sig.dt_s))
    assert abs(n_per * sig.dt_s - round(sig.segment_s)) < 1e-9      # whole seconds
    k = sig.omega_rad_s * sig.segment_s / (2 * np.pi)
    np.testing.assert_allclose(k, np.round(k), atol=1e-9, err_msg="lines are harmonics")
    assert sig.omega_rad_s.min() >= 2 * np.pi / sig.segment_s - 1e-12
    assert sig.omega_rad_s.max() <= 15.0 * 1.05
    i0 = int(round(sig.settle_s / sig.dt_s))
    periods = sig.values_rad[i0:i0 + 3 * n_per].reshape(3, n_per)
    np.testing.assert_allclose(periods[1], periods[0], atol=1e-15)
    np.testing.assert_allclose(periods[2], periods[0], atol=1e-15)
    assert sig.peak_rad == pytest.approx(math.radians(0.3), rel=1e-12)
    assert sig.values_rad[0] == 0.0, "fade-in starts from trim"
    # spectrum of one analysed period: energy only on the chosen lines
    spec = np.abs(np.fft.rfft(periods[0]))
    lines = np.round(k).astype(int)
    off = np.delete(spec, lines)
    assert off.max() < 1e-9 * spec[lines].min()


def test_chirp_sweeps_its_band_and_starts_and_ends_at_trim():
    sig = ex.chirp("rudder", 0.3, 12.0, 0.01, sweep_s=120.0, method="logarithmic", tail_s=20.0)
    assert sig.values_rad[0] == pytest.approx(0.0, abs=1e-15)
    assert np.all(sig.values_rad[sig.t_s > 120.0 + 1e-9] == 0.0)
    assert np.max(np.abs(sig.values_rad)) <= 0.01 + 1e-15
    # zero crossings: instantaneous frequency near the start and near the end of the sweep
    x, t = sig.values_rad, sig.t_s
    zc = t[1:][np.sign(x[1:]) != np.sign(x[:-1])]
    w_inst = lambda tt: 0.3 * (12.0 / 0.3) ** (tt / 120.0)  # noqa: E731  exponential sweep [rad/s]
    for a, b in ((20.0, 30.0), (112.0, 116.0)):
        half_periods = np.diff(zc[(zc > a) & (zc < b)])
        assert np.pi / half_periods.mean() == pytest.approx(w_inst(0.5 * (a + b)), rel=0.1)
    lin = ex.chirp("rudder", 0.3, 12.0, 0.01, sweep_s=120.0, method="linear")
    assert lin.kind == "chirp"
    with pytest.raises(InputError):
        ex.chirp("rudder", 0.3, 12.0, 0.01, sweep_s=10.0, method="cubic")


def test_sinestream_whole_cycles_after_settling():
    sig = ex.sinestream("elevator", 2.0, 0.01, settle_s=7.0, n_cycles=4)
    period = np.pi
    assert sig.settle_s == pytest.approx(3 * period)      # 7 s rounded up to whole cycles
    assert sig.duration_s == pytest.approx(7 * period, abs=sig.dt_s)
    assert sig.n_segments == 4 and sig.segment_s == pytest.approx(period)


def test_bad_inputs_raise_input_error():
    with pytest.raises(InputError):
        ex.multisine("flap", 0.1, 1.0, 0.01)
    with pytest.raises(InputError):
        ex.multisine("elevator", 1.0, 0.1, 0.01)
    with pytest.raises(InputError):
        ex.multisine("elevator", 0.1, 1.0, -0.01)
    with pytest.raises(InputError):   # lines above the Nyquist frequency of the step
        ex.multisine("elevator", 1.0, 500.0, 0.01, dt_s=1 / 120)


def test_channel_band_from_the_modes(mission_model):
    m = mission_model.modes
    elev = ex.channel_band(mission_model, "elevator")
    assert elev.omega_lo_rad_s == pytest.approx(m.phugoid.wn_rad_s / 10)
    assert elev.omega_hi_rad_s == pytest.approx(20.0)      # 5 x 4.94 capped at 20
    ail = ex.channel_band(mission_model, "aileron")
    assert ail.omega_lo_rad_s == pytest.approx(m.dutch_roll.wn_rad_s / 10)
    assert ail.omega_hi_rad_s == pytest.approx(5.0 / m.roll.tau_s)
    assert ail.excluded and "spiral" in ail.excluded[0], "the spiral is out of reach"


def test_scale_to_limits_keeps_the_linear_response_small(mission_model):
    import control as ct
    sig = ex.multisine("aileron", 0.06, 17.0, math.radians(1.0), n_lines=20, n_periods=2,
                       settle_periods=1)
    scaled = ex.scale_to_limits(sig, mission_model, 0.005)   # [nrmse.small] speed_rel
    assert scaled.peak_rad < sig.peak_rad
    t = scaled.t_s[::6]
    u = np.vstack([scaled.values_rad[::6], 0 * t])
    y = ct.forced_response(mission_model.lateral, t, u).outputs
    names = short_names(mission_model.lateral.output_labels)
    assert np.degrees(np.abs(y[names.index("phi")]).max()) <= ex.RESPONSE_LIMITS["phi_deg"] * 1.01
    assert np.degrees(np.abs(y[names.index("beta")]).max()) <= ex.RESPONSE_LIMITS["beta_deg"] * 1.01


def test_to_input_signal_reproduces_the_samples():
    sig = ex.multisine("rudder", 1.0, 10.0, 0.002, n_lines=8, n_periods=1, settle_periods=1)
    inp = sig.to_input_signal()
    assert inp.kind == "sampled" and inp.surface == "rudder"
    np.testing.assert_allclose(inp.value_rad(sig.t_s[::7]), sig.values_rad[::7], atol=1e-15)
