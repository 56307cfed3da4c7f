"""The stability-augmented aircraft in JSBSim: loading, switching, linearizing, loop-break runs.

The aircraft is the generated one with the SAS of a :class:`rq4verify.linear.sas.SasDesign`
written into its FCS (:mod:`rq4verify.aircraft_xml.fcs`): loops switched by
``fcs/sas-<loop>-on`` (1 = closed, 0 = open), an injection property at each loop break.

* :func:`load_sas_model` writes and loads it (step set before loading: the FCS filters'
  coefficients depend on it).
* :func:`set_loops` closes or opens loops.
* :func:`airframe_linearization` linearizes the SAS aircraft with every loop open by the
  project's central differences (:func:`rq4verify.nonlinear.linearize.central_difference`):
  the evaluator sets JSBSim's trim status, under which ``<actuator>`` passes its input
  through, so the result is the airframe as written (actuators and filters are added back
  by :mod:`rq4verify.linear.sas` from the XML). With a loop closed the washout state
  would evolve from pass to pass while the accelerations are iterated, so loops are
  opened for it.
* :func:`fly_loop_injection` trims with the loops closed and flies a sampled signal into
  one loop's injection property, logging the break signal and the returned signal of
  every frame (both written by the FCS in the same frame, so they are simultaneous).
* :func:`loop_delay_s` is the delay a loop sees from the way JSBSim integrates.
* :class:`SasSimulator` flies every run from a freshly loaded aircraft.

Filter states across runs
-------------------------
JSBSim keeps a filter's past input and output from one frame to the next, through
``run_ic`` and FGTrim (which runs the FCS on the trim state for a few hundred frames):
after a run ending with a yaw rate r, the washout (tau_w 8 s at the mission condition,
its state decays by a factor 1 - dt/tau_w per frame) still commands rudder when the next
run starts from a new trim, and that run no longer starts from equilibrium (measured: a
rudder step flown after another one differed by 40 % NRMSE). Only loading resets the
states here (``reset_to_initial_conditions`` also resets the integrators), so every SAS
run starts from a freshly loaded aircraft.

The loop delay
--------------
In every frame JSBSim integrates first (``FGPropagate``, with the derivatives of earlier
frames), then runs the FCS on the new body rates, then the aerodynamics and the
accelerations: a rate sensed in frame n moves the surface that enters the derivative
f_n of the same frame, and nothing waits a frame. What remains is how the integrator
uses f_n: x_{n+1} = x_n + dt sum_j beta_j f_{n-j}, while the exact increment is the
integral of f over [t_n, t_n + dt], dt f(t_n + dt/2) to second order; with sum_j beta_j
= 1 the scheme reads the derivative dt (1/2 + sum_j j beta_j) late. Euler (beta = 1):
half a frame; trapezoidal (1/2, 1/2): one frame; Adams-Bashforth 2, 3, 4: none (their
sum_j j beta_j is -1/2). Measured on the RQ-4A's yaw loop at the mission condition
(broken-loop multisine, 0.05-20 rad/s): with JSBSim's default Euler body rates the
measured loop lags the continuous L by half a frame (phase within 0.65 deg of
L e^{-j omega dt/2}, against 7 deg for no delay or one frame); with AB3 on all four
groups it is the continuous L within 0.02 dB and 0.18 deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from rq4verify.aircraft_xml import write_aircraft
from rq4verify.aircraft_xml.fcs import read_sas, sas_properties
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.sas import SasDesign

from .fdm import DEFAULT_DT_S, LoadedModel, load_model
from .integration import loop_delay_s as integrator_loop_delay_s
from .integration import read_integrators
from .linearize import Linearization, central_difference
from .runner import Simulator
from .trim import TrimResult, trim_fdm

__all__ = ["loop_delay_s", "SasSimulator", "write_sas_aircraft", "load_sas_model", "set_loops", "loop_states", "airframe_linearization",
           "LoopInjectionRun", "fly_loop_injection", "written_design"]


def loop_delay_s(fdm) -> tuple[float, str]:
    """The delay [s] a rate loop sees in ``fdm``, and why (module docstring): the body-rate
    integrator JSBSim runs now and its step
    (:func:`rq4verify.nonlinear.integration.loop_delay_s`)."""
    return integrator_loop_delay_s(read_integrators(fdm), float(fdm.get_delta_t()))


def write_sas_aircraft(aircraft: AircraftData, design: SasDesign, root_dir: str | Path) -> Path:
    """Write the aircraft with ``design``'s SAS into ``root_dir``; returns the aircraft XML."""
    return write_aircraft(aircraft, root_dir, sas=design)


def written_design(aircraft: AircraftData, root_dir: str | Path) -> SasDesign:
    """The SAS as written in ``root_dir``'s aircraft XML (:func:`rq4verify.aircraft_xml.fcs.read_sas`)."""
    return read_sas(Path(root_dir) / "aircraft" / aircraft.name / f"{aircraft.name}.xml")


def load_sas_model(aircraft: AircraftData, design: SasDesign | None, root_dir: str | Path,
                   dt_s: float = DEFAULT_DT_S) -> LoadedModel:
    """Write (unless ``design`` is None: the XML already in ``root_dir``) and load the SAS aircraft."""
    if design is not None:
        write_sas_aircraft(aircraft, design, root_dir)
    return load_model(aircraft, root_dir, write=False, dt_s=dt_s)


