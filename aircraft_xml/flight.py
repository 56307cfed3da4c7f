"""A JSBSim root directory ready to fly: initialization file and a trim + elevator-doublet script.

:func:`jsbsim_directory_files` adds to the aircraft of :mod:`rq4verify.aircraft_xml.writer`
(``NAME`` = ``aircraft.name``, ``COND`` = the condition's name)::

    aircraft/NAME/COND_init.xml     <initialize>: altitude, true airspeed, level flight,
                                    alpha = theta = the analytic trim alpha (a start for FGTrim)
    scripts/NAME_doublet.xml        <runscript>: full trim, then an elevator doublet, logged

so that plain JSBSim flies it (``jsbsim --root=DIR --script=scripts/NAME_doublet.xml``:
a relative script path is taken from the root; the log ``NAME_doublet.csv`` is written
into the output path, the root for the ``jsbsim`` console script). The script:

* event ``trim`` at t = 0: sets the throttle and pitch-trim commands to the analytic trim
  (a start for FGTrim), then ``simulation/do_simple_trim = 1`` (FGTrim full trim, as
  ``scripts/737_cruise.xml`` of JSBSim does);
* events ``doublet up``, ``doublet down``, ``doublet end``: the elevator command
  +a, -a, 0 (``fcs/elevator-cmd-norm``, a = amplitude / elevator limit);
* ``<output>``: CSV of the elevator, alpha, theta, q, V, h, beta, phi (units in the
  captions).

Its times come from the aircraft's own analytic modes at the condition
(:func:`doublet_timing`): each half of the doublet lasts w = 2.3311/omega_sp, which puts
the peak of the doublet's energy spectrum at the short-period frequency (|U(omega)| is
proportional to sin^2(omega w/2)/omega, maximal where tan x = 2x, x = omega w/2 =
1.16556); the doublet starts one short-period period after the trim (a transient of
the trim would show before the input); both are rounded to whole integration steps;
the run lasts one phugoid period after the doublet; the log rate is the smallest divisor of 120 Hz giving at least 20 samples per
short-period period.

Never imports JSBSim.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rq4verify._io import atomic_write_text, ensure_dir
from rq4verify._names import inside
from rq4verify._text import xml_text
from rq4verify.linear import units
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition

from .planets import PLANETS
from .writer import ELEVATOR_POS_RAD, _sub, _to_text, aircraft_files

__all__ = ["PLANETS", "JSBSIM_DEFAULT_DT_S", "DoubletTiming", "doublet_timing", "init_file_name",
           "initialization_element", "doublet_script_element", "jsbsim_directory_files",
           "write_jsbsim_directory", "script_path"]

#: JSBSim's default integration step [s] (120 Hz; the ``jsbsim`` console script uses it
#: unless ``--simulation-rate`` is given, whatever the script's ``dt``).
JSBSIM_DEFAULT_DT_S = 1.0 / 120.0
#: omega w of a doublet of half-width w whose energy spectrum peaks at omega:
#: 2x with tan(x) = 2x, x = 1.1655611852072114.
DOUBLET_PEAK_OMEGA_WIDTH = 2.0 * 1.1655611852072114
#: Samples per short-period period the log must at least have.
SAMPLES_PER_SHORT_PERIOD = 20


@dataclass(frozen=True)
class DoubletTiming:
    """Times of the doublet script [s] and its log rate [Hz] (see the module docstring)."""

    start_s: float
    half_width_s: float
    end_s: float
    output_rate_hz: float

    def to_dict(self) -> dict:
        return {"start_s": self.start_s, "half_width_s": self.half_width_s, "end_s": self.end_s,
                "output_rate_hz": self.output_rate_hz}


def _frequencies(model) -> tuple[float, float]:
    """(fast, slow) longitudinal frequencies [rad/s]: short period and phugoid omega_n, or
    the largest and smallest non-zero |eigenvalue| when a pair has split into real roots."""
    m = model.modes
    mags = sorted(abs(complex(e)) for e in np.linalg.eigvals(np.asarray(model.longitudinal.A))
                  if abs(e) > 0.0)
    fast = m.short_period.wn_rad_s if m.short_period is not None else mags[-1]
    slow = m.phugoid.wn_rad_s if m.phugoid is not None and m.phugoid.wn_rad_s else mags[0]
    return fast, slow


def doublet_timing(model, dt_s: float = JSBSIM_DEFAULT_DT_S) -> DoubletTiming:
    """The doublet's start, half-width, the run's end [s] and the log rate [Hz] from ``model``'s modes."""
    w_sp, w_ph = _frequencies(model)
    # whole frames: the doublet is k_w frames up and k_w frames down
    k_start = max(1, round(2.0 * math.pi / w_sp / dt_s))
    k_w = max(1, round(DOUBLET_PEAK_OMEGA_WIDTH / w_sp / dt_s))
    start, half = k_start * dt_s, k_w * dt_s
    end = start + 2.0 * half + 2.0 * math.pi / w_ph
    frame_hz = 1.0 / dt_s
    need_hz = SAMPLES_PER_SHORT_PERIOD * w_sp / (2.0 * math.pi)
    n = max(1, int(math.floor(frame_hz / need_hz + 1e-9)))
    while n > 1 and (round(frame_hz) % n or frame_hz / n < need_hz):
        n -= 1
    return DoubletTiming(start_s=start, half_width_s=half, end_s=end, output_rate_hz=frame_hz / n)


