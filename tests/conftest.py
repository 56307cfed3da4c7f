import os
import sys
import tempfile
from pathlib import Path

import pytest

from rq4verify.linear import default_aircraft
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.sas_design import design_sas

# the tests mirror the package (tests/linear/, tests/compare/time/, ...); their shared helpers
# (figure_checks, eom_reference, import_graph, cr2144, test_aircraft_data_writer's TOML writer)
# are imported by name from any folder, as are the command tests' (test_faults's CLI runner,
# hardening_cases), so that tests/compare/runs/test_cache.py also runs on its own
_TESTS = Path(__file__).resolve().parent
for _p in (_TESTS, _TESTS / "linear", _TESTS / "compare" / "commands"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))


@pytest.fixture(scope="session")
def rq4a():
    """The embedded RQ-4A data set."""
    return default_aircraft()


@pytest.fixture(scope="session", autouse=True)
def no_leaked_temp_dirs(tmp_path_factory):
    """The suite leaves no ``rq4verify-*`` directory in the temporary folder (issue 17).

    Every test and every command it starts (subprocesses inherit TMPDIR) gets a
    temporary folder of its own for the session; at the end it must hold no
    directory made by :mod:`rq4verify._tempdirs`. Tests that kill a process
    with SIGKILL on purpose give that process a TMPDIR of their own.
    """
    folder = tmp_path_factory.mktemp("system-tmp")
    saved_env, saved_tempdir = os.environ.get("TMPDIR"), tempfile.tempdir
    os.environ["TMPDIR"] = str(folder)
    tempfile.tempdir = None              # re-read TMPDIR
    try:
        yield Path(folder)
    finally:
        from rq4verify._tempdirs import PREFIX
        if saved_env is None:
            os.environ.pop("TMPDIR", None)
        else:
            os.environ["TMPDIR"] = saved_env
        tempfile.tempdir = saved_tempdir
        import gc
        gc.collect()                     # objects a test dropped run their finalizers now
        leaked = sorted(p.name for p in Path(folder).iterdir() if p.name.startswith(PREFIX))
        assert not leaked, f"temporary directories left behind: {leaked}"


def _has_module(name: str) -> bool:
    import importlib.util
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def pytest_collection_modifyitems(config, items):
    """Tests marked ``dask`` skip cleanly without the ``dask`` extra: the README's test command
    installs ``.[test]`` only, and must pass as written (``.ci/run`` runs them after installing it)."""
    if _has_module("distributed"):
        return
    skip = pytest.mark.skip(reason="needs the dask extra: pip install -e '.[test,dask]'")
    for item in items:
        if "dask" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="module")
def mission_model(rq4a):
    """The RQ-4A's analytic model at its mission condition."""
    return build_linear_model(rq4a, FlightCondition.named(rq4a, "mission"))


@pytest.fixture(scope="module")
def mission_design(mission_model):
    """The SAS designed on :func:`mission_model` (yaw and pitch dampers)."""
    return design_sas(mission_model)



@pytest.fixture
def undrivable_root(rq4a, tmp_path):
    """A JSBSim root holding the generated RQ-4A without its pitch channel: FGTrim's pitch-trim
    command moves nothing (a model whose controls cannot be driven)."""
    import xml.etree.ElementTree as ET

    from rq4verify.aircraft_xml import write_aircraft

    write_aircraft(rq4a, tmp_path)
    path = tmp_path / "aircraft" / "rq4a" / "rq4a.xml"
    tree = ET.parse(path)
    fcs = tree.getroot().find("flight_control")
    fcs.remove(next(ch for ch in fcs.findall("channel") if ch.get("name") == "Pitch"))
    tree.write(path)
    return tmp_path
