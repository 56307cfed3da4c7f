"""Frequency-domain validation: nonlinear sweeps vs the linear model, with Bode fits.

For each input surface the linear model's modes set the band
(:func:`rq4verify.compare.frequency.excitation.channel_band`); the band is flown as two
multisine records joined at ``split_rad_s``:

* the **low record** (band low end .. split): long periods (2 pi / omega_lo,
  580 s for the phugoid band at the mission condition);
* the **high record** (split .. band high end): short periods (13 s).

Each flies the :class:`~rq4verify.compare.experiments.design.ExperimentDesign`'s step for its own band
top (:meth:`~rq4verify.compare.experiments.design.ExperimentDesign.frequency_step`: the coarsest m/120 s
with |lambda_max| dt <= 0.1 and omega_top dt <= 0.2, e.g. 1/60 s for the RQ-4A's low records
at the mission condition and 1/120 s for its high records) with its integrators, AB3: at
JSBSim's default 1/120 s its error over the band is <= 0.02 dB and 0.24 deg (issue 12 study,
section 2), where JSBSim's default Euler on the body rates made the short period 1.0 dB
resonant and 17 deg late at 19 rad/s (which the former 1/960 s high record was for). The
reference carries each record's own one-step delay and the integration-error band limit each
record's own step.

What the linear reference must model: JSBSim sees a command set before frame k
only in frame k+1 (``FGPropagate`` integrates the derivatives of the previous
frame), so every nonlinear response lags the continuous model by one integration
step: the reference is the linear model times e^{-j omega dt} (:func:`input_delay`;
without it AB3 at 1/120 s is 8.5-9.7 deg off at the band top, with it 0.4 deg).

The elevator records are no longer flown twice (with a no-input baseline
subtracted): :func:`rq4verify.compare.frequency.freqresp.remove_drift` (quartic, per
record) already removes the trim drift the baseline removed. Measured with AB3 at
1/120 s, mission and seed: identical coherent bands, maximum magnitude and phase
errors equal to 1e-4 dB and 1e-3 deg, fitted short-period omega within 0.006 %
and zeta within 1.2e-4; ``SweepSettings.subtract_baseline`` brings it back.

Comparison model: the linear model at the same trimmed condition. For the
elevator channels the reference is the **altitude-coupled** model (adds h
with the ISA density gradient): the nonlinear phugoid climbs through a
density gradient, which the constant-density 4-state model ignores (4 dB at
omega_P at the mission condition; see ``docs``/physics notes). Both are
reported (``vs_constant_density``).

The compared band is also limited by the integration: a line whose estimated integration
error (:func:`integration_limited`: the companion model's H_d / (H e^{-j omega dt}), what
JSBSim's stepping adds beyond the modelled delay) exceeds ``[frequency]
integration_error_fraction`` of the tolerances leaves the band. With AB3 at 1/120 s none
does on the shipped aircraft (largest 0.065 dB / 0.37 deg, the Navion's alpha-dot lag just
above its short period, against 0.125 dB / 0.75 deg).

The Bode fits take the reference's structure: on the elevator channels the altitude-coupled
model's, whose height root (a slow real pole, 0.0006-0.0017 rad/s on the shipped aircraft) and
the slow zero that nearly cancels it lie more than :data:`bodefit.OUTSIDE_FACTOR_LO` below every
band and are held at the model's values by the fit's outside-the-band rule; the phugoid pair is
fitted and checked against the altitude-coupled eigenvalue.

Lateral records are short (5 periods of about 100 s) because the spiral is
unstable at the mission condition (tau_S = -604 s): bank drifts as
exp(t/604); the record stays within a few degrees and the slow drift is
removed by :func:`rq4verify.compare.frequency.freqresp.remove_drift`.

Every record is a :class:`~rq4verify.compare.flying.records.RecordSpec`
(:func:`rq4verify.compare.experiments.plans.frequency_records`): flown independently (in
parallel with ``--jobs``), its excitation scaled to the response limits and its H1 estimates
made in the worker that flies it (:func:`estimate_record`); :func:`validation_from_records`
merges them per channel and fits. Which lines are compared and fitted is a
:class:`BandRules` (the verdicts room builds it from ``[frequency]`` of ``tolerances.toml``,
:func:`rq4verify.compare.verdicts.frequency.band_rules`): this module measures, the checks
are :func:`rq4verify.compare.verdicts.frequency.bode_checks`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

import control as ct

from rq4verify.errors import InputError
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.signals import column_of, si_factor
from rq4verify.vocabulary import FREQUENCY_CHANNELS

from ..time.companion import integration_error
from . import excitation as ex
from .bodefit import BodeFit, fit_transfer_function, held_fit, pole_near
from .freqresp import FrequencyResponseEstimate, coherent_run, estimate_h1, merge

__all__ = ["CHANNELS", "SweepSettings", "BandRules", "SweepRecord", "ModalPoint", "ChannelValidation",
           "BodeValidation", "input_delay", "steps_at", "compared_band", "integration_limited",
           "estimate_limited", "fitted_modes", "modal_targets", "record_estimate", "estimate_from_records", "estimate_record",
           "co_input_responses", "plant_estimate",
           "validation_from_records"]

#: The validated channels (output, input).
CHANNELS = FREQUENCY_CHANNELS


@dataclass(frozen=True)
class SweepSettings:
    """How the sweeps are flown and analysed.

    Attributes
    ----------
    split_rad_s : float
        Frequency [rad/s] where the low record hands over to the high record.
    coarse_dt_s, fine_dt_s : float or None
        Integration steps [s] of the low and high records (None: each record the design's
        step for its band top, :meth:`ExperimentDesign.frequency_step`).
    n_lines : int
        Lines requested per record (log-spaced harmonics).
    n_periods, settle_periods : int
        Periods averaged / discarded per record. ``settle_periods`` is the
        least number discarded: the fade-in, then at least one period (or
        5 time constants of the slowest mode the record rings, if longer) at
        full amplitude. With only the fade-in period, the lowest q/de lines
        lose coherence (gamma^2 0.74 at 0.011 rad/s) and err by 2 dB: the
        phugoid (tau 115-125 s at the mission condition) and the slow height
        mode it kicked have not settled.
    output_rate_hz : float or None
        Logging rate [Hz]; must divide both integration rates (None: each record's own,
        :func:`rq4verify.compare.experiments.rules.record_output_rate_hz` of its top line).
    coherence_min : float or None
        gamma^2 below which points are marked and excluded from fits (None: ``[frequency]
        coherence_min`` of the tolerances in force, :func:`rq4verify.compare.verdicts.frequency.band_rules`).
    coherence_band : float or None
        gamma^2 defining the compared band (None: ``[frequency] coherence_band``).
    fit_delay : bool
        Fit an input time delay.
    sinestreams : bool
        Also fly single sines at the modal frequencies (exact modal magnitudes: the
        ``bode`` command's and the seed comparison's; the main job checks none of them).
    subtract_baseline : bool
        Fly each elevator record twice and subtract the no-input run (see the module
        docstring: redundant with the drift removal, measured).
    """

    split_rad_s: float = 0.5
    coarse_dt_s: float | None = None
    fine_dt_s: float | None = None
    n_lines: int = 30
    n_periods: int = 3
    settle_periods: int = 2
    output_rate_hz: float | None = None
    coherence_min: float | None = None
    coherence_band: float | None = None
    fit_delay: bool = True
    sinestreams: bool = True
    subtract_baseline: bool = False

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class BandRules:
    """Which lines of a channel's estimate are compared and fitted.

    Attributes
    ----------
    coherence_min : float
        Lines with gamma^2 below this are marked and left out of the fits [-].
    coherence_band : float
        The compared band is the longest run of lines with gamma^2 at least this [-] ...
    dynamic_range_db : float
        ... and the linear magnitude within this of its peak over the excited lines [dB] ...
    integration_limit_db, integration_limit_deg : float
        ... and the estimated integration error of the line within these [dB], [deg] ...
    estimate_limit_db, estimate_limit_deg : float
        ... and the estimate's own random error within these [dB], [deg].
    cancellation_rel : float
        A fitted real zero and pole this close (relative) cancel [-].
    """

    coherence_min: float
    coherence_band: float
    dynamic_range_db: float
    integration_limit_db: float
    integration_limit_deg: float
    estimate_limit_db: float
    estimate_limit_deg: float
    cancellation_rel: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class SweepRecord:
    """One flown excitation: the signal, the history, and the band it contributes [rad/s].

    ``estimates``: ``{output: FrequencyResponseEstimate}`` of the record alone (made where it
    was flown, :func:`estimate_record`). ``input_column``: the history column of the MEASURED
    input [deg] the estimates take as ``u`` (a JSBSim model's logged surface position, whose FCS
    gears, lags or feeds back the command: :mod:`rq4verify.compare.time.measured`); None: the
    commanded excitation. ``co_inputs``: ``{surface: column}`` of the subsystem's other measured
    surfaces [deg], which the FCS may move with the excited one (a yaw damper's rudder in an
    aileron sweep): :func:`plant_estimate` takes their share out.
    """

    excitation: ex.Excitation
    history: object = field(repr=False)
    dt_s: float
    range_rad_s: tuple
    estimates: dict = field(default_factory=dict, repr=False)
    input_column: str | None = None
    co_inputs: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"excitation": self.excitation.to_dict(), "dt_s": self.dt_s,
                "range_rad_s": list(self.range_rad_s),
                "max_abs": {c: float(self.history[c].abs().max())
                            for c in ("u_mps", "alpha_deg", "theta_deg", "beta_deg", "phi_deg")}}


def record_estimate(rec, output: str, surface: str, coherence_min: float) -> FrequencyResponseEstimate:
    """H1 estimate of ``output/surface`` from one record (its history and its excitation, or its
    measured input column)."""
    col = column_of(output)
    h = rec.history
    t = h["t_s"].to_numpy()
    if rec.input_column is not None:
        u = np.radians(h[rec.input_column].to_numpy())
    else:
        u = np.interp(t, rec.excitation.t_s, rec.excitation.values_rad)
    return estimate_h1(t, u, h[col].to_numpy() * si_factor(col), rec.excitation, output, surface,
                       coherence_min=coherence_min)


def co_input_responses(records, surface: str, coherence_min: float) -> dict:
    """``{other surface: FrequencyResponseEstimate}``: H1 of each co-input's measured position per
    measured ``surface`` [rad/rad] from ``records`` (merged over their ranges), for the co-inputs
    every record logged; empty for commanded records."""
    shared = set.intersection(*(set(r.co_inputs) for r in records)) if records else set()
    out = {}
    for other in sorted(shared):
        if not any(np.any(r.history[r.co_inputs[other]].to_numpy() != 0.0) for r in records):
            continue   # never moved: no share to take out (and no spectrum to divide by)
        ests = []
        for rec in records:
            h = rec.history
            t = h["t_s"].to_numpy()
            ests.append(estimate_h1(t, np.radians(h[rec.input_column].to_numpy()),
                                    np.radians(h[rec.co_inputs[other]].to_numpy()), rec.excitation, other,
                                    surface, coherence_min=coherence_min))
        out[other] = merge(ests, [rec.range_rad_s for rec in records])
    return out


def plant_estimate(est: FrequencyResponseEstimate, co_responses: dict, model, output: str) -> tuple:
    """The plant's own ``output/surface`` response from a measured-input estimate: ``est`` minus,
    for each co-input s the FCS moved with the excited surface (``co_responses``: H_s of its
    measured position per measured surface), the model's share ``G_output,s(j omega) H_s(j omega)``;
    (estimate, {s: largest |H_s| over the lines [rad/rad]}).

    With the co-inputs moving, ``est`` is the plant inside the FCS loop: y = G_a u_a + G_s u_s,
    u_s = H_s u_a, so y/u_a = G_a + G_s H_s. The difference est - (G_a + G_s H_s) (the error the
    checks judge) is then the same as the plant estimate's against G_a alone, and the Bode fit,
    which takes G_a's structure, sees the open-loop plant: the one a control design uses. A
    pure-gain FCS that feeds nothing back leaves H_s = 0 and the estimate unchanged."""
    if not co_responses:
        return est, {}
    w = est.omega_rad_s
    resp = est.response.copy()
    shares = {}
    for other, h in co_responses.items():
        hs = np.interp(np.log(w), np.log(h.omega_rad_s), h.response.real) + 1j * np.interp(
            np.log(w), np.log(h.omega_rad_s), h.response.imag)
        resp = resp - _response_si(model, output, other, w) * hs
        shares[other] = float(np.max(np.abs(hs))) if hs.size else 0.0
    return dataclasses.replace(est, response=resp), shares


def estimate_from_records(records, output: str, surface: str, coherence_min: float) -> FrequencyResponseEstimate:
    """Merged H1 estimate of ``output/surface`` from its records (their own estimates if made)."""
    ests = [rec.estimates.get(output) or record_estimate(rec, output, surface, coherence_min)
            for rec in records]
    return merge(ests, [rec.range_rad_s for rec in records])


def input_delay(omega_rad_s, dt_s) -> np.ndarray:
    """e^{-j omega dt}: the one-frame input delay of JSBSim at step ``dt_s`` [s] (module docstring).

    A command set before frame k enters the derivatives of frame k and is integrated in
    frame k+1 (``FGPropagate::Run`` integrates the previous frame's derivatives), so the
    nonlinear response lags the continuous model by dt at every frequency. ``dt_s`` may be
    an array (the step of the record each point came from).
    """
    return np.exp(-1j * np.asarray(omega_rad_s) * np.asarray(dt_s))


def _step_ranges(records) -> tuple:
    """``({"omega_lo_rad_s", "omega_hi_rad_s", "dt_s"}, ...)`` of a channel's records, by band [rad/s, s]."""
    return tuple({"omega_lo_rad_s": float(r.range_rad_s[0]), "omega_hi_rad_s": float(r.range_rad_s[1]),
                  "dt_s": float(r.dt_s)} for r in sorted(records, key=lambda r: r.range_rad_s[0]))


def steps_at(ranges, omega_rad_s) -> np.ndarray:
    """The integration step [s] of the record flying each ``omega_rad_s`` [rad/s]: the range whose
    low end is the last at or below it (:func:`_step_ranges`; a channel's ranges are contiguous
    from 0 to inf, so every merged estimate point has one; below them all, the lowest)."""
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    los = np.array([r["omega_lo_rad_s"] for r in ranges])
    dts = np.array([r["dt_s"] for r in ranges])
    order = np.argsort(los)
    i = np.clip(np.searchsorted(los[order], w, side="right") - 1, 0, los.size - 1)
    return dts[order][i]


@dataclass(frozen=True)
class ModalPoint:
    """|G(j omega)| at a modal frequency: linear models and the nonlinear estimate.

    mode : str; omega_rad_s [rad/s]; linear_db (constant density), linear_alt_db
    (altitude-coupled, elevator only), estimate_db [dB, report units];
    method: ``sinestream`` (exact frequency) or ``interpolated`` (between lines);
    coherence [-] of the estimate there.
    """

    mode: str
    omega_rad_s: float
    linear_db: float
    linear_alt_db: float | None
    estimate_db: float
    coherence: float
    method: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class ChannelValidation:
    """Validation of one channel ``output/input``.

    Attributes
    ----------
    name : str
    reference : str
        ``altitude_coupled`` or ``constant_density``: the model the errors are against.
    band_rad_s : list or None
        [lo, hi] [rad/s] of the longest run with gamma^2 >= coherence_band.
    model_band_rad_s : list or None
        [lo, hi] [rad/s] of the band the model alone allows (the excited lines, the dynamic-range
        and integration-error rules, every line taken as coherent): the modes inside it are the
        channel's planned Bode-fit checks, judged where the measured ``band_rad_s`` holds them
        and not judged where it does not.
    max_mag_error_db, max_phase_error_deg : float
        Largest |magnitude| [dB] and |phase| [deg] error over that band.
    vs_constant_density : dict
        The same two numbers against the constant-density model (elevator channels).
    estimate : FrequencyResponseEstimate
    magnitude_error_db, phase_error_deg : ndarray
        Errors at every estimate point vs the reference model.
    fit : BodeFit
    fitted_modes : dict
        Mode name -> {"fitted": {...}, "linear": {...}} (wn, zeta or tau_s).
    modal_points : tuple of ModalPoint
    input_delay_s : float
        The input delay [s] the reference carries (:func:`input_delay`: one integration step);
        NaN when the channel's records fly different steps (then :attr:`input_delay_ranges`).
    input_delay_ranges : tuple of dict
        Per record: ``omega_lo_rad_s``, ``omega_hi_rad_s`` (the range it contributes [rad/s]) and
        ``dt_s``, its step and so the delay [s] the reference carries there
        (:meth:`input_delay_at`).
    integration_error : dict
        :func:`integration_limited` over the compared band: the largest estimated integration
        error (``max_mag_db`` [dB], ``max_phase_deg`` [deg] at ``at_omega_rad_s``), the limits,
        ``n_dropped`` lines the rule took out of the band (empty without integrators).
    estimate_error : dict
        :func:`estimate_limited` over the compared band: the largest random error of the
        estimate (``max_mag_db`` [dB], ``max_phase_deg`` [deg]), the limits, ``n_dropped`` lines
        the rule took out of the band.
    """

    name: str
    reference: str
    band_rad_s: list | None
    max_mag_error_db: float | None
    max_phase_error_deg: float | None
    vs_constant_density: dict
    estimate: FrequencyResponseEstimate = field(repr=False)
    magnitude_error_db: np.ndarray = field(repr=False)
    phase_error_deg: np.ndarray = field(repr=False)
    fit: BodeFit = field(repr=False)
    fitted_modes: dict = field(default_factory=dict)
    modal_points: tuple = ()
    input_delay_s: float = 0.0
    input_delay_ranges: tuple = ()
    integration_error: dict = field(default_factory=dict)
    estimate_error: dict = field(default_factory=dict)
    model_band_rad_s: list | None = None
    co_inputs: dict = field(default_factory=dict)

    def input_delay_at(self, omega_rad_s) -> np.ndarray:
        """The reference's input delay [s] at each ``omega_rad_s`` [rad/s]: the step of the record
        whose range holds it (the nearest range outside them all; :attr:`input_delay_s` without
        ranges)."""
        if not self.input_delay_ranges:
            return np.full(np.atleast_1d(np.asarray(omega_rad_s, dtype=float)).shape, self.input_delay_s)
        return steps_at(self.input_delay_ranges, omega_rad_s)

    def to_dict(self, with_data: bool = False) -> dict:
        d = {"band_rad_s": self.band_rad_s, "model_band_rad_s": self.model_band_rad_s,
             "max_mag_error_db": self.max_mag_error_db,
             "max_phase_error_deg": self.max_phase_error_deg, "reference": self.reference,
             "reference_input_delay_s": self.input_delay_s,
             "reference_input_delay_ranges": list(self.input_delay_ranges),
             "integration_error": self.integration_error, "estimate_error": self.estimate_error,
             "vs_constant_density": self.vs_constant_density, "fit": self.fit.to_dict(),
             "fitted_modes": self.fitted_modes,
             "modal_magnitudes": {p.mode: p.to_dict() for p in self.modal_points},
             "co_inputs": dict(self.co_inputs), "n_points": int(self.estimate.omega_rad_s.size),
             "n_excluded_low_coherence": int((~self.estimate.usable).sum()),
             "method": self.estimate.method}
        if with_data:
            d["estimate"] = self.estimate.to_dict()
        return d


@dataclass(frozen=True, eq=False)
class BodeValidation:
    """All channels at one flight condition.

    Parameters
    ----------
    condition : FlightCondition
        Where the sweeps were flown.
    settings : SweepSettings
        How they were flown and analysed.
    bands : dict
        ``{surface: band}``: the frequency band [rad/s] each surface's records cover.
    records : dict
        ``{surface: [record, ...]}``: the multisine records flown (step, length, lines).
    channels : dict
        ``{"output/surface": ChannelValidation}``: the H1 estimate, coherence, fit and
        errors against the linear model.
    linear : LinearModel
        The 4-state analytic model at the condition.
    linear_alt : LinearModel
        The altitude-coupled analytic model (the elevator channels' reference).
    rules : BandRules or None
        Which lines a comparison keeps (coherence, dynamic range, integration error).
    checks : tuple of Check
        Filled in by the job (:func:`rq4verify.compare.runs.bode.validate`).
    tolerances : Tolerances or None
        The tolerances the checks used (filled in by the job).
    """

    condition: object
    settings: SweepSettings
    bands: dict
    records: dict = field(repr=False)
    channels: dict = field(repr=False)
    linear: object = field(repr=False)
    linear_alt: object = field(repr=False)
    rules: BandRules | None = None
    checks: tuple = ()
    tolerances: object = None   # the Tolerances used (to_dict: their provenance)

    def to_dict(self, with_data: bool = False) -> dict:
        """The validation as plain data (``bode.json``).

        Parameters
        ----------
        with_data : bool
            Include each channel's arrays (frequencies, estimate, coherence), not only its
            summary.

        Returns
        -------
        dict
            Condition, settings, band rules, checks, the tolerances' provenance, bands,
            records and channels.
        """
        return {"condition": self.condition.to_dict(), "settings": self.settings.to_dict(),
                "band_rules": None if self.rules is None else self.rules.to_dict(),
                "checks": [c.to_dict() for c in self.checks], "tolerances": None if self.tolerances is None else self.tolerances.provenance(),
                "bands": {s: b.to_dict() for s, b in self.bands.items()},
                "records": {s: [r.to_dict() for r in recs] for s, recs in self.records.items()},
                "channels": {n: c.to_dict(with_data) for n, c in self.channels.items()}}


def _response_si(model, output, surface, w):
    tf = model.transfer_function(output, surface)
    return np.asarray(ct.frequency_response(tf, w).complex).reshape(-1)


def _errors(est: FrequencyResponseEstimate, ref):
    ratio = est.response / ref
    return 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))


