"""Seeded, physically plausible variants of the shipped aircraft data files (a test helper).

The verdicts must hold on aircraft nobody here has seen. :func:`make_variant` turns a shipped
file into another valid file of the same schema, reproducibly from ``(base, seed)``:

* **mass and inertias** (+-30 %). The three body-axis moments are split into the planar second
  moments A = int x^2 dm, B = int y^2 dm, C = int z^2 dm (Ixx = B + C, Iyy = A + C,
  Izz = A + B); each is scaled by its own factor in [0.7, 1.3] and Ixz = int xz dm by
  sqrt(f_A f_C), so the triangle inequalities and Ixz^2 <= A C (Cauchy-Schwarz) hold by
  construction. The mass has its own factor in [0.7, 1.3].
* **the reference flight** keeps C_L, alpha_ref and the aerodynamics (the derivatives are taken
  at alpha_ref); a mass factor f_m is flown at sqrt(f_m) times the reference speed (and the
  anchor condition with it), so that C_L = W/(q S) still holds there. A file whose reference
  altitude contradicts its own C_L (the RQ-4A's printed 10,000 m; the audit's
  ``implied_density`` error) takes the altitude of its ``anchor_condition``, where the file says
  its C_L holds; the audit of every variant is then free of warnings and errors.
* **CG-related derivatives** Cm_alpha, Cn_beta, Cl_beta scaled by [0.8, 1.2] (their signs, the
  static stability, kept); **damping derivatives** Cm_q, Cl_p, Cn_r by [0.7, 1.3].
* **the flight condition** ``[conditions.mission]`` (the run's default) moved inside the file's
  stated range: the span of its reference and named conditions widened by 1000 m in altitude
  (not below sea level) and by 10 % in speed (after the mass's speed factor). No shipped file
  states a validity envelope of its own.

A draw whose audit has a warning or an error (e.g. Mach above 0.85, thrust margin) is drawn
again from the same generator, so the result stays a function of ``(base, seed)``.
Every derivative is written with an explicit ``precision`` equal to the shipped file's printed
one (the scaled value's repr would claim more digits than the source has).

Usage (writes the files and prints one line per variant)::

    .venv/bin/python tools/variants.py OUTDIR rq4a:1 navion:3 ...
"""

from __future__ import annotations

import copy
import math
import sys
import tomllib
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "linear"))
from test_aircraft_data_writer import dumps  # noqa: E402  (the tests' TOML writer)

from rq4verify.linear import load_aircraft  # noqa: E402
from rq4verify.linear.aircraft_data import (_scales_with_angle_unit, packaged_aircraft_bytes,  # noqa: E402
                                            parse_aircraft)
from rq4verify.linear.audit import audit_aircraft, summarize  # noqa: E402

#: The shipped data files the variants are made from.
BASES = ("rq4a", "navion", "nt33a", "b747", "b747_fc3")
#: Factor ranges (half-widths): mass and planar second moments, CG-related, damping derivatives.
MASS_RANGE = 0.30
CG_DERIVATIVES = ("longitudinal.Cm_alpha", "lateral.Cn_beta", "lateral.Cl_beta")
CG_RANGE = 0.20
DAMPING_DERIVATIVES = ("longitudinal.Cm_q", "lateral.Cl_p", "lateral.Cn_r")
DAMPING_RANGE = 0.30
#: How far the flight condition may leave the span of the file's own conditions.
ALTITUDE_MARGIN_M = 1000.0
SPEED_MARGIN = 0.10
#: Draws before giving up on an audit free of warnings and errors.
MAX_DRAWS = 50


