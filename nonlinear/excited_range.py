"""A JSBSim model's aerodynamics over the range a flown input excited: where its derivatives stop holding.

The extraction (:mod:`rq4verify.nonlinear.extract`) measures each derivative at the trim, over a
stencil of 1e-4; a flown step moves alpha, beta, the rates, the speed and the surfaces much further.
:func:`range_slopes` evaluates the same aerodynamics (JSBSim's own model at a state, integration
suspended, the FCS held: the bare airframe, as the extraction's derivatives) on a grid across the
excited range of one variable at a time, the others at the trim, and measures per (coefficient,
variable):

* ``departure``: the largest distance of the coefficient from its tangent at the trim over the
  range, relative to the tangent's own change across it, max|C - C0 - s0 dx| / max|s0 dx| [-]
  (0 for a coefficient linear over the range);
* the segment slopes across the grid and, where one jump between adjacent segments stands out
  from the others (a table breakpoint: JSBSim's tables interpolate linearly, so between
  breakpoints the slope changes only through the smooth functions of the state, evenly from
  segment to segment), its place and the one-sided slopes either side of it;
* for the speed (varied at constant altitude, so that the Mach number moves with it): the Mach
  range, the coefficients' change then being their Mach dependence (the dimensionless
  coefficients of a JSBSim model depend on the speed only through Mach and the tables it indexes).

Each sample is corrected for the alpha-dot and beta-dot the aerodynamics saw (the extraction's
rule, :func:`rq4verify.nonlinear.extract._rate_correction`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rq4verify.linear import units

from .extract import SURFACE_STEP, _COEFFS, _Probe, _rate_correction, _rate_terms, _step_of
from .jsbsim_model import JsbsimAircraft

__all__ = ["RangeSlope", "range_slopes", "STATE_VARIABLES", "GRID_POINTS", "KINK_RATIO"]

#: The states a range can be given for (the extraction's state names): alpha, beta [rad],
#: p, q, r [rad/s] (body rates relative to the air), V [m/s] (at constant altitude).
STATE_VARIABLES = ("alpha", "beta", "p", "q", "r", "V")
#: Grid points across an excited range (the trim among them): 8 segments resolve a breakpoint's
#: place to an eighth of the range.
GRID_POINTS = 9
#: A jump of the slope between adjacent segments is a breakpoint when it is this many times the
#: median of the other jumps: a smooth function of the state (q-bar, Mach, trigonometry) changes the
#: slope evenly, segment by segment, a linear table's breakpoint in one segment only.
KINK_RATIO = 4.0
#: Smallest excited half-range a variable is evaluated over (below it the range is the
#: extraction's own stencil): [rad] for angles, [rad/s] for rates, relative for V.
MIN_HALF_RANGE = {"alpha": 2e-4, "beta": 2e-4, "p": 2e-4, "q": 2e-4, "r": 2e-4, "V": 2e-4}


@dataclass(frozen=True)
class RangeSlope:
    """One coefficient of the bare airframe over the excited range of one variable.

    Attributes
    ----------
    coefficient : str
        ``CL``, ``CD`` (wind axes), ``CY``, ``Cl``, ``Cm``, ``Cn`` (body axes).
    variable : str
        A state of :data:`STATE_VARIABLES` or an FCS property (a surface the aerodynamics reads).
    unit : str
        The variable's unit (rad, rad/s, m/s, or the property's own).
    trim_value : float
        The variable at the trim [unit].
    grid : tuple of float
        The evaluated values of the variable [unit], the excited range's ends first and last.
    values : tuple of float
        The coefficient at the grid points [-].
    slope_trim : float
        The tangent's slope at the trim [1/unit] (central difference over the extraction's stencil).
    segment_slopes : tuple of float
        The slope of each grid segment [1/unit].
    departure : float
        max|C - C0 - slope_trim dx| / max|slope_trim dx| over the grid [-] (inf when the tangent is flat).
    max_departure : float
        max|C - C0 - slope_trim dx| over the grid [-] (the coefficient's own units).
    kink_at : float or None
        The variable where a breakpoint lies (the midpoint of the jump's two segments' shared
        grid point) [unit]; None without one.
    slope_below, slope_above : float or None
        The one-sided slopes either side of ``kink_at`` [1/unit].
    mach_range : tuple of float or None
        (lowest, highest) Mach number of a speed range.
    """

    coefficient: str
    variable: str
    unit: str
    trim_value: float
    grid: tuple
    values: tuple
    slope_trim: float
    segment_slopes: tuple
    departure: float
    max_departure: float = 0.0
    kink_at: float | None = None
    slope_below: float | None = None
    slope_above: float | None = None
    mach_range: tuple | None = None

    @property
    def lower(self) -> float:
        return self.grid[0]

    @property
    def upper(self) -> float:
        return self.grid[-1]

    @property
    def half_range(self) -> float:
        """The larger distance of the range's ends from the trim [unit]."""
        return max(abs(self.upper - self.trim_value), abs(self.lower - self.trim_value))

    @property
    def tangent_change(self) -> float:
        """|slope_trim| x :attr:`half_range`: the coefficient's linear change over the range [-]."""
        return abs(self.slope_trim) * self.half_range

    @property
    def kink_difference(self) -> float | None:
        """|slope_above - slope_below| / max(|slope_below|, |slope_above|) [-] at a breakpoint."""
        if self.kink_at is None:
            return None
        scale = max(abs(self.slope_below), abs(self.slope_above))
        return abs(self.slope_above - self.slope_below) / scale if scale > 0 else 0.0

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["kink_difference"] = self.kink_difference
        return d


def _kink(grid: np.ndarray, slopes: np.ndarray):
    """(index of the grid point where the slope jumps, or None): one jump :data:`KINK_RATIO` times
    the median of the others (module docstring)."""
    if slopes.size < 3:
        return None
    jumps = np.abs(np.diff(slopes))
    i = int(np.argmax(jumps))
    others = np.delete(jumps, i)
    scale = max(float(np.max(np.abs(slopes))), 1e-300)
    # a jump at the round-off level of the coefficients is none (1e-9 of the slope's size)
    if jumps[i] <= 1e-9 * scale or jumps[i] <= KINK_RATIO * float(np.median(others)):
        return None
    return i + 1


def range_slopes(model: JsbsimAircraft, ranges: dict, pairs: dict, *, points: int = GRID_POINTS) -> tuple:
    """The coefficients of ``pairs`` over the ``ranges`` of their variables (module docstring).

    Parameters
    ----------
    model : JsbsimAircraft
        Trimmed (:func:`rq4verify.nonlinear.jsbsim_model.trim_jsbsim`): the evaluations start
        from the state and FCS it holds, and leave it there.
    ranges : dict
        variable -> (lowest, highest) deviation from the trim the flight reached [SI for the states,
        the property's unit for an FCS property].
    pairs : dict
        variable -> the coefficients to measure over its range.
    points : int
        Grid points across each range.

    Returns
    -------
    tuple of RangeSlope
    """
    probe = _Probe(model)
    with model.logged():
        try:
            probe.hold(True)        # the bare airframe: no FCS component moves a surface
            s0 = probe.sample({})
            corr = _rate_correction(_rate_terms(lambda dx, free=False: probe.sample(dx, free)), s0)
            out = []
            for var, coeffs in pairs.items():
                if var not in ranges:
                    continue
                out += _over_range(probe, corr, var, ranges[var], coeffs, points)
        finally:
            probe.restore()
    return tuple(out)


def _over_range(probe: _Probe, corr, var: str, dev: tuple, coeffs, points: int) -> list:
    n = len(_COEFFS)
    state = var in STATE_VARIABLES
    if state:
        x0 = probe.x0[var]
        scale = x0 if var == "V" else 1.0
        unit = {"V": "m/s", "alpha": "rad", "beta": "rad"}.get(var, "rad/s")

        def coeff(dx):
            return corr(probe.sample({var: dx}))[:n]
    else:
        x0 = probe.fcs0[var]
        scale = _step_of(var) / SURFACE_STEP      # the property's unit per radian (1 for norm)
        unit = var.rsplit("-", 1)[-1]

        def coeff(dx):
            probe.write(var, x0 + dx)
            return corr(probe.sample({}))[:n]
    floor = MIN_HALF_RANGE.get(var, 2e-4) * scale
    lo, hi = min(float(dev[0]), -floor), max(float(dev[1]), floor)
    grid = np.unique(np.concatenate([np.linspace(lo, hi, points), [0.0]]))
    try:
        vals = np.array([coeff(d) for d in grid])
        h = 1e-4 * scale
        tangent = (coeff(h) - coeff(-h)) / (2 * h)
        mach = None
        if var == "V":
            a = probe.fdm["velocities/mach"] / probe.fdm["velocities/vt-fps"] / units.M_PER_FT
            mach = (float((x0 + lo) * a), float((x0 + hi) * a))
    finally:
        if not state:
            probe.write(var, x0)
        probe.sample({})
    i0 = int(np.argmin(np.abs(grid)))
    seg = np.diff(vals, axis=0) / np.diff(grid)[:, None]
    out = []
    for c in coeffs:
        j = _COEFFS.index(c)
        lin = tangent[j] * grid
        dev_c = vals[:, j] - vals[i0, j] - lin
        span = float(np.max(np.abs(lin)))
        departure = float(np.max(np.abs(dev_c)) / span) if span > 0 else float("inf")
        k = _kink(grid, seg[:, j])
        out.append(RangeSlope(
            coefficient=c, variable=var, unit=unit, trim_value=float(x0),
            grid=tuple(float(x0 + g) for g in grid), values=tuple(float(v) for v in vals[:, j]),
            slope_trim=float(tangent[j]), segment_slopes=tuple(float(s) for s in seg[:, j]),
            departure=departure, max_departure=float(np.max(np.abs(dev_c))), kink_at=None if k is None else float(x0 + grid[k]),
            slope_below=None if k is None else float(seg[k - 1, j]),
            slope_above=None if k is None else float(seg[k, j]), mach_range=mach))
    return out