def compared_band(est: FrequencyResponseEstimate, reference, coherence_band: float,
                  dynamic_range_db: float, keep=None):
    """(indices, [lo, hi] rad/s) of the compared band: the longest contiguous run of lines with
    gamma^2 >= ``coherence_band`` and the linear ``reference`` magnitude within
    ``dynamic_range_db`` of its peak over the excited lines (``[frequency] dynamic_range_db``)
    and, if given, ``keep`` true (:func:`integration_limited`: the lines whose estimated
    integration error stays within its share of the tolerance)."""
    dr = dynamic_range_db
    mag = 20.0 * np.log10(np.maximum(np.abs(np.asarray(reference)), 1e-300))
    ok = (np.asarray(est.coherence) >= coherence_band) & (mag >= mag.max() - dr)
    if keep is not None:
        ok &= np.asarray(keep, dtype=bool)
    idx = coherent_run(ok.astype(float), 0.5)
    if idx is None:
        return None, None
    return idx, [float(est.omega_rad_s[idx[0]]), float(est.omega_rad_s[idx[-1]])]


def integration_limited(model, integrators, output: str, surface: str, omega_rad_s, dt_s,
                        limit_db: float, limit_deg: float) -> dict:
    """The estimated integration error of every line and the lines it leaves in the band.

    The error is what JSBSim's stepping adds beyond the one-frame input delay the reference
    carries: the companion model's H_d / (H e^{-j omega dt}) at each line's record step
    (:func:`rq4verify.compare.time.companion.integration_error`; measured against JSBSim to
    <= 0.01 dB / 0.02 deg, issue 12 study, section 2). A line is kept while both stay within
    ``limit_db`` and ``limit_deg`` (``[frequency] integration_error_fraction`` of the magnitude
    and phase tolerances).

    Returns
    -------
    dict
        ``keep`` (bool per line), ``mag_db`` and ``phase_deg`` (per line), ``limit_db``,
        ``limit_deg``, ``integrators`` (label), ``dt_s`` (the record steps, sorted).
    """
    w = np.asarray(omega_rad_s, dtype=float)
    db, deg = integration_error(model, integrators, dt_s, output, surface, w)
    return {**_within_limits(db, deg, limit_db, limit_deg), "integrators": integrators.label,
            "dt_s": sorted({float(x) for x in np.atleast_1d(dt_s)})}


