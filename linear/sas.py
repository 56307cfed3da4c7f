"""Stability augmentation: the loops, the augmented plant and the closed loop (JSBSim-free).

A stability augmentation system (SAS) here is a set of rate-feedback loops, each
from a body rate to one surface, written the same way into the linear model and
into the generated JSBSim aircraft (:mod:`rq4verify.aircraft_xml.fcs`):

======  ===========  ==========  ======================================  ==================
loop    sensor       surface     filter                                  damps
======  ===========  ==========  ======================================  ==================
yaw     r [rad/s]    rudder      washout tau_w s / (tau_w s + 1)         Dutch roll
pitch   q [rad/s]    elevator    none                                    short period
roll    p [rad/s]    aileron     none                                    roll subsidence
======  ===========  ==========  ======================================  ==================

Signals (body axes and signs of :mod:`rq4verify.linear.conventions`; SI)::

    f_l   = H_l(s) y_l                      filtered sensor signal [rad/s]
    c_l   = K_l f_l (+ inject_l)            SAS command at the loop break [rad of surface]
    v_i   = pilot_i + sum of c_l on i       actuator input [rad]
    delta_i = v_i / (tau_a s + 1)           surface position [rad]  (first-order actuator)

The sign of K_l is derived, not chosen: with b = d(rate')/d(surface) [1/s^2] the
instantaneous rate acceleration per radian of surface (the model's B entry), the
feedback adds the rate-damping term b K_l, which damps iff b K_l < 0
(:func:`damping_sign`). For the RQ-4A: Cn_dr > 0 makes b_r,rudder > 0, so the yaw
damper feeds -|K| r (nose-right yaw rate -> left rudder); Cm_de < 0 makes
b_q,elevator < 0, so the pitch damper feeds +|K| q (trailing edge down when pitching up).

Loop breaks. The loop transfer function of loop l is measured at its break, the
SAS command c_l, with the other loops closed (a loop at a time): injecting at the
break, the returned signal is K_l f_l, and

    L_l(s) = -K_l g_l^T (s I - A_others)^-1 b_l,     closed loop = 1 / (1 + L_l)

(negative-feedback convention: gain and phase margins are read against -1).

Frame delay. ``frame_delay_s`` puts a pure delay between the filtered signal and
the SAS command (Pade approximant of ``delay_pade_order``; the loop transfer
functions take it exactly as e^{-j omega T} when evaluated in frequency). JSBSim
runs its flight-control system after the equations of motion and before the
aerodynamics in every frame, so a body rate sensed in frame k moves the surface
that acts on the derivative of frame k: the generated aircraft has no frame delay
in its loops (measured: :mod:`rq4verify.compare.runs.sas`), and the default is 0.

Nothing here imports JSBSim.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import control as ct
import numpy as np
from scipy.optimize import linear_sum_assignment

from rq4verify.vocabulary import SUBSYSTEM_MODES
from rq4verify.vocabulary import model_name, short_names

from . import conventions as cv
from .errors import InputError
from .modes import Mode, Modes, identify_modes

__all__ = ["LoopKind", "LOOP_KINDS", "LOOP_NAMES", "DEFAULT_ACTUATOR_TIME_CONSTANT_S",
           "DEFAULT_ACTUATOR_SOURCE", "SasLoop", "SasDesign", "AugmentedSubsystem",
           "ClosedLoopModel", "ClosedLoopModes", "AIRFRAME_PARTICIPATION_MIN",
           "airframe_participation", "damping_sign", "rate_effectiveness",
           "actuator_time_constant", "augmented_subsystem", "closed_loop_model",
           "track_eigenvalues", "label_open_loop_roots"]


@dataclass(frozen=True)
class LoopKind:
    """What one kind of SAS loop senses, drives and damps.

    Attributes
    ----------
    name : str
        ``yaw``, ``pitch`` or ``roll``.
    sensor : str
        Body rate fed back (state name: ``r``, ``q``, ``p``) [rad/s].
    surface : str
        Surface driven (``rudder``, ``elevator``, ``aileron``).
    subsystem : str
        ``lateral`` or ``longitudinal``.
    mode : str
        The mode the loop is designed for (:class:`rq4verify.linear.modes.Modes` field).
    washout : bool
        Whether the loop has a washout filter (the yaw damper: a steady turn has a
        steady yaw rate the damper must not oppose).
    """

    name: str
    sensor: str
    surface: str
    subsystem: str
    mode: str
    washout: bool


#: The loop kinds, in design order (the roll damper, an inner loop, before the yaw damper).
LOOP_KINDS = {
    "roll": LoopKind("roll", "p", "aileron", "lateral", "roll", False),
    "yaw": LoopKind("yaw", "r", "rudder", "lateral", "dutch_roll", True),
    "pitch": LoopKind("pitch", "q", "elevator", "longitudinal", "short_period", False),
}
LOOP_NAMES = tuple(LOOP_KINDS)

#: Actuator time constant [s] used when the data file gives none: the first-order
#: surface actuators 20.2 / (s + 20.2) of the F-16 model of Stevens, Lewis & Johnson,
#: *Aircraft Control and Simulation*, 3rd ed. (2016), a common textbook value for
#: hydraulic surface actuators.
DEFAULT_ACTUATOR_TIME_CONSTANT_S = 1.0 / 20.2
DEFAULT_ACTUATOR_SOURCE = ("default 1/20.2 s: first-order surface actuator 20.2/(s + 20.2) of the F-16 "
                           "model, Stevens, Lewis & Johnson, Aircraft Control and Simulation, 3rd ed.")


def actuator_time_constant(aircraft) -> tuple[float, str]:
    """The actuator time constant [s] of ``aircraft`` and where it comes from.

    ``[controls] actuator_time_constant_s`` of the data file, else
    :data:`DEFAULT_ACTUATOR_TIME_CONSTANT_S`.
    """
    tau = getattr(aircraft.controls, "actuator_time_constant_s", None)
    if tau is not None:
        return float(tau), "data file [controls] actuator_time_constant_s"
    return DEFAULT_ACTUATOR_TIME_CONSTANT_S, DEFAULT_ACTUATOR_SOURCE


def _kind(name: str) -> LoopKind:
    try:
        return LOOP_KINDS[name]
    except KeyError:
        raise InputError(f"unknown SAS loop '{name}'; use {', '.join(LOOP_NAMES)}") from None


def rate_effectiveness(subsystem: ct.StateSpace, kind: LoopKind) -> float:
    """b = d(rate')/d(surface) [1/s^2]: the instantaneous rate acceleration per rad of surface."""
    states, inputs = short_names(subsystem.state_labels), short_names(subsystem.input_labels)
    return float(np.asarray(subsystem.B)[states.index(kind.sensor), inputs.index(kind.surface)])


def damping_sign(subsystem: ct.StateSpace, kind: LoopKind) -> float:
    """Sign of the gain K [rad/(rad/s)] that damps: -sign(b), b from :func:`rate_effectiveness`.

    Rate feedback surface = K rate adds b K to the rate's own derivative
    (rate' = ... + b K rate): damping needs b K < 0.
    """
    b = rate_effectiveness(subsystem, kind)
    if b == 0.0:
        raise InputError(f"the {kind.surface} moves no {kind.sensor} (B[{kind.sensor}, {kind.surface}] "
                         f"= 0): a {kind.name} damper cannot work on this aircraft")
    return -math.copysign(1.0, b)


@dataclass(frozen=True)
class SasLoop:
    """One designed SAS loop.

    Attributes
    ----------
    name : str
        ``yaw``, ``pitch``, ``roll`` (:data:`LOOP_KINDS`).
    gain_rad_per_rad_s : float
        K: SAS command [rad of surface] per filtered rate [rad/s], signed
        (:func:`damping_sign`).
    washout_time_constant_s : float or None
        tau_w of the washout tau_w s / (tau_w s + 1) [s]; None: no washout.
    gain_interval_rad_per_rad_s : tuple of float, optional
        The gains (same sign) over which the closed loop meets the loop's targets.
    notes : tuple of str
        How the gain and the filter were chosen.
    """

    name: str
    gain_rad_per_rad_s: float
    washout_time_constant_s: float | None = None
    gain_interval_rad_per_rad_s: tuple | None = None
    notes: tuple = ()

    @property
    def kind(self) -> LoopKind:
        return _kind(self.name)

    @property
    def gain_deg_per_deg_s(self) -> float:
        """K in [deg of surface per deg/s] (= [rad per rad/s], the same number)."""
        return self.gain_rad_per_rad_s

    def to_dict(self) -> dict:
        k = self.kind
        return {"name": self.name, "sensor": k.sensor, "surface": k.surface,
                "gain_rad_per_rad_s": self.gain_rad_per_rad_s,
                "washout_time_constant_s": self.washout_time_constant_s,
                "gain_interval_rad_per_rad_s": (None if self.gain_interval_rad_per_rad_s is None
                                                else list(self.gain_interval_rad_per_rad_s)),
                "notes": list(self.notes)}


@dataclass(frozen=True)
class SasDesign:
    """A set of SAS loops with the actuator and the frame delay they were designed with.

    Attributes
    ----------
    loops : tuple of SasLoop
    actuator_time_constant_s : float or None
        First-order actuator lag of every surface [s] (None: ideal actuators).
    frame_delay_s : float
        Pure delay between the filtered sensor and the SAS command [s] (module docstring).
    delay_pade_order : int
        Order of the Pade approximant of the delay in the state-space closed loop.
    aircraft_name, condition_name : str
    actuator_source : str
        Where the actuator time constant comes from.
    notes : tuple of str
    """

    loops: tuple
    actuator_time_constant_s: float | None
    frame_delay_s: float = 0.0
    delay_pade_order: int = 2
    aircraft_name: str = ""
    condition_name: str = ""
    actuator_source: str = ""
    notes: tuple = ()

    def __post_init__(self):
        names = [lp.name for lp in self.loops]
        if len(set(names)) != len(names):
            raise InputError(f"each SAS loop may appear once, got {names}")
        for n in names:
            _kind(n)
        tau = self.actuator_time_constant_s
        if tau is not None and not (math.isfinite(tau) and tau > 0):
            raise InputError(f"actuator time constant must be a positive time [s], got {tau!r}")
        if not (math.isfinite(self.frame_delay_s) and self.frame_delay_s >= 0):
            raise InputError(f"frame delay must be >= 0 s, got {self.frame_delay_s!r}")

    @property
    def loop_names(self) -> tuple:
        return tuple(lp.name for lp in self.loops)

    def loop(self, name: str) -> SasLoop:
        for lp in self.loops:
            if lp.name == name:
                return lp
        raise KeyError(f"the design has no {name} loop (loops: {', '.join(self.loop_names) or 'none'})")

    def with_loop(self, loop: SasLoop) -> "SasDesign":
        """The design with ``loop`` added or replaced."""
        others = tuple(lp for lp in self.loops if lp.name != loop.name)
        order = {n: i for i, n in enumerate(LOOP_NAMES)}
        return dataclasses.replace(self, loops=tuple(sorted(others + (loop,),
                                                            key=lambda lp: order[lp.name])))

    def scaled(self, factor: float, loop: str | None = None) -> "SasDesign":
        """Every gain (or that of ``loop``) times ``factor``."""
        return dataclasses.replace(self, loops=tuple(
            dataclasses.replace(lp, gain_rad_per_rad_s=lp.gain_rad_per_rad_s * factor)
            if loop is None or lp.name == loop else lp for lp in self.loops))

    def to_dict(self) -> dict:
        return {"aircraft": self.aircraft_name, "condition": self.condition_name,
                "loops": {lp.name: lp.to_dict() for lp in self.loops},
                "actuator_time_constant_s": self.actuator_time_constant_s,
                "actuator_source": self.actuator_source, "frame_delay_s": self.frame_delay_s,
                "delay_pade_order": self.delay_pade_order, "notes": list(self.notes)}


# --------------------------------------------------------------------------- the augmented plant
@dataclass(frozen=True, eq=False)
class AugmentedSubsystem:
    """One subsystem (longitudinal or lateral) with its actuators, filters and loops.

    The state is ``(airframe states, actuator positions, washout states, delay
    states)``; with every gain at zero the dynamics are ``A0``. Loop l adds
    ``K_l b_l g_l^T`` (module docstring): ``g_l`` reads the (delayed) filtered
    signal f_l from the state, ``b_l`` is where the SAS command enters.

    Attributes
    ----------
    name : str
        ``longitudinal`` or ``lateral``.
    states, pilot_inputs, outputs : tuple of str
        State names (airframe names first, then ``actuator_<surface>``,
        ``washout_<loop>``, ``delay_<loop>_<i>``), pilot input names (the
        surfaces), output names (the airframe states).
    A0, B_pilot, C_out : ndarray
    loops : tuple of str
        Loop names on this subsystem.
    b, g : dict of ndarray
        Per loop: the command column b_l and the signal row g_l.
    gains : dict of float
        Per loop: K_l of the design [rad/(rad/s)].
    airframe_states : tuple of str
    g_undelayed : dict of ndarray
        Per loop: the row reading the filtered signal before its delay.
    frame_delay_s : float
    """

    name: str
    states: tuple
    pilot_inputs: tuple
    outputs: tuple
    A0: np.ndarray
    B_pilot: np.ndarray
    C_out: np.ndarray
    loops: tuple
    b: Mapping
    g: Mapping
    gains: Mapping
    airframe_states: tuple
    g_undelayed: Mapping
    frame_delay_s: float = 0.0

    def a_matrix(self, gains: Mapping | None = None) -> np.ndarray:
        """A with the loops closed at ``gains`` (default: the design's) [1/s]."""
        gains = self.gains if gains is None else gains
        A = self.A0.copy()
        for name in self.loops:
            k = gains.get(name, 0.0)
            if k:
                A = A + k * np.outer(self.b[name], self.g[name])
        return A

    def closed_loop(self, gains: Mapping | None = None, name: str | None = None) -> ct.StateSpace:
        """Pilot surfaces -> airframe states with the loops closed (StateSpace, named)."""
        return ct.ss(self.a_matrix(gains), self.B_pilot, self.C_out,
                     np.zeros((self.C_out.shape[0], self.B_pilot.shape[1])),
                     states=[model_name(x) for x in self.states],
                     inputs=[model_name(x) for x in self.pilot_inputs],
                     outputs=[model_name(x) for x in self.outputs], name=name or self.name)

    def broken_loop(self, loop: str, gains: Mapping | None = None) -> ct.StateSpace:
        """P_l: from the SAS command of ``loop`` to its filtered signal, the other loops closed.

        The loop transfer function is L_l = -K_l P_l (:meth:`loop_transfer`). The
        Pade states of ``loop`` itself are in P_l.
        """
        if loop not in self.loops:
            raise KeyError(f"no {loop} loop on the {self.name} subsystem")
        gains = dict(self.gains if gains is None else gains)
        gains[loop] = 0.0
        A = self.a_matrix(gains)
        return ct.ss(A, self.b[loop][:, None], self.g[loop][None, :], np.zeros((1, 1)),
                     states=[model_name(x) for x in self.states], inputs=[f"sas_{loop}_command"],
                     outputs=[f"sas_{loop}_signal"], name=f"{loop} broken loop")

    def loop_frequency_response(self, loop: str, omega_rad_s, gains: Mapping | None = None,
                                exact_delay: bool = True) -> np.ndarray:
        """L_l(j omega) [-] (complex), the delay taken exactly as e^{-j omega T} by default.

        With ``exact_delay`` the loop's own Pade states are replaced by the exact delay.
        """
        gains = self.gains if gains is None else gains
        k = gains.get(loop, self.gains.get(loop, 0.0))
        w = np.asarray(omega_rad_s, dtype=float)
        if exact_delay and self.frame_delay_s > 0:
            P = self._broken_loop_without_delay(loop, gains)
            resp = _freqresp(P, w) * np.exp(-1j * w * self.frame_delay_s)
        else:
            resp = _freqresp(self.broken_loop(loop, gains), w)
        return -k * resp

    def _broken_loop_without_delay(self, loop: str, gains) -> ct.StateSpace:
        """P_l with the loop's own delay removed (its signal read before the delay)."""
        gains = dict(gains)
        gains[loop] = 0.0
        A = self.a_matrix(gains)
        g = self.g_undelayed[loop]
        return ct.ss(A, self.b[loop][:, None], g[None, :], np.zeros((1, 1)))

    def open_loop_roots(self) -> np.ndarray:
        return np.linalg.eigvals(self.A0)


def _freqresp(sys: ct.StateSpace, w: np.ndarray) -> np.ndarray:
    """Complex response of a SISO StateSpace at ``w`` [rad/s] (solves (j w I - A) x = B)."""
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    out = np.empty(w.size, dtype=complex)
    eye = np.eye(n)
    for i, wi in enumerate(w):
        x = np.linalg.solve(1j * wi * eye - A, B[:, 0])
        out[i] = (C[0] @ x) + D[0, 0]
    return out


def _pade_ss(delay_s: float, order: int):
    """State-space (A, B, C, D) of the Pade approximant of e^{-s T} (control.pade)."""
    num, den = ct.pade(delay_s, order)
    sys = ct.tf2ss(ct.tf(num, den))
    return (np.asarray(sys.A), np.asarray(sys.B).reshape(-1), np.asarray(sys.C).reshape(-1),
            float(np.asarray(sys.D).reshape(-1)[0]))


def augmented_subsystem(airframe: ct.StateSpace, design: SasDesign, name: str,
                        drop_states: Sequence[str] = ()) -> AugmentedSubsystem:
    """The airframe subsystem with actuators, washouts, delays and the design's loops.

    Parameters
    ----------
    airframe : control.StateSpace
        Airframe model with the project's state and input names (outputs = states);
        e.g. :attr:`rq4verify.linear.model.LinearModel.lateral` or a JSBSim
        linearization's.
    design : SasDesign
        Only the loops whose subsystem is ``name`` are used.
    name : {"longitudinal", "lateral"}
    drop_states : sequence of str
        Airframe states to leave out (e.g. ``psi``, which nothing feeds back).
    """
    names = short_names(airframe.state_labels)
    keep = [i for i, s in enumerate(names) if s not in drop_states]
    xs = tuple(names[i] for i in keep)
    A = np.asarray(airframe.A)[np.ix_(keep, keep)]
    B = np.asarray(airframe.B)[keep]
    surfaces = tuple(short_names(airframe.input_labels))
    loops = tuple(lp for lp in design.loops if lp.kind.subsystem == name)
    for lp in loops:
        if lp.kind.sensor not in xs or lp.kind.surface not in surfaces:
            raise InputError(f"the {name} model has no {lp.kind.sensor} state or {lp.kind.surface} "
                             f"input for the {lp.name} loop")
    tau = design.actuator_time_constant_s
    nx, nu = len(xs), len(surfaces)
    na = nu if tau is not None else 0
    washouts = [lp for lp in loops if lp.washout_time_constant_s is not None]
    nw = len(washouts)
    pade = None
    if design.frame_delay_s > 0:
        pade = _pade_ss(design.frame_delay_s, design.delay_pade_order)
    nz_each = 0 if pade is None else pade[0].shape[0]
    n = nx + na + nw + nz_each * len(loops)
    states = list(xs) + [f"actuator_{s}" for s in surfaces][:na] + [f"washout_{lp.name}" for lp in washouts]
    for lp in loops:
        states += [f"delay_{lp.name}_{i + 1}" for i in range(nz_each)]
    A0 = np.zeros((n, n))
    A0[:nx, :nx] = A
    Bp = np.zeros((n, nu))
    if na:
        A0[:nx, nx:nx + na] = B
        A0[nx:nx + na, nx:nx + na] = -np.eye(na) / tau
        Bp[nx:nx + na] = np.eye(nu) / tau
    else:
        Bp[:nx] = B
    b, g, g_und = {}, {}, {}
    iw = nx + na
    iz = nx + na + nw
    w_index = {lp.name: iw + i for i, lp in enumerate(washouts)}
    for j, lp in enumerate(loops):
        k = lp.kind
        i_sens = xs.index(k.sensor)
        i_surf = surfaces.index(k.surface)
        f = np.zeros(n)                       # filtered signal f_l = sensor (- washout state)
        f[i_sens] = 1.0
        if lp.name in w_index:
            iwl = w_index[lp.name]
            A0[iwl, i_sens] = 1.0 / lp.washout_time_constant_s   # w' = (r - w)/tau_w
            A0[iwl, iwl] = -1.0 / lp.washout_time_constant_s
            f[iwl] = -1.0                                       # H = 1 - 1/(tau_w s + 1)
        g_und[lp.name] = f
        if pade is not None:
            Ad, Bd, Cd, Dd = pade
            sl = slice(iz + j * nz_each, iz + (j + 1) * nz_each)
            A0[sl, sl] = Ad
            A0[sl, :] += np.outer(Bd, f)
            row = Dd * f
            row[sl] += Cd
            g[lp.name] = row
        else:
            g[lp.name] = f
        col = np.zeros(n)
        if na:
            col[nx + i_surf] = 1.0 / tau
        else:
            col[:nx] = B[:, i_surf]
        b[lp.name] = col
    C_out = np.zeros((nx, n))
    C_out[:, :nx] = np.eye(nx)
    aug = AugmentedSubsystem(name=name, states=tuple(states), pilot_inputs=surfaces, outputs=xs,
                             A0=A0, B_pilot=Bp, C_out=C_out, loops=tuple(lp.name for lp in loops),
                             b=b, g=g, gains={lp.name: lp.gain_rad_per_rad_s for lp in loops},
                             airframe_states=xs, g_undelayed=g_und,
                             frame_delay_s=design.frame_delay_s)
    return aug


# --------------------------------------------------------------------------- eigenvalue tracking
def label_open_loop_roots(aug: AugmentedSubsystem, airframe_modes: Modes) -> tuple:
    """A label for every eigenvalue of ``aug.A0``: the airframe modes and the FCS roots.

    Returns ``(labels, roots)``: labels like ``dutch_roll+``, ``dutch_roll-``,
    ``roll``, ``actuator_rudder``, ``washout_yaw``, ``delay_yaw_1``; roots in the
    same order. Airframe roots are matched to ``airframe_modes`` by nearest
    distance, the rest to the filters' known poles.
    """
    roots = np.linalg.eigvals(aug.A0)
    expected = []
    own = _SUBSYSTEM_MODES[aug.name]
    for name, mode in airframe_modes.items():
        if name not in own:
            continue
        lam = mode.eigenvalue
        if mode.wn_rad_s is not None:
            expected += [(f"{name}+", lam), (f"{name}-", lam.conjugate())]
        else:
            expected.append((name, lam))
    nx = len(aug.airframe_states)
    for s in aug.states[nx:]:
        if s.startswith("actuator_") or s.startswith("washout_"):
            expected.append((s, None))
    labels = [None] * roots.size
    # airframe roots: assignment on distance to the named mode roots
    named = [(lab, lam) for lab, lam in expected if lam is not None]
    fcs_pole = _fcs_poles(aug)
    for lab, pole in fcs_pole:
        named.append((lab, pole))
    extra = roots.size - len(named)
    targets = np.array([lam for _, lam in named], dtype=complex)
    cost = np.abs(roots[:, None] - targets[None, :]) / (1.0 + np.abs(targets[None, :]))
    if extra > 0:      # unnamed airframe roots (e.g. psi, or a non-classical pattern)
        cost = np.hstack([cost, np.full((roots.size, extra), 1e3)])
    r_i, c_i = linear_sum_assignment(cost)
    for r, c in zip(r_i, c_i):
        labels[r] = named[c][0] if c < len(named) else f"root_{c - len(named) + 1}"
    return tuple(labels), roots


_SUBSYSTEM_MODES = SUBSYSTEM_MODES   # rq4verify.vocabulary


def _fcs_poles(aug: AugmentedSubsystem):
    """(label, pole) of the actuator, washout and Pade states: eigenvalues of their diagonal block."""
    nx = len(aug.airframe_states)
    out = []
    for i, s in enumerate(aug.states[nx:], start=nx):
        if s.startswith("actuator_") or s.startswith("washout_"):
            out.append((s, complex(aug.A0[i, i])))
    # Pade blocks: eigenvalues of each loop's block
    for lp in aug.loops:
        idx = [i for i, s in enumerate(aug.states) if s.startswith(f"delay_{lp}_")]
        if idx:
            ev = np.linalg.eigvals(aug.A0[np.ix_(idx, idx)])
            for j, lam in enumerate(sorted(ev, key=lambda z: (z.real, z.imag))):
                out.append((f"delay_{lp}_{j + 1}", complex(lam)))
    return out


def track_eigenvalues(a_of, params: Sequence[float], roots0: np.ndarray, max_depth: int = 14):
    """Eigenvalues of ``a_of(p)`` along ``params``, each one followed continuously from ``roots0``.

    Between consecutive parameters the eigenvalues are matched by a minimum-cost
    assignment (scipy.optimize.linear_sum_assignment on |lambda_i - mu_j|); where a
    match moves more than a quarter of the smallest separation of the previous
    roots (an ambiguous step, e.g. near a collision), the interval is halved, up to
    ``max_depth`` times. This is root-locus tracking: labels stay with their branch.

    Returns
    -------
    ndarray, shape (len(params), n)
        Column i follows ``roots0[i]``.
    """
    out = np.empty((len(params), roots0.size), dtype=complex)
    prev = np.asarray(roots0, dtype=complex)
    p_prev = params[0]
    out[0] = _match(prev, np.linalg.eigvals(a_of(p_prev)))
    prev = out[0]
    for k in range(1, len(params)):
        prev = _track_step(a_of, p_prev, params[k], prev, max_depth)
        out[k] = prev
        p_prev = params[k]
    return out


def _match(prev: np.ndarray, new: np.ndarray) -> np.ndarray:
    cost = np.abs(prev[:, None] - new[None, :])
    r, c = linear_sum_assignment(cost)
    out = np.empty_like(prev)
    out[r] = new[c]
    return out


def _separation(roots: np.ndarray) -> float:
    d = np.abs(roots[:, None] - roots[None, :])
    d[np.diag_indices_from(d)] = np.inf
    return float(np.min(d)) if roots.size > 1 else np.inf


def _track_step(a_of, p0, p1, prev, depth):
    new = _match(prev, np.linalg.eigvals(a_of(p1)))
    moved = float(np.max(np.abs(new - prev)))
    sep = _separation(prev)
    if moved <= 0.25 * sep or depth <= 0 or moved < 1e-12 * (1.0 + np.max(np.abs(prev))):
        return new
    pm = 0.5 * (p0 + p1)
    mid = _track_step(a_of, p0, pm, prev, depth - 1)
    return _track_step(a_of, pm, p1, mid, depth - 1)


# --------------------------------------------------------------------------- closed-loop modes
#: A closed-loop root belongs to the airframe when at least this share of its participation
#: factors is on airframe states (the rest on actuators, washouts, delays).
AIRFRAME_PARTICIPATION_MIN = 0.5


def airframe_participation(A: np.ndarray, root: complex, n_airframe: int) -> float:
    """Share of the participation factors of ``root`` on the first ``n_airframe`` states [-].

    Participation factor of state k in mode i: p_ki = |v_ki w_ik|, v the right and w
    the left eigenvectors (W = V^-1), normalized over k (Perez-Arriaga, Verghese &
    Schweppe, IEEE Trans. PAS 101(9), 1982, eq. 9). 1: the mode lives in the airframe;
    near 0: it is a filter or actuator root.
    """
    w, V = np.linalg.eig(A)
    i = int(np.argmin(np.abs(w - root)))
    W = np.linalg.inv(V)
    p = np.abs(V[:, i] * W[i, :])
    tot = p.sum()
    return float(p[:n_airframe].sum() / tot) if tot > 0 else 0.0


@dataclass(frozen=True)
class ClosedLoopModes:
    """The closed loop's roots, each named after the open-loop root its branch starts from.

    Attributes
    ----------
    modes : Modes
        The classical modes (a pair that split into two real roots is given by
        its faster root as a real :class:`Mode`; check ``wn_rad_s``).
    roots : dict
        label -> closed-loop root [1/s] for every branch (airframe and FCS).
    open_loop_roots : dict
        label -> open-loop root [1/s] (every gain at zero).
    participation : dict
        label -> share of the root's participation on airframe states
        (:func:`airframe_participation`).
    """

    modes: Modes
    roots: Mapping
    open_loop_roots: Mapping
    participation: Mapping = field(default_factory=dict)

    def to_dict(self) -> dict:
        def c(z):
            return [float(z.real), float(z.imag)]
        return {"modes": self.modes.to_dict(),
                "roots": {k: c(v) for k, v in self.roots.items()},
                "open_loop_roots": {k: c(v) for k, v in self.open_loop_roots.items()},
                "airframe_participation": dict(self.participation)}


def _modes_from_tracks(labels, roots_cl) -> Modes:
    byname = dict(zip(labels, roots_cl))
    out = {}
    for name in ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "height"):
        if f"{name}+" in byname:
            lam = byname[f"{name}+"]
            other = byname[f"{name}-"]
            if abs(lam.imag) > 1e-9 and abs(lam - other.conjugate()) <= 1e-6 * (1 + abs(lam)):
                out[name] = Mode.from_eigenvalue(name, lam)
            else:      # the pair split: report the slower-decaying real root (the one that governs)
                lam = max((lam, other), key=lambda z: z.real)
                out[name] = Mode.from_eigenvalue(name, complex(lam.real, 0.0))
        elif name in byname:
            out[name] = Mode.from_eigenvalue(name, byname[name])
        else:
            out[name] = None
    return Modes(**out)