@dataclass(frozen=True)
class Variant:
    """One variant: its name, what was drawn, and the data file's text."""

    name: str
    base: str
    seed: int
    factors: dict
    altitude_m: float
    speed_kt: float
    draws: int
    text: str
    audit_worst: str
    notes: dict = field(default_factory=dict)

    def write(self, folder) -> Path:
        path = Path(folder) / f"{self.name}.toml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.text, encoding="utf-8")
        return path

    def summary(self) -> str:
        f = " ".join(f"{k}={v:.3f}" for k, v in self.factors.items())
        return (f"{self.name}: {self.altitude_m:.0f} m, {self.speed_kt:.1f} kt; {f}; "
                f"audit worst {self.audit_worst}; draws {self.draws}")


def _value(entry):
    return entry["value"] if isinstance(entry, dict) else entry


def _set(table: dict, key: str, value: float, note: str) -> None:
    old = table[key]
    entry = dict(old) if isinstance(old, dict) else {"value": old}
    entry["value"] = float(value)
    entry["note"] = note + ("; shipped note: " + entry["note"] if "note" in entry else "")
    entry.setdefault("source", "variant")
    table[key] = entry


def _with_precision(doc: dict, base: str) -> None:
    """Write every derivative's shipped printed precision explicitly (in the file's unit)."""
    ac = load_aircraft(base)
    per = math.degrees(1.0) if doc["derivatives"].get("angle_unit") == "per_deg" else 1.0
    for group in ("longitudinal", "lateral"):
        sec = doc["derivatives"][group]
        for k, entry in sec.items():
            dotted = f"derivatives.{group}.{k}"
            if dotted not in ac.precision:
                continue
            h = ac.precision[dotted] / (per if _scales_with_angle_unit(dotted) else 1.0)
            e = dict(entry) if isinstance(entry, dict) else {"value": entry}
            e["precision"] = float(h)
            sec[k] = e


def _planar_moments(mass: dict) -> tuple[float, float, float]:
    ixx, iyy, izz = (_value(mass[k]) for k in ("Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2"))
    return (iyy + izz - ixx) / 2.0, (ixx + izz - iyy) / 2.0, (ixx + iyy - izz) / 2.0


def _condition_span(doc: dict) -> tuple[tuple[float, float], tuple[float, float]]:
    """(altitude [m] range, speed [kt] range) of the file's reference and named conditions."""
    ref = doc["reference"]
    alts = [_value(ref["altitude_m"])] + [c["altitude_m"] for c in doc.get("conditions", {}).values()]
    spds = [_value(ref["speed_kt"])] + [c["speed_kt"] for c in doc.get("conditions", {}).values()]
    return (min(alts), max(alts)), (min(spds), max(spds))


