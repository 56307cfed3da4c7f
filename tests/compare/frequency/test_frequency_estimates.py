"""Frequency-domain estimates on closed-form linear systems (python-control): H1 and its random
error, drift removal, sine-stream and chirp estimates, Bode fits, the coherent band, the figures.
"""

import math

import control as ct
import numpy as np
import pytest

from rq4verify.compare.frequency import excitation as ex
from rq4verify.compare.frequency import freqresp as fr
from rq4verify.compare.frequency.bodefit import coherence_weight
from rq4verify.compare.frequency.bodefit import fit_transfer_function as _fit
from rq4verify.compare.verdicts.tolerances import default_tolerances
from rq4verify.linear.transfer import factor

TOL = default_tolerances()
#: Lines below this coherence are marked (``[frequency] coherence_min``).
CM = TOL.frequency.coherence_min


def fit_transfer_function(*args, **kw):
    """The fit with the packaged cancellation rule (``[frequency] fit_cancellation_rel``)."""
    return _fit(*args, cancellation_rel=TOL.frequency.fit_cancellation_rel, **kw)


def _simulate(sys, sig, decimate=2):
    t = sig.t_s[::decimate]
    y = ct.forced_response(sys, t, sig.values_rad[::decimate]).outputs
    return t, sig.values_rad[::decimate], np.atleast_2d(y)[0]


# --------------------------------------------------------------------------- closed form
def test_h1_first_order_lag_is_minus_3_db_and_minus_45_deg_at_its_corner():
    corner = 2.0
    lag = ct.tf([corner], [1.0, corner])
    sig = ex.multisine("elevator", 0.2, 20.0, 0.01, n_lines=30, n_periods=3, settle_periods=1,
                       extra_omega_rad_s=[corner], dt_s=1 / 240)
    t, u, y = _simulate(lag, sig, decimate=1)   # 240 Hz: forced_response's interpolation negligible
    est = fr.estimate_h1(t, u, y, sig, "theta", "elevator", coherence_min=CM)
    i = np.argmin(np.abs(est.omega_rad_s - corner))
    assert est.omega_rad_s[i] == pytest.approx(corner, rel=0.02)
    g = np.asarray(ct.frequency_response(lag, est.omega_rad_s).complex).ravel()
    np.testing.assert_allclose(20 * np.log10(np.abs(est.response)), 20 * np.log10(np.abs(g)),
                               atol=0.02, err_msg="H1 magnitude [dB] of a first-order lag")
    np.testing.assert_allclose(np.degrees(np.angle(est.response)), np.degrees(np.angle(g)),
                               atol=0.5, err_msg="H1 phase [deg] of a first-order lag")
    assert np.all(est.coherence > 0.9999)


def test_random_error_and_coherence_weight():
    # Bendat & Piersol (2010) Table 9.6: gamma^2 = 0.5, n_d = 8 -> sqrt(0.5)/(sqrt(0.5) 4) = 0.25
    assert fr.random_error([0.5], 8)[0] == pytest.approx(0.25)
    assert fr.random_error([1.0], 3)[0] == 0.0
    # CIFER weight is ~1 at perfect coherence and vanishes with it
    assert coherence_weight(1.0) == pytest.approx((1.58 * (1 - math.exp(-1))) ** 2)
    assert coherence_weight(1.0) == pytest.approx(0.9975, abs=1e-4)
    assert coherence_weight(0.0) == 0.0


def test_remove_drift_keeps_the_periodic_part():
    n_per, n_seg = 200, 3
    t = np.arange(n_per * n_seg)
    periodic = np.sin(2 * np.pi * 3 * t / n_per) + 0.3 * np.cos(2 * np.pi * 7 * t / n_per)
    drift = 1e-3 * t + 2e-6 * t ** 2
    cleaned = fr.remove_drift(periodic + drift, n_per, order=2)
    spec = np.fft.rfft(cleaned[:n_per]) / n_per
    ref = np.fft.rfft(periodic[:n_per]) / n_per
    np.testing.assert_allclose(spec[[3, 7]], ref[[3, 7]], atol=1e-9)