def _track_to(aug: AugmentedSubsystem, gains: Mapping, airframe_modes: Modes, steps: int = 24):
    """Closed-loop roots of ``aug`` at ``gains``, tracked from the open loop (all gains x s, s: 0 -> 1)."""
    labels, roots0 = label_open_loop_roots(aug, airframe_modes)
    if not aug.loops or not any(gains.get(n, 0.0) for n in aug.loops):
        return labels, roots0, roots0
    dA = aug.a_matrix(gains) - aug.A0
    s = np.linspace(0.0, 1.0, steps + 1)
    tr = track_eigenvalues(lambda p: aug.A0 + p * dA, s, roots0)
    return labels, roots0, tr[-1]


@dataclass(frozen=True, eq=False)
class ClosedLoopModel:
    """An aircraft's linear model with a SAS design closed: the interface of a LinearModel.

    ``longitudinal`` and ``lateral`` map the pilot's surface commands [rad] to the
    airframe states (the outputs of the open-loop model, so time-domain code that
    flies a :class:`rq4verify.linear.model.LinearModel` flies this one unchanged);
    their states include the actuators, washouts and delay states. ``modes`` are
    tracked from the open loop (:class:`ClosedLoopModes`).

    Attributes
    ----------
    aircraft, trim
        Those of the open-loop model.
    design : SasDesign
    augmented : dict
        ``{"longitudinal": AugmentedSubsystem, "lateral": AugmentedSubsystem}`` (psi
        kept in the lateral one: nothing feeds it back).
    open_loop_modes : Modes
    altitude_coupled : bool
    """

    aircraft: object
    trim: object
    design: SasDesign
    augmented: Mapping
    open_loop_modes: Modes
    altitude_coupled: bool = False
    closed_loop_modes: ClosedLoopModes | None = None

    @property
    def condition(self):
        return self.trim.condition

    @property
    def longitudinal(self) -> ct.StateSpace:
        return self.augmented["longitudinal"].closed_loop(name="longitudinal")

    @property
    def lateral(self) -> ct.StateSpace:
        return self.augmented["lateral"].closed_loop(name="lateral")

    @property
    def modes(self) -> Modes:
        return self.closed_loop_modes.modes

    def loop(self, name: str) -> AugmentedSubsystem:
        """The augmented subsystem carrying loop ``name``."""
        return self.augmented[_kind(name).subsystem]

    def loop_frequency_response(self, name: str, omega_rad_s, exact_delay: bool = True):
        """L(j omega) of loop ``name`` broken at its SAS command, the others closed."""
        return self.loop(name).loop_frequency_response(name, omega_rad_s, exact_delay=exact_delay)

    def to_dict(self) -> dict:
        return {"design": self.design.to_dict(), "altitude_coupled": self.altitude_coupled,
                "open_loop_modes": self.open_loop_modes.to_dict(),
                "closed_loop": self.closed_loop_modes.to_dict()}


