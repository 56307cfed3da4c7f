"""JSBSim's integration schemes: the set the validation flies, JSBSim's defaults, and a guard.

``FGPropagate::Run`` (JSBSim 1.3, ``src/models/FGPropagate.cpp``) integrates four groups of
states, each with its own explicit scheme, chosen per run through four properties:

=================================================  ==========================================
property                                           states
=================================================  ==========================================
``simulation/integrator/rate/rotational``          inertial body rates p, q, r
``simulation/integrator/rate/translational``       inertial velocity (V, flight-path angles)
``simulation/integrator/position/rotational``      attitude quaternion (theta, phi, psi)
``simulation/integrator/position/translational``   inertial position (h)
=================================================  ==========================================

Scheme codes (``FGPropagate::eIntegrateType``): 1 rectangular Euler ``dt f_n``; 2 JSBSim's
"trapezoidal" ``dt (f_n + f_{n-1})/2`` (explicit, first order, not the implicit rule);
3 Adams-Bashforth 2; 4 Adams-Bashforth 3 ``dt (23 f_n - 16 f_{n-1} + 5 f_{n-2})/12``;
5 Adams-Bashforth 4 (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., 1993, III.1,
Table 1.1). All use the derivatives at state n; JSBSim keeps a five-deep derivative history
for every scheme, filled with the current derivative by ``InitializeDerivatives()`` at the
end of ``RunIC()`` and of ``FGTrim::DoTrim()``, so a run from a trim starts with a
consistent history.

JSBSim's defaults are (1, 3, 1, 4): Euler on the body rates and the attitude. At its
default 1/120 s step Euler moves the RQ-4A's short-period zeta by -0.020 (mission) and the
roll time constant by -1.5 %; AB3 on all four groups at the same step moves them by
+0.0001 and -0.002 % (study of issue 12, /work/scratch/integrators/report.md, measured in
JSBSim and predicted to 1e-5 by :mod:`rq4verify.compare.time.companion`), costs the same per
step (5.15 vs 5.34 us), has the largest stability region of the higher-order schemes
(|lambda| dt <= 0.545 on the real axis, about 0.72 on the imaginary axis; AB4: 0.30) and its
parasitic roots die within six frames at |lambda| dt <= 0.1. That set,
:data:`VALIDATION_INTEGRATORS`, is the one every validation run flies.

Where JSBSim resets them: ``FGPropagate::InitModel()`` puts the defaults back; it runs from
``FGFDMExec::LoadModel``, ``LoadPlanet`` and ``ResetToInitialConditions`` (also the
``simulation/reset`` property). The set survives ``run_ic``, ``do_trim``, ``set_dt``,
``run`` and ``FGLinearization``. :func:`rq4verify.nonlinear.fdm.load_model` applies a set
right after loading; :func:`check_integrators` is the guard where runs start.

This module does not import JSBSim (it is also the coefficient table of the discrete
companion model in :mod:`rq4verify.compare.time.companion`).
"""

from __future__ import annotations

from dataclasses import dataclass

from rq4verify.linear.errors import Rq4VerifyError

__all__ = ["IntegratorSet", "Scheme", "SCHEMES", "PROPERTIES", "JSBSIM_DEFAULTS",
           "VALIDATION_INTEGRATORS", "VALIDATION_INTEGRATORS_REASON", "IntegratorError",
           "apply_integrators", "read_integrators", "check_integrators", "loop_delay_frames",
           "loop_delay_s"]

#: The four JSBSim properties, in the order of the :class:`IntegratorSet` fields.
PROPERTIES = ("simulation/integrator/rate/rotational", "simulation/integrator/rate/translational",
              "simulation/integrator/position/rotational",
              "simulation/integrator/position/translational")


