"""The nonlinearity behind a failed check of a JSBSim model's run: rules on measured candidates.

A JSBSim model's plant comparison (:mod:`rq4verify.compare.time.measured`) can fail for what a
linear model cannot hold. The job measures candidates per comparison (:class:`Cause`: a kind, a
measured share [-] and the sentence with its numbers), and the rules here name those that can
account for a failed NRMSE check:

* ``breakpoint``, ``mach``, ``curvature`` -- a coefficient over the excited range of a state or
  surface (:class:`~rq4verify.nonlinear.excited_range.RangeSlope`): the share is its departure
  from the trim's tangent (a breakpoint's: the one-sided slopes' difference). Named when the share
  reaches the check's tolerance: a response whose governing derivative is off by delta over the
  range departs from the linear one by at most about delta x RMS(y) <= delta x peak-to-peak(y),
  so a share below the NRMSE tolerance cannot account for an NRMSE above it;
* ``fcs_surface`` -- surfaces the FCS moves by itself (flaps, leading-edge devices), the share their
  moment against the reference surface's: named on the same bound;
* ``outside_schema`` -- terms the data file cannot hold (products of inertia Ixy, Iyz, drag with
  pitch rate, beta-dot terms, ...), measured on the complete force Jacobian: the share is the
  largest change of the subsystem's modes they make, named on the same bound (a mode moved by
  delta moves the response by about delta);
* ``altitude_model`` -- the altitude dependence the data file cannot hold (gravity's gradient, Mach
  with the temperature lapse at constant true airspeed), measured as the phugoid difference between
  the extraction's altitude-coupled model and FGLinearization's: the share is the NRMSE that
  difference accumulates over the window (0.2 x the phase and amplitude error in rad), named on the
  same bound;
* ``unstable_plant`` -- an open-loop plant unstable over the window: the share is the plant's
  relative mismatch grown by e^{sigma T}, named on the same bound;
* ``amplitude`` -- a response that is not linear in the input at the flown size, measured with the
  designed step's mirror image (the same measured surface step, negative): each response divided by
  its measured surface step, half their difference is zero under superposition, so its RMS over the
  window, against the linear response's peak-to-peak, is a part of the error that no linear model
  can remove (a model that held both steps within less would make that half-difference smaller);
  and with the designed step flown at a tenth of its size: the linear model's error divided by the
  measured surface step is the same at every size for any linear model, so the RMS of the two
  errors' difference per degree, times the designed step, is a part no linear model can remove.
  It holds the odd parts the mirror cancels (a term in s|s|) and measures the plant inside a
  feedback loop, where the FCS turns the airframe's nonlinearity into surface motion the linear
  reference follows; named on the same bound;
* ``coupling`` -- the longitudinal-lateral coupling the decoupled models drop (an asymmetric mass,
  a propeller's moments): the share is the part of the decoupled 9-state model's excess over the
  tolerance that the coupled one (the complete force Jacobian) removes, both driven by the
  measured surfaces; named like the engine;
* ``engine`` -- the engine's own dynamics (spool, propeller rpm): the share is the part of the
  NRMSE's excess over the tolerance that the measured thrust in place of the steady-state thrust
  law removes; named when it removes at least half of it (then the engine is the larger part of
  what the linear model misses).

A failed check either carries its named causes (largest share first) or says that no measured
candidate reaches its tolerance, with the largest one measured.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .checks import Check

__all__ = ["Cause", "CAUSE_KINDS", "REMOVAL_KINDS", "ENGINE_SHARE", "named_causes", "with_causes", "envelope_limit"]

#: The kinds of measured candidates, in the order a tie is broken.
CAUSE_KINDS = ("breakpoint", "mach", "curvature", "fcs_surface", "outside_schema", "altitude_model",
               "unstable_plant", "amplitude", "coupling", "engine")
#: The kinds whose share is the part of a failed check's excess a measured correction removes.
REMOVAL_KINDS = ("engine", "coupling")
#: Share of a failed check's excess a measured correction (the measured thrust; the coupled model)
#: must remove for its cause to be named: then it is the larger part of what the model misses.
ENGINE_SHARE = 0.5


@dataclass(frozen=True)
class Cause:
    """A measured candidate cause of one comparison's disagreement.

    ``share`` [-]: its measured size (module docstring, per kind); ``channels``: the history
    columns it applies to (empty: every channel of the comparison); ``text``: the measurement in
    words with its numbers.
    """

    kind: str
    share: float
    text: str
    channels: tuple = ()

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _applies(cause: Cause, channel: str) -> bool:
    return not cause.channels or channel in cause.channels


def named_causes(check: Check, channel: str, candidates) -> tuple:
    """The candidates that can account for ``check`` (a failed NRMSE check of ``channel``),
    largest share first (module docstring)."""
    if check.passed or check.not_judged or check.tolerance is None:
        return ()
    tol = check.tolerance / 100.0 if check.unit == "%" else check.tolerance
    out = []
    for c in candidates:
        if not _applies(c, channel):
            continue
        if c.kind in REMOVAL_KINDS:
            if c.share >= ENGINE_SHARE:
                out.append(c)
        elif c.share >= tol:
            out.append(c)
    return tuple(sorted(out, key=lambda c: (-c.share, CAUSE_KINDS.index(c.kind))))


def with_causes(check: Check, channel: str, candidates) -> tuple[Check, tuple]:
    """``check`` with its measured cause in the note, and the named causes; a passed check as it is."""
    if check.passed or check.not_judged:
        return check, ()
    named = named_causes(check, channel, candidates)
    if named:
        text = "; ".join(c.text for c in named[:3])
        return dataclasses.replace(check, note=f"{check.note}; measured cause: {text}"), named
    mine = [c for c in candidates if _applies(c, channel)]
    top = max(mine, key=lambda c: c.share, default=None)
    text = ("no measured candidate reaches the tolerance" if top is None else
            f"no measured candidate reaches the tolerance (largest: {top.text})")
    return dataclasses.replace(check, note=f"{check.note}; {text}"), ()


def envelope_limit(points, tolerance: float) -> float | None:
    """The largest amplitude of ``points`` ([(amplitude, NRMSE)], ascending) up to which every
    NRMSE is within ``tolerance`` [-]; None when the smallest already exceeds it."""
    best = None
    for a, e in sorted(points):
        if not e <= tolerance:
            break
        best = a
    return best
