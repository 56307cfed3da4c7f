"""JSBSim's own linearization (FGLinearization) of a loaded model, with its states named and in SI.

``jsbsim.FGLinearization(fdm)`` (``src/initialization/FGLinearization.cpp``, FGStateSpace) differentiates
JSBSim's equations of motion at the current state with a 4th-order central stencil (h = 1e-4 in
native units). Its states are ``Vt Alpha Theta Q [Rpm0..Rpm3] Beta Phi P Psi R Latitude Longitude
Alt`` (one propeller rpm per engine when engine 0 drives a propeller; FGLinearization adds no FCS
state: the FCS acts inside each evaluation with the trim status set, so its pure gains are in A and
its filters and integrators are stepped, not states), its inputs the normalized commands
``ThtlCmd DaCmd DeCmd DrCmd`` (through the FCS's gearing), C = I, D = 0.

:func:`fglinearization` runs it on a trimmed :class:`~rq4verify.nonlinear.jsbsim_model.JsbsimAircraft`
and returns a :class:`JsbsimLinearization`: every state named in this project's vocabulary with its
unit (Vt and Alt converted to m/s and m exactly; ``rpm0`` .. in rev/min), the inputs ``throttle``,
``aileron_cmd``, ``elevator_cmd``, ``rudder_cmd`` [-], and what it did to the model: each evaluation
re-initializes the engines (``InitRunning`` then ``GetSteadyState``), which moves a piston engine's
operating point (the thrust before and after is recorded), and it leaves the integration step at 0
(JSBSim issue #989: restored here) and the output enabled (disabled again here).
:meth:`JsbsimLinearization.rigid_body` reduces it to the rigid-body states.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import jsbsim
import numpy as np

from rq4verify.linear import units
from rq4verify.linear.rigid_body import RIGID_BODY_STATES

from .jsbsim_model import JsbsimAircraft

__all__ = ["JsbsimLinearization", "fglinearization", "NATIVE_STATE_NAMES", "NATIVE_INPUT_NAMES"]

#: FGLinearization state -> (our name, our unit, factor native -> ours).
NATIVE_STATE_NAMES = {
    "Vt": ("V", "m/s", units.M_PER_FT), "Alpha": ("alpha", "rad", 1.0), "Theta": ("theta", "rad", 1.0),
    "Q": ("q", "rad/s", 1.0), "Beta": ("beta", "rad", 1.0), "Phi": ("phi", "rad", 1.0),
    "P": ("p", "rad/s", 1.0), "Psi": ("psi", "rad", 1.0), "R": ("r", "rad/s", 1.0),
    "Latitude": ("latitude", "rad", 1.0), "Longitude": ("longitude", "rad", 1.0),
    "Alt": ("h", "m", units.M_PER_FT),
    **{f"Rpm{i}": (f"rpm{i}", "rev/min", 1.0) for i in range(4)},
}
#: FGLinearization input -> our name (normalized commands [-]).
NATIVE_INPUT_NAMES = {"ThtlCmd": "throttle", "DaCmd": "aileron_cmd", "DeCmd": "elevator_cmd",
                      "DrCmd": "rudder_cmd"}
#: The command inputs in this project's order.
COMMAND_INPUTS = ("elevator_cmd", "aileron_cmd", "rudder_cmd", "throttle")


@dataclass(frozen=True, eq=False)
class JsbsimLinearization:
    """FGLinearization at a trim, named and in SI (see the module docstring).

    Attributes
    ----------
    A, B, C, D : ndarray
        x' = A x + B u, y = C x + D u over :attr:`states` and :attr:`inputs`.
    states, state_units, inputs, input_units : tuple of str
    native_states, native_units, native_inputs : tuple of str
        FGLinearization's own names and units.
    thrust_before_N, thrust_after_N : float
        Total engine thrust before and after the linearization (its engine re-initialization).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple
    state_units: tuple
    inputs: tuple
    input_units: tuple
    native_states: tuple
    native_units: tuple
    native_inputs: tuple
    thrust_before_N: float
    thrust_after_N: float

    @property
    def engine_states(self) -> tuple[str, ...]:
        return tuple(s for s in self.states if s.startswith("rpm"))

    def statespace(self) -> ct.StateSpace:
        return ct.ss(self.A, self.B, self.C, self.D, states=list(self.states), outputs=list(self.states),
                     inputs=list(self.inputs), name="fglinearization")

    @property
    def engine_coupling(self) -> float:
        """Largest |A[rigid-body state, rpm]| [SI per rev/min]: how much the rpm states act."""
        drop = [self.states.index(s) for s in self.engine_states]
        keep = [self.states.index(s) for s in RIGID_BODY_STATES]
        return float(np.max(np.abs(self.A[np.ix_(keep, drop)]))) if drop else 0.0

    def rigid_body(self, engines: str = "truncate") -> tuple[np.ndarray, np.ndarray]:
        """A, B over :data:`~rq4verify.linear.rigid_body.RIGID_BODY_STATES` and :data:`COMMAND_INPUTS`.

        Latitude, longitude and altitude are left out (the constant-density rigid-body model).
        The rpm states are dropped (``"truncate"``, the default) or residualized
        (``"residualize"``: x_r = -A_rr^-1 (A_rx x + B_r u)). FGLinearization re-settles the
        engines at every evaluation, so its rpm columns are zero to round-off
        (:attr:`engine_coupling`, e.g. 5e-11 on the DHC6): the rpm states do not act on the rigid
        body, and residualizing them only divides that round-off by A_rr, whose rows are one-step
        differences after the re-initialization (DHC6: an rpm diagonal of -5e-7, which makes the
        residualized phugoid 0.2 % off).
        """
        keep = [self.states.index(s) for s in RIGID_BODY_STATES]
        ins = [self.inputs.index(u) for u in COMMAND_INPUTS]
        A = self.A[np.ix_(keep, keep)]
        B = self.B[np.ix_(keep, ins)]
        drop = [self.states.index(s) for s in self.engine_states]
        if drop and engines == "residualize":
            Arr = self.A[np.ix_(drop, drop)]
            if np.linalg.cond(Arr) < 1e12:
                Akr = self.A[np.ix_(keep, drop)]
                A = A - Akr @ np.linalg.solve(Arr, self.A[np.ix_(drop, keep)])
                B = B - Akr @ np.linalg.solve(Arr, self.B[np.ix_(drop, ins)])
        return A, B

    def to_dict(self) -> dict:
        return {"states": list(self.states), "state_units": list(self.state_units),
                "inputs": list(self.inputs), "input_units": list(self.input_units),
                "native_states": list(self.native_states), "native_units": list(self.native_units),
                "native_inputs": list(self.native_inputs),
                "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist(),
                "thrust_before_N": self.thrust_before_N, "thrust_after_N": self.thrust_after_N,
                "engine_coupling": self.engine_coupling,
                "method": "JSBSim FGLinearization (4th-order central differences, h = 1e-4 native)"}


