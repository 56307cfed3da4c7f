"""SAS gains from the linear model: targets, a 1-D root-locus search per loop, the design.

Method (per loop, the loops already designed closed; roll, then yaw, then pitch)
--------------------------------------------------------------------------------
1. The gain's sign damps the loop's rate (:func:`rq4verify.linear.sas.damping_sign`).
2. Its scale comes from the aircraft: K_ref = omega_m / |b| [rad/(rad/s)], omega_m the
   open-loop frequency of the mode the loop damps (wn, or 1/tau for the roll
   subsidence), b the rate acceleration per radian of surface. At K_ref the feedback
   adds a rate-damping term of omega_m, which moves zeta by about 1/2: the designs
   of interest lie within a few decades of it.
3. Root locus: the closed-loop eigenvalues on ``K_ref x 10^u``, u from
   :data:`SEARCH_DECADES`, each branch followed from the open loop
   (:func:`rq4verify.linear.sas.track_eigenvalues`), the targets evaluated on
   the mode's branch at every gain. The first interval of gains meeting every
   target is refined at both ends by bisection.
4. The design gain is the geometric centre of that interval,
   K = sqrt(K_lo K_hi): the gain error (in dB) that can be tolerated before a
   target is lost is the same in both directions, 20 log10(K_hi / K) dB.

Targets (:class:`SasTargets`)
-----------------------------
* Dutch roll (yaw damper): zeta_d >= 0.4, zeta_d wn_d >= 0.35 rad/s, and wn_d no
  lower than the Level 1 minimum of MIL-F-8785C Table VI for the aircraft's Class
  and Category (0.4 rad/s for Classes II/III; 1.0 for I/IV in Categories A, C). The
  two damping targets are at or above Table VI's Level 1 minimums in every
  Category (Category A, the strictest: zeta 0.19, zeta wn 0.35; B: 0.08, 0.15;
  C: 0.08, 0.10-0.15): :func:`level1_check` verifies it for the Class and Category.
* Short period (pitch damper): 0.5 <= zeta_sp <= 0.8, inside Table IV's Level 1
  range of every Category (A and C: 0.35-1.30; B: 0.30-2.00).
* Roll subsidence (roll damper): tau_R at most half its open-loop value (the
  damper doubles the roll damping) and at most Table VII's Level 1 maximum,
  and still a real root (before it meets the actuator root).
* Every loop: the closed loop has no unstable root that the open loop did not
  have, and the mode's branch keeps its character (oscillatory for the Dutch roll
  and the short period, real for the roll subsidence).

Washout (yaw damper): tau_w = :data:`WASHOUT_SEPARATION` / wn_d, a corner a factor 5
below the Dutch roll: at wn_d its phase lead is atan(1/5) = 11.3 deg and its gain
loss 0.17 dB, so the damper acts on the Dutch roll almost as a pure rate feedback,
while a steady yaw rate (a turn) washes out in tau_w. The corner must also lie at
least that factor above the spiral root, |lambda_s| <= (1/tau_w)/5, so that the
washout sits in the gap between the two modes; otherwise the design says so.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .errors import InputError
from .flying_qualities import (DEFAULT_CATEGORY, AircraftClass, FlyingQualityInputs, assess,
                               check_category, default_criteria, dutch_roll_phi_beta,
                               resolve_class)
from .modes import Modes
from .sas import (AIRFRAME_PARTICIPATION_MIN, LOOP_KINDS, airframe_participation, LOOP_NAMES, ClosedLoopModel, SasDesign, SasLoop, _kind,
                  actuator_time_constant, augmented_subsystem, closed_loop_model, damping_sign,
                  label_open_loop_roots, rate_effectiveness, track_eigenvalues, _drop)

__all__ = ["SasTargets", "TargetCheck", "Level1Check", "LoopDesign", "SasDesignResult",
           "WASHOUT_SEPARATION", "SEARCH_DECADES", "SEARCH_POINTS", "design_sas",
           "washout_time_constant", "level1_check", "GoalShortfall", "LocusBest", "GOAL_SOURCE", "target_checks", "closed_loop_inputs",
           "closed_loop_flying_qualities"]

#: Washout corner = wn_d / WASHOUT_SEPARATION (module docstring).
WASHOUT_SEPARATION = 5.0
#: Gain search range, decades of K_ref below and above it.
SEARCH_DECADES = (-3.0, 1.5)
#: Points of the gain grid (log-spaced) before the interval ends are refined.
SEARCH_POINTS = 361
#: Bisection steps at each end of the feasible interval (relative resolution 2^-40).
BISECTION_STEPS = 40


@dataclass(frozen=True)
class SasTargets:
    """Design targets of the loops (module docstring for where they come from).

    Parameters
    ----------
    dutch_roll_zeta_min : float
        Least Dutch-roll damping ratio [-] of the yaw damper.
    dutch_roll_zeta_wn_min_rad_s : float
        Least zeta_d wn_d [rad/s] of the yaw damper.
    short_period_zeta_min, short_period_zeta_max : float
        Band of the short-period damping ratio [-] of the pitch damper.
    roll_tau_fraction : float
        tau_R closed loop <= this fraction of tau_R open loop [-] (roll damper).

    Raises
    ------
    InputError
        A target that is not a positive number, an empty short-period band, a roll fraction
        of 1 or more.
    """

    dutch_roll_zeta_min: float = 0.4
    dutch_roll_zeta_wn_min_rad_s: float = 0.35
    short_period_zeta_min: float = 0.5
    short_period_zeta_max: float = 0.8
    roll_tau_fraction: float = 0.5

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"SAS target {f.name} must be a positive number, got {v!r}")
        if self.short_period_zeta_min >= self.short_period_zeta_max:
            raise InputError("SAS target short_period_zeta_min must be below short_period_zeta_max")
        if self.roll_tau_fraction >= 1.0:
            raise InputError("SAS target roll_tau_fraction must be below 1 (a roll damper shortens tau_R)")

    def to_dict(self) -> dict:
        """The targets as plain data.

        Returns
        -------
        dict
            ``{field: value}``.
        """
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class TargetCheck:
    """One target of one loop at the design point.

    Attributes
    ----------
    loop, quantity : str
    value, bound : float
    kind : {"min", "max"}
    met : bool
    source : str
        Where the bound comes from.
    """

    loop: str
    quantity: str
    value: float | None
    bound: float
    kind: str
    met: bool
    source: str
    goal: bool = False

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


#: The ``source`` of a design goal (a target beyond the MIL-F-8785C Level 1 requirement).
GOAL_SOURCE = "design target"


@dataclass(frozen=True)
class LocusBest:
    """The best value of one goal quantity on a loop's root locus, requirements held.

    Attributes
    ----------
    washout_time_constant_s : float or None
        The washout of that locus [s] (None: pure rate feedback, the limit tau_w -> inf).
    label : str
        Which washout: the design's, the longest the spiral separation allows, none.
    value : float or None
        The best value over the searched gains (largest for a minimum, smallest for a maximum).
    gain_rad_per_rad_s : float or None
        The gain where it is reached (signed).
    """

    washout_time_constant_s: float | None
    label: str
    value: float | None
    gain_rad_per_rad_s: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class GoalShortfall:
    """A design goal no gain of the loop's architecture reaches (the requirements held).

    Attributes
    ----------
    loop, quantity, kind : str
    bound : float
        The goal.
    achieved : float or None
        At the design gain.
    best : LocusBest
        The best over the gain range with the design's filters: the root-locus branch's
        maximum (minimum) of the quantity; ``best.value`` short of ``bound`` proves the
        goal out of reach of the loop as built.
    other_bounds : tuple of LocusBest
        The same bound for the washout the spiral separation still allows and for none.
    shortfall : float
        (bound - best) / bound for a minimum, (best - bound) / bound for a maximum (> 0).
    reason : str
    """

    loop: str
    quantity: str
    kind: str
    bound: float
    achieved: float | None
    best: LocusBest
    other_bounds: tuple
    shortfall: float
    reason: str

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["best"] = self.best.to_dict()
        d["other_bounds"] = [b.to_dict() for b in self.other_bounds]
        return d


@dataclass(frozen=True)
class Level1Check:
    """Whether a design target lies inside MIL-F-8785C Level 1 for the Class and Category."""

    loop: str
    quantity: str
    target: float
    kind: str
    level1_bound: float | None
    inside_level1: bool
    reference: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _level1_bounds(criteria_key: str, category: str, aircraft_class: str) -> dict:
    crit = default_criteria()[criteria_key]
    out = {}
    for row in crit.rows_for(category, aircraft_class):
        out.update(row.levels.get(1, {}))
    return out


def level1_check(targets: SasTargets, aircraft_class: str, category: str = DEFAULT_CATEGORY) -> tuple:
    """Each damping target against Table VI / Table IV Level 1 for the Class and Category."""
    category = check_category(category)
    dr = _level1_bounds("dutch_roll", category, aircraft_class)
    sp = _level1_bounds("short_period_damping", category, aircraft_class)
    ref_dr = default_criteria()["dutch_roll"].reference
    ref_sp = default_criteria()["short_period_damping"].reference

    def chk(loop, q, target, kind, bound, ref):
        inside = bound is None or (target >= bound if kind == "min" else target <= bound)
        return Level1Check(loop, q, target, kind, bound, inside, ref)

    return (chk("yaw", "dutch_roll.zeta", targets.dutch_roll_zeta_min, "min", dr.get("zeta_min"), ref_dr),
            chk("yaw", "dutch_roll.zeta_wn_rad_s", targets.dutch_roll_zeta_wn_min_rad_s, "min",
                dr.get("zeta_wn_min_rad_s"), ref_dr),
            chk("pitch", "short_period.zeta", targets.short_period_zeta_min, "min", sp.get("zeta_min"), ref_sp),
            chk("pitch", "short_period.zeta", targets.short_period_zeta_max, "max", sp.get("zeta_max"), ref_sp))


def washout_time_constant(dutch_roll_wn_rad_s: float, spiral_root: float | None = None) -> tuple:
    """tau_w = WASHOUT_SEPARATION / wn_d [s] and a note on the spiral separation."""
    if not dutch_roll_wn_rad_s or dutch_roll_wn_rad_s <= 0:
        raise InputError("a yaw-damper washout needs an oscillatory open-loop Dutch roll")
    tau = WASHOUT_SEPARATION / dutch_roll_wn_rad_s
    corner = 1.0 / tau
    note = (f"washout tau_w = {WASHOUT_SEPARATION:g}/wn_d = {tau:.3f} s (corner {corner:.4g} rad/s, "
            f"wn_d {dutch_roll_wn_rad_s:.4g} rad/s: phase lead {math.degrees(math.atan(1 / WASHOUT_SEPARATION)):.1f} "
            f"deg, gain -{10 * math.log10(1 + WASHOUT_SEPARATION ** -2):.2f} dB at wn_d)")
    if spiral_root is not None and spiral_root != 0.0:
        ratio = corner / abs(spiral_root)
        ok = ratio >= WASHOUT_SEPARATION
        note += (f"; spiral |lambda| {abs(spiral_root):.3g} 1/s, {ratio:.3g} times below the corner"
                 + ("" if ok else f": less than {WASHOUT_SEPARATION:g}, the washout does not separate "
                                  f"the spiral from the Dutch roll"))
    return tau, note


# --------------------------------------------------------------------------- criteria on a branch
@dataclass(frozen=True)
class _Context:
    """What every evaluation of the targets needs: the targets, the open loop, the condition."""

    targets: SasTargets
    open_modes: Modes
    category: str
    aircraft_class: AircraftClass
    altitude_m: float
    speed_mps: float
    gravity_mps2: float
    dr_wn_min: float | None
    roll_tau_max: float | None
    gain_margin: float = 0.0


def _n_alpha(aug, A: np.ndarray, speed_mps: float, gravity_mps2: float):
    """n/alpha [g/rad] (8785C 6.2.5) of a longitudinal augmented subsystem with dynamics ``A``.

    Constant speed: the speed, attitude and altitude states are left out; the FCS
    states stay. Pilot elevator step, steady state, n_z = V q_ss / g at alpha' = 0.
    """
    keep = [i for i, s in enumerate(aug.states) if s not in ("V", "theta", "h")]
    names = [aug.states[i] for i in keep]
    B = aug.B_pilot[keep, list(aug.pilot_inputs).index("elevator")]
    try:
        x = np.linalg.solve(A[np.ix_(keep, keep)], -B)
    except np.linalg.LinAlgError:
        return None
    a_ss, q_ss = x[names.index("alpha")], x[names.index("q")]
    if a_ss == 0.0 or not np.isfinite(a_ss):
        return None
    return float(speed_mps * q_ss / (gravity_mps2 * a_ss))


def _phi_beta(aug, A: np.ndarray, root: complex) -> float:
    """|phi/beta| of the eigenvector of ``A`` at ``root`` (the Dutch roll's)."""
    w, V = np.linalg.eig(A)
    i = int(np.argmin(np.abs(w - root)))
    st = list(aug.states)
    return float(abs(V[st.index("phi"), i]) / abs(V[st.index("beta"), i]))


def _osc(mode) -> bool:
    return mode is not None and mode.wn_rad_s is not None


def _inputs(modes: Modes, aug_lon, A_lon, aug_lat, A_lat, ctx: _Context, source: str) -> FlyingQualityInputs:
    """Criterion inputs from closed-loop modes; n/alpha and phi/beta from the subsystems given."""
    sp, ph, dr = modes.short_period, modes.phugoid, modes.dutch_roll
    fin = (lambda x: None if x is None or not math.isfinite(x) else float(x))
    n_alpha = (_n_alpha(aug_lon, A_lon, ctx.speed_mps, ctx.gravity_mps2)
               if aug_lon is not None and _osc(sp) else None)
    phi_beta = _phi_beta(aug_lat, A_lat, dr.eigenvalue) if aug_lat is not None and _osc(dr) else None
    real = (lambda m: m is not None and m.wn_rad_s is None)
    return FlyingQualityInputs(
        altitude_m=ctx.altitude_m, speed_mps=ctx.speed_mps, gravity_mps2=ctx.gravity_mps2,
        short_period_wn_rad_s=sp.wn_rad_s if _osc(sp) else None,
        short_period_zeta=sp.zeta if _osc(sp) else None, n_alpha_g_per_rad=n_alpha,
        phugoid_wn_rad_s=ph.wn_rad_s if _osc(ph) else None, phugoid_zeta=ph.zeta if _osc(ph) else None,
        dutch_roll_wn_rad_s=dr.wn_rad_s if _osc(dr) else None, dutch_roll_zeta=dr.zeta if _osc(dr) else None,
        dutch_roll_phi_beta=phi_beta,
        roll_tau_s=fin(modes.roll.tau_s) if real(modes.roll) else None,
        spiral_tau_s=fin(modes.spiral.tau_s) if real(modes.spiral) else None, source=source)


def _loop_targets(loop: str, modes: Modes, ctx: _Context, participation: float | None = None,
                  level: int | None = None) -> list[TargetCheck]:
    """The targets of ``loop`` evaluated on closed-loop ``modes``.

    ``participation``: the airframe share of the mode's branch root
    (:func:`rq4verify.linear.sas.airframe_participation`); ``level``: the mode's
    MIL-F-8785C level in the closed loop (Level 1 is a target of every loop).
    """
    t = ctx.targets
    kind = _kind(loop)
    out = []
    if participation is not None:
        out.append(_chk(loop, f"{kind.mode}.airframe_participation", participation,
                        AIRFRAME_PARTICIPATION_MIN, "min",
                        "the branch is still the airframe mode, not an actuator or filter root"))
    out.append(TargetCheck(loop, f"{kind.mode}.level", None if level is None else float(level), 1.0,
                           "max", level == 1, f"MIL-F-8785C Level 1 for Class {ctx.aircraft_class.name}, "
                                              f"Category {ctx.category}"))
    if loop == "yaw":
        m = modes.dutch_roll
        osc = _osc(m)
        out.append(TargetCheck(loop, "dutch_roll.oscillatory", float(osc), 1.0, "min", osc,
                               "the Dutch-roll branch stays an oscillatory pair"))
        z, wn = (m.zeta, m.wn_rad_s) if osc else (None, None)
        out.append(_chk(loop, "dutch_roll.zeta", z, t.dutch_roll_zeta_min, "min", GOAL_SOURCE))
        out.append(_chk(loop, "dutch_roll.zeta_wn_rad_s", None if z is None else z * wn,
                        t.dutch_roll_zeta_wn_min_rad_s, "min", GOAL_SOURCE))
        if ctx.dr_wn_min is not None:
            out.append(_chk(loop, "dutch_roll.wn_rad_s", wn, ctx.dr_wn_min, "min",
                            "MIL-F-8785C Table VI Level 1 minimum wn_d"))
    elif loop == "pitch":
        m = modes.short_period
        osc = _osc(m)
        out.append(TargetCheck(loop, "short_period.oscillatory", float(osc), 1.0, "min", osc,
                               "the short-period branch stays an oscillatory pair"))
        z = m.zeta if osc else None
        out.append(_chk(loop, "short_period.zeta", z, t.short_period_zeta_min, "min", GOAL_SOURCE))
        out.append(_chk(loop, "short_period.zeta", z, t.short_period_zeta_max, "max", GOAL_SOURCE))
    elif loop == "roll":
        m = modes.roll
        real = m is not None and m.wn_rad_s is None and m.tau_s > 0
        out.append(TargetCheck(loop, "roll.real_stable", float(real), 1.0, "min", real,
                               "the roll branch stays a real stable root"))
        tau = m.tau_s if real else None
        ol = ctx.open_modes.roll.tau_s
        out.append(_chk(loop, "roll.tau_s", tau, t.roll_tau_fraction * ol, "max",
                        f"{GOAL_SOURCE}: {t.roll_tau_fraction:g} x open-loop tau_R {ol:.4g} s"))
        if ctx.roll_tau_max is not None:
            out.append(_chk(loop, "roll.tau_s", tau, ctx.roll_tau_max, "max",
                            "MIL-F-8785C Table VII Level 1 maximum tau_R"))
    return out


def _chk(loop, q, value, bound, kind, source) -> TargetCheck:
    met = value is not None and (value >= bound if kind == "min" else value <= bound)
    return TargetCheck(loop, q, value, bound, kind, met, source, goal=source.startswith(GOAL_SOURCE))


def _stability_check(loop: str, roots_cl: dict, roots_ol: dict) -> TargetCheck:
    """No closed-loop root unstable whose branch started stable."""
    bad = [k for k, z in roots_cl.items() if z.real >= 0.0 and roots_ol[k].real < 0.0]
    return TargetCheck(loop, "no_new_unstable_root", float(len(bad)), 0.0, "max", not bad,
                       "closed-loop stability" + (f": {', '.join(bad)} unstable" if bad else ""))


# --------------------------------------------------------------------------- the search
@dataclass(frozen=True)
class LoopDesign:
    """How one loop's gain was found.

    Attributes
    ----------
    loop : SasLoop
    reference_gain_rad_per_rad_s : float
        K_ref (signed) [rad/(rad/s)].
    rate_effectiveness_per_s2 : float
        b [1/s^2].
    gains_rad_per_rad_s, met : ndarray
        The search grid (signed) and whether every target holds there.
    interval_rad_per_rad_s : tuple or None
        The refined first feasible interval (signed ends); None if no gain meets the targets.
    target_margin_db : float or None
        20 log10(K_hi/K) = 20 log10(K/K_lo): gain error tolerated before a target is lost.
    targets_met : bool
    checks : tuple of TargetCheck
        At the design gain, the other loops closed.
    branch : ndarray
        The mode's closed-loop root (upper member for a pair) along the grid [1/s].
    upper_end : str
        What ends the interval (a target, or the search bound).
    goal_shortfalls : tuple of GoalShortfall
        The design goals no gain of the loop reaches with the requirements met.
    """

    loop: SasLoop
    reference_gain_rad_per_rad_s: float
    rate_effectiveness_per_s2: float
    gains_rad_per_rad_s: np.ndarray = field(repr=False)
    met: np.ndarray = field(repr=False)
    branch: np.ndarray = field(repr=False)
    interval_rad_per_rad_s: tuple | None = None
    target_margin_db: float | None = None
    targets_met: bool = False
    checks: tuple = ()
    upper_end: str = ""
    goal_shortfalls: tuple = ()

    @property
    def requirements_met(self) -> bool:
        return _requirements_met(self.checks)

    def to_dict(self) -> dict:
        return {"loop": self.loop.to_dict(), "reference_gain_rad_per_rad_s": self.reference_gain_rad_per_rad_s,
                "rate_effectiveness_per_s2": self.rate_effectiveness_per_s2,
                "interval_rad_per_rad_s": (None if self.interval_rad_per_rad_s is None
                                           else list(self.interval_rad_per_rad_s)),
                "target_margin_db": self.target_margin_db, "targets_met": self.targets_met,
                "upper_end": self.upper_end, "checks": [c.to_dict() for c in self.checks],
                "requirements_met": self.requirements_met,
                "goals_not_reachable": [g.to_dict() for g in self.goal_shortfalls],
                "root_locus": {"gain_rad_per_rad_s": self.gains_rad_per_rad_s.tolist(),
                               "root_re": self.branch.real.tolist(), "root_im": self.branch.imag.tolist(),
                               "targets_met": self.met.tolist()}}


class _Locus:
    """Root locus of one loop's gain on an augmented subsystem, the other loops closed."""

    def __init__(self, airframe, design: SasDesign, loop_name: str, ctx: _Context):
        kind = _kind(loop_name)
        self.kind = kind
        self.ctx = ctx
        airframe = _drop(airframe, ("psi",)) if kind.subsystem == "lateral" else airframe
        self.aug = augmented_subsystem(airframe, design, kind.subsystem)
        self.labels, roots0 = label_open_loop_roots(self.aug, ctx.open_modes)
        self.ol = dict(zip(self.labels, roots0))
        others = {k: v for k, v in self.aug.gains.items() if k != loop_name}
        # first close the other loops of this subsystem (s: 0 -> 1), then sweep this gain
        d_other = self.aug.a_matrix(others) - self.aug.A0
        tr = track_eigenvalues(lambda s: self.aug.A0 + s * d_other, np.linspace(0, 1, 25), roots0)
        self.base_roots = tr[-1]
        self.A_base = self.aug.A0 + d_other
        self.dA = np.outer(self.aug.b[loop_name], self.aug.g[loop_name])

    def a_of(self, k: float) -> np.ndarray:
        return self.A_base + k * self.dA

    def evaluate(self, k: float, roots) -> list:
        """Every target of the loop at gain ``k`` [rad/(rad/s)] with closed-loop ``roots``."""
        from .sas import _modes_from_tracks
        modes = _modes_from_tracks(self.labels, roots)
        A = self.a_of(k)
        share = airframe_participation(A, self.branch_root(roots), len(self.aug.airframe_states))
        lon = self.kind.subsystem == "longitudinal"
        inp = _inputs(modes, self.aug if lon else None, A if lon else None,
                      None if lon else self.aug, None if lon else A, self.ctx, "root locus")
        level = assess(inp, self.ctx.aircraft_class, self.ctx.category).mode(self.kind.mode).level
        checks = _loop_targets(self.kind.name, modes, self.ctx, share, level)
        checks.append(_stability_check(self.kind.name, dict(zip(self.labels, roots)), self.ol))
        return checks

    def evaluate_grid(self, ks, tracks) -> list:
        """:meth:`evaluate` along a tracked grid (kept: the fallback search reuses it)."""
        if getattr(self, "_grid", None) is None or self._grid[0] is not ks:
            self._grid = (ks, [self.evaluate(k, r) for k, r in zip(ks, tracks)])
        return self._grid[1]

    def branch_root(self, roots) -> complex:
        name = self.kind.mode
        lab = f"{name}+" if f"{name}+" in self.labels else name
        return roots[self.labels.index(lab)]


def _design_loop(airframe, design: SasDesign, loop_name: str, ctx: _Context, washout_tau) -> LoopDesign:
    kind = _kind(loop_name)
    sign = damping_sign(airframe, kind)
    b = rate_effectiveness(airframe, kind)
    mode = getattr(ctx.open_modes, kind.mode)
    if mode is None:
        raise InputError(f"the open-loop model has no {kind.mode.replace('_', ' ')} for the {loop_name} "
                         f"damper to work on")
    omega_m = mode.wn_rad_s if mode.wn_rad_s is not None else abs(1.0 / mode.tau_s)
    k_ref = sign * omega_m / abs(b)
    trial = design.with_loop(SasLoop(loop_name, 0.0, washout_tau))
    loc = _Locus(airframe, trial, loop_name, ctx)
    ks = np.concatenate([[0.0], k_ref * np.logspace(*SEARCH_DECADES, SEARCH_POINTS)])
    tr = track_eigenvalues(loc.a_of, ks, loc.base_roots)
    met = np.array([all(c.met for c in cs) for cs in loc.evaluate_grid(ks, tr)])
    branch = np.array([loc.branch_root(r) for r in tr])
    notes = [f"gain sign {'+' if sign > 0 else '-'}: b = d{kind.sensor}'/d{kind.surface} = {b:.5g} 1/s^2, "
             f"feedback adds b K to the {kind.sensor} damping (damps for b K < 0)",
             f"K_ref = wn/|b| = {omega_m:.4g}/{abs(b):.4g} = {abs(k_ref):.4g} rad/(rad/s); searched "
             f"K_ref x 10^[{SEARCH_DECADES[0]:g}, {SEARCH_DECADES[1]:g}] on {SEARCH_POINTS} points"]
    if met[0]:
        loop = SasLoop(loop_name, 0.0, washout_tau, (0.0, 0.0),
                       tuple(notes + ["the open loop already meets the targets: gain 0"]))
        return LoopDesign(loop, k_ref, b, ks, met, branch, None, None, True,
                          tuple(loc.evaluate(0.0, tr[0])), "open loop")
    idx = np.nonzero(met)[0]
    if idx.size == 0:
        return _closest_design(airframe, design, loc, ctx, loop_name, washout_tau, ks, tr, met, branch,
                               k_ref, b, notes)
    i0 = int(idx[0])
    i1 = i0
    while i1 + 1 < len(ks) and met[i1 + 1]:
        i1 += 1

    def feasible(k_known, roots_known, k):
        r = track_eigenvalues(loc.a_of, [k_known, k], roots_known)[-1]
        return all(c.met for c in loc.evaluate(k, r))

    lo = _bisect(ks[i0 - 1], ks[i0], tr[i0 - 1], feasible, want_feasible_high=True)
    if i1 + 1 < len(ks):
        hi = _bisect(ks[i1], ks[i1 + 1], tr[i1], feasible, want_feasible_high=False)
        k_over = hi * (1 + 1e-9)
        r_hi = track_eigenvalues(loc.a_of, [ks[i1], k_over], tr[i1])[-1]
        failed = [c for c in loc.evaluate(k_over, r_hi) if not c.met]
        upper = (f"{failed[0].quantity} {failed[0].kind} {failed[0].bound:.4g}" if failed
                 else "a target")
    else:
        hi = ks[i1]
        upper = "the search bound"
    k = math.copysign(math.sqrt(lo * hi), k_ref)
    margin_db = 20.0 * math.log10(hi / k)
    i_known = i0 if abs(ks[i0]) <= abs(k) else i0 - 1
    r_k = track_eigenvalues(loc.a_of, [ks[i_known], k], tr[i_known])[-1]
    checks = tuple(loc.evaluate(k, r_k))
    notes.append(f"targets met for |K| in [{abs(lo):.5g}, {abs(hi):.5g}] (upper end: {upper}); "
                 f"K = sqrt(K_lo K_hi) = {k:.5g}, {margin_db:.2f} dB from either end")
    loop = SasLoop(loop_name, float(k), washout_tau, (float(lo), float(hi)), tuple(notes))
    return LoopDesign(loop, k_ref, b, ks, met, branch, (float(lo), float(hi)), margin_db,
                      all(c.met for c in checks), checks, upper)


def _requirements_met(checks) -> bool:
    return all(c.met for c in checks if not c.goal)


def _goal_slack(checks) -> float:
    """The smallest relative slack of the goals (-inf if a requirement fails)."""
    if not _requirements_met(checks):
        return -math.inf
    return _slack([c for c in checks if c.goal])


def _goal_value(checks, quantity: str, kind: str) -> float:
    """A goal's value as a score (larger is better), -inf where a requirement fails."""
    if not _requirements_met(checks):
        return -math.inf
    c = next(c for c in checks if c.quantity == quantity and c.kind == kind)
    if c.value is None:
        return -math.inf
    return c.value if kind == "min" else -c.value


def _refined_best(loc, ks, tracks, score) -> tuple:
    """(gain, roots, score) of the best ``score(checks)`` on the tracked grid, refined between
    the neighbouring grid points (bounded scalar search on log|K|, roots tracked from the
    lower neighbour). ``(None, None, -inf)`` if no grid point scores above -inf."""
    from scipy.optimize import minimize_scalar
    scores = [score(cs) for cs in loc.evaluate_grid(ks, tracks)]
    i = int(np.argmax(scores))
    if not math.isfinite(scores[i]):
        return None, None, -math.inf
    best = (float(ks[i]), tracks[i], scores[i])
    if i < 1 or i + 1 >= len(ks) or ks[i - 1] == 0.0:
        return best
    sign = math.copysign(1.0, ks[i])

    def roots_at(u):
        k = sign * math.exp(u)
        return k, track_eigenvalues(loc.a_of, [ks[i - 1], k], tracks[i - 1])[-1]

    def neg(u):
        k, r = roots_at(u)
        return -score(loc.evaluate(k, r))

    opt = minimize_scalar(neg, bounds=(math.log(abs(ks[i - 1])), math.log(abs(ks[i + 1]))),
                          method="bounded", options={"xatol": 1e-7})
    if opt.success and -opt.fun > best[2]:
        k, r = roots_at(float(opt.x))
        best = (k, r, float(-opt.fun))
    return best


def _locus_best(loc, ks, tracks, quantity: str, kind: str, washout_tau, label: str) -> LocusBest:
    k, r, sc = _refined_best(loc, ks, tracks, lambda cs: _goal_value(cs, quantity, kind))
    if k is None:
        return LocusBest(washout_tau, label, None, None)
    return LocusBest(washout_tau, label, float(sc if kind == "min" else -sc), k)


def _closest_design(airframe, design, loc, ctx, loop_name, washout_tau, ks, tr, met, branch, k_ref, b,
                    notes) -> LoopDesign:
    """No gain meets every target. If gains meet every requirement (Level 1, the branch still
    the airframe mode, no new unstable root, the Table VI/VII limits), the design gain is
    the one of those whose worst goal is closest (largest smallest relative slack), and each
    goal missed there is a :class:`GoalShortfall` with the branch's best value over the whole
    gain range: the proof that the loop as built cannot reach it. Otherwise the gain meeting
    most targets (then the best slack), and the design fails."""
    evals = loc.evaluate_grid(ks, tr)
    k, r, _ = _refined_best(loc, ks, tr, _goal_slack)
    if k is None:
        def score(i):
            return (sum(c.met for c in evals[i]), _slack(evals[i]))
        best = max(range(len(ks)), key=score)
        k = float(ks[best])
        loop = SasLoop(loop_name, k, washout_tau, None,
                       tuple(notes + [f"no gain in the searched range meets the requirements; K = {k:.4g} "
                                      f"comes closest"]))
        return LoopDesign(loop, k_ref, b, ks, met, branch, None, None, False,
                          tuple(loc.evaluate(k, tr[best])), "none")
    k, r, backed = _off_the_boundary(loc, k, r, ctx.gain_margin)
    if backed:
        notes = notes + [backed]
    checks = tuple(loc.evaluate(k, r))
    kind = loc.kind
    alternatives = []
    if washout_tau is not None:
        sp = ctx.open_modes.spiral
        if sp is not None and sp.eigenvalue.real < 0.0:
            tau_max = 1.0 / (WASHOUT_SEPARATION * abs(sp.eigenvalue.real))
            if tau_max > washout_tau:
                alternatives.append((tau_max, f"the longest washout the spiral separation allows "
                                              f"(corner {WASHOUT_SEPARATION:g} x |lambda_s|)"))
        alternatives.append((None, "no washout (pure rate feedback, the limit tau_w -> inf)"))
    alt_loci = []
    for tau, label in alternatives:
        aloc = _Locus(airframe, design.with_loop(SasLoop(loop_name, 0.0, tau)), loop_name, ctx)
        alt_loci.append((aloc, track_eigenvalues(aloc.a_of, ks, aloc.base_roots), tau, label))
    shortfalls = []
    wo = "" if washout_tau is None else f", washout {washout_tau:.3g} s"
    for c in checks:
        if not c.goal or c.met:
            continue
        best = _locus_best(loc, ks, tr, c.quantity, c.kind, washout_tau, "the design's filters")
        others = tuple(_locus_best(al, ks, atr, c.quantity, c.kind, tau, label)
                       for al, atr, tau, label in alt_loci)
        rel = (c.bound - best.value) / c.bound if c.kind == "min" else (best.value - c.bound) / c.bound
        op = ">=" if c.kind == "min" else "<="
        most = "at most" if c.kind == "min" else "at least"
        reason = (f"{c.quantity} {op} {c.bound:g}: the {kind.mode.replace('_', ' ')} branch of the "
                  f"{kind.sensor} -> {kind.surface} root locus{wo} reaches {most} {best.value:.4g} "
                  f"(K = {best.gain_rad_per_rad_s:.4g}) over K_ref x 10^[{SEARCH_DECADES[0]:g}, "
                  f"{SEARCH_DECADES[1]:g}] with the requirements met")
        if rel <= 0.0:
            reason += "; reachable alone, not together with the other goals of the loop"
        else:
            reason += f", {100 * rel:.1f} % short"
        for o in others:
            if o.value is None:
                continue
            tw = "" if o.washout_time_constant_s is None else f" (tau_w = {o.washout_time_constant_s:.3g} s)"
            reach = "would reach" if (o.value >= c.bound if c.kind == "min" else o.value <= c.bound) else "also short"
            reason += f"; with {o.label}{tw} {most} {o.value:.4g} ({reach})"
        shortfalls.append(GoalShortfall(c.loop, c.quantity, c.kind, c.bound, c.value, best, others,
                                        float(max(rel, 0.0)), reason))
    missed = ", ".join(f"{s.quantity} {'>=' if s.kind == 'min' else '<='} {s.bound:g} "
                       f"(achieved {s.achieved:.4g}, best {s.best.value:.4g})" for s in shortfalls)
    loop = SasLoop(loop_name, float(k), washout_tau, None,
                   tuple(notes + [f"no gain meets every design goal; K = {k:.5g} meets every requirement "
                                  f"with the worst goal closest: not reachable with this loop: {missed}"]))
    return LoopDesign(loop, k_ref, b, ks, met, branch, None, None, False, checks, "none",
                      tuple(shortfalls))


def _off_the_boundary(loc, k: float, roots, margin: float) -> tuple:
    """(gain, roots, note): ``k`` moved, if it must, so that the requirements still hold at
    k (1 + margin) and k / (1 + margin).

    The gain that brings the goals closest lies on a requirement's boundary (the goal slack
    grows toward it). When one side of ``k`` within ``margin`` breaks a requirement, the
    boundary is bisected between them and the gain set ``(1 + margin)^2`` inside it (so the
    interval of half-width ``margin`` around the new gain lies inside), toward ``k``'s side;
    the note says so. Unchanged (note "") when ``margin`` is 0, both sides hold, or the
    moved gain does not keep the requirements either.
    """
    if margin <= 0.0 or k == 0.0:
        return k, roots, ""

    def req_ok(kk):
        rr = track_eigenvalues(loc.a_of, [k, kk], roots)[-1]
        return _requirements_met(loc.evaluate(kk, rr)), rr

    for factor in (1.0 + margin, 1.0 / (1.0 + margin)):
        if req_ok(k * factor)[0]:
            continue
        edge = _bisect(k, k * factor, roots, lambda _ka, _ra, kk: req_ok(kk)[0], want_feasible_high=False)
        k_new = edge / factor ** 2
        ok, r_new = req_ok(k_new)
        if ok and req_ok(k_new * factor)[0] and req_ok(k_new / factor)[0]:
            return (float(k_new), r_new,
                    f"K moved from {k:.6g} to {k_new:.6g}: a requirement's boundary lay within "
                    f"{100 * margin:g} % of the gain (at {edge:.6g}); kept that margin from it")
        return k, roots, ""
    return k, roots, ""


def _slack(checks) -> float:
    s = []
    for c in checks:
        if c.value is None or c.quantity.endswith(("oscillatory", "real_stable", "unstable_root")):
            continue
        rel = (c.value - c.bound) / abs(c.bound) if c.kind == "min" else (c.bound - c.value) / abs(c.bound)
        s.append(rel)
    return min(s) if s else -math.inf


def _bisect(k_a, k_b, roots_a, feasible, want_feasible_high: bool) -> float:
    """Boundary between k_a and k_b (one feasible, one not), tracking from k_a's roots."""
    a, b = k_a, k_b
    for _ in range(BISECTION_STEPS):
        m = 0.5 * (a + b)
        ok = feasible(k_a, roots_a, m)
        if ok == want_feasible_high:
            b = m
        else:
            a = m
    return b if want_feasible_high else a


# --------------------------------------------------------------------------- flying qualities
def _context(linear_model_or_cl, targets: SasTargets, category: str, aircraft_class: AircraftClass,
             open_modes: Modes, gain_margin: float = 0.0) -> _Context:
    c = linear_model_or_cl.condition
    dr_wn_min, roll_tau_max = _level1_limits(category, aircraft_class.name)
    return _Context(targets, open_modes, category, aircraft_class, float(c.altitude_m),
                    float(c.speed_mps), float(c.gravity_mps2), dr_wn_min, roll_tau_max,
                    float(gain_margin))


def closed_loop_inputs(cl: ClosedLoopModel, source: str = "closed loop") -> FlyingQualityInputs:
    """MIL-F-8785C criterion inputs of a closed loop: its tracked modes, its own n/alpha
    (constant speed, FCS states kept) and the Dutch roll's |phi/beta|."""
    ctx = _context(cl, SasTargets(), DEFAULT_CATEGORY, AircraftClass("II-L", "", ""), cl.open_loop_modes)
    lon, lat = cl.augmented["longitudinal"], cl.augmented["lateral"]
    return _inputs(cl.modes, lon, lon.a_matrix(), lat, lat.a_matrix(), ctx, source)


def closed_loop_flying_qualities(cl: ClosedLoopModel, category: str = DEFAULT_CATEGORY,
                                 aircraft_class: AircraftClass | None = None, source: str = "closed loop"):
    """MIL-F-8785C levels of a closed loop (:func:`rq4verify.linear.flying_qualities.assess`)."""
    cls = aircraft_class or resolve_class(cl.aircraft)
    return assess(closed_loop_inputs(cl, source), cls, check_category(category))


def _level1_limits(category: str, aircraft_class: str):
    dr = _level1_bounds("dutch_roll", category, aircraft_class)
    ro = _level1_bounds("roll", category, aircraft_class)
    return dr.get("wn_min_rad_s"), ro.get("tau_max_s")


# --------------------------------------------------------------------------- the design
@dataclass(frozen=True, eq=False)
class SasDesignResult:
    """A SAS designed on a linear model, with how and against what.

    Parameters
    ----------
    design : SasDesign
        The loops (gains, washout time constants [s]), the actuator lag [s] and the delay.
    targets : SasTargets
        The targets designed for.
    loops : dict
        loop name -> LoopDesign (the gain search and its root locus).
    closed_loop : ClosedLoopModel
        The model with every loop closed.
    level1 : tuple of Level1Check
        MIL-F-8785C Level 1 of each mode, all loops closed.
    category : str
        Flight Phase Category A, B or C.
    aircraft_class : AircraftClass
        The airplane Class of the Level 1 limits.
    checks : tuple of TargetCheck
        Every target of every loop, all loops closed.

    Attributes
    ----------
    targets_met : bool
        Every target of every loop holds with all loops closed.
    goals_not_reachable : tuple of GoalShortfall
        Design goals the loops' root loci prove out of reach (requirements held).
    """

    design: SasDesign
    targets: SasTargets
    loops: dict
    closed_loop: ClosedLoopModel
    level1: tuple
    category: str
    aircraft_class: AircraftClass
    checks: tuple

    @property
    def targets_met(self) -> bool:
        return all(c.met for c in self.checks)

    @property
    def goals_not_reachable(self) -> tuple:
        """The :class:`GoalShortfall` of every loop: design goals no gain reaches."""
        return tuple(g for ld in self.loops.values() for g in ld.goal_shortfalls)

    def to_dict(self) -> dict:
        """The design as plain data (``sas.json``'s ``design``).

        Returns
        -------
        dict
            Design, targets, class and category, the Level 1 checks, the loops and the checks.
        """
        return {"design": self.design.to_dict(), "targets": self.targets.to_dict(),
                "category": self.category, "class": self.aircraft_class.name,
                "targets_met": self.targets_met,
                "goals_not_reachable": [g.to_dict() for g in self.goals_not_reachable],
                "level1_check": [c.to_dict() for c in self.level1],
                "loops": {k: v.to_dict() for k, v in self.loops.items()},
                "checks": [c.to_dict() for c in self.checks],
                "closed_loop": self.closed_loop.to_dict()}


def target_checks(cl: ClosedLoopModel, targets: SasTargets, category: str,
                  aircraft_class: AircraftClass) -> tuple:
    """Every loop's targets on a closed loop (all loops closed)."""
    ctx = _context(cl, targets, category, aircraft_class, cl.open_loop_modes)
    fq = closed_loop_flying_qualities(cl, category, aircraft_class)
    part = cl.closed_loop_modes.participation
    out = []
    for lp in cl.design.loops:
        mode = lp.kind.mode
        share = part.get(f"{mode}+", part.get(mode))
        out += _loop_targets(lp.name, cl.modes, ctx, share, fq.mode(mode).level)
    out.append(_stability_check("all", cl.closed_loop_modes.roots, cl.closed_loop_modes.open_loop_roots))
    return tuple(out)


def design_sas(linear_model, loops: Sequence[str] = ("yaw", "pitch"), targets: SasTargets | None = None,
               category: str = DEFAULT_CATEGORY, actuator_time_constant_s: float | None = None,
               frame_delay_s: float = 0.0, delay_pade_order: int = 2,
               gain_margin: float = 0.0) -> SasDesignResult:
    """Design the SAS loops ``loops`` on ``linear_model`` (see the module docstring).

    Parameters
    ----------
    linear_model : rq4verify.linear.model.LinearModel
        The open-loop model (4-state longitudinal: the flying-qualities model).
    loops : sequence of {"yaw", "pitch", "roll"}
        The loops to design, in any order (designed roll, then yaw, then pitch).
    targets : SasTargets, optional
        Default ``SasTargets()`` (the module docstring's targets).
    category : {"A", "B", "C"}
        Flight Phase Category of the Level 1 limits and checks (MIL-F-8785C 1.4).
    actuator_time_constant_s : float, optional
        Default: the data file's ``[controls] actuator_time_constant_s``, else
        :data:`rq4verify.linear.sas.DEFAULT_ACTUATOR_TIME_CONSTANT_S`.
    frame_delay_s : float
        Delay between the filtered sensor and the SAS command in the design model [s].
    delay_pade_order : int
        Pade order of that delay in the state-space model.
    gain_margin : float
        Relative gain margin [-] a loop that cannot reach every design goal keeps from the
        requirements' boundary (:func:`_off_the_boundary`): the gain chosen for the goals lands on
        a requirement's boundary, where a closed loop differing by 3e-7 changes level (a generated
        RQ-4A variant: CAP 3.59999997 against Level 1's 3.6, JSBSim 3.6000010, Level 2). The
        verification passes its closed-loop agreement tolerance.

    Returns
    -------
    SasDesignResult
        The gains, the closed-loop model and every target checked.

    Raises
    ------
    InputError
        An unknown or repeated loop, an unknown category.
    """
    targets = targets or SasTargets()
    category = check_category(category)
    names = [str(n).strip() for n in loops]
    for n in names:
        _kind(n)
    if not names or len(set(names)) != len(names):
        raise InputError(f"--loops needs one or more distinct loops of {', '.join(LOOP_NAMES)}, "
                         f"got {','.join(names) or 'none'}")
    ac = linear_model.aircraft
    cls = resolve_class(ac)
    if actuator_time_constant_s is None:
        tau_a, tau_src = actuator_time_constant(ac)
    else:
        tau_a, tau_src = float(actuator_time_constant_s), "given"
    design = SasDesign(loops=(), actuator_time_constant_s=tau_a, frame_delay_s=frame_delay_s,
                       delay_pade_order=delay_pade_order, aircraft_name=ac.name,
                       condition_name=linear_model.condition.name, actuator_source=tau_src)
    open_modes = linear_model.modes
    ctx = _context(linear_model, targets, category, cls, open_modes, gain_margin)
    results = {}
    for name in (n for n in LOOP_NAMES if n in names):       # design order: roll, yaw, pitch
        kind = LOOP_KINDS[name]
        airframe = getattr(linear_model, kind.subsystem)
        wo_tau, wo_note = None, None
        if kind.washout:
            if open_modes.dutch_roll is None:
                raise InputError("a yaw damper needs an oscillatory open-loop Dutch roll; this model "
                                 "has none")
            spiral = open_modes.spiral.eigenvalue.real if open_modes.spiral is not None else None
            wo_tau, wo_note = washout_time_constant(open_modes.dutch_roll.wn_rad_s, spiral)
        res = _design_loop(airframe, design, name, ctx, wo_tau)
        if wo_note:
            res = dataclasses.replace(res, loop=dataclasses.replace(res.loop,
                                                                    notes=(wo_note,) + res.loop.notes))
        results[name] = res
        if res.loop.gain_rad_per_rad_s != 0.0:
            design = design.with_loop(res.loop)
    cl = closed_loop_model(linear_model.longitudinal, linear_model.lateral, design, ac, linear_model.trim,
                           linear_model.altitude_coupled)
    return SasDesignResult(design=design, targets=targets, loops=results, closed_loop=cl,
                           level1=level1_check(targets, cls.name, category), category=category,
                           aircraft_class=cls, checks=target_checks(cl, targets, category, cls))
