"""Assertions for your own pytest suite: does JSBSim fly what your linear data say?

Each helper runs one comparison of :mod:`rq4verify.compare` on an aircraft data
file at a flight condition, with the tolerances of ``tolerances.toml`` (or
yours), and raises :class:`AssertionError` with a table of the worst channels
when the JSBSim model and the linear model disagree. They are the checks of
``rq4-verify run``, callable one at a time::

    import rq4verify as rq
    from rq4verify.testing import assert_modes_agree

    def test_my_aircraft_modes():
        aircraft = rq.load_aircraft("my_aircraft.toml")
        assert_modes_agree(aircraft, rq.FlightCondition.named(aircraft, "cruise"))

By default the JSBSim aircraft is generated from the same data file, which
checks the linearization, the generator and the data's consistency. Give
``jsbsim_root`` (a JSBSim root directory holding ``aircraft/<name>/<name>.xml``)
to check **your own** JSBSim model against your linear data instead. The pytest
plugin (:mod:`rq4verify.pytest_plugin`, installed with the package) provides the
fixtures ``rq4_aircraft``, ``rq4_condition``, ``rq4_jsbsim_root`` and
``rq4_simulator``, and ``rq4_tolerances`` (your tolerances file, ``--rq4-tolerances FILE`` or the
ini option ``rq4_tolerances``, merged over the packaged one), which every helper takes as
``tolerances=``.
"""

from __future__ import annotations

import math
import tempfile
from contextlib import contextmanager
from pathlib import Path

from rq4verify.errors import InputError
from rq4verify.vocabulary import SURFACES
from rq4verify.compare.linearization import compare_linearization
from rq4verify.compare.report.tables import format_table
from rq4verify.compare.runs.bode import validate
from rq4verify.compare.runs.flights import fly_steps
from rq4verify.compare.time.steps import UNCHECKED_MODELS
from rq4verify.compare.verdicts.checks import Verdict
from rq4verify.compare.verdicts.modes import mode_checks
from rq4verify.compare.verdicts.time import run_checks
from rq4verify.compare.verdicts.tolerances import Tolerances, default_tolerances

__all__ = ["assert_modes_agree", "assert_time_responses_agree", "assert_frequency_responses_agree",
           "mode_failures", "time_response_failures"]


@contextmanager
def _jsbsim_dir(jsbsim_root):
    """(root directory, write the XML?): the user's JSBSim root as it is, or a fresh temporary one."""
    if jsbsim_root is not None:
        root = Path(jsbsim_root)
        if not root.is_dir():
            raise InputError(f"jsbsim_root '{root}' is not a directory; give a JSBSim root "
                             f"holding aircraft/<name>/<name>.xml")
        yield root, False
        return
    with tempfile.TemporaryDirectory(prefix="rq4verify-testing-") as tmp:
        yield Path(tmp), True


def _tolerances(tolerances, rtol=None):
    """``tolerances`` (default: the packaged ones) with ``[linearization] mode_rtol`` replaced by
    ``rtol``: None (the file's), a number for every quantity, or ``{(mode, quantity): rtol}``."""
    tol = tolerances or default_tolerances()
    if rtol is None:
        return tol
    table = (rtol if isinstance(rtol, dict) else {key: float(rtol) for key in tol.linearization.mode_rtol})
    nested: dict = {}
    for (mode, q), v in table.items():
        nested.setdefault(mode, {})[q] = float(v)
    data = {**tol.data, "linearization": {**tol.data["linearization"], "mode_rtol": nested}}
    return Tolerances(data, source=f"{tol.source}, mode_rtol given by the caller", file_sha256=tol.file_sha256,
                      overrides=tuple(tol.overrides) + ("linearization.mode_rtol",))


