"""The report's modal Bode magnitudes (Tables 4.2-5.14) against JSBSim frequency responses.

At the seed condition (3048 m, 320 kt TAS), where the report's numbers hold for
the linear model, each printed |G(j omega)| at a modal frequency is compared
with the nonlinear estimate of :func:`rq4verify.compare.frequency.validation.validate`
(a sinestream at the exact frequency, or the multisine estimate interpolated).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..frequency.validation import BodeValidation
from ..verdicts.tolerances import default_tolerances
from .tables import seed_entries

__all__ = ["SeedMagnitude", "seed_comparison"]

#: The report's bode_magnitude quantities and the modal point each one is read at.
_SEED_POINTS = {"mag_at_omega_P_dB": "phugoid", "mag_at_omega_SP_dB": "short_period",
                "mag_at_omega_DR_dB": "dutch_roll", "mag_at_inv_tau_R_dB": "inv_tau_roll",
                "mag_at_inv_tau_S_dB": None}


@dataclass(frozen=True)
class SeedMagnitude:
    """One printed modal magnitude of the report against the nonlinear estimate.

    verdict: ``match`` (|estimate - printed| <= ``[seed_report] modal_magnitude_db``,
    0.5 dB); ``physics`` (the nonlinear aircraft differs from the report's
    constant-density model, and the altitude-coupled linear model explains the
    estimate within the same tolerance);
    ``erratum`` (the printed column is not a frequency-response value);
    ``unreachable`` (no record can measure it); ``mismatch`` otherwise.
    """

    table: str
    function: str
    quantity: str
    printed_db: float
    omega_rad_s: float | None
    estimate_db: float | None
    linear_db: float | None
    linear_alt_db: float | None
    verdict: str
    note: str

    @property
    def error_db(self) -> float | None:
        return None if self.estimate_db is None else self.estimate_db - self.printed_db

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["error_db"] = self.error_db
        return d


def seed_comparison(validation: BodeValidation) -> list[SeedMagnitude]:
    """The report's modal magnitudes (Tables 4.2-5.14) against the nonlinear estimates.

    Meant for the seed condition (3048 m, 320 kt TAS), where the report's
    numbers hold for the linear model.
    """
    tol_db = default_tolerances().seed_report.modal_magnitude_db
    rows = []
    fine_dt_s = min(r.dt_s for recs in validation.records.values() for r in recs)
    for e in seed_entries("bode_magnitude"):
        name, q = e.function, e.quantity
        printed = e.value
        ch = validation.channels.get(name)
        point_name = _SEED_POINTS.get(q)
        if q == "mag_at_inv_tau_S_dB":
            tau_s = validation.linear.modes.spiral.tau_s
            rows.append(SeedMagnitude(e.table, name, q, printed, None, None, None, None,
                                      "unreachable",
                                      f"ERRATUM in the report (it is |G| at omega = tau_S = "
                                      f"{tau_s:.0f} rad/s, not at 1/tau_S); neither is measurable: "
                                      f"1/tau_S = {1 / tau_s:.1e} rad/s needs records of several "
                                      f"{abs(tau_s):.0f} s with bank far beyond small perturbations, "
                                      f"and {tau_s:.0f} rad/s is above the Nyquist frequency of any "
                                      f"JSBSim step (pi/dt = {math.pi / fine_dt_s:.0f} rad/s at "
                                      f"{1 / fine_dt_s:.0f} Hz)"))
            continue
        p = None if ch is None else next((x for x in ch.modal_points if x.mode == point_name), None)
        if p is None:
            rows.append(SeedMagnitude(e.table, name, q, printed, None, None, None, None,
                                      "mismatch", "channel not validated in this run"))
            continue
        err = p.estimate_db - printed
        if q == "mag_at_inv_tau_R_dB":
            verdict = "erratum"
            note = (f"the printed column is not |G(j/tau_R)|: our linear |G(j/tau_R)| = "
                    f"{p.linear_db:.2f} dB and the estimate {p.estimate_db:.2f} dB agree with each "
                    f"other, not with the print; the print is |G(s)| at the real point s = tau_R "
                    f"(see rq4-verify seed), which no frequency response can measure")
        elif abs(err) <= tol_db:
            verdict, note = "match", f"|estimate - printed| = {abs(err):.2f} dB"
        elif p.linear_alt_db is not None and abs(p.estimate_db - p.linear_alt_db) <= tol_db:
            verdict = "physics"
            note = (f"the nonlinear aircraft climbs through the density gradient (phugoid "
                    f"{validation.linear_alt.modes.phugoid.wn_rad_s:.4f} rad/s, zeta "
                    f"{validation.linear_alt.modes.phugoid.zeta:.3f} vs the report's constant-density "
                    f"{validation.linear.modes.phugoid.wn_rad_s:.4f}, "
                    f"{validation.linear.modes.phugoid.zeta:.3f}): the altitude-coupled linear model "
                    f"gives {p.linear_alt_db:.2f} dB, the estimate {p.estimate_db:.2f} dB")
        else:
            verdict, note = "mismatch", f"estimate - printed = {err:+.2f} dB"
        rows.append(SeedMagnitude(e.table, name, q, printed, p.omega_rad_s, p.estimate_db,
                                  p.linear_db, p.linear_alt_db, verdict, note))
    return rows
