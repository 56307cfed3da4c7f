"""Grid axes from the command line: inclusive ``START:STOP:STEP`` ranges (or one value)."""

from __future__ import annotations

import math

from rq4verify.linear.errors import InputError

__all__ = ["parse_range", "MAX_POINTS"]

#: Most grid points one sweep accepts.
MAX_POINTS = 20000


def parse_range(text: str, option: str, bounds: tuple[float, float], unit: str,
                open_interval: bool = False) -> tuple[float, ...]:
    """Grid values of an inclusive ``start:stop:step`` range (or one value).

    Parameters
    ----------
    text : str
        ``"3000:15000:1000"`` (start, stop, step; stop included and reached in
        whole steps) or a single number ``"10000"``.
    option : str
        The option's name, for the error message (``--altitude-m``).
    bounds : (float, float)
        Accepted values ``lo <= v <= hi``.
    unit : str
        Unit named in messages.
    open_interval : bool
        Accept ``lo < v < hi`` instead (speeds).

    Returns
    -------
    tuple of float
        The values, rounded to 1e-9 so that ``0.1`` steps give the same keys
        on every machine.

    Raises
    ------
    InputError
        Malformed text, a non-positive step, stop below start, a stop not
        reached in whole steps, values outside ``bounds`` or more than
        :data:`MAX_POINTS` values.
    """
    s = str(text).strip()
    parts = s.split(":")
    if len(parts) not in (1, 3):
        raise InputError(f"{option} '{text}': expected START:STOP:STEP (inclusive, e.g. 3000:15000:1000) "
                         f"or a single value [{unit}]")
    try:
        nums = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{option} '{text}': not a number; expected START:STOP:STEP [{unit}]") from None
    if not all(math.isfinite(x) for x in nums):
        raise InputError(f"{option} '{text}': values must be finite")
    if len(nums) == 1:
        values = [nums[0]]
    else:
        start, stop, step = nums
        if step <= 0.0:
            raise InputError(f"{option} '{text}': STEP must be positive, got {step:g}")
        if stop < start:
            raise InputError(f"{option} '{text}': STOP {stop:g} is below START {start:g}")
        n_float = (stop - start) / step
        if not n_float + 1 <= MAX_POINTS * (1 + 1e-6):   # also an inf or NaN from a tiny STEP
            raise InputError(f"{option} '{text}': more than {MAX_POINTS} values; use a larger STEP")
        n = round(n_float)
        if abs(n_float - n) > 1e-6 * max(1.0, n):
            raise InputError(f"{option} '{text}': STOP {stop:g} is not reached from START {start:g} "
                             f"in whole steps of {step:g}")
        if n + 1 > MAX_POINTS:
            raise InputError(f"{option} '{text}': {n + 1} values, more than {MAX_POINTS}")
        values = [start + k * step for k in range(n + 1)]
        values[-1] = stop
    values = [round(v, 9) + 0.0 for v in values]
    if any(b <= a for a, b in zip(values, values[1:])):
        raise InputError(f"{option} '{text}': STEP {nums[-1]:g} is below the 1e-9 {unit} resolution "
                         f"of the grid; use a larger STEP")
    lo, hi = bounds
    for v in values:
        inside = lo < v < hi if open_interval else lo <= v <= hi
        if not inside:
            raise InputError(f"{option} '{text}': {v:g} {unit} is "
                             f"{'not strictly inside' if open_interval else 'outside'} {lo:g}..{hi:g} {unit}")
    return tuple(values)