def mode_failures(comparison, tolerances=None, rtol=None, worst: int = 8,
                  allow_not_judged: bool = False) -> str | None:
    """The verdict line and worst-mode table of a
    :class:`~rq4verify.compare.linearization.LinearizationComparison`, or None when every modal
    quantity is within its tolerance (and, unless ``allow_not_judged``, every one was judged).

    Parameters
    ----------
    comparison : LinearizationComparison
        JSBSim's linearization against the analytic model
        (:func:`~rq4verify.compare.linearization.compare_linearization`).
    tolerances : Tolerances, optional
        Judge the comparison (:func:`rq4verify.compare.verdicts.modes.mode_checks`);
        default the packaged ones.
    rtol : float or dict, optional
        Replaces their ``[linearization] mode_rtol``: a number for every quantity, or a
        ``{(mode, quantity): rtol}`` dict [-].
    worst : int
        Rows of the table.
    allow_not_judged : bool
        Return None although some quantity could not be judged.

    Returns
    -------
    str or None
        The verdict line, the worst quantities first and the matrix elements behind them;
        None when the comparison passes.
    """
    tol = _tolerances(tolerances, rtol)
    sets = (("4-state", mode_checks(comparison.analytic_modes, comparison.jsbsim_modes, tol)),
            ("altitude-coupled", mode_checks(comparison.analytic_modes_altitude, comparison.jsbsim_modes_altitude,
                                             tol)))
    rows = [(label, k) for label, checks in sets for k in checks]
    verdict = Verdict.of(k for _, k in rows)
    if verdict.n_failed == 0 and (verdict.n_not_judged == 0 or allow_not_judged):
        return None

    def ratio(k):
        return math.inf if k.value is None else k.value / k.tolerance

    rows.sort(key=lambda r: ratio(r[1]), reverse=True)
    c = comparison.condition
    lines = [verdict.line("mode checks", f"at {c.label}"),
             f"JSBSim linearization vs the analytic model at {c.altitude_m:.0f} m, {c.speed_kt:.1f} kt TAS "
             f"(worst first):",
             f"{'model':<17} {'mode':<13} {'quantity':<9} {'analytic':>12} {'JSBSim':>12} "
             f"{'diff %':>9} {'tol %':>6}"]
    for label, k in rows[:worst]:
        mode, q = k.name.split(".")[1:3]
        a = "-" if k.reference is None else f"{k.reference:.6g}"
        j = "-" if k.measured is None else f"{k.measured:.6g}"
        r = "-" if k.value is None else f"{100 * (k.measured / k.reference - 1.0):+.3f}"
        flag = ("  NOT JUDGED (the mode exists on neither side)" if k.status == "not_judged"
                else "" if k.passed else "  FAIL")
        lines.append(f"{label:<17} {mode:<13} {q:<9} {a:>12} {j:>12} {r:>9} {k.tolerance:>6.2f}{flag}")
    causes = comparison.element_causes(4)
    if causes:
        lines.append("worst matrix elements (JSBSim/analytic) and the derivative behind each:")
        lines += [f"  {c.describe()}" for c in causes]
    return "\n".join(lines)


