"""Creating a JSBSim FGFDMExec on a generated aircraft, with its log captured.

JSBSim 1.3.3 routes its messages through an ``FGLogger`` (``jsbsim.set_logger``,
thread-local); :class:`LogRecorder` keeps every record with its level so that
tests can assert that a model loads without warnings. Note: FGInertial opens
an (empty) WARN record whenever a ``<planet>`` is loaded, so only WARN and
ERROR records with text count as warnings (see :meth:`LogRecorder.warnings`).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path

import jsbsim

from rq4verify._tempdirs import TempDir
from rq4verify.aircraft_xml import write_aircraft
from rq4verify.aircraft_xml.flight import JSBSIM_DEFAULT_DT_S
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError

from .integration import VALIDATION_INTEGRATORS, IntegratorSet, apply_integrators

#: JSBSim's default integration step [s] (1/120 s; defined once in aircraft_xml.flight).
DEFAULT_DT_S = JSBSIM_DEFAULT_DT_S


class LogRecorder(jsbsim.FGLogger):
    """An FGLogger that stores ``(level, text)`` of every JSBSim log record."""

    def __init__(self):
        super().__init__()
        self.records: list[tuple[int, str]] = []
        self._level = int(jsbsim.LogLevel.INFO)
        self._text = ""

    def set_level(self, level):
        self._level = int(level)
        self._text = ""

    def file_location(self, filename, line):
        self._text += f"[{filename}:{line}] "

    def message(self, msg):
        self._text += msg

    def format(self, fmt):
        pass

    def flush(self):
        self.records.append((self._level, self._text))
        self._text = ""

    def warnings(self) -> list[str]:
        """Texts of WARN/ERROR/FATAL records with content, and of any record saying 'warning'."""
        bad = int(jsbsim.LogLevel.WARN)
        out = []
        for level, text in self.records:
            stripped = text.strip()
            if not stripped:
                continue
            if (bad <= level < int(jsbsim.LogLevel.STDOUT)) or "warning" in stripped.lower():
                out.append(stripped)
        return out

    def text(self) -> str:
        return "".join(t for _, t in self.records)


@contextlib.contextmanager
def recording_log():
    """Route JSBSim's log of this thread into a :class:`LogRecorder` while inside."""
    recorder = LogRecorder()
    previous = jsbsim.get_logger() if hasattr(jsbsim, "get_logger") else None
    jsbsim.set_logger(recorder)
    try:
        yield recorder
    finally:
        if previous is not None:
            jsbsim.set_logger(previous)


@dataclass
class LoadedModel:
    """An FGFDMExec with the aircraft loaded, where its files live and the integrators it flies.

    ``temp_dir`` is set when :func:`load_model` made the root directory itself
    (``root_dir=None``): :meth:`close` (or leaving a ``with`` block) removes
    it, and so, as a safety net, does garbage collection or interpreter exit.
    """

    fdm: jsbsim.FGFDMExec
    root_dir: Path
    aircraft: AircraftData
    log: list[tuple[int, str]] = field(default_factory=list)
    integrators: IntegratorSet = VALIDATION_INTEGRATORS
    temp_dir: TempDir | None = field(default=None, repr=False)

    def close(self) -> None:
        """Remove the temporary root directory, if this model made it (idempotent)."""
        if self.temp_dir is not None:
            self.temp_dir.cleanup()

    def __enter__(self) -> "LoadedModel":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def load_model(aircraft: AircraftData, root_dir: str | Path | None = None, debug_level: int = 0,
               write: bool = True, dt_s: float = DEFAULT_DT_S, planet: bool = True,
               integrators: IntegratorSet = VALIDATION_INTEGRATORS) -> LoadedModel:
    """Write (unless ``write`` is False) and load the aircraft in a fresh FGFDMExec.

    Parameters
    ----------
    aircraft : AircraftData
        The data file to build the JSBSim model from.
    root_dir : str or Path, optional
        JSBSim root directory (``aircraft/<name>/<name>.xml`` inside). ``None``
        writes into a new temporary directory, removed by
        :meth:`LoadedModel.close` (or when the model is garbage-collected).
    debug_level : int
        JSBSim debug level during loading (1 prints the configuration).
    write : bool
        Write the XML with :func:`rq4verify.aircraft_xml.write_aircraft` first.
    dt_s : float
        Integration step [s], set before and after loading (the FCS filters' discrete
        coefficients are fixed when they are built).
    planet : bool
        Passed to :func:`rq4verify.aircraft_xml.write_aircraft` (False: JSBSim's rotating Earth).
    integrators : IntegratorSet
        Applied right after loading, which (with its ``<planet>`` element) puts JSBSim's
        defaults back (:mod:`rq4verify.nonlinear.integration`); default: the validation set, AB3.

    Returns
    -------
    LoadedModel
        The FGFDMExec and where it lives; a context manager (leaving the ``with`` block, or
        :meth:`LoadedModel.close`, removes a temporary root).
    """
    temp = TempDir(aircraft.name) if root_dir is None else None
    root = temp.path if temp is not None else Path(root_dir)
    try:
        if write:
            write_aircraft(aircraft, root, planet=planet)
        with recording_log() as rec:
            fdm = jsbsim.FGFDMExec(str(root))
            fdm.set_debug_level(debug_level)
            # before loading: FCS filters and actuators take their discrete coefficients from
            # the step JSBSim has when they are built (FGFCSComponent reads the channel dt in
            # its constructor); set after loading only, a lag at 1/1200 s ran ten times fast
            fdm.set_dt(dt_s)
            ok = fdm.load_model(aircraft.name)
        if not ok:
            raise InputError(f"JSBSim could not load aircraft '{aircraft.name}' from {root}: "
                             + " | ".join(rec.warnings() or [rec.text()[-500:]]))
    except BaseException:
        if temp is not None:
            temp.cleanup()
        raise
    apply_integrators(fdm, integrators)
    fdm.set_dt(dt_s)
    return LoadedModel(fdm=fdm, root_dir=root, aircraft=aircraft, log=rec.records,
                       integrators=integrators, temp_dir=temp)
