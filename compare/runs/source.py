"""An aircraft data file loaded for runs: the validated data and the hash of its bytes.

Shared by sweeps (the hash is part of every point key) and batches (one source per
distinct data file).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from rq4verify.linear.aircraft_data import (AircraftData, load_aircraft, packaged_aircraft_bytes,
                                            packaged_aircraft_name)

__all__ = ["AircraftSource"]


@dataclass(frozen=True, eq=False)
class AircraftSource:
    """A validated aircraft data file with the hash of its bytes.

    Attributes
    ----------
    aircraft : AircraftData
    label : str
        The path given, or ``"rq4a (embedded)"``.
    sha256 : str
        SHA-256 of the file's bytes (hex).
    """

    aircraft: AircraftData
    label: str
    sha256: str

    @classmethod
    def load(cls, path: str | Path | None, derivative_frame: str | None = None) -> "AircraftSource":
        """Load and validate ``path`` (None: the embedded RQ-4A; a packaged name); DataFileError if bad.

        ``derivative_frame`` overrides the file's (``--derivative-frame``); it is
        part of every sweep point's key.
        """
        aircraft = load_aircraft(path).with_derivative_frame(derivative_frame)
        packaged = packaged_aircraft_name(path)
        if packaged is not None:
            data = packaged_aircraft_bytes(packaged)
        else:
            data = Path(path).read_bytes()
        return cls(aircraft=aircraft, label=aircraft.source_path, sha256=hashlib.sha256(data).hexdigest())

    def to_dict(self) -> dict:
        return {"name": self.aircraft.name, "label": self.label, "sha256": self.sha256,
                "derivative_frame": self.aircraft.derivative_frame}
