"""The main job's flying stages, analysed and judged: time domain and frequency domain.

Each stage turns its flown records into a :class:`StageResult` (checks, histories, notes and
the data the report draws): the measurements of :mod:`rq4verify.compare.time` and
:mod:`rq4verify.compare.frequency`, judged by :mod:`rq4verify.compare.verdicts` with the
job's tolerances. The records themselves are planned by
:mod:`rq4verify.compare.experiments.plans`; nothing here draws.
"""

from __future__ import annotations

from dataclasses import dataclass, field


from ..experiments.plans import BIAS_MODES
from ..frequency.curves import bode_curves
from ..frequency.validation import SweepSettings, validation_from_records
from ..time.companion import predicted_modes
from ..time.modefit import match_record
from ..time.steps import UNCHECKED_MODELS, steps_flight
from ..verdicts.frequency import band_rules, bode_checks
from ..verdicts.modes import bias_checks, identified_checks
from ..verdicts.time import run_checks
from ..verdicts.tolerances import Tolerances

__all__ = ["StageResult", "time_domain_stage", "frequency_stage", "MAIN_JOB_SWEEP"]

#: The main job's frequency sweeps: multisines only (the sinestreams give the exact modal
#: magnitudes of ``rq4-verify bode`` and the seed comparison, which it does not check).
MAIN_JOB_SWEEP = SweepSettings(sinestreams=False)


@dataclass(frozen=True, eq=False)
class StageResult:
    """What a stage adds to the main job's result.

    Attributes
    ----------
    checks : tuple of Check
    histories : dict
        ``{name: DataFrame}`` written as CSV by the report.
    notes : tuple of str
    comparisons : tuple of RunComparison
        The checked time-domain comparisons (one figure each in the report).
    bode_curves : dict
        ``{channel key: BodeCurves}`` (a Bode and a Nichols figure each).
    identified_modes : dict
        ``{mode: ModeMatch}`` of the modes identified in JSBSim runs.
    """

    checks: tuple = ()
    histories: dict = field(default_factory=dict)
    notes: tuple = ()
    comparisons: tuple = ()
    bode_curves: dict = field(default_factory=dict)
    identified_modes: dict = field(default_factory=dict)


def _bias(flown: dict, model) -> dict:
    """``{mode: (ModeMatch, predicted Mode, where)}`` of the default-integrator bias records: the
    identified root taken near the discrete companion model's prediction
    (:mod:`rq4verify.compare.time.companion`), the root the run shows, not the linear one."""
    out = {}
    for mode in BIAS_MODES:
        f = flown.get(f"bias/{mode}")
        if f is None:
            continue
        lin = getattr(model.modes, mode)
        pred = predicted_modes(model, f.spec.integrators, f.spec.dt_s)[mode]
        m = match_record(f, lin, expected=pred.eigenvalue)
        where = (f"JSBSim's default integrators {f.spec.integrators.label} at dt {f.spec.dt_s:.5f} s: "
                 f"{m.experiment}; predicted by the discrete companion model")
        out[mode] = (m, pred, where)
    return out


def time_domain_stage(aircraft, condition, design, flown: dict, trim, tol: Tolerances) -> StageResult:
    """Checks of the flown :func:`rq4verify.compare.experiments.plans.time_domain_records`.

    Steps and ramps on every surface against the linear model at JSBSim's trim:
    longitudinal channels against the altitude-coupled model (the constant-density
    4-state model cannot follow the phugoid of a run through a density gradient: its
    NRMSE is reported in the notes, not checked); lateral channels against the lateral
    model. Tolerances per response-size class from ``tol``. Then the identified modes, and
    the default-integrator bias against its prediction (users fly the model with JSBSim's
    defaults, Euler on the body rates and the attitude, at 1/120 s: this states what that
    does to the fast modes, and checks that the companion model predicts it).
    """
    flight = steps_flight(aircraft, condition, trim, flown)
    model_h = flight.models["altitude-coupled"]
    checks, histories, notes, checked = [], {}, [], []
    for cmp in flight.comparisons:
        key = f"{cmp.surface}_{cmp.kind}"
        if cmp.model_label in UNCHECKED_MODELS:
            worst = max(cmp.channels, key=lambda c: c.nrmse)
            notes.append(f"{cmp.surface} {cmp.kind}: the constant-density 4-state model misses the "
                         f"phugoid of the run (worst {worst.channel} NRMSE {100 * worst.nrmse:.1f} %): "
                         f"JSBSim flies through the density gradient; the altitude-coupled "
                         f"model is the one checked")
            continue
        histories[key] = cmp.nonlinear.merge(cmp.linear, on="t_s", suffixes=("", "_linear"))
        checked.append(cmp)
        checks += run_checks(cmp, key, tol)
    matches = {m: match_record(flown[f"modes/{m}"], getattr(model_h.modes, m))
               for m in design.experiments if f"modes/{m}" in flown}
    checks += identified_checks(matches, tol)
    checks += bias_checks(_bias(flown, model_h), tol)
    classes = sorted({c.size_class or "beyond every class (not judged)" for c in checked})
    if classes != ["small"]:
        notes.append(f"time-domain checks use the response-size classes {', '.join(classes)} of "
                     f"tolerances.toml")
    return StageResult(tuple(checks), histories, tuple(notes), comparisons=tuple(checked),
                       identified_modes=dict(matches))


def frequency_stage(aircraft, condition, design, flown: dict, bands: dict, tol: Tolerances,
                    settings: SweepSettings = MAIN_JOB_SWEEP) -> StageResult:
    """Checks of the flown :func:`rq4verify.compare.experiments.plans.frequency_records`: H1
    estimates, Bode fits (:mod:`rq4verify.compare.frequency`), judged by
    :func:`rq4verify.compare.verdicts.frequency.bode_checks`."""
    mine = {k: f for k, f in flown.items() if k.startswith(("frequency/", "sinestream/"))}
    v = validation_from_records(aircraft, condition, settings, band_rules(tol, settings), design.integrators,
                                mine, bands)
    checks, curves, histories = [], {}, {}
    for name, ch in v.channels.items():
        key = name.replace("/", "_")
        checks += bode_checks(name, ch, tol)
        ref = v.linear_alt if ch.reference == "altitude_coupled" else v.linear
        curves[key] = bode_curves(ch, ref, constant_density_model=v.linear if ref is not v.linear else None)
        est = ch.estimate
        # the schema of bode --out's tables (rq4verify.vocabulary.FREQUENCY_RESPONSE_COLUMNS)
        histories[f"frequency_response_{key}"] = est.to_pandas()
    notes = ("elevator channels are compared with the altitude-coupled model: the constant-density "
             "model misses the nonlinear phugoid (density gradient) by a few dB near omega_P",
             "frequency responses are compared with the linear model delayed by one integration "
             "step (e^{-j omega dt}): JSBSim integrates a command in the frame after it is set")
    return StageResult(tuple(checks), histories, notes, bode_curves=curves)