def set_loops(fdm, loops: Sequence[str], on: bool | Mapping = True) -> None:
    """Switch ``loops`` closed (``on`` True) or open; ``on`` may map loop -> bool."""
    for name in loops:
        state = on.get(name, False) if isinstance(on, Mapping) else bool(on)
        fdm[sas_properties(name).on] = 1.0 if state else 0.0
        fdm[sas_properties(name).inject_rad] = 0.0


def loop_states(fdm, loops: Sequence[str]) -> dict:
    """``{loop: switch value}`` read from JSBSim."""
    return {name: fdm[sas_properties(name).on] for name in loops}


def airframe_linearization(model: LoadedModel, condition: FlightCondition, loops: Sequence[str]) -> Linearization:
    """Trim with the loops open and linearize by central differences (module docstring)."""
    fdm = model.fdm
    set_loops(fdm, loops, False)
    trim = trim_fdm(model, condition)
    lin = central_difference(model, trim)
    return lin


class SasSimulator(Simulator):
    """A :class:`rq4verify.nonlinear.runner.Simulator` of the SAS aircraft in ``root_dir``,
    every run from a freshly loaded model (module docstring), with the loops ``closed``
    switched as given (default: as written, closed)."""

    def __init__(self, aircraft: AircraftData, condition: FlightCondition, root_dir, dt_s: float = DEFAULT_DT_S,
                 closed: Mapping | None = None):
        self._closed = dict(closed) if closed else None
        self._loaded = False
        super().__init__(aircraft, condition, root_dir=root_dir, dt_s=dt_s, write=False)

    def _trim(self) -> TrimResult:
        if self._loaded:     # a fresh FDM: FCS filter states from loading, not from the last run
            self.model = load_model(self.aircraft, self.model.root_dir, write=False, dt_s=self.dt_s)
        self._loaded = True
        if self._closed is not None:
            set_loops(self.model.fdm, list(self._closed), self._closed)
        return super()._trim()


@dataclass(frozen=True, eq=False)
class LoopInjectionRun:
    """One loop-break record: injection into ``loop`` with the loops ``closed`` closed.

    Attributes
    ----------
    loop : str
    closed : tuple of str
        Loops closed during the run.
    trim : TrimResult
    dt_s : float
        Integration step [s] (one sample per frame).
    history : pandas.DataFrame
        ``t_s``, ``inject_rad`` (the injected d), ``command_rad`` (the break signal
        u = return + d), ``return_rad`` (the returned signal y = K f), ``surface_rad``
        (the loop's surface, deviation from trim).
    """

    loop: str
    closed: tuple
    trim: TrimResult
    dt_s: float
    history: pd.DataFrame = field(repr=False)

    def to_dict(self) -> dict:
        return {"loop": self.loop, "closed": list(self.closed), "dt_s": self.dt_s,
                "trim": self.trim.to_dict(), "duration_s": float(self.history["t_s"].iloc[-1])}


def fly_loop_injection(model: LoadedModel, condition: FlightCondition, loop: str, values_rad,
                       closed: Sequence[str], output_every: int = 1) -> LoopInjectionRun:
    """Trim with ``closed`` closed and fly ``values_rad`` [rad] (one per frame) into ``loop``'s break.

    Sample k is read after frame k, in which the injection ``values_rad[k]`` acted; every
    ``output_every``-th frame is kept. ``model`` should be freshly loaded
    (:func:`load_sas_model`; module docstring).
    """
    fdm = model.fdm
    if loop not in closed:
        raise InputError(f"the {loop} loop must be closed to measure it at its break")
    set_loops(fdm, closed, True)
    dt = fdm.get_delta_t()
    trim = trim_fdm(model, condition)
    fdm.set_dt(dt)                 # as Simulator does after FGTrim
    pr = sas_properties(loop)
    pm = fdm.get_property_manager()
    node = {n: pm.get_node(p, False) for n, p in (("inject", pr.inject_rad), ("command", pr.command_rad),
                                                  ("return", pr.return_rad), ("surface", pr.surface_pos_rad))}
    set_inject = node["inject"].set_double_value
    reads = [node[n].get_double_value for n in ("command", "return", "surface")]
    surface0 = reads[2]()
    vals = np.asarray(values_rad, dtype=float)
    every = max(1, int(output_every))
    keep = np.arange(0, vals.size, every)
    out = np.empty((keep.size, 3))
    run = fdm.run
    j = 0
    for k, v in enumerate(vals.tolist()):
        set_inject(v)
        if not run():
            raise InputError(f"JSBSim stopped the loop-break run at t = {k * dt:.2f} s")
        if k % every == 0:
            out[j, 0] = reads[0]()
            out[j, 1] = reads[1]()
            out[j, 2] = reads[2]()
            j += 1
    set_inject(0.0)
    if not np.all(np.isfinite(out)):
        raise InputError(f"the {loop} loop-break run diverged; use a smaller injection")
    hist = pd.DataFrame({"t_s": keep * dt, "inject_rad": vals[keep],
                         "command_rad": out[:, 0], "return_rad": out[:, 1],
                         "surface_rad": out[:, 2] - surface0})
    return LoopInjectionRun(loop=loop, closed=tuple(closed), trim=trim, dt_s=dt, history=hist)
