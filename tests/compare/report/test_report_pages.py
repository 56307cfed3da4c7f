"""The report pages without a browser (issue 25): folds, check links, the Data section, the
interactive figures' specs and where their library lives (one copy per folder of pages).

The headless-browser checks of the same pages (label size, zoom, search) are
``test_report_browser.py`` (slow).
"""

from __future__ import annotations

import json
import math
import re
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from rq4verify.compare.report import gallery, interactive
from rq4verify.compare.report.html import LONG_TABLE_ROWS, markdown_page
from rq4verify.linear.flight_condition import FlightCondition


def test_a_long_table_folds_with_its_footnotes_and_check_rows_get_ids():
    rows = [f"| c.{i} | 1 | PASS | [1] |" for i in range(LONG_TABLE_ROWS + 1)]
    md = "\n".join(["# t", "", "banner", "", "## A", "", "<!-- fold: a: 13 checks and their notes -->",
                    "| check | value | verdict | note |", "|---|---|---|---|", *rows, "",
                    "- [1] the note", "<!-- /fold -->", "", "## B", "", "after"])
    page = markdown_page(md, "t", {}, "pass", static=True)
    fold = re.search(r"<details><summary>a: 13 checks and their notes</summary>(.*?)</details>", page, re.S)
    assert fold, page
    assert "<li>[1] the note</li>" in fold.group(1)            # the note folds with its table
    assert fold.group(1).count("<details>") == 0                # the table inside does not fold again
    assert page.count("<tr id='check-c-") == LONG_TABLE_ROWS + 1
    assert "<p>after</p>" in page.split("</details>", 1)[1]
    assert "<script" not in page


def test_file_links_and_anchors_in_cells_but_no_parent_paths():
    md = "# t\n\nbanner\n\n## A\n\n[data](histories/x.csv) [fig](#fig-a) [up](../secret) [abs](/etc/passwd)\n"
    page = markdown_page(md, "t", {}, "pass", static=True)
    assert "<a href='histories/x.csv'>data</a>" in page and "<a href='#fig-a'>fig</a>" in page
    assert "href='../secret'" not in page and "href='/etc/passwd'" not in page


def test_check_figure_and_data_file():
    figs = {"modes", "time_elevator_step", "bode_q_elevator", gallery.MARGINS_FIGURE}
    files = {"summary.json", "histories/elevator_step.csv", "histories/frequency_response_q_elevator.csv"}
    assert gallery.check_figure("time.elevator_step.q_dps.nrmse", figs) == "time_elevator_step"
    assert gallery.check_figure("bode_fit.q_elevator.short_period.zeta", figs) == "bode_q_elevator"
    assert gallery.check_figure("modes_altitude_coupled.roll.tau_s", figs) == "modes"
    assert gallery.check_figure("trim.alpha_deg", figs) == gallery.MARGINS_FIGURE
    assert gallery.check_figure("time.rudder_step.r_dps.nrmse", figs) == gallery.MARGINS_FIGURE   # not drawn
    assert gallery.check_data_file("time.elevator_step.q_dps.nrmse", files) == "histories/elevator_step.csv"
    assert gallery.check_data_file("bode.q_elevator.max_mag_error_db", files) == \
        "histories/frequency_response_q_elevator.csv"
    assert gallery.check_data_file("identified.roll.tau_s", files) == "summary.json"


def test_data_section_reads_the_columns_from_the_files():
    files = {"histories/x_step.csv": "t_s,q_dps,alpha_deg_linear,magnitude_db,omega_rad_s,coherence\n0,1,2,3,4,5\n",
             "summary.json": json.dumps({"checks": [], "passed": True}), "report.html": None}
    lines = gallery.data_section_lines(files)
    text = "\n".join(lines)
    assert "t_s [s], q_dps [deg/s], alpha_deg_linear [deg], magnitude_db [dB], omega_rad_s [rad/s], " \
           "coherence [-]" in text
    assert "keys: checks, passed" in text and "[report.html](report.html)" in text
    assert lines[1] == "## Data"


def _comparison(t_end_s=300.0, dt_s=0.05):
    t = np.arange(0.0, t_end_s + dt_s / 2, dt_s)
    y = np.exp(-t / 1.1) * np.sin(4.9 * t) + 0.01 * np.sin(0.1 * t)
    df = pd.DataFrame({"t_s": t, "q_dps": y})
    ch = SimpleNamespace(channel="q_dps", nrmse=0.0015, window=SimpleNamespace(end_s=250.0, limited_by="record"))
    return SimpleNamespace(channels=(ch,), linear=df, nonlinear=df * 1.0, model_label="altitude-coupled",
                           condition_name="", label="elevator step 0.1 deg")


def test_time_spec_opens_on_the_transient_with_the_whole_record_one_click_away():
    cmp = _comparison()
    spec = interactive.time_comparison_spec(cmp, 5.6)
    lay = spec["layout"]
    assert lay["xaxis"]["range"] == [0.0, 5.6] and lay["title"]["text"] == "elevator step 0.1 deg"   # no ': '
    (menu,) = lay["updatemenus"]
    assert [b["label"] for b in menu["buttons"]] == ["transient 0–5.6 s", "whole record"]
    assert menu["buttons"][1]["args"][0] == {"xaxis.autorange": True, "yaxis.autorange": True}
    assert "NRMSE 0.15 %" in interactive.spec_texts(spec)
    x = spec["data"][0]["x"]
    # every sample of the opening window (x 1.5), the rest in min-max buckets
    assert sum(v <= 5.6 * 1.5 for v in x) == int(5.6 * 1.5 / 0.05) + 1
    assert len(x) < 1500 and x[-1] == 300.0
    y = np.array(spec["data"][0]["y"])
    assert y.max() == pytest.approx(cmp.nonlinear["q_dps"].max(), rel=1e-4)
    text = interactive.spec_json(spec)
    assert "</" not in text and json.loads(text)["layout"]["height"] == lay["height"]