def _draw(shipped: dict, base: str, rng: np.random.Generator, name: str) -> tuple[dict, dict, float, float]:
    doc = copy.deepcopy(shipped)
    doc["aircraft"]["name"] = name
    doc["aircraft"]["title"] = f"{shipped['aircraft'].get('title', base)} (variant {name})"
    tag = f"variant {name} of {base}"
    factors = {}
    u = lambda h: float(rng.uniform(1.0 - h, 1.0 + h))   # noqa: E731

    # mass and inertias
    mass = doc["mass"]
    fm = factors["mass"] = u(MASS_RANGE)
    _set(mass, "mass_kg", _value(mass["mass_kg"]) * fm, f"{tag}: x{fm:.4f}")
    a, b, c = _planar_moments(mass)
    fa, fb, fc = factors["A_xx"], factors["B_yy"], factors["C_zz"] = u(MASS_RANGE), u(MASS_RANGE), u(MASS_RANGE)
    a, b, c = a * fa, b * fb, c * fc
    why = (f"{tag}: planar second moments A (x^2), B (y^2), C (z^2) scaled x{fa:.4f}, x{fb:.4f}, "
           f"x{fc:.4f}; Ixx = B + C, Iyy = A + C, Izz = A + B")
    _set(mass, "Ixx_kg_m2", b + c, why)
    _set(mass, "Iyy_kg_m2", a + c, why)
    _set(mass, "Izz_kg_m2", a + b, why)
    _set(mass, "Ixz_kg_m2", _value(mass["Ixz_kg_m2"]) * math.sqrt(fa * fc), f"{tag}: x sqrt(f_A f_C)")

    # the reference: same C_L and alpha_ref, speed x sqrt(f_m) so that C_L = W/(q S) still holds
    ref = doc["reference"]
    fv = math.sqrt(fm)
    anchor = ref.get("anchor_condition")
    conditions = doc.get("conditions", {})
    shipped_ac = load_aircraft(base)
    if anchor is not None and any(f.check == "implied_density" and f.severity in ("warning", "error")
                                  for f in audit_aircraft(shipped_ac)):
        _set(ref, "altitude_m", conditions[anchor]["altitude_m"],
             f"{tag}: the altitude of the anchor condition '{anchor}', where the file's C_L holds")
    _set(ref, "speed_kt", _value(ref["speed_kt"]) * fv, f"{tag}: x sqrt(mass factor) = x{fv:.4f}")
    (h_lo, h_hi), (v_lo, v_hi) = _condition_span(shipped)
    new_conditions = {}
    if anchor is not None:
        cond = dict(conditions[anchor])
        cond["speed_kt"] = cond["speed_kt"] * fv
        cond["note"] = f"{tag}: the anchor condition at x{fv:.4f} speed"
        new_conditions[anchor] = cond

    # derivatives (the signs, hence the static stability, are kept)
    for group_key, h, kind in ((CG_DERIVATIVES, CG_RANGE, "CG-related"),
                               (DAMPING_DERIVATIVES, DAMPING_RANGE, "damping")):
        for dotted in group_key:
            group, k = dotted.split(".")
            f = factors[k] = u(h)
            sec = doc["derivatives"][group]
            _set(sec, k, _value(sec[k]) * f, f"{tag}: {kind} derivative x{f:.4f}")

    # the flight condition of the run
    h = float(rng.uniform(max(0.0, h_lo - ALTITUDE_MARGIN_M), h_hi + ALTITUDE_MARGIN_M))
    v = float(rng.uniform(v_lo * (1 - SPEED_MARGIN), v_hi * (1 + SPEED_MARGIN))) * fv
    new_conditions["mission"] = {"altitude_m": round(h, 1), "speed_kt": round(v, 3),
                                 "note": f"{tag}: the moved flight condition"}
    doc["conditions"] = new_conditions
    return doc, factors, round(h, 1), round(v, 3)


def make_variant(base: str, seed: int) -> Variant:
    """The variant ``seed`` of the shipped file ``base`` (deterministic)."""
    if base not in BASES:
        raise ValueError(f"base must be one of {BASES}, got {base!r}")
    shipped = tomllib.loads(packaged_aircraft_bytes(base).decode("utf-8"))
    _with_precision(shipped, base)
    rng = np.random.default_rng([seed, zlib.crc32(base.encode())])
    name = f"{base}_v{seed}"
    last = None
    for draw in range(1, MAX_DRAWS + 1):
        doc, factors, h, v = _draw(shipped, base, rng, name)
        text = (f"# Variant {name} of the shipped '{base}' data file (tools/variants.py, seed {seed}, "
                f"draw {draw}).\n# Not a real aircraft: a physically plausible perturbation for testing.\n"
                + dumps(doc))
        ac = parse_aircraft(tomllib.loads(text))
        worst = summarize(audit_aircraft(ac))["worst"]
        if worst in ("ok", "info"):
            return Variant(name, base, seed, factors, h, v, draw, text, worst)
        last = worst
    raise RuntimeError(f"{base} seed {seed}: no draw with a clean audit in {MAX_DRAWS} (last: {last})")


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__.split("Usage")[1], file=sys.stderr)
        return 2
    out = Path(argv[0])
    for spec in argv[1:]:
        base, seed = spec.split(":")
        v = make_variant(base, int(seed))
        path = v.write(out)
        print(f"{path}  {v.summary()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
