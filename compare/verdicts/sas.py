"""Verdicts of the SAS job: its design targets, the XML read back, the flying-qualities levels.

The closed loop's modes (:func:`rq4verify.compare.verdicts.modes.closed_loop_mode_checks`,
:func:`~rq4verify.compare.verdicts.modes.identified_checks`), its time responses
(:func:`rq4verify.compare.verdicts.time.closed_loop_checks`) and broken loops
(:func:`rq4verify.compare.verdicts.frequency.broken_loop_checks`) are judged with the open
loop's rules; these are the SAS's own:

* :func:`design_checks` -- every requirement and reachable goal of the design as a check;
* :func:`written_checks` -- the gains, washouts and actuator read back from the XML equal the
  design's (``[sas] xml_readback_rel``: a number written and read back, not an approximation) and
  JSBSim loads the aircraft without a warning (:func:`load_warning_check`);
* :func:`level_checks` -- the modes the loops damp reach MIL-F-8785C Level 1.
"""

from __future__ import annotations

from rq4verify.linear.sas import LOOP_KINDS, SasDesign
from rq4verify.linear.sas_design import SasDesignResult

from .checks import Check
from .tolerances import Tolerances

__all__ = ["target_check", "design_checks", "written_checks", "load_warning_check", "level_checks",
]

_FLAGS = ("oscillatory", "real_stable", "no_new_unstable_root")


def target_check(name: str, value, bound, kind: str, met: bool, note: str) -> Check:
    """A design target as a Check (``|value| <= tolerance``): numeric targets as the ratio
    bound/achieved (a minimum) or achieved/bound (a maximum), at most 1; a level as the levels above Level 1,
    at most 0.5 (Level 1: 0); a structural condition (a branch still oscillatory or real, no new unstable
    root) as a flag, 0 met, 1 not, at most 0.5."""
    q = name.split(".")[-2]
    if any(name.split(".")[-2].endswith(f) for f in _FLAGS):
        return Check(name, "sas_design", 0.0 if met else 1.0, 0.5, "flag", bool(met), note=note)
    if name.split(".")[-2] == "level":
        v = 3.0 if value is None else float(value) - 1.0
        return Check(name, "sas_design", v, 0.5, "levels above 1", bool(met), reference=1.0,
                     measured=None if value is None else float(value), note=note)
    if value is None or bound is None:
        return Check(name, "sas_design", None, 1.0, "ratio", bool(met), reference=bound, measured=value,
                     note=note)
    if kind == "min":
        ratio = bound / value if value > 0 else float("inf")
        what = f"{q}: achieved {value:.4g} >= {bound:.4g} (value bound/achieved)"
    else:
        ratio = value / bound if bound > 0 else float("inf")
        what = f"{q}: achieved {value:.4g} <= {bound:.4g} (value achieved/bound)"
    return Check(name, "sas_design", ratio, 1.0, "ratio", bool(met), reference=bound, measured=value,
                 note=f"{what}; {note}")


def design_checks(dres: SasDesignResult) -> list[Check]:
    """The design's targets as checks. A design goal (a target beyond MIL-F-8785C Level 1) that
    the loop's root locus proves out of reach (:class:`~rq4verify.linear.sas_design.GoalShortfall`:
    no gain reaches it with the requirements met) is not a check the verification can pass or
    fail: it is reported beside the checks (:attr:`rq4verify.compare.runs.sas.SasResult.goals_not_reachable`), with the best
    achievable value, its gain and why. Every requirement (Level 1, the Table VI/VII limits, the
    branch still the airframe mode, no new unstable root) and every reachable goal stays a check."""
    out = []
    unreachable = {(g.loop, g.quantity, g.kind) for g in dres.goals_not_reachable}
    for c in dres.checks:
        if c.goal and (c.loop, c.quantity, c.kind) in unreachable:
            continue
        out.append(target_check(f"sas.design.{c.loop}.{c.quantity}.{c.kind}", c.value, c.bound, c.kind,
                                 c.met, c.source))
    for c in dres.level1:
        out.append(target_check(f"sas.design.{c.loop}.target_inside_level1.{c.quantity}.{c.kind}",
                                 c.target, c.level1_bound, c.kind, c.inside_level1, c.reference))
    return out


def written_checks(design: SasDesign, written: SasDesign, tol: Tolerances) -> list[Check]:
    """The loops, washouts and actuator read back from the XML against the design (relative,
    ``[sas] xml_readback_rel``)."""
    rel = tol.sas.xml_readback_rel
    out = []
    for lp in design.loops:
        try:
            w = written.loop(lp.name)
        except KeyError:
            out.append(Check(f"sas.xml.{lp.name}.present", "sas_xml", None, None, "", False,
                             note="the loop is missing from the XML"))
            continue
        d = abs(w.gain_rad_per_rad_s - lp.gain_rad_per_rad_s) / abs(lp.gain_rad_per_rad_s)
        out.append(Check(f"sas.xml.{lp.name}.gain", "sas_xml", d, rel, "", d <= rel,
                         reference=lp.gain_rad_per_rad_s, measured=w.gain_rad_per_rad_s,
                         note="gain read back from the XML (relative)"))
        if lp.washout_time_constant_s is not None:
            tw = w.washout_time_constant_s
            d = None if tw is None else abs(tw / lp.washout_time_constant_s - 1.0)
            out.append(Check(f"sas.xml.{lp.name}.washout_time_constant_s", "sas_xml", d, rel, "",
                             d is not None and d <= rel, reference=lp.washout_time_constant_s,
                             measured=tw, note="washout c1 read back from the XML (relative)"))
    ta, tw = design.actuator_time_constant_s, written.actuator_time_constant_s
    d = None if tw is None or ta is None else abs(tw / ta - 1.0)
    out.append(Check("sas.xml.actuator_time_constant_s", "sas_xml", d, rel, "", d is not None and d <= rel,
                     reference=ta, measured=tw, note="<actuator><lag> read back from the XML (relative)"))
    return out


def level_checks(res_fq, loops, label: str) -> list[Check]:
    out = []
    for name in loops:
        mode = LOOP_KINDS[name].mode
        lvl = res_fq.mode(mode).level
        out.append(Check(f"sas.flying_qualities.{label}.{mode}.level", "sas_flying_qualities",
                         3.0 if lvl is None else float(lvl) - 1.0, 0.5, "levels above 1", lvl == 1,
                         reference=1.0, measured=None if lvl is None else float(lvl),
                         note=f"MIL-F-8785C level of the {label.replace('_', ' ')} closed loop "
                              f"({res_fq.aircraft_class.name}, Category {res_fq.category}): "
                              f"{res_fq.mode(mode).governing}"))
    return out


def load_warning_check(warnings: list) -> Check:
    """JSBSim loads the SAS aircraft without a warning (a count, at most 0.5: none)."""
    return Check("sas.xml.load_warnings", "sas_xml", float(len(warnings)), 0.5, "count", not warnings,
                 note="JSBSim warnings loading the SAS aircraft" + (f": {warnings[:3]}" if warnings else ""))
