"""Nonlinear runs of a JSBSim model through its own surface commands, measured surfaces logged.

:class:`JsbsimSimulator` is the :class:`~rq4verify.nonlinear.runner.Simulator` of a JSBSim model
(:mod:`rq4verify.nonlinear.jsbsim_model`): it flies the same
:class:`~rq4verify.linear.signals.InputSignal` inputs (deviations of this project's surface
deflections from the trim [rad], :mod:`rq4verify.linear.conventions`) from a fresh FGTrim trim
per run, writing them to the command properties (``fcs/elevator-cmd-norm`` ...) converted by the
measured gearing (d(delta)/d(command) at the trim, :class:`~rq4verify.nonlinear.extract.ControlMap`:
the reference surface's deflection per unit command, with this project's sign), and logs the
history in the schema of :func:`rq4verify.nonlinear.runner.run_nonlinear`: the states, and in the
``elevator_deg``, ``aileron_deg``, ``rudder_deg`` columns the *measured* reference surface
positions (in this project's sign, deviations from the trim). So the FCS (gearing, actuator lags,
rate limits, a yaw damper or a fly-by-wire law) acts in the run as the model has it, and a linear
reference driven by the logged surface columns compares the plant alone: the FCS is outside the
comparison. Which loops the FCS closes is the extraction's ``fcs_gain`` (and
``Extraction.fcs_dynamic`` for one with state).

Every run flies at the trim's mass: the engines' fuel burn is frozen (``propulsion/fuel_freeze``).
The linear models are at one mass; a fleet jet burning fuel at cruise lightens by about 1 % in
the 500 s of a phugoid window and climbs away from the trim (737 at 9144 m: the no-input run
114 m higher and 430 N less thrust after 480 s; frozen, 6 m and 19 N), so its step response is
a response about a drifting point, and the thrust no longer follows the trim's law.

With a pure-gain FCS that feeds nothing back, the logged surface is the input itself (tested).

A :class:`~rq4verify.linear.signals.ThrottleInput` is written to every engine's
``fcs/throttle-cmd-norm[i]`` (the trim's throttle plus the input, within 0..1). With
``diagnostics=True`` the history also holds ``throttle_norm`` (the throttle command's deviation
[-]), each engine's thrust ``thrust_e<i>_N`` and their sum ``thrust_N`` [N], and every other FCS
property the aerodynamics reads (``extra_properties``, e.g. ``fcs/lef-pos-rad`` as ``lef_pos_rad``
in its own unit): what the verdicts' cause attribution measures (engine dynamics, surfaces the FCS
moves by itself).
"""

from __future__ import annotations

import numpy as np

from rq4verify.linear import units
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.signals import THROTTLE, THROTTLE_COLUMN

from .fdm import DEFAULT_DT_S
from .integration import VALIDATION_INTEGRATORS, IntegratorSet, check_integrators
from .jsbsim_model import JsbsimAircraft, JsbsimModelSpec, JsbsimTrim, load_jsbsim_aircraft, trim_jsbsim
from .runner import LOGGED, Simulator

__all__ = ["JsbsimSimulator", "SURFACE_COLUMNS", "THRUST_COLUMN", "FUEL_FREEZE", "property_column"]

#: The history columns of the surfaces (this project's deflections, deg).
SURFACE_COLUMNS = {"elevator": "elevator_deg", "aileron": "aileron_deg", "rudder": "rudder_deg"}
#: JSBSim's switch that stops the engines burning fuel: every run flies at the trim's mass.
FUEL_FREEZE = "propulsion/fuel_freeze"
#: The total thrust column of a diagnostics history [N].
THRUST_COLUMN = "thrust_N"


def property_column(prop: str) -> str:
    """The history column of an FCS property: its leaf with ``-`` as ``_`` (``fcs/lef-pos-rad`` ->
    ``lef_pos_rad``: the property's own unit stays its suffix)."""
    return prop.rsplit("/", 1)[-1].replace("-", "_").replace("[", "_").replace("]", "")


