"""An aircraft data file loaded for runs: the validated data and the hash of its bytes.

Shared by sweeps (the hash is part of every point key) and batches (one source per
distinct data file).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from rq4verify.linear.aircraft_data import AircraftData, load_aircraft_with_bytes

__all__ = ["AircraftSource"]


@dataclass(frozen=True, eq=False)
class AircraftSource:
    """A validated aircraft data file with the hash of its bytes.

    Parameters
    ----------
    aircraft : AircraftData
        The validated data.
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
        """Load and validate a data file.

        Parameters
        ----------
        path : str or Path or None
            The TOML file, a packaged aircraft's name, or None (the embedded RQ-4A).
        derivative_frame : {"stability", "body_fixed"}, optional
            Overrides the file's (``--derivative-frame``); it is part of every sweep
            point's key.

        Returns
        -------
        AircraftSource
            The aircraft with the SHA-256 of the file's bytes.

        Raises
        ------
        DataFileError
            The file is missing or bad.
        """
        # the hash of the bytes that were parsed (read once: a file replaced between a parse
        # and a second read stored results under the other version's key)
        aircraft, data = load_aircraft_with_bytes(path)
        aircraft = aircraft.with_derivative_frame(derivative_frame)
        return cls(aircraft=aircraft, label=aircraft.source_path, sha256=hashlib.sha256(data).hexdigest())

    def to_dict(self) -> dict:
        """The source as plain data.

        Returns
        -------
        dict
            ``name``, ``label``, ``sha256`` and ``derivative_frame``.
        """
        return {"name": self.aircraft.name, "label": self.label, "sha256": self.sha256,
                "derivative_frame": self.aircraft.derivative_frame}