def init_file_name(condition: FlightCondition) -> str:
    """Base name of the initialization file (``<condition>_init``; JSBSim adds ``.xml``)."""
    return f"{condition.name}_init"


def script_path(aircraft: AircraftData) -> str:
    """The script's path relative to the JSBSim root (``scripts/<name>_doublet.xml``)."""
    return f"scripts/{aircraft.name}_doublet.xml"


def _where(condition: FlightCondition) -> str:
    return (f"'{condition.name}' ({condition.altitude_m:g} m geometric, "
            f"{condition.speed_kt:.6g} kt TAS, ISA)")


def initialization_element(aircraft: AircraftData, condition: FlightCondition, trim) -> ET.Element:
    """The ``<initialize>`` (version 1 reset file) at ``condition``.

    Level (gamma = 0), wings level, heading north over (0, 0); altitude above sea level
    in ft (exact conversion, the terrain at 0 ft), true airspeed in kt; alpha = the
    analytic trim alpha ``trim.alpha_rad`` (theta follows from gamma = 0), a start
    that FGTrim then refines.
    """
    root = ET.Element("initialize", name=init_file_name(condition))
    root.append(ET.Comment(xml_text(f" {aircraft.title} at {_where(condition)}; generated by rq4-verify "
                                    f"(aircraft_xml/flight.py) ", comment=True)))
    _sub(root, "latitude", 0.0, unit="DEG", type="geodetic")
    _sub(root, "longitude", 0.0, unit="DEG")
    _sub(root, "psi", 0.0, unit="DEG")
    _sub(root, "phi", 0.0, unit="DEG")
    _sub(root, "altitudeMSL", condition.altitude_m * units.FT_PER_M, unit="FT")
    _sub(root, "vt", condition.speed_kt, unit="KTS")
    _sub(root, "gamma", 0.0, unit="DEG")
    _sub(root, "beta", 0.0, unit="DEG")
    _sub(root, "alpha", trim.alpha_rad, unit="RAD")
    return root


#: Logged properties: (property, caption with its unit).
LOGGED = (
    ("fcs/elevator-cmd-norm", "elevator_cmd_norm"),
    (ELEVATOR_POS_RAD, "elevator_rad"),
    ("aero/alpha-rad", "alpha_rad"),
    ("attitude/theta-rad", "theta_rad"),
    ("velocities/q-rad_sec", "q_rad_s"),
    ("velocities/vt-fps", "vt_fps"),
    ("position/h-sl-ft", "h_ft"),
    ("aero/beta-rad", "beta_rad"),
    ("attitude/phi-rad", "phi_rad"),
    ("fcs/throttle-cmd-norm", "throttle_cmd_norm"),
)


