"""The planets a generated JSBSim directory can fly on (numpy-free: the command line's
parser offers them as ``--planet`` choices without importing the numerical stack)."""

from __future__ import annotations

__all__ = ["PLANETS"]

#: ``flat``: the generated non-rotating 1000 R_E sphere (the linear model's gravity, no
#: Earth rotation); ``earth``: no ``<planet>`` element, JSBSim's rotating WGS84 Earth.
PLANETS = ("flat", "earth")