def _within_limits(db, deg, lim_db: float, lim_deg: float) -> dict:
    """The lines whose error ``db`` [dB], ``deg`` [deg] stays within ``lim_db``, ``lim_deg``:
    ``keep``, ``mag_db``, ``phase_deg``, ``limit_db``, ``limit_deg``."""
    return {"keep": (np.abs(db) <= lim_db) & (np.abs(deg) <= lim_deg), "mag_db": db, "phase_deg": deg,
            "limit_db": lim_db, "limit_deg": lim_deg}


def estimate_limited(est: FrequencyResponseEstimate, limit_db: float, limit_deg: float) -> dict:
    """The lines whose estimate is precise enough to be compared, by its own random error.

    The normalized random error eps of each line (Bendat & Piersol, *Random Data*, 4th ed.
    2010, Table 9.6: eps = sqrt(1 - gamma^2)/(|gamma| sqrt(2 n_d)) for |H1|, and the standard
    deviation of its phase, eps in radians) is the estimate's own scatter: 20 log10(1 + eps)
    [dB] and arcsin(eps) [deg] must stay within ``limit_db`` and ``limit_deg`` (``[frequency]
    estimate_error_fraction`` of the magnitude and phase tolerances, the half of a line's budget
    its residual may take, ``compare/data/tolerances.toml``). A line outside it cannot tell a model error of the
    tolerance's size from its own noise.

    Returns
    -------
    dict
        ``keep`` (bool per line), ``mag_db`` [dB] and ``phase_deg`` [deg] (per line),
        ``limit_db``, ``limit_deg``.
    """
    eps = np.clip(np.asarray(est.random_error, dtype=float), 0.0, None)
    db = 20.0 * np.log10(1.0 + eps)                  # both >= 0: the share's |.| changes nothing
    deg = np.degrees(np.arcsin(np.minimum(eps, 1.0)))
    return _within_limits(db, deg, limit_db, limit_deg)