def closed_loop_model(longitudinal: ct.StateSpace, lateral: ct.StateSpace, design: SasDesign,
                      aircraft=None, trim=None, altitude_coupled: bool = False) -> ClosedLoopModel:
    """Close ``design`` around a pair of airframe models (analytic, or a JSBSim linearization).

    Parameters
    ----------
    longitudinal, lateral : control.StateSpace
        Airframe models with the project's state and input names (outputs = states).
    design : SasDesign
    aircraft, trim
        Carried along (e.g. those of a :class:`rq4verify.linear.model.LinearModel`).
    """
    lon = augmented_subsystem(longitudinal, design, "longitudinal")
    lat = augmented_subsystem(lateral, design, "lateral")
    open_modes = identify_modes(longitudinal, lateral)
    labels_all, cl_all, ol_all, part = [], [], [], {}
    # modes without the ignorable psi (its zero root): the lateral subsystem without it
    for aug in (lon, augmented_subsystem(_drop(lateral, ("psi",)), design, "lateral")):
        labels, r0, r1 = _track_to(aug, aug.gains, open_modes)
        labels_all += labels
        ol_all += list(r0)
        cl_all += list(r1)
        A = aug.a_matrix()
        for lab, z in zip(labels, r1):
            part[lab] = airframe_participation(A, z, len(aug.airframe_states))
    modes = _modes_from_tracks(labels_all, cl_all)
    clm = ClosedLoopModes(modes=modes, roots=dict(zip(labels_all, cl_all)),
                          open_loop_roots=dict(zip(labels_all, ol_all)), participation=part)
    return ClosedLoopModel(aircraft=aircraft, trim=trim, design=design,
                           augmented={"longitudinal": lon, "lateral": lat},
                           open_loop_modes=open_modes, altitude_coupled=altitude_coupled,
                           closed_loop_modes=clm)


def _drop(sys: ct.StateSpace, drop) -> ct.StateSpace:
    keep = [i for i, s in enumerate(short_names(sys.state_labels)) if s not in drop]
    names = [list(sys.state_labels)[i] for i in keep]      # the model's own labels, kept
    return ct.ss(np.asarray(sys.A)[np.ix_(keep, keep)], np.asarray(sys.B)[keep], np.eye(len(keep)),
                 np.zeros((len(keep), sys.ninputs)), states=names, outputs=names,
                 inputs=list(sys.input_labels))