@dataclass(frozen=True)
class Scheme:
    """One of JSBSim's explicit integration schemes.

    Attributes
    ----------
    code : int
        Value of the ``simulation/integrator/...`` property.
    name : str
    coefficients : tuple of float
        beta_j of ``x_{n+1} = x_n + dt sum_j beta_j f_{n-j}`` (``FGPropagate::Integrate``).
    order : int
        Order of accuracy p (local error O(dt^{p+1})).
    input_hold : {"zoh", "foh"}
        How the scheme sees a command sampled once per frame: Euler integrates each
        derivative sample over the whole frame (a zero-order hold); the multistep schemes
        integrate the polynomial through the last derivative samples, i.e. the samples
        joined by straight lines (a first-order hold). Measured in JSBSim for Euler and AB3
        (issue 12 study, section 2b: AB3 aileron-step p NRMSE 0.271 % against ZOH, 0.083 %
        against FOH, both one frame late).
    """

    code: int
    name: str
    coefficients: tuple
    order: int
    input_hold: str

    @property
    def steps(self) -> int:
        """Derivative samples the scheme uses (k of a k-step method)."""
        return len(self.coefficients)


#: JSBSim's schemes by property code (5-6 Buss/local-linearization exist only for attitude).
SCHEMES = {
    1: Scheme(1, "Euler", (1.0,), 1, "zoh"),
    2: Scheme(2, "trapezoidal (explicit)", (0.5, 0.5), 1, "foh"),
    3: Scheme(3, "AB2", (1.5, -0.5), 2, "foh"),
    4: Scheme(4, "AB3", (23.0 / 12.0, -16.0 / 12.0, 5.0 / 12.0), 3, "foh"),
    5: Scheme(5, "AB4", (55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0), 4, "foh"),
}


class IntegratorError(Rq4VerifyError, RuntimeError):
    """A JSBSim instance does not fly the integrator set the run asked for."""


@dataclass(frozen=True)
class IntegratorSet:
    """Scheme codes of JSBSim's four integrator groups (see the module docstring).

    Attributes
    ----------
    rate_rotational, rate_translational, position_rotational, position_translational : int
        Codes of :data:`SCHEMES`.
    """

    rate_rotational: int
    rate_translational: int
    position_rotational: int
    position_translational: int

    def __post_init__(self):
        for name, code in zip(self.field_names(), self.codes):
            if code not in SCHEMES:
                raise ValueError(f"integrator {name} = {code!r}: use one of {sorted(SCHEMES)}")

    @staticmethod
    def field_names() -> tuple:
        return ("rate_rotational", "rate_translational", "position_rotational",
                "position_translational")

    @property
    def codes(self) -> tuple:
        """(rate/rotational, rate/translational, position/rotational, position/translational)."""
        return tuple(getattr(self, f) for f in self.field_names())

    def scheme(self, group: str) -> Scheme:
        """The :class:`Scheme` of ``group`` (a field name)."""
        return SCHEMES[getattr(self, group)]

    @property
    def schemes(self) -> tuple:
        return tuple(SCHEMES[c] for c in self.codes)

    @property
    def input_hold(self) -> str:
        """How a sampled command enters: the hold of the rate schemes that integrate the
        accelerations the command drives (``zoh`` if either is Euler, else ``foh``)."""
        rates = (self.scheme("rate_rotational"), self.scheme("rate_translational"))
        return "zoh" if any(s.input_hold == "zoh" for s in rates) else "foh"

    @property
    def label(self) -> str:
        """``AB3 (4, 4, 4, 4)``; ``Euler/AB2/Euler/AB3 (1, 3, 1, 4)`` for a mixed set."""
        names = [s.name for s in self.schemes]
        what = names[0] if len(set(names)) == 1 else "/".join(names)
        return f"{what} {self.codes}"

    def properties(self) -> dict:
        """``{JSBSim property: code}``."""
        return dict(zip(PROPERTIES, self.codes))

    def to_dict(self) -> dict:
        return {"codes": list(self.codes), "label": self.label,
                "properties": self.properties(),
                "schemes": [s.name for s in self.schemes], "input_hold": self.input_hold}