def _estimate_summary(rnd: dict, idx, coherent_idx) -> dict:
    """The largest estimate random error over the compared band and the lines the rule dropped
    from the band the other criteria give (``coherent_idx``)."""
    out = {"limit_db": rnd["limit_db"], "limit_deg": rnd["limit_deg"],
           "n_dropped": 0 if coherent_idx is None else int((~rnd["keep"][coherent_idx]).sum())}
    if idx is not None:
        out.update(max_mag_db=float(np.max(rnd["mag_db"][idx])),
                   max_phase_deg=float(np.max(rnd["phase_deg"][idx])))
    return out


def _integration_summary(integ: dict, idx, coherent_idx, w) -> dict:
    """The largest estimated integration error over the compared band, and the lines the rule
    dropped from the band the other criteria give (``coherent_idx``)."""
    if not integ:
        return {}
    out = {k: integ[k] for k in ("limit_db", "limit_deg", "integrators", "dt_s")}
    sel = idx if idx is not None else np.arange(w.size)
    j = sel[np.argmax(np.abs(integ["phase_deg"][sel]))]
    out.update(max_mag_db=float(np.max(np.abs(integ["mag_db"][sel]))),
               max_phase_deg=float(np.max(np.abs(integ["phase_deg"][sel]))), at_omega_rad_s=float(w[j]),
               n_dropped=0 if coherent_idx is None else int((~integ["keep"][coherent_idx]).sum()))
    return out


