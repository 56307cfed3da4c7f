"""The stability augmentation of a :class:`rq4verify.linear.sas.SasDesign` as JSBSim FCS components.

Written by :func:`rq4verify.aircraft_xml.writer.write_aircraft` (``sas=``) into the
``<flight_control>`` section; one ``<channel>`` per loop, placed before the surface
channels so that a surface sees its SAS command of the same frame::

    <property value="1">fcs/sas-yaw-on</property>              switch: 1 closed, 0 open loop
    <property value="0">fcs/sas-yaw-inject-rad</property>      loop-break injection [rad]
    <channel name="SAS yaw">
      <washout_filter name="fcs/sas-yaw-washout-rad_sec">       r [rad/s] through tau_w s/(tau_w s + 1)
        <input>velocities/r-rad_sec</input> <c1>1/tau_w</c1>
      <pure_gain name="fcs/sas-yaw-feedback-rad">               K [rad of rudder per rad/s]
      <pure_gain name="fcs/sas-yaw-return-rad">                 x fcs/sas-yaw-on
      <summer name="fcs/sas-yaw-command-rad">                   + fcs/sas-yaw-inject-rad: the loop break
      <pure_gain name="fcs/sas-yaw-command-norm">               / the rudder limit [rad]
    <channel name="Yaw">
      <summer name="fcs/rudder-cmd-sum-norm">                   pilot + trim + SAS, clipped to +/-1
      <pure_gain name="fcs/rudder-cmd-rad">                     x the rudder limit
      <actuator name="fcs/rudder-actuator">                     <lag> 1/tau_a: first-order actuator
        <output>fcs/rudder-pos-rad</output>

The sensor is JSBSim's body rate ``velocities/{p,q,r}-rad_sec``, written by the equations
of motion (``FGPropagate``) at the start of the frame; the aerodynamics read the surface
later in the same frame, so the loop has no frame delay
(:mod:`rq4verify.linear.sas`). ``<actuator>`` passes its input straight through while
JSBSim trims (``FGActuator::Run`` re-initializes when the trim status is set), so FGTrim
and the linearizations that set the trim status see no actuator state.

Loop-break measurement (:mod:`rq4verify.compare.runs.sas`): with the loop closed, an
injection d at ``fcs/sas-<loop>-inject-rad`` gives the break signal u =
``fcs/sas-<loop>-command-rad`` and the return y = ``fcs/sas-<loop>-return-rad``; the
loop transfer function is L = -Y/U.

Filters take their discrete coefficients from the integration step JSBSim has when the
aircraft is *loaded* (``FGFCSComponent`` reads the channel dt in its constructor): set
the step before loading (:func:`rq4verify.nonlinear.fdm.load_model` does).

:func:`read_sas` parses these components back into a :class:`SasDesign` (the JSBSim side
closes the loop with what the XML says, not with what the design meant).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from rq4verify.linear.errors import InputError
from rq4verify.linear.sas import LOOP_KINDS, SasDesign, SasLoop

from ._elements import _sub

__all__ = ["SasProperties", "sas_properties", "SENSOR_PROPERTY", "add_sas_channels", "read_sas",
           "sas_summer_inputs"]

#: JSBSim property of each sensed body rate [rad/s].
SENSOR_PROPERTY = {"p": "velocities/p-rad_sec", "q": "velocities/q-rad_sec", "r": "velocities/r-rad_sec"}


@dataclass(frozen=True)
class SasProperties:
    """The JSBSim property names of one loop (see the module docstring)."""

    loop: str
    on: str
    inject_rad: str
    sensor: str
    washout: str
    feedback_rad: str
    return_rad: str
    command_rad: str
    command_norm: str
    surface_pos_rad: str

    def to_dict(self) -> dict:
        from dataclasses import asdict
        return asdict(self)


def sas_properties(loop: str) -> SasProperties:
    """Property names of ``loop`` (``yaw``, ``pitch``, ``roll``)."""
    kind = LOOP_KINDS[loop]
    p = f"fcs/sas-{loop}"
    return SasProperties(loop=loop, on=f"{p}-on", inject_rad=f"{p}-inject-rad",
                         sensor=SENSOR_PROPERTY[kind.sensor], washout=f"{p}-washout-rad_sec",
                         feedback_rad=f"{p}-feedback-rad", return_rad=f"{p}-return-rad",
                         command_rad=f"{p}-command-rad", command_norm=f"{p}-command-norm",
                         surface_pos_rad=f"fcs/{kind.surface}-pos-rad")




def _limit_rad(aircraft, surface: str) -> float:
    return getattr(aircraft.controls, f"{surface}_limit_rad")


def add_sas_channels(fcs: ET.Element, aircraft, design: SasDesign, switch_on: bool = True) -> None:
    """Append the switch and injection properties and one channel per loop to ``fcs``.

    Call before the surface channels are written; each surface summer then takes
    :func:`sas_summer_inputs` as extra inputs.
    """
    for lp in design.loops:
        pr = sas_properties(lp.name)
        _sub(fcs, "property", pr.on, value="1" if switch_on else "0")
        _sub(fcs, "property", pr.inject_rad, value="0")
    for lp in design.loops:
        _loop_channel(fcs, aircraft, lp)


def _loop_channel(fcs, aircraft, lp: SasLoop) -> None:
    pr = sas_properties(lp.name)
    kind = lp.kind
    ch = _sub(fcs, "channel", name=f"SAS {lp.name}")
    signal = pr.sensor
    if lp.washout_time_constant_s is not None:
        wo = _sub(ch, "washout_filter", name=pr.washout)
        _sub(wo, "input", pr.sensor)
        _sub(wo, "c1", 1.0 / lp.washout_time_constant_s)
        signal = pr.washout
    g = _sub(ch, "pure_gain", name=pr.feedback_rad)
    _sub(g, "description", f"{lp.name} damper: {kind.surface} [rad] per filtered {kind.sensor} [rad/s]")
    _sub(g, "input", signal)
    _sub(g, "gain", lp.gain_rad_per_rad_s)
    sw = _sub(ch, "pure_gain", name=pr.return_rad)
    _sub(sw, "input", pr.feedback_rad)
    _sub(sw, "gain", pr.on)
    s = _sub(ch, "summer", name=pr.command_rad)
    _sub(s, "input", pr.return_rad)
    _sub(s, "input", pr.inject_rad)
    n = _sub(ch, "pure_gain", name=pr.command_norm)
    _sub(n, "input", pr.command_rad)
    _sub(n, "gain", 1.0 / _limit_rad(aircraft, kind.surface))


def sas_summer_inputs(design: SasDesign | None, surface: str) -> tuple:
    """Normalized SAS commands that the ``surface`` summer adds (empty without a loop on it)."""
    if design is None:
        return ()
    return tuple(sas_properties(lp.name).command_norm for lp in design.loops
                 if lp.kind.surface == surface)


# --------------------------------------------------------------------------- reading back
def _float(el, what: str, path) -> float:
    try:
        return float(el.text)
    except (AttributeError, TypeError, ValueError):
        raise InputError(f"{path}: {what} is not a number in the SAS components") from None


def read_sas(xml_path: str | Path) -> SasDesign:
    """The SAS written in a generated aircraft XML, as a :class:`SasDesign`.

    Reads each loop's gain, washout ``c1`` and the actuators' ``<lag>``; the design
    notes and search intervals are not in the XML. InputError if a loop is
    incomplete or the actuators differ between surfaces.
    """
    root = ET.parse(xml_path).getroot()
    fcs = root.find("flight_control")
    if fcs is None:
        raise InputError(f"{xml_path}: no <flight_control> section")
    by_name = {el.get("name"): el for el in fcs.iter() if el.get("name")}
    loops = []
    for name in LOOP_KINDS:
        pr = sas_properties(name)
        gain_el = by_name.get(pr.feedback_rad)
        if gain_el is None:
            continue
        k = _float(gain_el.find("gain"), f"{pr.feedback_rad} gain", xml_path)
        wo = by_name.get(pr.washout)
        tau_w = None if wo is None else 1.0 / _float(wo.find("c1"), f"{pr.washout} c1", xml_path)
        for needed in (pr.return_rad, pr.command_rad, pr.command_norm):
            if needed not in by_name:
                raise InputError(f"{xml_path}: the {name} loop has no {needed} component")
        loops.append(SasLoop(name, k, tau_w, notes=(f"read from {Path(xml_path).name}",)))
    lags = {el.get("name"): _float(el.find("lag"), f"{el.get('name')} lag", xml_path)
            for el in fcs.iter("actuator") if el.find("lag") is not None}
    taus = {1.0 / v for v in lags.values()}
    if len(taus) > 1 and max(taus) - min(taus) > 1e-12 * max(taus):
        raise InputError(f"{xml_path}: actuators with different lags {sorted(lags.items())}; the "
                         f"design model has one actuator time constant")
    tau = taus.pop() if taus else None
    return SasDesign(loops=tuple(loops), actuator_time_constant_s=tau, aircraft_name=root.get("name", ""),
                     actuator_source=f"<actuator><lag> of {Path(xml_path).name}")


def actuator_lag_per_s(design: SasDesign | None) -> float | None:
    """The ``<lag>`` value [1/s] of the surface actuators (None: no actuator)."""
    if design is None or design.actuator_time_constant_s is None:
        return None
    tau = design.actuator_time_constant_s
    if not (math.isfinite(tau) and tau > 0):
        raise InputError(f"actuator time constant must be positive [s], got {tau!r}")
    return 1.0 / tau
