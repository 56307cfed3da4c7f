"""Monte Carlo of the modes over the uncertainty of the derivatives (JSBSim-free).

Each draw replaces every derivative of the data file by a random value and
rebuilds the analytic model (:func:`rq4verify.linear.model.build_linear_model`:
level trim at the condition, then the closed-form linearization, in the
aircraft's derivative frame), its modes and their MIL-F-8785C levels
(:mod:`rq4verify.linear.flying_qualities`). Two spread models
(:class:`SpreadModel`):

* ``printed``: each derivative uniform within its printed precision,
  C + U(-h, h), h = half a unit of its last printed digit
  (:attr:`rq4verify.linear.aircraft_data.AircraftData.precision`; a derivative
  with ``precision = 0`` stays);
* ``relative:P``: Gaussian, C (1 + P N(0, 1)), a 1-sigma spread of P times the
  value (a zero derivative stays zero).

The mass properties and the reference C_L, C_D are not drawn (their effect is
in :mod:`rq4verify.linear.sensitivity`).

Reproducibility. Draw ``i`` of seed ``S`` uses its own generator,
``numpy.random.Generator(PCG64(SeedSequence(S, spawn_key=(i,))))`` (the
``i``-th child of ``SeedSequence(S).spawn``), so a draw's numbers depend only on
``(S, i)``: not on how the draws are split into tasks, nor on the executor or
the number of workers.

Modes are named by the rules of :func:`rq4verify.linear.modes.identify_modes`
(the two longitudinal pairs by frequency; the lateral pair is the Dutch roll,
of the real roots the fastest the roll, the slowest the spiral, whatever its
sign: a spiral that turns unstable is still the smallest root). Each draw is
also matched to the nominal eigenvalues by proximity (minimum total distance,
as :func:`rq4verify.linear.determinacy.mode_determinacy` matches its corners);
``<mode>_matches_nominal`` is False where the two namings disagree, and the
summary counts such draws.

A draw without a level trim (:class:`~rq4verify.linear.errors.TrimError`, e.g. the
elevator limit) is a row with status ``no_trim`` and the reason; it is counted,
not dropped, and the statistics are taken over the draws that trim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from .aircraft_data import AircraftData
from .errors import InputError, Rq4VerifyError, TrimError
from .flight_condition import FlightCondition
from .flying_qualities import (DEFAULT_CATEGORY, WORSE_THAN_LEVEL_3, AircraftClass, assess,
                               check_category, model_inputs, resolve_class)
from rq4verify.vocabulary import MODES as VOCABULARY_MODES
from rq4verify.vocabulary import OSCILLATORY_MODES

from .model import LinearModel, build_linear_model
from .modes import Modes

__all__ = ["SpreadModel", "DrawTask", "draw_generator", "draw_values", "drawn_aircraft", "evaluate_draws",
           "QuantitySpread", "ModeSpread", "UncertaintySummary", "summarize", "MODES", "OSCILLATORY",
           "STATUS_OK", "STATUS_NO_TRIM", "STATUS_ERROR", "MAX_SAMPLES"]

#: Modes of a draw, in report order (the 4-state longitudinal model: no height mode).
MODES = VOCABULARY_MODES
#: The oscillatory ones (wn, zeta); the others are real roots (tau).
OSCILLATORY = OSCILLATORY_MODES
STATUS_OK, STATUS_NO_TRIM, STATUS_ERROR = "ok", "no_trim", "error"
#: Largest accepted number of draws (a draw is ~1 ms and ~60 numbers).
MAX_SAMPLES = 1_000_000
#: Percentiles reported [%].
PERCENTILES = (5.0, 50.0, 95.0)
#: Distinct no-trim/error reasons kept in the summary.
N_REASONS = 5


@dataclass(frozen=True)
class SpreadModel:
    """How the derivatives are drawn.

    Parameters
    ----------
    kind : {"printed", "relative"}
        ``printed``: uniform within each derivative's printed precision; ``relative``:
        Gaussian, 1-sigma ``relative_sigma`` times the value.
    relative_sigma : float or None
        P of ``relative:P``: the 1-sigma spread as a fraction of each value [-].
    """

    kind: str
    relative_sigma: float | None = None

    @classmethod
    def parse(cls, text: str) -> "SpreadModel":
        """The model of a ``--model`` text.

        Parameters
        ----------
        text : str
            ``"printed"`` or ``"relative:P"`` (0 < P <= 1).

        Returns
        -------
        SpreadModel
            The parsed model.

        Raises
        ------
        InputError
            Any other text; the message names ``--model`` and both forms.

        Examples
        --------
        >>> from rq4verify import SpreadModel
        >>> SpreadModel.parse("relative:0.05")
        SpreadModel(kind='relative', relative_sigma=0.05)
        """
        t = str(text).strip().lower()
        if t == "printed":
            return cls("printed")
        if t.startswith("relative:"):
            raw = t.split(":", 1)[1]
            try:
                p = float(raw)
            except ValueError:
                p = math.nan
            if not (math.isfinite(p) and 0.0 < p <= 1.0):
                raise InputError(f"--model relative:P needs a 1-sigma fraction 0 < P <= 1 (e.g. "
                                 f"relative:0.05 for 5 %), got {raw!r}")
            return cls("relative", p)
        raise InputError(f"--model must be 'printed' (uniform within each derivative's printed "
                         f"precision) or 'relative:P' (Gaussian, 1-sigma P times the value), got {text!r}")

    def describe(self) -> str:
        """The model in words, for the report.

        Returns
        -------
        str
            How a draw is made.
        """
        if self.kind == "printed":
            return "uniform within each derivative's printed precision (C +/- h, h = half a unit of its last digit)"
        return f"Gaussian, 1-sigma {100.0 * self.relative_sigma:g} % of each derivative's value"

    @property
    def label(self) -> str:
        """The ``--model`` text."""
        return "printed" if self.kind == "printed" else f"relative:{self.relative_sigma:g}"

    def to_dict(self) -> dict:
        """The model as plain data.

        Returns
        -------
        dict
            ``kind``, ``relative_sigma``, ``label`` (the ``--model`` text) and ``description``.
        """
        return {"kind": self.kind, "relative_sigma": self.relative_sigma, "label": self.label,
                "description": self.describe()}


def draw_generator(seed: int, index: int) -> np.random.Generator:
    """The generator of draw ``index`` of ``seed`` (see the module docstring)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(index,))))