def _max_over(idx, arr):
    return None if idx is None else float(np.max(np.abs(arr[idx])))


def _mode_dict(mode_fit, mode_lin, kind):
    # cancelled: the linear structure itself (a real pole and zero within [frequency]
    # fit_cancellation_rel) holds the root, whatever was measured: not a check of the channel
    # (verdicts.frequency.bode_checks)
    cancelled = mode_fit.why.startswith("cancels")
    if kind == "complex":
        return {"fitted": {"wn_rad_s": mode_fit.wn_rad_s, "zeta": mode_fit.zeta, "fixed": mode_fit.fixed,
                           "cancelled": cancelled},
                "linear": {"wn_rad_s": mode_lin.wn_rad_s, "zeta": mode_lin.zeta},
                "wn_error_pct": 100.0 * (mode_fit.wn_rad_s / mode_lin.wn_rad_s - 1.0),
                "zeta_error": mode_fit.zeta - mode_lin.zeta}
    return {"fitted": {"tau_s": mode_fit.tau_s, "fixed": mode_fit.fixed, "cancelled": cancelled},
            "linear": {"tau_s": mode_lin.tau_s},
            "tau_error_pct": 100.0 * (mode_fit.tau_s / mode_lin.tau_s - 1.0)}


def fitted_modes(fit: BodeFit, linear_model, surface: str) -> dict:
    """Fitted vs linear modes present (and fitted) in one channel's fit."""
    m = linear_model.modes
    wanted = ([("short_period", "complex"), ("phugoid", "complex")] if surface == "elevator"
              else [("dutch_roll", "complex"), ("roll", "real"), ("spiral", "real")])
    out = {}
    for name, kind in wanted:
        mode = getattr(m, name)
        if mode is None:
            continue
        target = mode.eigenvalue if kind == "complex" else complex(mode.eigenvalue.real, 0.0)
        f = pole_near(fit, target, kind)
        if f is None or abs(f.linear_root - target) > 1e-6 * max(abs(target), 1e-9):
            continue
        out[name] = _mode_dict(f, mode, kind)
    return out