#: JSBSim's own defaults (``FGPropagate::InitModel``): Euler, AB2, Euler, AB3.
JSBSIM_DEFAULTS = IntegratorSet(1, 3, 1, 4)

#: The set every validation run flies: AB3 on all four groups. Free flight only: on the
#: ground the stiff gear contacts do not settle at 1/120 s with it (the Navion at rest rocks
#: on its mains, 0.0669/0.0720 m against the 0.0695 m static deflection, after 80 s), where
#: JSBSim's defaults settle to 5e-6 m; no validation run touches the ground
#: (rq4verify.nonlinear.trim.TERRAIN_ELEVATION_M).
VALIDATION_INTEGRATORS = IntegratorSet(4, 4, 4, 4)

VALIDATION_INTEGRATORS_REASON = (
    "AB3 on all four JSBSim integrators: at the 1/120 s default step it moves the RQ-4A's "
    "short-period zeta by +0.0001 and roll tau by -0.002 % (JSBSim's Euler defaults: -0.020 and "
    "-1.5 %), at the same cost per step; the largest stability region of the higher-order "
    "schemes (abs(lambda) dt <= 0.545 on the real axis, AB4 0.30) and parasitic roots that die "
    "within six frames at abs(lambda) dt <= 0.1 (issue 12 study)")


def apply_integrators(fdm, integrators: IntegratorSet) -> None:
    """Set the four ``simulation/integrator/...`` properties of ``fdm``."""
    for prop, code in integrators.properties().items():
        fdm[prop] = float(code)


def read_integrators(fdm) -> IntegratorSet:
    """The set ``fdm`` integrates with now."""
    return IntegratorSet(*(int(round(fdm[p])) for p in PROPERTIES))


def check_integrators(fdm, expected: IntegratorSet) -> IntegratorSet:
    """The guard where runs start: IntegratorError unless ``fdm`` flies ``expected``.

    Something reset the properties (``reset_to_initial_conditions``, ``simulation/reset``,
    ``load_planet`` put JSBSim's defaults back) if this fails: re-apply the set after it.
    """
    got = read_integrators(fdm)
    if got != expected:
        raise IntegratorError(f"JSBSim integrates with {got.label}, the run asked for "
                              f"{expected.label}: something reset the integrators (loading, "
                              f"a reset or a planet file); apply them again after it")
    return got


def loop_delay_frames(scheme: Scheme) -> float:
    """Frames a feedback loop sensing and driving the states ``scheme`` integrates reads its
    derivative late: 1/2 + sum_j j beta_j.

    JSBSim integrates first in a frame, then runs the FCS on the new states and the forces on
    its output, so a rate sensed in frame n drives the derivative f_n of the same frame; the
    exact increment is dt f(t_n + dt/2) to second order, the scheme takes dt sum_j beta_j
    f_{n-j} (sum_j beta_j = 1). Euler: 1/2 (half a frame); trapezoidal (explicit): 1;
    AB2, AB3, AB4: 0 (their sum_j j beta_j is -1/2). Measured on the RQ-4A's broken yaw loop
    (:mod:`rq4verify.nonlinear.sas`).
    """
    frames = 0.5 + sum(j * b for j, b in enumerate(scheme.coefficients))
    return 0.0 if abs(frames) < 1e-12 else frames


def loop_delay_s(integrators: IntegratorSet, dt_s: float) -> tuple[float, str]:
    """(delay [s], why) of a body-rate loop flown with ``integrators`` at ``dt_s`` [s]: the
    body-rate integrator's :func:`loop_delay_frames` (the loops sense and drive body rates)."""
    scheme = integrators.scheme("rate_rotational")
    frames = loop_delay_frames(scheme)
    return frames * dt_s, (f"body-rate integrator {scheme.name} (beta "
                           f"{', '.join(f'{b:.4g}' for b in scheme.coefficients)}) at dt = {dt_s:.6g} s: "
                           f"the loop reads its derivative {frames:g} frame late "
                           f"({frames * dt_s * 1e3:.3g} ms)")