def draw_values(aircraft: AircraftData, spread: SpreadModel, seed: int, index: int) -> dict[str, float]:
    """The drawn derivatives of draw ``index``: ``{dotted name: value}`` in data-file order [1/rad]."""
    keys = aircraft.derivative_keys()
    values = np.array([aircraft.derivative_value(k) for k in keys])
    rng = draw_generator(seed, index)
    if spread.kind == "printed":
        h = np.array([float(aircraft.precision.get(k, 0.0)) for k in keys])
        drawn = values + h * rng.uniform(-1.0, 1.0, size=len(keys))
    else:
        drawn = values * (1.0 + spread.relative_sigma * rng.standard_normal(len(keys)))
    return dict(zip(keys, drawn.tolist()))


def drawn_aircraft(aircraft: AircraftData, spread: SpreadModel, seed: int, index: int) -> AircraftData:
    """The aircraft of draw ``index`` (:meth:`AircraftData.with_derivatives` of :func:`draw_values`)."""
    return aircraft.with_derivatives(draw_values(aircraft, spread, seed, index))


@dataclass(frozen=True)
class DrawTask:
    """Draws ``start`` .. ``stop - 1`` of one Monte Carlo (picklable: it runs in worker processes).

    Attributes
    ----------
    aircraft : AircraftData
        The nominal aircraft (derivative frame applied).
    condition : FlightCondition
    spread : SpreadModel
    seed : int
    start, stop : int
    category : str
        MIL-F-8785C Flight Phase Category of the levels.
    aircraft_class : AircraftClass
    """

    aircraft: AircraftData
    condition: FlightCondition
    spread: SpreadModel
    seed: int
    start: int
    stop: int
    category: str
    aircraft_class: AircraftClass


def _subsystem_eigenvalues(lm: LinearModel) -> dict[str, np.ndarray]:
    from .determinacy import _state_matrix
    return {s: np.linalg.eigvals(_state_matrix(lm, s)) for s in ("longitudinal", "lateral")}


_SYSTEM = {"short_period": "longitudinal", "phugoid": "longitudinal", "dutch_roll": "lateral",
           "roll": "lateral", "spiral": "lateral"}


def _proximity_names(nominal_modes: Modes, nominal: Mapping[str, tuple],
                     drawn: Mapping[str, np.ndarray]) -> dict[str, complex]:
    """Each nominal mode's root (Im >= 0) matched to the drawn roots by minimum total distance."""
    out = {}
    for system in ("longitudinal", "lateral"):
        nom = np.asarray(nominal[system])
        new = np.asarray(drawn[system])
        rows, cols = linear_sum_assignment(np.abs(nom[:, None] - new[None, :]))
        match = dict(zip(rows, cols))
        for mode in MODES:
            m = getattr(nominal_modes, mode)
            if _SYSTEM[mode] != system or m is None:
                continue
            i = int(np.argmin(np.abs(nom - m.eigenvalue)))
            z = complex(new[match[i]])
            out[mode] = complex(z.real, abs(z.imag))
    return out