def _thrust_N(model: JsbsimAircraft) -> float:
    fdm = model.fdm
    return sum(fdm[f"propulsion/engine[{e.index}]/thrust-lbs"] for e in model.engines) / units.LBF_PER_N


def fglinearization(model: JsbsimAircraft) -> JsbsimLinearization:
    """FGLinearization of ``model`` at its current (trimmed) state (see the module docstring)."""
    fdm = model.fdm
    before = _thrust_N(model)
    with model.logged():
        lin = jsbsim.FGLinearization(fdm)
    fdm.set_dt(model.dt_s)          # JSBSim issue #989: FGLinearization leaves dt = 0
    fdm.disable_output()            # FGStateSpace enables the output again after every evaluation
    after = _thrust_N(model)
    x_names, u_names = tuple(lin.x_names), tuple(lin.u_names)
    x_units, u_units = tuple(lin.x_units), tuple(lin.u_units)
    factor = np.array([NATIVE_STATE_NAMES[n][2] for n in x_names])
    S = np.diag(factor)
    Sinv = np.diag(1.0 / factor)
    A = S @ np.asarray(lin.system_matrix) @ Sinv
    B = S @ np.asarray(lin.input_matrix)
    C = S @ np.asarray(lin.output_matrix) @ Sinv
    D = S @ np.asarray(lin.feedforward_matrix)
    return JsbsimLinearization(
        A=A, B=B, C=C, D=D, states=tuple(NATIVE_STATE_NAMES[n][0] for n in x_names),
        state_units=tuple(NATIVE_STATE_NAMES[n][1] for n in x_names),
        inputs=tuple(NATIVE_INPUT_NAMES[n] for n in u_names), input_units=tuple("-" for _ in u_names),
        native_states=x_names, native_units=x_units, native_inputs=u_names,
        thrust_before_N=before, thrust_after_N=after)
