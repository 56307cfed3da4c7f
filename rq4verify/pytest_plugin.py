"""pytest plugin of rq4-verify: fixtures for checking your own aircraft (registered as ``rq4verify``).

Installed with the package (entry point ``pytest11``), so in any project with
``rq4-verify`` installed these fixtures are available without imports:

``rq4_aircraft`` (session)
    The aircraft data file given by ``--rq4-aircraft FILE`` or the ini option
    ``rq4_aircraft`` (a path relative to the ini file), else the embedded RQ-4A.
``rq4_condition`` (session)
    The named condition ``--rq4-condition NAME`` / ini ``rq4_condition`` of that data file
    (default: the file's own reference condition, the RQ-4A's ``mission``).
``rq4_jsbsim_root`` (session)
    ``--rq4-jsbsim-root DIR`` / ini ``rq4_jsbsim_root``: a JSBSim root directory
    holding *your* ``aircraft/<name>/<name>.xml``, flown as it is; None when not
    given (the JSBSim model is then generated from the data file).
``rq4_simulator``
    A :class:`rq4verify.nonlinear.runner.Simulator` trimmed at ``rq4_condition``
    (its JSBSim files in the test's ``tmp_path`` unless ``rq4_jsbsim_root`` is given).
``rq4_tolerances`` (session)
    The :class:`~rq4verify.compare.verdicts.tolerances.Tolerances` of ``--rq4-tolerances FILE``
    / ini ``rq4_tolerances`` (a partial TOML file merged over the packaged
    ``compare/data/tolerances.toml``, validated: an unknown key is an error naming it), else
    the packaged ones.

With :mod:`rq4verify.testing`::

    from rq4verify.testing import assert_modes_agree

    def test_modes(rq4_aircraft, rq4_condition, rq4_jsbsim_root, rq4_tolerances):
        assert_modes_agree(rq4_aircraft, rq4_condition, jsbsim_root=rq4_jsbsim_root,
                           tolerances=rq4_tolerances)
"""

from __future__ import annotations

from pathlib import Path

import pytest


def pytest_addoption(parser):
    group = parser.getgroup("rq4verify", "rq4-verify: the aircraft under test")
    group.addoption("--rq4-aircraft", metavar="NAME|FILE", default=None,
                    help="aircraft data file (TOML) or packaged aircraft name (navion, nt33a, b747, ...) "
                         "for the rq4_aircraft fixture (default: the embedded RQ-4A)")
    group.addoption("--rq4-condition", metavar="NAME", default=None,
                    help="named flight condition for rq4_condition (default: the data file's own "
                         "reference condition, the RQ-4A's mission)")
    group.addoption("--rq4-jsbsim-root", metavar="DIR", default=None,
                    help="JSBSim root directory with your aircraft XML (default: generated from the data file)")
    group.addoption("--rq4-tolerances", metavar="FILE", default=None,
                    help="tolerances file (TOML, only the keys to change) merged over the packaged one, "
                         "for the rq4_tolerances fixture")
    parser.addini("rq4_aircraft", "aircraft data file (TOML), relative to the ini file", default=None)
    parser.addini("rq4_condition", "named flight condition of the data file", default=None)
    parser.addini("rq4_jsbsim_root", "JSBSim root directory with your aircraft XML, relative to the ini file",
                  default=None)
    parser.addini("rq4_tolerances", "tolerances file (TOML) merged over the packaged one, relative to the "
                                    "ini file", default=None)


def _setting(config, name: str, is_path: bool):
    """The command-line option, else the ini value (paths relative to the ini file), else None."""
    value = config.getoption(f"--{name.replace('_', '-')}")
    if value is not None:
        return Path(value).resolve() if is_path else value
    value = config.getini(name)
    if not value:
        return None
    if not is_path:
        return value
    base = Path(config.inipath).parent if config.inipath else Path(config.rootpath)
    return (base / value).resolve()


@pytest.fixture(scope="session")
def rq4_aircraft(pytestconfig):
    """The aircraft data file under test (AircraftData); a packaged name (``navion``) works too."""
    # imported when the fixture is used, not at the top: pytest loads this plugin in every pytest session
    from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT, load_aircraft
    path = _setting(pytestconfig, "rq4_aircraft", is_path=True)
    raw = pytestconfig.getoption("--rq4-aircraft") or pytestconfig.getini("rq4_aircraft") or None
    if path is not None and not path.exists() and raw in PACKAGED_AIRCRAFT:
        return load_aircraft(raw)      # no such file: the packaged aircraft of that name
    return load_aircraft(path)


@pytest.fixture(scope="session")
def rq4_condition(pytestconfig, rq4_aircraft):
    """The named flight condition under test (FlightCondition)."""
    # imported when the fixture is used, not at the top: pytest loads this plugin in every pytest session
    from rq4verify.linear.flight_condition import FlightCondition
    return FlightCondition.named(rq4_aircraft, _setting(pytestconfig, "rq4_condition", False)
                                 or rq4_aircraft.default_condition)


@pytest.fixture(scope="session")
def rq4_jsbsim_root(pytestconfig):
    """Your JSBSim root directory (Path), or None: the model is generated from the data file."""
    return _setting(pytestconfig, "rq4_jsbsim_root", is_path=True)


@pytest.fixture
def rq4_simulator(rq4_aircraft, rq4_condition, rq4_jsbsim_root, tmp_path):
    """A Simulator trimmed at ``rq4_condition`` (JSBSim files in ``tmp_path``, or your root as it is)."""
    # imported when the fixture is used, not at the top: pytest loads this plugin in every pytest session
    from rq4verify.nonlinear.runner import Simulator
    if rq4_jsbsim_root is not None:
        return Simulator(rq4_aircraft, rq4_condition, root_dir=rq4_jsbsim_root, write=False)
    return Simulator(rq4_aircraft, rq4_condition, root_dir=tmp_path)


@pytest.fixture(scope="session")
def rq4_tolerances(pytestconfig):
    """The tolerances under test (Tolerances): your file merged over the packaged one, or the packaged."""
    # imported when the fixture is used, not at the top: pytest loads this plugin in every pytest session
    from rq4verify.compare.verdicts.tolerances import Tolerances, default_tolerances
    path = _setting(pytestconfig, "rq4_tolerances", is_path=True)
    return default_tolerances() if path is None else Tolerances.load_overrides(path)