def _columns(keys) -> list[str]:
    cols = ["draw", "status", "reason", "alpha_deg", "elevator_deg"]
    for mode in MODES:
        cols += [f"{mode}_re_per_s", f"{mode}_im_rad_s"]
        cols += [f"{mode}_wn_rad_s", f"{mode}_zeta"] if mode in OSCILLATORY else [f"{mode}_tau_s"]
        cols += [f"{mode}_level", f"{mode}_matches_nominal"]
    cols += ["cap_per_g_s2", "n_alpha_g_per_rad"]
    return cols + [k.rsplit(".", 1)[-1] for k in keys]


def _same_root(a: complex | None, b: complex) -> bool:
    # the two namings see the same eigvals of the same matrix: equal to rounding
    return a is not None and abs(a - b) <= 1e-9 * abs(b) + 1e-300


def _evaluate(task: DrawTask, index: int, nominal_modes: Modes, nominal_roots: Mapping) -> dict:
    values = draw_values(task.aircraft, task.spread, task.seed, index)
    row: dict = {"draw": index, "status": STATUS_OK, "reason": ""}
    row.update({k.rsplit(".", 1)[-1]: v for k, v in values.items()})
    try:
        lm = build_linear_model(task.aircraft.with_derivatives(values), task.condition)
        modes = lm.modes
        near = _proximity_names(nominal_modes, nominal_roots, _subsystem_eigenvalues(lm))
        fq = assess(model_inputs(lm), task.aircraft_class, task.category)
    except TrimError as exc:
        row.update(status=STATUS_NO_TRIM, reason=" ".join(str(exc).split()))
        return row
    except (Rq4VerifyError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        row.update(status=STATUS_ERROR, reason=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        return row
    row.update(alpha_deg=lm.trim.alpha_deg, elevator_deg=lm.trim.elevator_deg)
    levels = fq.levels()
    for mode in MODES:
        m = getattr(modes, mode)
        if m is None:
            row[f"{mode}_matches_nominal"] = mode not in near
            continue
        row[f"{mode}_re_per_s"] = m.eigenvalue.real
        row[f"{mode}_im_rad_s"] = m.eigenvalue.imag
        if mode in OSCILLATORY:
            row[f"{mode}_wn_rad_s"], row[f"{mode}_zeta"] = m.wn_rad_s, m.zeta
        else:
            row[f"{mode}_tau_s"] = m.tau_s
        row[f"{mode}_level"] = levels.get(mode)
        row[f"{mode}_matches_nominal"] = _same_root(near.get(mode), m.eigenvalue)
    row["cap_per_g_s2"] = fq.inputs.cap_per_g_s2
    row["n_alpha_g_per_rad"] = fq.inputs.n_alpha_g_per_rad
    return row


def _typed(df: pd.DataFrame) -> pd.DataFrame:
    for mode in MODES:
        df[f"{mode}_level"] = df[f"{mode}_level"].astype("Int64")
        df[f"{mode}_matches_nominal"] = df[f"{mode}_matches_nominal"].astype("boolean")
    df["draw"] = df["draw"].astype("int64")
    return df


def evaluate_draws(task: DrawTask) -> pd.DataFrame:
    """Evaluate draws ``task.start`` .. ``task.stop - 1`` (module level: runs in workers).

    Returns
    -------
    pandas.DataFrame
        One row per draw: ``draw``, ``status`` (``ok``, ``no_trim``, ``error``),
        ``reason``, the trim (``alpha_deg``, ``elevator_deg``), per mode
        ``<mode>_re_per_s``, ``<mode>_im_rad_s``, ``<mode>_wn_rad_s`` and
        ``<mode>_zeta`` (oscillatory) or ``<mode>_tau_s`` (real), ``<mode>_level``
        (MIL-F-8785C, 4 = worse than Level 3), ``<mode>_matches_nominal``;
        ``cap_per_g_s2``, ``n_alpha_g_per_rad``; and every drawn derivative by
        its bare name [1/rad]. NaN / <NA> where a draw has no trim or no such mode.
    """
    nominal = build_linear_model(task.aircraft, task.condition)
    roots = _subsystem_eigenvalues(nominal)
    rows = [_evaluate(task, i, nominal.modes, roots) for i in range(task.start, task.stop)]
    return _typed(pd.DataFrame(rows, columns=_columns(task.aircraft.derivative_keys())))


# ---------------------------------------------------------------------------
# summary


@dataclass(frozen=True)
class QuantitySpread:
    """The spread of one modal quantity over the draws.

    Attributes
    ----------
    name : str
        ``wn_rad_s``, ``zeta``, ``inverse_tau_per_s``, ``tau_s`` or ``cap_per_g_s2``.
    nominal, mean, std, p5, p50, p95 : float or None
        [unit of ``name``]; None where undefined (``tau_s`` when 1/tau changes sign).
    n : int
        Draws the statistics are taken over.
    """

    name: str
    nominal: float | None
    mean: float | None
    std: float | None
    p5: float | None
    p50: float | None
    p95: float | None
    n: int

    @property
    def band_fraction(self) -> float | None:
        """(p95 - p5) / |nominal| [-]: the width of the 5-95 % band relative to the nominal."""
        if self.p5 is None or self.p95 is None or not self.nominal:
            return None
        return (self.p95 - self.p5) / abs(self.nominal)

    def to_dict(self) -> dict:
        return {"nominal": self.nominal, "mean": self.mean, "std": self.std, "p5": self.p5,
                "p50": self.p50, "p95": self.p95, "n": self.n, "band_5_95_fraction": self.band_fraction}


@dataclass(frozen=True)
class ModeSpread:
    """One mode over the draws.

    Attributes
    ----------
    mode : str
    n : int
        Draws that trim and have the mode.
    n_missing : int
        Draws that trim but whose roots do not form this mode (e.g. a Dutch roll split
        into two real roots).
    n_identity_conflicts : int
        Draws where :func:`~rq4verify.linear.modes.identify_modes` and the
        proximity to the nominal eigenvalues name this mode's root differently.
    quantities : mapping
        ``{name: QuantitySpread}``: ``wn_rad_s`` and ``zeta`` (oscillatory modes, the
        short period also ``cap_per_g_s2``), ``inverse_tau_per_s`` and ``tau_s``
        (real modes; ``tau_s`` only when 1/tau keeps one sign over the draws).
    probability_unstable : float
        Fraction of the ``n`` draws with Re lambda > 0.
    level_probabilities : mapping
        ``{"1" | "2" | "3" | "4" | "not_assessed": fraction of the n + n_missing draws}``
        (4: worse than Level 3).
    nominal_level : int or None
    inverse_tau_range_per_s : (float, float) or None
        Smallest and largest 1/tau of the draws (real modes) [1/s].
    """

    mode: str
    n: int
    n_missing: int
    n_identity_conflicts: int
    quantities: Mapping[str, QuantitySpread]
    probability_unstable: float | None
    level_probabilities: Mapping[str, float]
    nominal_level: int | None
    inverse_tau_range_per_s: tuple[float, float] | None = None

    def to_dict(self) -> dict:
        return {"mode": self.mode, "n": self.n, "n_missing": self.n_missing,
                "n_identity_conflicts": self.n_identity_conflicts,
                "quantities": {k: v.to_dict() for k, v in self.quantities.items()},
                "probability_unstable": self.probability_unstable,
                "level_probabilities": dict(self.level_probabilities),
                "nominal_level": self.nominal_level,
                "inverse_tau_range_per_s": (None if self.inverse_tau_range_per_s is None
                                            else list(self.inverse_tau_range_per_s))}


@dataclass(frozen=True)
class UncertaintySummary:
    """What the Monte Carlo says about every mode.

    Attributes
    ----------
    condition : FlightCondition
    derivative_frame : str
    spread : SpreadModel
    seed : int
    n_samples, n_ok, n_no_trim, n_error : int
    reasons : tuple of str
        Up to :data:`N_REASONS` distinct reasons of the draws that did not trim or failed.
    category : str
    aircraft_class : AircraftClass
    modes : mapping
        ``{mode: ModeSpread}`` in :data:`MODES` order.
    """

    condition: FlightCondition
    derivative_frame: str
    spread: SpreadModel
    seed: int
    n_samples: int
    n_ok: int
    n_no_trim: int
    n_error: int
    reasons: tuple[str, ...]
    category: str
    aircraft_class: AircraftClass
    modes: Mapping[str, ModeSpread] = field(default_factory=dict)

    def __getitem__(self, mode: str) -> ModeSpread:
        return self.modes[mode]

    def to_dict(self) -> dict:
        return {"condition": self.condition.to_dict(), "derivative_frame": self.derivative_frame,
                "spread": self.spread.to_dict(), "seed": self.seed,
                "counts": {"samples": self.n_samples, "ok": self.n_ok, "no_trim": self.n_no_trim,
                           "error": self.n_error},
                "no_trim_or_error_reasons": list(self.reasons), "category": self.category,
                "class": self.aircraft_class.name,
                "modes": {k: v.to_dict() for k, v in self.modes.items()}}


def _opt(x) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _spread(name: str, nominal: float | None, x: np.ndarray) -> QuantitySpread:
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return QuantitySpread(name, _opt(nominal), None, None, None, None, None, 0)
    p5, p50, p95 = np.percentile(x, PERCENTILES)
    return QuantitySpread(name, _opt(nominal), float(np.mean(x)), float(np.std(x)), float(p5), float(p50),
                          float(p95), int(len(x)))


def _reasons(draws: pd.DataFrame) -> tuple[str, ...]:
    bad = draws.loc[draws["status"] != STATUS_OK, "reason"]
    out = []
    for r in bad:
        if r not in out:
            out.append(r)
        if len(out) == N_REASONS:
            break
    return tuple(out)


def summarize(draws: pd.DataFrame, nominal: LinearModel, spread: SpreadModel, seed: int,
              category: str = DEFAULT_CATEGORY, aircraft_class: AircraftClass | None = None) -> UncertaintySummary:
    """Statistics of every mode over ``draws`` (:func:`evaluate_draws` rows, any order).

    Over the draws that trim (status ``ok``): per quantity the nominal, mean, std
    and the 5th/50th/95th percentiles; the probability of Re lambda > 0; the
    probability of each MIL-F-8785C level. For real modes the statistics of
    1/tau = -Re lambda [1/s] (monotonic through neutral); those of tau only when
    1/tau keeps one sign over the draws (tau jumps from +inf to -inf at neutral).
    """
    category = check_category(category)
    cls = aircraft_class or resolve_class(nominal.aircraft)
    nfq = assess(model_inputs(nominal), cls, category)
    ok = draws[draws["status"] == STATUS_OK]
    modes = {}
    for mode in MODES:
        nm = getattr(nominal.modes, mode)
        re = ok[f"{mode}_re_per_s"].to_numpy(dtype=float)
        have = np.isfinite(re)
        n, n_missing = int(have.sum()), int((~have).sum())
        conflicts = int((~ok[f"{mode}_matches_nominal"].fillna(False).to_numpy(dtype=bool)).sum())
        q = {}
        inv_range = None
        if mode in OSCILLATORY:
            q["wn_rad_s"] = _spread("wn_rad_s", nm and nm.wn_rad_s, ok[f"{mode}_wn_rad_s"].to_numpy(float))
            q["zeta"] = _spread("zeta", nm and nm.zeta, ok[f"{mode}_zeta"].to_numpy(float))
            if mode == "short_period":
                q["cap_per_g_s2"] = _spread("cap_per_g_s2", nfq.inputs.cap_per_g_s2,
                                            ok["cap_per_g_s2"].to_numpy(float))
        else:
            inv = -re[have]
            q["inverse_tau_per_s"] = _spread("inverse_tau_per_s", None if nm is None else -nm.eigenvalue.real,
                                             inv)
            if len(inv):
                inv_range = (float(inv.min()), float(inv.max()))
            one_signed = len(inv) > 0 and (np.all(inv > 0) or np.all(inv < 0))
            tau = ok[f"{mode}_tau_s"].to_numpy(float)
            q["tau_s"] = (_spread("tau_s", nm and nm.tau_s, tau) if one_signed else
                          QuantitySpread("tau_s", _opt(nm and nm.tau_s), None, None, None, None, None, 0))
        levels = ok[f"{mode}_level"]
        total = len(ok)
        probs = {str(k): (float((levels == k).sum()) / total if total else 0.0)
                 for k in (1, 2, 3, WORSE_THAN_LEVEL_3)}
        probs["not_assessed"] = float(levels.isna().sum()) / total if total else 0.0
        modes[mode] = ModeSpread(mode=mode, n=n, n_missing=n_missing, n_identity_conflicts=conflicts,
                                 quantities=q,
                                 probability_unstable=float((re[have] > 0).mean()) if n else None,
                                 level_probabilities=probs, nominal_level=nfq.levels().get(mode),
                                 inverse_tau_range_per_s=inv_range)
    counts = draws["status"].value_counts()
    return UncertaintySummary(condition=nominal.condition, derivative_frame=nominal.aircraft.derivative_frame,
                              spread=spread, seed=seed, n_samples=len(draws),
                              n_ok=int(counts.get(STATUS_OK, 0)), n_no_trim=int(counts.get(STATUS_NO_TRIM, 0)),
                              n_error=int(counts.get(STATUS_ERROR, 0)), reasons=_reasons(draws),
                              category=category, aircraft_class=cls, modes=modes)
