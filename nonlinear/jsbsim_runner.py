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

With a pure-gain FCS that feeds nothing back, the logged surface is the input itself (tested).
"""

from __future__ import annotations

from rq4verify.linear import units
from rq4verify.linear.flight_condition import FlightCondition

from .fdm import DEFAULT_DT_S
from .integration import VALIDATION_INTEGRATORS, IntegratorSet, check_integrators
from .jsbsim_model import JsbsimAircraft, JsbsimModelSpec, JsbsimTrim, load_jsbsim_aircraft, trim_jsbsim
from .runner import LOGGED, Simulator

__all__ = ["JsbsimSimulator", "SURFACE_COLUMNS"]

#: The history columns of the surfaces (this project's deflections, deg).
SURFACE_COLUMNS = {"elevator": "elevator_deg", "aileron": "aileron_deg", "rudder": "rudder_deg"}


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

    Attributes
    ----------
    trim : JsbsimTrim
    controls : dict
    """

    def __init__(self, spec: JsbsimModelSpec, condition: FlightCondition, controls: dict | None = None,
                 dt_s: float = DEFAULT_DT_S, integrators: IntegratorSet = VALIDATION_INTEGRATORS):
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
        states = tuple(row for row in LOGGED if row[0] not in SURFACE_COLUMNS.values())
        self.logged = states + tuple(
            (SURFACE_COLUMNS[s], cm.reference, cm.sign * cm.reference_unit_rad * units.DEG_PER_RAD)
            for s, cm in self.controls.items())

    def _trim(self) -> JsbsimTrim:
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

    def _fly(self, inputs, duration_s, steps_per_sample):
        with self.model.logged():
            return super()._fly(inputs, duration_s, steps_per_sample)