def assert_modes_agree(aircraft, condition, rtol=None, *, tolerances=None, jsbsim_root=None,
                       method: str = "central_difference", allow_not_judged: bool = False):
    """JSBSim's linearization has the analytic model's modes, within ``rtol``.

    Parameters
    ----------
    aircraft : AircraftData
        Your linear data (the ``rq4_aircraft`` fixture).
    condition : FlightCondition
        Where both sides are trimmed (the ``rq4_condition`` fixture).
    rtol : float or dict, optional
        Relative tolerance of every modal quantity, or ``{(mode, quantity): rtol}``
        (default ``[linearization] mode_rtol`` of ``tolerances.toml``: 0.5 %,
        spiral 5 %). Both the 4-state and the altitude-coupled models are checked.
    tolerances : Tolerances, optional
        Default: the packaged file; ``Tolerances.load_overrides(path)`` (or the ``rq4_tolerances``
        fixture) for yours; ``rtol`` replaces their mode tolerances.
    jsbsim_root : path, optional
        A JSBSim root directory with your aircraft XML, used as it is (default:
        generated from ``aircraft`` in a temporary directory).
    method : str
        JSBSim linearization (:func:`rq4verify.nonlinear.linearize.linearize`).
    allow_not_judged : bool
        Pass although a modal quantity could not be compared (the mode exists on neither side,
        e.g. a phugoid split into two real roots); by default that fails the assertion.

    Returns
    -------
    LinearizationComparison
        For further assertions.

    Raises
    ------
    AssertionError
        With the table of the worst modal quantities.
    """
    with _jsbsim_dir(jsbsim_root) as (root, write):
        comparison = compare_linearization(aircraft, condition, method=method, root_dir=root, write=write)
    table = mode_failures(comparison, tolerances, rtol, allow_not_judged=allow_not_judged)
    if table is not None:
        what = "modes differ beyond tolerance" if table.startswith("FAIL") else "modes cannot be compared"
        raise AssertionError(what + "\n" + table)
    return comparison


def time_response_failures(comparisons, tolerances=None, worst: int = 10, skip=(),
                           allow_not_judged: bool = False) -> str | None:
    """The verdict line and worst-channel table of time-response comparisons.

    A channel that cannot be judged (a response beyond every NRMSE class) counts against the
    comparison unless ``allow_not_judged``; its reason and size are listed.

    Parameters
    ----------
    comparisons : iterable of RunComparison
        Runs compared channel by channel (:func:`~rq4verify.compare.time.metrics.compare_run`).
    tolerances : Tolerances, optional
        The NRMSE classes; default the packaged ones.
    worst : int
        Rows of the table.
    skip : collection of str
        Channels ignored (``"h_m"``, ...).
    allow_not_judged : bool
        Return None although some channel could not be judged.

    Returns
    -------
    str or None
        The verdict line and the worst channels; None when every checked channel is within
        its NRMSE tolerance.
    """
    tol = _tolerances(tolerances)
    checks = [k for cmp in comparisons for k in run_checks(cmp, f"{cmp.surface}_{cmp.kind}", tol)
              if k.name.split(".")[2] not in skip]
    verdict = Verdict.of(checks)
    if verdict.n_failed == 0 and (verdict.n_not_judged == 0 or allow_not_judged):
        return None
    lines = [verdict.line("checked channels"), format_table(comparisons, tol, worst_only=worst)]
    lines += [f"  NOT JUDGED {k.describe(note=False)}" for k in checks if k.status == "not_judged"]
    return "\n".join(lines)


def assert_time_responses_agree(aircraft, condition, amplitude_deg: float = 0.1, *, tolerances=None,
                                jsbsim_root=None, allow_not_judged: bool = False):
    """Steps and ramps on every surface, flown in JSBSim, follow the linear model within the NRMSE tolerances.

    The main job's time-domain check: each input flown from JSBSim's trim and
    through the linear model at that trim (elevator: the altitude-coupled model;
    aileron and rudder: the lateral model), per-channel NRMSE against the class
    of ``amplitude_deg`` in ``tolerances.toml``.

    Parameters
    ----------
    aircraft : AircraftData
        Your linear data (the ``rq4_aircraft`` fixture).
    condition : FlightCondition
        Where both sides are trimmed (the ``rq4_condition`` fixture).
    amplitude_deg : float
        Input amplitude [deg] (0.1: the small-perturbation class, 1 %).
    tolerances : Tolerances, optional
        Default: the packaged file; ``Tolerances.load_overrides(path)`` (or the
        ``rq4_tolerances`` fixture) for yours.
    jsbsim_root : path, optional
        A JSBSim root directory with your aircraft XML, used as it is.
    allow_not_judged : bool
        Pass although a channel could not be judged (its response beyond every NRMSE class);
        by default such a channel fails the assertion, with its reason and size.

    Returns
    -------
    tuple of RunComparison
        The checked comparisons.

    Raises
    ------
    AssertionError
        With the table of the worst channels (NRMSE, tolerance, peaks, window).
    """
    tol = _tolerances(tolerances)
    with _jsbsim_dir(jsbsim_root) as (root, write):
        flight = fly_steps(aircraft, condition, amplitude_deg, tolerances=tol, root_dir=root, write=write)
    checked = tuple(c for c in flight.comparisons if c.model_label not in UNCHECKED_MODELS)
    table = time_response_failures(checked, tol, allow_not_judged=allow_not_judged)
    if table is not None:
        what = "differ beyond tolerance" if table.startswith("FAIL") else "cannot be judged"
        raise AssertionError(f"time responses {what} ({amplitude_deg:g} deg inputs)\n" + table)
    return checked


