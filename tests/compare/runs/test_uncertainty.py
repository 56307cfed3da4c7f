"""Uncertainty Monte Carlo of the modes (linear.uncertainty, compare.runs.uncertainty; issue 13 item 3)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest

from rq4verify.compare.cli import main
from rq4verify.compare.runs.uncertainty import draw_tasks, run_uncertainty
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.uncertainty import (MODES, STATUS_NO_TRIM, STATUS_OK, SpreadModel, draw_values,
                                          evaluate_draws)

PRINTED = SpreadModel.parse("printed")


@pytest.fixture(scope="module")
def seed_condition(rq4a):
    return FlightCondition.named(rq4a, "seed")


@pytest.fixture(scope="module")
def seed_run(rq4a, seed_condition):
    """300 printed-precision draws at the seed condition, in this process."""
    return run_uncertainty(rq4a, seed_condition, 300, PRINTED, seed=7)


def test_spread_model_parsing():
    assert SpreadModel.parse("printed") == SpreadModel("printed")
    rel = SpreadModel.parse("relative:0.05")
    assert rel.kind == "relative" and rel.relative_sigma == 0.05 and rel.label == "relative:0.05"
    for bad in ("relative:0", "relative:1.5", "relative:x", "relative:nan", "uniform", ""):
        with pytest.raises(InputError, match="--model"):
            SpreadModel.parse(bad)


def test_a_draw_depends_only_on_the_seed_and_its_index(rq4a):
    a = draw_values(rq4a, PRINTED, 3, 41)
    assert a == draw_values(rq4a, PRINTED, 3, 41)
    assert a != draw_values(rq4a, PRINTED, 3, 42) and a != draw_values(rq4a, PRINTED, 4, 41)
    # the index-th child of SeedSequence(seed).spawn, whatever the task it runs in
    child = np.random.SeedSequence(3).spawn(42)[41]
    u = np.random.Generator(np.random.PCG64(child)).uniform(-1.0, 1.0, len(a))
    key = "derivatives.lateral.Cn_beta"
    k = list(a).index(key)
    assert a[key] == pytest.approx(0.007 + 0.0005 * u[k], abs=1e-15)


def test_the_table_does_not_depend_on_the_chunking(rq4a, seed_condition):
    whole = pd.concat([evaluate_draws(t) for t in draw_tasks(rq4a, seed_condition, 40, PRINTED, 5)],
                      ignore_index=True)
    split = pd.concat([evaluate_draws(t) for t in draw_tasks(rq4a, seed_condition, 40, PRINTED, 5, chunk=7)],
                      ignore_index=True)
    pd.testing.assert_frame_equal(whole, split, check_exact=True)
    assert list(whole["draw"]) == list(range(40))


def test_printed_draws_fill_the_precision_box(rq4a, seed_run):
    d = seed_run.draws
    for name, nominal, h in (("Cn_beta", 0.007, 0.0005), ("Cm_alpha", -2.701, 0.0005), ("CY_p", 0.0, 0.0005)):
        x = d[name].to_numpy()
        assert np.all(np.abs(x - nominal) <= h * (1 + 1e-12)), name
        assert x.max() > nominal + 0.9 * h and x.min() < nominal - 0.9 * h, name
        # uniform on [-h, h]: standard deviation h / sqrt(3), within 4 sigma of its 300-draw estimate
        assert np.std(x) == pytest.approx(h / math.sqrt(3.0), rel=4 * math.sqrt(0.8 / 300))


def test_relative_draws_have_the_asked_spread(rq4a, seed_condition):
    res = run_uncertainty(rq4a, seed_condition, 300, SpreadModel.parse("relative:0.05"), seed=2)
    ratio = res.draws["CL_alpha"].to_numpy() / rq4a.longitudinal.CL_alpha - 1.0
    # the sample std of 300 Gaussian draws is within 3.5 sigma = 3.5 / sqrt(600) = 14 % of the true one
    assert np.std(ratio) == pytest.approx(0.05, rel=0.14)
    assert abs(np.mean(ratio)) < 3.5 * 0.05 / math.sqrt(300)
    assert np.all(res.draws["CY_p"] == 0.0)          # a zero derivative stays zero
    assert res.summary.n_ok == 300


def test_a_spiral_that_changes_sign_is_still_the_spiral(seed_run):
    """The seed spiral crosses neutral inside the printed precision: the draws on either side are
    named the spiral by identify_modes and by proximity to the nominal roots alike."""
    d = seed_run.draws
    re = d["spiral_re_per_s"].to_numpy()
    assert (re > 0).any() and (re < 0).any()
    assert np.all(np.abs(re) < 2e-3)                 # the slow root, both sides of zero
    assert np.all(d["roll_re_per_s"] < -7.0)          # the roll root stays the fast one
    for mode in MODES:
        assert d[f"{mode}_matches_nominal"].all(), mode
        assert seed_run.summary[mode].n_identity_conflicts == 0
    unstable = d[re > 0]
    assert np.all(unstable["spiral_tau_s"] < 0)       # tau = -1/lambda, divergent
    s = seed_run.summary["spiral"]
    assert s.probability_unstable == pytest.approx((re > 0).mean())
    assert s.quantities["tau_s"].p5 is None           # no tau percentiles across neutral
    lo, hi = s.inverse_tau_range_per_s
    assert lo < 0 < hi


def test_summary_statistics_are_those_of_the_table(seed_run):
    d = seed_run.draws
    q = seed_run.summary["dutch_roll"].quantities["wn_rad_s"]
    x = d["dutch_roll_wn_rad_s"].to_numpy()
    assert (q.mean, q.p5, q.p95) == (pytest.approx(x.mean()), pytest.approx(np.percentile(x, 5)),
                                     pytest.approx(np.percentile(x, 95)))
    nominal = build_linear_model(seed_run.aircraft, seed_run.condition).modes
    assert q.nominal == nominal.dutch_roll.wn_rad_s
    assert seed_run.summary["short_period"].level_probabilities["2"] == 1.0   # seed: Level 2 (zeta 0.265)
    for mode in MODES:
        p = seed_run.summary[mode].level_probabilities
        assert sum(p.values()) == pytest.approx(1.0)


def test_draws_without_a_trim_are_counted_not_dropped(rq4a):
    """An elevator limit at the nominal trim's need: the draws that need more do not trim."""
    c = FlightCondition.named(rq4a, "mission")
    de = abs(build_linear_model(rq4a, c).trim.elevator_rad)
    tight = dataclasses.replace(rq4a, controls=dataclasses.replace(rq4a.controls, elevator_limit_rad=de + 1e-12))
    res = run_uncertainty(tight, c, 200, PRINTED, seed=1)
    s = res.summary
    assert 0 < s.n_no_trim < 200 and s.n_ok + s.n_no_trim == 200 and s.n_error == 0
    bad = res.draws[res.draws["status"] == STATUS_NO_TRIM]
    assert len(bad) == s.n_no_trim and bad["reason"].str.contains("elevator").all()
    assert bad["short_period_wn_rad_s"].isna().all() and bad["short_period_level"].isna().all()
    assert any("elevator" in r for r in s.reasons)
    for mode in MODES:
        assert s[mode].n == s.n_ok and s[mode].quantities[
            "wn_rad_s" if mode in ("short_period", "phugoid", "dutch_roll") else "inverse_tau_per_s"].n == s.n_ok
    assert res.to_dict()["counts"] == {"samples": 200, "ok": s.n_ok, "no_trim": s.n_no_trim, "error": 0}