def modal_targets(linear_model, surface):
    """``[(name, omega [rad/s], mode)]``: the modal frequencies of ``surface``'s channels (where
    the modal magnitudes are read; the sinestreams fly them)."""
    m = linear_model.modes
    if surface == "elevator":
        return [("phugoid", m.phugoid.wn_rad_s, m.phugoid), ("short_period", m.short_period.wn_rad_s,
                                                             m.short_period)]
    return [("dutch_roll", m.dutch_roll.wn_rad_s, m.dutch_roll),
            ("inv_tau_roll", 1.0 / m.roll.tau_s, m.roll)]


def _interp_db(est: FrequencyResponseEstimate, w):
    lw = np.log(est.omega_rad_s)
    return (float(np.interp(math.log(w), lw, est.magnitude_db())),
            float(np.interp(math.log(w), lw, est.coherence)))


def estimate_record(source, spec, run, excitation) -> dict:
    """Worker side: ``{output: FrequencyResponseEstimate}`` of the record."""
    rec = SweepRecord(excitation, run.history, spec.dt_s, spec.params["range"])
    return {o: record_estimate(rec, o, excitation.surface, spec.params["coherence_min"])
            for o in spec.params["outputs"]}


def _sweep_record(flown) -> SweepRecord:
    return SweepRecord(flown.context, flown.run.history, flown.spec.dt_s, flown.spec.params["range"],
                       estimates=dict(flown.analysis or {}), input_column=flown.spec.params.get("input_column"),
                       co_inputs=dict(flown.spec.params.get("co_inputs") or {}))