def test_sinestream_estimate_with_a_drifting_output():
    sys = ct.tf([4.0], [1.0, 0.8, 4.0])
    w = 1.7
    sig = ex.sinestream("rudder", w, 0.01, settle_s=20.0, n_cycles=4, dt_s=1 / 240)
    t, u, y = _simulate(sys, sig)
    y = y + 1e-3 * t + 1e-5 * t ** 2            # slow drift as from the spiral
    est = fr.estimate_h1(t, u, y, sig, "beta", "rudder", coherence_min=CM)
    g = complex(sys(1j * w))
    assert abs(est.response[0] / g - 1.0) < 2e-3
    assert est.method == "sinestream"


def test_chirp_estimate_matches_where_coherent():
    sys = ct.tf([9.0], [1.0, 1.2, 9.0])
    sig = ex.chirp("aileron", 0.5, 15.0, 0.01, sweep_s=200.0, tail_s=20.0, segment_s=60.0,
                   dt_s=1 / 240)
    t, u, y = _simulate(sys, sig)
    est = fr.estimate_h1(t, u, y, sig, "p", "aileron", coherence_min=CM)
    good = est.coherence >= 0.9
    assert good.sum() > 20
    g = np.asarray(ct.frequency_response(sys, est.omega_rad_s[good]).complex).ravel()
    err = 20 * np.log10(np.abs(est.response[good] / g))
    assert np.max(np.abs(err)) < 1.0, "Welch/Hann chirp estimate within 1 dB where gamma^2 >= 0.9"


def test_bode_fit_recovers_a_known_function_from_another_start():
    """Second-order pair, real zero and 20 ms delay; the fit starts 20 % off."""
    true = ct.tf([2.0 * 0.5, 2.0], [1.0 / 4.0 ** 2, 2 * 0.3 / 4.0, 1.0])   # K (0.5 s + 1)/[4, 0.3]
    w = np.geomspace(0.1, 20, 60)
    h = np.asarray(ct.frequency_response(true, w).complex).ravel() * np.exp(-1j * w * 0.02)
    est = fr.FrequencyResponseEstimate("theta", "elevator", w, h / fr.report_factor("theta"),
                                       np.ones_like(w), np.zeros_like(w), 10, "synthetic", CM)
    lin = factor(true, "theta", "elevator")
    fit = fit_transfer_function(est, lin, initial_scale=1.2)
    pair = next(f for f in fit.factors if f.kind == "complex")
    zero = next(f for f in fit.factors if f.kind == "real" and f.role == "zero")
    assert pair.wn_rad_s == pytest.approx(4.0, rel=1e-4)
    assert pair.zeta == pytest.approx(0.3, abs=1e-4)
    assert zero.tau_s == pytest.approx(0.5, rel=1e-4)
    assert fit.gain == pytest.approx(2.0, rel=1e-4)
    assert fit.delay_s == pytest.approx(0.02, abs=1e-5)
    assert fit.cost < 1e-6
    d = fit.to_dict()
    assert len(d["poles"]) == 2 and all(len(p) == 2 for p in d["poles"])


def test_low_coherence_points_are_marked_and_not_fitted():
    true = ct.tf([1.0], [1.0, 1.0])
    w = np.geomspace(0.1, 10, 30)
    h = np.asarray(ct.frequency_response(true, w).complex).ravel()
    h_bad = h.copy()
    h_bad[::5] *= 3.0                       # corrupted points ...
    coh = np.ones_like(w)
    coh[::5] = 0.5                          # ... flagged by low coherence
    est = fr.FrequencyResponseEstimate("theta", "elevator", w, h_bad / fr.report_factor("theta"),
                                       coh, fr.random_error(coh, 3), 3, "synthetic", CM)
    assert (~est.usable).sum() == 6
    fit = fit_transfer_function(est, factor(true, "theta", "elevator"), fit_delay=False,
                                initial_scale=1.3)
    pole = next(f for f in fit.factors if f.role == "pole")
    assert pole.tau_s == pytest.approx(1.0, rel=1e-6)
    assert fit.n_points == 24


