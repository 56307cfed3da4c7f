"""Nonlinear runs: control inputs flown in JSBSim from a trim, logged as deviations.

Inputs (:class:`~rq4verify.linear.signals.InputSignal`) are deviations from the
trimmed surface deflections [rad], with the sign conventions of
:mod:`rq4verify.linear.conventions`; they are added to the trimmed normalized
commands through each surface's limit (the FCS maps command-norm x limit -> rad).
Time histories are pandas DataFrames of deviations from trim, sampled at a fixed
output rate, with the columns of :data:`rq4verify.linear.signals.HISTORY_COLUMNS`.

Runs are deterministic: fixed step, no noise, a fresh trim per run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pandas as pd

from rq4verify._shutdown import check_interrupt
from rq4verify.linear import units
from rq4verify.linear.aircraft_data import AircraftData
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import ALTITUDE_RANGE_M, FlightCondition
from rq4verify.linear.signals import (STATE_COLUMNS, SURFACES, InputSignal,
                                      divisor_output_rate_hz)

from .fdm import DEFAULT_DT_S, LoadedModel, load_model
from .integration import VALIDATION_INTEGRATORS, IntegratorSet, check_integrators
from .trim import TrimResult, trim_fdm

__all__ = ["InputSignal", "NonlinearRun", "Simulator", "run_nonlinear", "LOGGED", "STATE_COLUMNS",
           "SURFACES", "divisor_output_rate_hz"]

_CMD = {s: f"fcs/{s}-cmd-norm" for s in SURFACES}
_POS = {s: f"fcs/{s}-pos-rad" for s in SURFACES}

#: (column, JSBSim property, factor from the property's unit to the column's unit)
LOGGED = (
    ("u_mps", "velocities/vt-fps", units.M_PER_FT),
    ("alpha_deg", "aero/alpha-rad", units.DEG_PER_RAD),
    ("theta_deg", "attitude/theta-rad", units.DEG_PER_RAD),
    ("q_dps", "velocities/q-rad_sec", units.DEG_PER_RAD),
    ("beta_deg", "aero/beta-rad", units.DEG_PER_RAD),
    ("p_dps", "velocities/p-rad_sec", units.DEG_PER_RAD),
    ("r_dps", "velocities/r-rad_sec", units.DEG_PER_RAD),
    ("phi_deg", "attitude/phi-rad", units.DEG_PER_RAD),
    ("psi_deg", "attitude/psi-rad", units.DEG_PER_RAD),
    ("h_m", "position/h-sl-ft", units.M_PER_FT),
    ("elevator_deg", _POS["elevator"], units.DEG_PER_RAD),
    ("aileron_deg", _POS["aileron"], units.DEG_PER_RAD),
    ("rudder_deg", _POS["rudder"], units.DEG_PER_RAD),
)


@dataclass(frozen=True, eq=False)
class NonlinearRun:
    """A nonlinear run: the trim it started from, its inputs, the integrators and the time history.

    Parameters
    ----------
    trim : TrimResult
        FGTrim's state the run started from.
    inputs : tuple of InputSignal
        The inputs flown, as deviations from the trimmed controls.
    dt_s : float
        JSBSim's integration step [s].
    output_rate_hz : float
        Sample rate of ``history`` [Hz].
    history : pandas.DataFrame
        ``t_s`` [s] and the deviations from trim, one column per state with its unit in the
        name (:data:`rq4verify.linear.signals.HISTORY_COLUMNS`: ``u_mps``, ``alpha_deg``, ...).
    baseline_subtracted : bool
        Whether a no-input run of the same length was subtracted (FGTrim's residual drift).
    integrators : IntegratorSet
        JSBSim's integration schemes of the run.
    baseline_reused : bool
        Whether that no-input run was one already flown on the same Simulator.
    """

    trim: TrimResult
    inputs: tuple
    dt_s: float
    output_rate_hz: float
    history: pd.DataFrame = field(repr=False)
    baseline_subtracted: bool = False
    integrators: IntegratorSet = VALIDATION_INTEGRATORS
    baseline_reused: bool = False

    @property
    def n_steps(self) -> int:
        """JSBSim steps flown (the baseline's included unless it was reused, :meth:`Simulator.run`)."""
        n = int(round(float(self.history["t_s"].iloc[-1]) / self.dt_s))
        return 2 * n if self.baseline_subtracted and not self.baseline_reused else n

    def to_dict(self) -> dict:
        """The run without its history, as plain data.

        Returns
        -------
        dict
            Trim, inputs, step [s], output rate [Hz], integrators, baseline flag, duration [s].
        """
        return {"trim": self.trim.to_dict(), "inputs": [i.to_dict() for i in self.inputs],
                "dt_s": self.dt_s, "output_rate_hz": self.output_rate_hz,
                "integrators": self.integrators.to_dict(),
                "baseline_subtracted": self.baseline_subtracted,
                "duration_s": float(self.history["t_s"].iloc[-1])}


class Simulator:
    """A loaded, trimmed JSBSim model that flies input sequences from its trim.

    Re-trims before each run (``fdm.reset_to_initial_conditions`` does not
    restore trimmed controls, and it would put JSBSim's default integrators back),
    so runs are independent and deterministic: a run flown after others is
    bit-identical to the same run on a fresh Simulator (tested).

    With ``root_dir=None`` the aircraft lives in a temporary directory that
    :meth:`close` (or leaving a ``with`` block) removes.

    Parameters
    ----------
    aircraft : AircraftData
        The data file the JSBSim aircraft is generated from.
    condition : FlightCondition
        Where it is trimmed (geometric altitude [m], true airspeed [m/s], ISA).
    root_dir : path, optional
        JSBSim root directory (a temporary one if None).
    dt_s : float
        Integration step [s] (JSBSim's default 1/120 s).
    integrators : IntegratorSet
        JSBSim's integration schemes (default: the validation set, AB3 on all four).
    write : bool
        Write the aircraft XML generated from the data file into ``root_dir``
        first (default); False flies the aircraft already there (as the parallel
        workers of one job do).

    Raises
    ------
    TrimError
        FGTrim does not converge at ``condition``.
    """

    def __init__(self, aircraft: AircraftData, condition: FlightCondition, root_dir=None,
                 dt_s: float = DEFAULT_DT_S, integrators: IntegratorSet = VALIDATION_INTEGRATORS,
                 write: bool = True):
        self.aircraft = aircraft
        self.condition = condition
        self.dt_s = dt_s
        self.integrators = integrators
        #: No-input runs by (steps, steps per sample): a run from the re-trimmed state is
        #: bit-identical whatever was flown before (class doc), so one baseline serves every
        #: record of that length (an elevator step and ramp fly one between them).
        self._baselines: dict = {}
        self.model: LoadedModel = load_model(aircraft, root_dir, dt_s=dt_s, integrators=integrators,
                                             write=write)
        try:
            self.trim = self._trim()
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Remove the temporary directory of the aircraft, if this simulator made it (idempotent)."""
        self.model.close()

    def __enter__(self) -> "Simulator":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _trim(self) -> TrimResult:
        fdm = self.model.fdm
        trim = trim_fdm(self.model, self.condition)
        fdm.set_dt(self.dt_s)
        check_integrators(fdm, self.integrators)   # the guard: every run starts here
        return trim

    def run(self, inputs: Sequence[InputSignal], duration_s: float, output_rate_hz: float = 20.0,
            subtract_baseline: bool = False) -> NonlinearRun:
        """Fly ``inputs`` for ``duration_s`` [s]; deviations from trim every 1/output_rate_hz s.

        Parameters
        ----------
        inputs : sequence of InputSignal
            The inputs, as deviations from the trimmed controls (none: a no-input run).
        duration_s : float
            Length of the run [s].
        output_rate_hz : float
            Sample rate of the history [Hz]; a whole divisor of the integration rate.
        subtract_baseline : bool
            Also fly the same time without input and subtract it, removing the slow drift of
            the residual trim accelerations (the no-input run is flown once per length and
            output rate on this Simulator and reused).

        Returns
        -------
        NonlinearRun
            The history of deviations from trim, with the trim and the inputs.

        Raises
        ------
        InputError
            A duration that is not positive, an output rate that does not divide the
            integration rate, or a run that diverged.
        """
        if not duration_s > 0:
            raise InputError(f"duration must be positive, got {duration_s} s")
        steps_per_sample = max(1, int(round(1.0 / (output_rate_hz * self.dt_s))))
        if abs(steps_per_sample * self.dt_s * output_rate_hz - 1.0) > 1e-9:
            raise InputError(f"output rate {output_rate_hz} Hz is not a whole divisor of the "
                             f"integration rate {1.0 / self.dt_s:g} Hz")
        try:
            hist = self._fly(tuple(inputs), duration_s, steps_per_sample)
        except InputError:
            # a diverged run leaves NaN in the FDM state: FGTrim cannot recover from it,
            # so load a fresh model before the next run
            self._reload()
            raise
        reused = False
        if subtract_baseline:
            key = (int(round(duration_s / self.dt_s)), steps_per_sample)
            reused = key in self._baselines
            if not reused:
                self._baselines[key] = self._fly((), duration_s, steps_per_sample)
            base = self._baselines[key]
            cols = [c for c in hist.columns if c != "t_s"]
            hist[cols] = hist[cols].to_numpy() - base[cols].to_numpy()
        return NonlinearRun(trim=self.trim, inputs=tuple(inputs), dt_s=self.dt_s,
                            output_rate_hz=output_rate_hz, history=hist,
                            baseline_subtracted=subtract_baseline, integrators=self.integrators,
                            baseline_reused=reused)

    #: (column, JSBSim property, factor to the column's unit) logged every sample (a subclass
    #: flying another model names its own surfaces).
    logged = LOGGED
    #: Surface -> the command property an input is written to.
    command_properties = _CMD

    def _reload(self) -> None:
        """A fresh model in place of one a diverged run left with NaN (same files, same step)."""
        old = self.model
        self.model = load_model(self.aircraft, old.root_dir, write=False, dt_s=self.dt_s,
                                integrators=self.integrators)
        self.model.temp_dir = old.temp_dir   # the directory now belongs to the new model

    def _radians_per_command(self) -> dict:
        """Surface -> deflection [rad] per unit of its normalized command (the data's limits)."""
        controls = self.aircraft.controls
        return {"elevator": controls.elevator_limit_rad, "aileron": controls.aileron_limit_rad,
                "rudder": controls.rudder_limit_rad}

    def _fly(self, inputs, duration_s, steps_per_sample) -> pd.DataFrame:
        """Trim, fly ``inputs`` for ``duration_s`` [s], log every ``steps_per_sample`` steps."""
        self._trim()
        n_steps = int(round(duration_s / self.dt_s))
        cmd = self._command_sequences(inputs, n_steps)
        rows = self._step(cmd, n_steps, steps_per_sample)
        return _history(rows, steps_per_sample, self.dt_s, self.logged)

    def _command_sequences(self, inputs, n_steps: int) -> dict:
        """Normalized command of every driven surface at the start of each step (trim + input / limit).

        InputError if an input saturates its surface.
        """
        fdm = self.model.fdm
        limit = self._radians_per_command()
        t_step = np.arange(n_steps + 1) * self.dt_s
        driven = sorted({i.surface for i in inputs})
        cmd = {s: fdm[self.command_properties[s]]
               + sum(i.value_rad(t_step) for i in inputs if i.surface == s) / limit[s]
               for s in driven}
        for s in driven:
            if np.max(np.abs(cmd[s])) > 1.0:
                raise InputError(f"{s} input saturates its +/-{abs(math.degrees(limit[s])):.0f} deg "
                                 f"limit; use a smaller amplitude")
        return cmd

    def _step(self, cmd: dict, n_steps: int, steps_per_sample: int) -> list:
        """Run the FDM ``n_steps`` steps writing ``cmd``; the LOGGED values every ``steps_per_sample``.

        The benchmarked hot path (bench/run_bench.py). Per output sample: the
        commands of that step, the LOGGED read, then the steps up to the next
        sample. A sample window in which a surface's command changes writes that
        surface's command at every step of the window (re-writing an unchanged
        value is a no-op: the ``*-cmd-norm`` properties are inputs that only this
        loop writes during a run); the other windows run in a tight loop. Within
        a step: commands at step k, then the sample (k % steps_per_sample == 0),
        then ``run()``. JSBSim property nodes are looked up once per run (the
        model may have been reloaded): ``node.get_double_value()`` /
        ``set_double_value()`` are what ``fdm[p]`` does, minus the name lookup
        on every call.
        """
        fdm = self.model.fdm
        props = [p for _, p, _ in self.logged]
        pm = fdm.get_property_manager()
        getters = [pm.get_node(p, False).get_double_value for p in props]
        window_writes: dict[int, list] = {}
        for s, values_arr in cmd.items():
            set_value = pm.get_node(self.command_properties[s], False).set_double_value
            changing = np.nonzero(np.diff(values_arr, prepend=np.nan))[0]
            values = values_arr.tolist()
            for w in np.unique(changing // steps_per_sample).tolist():
                window_writes.setdefault(w, []).append((set_value, values))
        run = fdm.run
        isfinite = math.isfinite
        h_col = props.index("position/h-sl-ft")
        # the atmosphere range of the project (linear.flight_condition): the terrain lies far
        # below it (nonlinear.trim.TERRAIN_ELEVATION_M), so a dive ends here, not in the ground
        h_lo_ft, h_hi_ft = (h * units.FT_PER_M for h in ALTITUDE_RANGE_M)
        rows = []
        for k0 in range(0, n_steps + 1, steps_per_sample):
            check_interrupt()               # a safe point per logged sample (rq4verify._shutdown)
            writes = window_writes.get(k0 // steps_per_sample)
            if writes:
                for set_value, values in writes:
                    set_value(values[k0])
            sample = [get() for get in getters]
            if not isfinite(sum(sample)):   # a NaN or inf anywhere makes the sum non-finite
                h_ft = (rows[0] if rows else sample)[h_col]
                raise InputError(f"the run diverged (non-finite state) at t = {k0 * self.dt_s:.2f} s "
                                 f"(h {h_ft * units.M_PER_FT:.0f} m at "
                                 f"trim); use a smaller amplitude or a shorter duration")
            if not h_lo_ft <= sample[h_col] <= h_hi_ft:
                raise InputError(f"the run diverged: it left the altitude range {ALTITUDE_RANGE_M[0]:g}"
                                 f"..{ALTITUDE_RANGE_M[1]:g} m at t = {k0 * self.dt_s:.2f} s "
                                 f"(h {sample[h_col] * units.M_PER_FT:.0f} m); use a smaller amplitude "
                                 f"or a shorter duration")
            rows.append(sample)
            k_end = min(k0 + steps_per_sample, n_steps)
            if k0 >= k_end:
                continue
            if not run():
                raise InputError(f"JSBSim stopped the run at t = {k0 * self.dt_s:.2f} s")
            if not writes:
                for k in range(k0 + 1, k_end):
                    if not run():
                        raise InputError(f"JSBSim stopped the run at t = {k * self.dt_s:.2f} s")
            elif len(writes) == 1:
                set_value, values = writes[0]
                for k in range(k0 + 1, k_end):
                    set_value(values[k])
                    if not run():
                        raise InputError(f"JSBSim stopped the run at t = {k * self.dt_s:.2f} s")
            else:
                for k in range(k0 + 1, k_end):
                    for set_value, values in writes:
                        set_value(values[k])
                    if not run():
                        raise InputError(f"JSBSim stopped the run at t = {k * self.dt_s:.2f} s")
        return rows


def _history(rows: list, steps_per_sample: int, dt_s: float, logged=LOGGED) -> pd.DataFrame:
    """The logged rows as deviations from the first (the trim), in the column units; psi unwrapped."""
    factors = np.array([f for _, _, f in logged])
    data = np.array(rows) * factors
    hist = pd.DataFrame(data - data[0], columns=[c for c, _, _ in logged])
    hist.insert(0, "t_s", np.arange(len(rows)) * steps_per_sample * dt_s)
    # angles that wrap: keep psi continuous
    hist["psi_deg"] = np.degrees(np.unwrap(np.radians(hist["psi_deg"].to_numpy())))
    return hist


def run_nonlinear(aircraft: AircraftData, condition: FlightCondition, inputs: Sequence[InputSignal],
                  duration_s: float, output_rate_hz: float = 20.0, dt_s: float = DEFAULT_DT_S,
                  subtract_baseline: bool = False, root_dir=None,
                  integrators: IntegratorSet = VALIDATION_INTEGRATORS) -> NonlinearRun:
    """Trim at ``condition`` and fly ``inputs`` (see :meth:`Simulator.run`).

    Parameters
    ----------
    aircraft : AircraftData
        The data file the JSBSim aircraft is generated from.
    condition : FlightCondition
        Where it is trimmed.
    inputs : sequence of InputSignal
        The inputs, as deviations from the trimmed controls.
    duration_s : float
        Length of the run [s].
    output_rate_hz : float
        Sample rate of the history [Hz].
    dt_s : float
        JSBSim's integration step [s].
    subtract_baseline : bool
        Subtract a no-input run of the same length.
    root_dir : path, optional
        JSBSim root directory (a temporary one, removed afterwards, if None).
    integrators : IntegratorSet
        JSBSim's integration schemes (default: the validation set, AB3 on all four).

    Returns
    -------
    NonlinearRun
        As :meth:`Simulator.run`.
    """

    with Simulator(aircraft, condition, root_dir=root_dir, dt_s=dt_s, integrators=integrators) as sim:
        return sim.run(inputs, duration_s, output_rate_hz, subtract_baseline)