def _modal_points(lm, lma, output: str, surface: str, est: FrequencyResponseEstimate,
                  sine_records: dict, coherence_min: float) -> tuple:
    """|G| at the modal frequencies: the linear models and the estimate (sinestream, else interpolated)."""
    points = []
    for name, wm, _mode in modal_targets(lm, surface):
        tf = lm.transfer_function(output, surface, units="report")
        lin_db = float(20 * np.log10(abs(np.asarray(ct.frequency_response(tf, [wm]).complex).ravel()[0])))
        alt_db = None
        if surface == "elevator":
            tfa = lma.transfer_function(output, surface, units="report")
            alt_db = float(20 * np.log10(abs(np.asarray(ct.frequency_response(tfa, [wm]).complex).ravel()[0])))
        sine = sine_records.get(surface, {}).get(name)
        if sine is not None:
            s_est = sine.estimates.get(output) or record_estimate(sine, output, surface, coherence_min)
            if sine.input_column is not None:    # the plant alone, as the channel's estimate
                s_est, _ = plant_estimate(s_est, co_input_responses([sine], surface, coherence_min),
                                          lma if surface == "elevator" else lm, output)
            est_db, coh, how = float(s_est.magnitude_db()[0]), float(s_est.coherence[0]), "sinestream"
        else:
            est_db, coh = _interp_db(est, wm)
            how = "interpolated"
        points.append(ModalPoint(name, float(wm), lin_db, alt_db, est_db, coh, how))
    return tuple(points)


