"""Writes a JSBSim aircraft definition from an aircraft data file (no JSBSim import).

:func:`write_aircraft` writes ``<out_dir>/aircraft/<name>/<name>.xml`` plus its
engine and thruster files; :func:`write_jsbsim_directory` adds an initialization
file at a flight condition and a script that trims and flies an elevator doublet
(:mod:`rq4verify.aircraft_xml.flight`), so that plain JSBSim flies the directory;
:func:`packaged_root` is the directory of the generated RQ-4A copy kept in the
repository (``aircraft_xml/rq4a``, at the mission condition).
"""
from importlib import resources
from pathlib import Path

from .planets import PLANETS

__all__ = ["PLANETS", "aircraft_element", "aircraft_files", "jsbsim_directory_files", "packaged_root",
           "write_aircraft", "write_jsbsim_directory"]

#: Names imported on first use (PEP 562): the writer imports numpy, and the command line's
#: parser imports this package (``--planet``) without loading the numerical stack.
_LAZY = {"aircraft_element": "writer", "aircraft_files": "writer", "write_aircraft": "writer",
         "jsbsim_directory_files": "flight", "write_jsbsim_directory": "flight"}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def packaged_root() -> Path:
    """JSBSim root directory of the generated RQ-4A kept as package data.

    Returns
    -------
    pathlib.Path
        The folder holding ``aircraft/rq4a/rq4a.xml`` (``tests`` check it matches the generator).
    """

    return Path(str(resources.files("rq4verify.aircraft_xml").joinpath("rq4a")))