def _event(run: ET.Element, name: str, t_s: float, dt_s: float, sets, notify=(),
           description=None) -> None:
    """An event at frame time ``t_s`` (a multiple of ``dt_s``): its condition compares with
    ``t_s - dt_s/2`` so that the accumulated simulation time, a sum of rounded steps, cannot
    move it by a frame."""
    ev = _sub(run, "event", name=name)
    if description:
        _sub(ev, "description", description)
    threshold = max(0.0, t_s - 0.5 * dt_s)
    _sub(ev, "condition", f"simulation/sim-time-sec ge {threshold!r}")
    for prop, value in sets:
        _sub(ev, "set", name=prop, value=repr(float(value)))
    if notify:
        n = _sub(ev, "notify")
        for prop in notify:
            _sub(n, "property", prop)


def doublet_script_element(aircraft: AircraftData, condition: FlightCondition, model,
                           amplitude_deg: float, dt_s: float = JSBSIM_DEFAULT_DT_S) -> ET.Element:
    """The ``<runscript>``: trim at ``condition``, then an elevator doublet of ``amplitude_deg``.

    ``model`` is the analytic :class:`~rq4verify.linear.model.LinearModel` at ``condition``
    (its trim starts FGTrim, its modes time the doublet).
    """
    limit = aircraft.controls.elevator_limit_rad
    a_norm = math.radians(amplitude_deg) / limit
    if not (math.isfinite(a_norm) and 0.0 < abs(a_norm) and abs(a_norm) + abs(model.trim.elevator_rad
                                                                             / limit) <= 1.0):
        raise InputError(f"doublet amplitude {amplitude_deg} deg does not fit the "
                         f"+/-{math.degrees(limit):g} deg elevator around the trim "
                         f"({model.trim.elevator_deg:.2f} deg)")
    t = doublet_timing(model, dt_s)
    name = aircraft.name
    root = ET.Element("runscript", name=f"{name}: trim at {condition.name}, "
                                        f"{amplitude_deg:g} deg elevator doublet")
    _sub(root, "description",
         f"{aircraft.title} at {_where(condition)}: FGTrim full trim at t = 0 (started from the "
         f"analytic trim), then an elevator doublet of +/-{amplitude_deg:g} deg "
         f"(fcs/elevator-cmd-norm +/-{a_norm:.6g}) from t = {t.start_s:.4g} s, "
         f"{t.half_width_s:.4g} s each way (energy peak at the short-period frequency), "
         f"flown to {t.end_s:.4g} s (one phugoid period after it). Generated by rq4-verify "
         f"(aircraft_xml/flight.py); run: jsbsim --root=<this directory> --script={script_path(aircraft)}")
    _sub(root, "use", aircraft=name, initialize=init_file_name(condition))
    run = _sub(root, "run", start="0.0", end=repr(t.end_s), dt=repr(dt_s))
    trim = model.trim
    notify = ("aero/alpha-deg", "attitude/theta-deg", ELEVATOR_POS_RAD, "fcs/throttle-cmd-norm",
              "velocities/vt-fps", "position/h-sl-ft")
    _event(run, "trim", 0.0, dt_s,
           (("fcs/throttle-cmd-norm", trim.throttle),
            ("fcs/pitch-trim-cmd-norm", trim.elevator_rad / limit),
            ("simulation/do_simple_trim", 1)),
           notify, "start FGTrim from the analytic trim (throttle, pitch trim), then full trim "
                   "(simulation/do_simple_trim = 1)")
    _event(run, "doublet up", t.start_s, dt_s, (("fcs/elevator-cmd-norm", a_norm),), ("aero/alpha-deg",))
    _event(run, "doublet down", t.start_s + t.half_width_s, dt_s, (("fcs/elevator-cmd-norm", -a_norm),),
           ("aero/alpha-deg",))
    _event(run, "doublet end", t.start_s + 2.0 * t.half_width_s, dt_s, (("fcs/elevator-cmd-norm", 0.0),),
           ("aero/alpha-deg", "velocities/q-rad_sec"))
    out = _sub(root, "output", name=f"{name}_doublet.csv", type="CSV", rate=repr(t.output_rate_hz))
    for prop, caption in LOGGED:
        _sub(out, "property", prop, caption=caption)
    return root


