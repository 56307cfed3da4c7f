"""Small-perturbation linear models of an aircraft from its data file.

Never imports JSBSim. Axes and sign conventions: :mod:`rq4verify.linear.conventions`;
units: :mod:`rq4verify.linear.units`. The names below are imported on first use
(PEP 562), so that ``rq4verify.linear.errors`` and the command line's parser load
without numpy.
"""

__all__ = ["AircraftData", "DataFileError", "default_aircraft", "load_aircraft"]


def __getattr__(name):
    if name in __all__:
        from . import aircraft_data
        return getattr(aircraft_data, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