def _validate_channel(lm, lma, output: str, surface: str, records: list, sine_records: dict,
                      settings: SweepSettings, rules: BandRules, integrators=None,
                      co_responses: dict | None = None) -> ChannelValidation:
    """Estimate, compare (reference one frame late, :func:`input_delay`) and fit one channel
    ``output/surface`` from its flown records (``co_responses``: :func:`co_input_responses` of
    ``records``, made once per surface by the caller)."""
    ref_model, ref_name = (lma, "altitude_coupled") if surface == "elevator" else (lm, "constant_density")
    est = estimate_from_records(records, output, surface, rules.coherence_min)
    # a measured input (a JSBSim model's logged surface) is the one the FCS computed a frame
    # earlier: it already carries the frame the command would (rq4verify.compare.time.measured)
    measured = all(r.input_column is not None for r in records)
    co_shares = {}
    if measured:
        if co_responses is None:
            co_responses = co_input_responses(records, surface, rules.coherence_min)
        est, co_shares = plant_estimate(est, co_responses, ref_model, output)
    w = est.omega_rad_s
    ranges = _step_ranges(records)
    pdt = steps_at(ranges, w)          # the step of the record each point came from [s]
    delay = np.ones(w.shape, dtype=complex) if measured else input_delay(w, pdt)
    ref_w = _response_si(ref_model, output, surface, w)
    dm, dp = _errors(est, ref_w * delay)
    integ = ({} if integrators is None else
             integration_limited(ref_model, integrators, output, surface, w, pdt, rules.integration_limit_db,
                                 rules.integration_limit_deg))
    rnd = estimate_limited(est, rules.estimate_limit_db, rules.estimate_limit_deg)
    keep = rnd["keep"] if not integ else (rnd["keep"] & integ["keep"])
    idx, band = compared_band(est, ref_w, rules.coherence_band, rules.dynamic_range_db, keep=keep)
    idx_any, _ = compared_band(est, ref_w, rules.coherence_band, rules.dynamic_range_db)
    # what the plan of checks may depend on: the model's rules only, never the measured coherence
    _, model_band = compared_band(est, ref_w, -np.inf, rules.dynamic_range_db,
                                  keep=None if not integ else integ["keep"])
    integration = _integration_summary(integ, idx, idx_any, w)
    estimate_error = _estimate_summary(rnd, idx, idx_any)
    vs_cd = {}
    if ref_model is not lm:
        dm0, dp0 = _errors(est, _response_si(lm, output, surface, w) * delay)
        j = None if idx is None else idx[np.argmax(np.abs(dm0[idx]))]
        vs_cd = {"max_mag_error_db": _max_over(idx, dm0), "max_phase_error_deg": _max_over(idx, dp0),
                 "at_omega_rad_s": None if j is None else float(w[j])}
    # the fit takes the reference's structure: on the elevator channels the altitude-coupled
    # model's, with the height root (and its near-cancelling slow zero) held by the
    # outside-the-band rule of fit_transfer_function (bodefit.OUTSIDE_FACTOR_LO)
    # records flown at different steps lag by different frames: the fitted pure delay is one
    # number, so the estimate is referred to the finest record's one-frame delay first (each
    # point advanced by omega (dt_record - dt_min); nothing changes when all records share a step)
    fit_est = est if measured or np.all(pdt == pdt.min()) else dataclasses.replace(
        est, response=est.response * np.exp(1j * w * (pdt - pdt.min())))
    try:
        fit = fit_transfer_function(fit_est, ref_model.factored(output, surface), band_rad_s=band,
                                    fit_delay=settings.fit_delay, cancellation_rel=rules.cancellation_rel)
    except InputError as exc:     # too few coherent lines: the modes are not judged, never fitted
        fit = held_fit(ref_model.factored(output, surface), str(exc))
    steps = {r.dt_s for r in records}
    return ChannelValidation(
        name=f"{output}/{surface}", reference=ref_name, band_rad_s=band,
        max_mag_error_db=_max_over(idx, dm), max_phase_error_deg=_max_over(idx, dp),
        vs_constant_density=vs_cd, estimate=est, magnitude_error_db=dm, phase_error_deg=dp,
        fit=fit, fitted_modes=fitted_modes(fit, ref_model, surface),
        modal_points=_modal_points(lm, lma, output, surface, est, sine_records, rules.coherence_min),
        input_delay_s=0.0 if measured else float(steps.pop()) if len(steps) == 1 else float("nan"),
        input_delay_ranges=() if measured else ranges,
        integration_error=integration, estimate_error=estimate_error, model_band_rad_s=model_band,
        co_inputs=co_shares)


def validation_from_records(aircraft, condition, settings: SweepSettings, rules: BandRules, integrators,
                            flown: dict, bands: dict, channels=CHANNELS, models: tuple | None = None) -> BodeValidation:
    """Merge the flown frequency records (:func:`rq4verify.compare.experiments.plans.frequency_records`)
    per channel, compare with the linear models (``integrators``: those the records flew, for
    the integration-error limit), fit. ``models``: (constant-density, altitude-coupled)
    LinearModel to compare with (default: both built from ``aircraft`` at ``condition``; a JSBSim
    model's are the extraction's at JSBSim's trim)."""
    if models is not None:
        lm, lma = models
    else:
        lm = build_linear_model(aircraft, condition)
        lma = build_linear_model(aircraft, condition, altitude_coupled=True)
    records, sine_records = {}, {}
    for key, f in flown.items():
        kind, surface, name = key.split("/", 2)
        if kind == "frequency":
            records.setdefault(surface, []).append(_sweep_record(f))
        elif kind == "sinestream":
            sine_records.setdefault(surface, {})[name] = _sweep_record(f)
    # the co-inputs' responses per surface, once for all its channels (empty for commanded records)
    co = {surface: co_input_responses(recs, surface, rules.coherence_min) for surface, recs in records.items()}
    out = {f"{output}/{surface}": _validate_channel(lm, lma, output, surface, records[surface],
                                                    sine_records, settings, rules, integrators, co[surface])
           for output, surface in channels if surface in records}
    if not out:
        raise InputError("no channel to validate: check the surfaces and channels asked for")
    return BodeValidation(condition=condition, settings=settings, bands=bands, records=records,
                          channels=out, linear=lm, linear_alt=lma, rules=rules)
