"""Results that show themselves: ``to_dataframe()``, ``_repr_html_()`` and the plot methods of the
job results and the linear model (through the report's figure code)."""

import dataclasses

import matplotlib
import numpy as np
import pytest

from rq4verify._display import CHECK_COLUMNS, MODE_COLUMNS, worst_checks
from rq4verify.compare.verdicts.checks import Check

matplotlib.use("Agg")   # the tests draw off screen (the library never picks a backend)


def test_linear_model_shows_its_trim_and_modes(mission_model):
    df = mission_model.to_dataframe()
    assert list(df.columns) == list(MODE_COLUMNS)
    assert list(df["mode"]) == [m for m, x in mission_model.modes.items() if x is not None]
    sp = df.set_index("mode").loc["short_period"]
    assert sp["wn_rad_s"] == mission_model.modes.short_period.wn_rad_s
    assert sp["eigenvalue_imag_rad_s"] == mission_model.modes.short_period.eigenvalue.imag
    page = mission_model._repr_html_()
    assert "mission (10000 m, 320 kt TAS)" in page and "short_period" in page and "alpha_deg" in page
    # text from the data file is escaped
    ac = dataclasses.replace(mission_model.aircraft, title="<script>x</script>")
    assert "<script>" not in dataclasses.replace(mission_model, aircraft=ac)._repr_html_()


def test_worst_checks_failed_then_not_judged_then_by_share_of_tolerance():
    checks = [Check("a", "s", 1.0, 10.0, "%", True), Check("b", "s", 9.0, 10.0, "%", True),
              Check("c", "s", 20.0, 10.0, "%", False), Check("d", "s", None, None, "%", False, not_judged="why")]
    assert [c.name for c in worst_checks(checks, 3)] == ["c", "d", "b"]


def test_a_comparison_without_a_condition_name_is_titled_with_the_models_condition(mission_model):
    # the API example's figure read ": elevator step 0.1 deg" (condition_name defaulted to "")
    import pandas as pd

    from rq4verify.compare.time.metrics import compare_run
    from rq4verify.compare.verdicts.time import size_classes, window_rules
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    from rq4verify.linear.signals import InputSignal
    from rq4verify.vocabulary import HISTORY_COLUMNS
    t = np.arange(0.0, 60.0, 0.05)
    history = pd.DataFrame({c: (t if c == "t_s" else np.zeros_like(t)) for c in HISTORY_COLUMNS})
    tol = default_tolerances()
    cmp_ = compare_run(history, 1 / 120, [InputSignal.from_degrees("elevator", "step", 0.1)], mission_model,
                       "4-state", size_classes(tol), window_rules(tol))
    assert cmp_.condition_name == "mission (10000 m, 320 kt TAS)"


@pytest.fixture(scope="module")
def result(rq4a, tmp_path_factory):
    from rq4verify.compare.runs.pipeline import run_validation
    from rq4verify.linear.flight_condition import FlightCondition
    return run_validation(rq4a, FlightCondition.named(rq4a, "mission"), tmp_path_factory.mktemp("work"))


@pytest.mark.slow
@pytest.mark.jsbsim
def test_validation_result_table_and_page(result):
    df = result.to_dataframe()
    assert list(df.columns) == list(CHECK_COLUMNS) and len(df) == len(result.checks) == 98
    assert set(df["status"]) == {"passed"}
    page = result._repr_html_()
    assert "PASS" in page and "98 passed" in page
    for c in worst_checks(result.checks):               # the worst checks, by name
        assert c.name in page
    assert "short_period" in page and "dutch_roll" in page and "Step metrics" in page
    modes = result.modes_dataframe().set_index("mode")
    assert modes.loc["short_period", "wn_rad_s_jsbsim"] == result.jsbsim_modes.short_period.wn_rad_s


@pytest.mark.slow
@pytest.mark.jsbsim
def test_plot_methods_draw_the_report_figures(result):
    import matplotlib.pyplot as plt
    axes = result.plot_step("elevator")
    assert isinstance(axes, np.ndarray) and len(axes) == 5              # u, alpha, theta, q, h
    assert all(a.get_ylabel() for a in axes)
    assert axes[0].figure._suptitle.get_text().startswith("mission: elevator step")
    assert len(result.plot_step("rudder", "ramp")) == 5
    bode = result.plot_bode("q", "elevator")
    assert len(bode) == 3 and bode[-1].get_xlabel() == "frequency [rad/s]"
    assert "q/elevator" in bode[0].figure._suptitle.get_text()
    with pytest.raises(KeyError, match="there are u/elevator"):
        result.plot_bode("q", "rudder")
    with pytest.raises(KeyError, match="no elevator doublet"):
        result.plot_step("elevator", "doublet")
    plt.close("all")


@pytest.mark.slow
@pytest.mark.jsbsim
def test_sweep_and_batch_results_show_themselves(tmp_path):
    from rq4verify.compare.runs.batch import load_batch_config, run_batch
    from rq4verify.compare.runs.source import AircraftSource
    from rq4verify.compare.runs.sweep import run_sweep
    sweep = run_sweep(AircraftSource.load(None), [9000.0, 10000.0], [320.0], tmp_path / "sweep")
    assert sweep.to_dataframe().equals(sweep.to_pandas()) and len(sweep.to_dataframe()) == 2
    page = sweep._repr_html_()
    assert "PASS" in page and "analytic_short_period_wn_rad_s" in page and "9000" in page
    cfg = tmp_path / "b.toml"
    cfg.write_text('[[case]]\nid = "m"\ncondition = "mission"\ninput_set = "modes"\n')
    batch = run_batch(load_batch_config(cfg), tmp_path / "batch")
    assert list(batch.to_dataframe()["case_id"]) == ["m"]
    page = batch._repr_html_()
    assert "PASS" in page and "worst_check" in page and batch.results[0].worst_check in page


@pytest.mark.slow
@pytest.mark.jsbsim
def test_sas_result_shows_its_verdict_checks_and_loops(rq4a, tmp_path):
    from rq4verify.compare.runs.sas import run_sas
    from rq4verify.linear.flight_condition import FlightCondition
    sas = run_sas(rq4a, FlightCondition.named(rq4a, "mission"), ("yaw",), work_dir=tmp_path, stages=("modes",))
    df = sas.to_dataframe()
    assert list(df.columns) == list(CHECK_COLUMNS) and len(df) == len(sas.checks) > 0
    page = sas._repr_html_()
    verdict = "PASS" if all(c.passed for c in sas.checks) else "FAIL"
    assert verdict in page and "rq4-verify SAS" in page and "mission (10000 m, 320 kt TAS)" in page
    assert "Loops and their modes" in page and "yaw" in page and "dutch_roll" in page
    summary = sas.loop_summary("yaw")
    assert f"{summary['gain_rad_per_rad_s']:.4g}"[:4] in page     # the loop's gain, in its row
    for c in worst_checks(sas.checks):                               # the worst checks, by name
        assert c.name in page