def test_input_errors():
    ac = __import__("rq4verify").default_aircraft()
    c = FlightCondition.named(ac, "seed")
    with pytest.raises(InputError, match="--samples"):
        run_uncertainty(ac, c, 0, PRINTED)
    with pytest.raises(InputError, match="--jsbsim"):
        run_uncertainty(ac, c, 10, PRINTED, jsbsim=11)
    with pytest.raises(InputError, match="--seed"):
        run_uncertainty(ac, c, 10, PRINTED, seed=-1)


@pytest.mark.parametrize("argv, option", [
    (["--samples", "0"], "--samples"), (["--model", "relative:2"], "--model"),
    (["--samples", "10", "--jsbsim", "11"], "--jsbsim"), (["--seed", "-3"], "--seed"),
    (["--jobs", "0"], "--jobs")])
def test_bad_arguments_exit_2_and_write_nothing(tmp_path, capsys, argv, option):
    out = tmp_path / "mc"
    assert main(["uncertainty", "--condition", "seed", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and option in err
    assert not out.exists()


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_issue_13_done_when_seed_2000_printed_seed_1(capsys):
    """`uncertainty --condition seed --samples 2000 --model printed --seed 1 --json --jsbsim 20`: the
    spiral's probability of instability strictly between 5 and 95 %, the short period's 5-95 %
    band of wn narrower than 1 %, and JSBSim agreeing with the analytic model on all 20 draws."""
    assert main(["uncertainty", "--condition", "seed", "--samples", "2000", "--model", "printed", "--seed", "1",
                 "--json", "--jsbsim", "20", "--jobs", "2"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["counts"] == {"samples": 2000, "ok": 2000, "no_trim": 0, "error": 0}
    assert 0.05 < doc["modes"]["spiral"]["probability_unstable"] < 0.95
    wn = doc["modes"]["short_period"]["quantities"]["wn_rad_s"]
    assert wn["band_5_95_fraction"] < 0.01
    assert wn["p5"] < wn["nominal"] < wn["p95"]
    j = doc["jsbsim"]
    assert j["passed"] and j["counts"]["validated"] == 20 and len(j["results"]) == 20
    assert {r["draw"] for r in j["results"]} == set(range(20))
    for w in j["worst"]:
        assert abs(w["rel_diff"]) <= w["rtol"], w
    # JSBSim checked the drawn aircraft, not the nominal one: its spiral moved with the draw
    taus = {r["draw"]: next(m["jsbsim"] for m in r["modes"] if m["mode"] == "spiral") for r in j["results"]}
    assert len({round(t) for t in taus.values()}) == 20


def test_jsbsim_agrees_on_relative_draws_at_the_mission_condition(rq4a):
    """5 % relative draws move the modes by several per cent: JSBSim still matches each drawn model."""
    c = FlightCondition.named(rq4a, "mission")
    res = run_uncertainty(rq4a, c, 4, SpreadModel.parse("relative:0.05"), seed=11, jsbsim=4)
    assert res.passed and res.jsbsim_counts()["validated"] == 4
    wn = [next(m.jsbsim for m in j.modes if (m.mode, m.quantity) == ("short_period", "wn_rad_s"))
          for j in res.jsbsim]
    nominal = build_linear_model(rq4a, c).modes.short_period.wn_rad_s
    assert max(abs(w / nominal - 1.0) for w in wn) > 0.01
    assert list(res.draws["short_period_wn_rad_s"]) == pytest.approx(wn, rel=5e-3)


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_output_folder(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main(["uncertainty", "--condition", "mission", "--samples", "120", "--seed", "4", "--jsbsim", "2",
                 "--out", str(out), "--json", "--jobs", "1"]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((out / "uncertainty.json").read_text(encoding="utf-8"))
    assert written == printed
    draws = pd.read_csv(out / "draws.csv")
    assert len(draws) == 120 and (draws["status"] == STATUS_OK).all()
    assert {"Cn_beta", "spiral_re_per_s", "short_period_level", "cap_per_g_s2"} <= set(draws.columns)
    assert len(pd.read_csv(out / "jsbsim.csv")) == 2
    from figure_checks import svg_texts
    for name in ("mode_histograms", "cap_zeta", "dutch_roll"):
        assert (out / "figures" / f"{name}.svg").stat().st_size > 10_000
        assert svg_texts(out / "figures" / f"{name}.svg")
    assert not list(out.rglob("*.tmp"))


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_rerun_over_a_folder_writes_its_files_and_removes_what_it_no_longer_writes(tmp_path, capsys):
    """A run without --jsbsim over a folder where an earlier run wrote jsbsim.csv and PNG-era
    figures (its manifest lists them): all files or none (rq4verify._io.OutputSet), the earlier
    run's files it no longer writes are removed; files this tool did not write stay."""
    from rq4verify._io import OutputSet
    out = tmp_path / "mc"
    with OutputSet(out, owned=("figures/*.png", "jsbsim.csv"), command="uncertainty") as earlier:
        earlier.write_bytes("figures/mode_histograms.png", b"old")     # an earlier run's files
        earlier.write_text("jsbsim.csv", "draw\n0\n")
    (out / "notes.txt").write_text("mine", encoding="utf-8")           # never written by this tool
    assert main(["uncertainty", "--condition", "seed", "--samples", "40", "--jobs", "1", "--out", str(out),
                 "--quiet"]) == 0
    capsys.readouterr()
    assert not (out / "jsbsim.csv").exists() and not list(out.rglob("*.png"))
    assert (out / "notes.txt").read_text(encoding="utf-8") == "mine"
    assert len(pd.read_csv(out / "draws.csv")) == 40
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["cap_zeta.svg", "dutch_roll.svg",
                                                                   "mode_histograms.svg"]


def test_text_output(capsys):
    assert main(["uncertainty", "--condition", "seed", "--samples", "50", "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "P(unstable)" in out and "spiral" in out and "50 draws" in out