def jsbsim_directory_files(aircraft: AircraftData, condition: FlightCondition, amplitude_deg: float,
                           planet: str = "flat", actuator_lag_s: float | None = None) -> dict[str, str]:
    """Relative path -> XML text of a JSBSim root that flies ``aircraft`` at ``condition``.

    The aircraft (with the generated non-rotating planet for ``planet="flat"``, JSBSim's
    rotating WGS84 Earth for ``"earth"``), its initialization file and the doublet
    script (see the module docstring).

    Parameters
    ----------
    aircraft : AircraftData
        The validated data file.
    condition : FlightCondition
        Where the initialization file starts the aircraft (ISA density only).
    amplitude_deg : float
        Elevator doublet amplitude of the script [deg].
    planet : {"flat", "earth"}
        The generated non-rotating planet, or JSBSim's rotating WGS84 Earth.
    actuator_lag_s : float, optional
        First-order actuator time constant [s] of every surface (default none).

    Returns
    -------
    dict of str to str
        Relative path -> XML text: the aircraft and engine files, the initialization file,
        the script.

    Raises
    ------
    InputError
        Unknown planet, non-ISA density, bad actuator lag or doublet amplitude.
    TrimError
        No analytic level trim at ``condition`` (nothing to start FGTrim from).
    """
    from rq4verify.linear.model import build_linear_model
    if planet not in PLANETS:
        raise InputError(f"--planet must be one of {', '.join(PLANETS)}, got '{planet}'")
    if not condition.density_is_isa:
        raise InputError("JSBSim flies the ISA atmosphere; a JSBSim directory cannot be written "
                         "for a non-ISA density (drop --density-kg-m3)")
    model = build_linear_model(aircraft, condition)
    files = aircraft_files(aircraft, actuator_lag_s, planet=(planet == "flat"))
    files[f"aircraft/{aircraft.name}/{init_file_name(condition)}.xml"] = _to_text(
        initialization_element(aircraft, condition, model.trim))
    files[script_path(aircraft)] = _to_text(doublet_script_element(aircraft, condition, model,
                                                                   amplitude_deg))
    return files


def write_jsbsim_directory(aircraft: AircraftData, out_dir: str | Path, condition: FlightCondition,
                           amplitude_deg: float, planet: str = "flat",
                           actuator_lag_s: float | None = None) -> dict[str, Path]:
    """Write :func:`jsbsim_directory_files` under ``out_dir`` (each file atomically).

    Nothing is written when an input is bad: every file is computed first.

    Parameters
    ----------
    aircraft : AircraftData
        The validated data file.
    out_dir : str or Path
        The JSBSim root to write (created if needed).
    condition : FlightCondition
        Where the initialization file starts the aircraft.
    amplitude_deg : float
        Elevator doublet amplitude of the script [deg].
    planet : {"flat", "earth"}
        As :func:`jsbsim_directory_files`.
    actuator_lag_s : float, optional
        As :func:`jsbsim_directory_files`.

    Returns
    -------
    dict of str to Path
        ``aircraft``, ``init``, ``script`` -> their paths (the engine files are written too,
        under ``aircraft/<name>/engine/``).
    """
    files = jsbsim_directory_files(aircraft, condition, amplitude_deg, planet, actuator_lag_s)
    out = ensure_dir(out_dir)          # only once everything is computed: a bad input writes nothing
    for rel, text in files.items():    # each path through the output-root guard
        atomic_write_text(inside(out, rel), text)
    name = aircraft.name
    return {"aircraft": out / "aircraft" / name / f"{name}.xml",
            "init": out / "aircraft" / name / f"{init_file_name(condition)}.xml",
            "script": out / script_path(aircraft)}
