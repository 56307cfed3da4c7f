"""The same sweep, batch and uncertainty Monte Carlo give the same tables whichever executor ran them.

One process, two local processes (``spawn``) and a Dask ``LocalCluster`` of
two worker processes run the same grid / cases; the CSV tables must be equal
byte for byte (full float precision, no rounding: each point is computed
from scratch in a fresh FGFDMExec, so the arithmetic is identical). The batch
table is compared without its wall-time column.
"""

from __future__ import annotations

import pytest

from rq4verify.compare.report.run_report import write_report
from rq4verify.compare.runs.batch import load_batch_config, run_batch
from rq4verify.compare.flying.executor import ExecutorSpec, connect_dask, run_tasks
from rq4verify.compare.runs.source import AircraftSource
from rq4verify.compare.runs.sweep import run_sweep, sweep_csv
from rq4verify.linear.errors import InputError

distributed = pytest.importorskip("distributed")
pytestmark = pytest.mark.dask   # .ci/run runs them after installing the dask extra

GRID = ((3000.0, 10000.0, 15000.0), (240.0, 320.0, 400.0))


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as c:
        yield c


@pytest.fixture(scope="module")
def source():
    return AircraftSource.load(None)


def _square(x):
    return x * x


def test_run_tasks_keeps_task_order_on_every_executor(cluster):
    seen = []
    for spec in (ExecutorSpec(), ExecutorSpec(jobs=2), ExecutorSpec(scheduler=cluster.scheduler_address)):
        order = []
        out = run_tasks(_square, range(7), spec, on_result=lambda i, r: order.append(i))
        assert out == [k * k for k in range(7)], spec
        assert sorted(order) == list(range(7))
        seen.append(out)
    assert seen[0] == seen[1] == seen[2]


def test_sweep_tables_identical_on_every_executor(tmp_path, source, cluster):
    csv = {}
    for name, spec in (("serial", ExecutorSpec()), ("processes", ExecutorSpec(jobs=2)),
                       ("dask", ExecutorSpec(scheduler=cluster.scheduler_address))):
        res = run_sweep(source, *GRID, tmp_path / name, executor=spec)
        assert res.n_computed == 9 and res.executor == spec
        csv[name] = sweep_csv(res)
    assert csv["processes"] == csv["serial"]
    assert csv["dask"] == csv["serial"]
    statuses = [line.split(",")[2] for line in csv["serial"].splitlines()[1:]]
    # 400 kt needs more than full thrust at 3 and 10 km; at 15 km 240 and 320 kt need more
    # than the 20 deg of elevator; 400 kt at 15 km is Mach 0.697, above the data's envelope (0.651)
    assert statuses == ["validated", "validated", "no_trim", "validated", "validated", "no_trim",
                        "no_trim", "no_trim", "outside_data_envelope"]


def test_batch_tables_identical_on_every_executor(tmp_path, cluster):
    cfg = tmp_path / "batch.toml"
    cfg.write_text('[defaults]\ninput_set = "modes"\n'
                   '[[case]]\nid = "mission"\ncondition = "mission"\n'
                   '[[case]]\nid = "grid"\naltitude_m = [3048, 15000]\nspeed_kt = 320\n', encoding="utf-8")
    config = load_batch_config(cfg)
    tables = {}
    for name, spec in (("serial", ExecutorSpec()), ("processes", ExecutorSpec(jobs=2)),
                       ("dask", ExecutorSpec(scheduler=cluster.scheduler_address))):
        res = run_batch(config, tmp_path / name, report=write_report, executor=spec)
        tables[name] = res.to_pandas(timing=False).to_csv(index=False)
        assert (tmp_path / name / "cases" / "mission" / "report.html").is_file()
    assert tables["processes"] == tables["serial"]
    assert tables["dask"] == tables["serial"]
    assert [r for r in tables["serial"].splitlines()[1:] if ",no_trim," in r][0].startswith(
        "grid-altitude_m=15000,")


def test_fleet_tables_identical_on_every_executor(tmp_path, cluster):
    from rq4verify.compare.runs.fleet import fleet_models, run_fleet
    models = fleet_models(names=["737", "SGS"])
    tables = {}
    for name, spec in (("serial", ExecutorSpec()), ("dask", ExecutorSpec(scheduler=cluster.scheduler_address))):
        res = run_fleet(models, tmp_path / name, executor=spec)
        tables[name] = res.to_pandas(timing=False).to_csv(index=False)
        assert (tmp_path / name / "models" / "737" / "model.json").is_file()
    assert tables["dask"] == tables["serial"]
    assert [line.split(",")[2] for line in tables["serial"].splitlines()[1:]] == ["passed", "no_engine"]


def test_unreachable_scheduler_is_an_input_error():
    with pytest.raises(InputError, match="cannot connect to the Dask scheduler at 'tcp://127.0.0.1:9'"):
        connect_dask("tcp://127.0.0.1:9", timeout_s=1.0)


def test_uncertainty_draws_identical_on_every_executor(cluster):
    """One process, two local processes and the Dask cluster: the same draws table (exactly),
    summary and JSBSim draws (each draw is seeded by its index, not by the task that runs it)."""
    import pandas as pd

    from rq4verify.compare.runs.uncertainty import run_uncertainty
    from rq4verify.linear import default_aircraft
    from rq4verify.linear.flight_condition import FlightCondition
    from rq4verify.linear.uncertainty import SpreadModel

    ac = default_aircraft()
    c = FlightCondition.named(ac, "seed")
    runs = {name: run_uncertainty(ac, c, 250, SpreadModel.parse("printed"), seed=1, jsbsim=2, executor=spec)
            for name, spec in (("serial", ExecutorSpec()), ("processes", ExecutorSpec(jobs=2)),
                               ("dask", ExecutorSpec(scheduler=cluster.scheduler_address)))}
    ref = runs["serial"]
    assert ref.draws["draw"].tolist() == list(range(250))
    for name in ("processes", "dask"):
        pd.testing.assert_frame_equal(runs[name].draws, ref.draws, check_exact=True)
        assert runs[name].summary.to_dict() == ref.summary.to_dict(), name
        assert [j.modes for j in runs[name].jsbsim] == [j.modes for j in ref.jsbsim], name
    assert 0.0 < ref.summary["spiral"].probability_unstable < 1.0
