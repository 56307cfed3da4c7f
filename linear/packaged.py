"""The aircraft data files shipped with the package, by name (``--aircraft NAME``).

Standard library only: the command line lists these names in its ``--help`` text, which
imports nothing numerical. ``rq4verify.linear.aircraft_data`` loads them.
"""

from __future__ import annotations

#: Resource paths under ``rq4verify.linear``, by name. README, "Published aircraft", gives
#: their sources.
PACKAGED_AIRCRAFT = {
    "rq4a": "data/rq4a.toml",          # the default: RQ-4A Global Hawk (seed report)
    "navion": "data/navion.toml",      # Ryan Navion, Nelson (1998) App. B, sea level
    "nt33a": "data/nt33a.toml",        # NT-33A, NASA CR-2144 FC1, sea level (jet fighter/trainer)
    "b747": "data/b747.toml",          # Boeing 747, NASA CR-2144 FC9, 40,000 ft M 0.8 (jet transport)
    "b747_fc3": "data/b747_fc3.toml",  # Boeing 747, NASA CR-2144 FC3, sea level M 0.45
}
#: The aircraft a command flies without ``--aircraft``.
DEFAULT_AIRCRAFT = "rq4a"