def assert_frequency_responses_agree(aircraft, condition, *, tolerances=None, magnitude_db: float | None = None,
                                     phase_deg: float | None = None, surfaces=SURFACES, jsbsim_root=None):
    """JSBSim's frequency responses (multisine sweeps, H1) follow the linear model over the coherent band.

    Parameters
    ----------
    aircraft : AircraftData
        Your linear data (the ``rq4_aircraft`` fixture).
    condition : FlightCondition
        Where both sides are trimmed (the ``rq4_condition`` fixture).
    tolerances : Tolerances, optional
        Default: the packaged file (or the ``rq4_tolerances`` fixture's).
    magnitude_db, phase_deg : float, optional
        Largest |magnitude| [dB] and |phase| [deg] error over the band where
        gamma^2 >= ``[frequency] coherence_band`` (default ``[frequency]`` of
        ``tolerances``: 0.5 dB, 3 deg).
    surfaces : sequence of str
        Surfaces swept.
    jsbsim_root : path, optional
        A JSBSim root directory with your aircraft XML, used as it is.

    Returns
    -------
    BodeValidation
        The sweeps' estimates, fits and checks, for further assertions.

    Raises
    ------
    AssertionError
        With the table of the worst channels.
    """
    tol = _tolerances(tolerances)
    ft = tol.frequency
    mag_tol = ft.magnitude_db if magnitude_db is None else magnitude_db
    ph_tol = ft.phase_deg if phase_deg is None else phase_deg
    with _jsbsim_dir(jsbsim_root) as (root, write):
        v = validate(aircraft, condition, tolerances=tol, surfaces=tuple(surfaces), root_dir=root, write=write)
    rows = []
    for name, ch in v.channels.items():
        m, p = ch.max_mag_error_db, ch.max_phase_error_deg
        ok = m is not None and p is not None and abs(m) <= mag_tol and abs(p) <= ph_tol
        score = math.inf if m is None or p is None else max(abs(m) / mag_tol, abs(p) / ph_tol)
        rows.append((score, ok, name, ch))
    if all(ok for _, ok, _, _ in rows):
        return v
    rows.sort(key=lambda r: r[0], reverse=True)
    lines = [f"frequency responses differ beyond tolerance (|dmag| <= {mag_tol:g} dB, |dphase| <= "
             f"{ph_tol:g} deg over gamma^2 >= {ft.coherence_band:g}; worst first):",
             f"{'channel':<16} {'band [rad/s]':<16} {'|dmag| dB':>9} {'|dphase| deg':>12}  reference"]
    for _, ok, name, ch in rows:
        b = ch.band_rad_s
        band = "none" if b is None else f"{b[0]:.3g}-{b[1]:.3g}"
        m = "-" if ch.max_mag_error_db is None else f"{ch.max_mag_error_db:.3f}"
        p = "-" if ch.max_phase_error_deg is None else f"{ch.max_phase_error_deg:.2f}"
        lines.append(f"{name:<16} {band:<16} {m:>9} {p:>12}  {ch.reference}{'' if ok else '  FAIL'}")
    raise AssertionError("\n".join(lines))