def test_coherent_band_is_the_longest_run():
    coh = np.array([0.5, 0.95, 0.97, 0.5, 0.95, 0.96, 0.99, 0.91, 0.2])
    np.testing.assert_array_equal(fr.coherent_run(coh, 0.9), [4, 5, 6, 7])
    assert fr.coherent_run(np.zeros(4), 0.9) is None


def test_figures_have_units_legends_and_log_axes():
    from rq4verify.compare.frequency.curves import BodeCurves
    from rq4verify.compare.report.bode_plots import bode_figure, nichols_figure
    w = np.geomspace(0.1, 10, 50)
    mag = -20 * np.log10(np.sqrt(1 + w ** 2))
    ph = -np.degrees(np.arctan(w))
    c = BodeCurves("theta/elevator", "deg/deg", w, mag, ph, mag, ph, w[::5], mag[::5], ph[::5],
                   np.linspace(0.5, 1, 10), np.linspace(0.5, 1, 10) >= 0.8, [0.5, 10.0], "linear")
    fig = bode_figure(c)
    ax_m, ax_p, ax_c = fig.axes
    assert ax_m.get_xscale() == "log"
    assert "dB" in ax_m.get_ylabel() and "deg" in ax_p.get_ylabel()
    assert "rad/s" in ax_c.get_xlabel() and "coherence" in ax_c.get_ylabel()
    labels = [t.get_text() for t in ax_m.get_legend().get_texts()]
    assert {"linear", "fit", "nonlinear estimate (H1)"} <= set(labels)
    fig2 = nichols_figure(c)
    ax = fig2.axes[0]
    assert "deg" in ax.get_xlabel() and "dB" in ax.get_ylabel() and ax.get_legend() is not None


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_reused_figure_templates_give_the_bytes_of_new_figures():
    """render_figures draws each figure kind into one reused figure per process: the SVG of a
    reused figure equals that of a new one, whatever was drawn into it before (other
    curves, decades, optional lines, legend entries); and the bytes are the same on one worker
    process or two (the SVG ids are salted with a fixed string, the date left out)."""
    from functools import partial

    from rq4verify.compare.frequency.curves import BodeCurves
    from rq4verify.compare.report import style as F
    from rq4verify.compare.report.bode_plots import bode_figure, nichols_figure

    def curves(lo, hi, cd):
        w = np.geomspace(lo, hi, 60)
        mag = -20 * np.log10(np.sqrt(1 + w ** 2))
        ph = -np.degrees(np.arctan(w))
        est = np.linspace(0.3, 1, 12)
        return BodeCurves("theta/elevator", "deg/deg", w, mag, ph, mag + 1, ph - 2, w[::5],
                          mag[::5], ph[::5], est, est >= 0.8, [w[10], w[50]], "linear",
                          mag - 3 if cd else None, ph + 4 if cd else None)

    cases = [curves(0.1, 10, True), curves(0.003, 40, False), curves(0.1, 10, True)]
    from figure_checks import svg_texts
    from rq4verify.compare.flying.executor import ExecutorSpec

    fresh = [F.figure_bytes(fn(c)) for c in cases for fn in (bode_figure, nichols_figure)]
    assert "phase [deg]" in svg_texts(fresh[0]) and "phase [deg]" in svg_texts(fresh[1])
    F._TEMPLATES.clear()
    reused = [F._render(partial(fn, c)) for c in cases for fn in (bode_figure, nichols_figure)]
    assert set(F._TEMPLATES) == {"bode", "nichols"}
    assert reused == fresh
    F._TEMPLATES.clear()
    draws = {f"{fn.__name__}_{k}": partial(fn, c) for k, c in enumerate(cases)
             for fn in (bode_figure, nichols_figure)}
    on_two = F.render_figures(draws, ExecutorSpec(jobs=2))
    assert list(on_two.values()) == fresh
    F._TEMPLATES.clear()


def test_cli_rejects_bad_arguments(capsys):
    from rq4verify.compare.cli import main
    assert main(["bode", "--surfaces", "flap"]) == 2
    assert "--surfaces" in capsys.readouterr().err
    assert main(["bode", "--dt-s", "0.007"]) == 2
    assert main(["bode", "--coherence-min", "1.5"]) == 2