class JsbsimSimulator(Simulator):
    """A trimmed JSBSim model that flies input sequences through its own commands.

    Parameters
    ----------
    spec : JsbsimModelSpec
    condition : FlightCondition
    controls : dict, optional
        ``elevator``/``aileron``/``rudder`` -> :class:`~rq4verify.nonlinear.extract.ControlMap`
        (an extraction's ``controls``); measured here (one extraction) when not given.
    dt_s : float
        Integration step [s] (JSBSim's default 1/120 s).
    integrators : IntegratorSet
        JSBSim's integration schemes (default: the validation set, AB3 on all four).
    diagnostics : bool
        Also log the throttle, the thrust and ``extra_properties`` (module docstring).
    extra_properties : tuple of str
        FCS properties logged with ``diagnostics`` besides the reference surfaces.

    Attributes
    ----------
    trim : JsbsimTrim
    controls : dict
    """

    def __init__(self, spec: JsbsimModelSpec, condition: FlightCondition, controls: dict | None = None,
                 dt_s: float = DEFAULT_DT_S, integrators: IntegratorSet = VALIDATION_INTEGRATORS,
                 diagnostics: bool = False, extra_properties: tuple = ()):
        self.spec = spec
        self.aircraft = None
        self.condition = condition
        self.dt_s = dt_s
        self.integrators = integrators
        self._baselines: dict = {}
        self.model: JsbsimAircraft = load_jsbsim_aircraft(spec, dt_s=dt_s, integrators=integrators)
        try:
            self.trim = self._trim()
            if controls is None:
                from .extract import extract_derivatives
                controls = extract_derivatives(self.model, self.trim).controls
            self.controls = {s: controls[s] for s in SURFACE_COLUMNS}
        except BaseException:
            self.close()
            raise
        self.command_properties = {s: cm.command for s, cm in self.controls.items()}
        self.throttle_properties = {f"{THROTTLE}[{e.index}]": f"fcs/throttle-cmd-norm[{e.index}]"
                                    for e in self.model.engines}
        self.command_properties.update(self.throttle_properties)
        states = tuple(row for row in LOGGED if row[0] not in SURFACE_COLUMNS.values())
        self.logged = states + tuple(
            (SURFACE_COLUMNS[s], cm.reference, cm.sign * cm.reference_unit_rad * units.DEG_PER_RAD)
            for s, cm in self.controls.items())
        self.diagnostics = diagnostics
        self._thrust_columns: tuple = ()
        if diagnostics:
            refs = {cm.reference for cm in self.controls.values()}
            engines = self.model.engines
            self._thrust_columns = tuple(f"thrust_e{e.index}_N" for e in engines)
            self.logged = self.logged + (
                (THROTTLE_COLUMN, f"fcs/throttle-cmd-norm[{engines[0].index}]", 1.0),) + tuple(
                (c, f"{e.prefix()}/thrust-lbs", 1.0 / units.LBF_PER_N)
                for c, e in zip(self._thrust_columns, engines)) + tuple(
                (property_column(p), p, 1.0) for p in extra_properties
                if p not in refs and self.model.has(p))

    def _trim(self) -> JsbsimTrim:
        fdm = self.model.fdm
        if self.model.has(FUEL_FREEZE):
            fdm[FUEL_FREEZE] = 1.0      # the mass of the trim (module docstring)
        trim = trim_jsbsim(self.model, self.condition)
        self.model.fdm.set_dt(self.dt_s)
        check_integrators(self.model.fdm, self.integrators)   # the guard: every run starts here
        return trim

    def _reload(self) -> None:
        self.model.close()
        self.model = load_jsbsim_aircraft(self.spec, dt_s=self.dt_s, integrators=self.integrators)

    def _radians_per_command(self) -> dict:
        """This project's deflection [rad] per unit command: sign x the measured gearing."""
        return {s: cm.data_per_command for s, cm in self.controls.items()}

    def _command_sequences(self, inputs, n_steps: int) -> dict:
        """The surfaces' command sequences (:meth:`Simulator._command_sequences`) and, for a
        :class:`~rq4verify.linear.signals.ThrottleInput`, every engine's throttle command.

        InputError if the throttle leaves its 0..1 range."""
        surfaces = [i for i in inputs if i.surface != THROTTLE]
        cmd = super()._command_sequences(surfaces, n_steps) if surfaces else {}
        throttle = [i for i in inputs if i.surface == THROTTLE]
        if throttle:
            fdm = self.model.fdm
            t = np.arange(n_steps + 1) * self.dt_s
            dv = sum(i.value(t) for i in throttle)
            for key, prop in self.throttle_properties.items():
                seq = fdm[prop] + dv
                if np.min(seq) < 0.0 or np.max(seq) > 1.0:
                    raise InputError(f"the throttle input leaves the range 0..1 of {prop} (trim "
                                     f"{fdm[prop]:.3f}); use a smaller amplitude")
                cmd[key] = seq
        return cmd

    def _fly(self, inputs, duration_s, steps_per_sample):
        with self.model.logged():
            hist = super()._fly(inputs, duration_s, steps_per_sample)
        if self._thrust_columns:
            hist[THRUST_COLUMN] = hist[list(self._thrust_columns)].sum(axis=1)
        return hist
