"""Time-domain verdicts: the NRMSE of every compared channel against its class's tolerance.

The classes and windows the comparisons are measured with come from the same file:
:func:`size_classes` (``[nrmse]``: each class's speed bound, and its angle bound a_max =
sqrt(2 f tol) with f the ``[window] small_angle_fraction`` and tol the class's smallest
tolerance) and :func:`window_rules` (``[window]``). A channel's check is its NRMSE
(:class:`~rq4verify.compare.time.metrics.ChannelAgreement`) against ``[nrmse.<class>]
<channel>``; a response above every class has no tolerance: its checks are planned but not
judged, and say why with the size (:func:`beyond_every_class`). Open loop (:func:`run_checks`, the main job's steps and ramps) and closed loop
(:func:`closed_loop_checks`, the SAS job's steps and doublets) use the same rule.
"""

from __future__ import annotations

import math

from ..time.windows import SizeClass, WindowRules
from .checks import Check, not_judged_check, within
from .tolerances import Tolerances

__all__ = ["size_classes", "window_rules", "channel_tolerance", "beyond_every_class", "run_checks",
           "closed_loop_checks", "channel_failures"]


def _angle_reason(tol: Tolerances, nrmse_tolerance: float) -> str:
    return (f"sqrt(2 x {tol.window.small_angle_fraction:g} x {nrmse_tolerance:g}) rad (1 - cos a = a^2/2 "
            f"stays below that fraction of the tolerance)")


def size_classes(tol: Tolerances) -> tuple[SizeClass, ...]:
    """The response-size classes a time comparison is measured with.

    Parameters
    ----------
    tol : Tolerances
        Their ``[nrmse]`` and ``[envelope]`` tables.

    Returns
    -------
    tuple of SizeClass
        The classes of ``[nrmse]``, strictest first, and last the unnamed class of a response
        above them all (its lateral window ends at the ``[envelope] nrmse`` angle bound).
    """
    out = [SizeClass(name, v_max, tol.small_angle_bound_rad(t_min), _angle_reason(tol, t_min))
           for name, v_max, t_min in tol.nrmse_classes()]
    beyond = tol.envelope.nrmse
    out.append(SizeClass(None, math.inf, tol.small_angle_bound_rad(beyond), _angle_reason(tol, beyond)))
    return tuple(out)


def window_rules(tol: Tolerances) -> WindowRules:
    """The comparison windows' lengths.

    Parameters
    ----------
    tol : Tolerances
        Their ``[window]`` table.

    Returns
    -------
    WindowRules
        Phugoid and Dutch-roll periods a window spans.
    """
    return WindowRules(phugoid_periods=tol.window.phugoid_periods,
                       dutch_roll_periods=tol.window.dutch_roll_periods)


def channel_tolerance(tol: Tolerances, size_class: str | None, channel: str) -> float | None:
    """The NRMSE tolerance [-] of ``channel`` in ``size_class`` (None: above every class)."""
    return tol.nrmse(size_class, channel)


def beyond_every_class(cmp, tol: Tolerances) -> str:
    """Why the channels of ``cmp`` (a :class:`~rq4verify.compare.time.metrics.RunComparison`)
    cannot be judged: "" when its response has a size class; otherwise the bounds of the
    largest class it exceeds, with its size (:meth:`Tolerances.beyond_classes`)."""
    if cmp.size_class is not None:
        return ""
    size = cmp.response_size
    return (tol.beyond_classes(size.get("speed_rel", 0.0), size.get("angle_rad", 0.0))
            or "the response leaves every NRMSE class within that class's own window")


def _nrmse_check(name: str, stage: str, cmp, c, tol: Tolerances, note: str) -> Check:
    t = channel_tolerance(tol, cmp.size_class, c.channel)
    if t is None:
        return not_judged_check(name, stage, "%", beyond_every_class(cmp, tol) or
                                "no NRMSE class holds for this response", value=100 * c.nrmse, note=note)
    return within(name, stage, c.nrmse, t, "%", scale=100.0, note=note)


def run_checks(cmp, key: str, tol: Tolerances) -> list[Check]:
    """One NRMSE check per channel of an open-loop run.

    Parameters
    ----------
    cmp : RunComparison
        The run compared channel by channel (:func:`~rq4verify.compare.time.metrics.compare_run`).
    key : str
        ``<surface>_<kind>`` of the check names (``"elevator_step"``).
    tol : Tolerances
        The NRMSE classes.

    Returns
    -------
    list of Check
        ``time.<key>.<channel>.nrmse`` [%], one per channel; a channel above every class is
        not judged, with its reason.
    """
    out = []
    for c in cmp.channels:
        note = (f"{cmp.amplitude_deg:g} deg {cmp.kind} ({cmp.size_class or 'no class'}: "
                f"abs(dV/V) {100 * cmp.response_size.get('speed_rel', 0.0):.3g} %, abs(alpha/beta) "
                f"{math.degrees(cmp.response_size.get('angle_rad', 0.0)):.3g} deg); "
                f"RMS error / peak-to-peak of the linear "
                f"({cmp.model_label}, {cmp.input_hold.upper()} + {cmp.input_delay_steps} frame) "
                f"response over {c.window.start_s:.0f}-{c.window.end_s:.0f} s "
                f"({c.window.limited_by})")
        out.append(_nrmse_check(f"time.{key}.{c.channel}.nrmse", "time_domain", cmp, c, tol, note))
    return out


def closed_loop_checks(comparisons, ratios: dict | None, tol: Tolerances) -> tuple[list[Check], list[str]]:
    """One check per compared channel of the closed-loop runs: NRMSE against its class tolerance.

    Doublet channels the doublet does not excite (``ratios``:
    :func:`rq4verify.compare.time.metrics.excitation_ratios`, the channel's peak-to-peak over a
    step's, below its tolerance) are not checks: the absolute error the tolerance would allow
    is then below tol^2 of the channel's own scale, a precision the small-perturbation class
    does not claim. Returns ``(checks, notes on the channels left out)``."""
    out, skipped = [], []
    ratios = ratios or {}
    for i, cmp in enumerate(comparisons):
        for c in cmp.channels:
            name = f"sas.time.{cmp.surface}.{cmp.kind}.{c.channel}"
            note = (f"{cmp.label} vs {cmp.model_label}; window {c.window.end_s:.1f} s "
                    f"({c.window.limited_by})")
            t = channel_tolerance(tol, cmp.size_class, c.channel)
            if t is None:
                out.append(_nrmse_check(name, "sas_time_domain", cmp, c, tol, note))
                continue
            r = ratios.get(i, {}).get(c.channel)
            if r is not None and r < t:
                skipped.append(f"{cmp.surface} {cmp.kind} {c.channel}: moved {r:.2g} x a step's, NRMSE "
                               f"{100 * c.nrmse:.3g} %")
                continue
            out.append(within(name, "sas_time_domain", c.nrmse, t, "%", scale=100.0, note=note))
    return out, skipped


def channel_failures(comparisons, tol: Tolerances, skip=()) -> list:
    """``[(comparison, channel, tolerance)]`` of every channel beyond its NRMSE tolerance
    (channels in ``skip`` ignored), worst first (NRMSE / tolerance)."""
    bad = []
    for cmp in comparisons:
        for c in cmp.channels:
            t = channel_tolerance(tol, cmp.size_class, c.channel)
            if c.channel not in skip and t is not None and not c.nrmse <= t:
                bad.append((cmp, c, t))
    return sorted(bad, key=lambda x: x[1].nrmse / x[2], reverse=True)
