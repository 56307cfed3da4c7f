"""The seed report's step tables measured with python-control's step_info, as the runs' step
metrics are, beside the exact recomputation of ``rq4-verify seed`` (tests/compare/reference/test_seed.py)."""

import pytest

from rq4verify.compare.cli import main
from rq4verify.compare.reference.stepinfo import seed_step_info


@pytest.fixture(scope="module")
def cells():
    return {(r.table, r.quantity): r for r in seed_step_info()}


def test_every_printed_step_cell_is_measured(cells):
    from rq4verify.compare.reference.tables import seed_entries
    assert set(cells) == {(e.table, e.quantity) for e in seed_entries("step")}
    assert len(cells) == 34


@pytest.mark.parametrize("table", ["4.4", "4.9", "4.14"])
def test_longitudinal_settling_times_and_steady_values_reproduce_the_report(cells, table):
    # the report's criterion is step_info's: the 2 % band of the final value (Tables 4.4, 4.9, 4.14)
    for q in ("t_settle_s", "steady"):
        c = cells[(table, q)]
        assert c.agrees, c.note
        # and the same number as the exact recomputation, to the grid (0.08 s at 200 s)
        assert c.step_info == pytest.approx(c.exact, abs=0.1 if q == "t_settle_s" else 1e-9)


@pytest.mark.parametrize("table", ["4.9", "4.14"])
def test_overshoot_and_peak_magnitude_reproduce_the_report(cells, table):
    for q in ("Mp_pct", "peak"):
        c = cells[(table, q)]
        assert c.agrees, c.note
    assert cells[(table, "peak")].step_info == pytest.approx(abs(cells[(table, "peak")].exact), rel=1e-4)


def test_the_coarse_grid_errata_are_the_same_in_step_info(cells):
    # ERRATA of test_seed.py: printed peak times are grid samples; step_info finds the true extremes
    for table, t_true in (("4.4", 24.4036), ("4.9", 0.4357), ("4.14", 13.423), ("4.18", 0.2270)):
        c = cells[(table, "t_peak_s")]
        assert c.exact_verdict == "erratum" and not c.agrees
        assert c.step_info == pytest.approx(t_true, abs=2e-3)


def test_the_nonminimum_phase_peak_is_a_different_definition(cells):
    # the report's r/da "peak" is the initial opposite extreme (-1.02 deg/s); step_info's Peak the
    # largest |y|, the spiral's static gain ~4210 deg/s: the definitions differ, the note says so
    c = cells[("5.7", "peak")]
    assert not c.agrees and c.step_info == pytest.approx(4210.8, rel=1e-3)
    assert "largest |y|" in c.note
    assert cells[("5.7", "steady")].agrees and cells[("5.15", "t_settle_s")].agrees


@pytest.mark.slow   # > 3 s of CPU: the fast suite stays within 3 min on 2 cores
def test_cli_step_info_json(capsys):
    import json
    assert main(["seed", "--step-info", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc) == 34 and {"table", "quantity", "printed", "step_info", "exact", "agrees"} <= set(doc[0])
    assert sum(r["agrees"] for r in doc) == 20