def test_decimate_keeps_every_peak():
    t = np.linspace(0.0, 100.0, 20001)
    y = np.sin(t) * (t > 10)
    y[15000] = 7.0                     # a spike in the tail
    td, yd = interactive.decimate(t, y, 10.0, max_tail=300)
    assert len(td) < 2001 + 310 and yd.max() == 7.0 and yd.min() == pytest.approx(-1.0, abs=1e-3)
    assert np.all(np.diff(td) > 0)


def test_transient_window_from_the_fastest_mode(rq4a):
    from rq4verify.linear.model import build_linear_model
    model = build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))
    sp, dr = model.modes.short_period, model.modes.dutch_roll
    w = interactive.transient_window_s(model.modes, "elevator", 290.0)
    assert w == pytest.approx(max(5 * sp.tau_s, 2 * sp.period_s)) and 5.0 < w < 6.0   # 5 x 1.116 s
    lat = interactive.transient_window_s(model.modes, "rudder", 60.0)
    assert lat == pytest.approx(max(5 * model.modes.roll.tau_s, 2 * dr.period_s))
    assert interactive.transient_window_s(model.modes, "elevator", 3.0) == 3.0      # at most the record


@pytest.fixture(scope="module")
def linearization_result(rq4a, tmp_path_factory):
    from rq4verify.compare.runs.pipeline import run_validation
    return run_validation(rq4a, FlightCondition.named(rq4a, "mission"), tmp_path_factory.mktemp("work"),
                          stages=("audit", "linear", "xml", "trim", "linearization"))


def test_interactive_and_static_folders(linearization_result, tmp_path):
    from rq4verify.compare.report.run_report import write_report
    w = write_report(linearization_result, tmp_path / "i")
    page = w["html"].read_text(encoding="utf-8")
    assert w["plotly"].name == "plotly.min.js" and w["plotly"].stat().st_size > 1_000_000
    assert "<script defer src='plotly.min.js'></script>" in page and "cdn" not in page.lower()
    assert "id='spec-check-margins'" in page                       # the margins figure, interactive
    assert "## Data" in w["markdown"].read_text() and "[plotly.min.js](plotly.min.js)" in w["markdown"].read_text()
    s = write_report(linearization_result, tmp_path / "i", static=True)      # over the same folder
    assert "<script" not in s["html"].read_text(encoding="utf-8")
    assert not (tmp_path / "i" / "plotly.min.js").exists()          # removed with the interactive page
    assert s["figure:check_margins"].stat().st_size > 10_000
    assert (tmp_path / "i" / "figures" / "check_margins.svg").is_file()


def test_batch_folder_holds_one_copy_of_the_library(tmp_path):
    from rq4verify.compare.report.batch_report import CASE_PLOTLY_SRC, case_report_writer, write_batch
    from rq4verify.compare.runs.batch import load_batch_config, run_batch
    cfg = tmp_path / "b.toml"
    cfg.write_text('[defaults]\ninput_set = "modes"\n[[case]]\nid = "a"\ncondition = "seed"\n'
                   '[[case]]\nid = "b"\ncondition = "mission"\n', encoding="utf-8")
    out = tmp_path / "out"
    res = run_batch(load_batch_config(cfg), out, report=case_report_writer())
    written = write_batch(res, out)
    assert CASE_PLOTLY_SRC == "../../plotly.min.js"
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("plotly.min.js")) == ["plotly.min.js"]
    assert written["plotly"] == out / "plotly.min.js"
    for case in ("a", "b"):
        page = (out / "cases" / case / "report.html").read_text(encoding="utf-8")
        assert f"src='{CASE_PLOTLY_SRC}'" in page
    res = run_batch(load_batch_config(cfg), out, report=case_report_writer(static=True))   # reused: same pages
    assert "plotly" in write_batch(res, out)


def test_margin_rows_skip_the_not_judged():
    from rq4verify.compare.verdicts.checks import Check
    ks = [Check("a.x", "trim", 0.5, 1.0, "deg", True), Check("b.y", "time_domain", None, 1.0, "%", False,
                                                             not_judged="beyond every class")]
    rows = gallery.margin_rows(ks)
    assert rows[0] == ("trim", "a.x", 50.0, "passed") and rows[1][2] is None and rows[1][3] == "not_judged"
    spec = interactive.margins_spec(rows)
    assert "1 not judged" in spec["layout"]["title"]["text"]
    assert all(math.isfinite(v) for tr in spec["data"] for v in tr["y"])


def test_run_and_batch_take_static():
    from rq4verify.compare.cli import build_parser
    p = build_parser()
    assert p.parse_args(["run", "--static"]).static and not p.parse_args(["run"]).static
    assert p.parse_args(["batch", "x.toml", "--static"]).static
