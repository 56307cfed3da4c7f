"""The shipped published aircraft against their sources, and JSBSim against them.

Three published aircraft are packaged beside the RQ-4A (README, "Published aircraft"):

* ``navion``: Ryan Navion, Nelson (1998) App. B, sea level, 176 ft/s;
* ``nt33a``: NT-33A, NASA CR-2144 FC1, sea level, M 0.204 (the jet fighter/trainer);
* ``b747`` (FC9, 40,000 ft, M 0.8: the jet transport) and ``b747_fc3`` (FC3, sea level),
  NASA CR-2144 Section IX.

Every comparison with a published number allows half a unit of its last printed digit plus
the *input envelope*: the first-order spread of our value when every derivative of the data
file moves by its own precision (its printed half-unit; :attr:`AircraftData.precision`),
sum_C |dq/dC| h_C. The printed inputs are rounded, so a published value computed from
unrounded ones can sit anywhere inside that envelope; where it mattered, the research notes
of issue 11 found the difference there (e.g. the NT-33A's Dutch-roll zeta, -0.56 % against a
0.08 % printed precision and an 8 % envelope). Mode values are full-model roots
(:func:`rq4verify.build_linear_model`, analytic trim at the condition) unless a test says it
uses the source's own model form, and then it says why.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import control as ct
import numpy as np
import pytest

from rq4verify.linear import load_aircraft
from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT, DataFileError, packaged_aircraft_name
from rq4verify.linear.determinacy import eigenvalue_sensitivities
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, dimensional_derivatives, trim_point_at
from rq4verify.linear.modes import identify_modes
from rq4verify.linear.precision import printed_tolerance

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import cr2144  # noqa: E402  (tests/cr2144.py: the 747's printed values and their conversion)
from golden import text_difference  # noqa: E402  (tests/golden.py: golden files at a stated precision)

M_PER_FT = 0.3048
SLUGFT3_KGM3 = cr2144.SLUGFT3_KGM3


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------
def mode_value(lam: complex, quantity: str) -> float:
    """wn [rad/s], zeta [-], inv_tau = -lambda [1/s] (real roots), re / im [1/s] of a root."""
    return {"wn": lambda: abs(lam), "zeta": lambda: -lam.real / abs(lam), "inv_tau": lambda: -lam.real,
            "re": lambda: lam.real, "im": lambda: abs(lam.imag)}[quantity]()


def _mode_value_shift(lam: complex, dlam: complex, quantity: str) -> float:
    """First-order change of :func:`mode_value` for an eigenvalue change ``dlam``."""
    dwn = (lam.conjugate() * dlam).real / abs(lam) if lam.imag else 0.0
    return {"wn": dwn, "zeta": (-dlam.real / abs(lam) + lam.real * dwn / abs(lam) ** 2) if lam.imag else 0.0,
            "inv_tau": -dlam.real, "re": dlam.real, "im": dlam.imag}[quantity]


def input_envelope(aircraft, condition, model, mode: str, quantity: str) -> float:
    """sum_C |d q/dC| h_C over the data file's derivatives (h_C: their precision)."""
    sens = eigenvalue_sensitivities(aircraft, condition, model=model)
    lam = getattr(model.modes, mode).eigenvalue
    return sum(abs(_mode_value_shift(lam, s.dlambda_dC, quantity)) * s.precision for s in sens.for_mode(mode))


def reference_state(aircraft, condition):
    """The data's reference state as the sources evaluate their derivatives: alpha = theta = alpha_ref,
    zero elevator, thrust = the printed drag (C_Ts = C_D/cos(alpha_ref + eps)), the printed C_L.

    Nelson's and CR-2144's dimensional derivatives and Nelson's matrices are written about this
    point; with the printed C_L it is not exactly level at ISA (Navion: W/(qS) = 0.406, not 0.41).
    """
    ref = aircraft.reference
    qS = condition.dynamic_pressure_Pa * aircraft.geometry.wing_area_m2
    thrust = qS * ref.CD / math.cos(ref.alpha_rad + aircraft.propulsion.thrust_angle_rad)
    return trim_point_at(aircraft, condition, ref.alpha_rad, ref.alpha_rad, 0.0, thrust)


def body_axis_derivatives(aircraft, trim) -> dict:
    """Dimensional derivatives in the sources' body-axis form (SI: 1/s, 1/(m s), m/s^2, 1/s^2).

    X, Z per unit mass and M per unit Iyy against body u, w (u = V cos alpha, w = V sin alpha:
    d/du = cos a d/dV - (sin a / V) d/dalpha, d/dw = sin a d/dV + (cos a / V) d/dalpha);
    X = T - D cos a + L sin a, Z = -D sin a - L cos a (wind -> body, thrust along x_b). Lateral:
    per unit Ix, Iz and m V (Y_v), body axes at the trim alpha, this project's control signs.
    """
    d = dimensional_derivatives(aircraft, trim).values
    ac = aircraft
    m, V, a = ac.mass.mass_kg, trim.condition.speed_mps, trim.alpha_rad
    ca, sa = math.cos(a), math.sin(a)
    qS = trim.condition.dynamic_pressure_Pa * ac.geometry.wing_area_m2
    L0, D0 = qS * trim.CL, qS * trim.CD
    X_V = d["T_V"] - d["D_V"] * ca + d["L_V"] * sa
    X_a = -d["D_alpha"] * ca + D0 * sa + d["L_alpha"] * sa + L0 * ca
    Z_V = -d["D_V"] * sa - d["L_V"] * ca
    Z_a = -d["D_alpha"] * sa - D0 * ca - d["L_alpha"] * ca + L0 * sa
    M_V, M_a = d["M_V"], d["M_alpha"]
    Iy, Ix, Iz = ac.mass.Iyy_kg_m2, ac.mass.Ixx_kg_m2, ac.mass.Izz_kg_m2
    out = {
        "X_u": (X_V * ca - X_a * sa / V) / m, "X_w": (X_V * sa + X_a * ca / V) / m,
        "Z_u": (Z_V * ca - Z_a * sa / V) / m, "Z_w": (Z_V * sa + Z_a * ca / V) / m,
        "M_u": (M_V * ca - M_a * sa / V) / Iy, "M_w": (M_V * sa + M_a * ca / V) / Iy,
        "M_q": d["M_q"] / Iy, "M_wdot": d["M_alphadot"] * ca / V / Iy,
        "X_de": (d["L_de"] * sa - d["D_de"] * ca) / m, "Z_de": -(d["L_de"] * ca + d["D_de"] * sa) / m,
        "M_de": d["M_de"] / Iy, "Y_v": d["Y_beta"] / (m * V), "Y_dr": d["Y_dr"] / (m * V),
    }
    for x in ("beta", "p", "r", "da", "dr"):
        out[f"L_{x}"] = d[f"Lr_{x}"] / Ix
        out[f"N_{x}"] = d[f"N_{x}"] / Iz
    Ixz = ac.mass.Ixz_kg_m2
    D = 1.0 - Ixz**2 / (Ix * Iz)
    for x in ("beta", "p", "r", "da", "dr"):   # CR-2144's primed derivatives (App. A)
        out[f"L'_{x}"] = (out[f"L_{x}"] + Ixz / Ix * out[f"N_{x}"]) / D
        out[f"N'_{x}"] = (out[f"N_{x}"] + Ixz / Iz * out[f"L_{x}"]) / D
    return out


def reference_precision(name: str) -> dict:
    """Half a unit of the printed C_L and C_D of a packaged data file's [reference]."""
    text = (Path(__file__).resolve().parents[2] / "linear" / PACKAGED_AIRCRAFT[name]).read_text()
    ref = tomllib.loads(text, parse_float=str)["reference"]
    return {k: printed_tolerance(ref[k]["value"] if isinstance(ref[k], dict) else ref[k]) for k in ("CL", "CD")}


def derivative_envelope(aircraft, condition, key: str) -> float:
    """sum_x |d D/dx| h_x of one :func:`body_axis_derivatives` entry at the reference state.

    x: every derivative of the data file and the printed reference C_L and C_D (Nelson's X_u,
    X_w, Z_u are written with C_L0 and C_D0; C_D0 = 0.05 is printed to +/-0.005).
    """
    base = body_axis_derivatives(aircraft, reference_state(aircraft, condition))[key]
    moved = [aircraft.with_derivatives({name: aircraft.derivative_value(name) + h})
             for name, h in aircraft.precision.items() if h > 0.0]
    for coefficient, h in reference_precision(aircraft.name).items():
        ref = dataclasses.replace(aircraft.reference, **{coefficient: getattr(aircraft.reference, coefficient) + h})
        moved.append(dataclasses.replace(aircraft, reference=ref))
    return sum(abs(body_axis_derivatives(m, reference_state(m, condition))[key] - base) for m in moved)


def _table(rows) -> str:
    return "\n".join(f"{r[0]:<24} ours {r[1]:+.6g}  published {r[2]:+.6g}  |diff| {abs(r[1] - r[2]):.3g}"
                     f"  allowed {r[3]:.3g}" for r in rows)


# ----------------------------------------------------------------------------------------------
# packaged files and names
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(PACKAGED_AIRCRAFT))
def test_packaged_aircraft_load_by_name(name):
    """``--aircraft NAME`` loads the packaged file: the same data as its path, every number with a source."""
    by_name = load_aircraft(name)
    path = Path(__file__).resolve().parents[2] / "linear" / PACKAGED_AIRCRAFT[name]
    by_path = load_aircraft(path)
    assert by_name.name == name and by_name.source_path == f"{name} (embedded)"
    assert by_name.longitudinal == by_path.longitudinal and by_name.lateral == by_path.lateral
    assert by_name.precision == by_path.precision
    if name != "rq4a":     # the published aircraft: a source on every number, a note where resolved
        text = path.read_text(encoding="utf-8")
        for line in text.splitlines():
            if "{ value =" in line:
                assert 'source = "' in line, line


def test_unknown_aircraft_name_lists_the_packaged_ones(tmp_path):
    with pytest.raises(DataFileError) as exc:
        load_aircraft("f104a")
    assert "f104a" in str(exc.value)
    for name in PACKAGED_AIRCRAFT:
        assert name in str(exc.value)
    assert packaged_aircraft_name(None) == "rq4a"
    assert packaged_aircraft_name("navion.toml") is None        # a path, not a name
    proc = subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", "audit", "--aircraft", "f104a"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "navion, nt33a, b747" in proc.stderr, proc.stderr


def test_a_file_named_like_a_packaged_aircraft_wins(tmp_path, monkeypatch):
    """--aircraft FILE still reads that file, even when its name is a packaged name."""
    text = (Path(__file__).resolve().parents[2] / "linear" / "data" / "navion.toml").read_text()
    (tmp_path / "nt33a").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert load_aircraft("nt33a").name == "navion"


def test_pytest_plugin_takes_a_packaged_name(tmp_path):
    """``rq4_aircraft = navion`` in pytest.ini: no such file beside it, so the packaged Navion."""
    (tmp_path / "pytest.ini").write_text("[pytest]\nrq4_aircraft = navion\nrq4_condition = h500\n")
    (tmp_path / "test_fixtures.py").write_text(
        "def test_it(rq4_aircraft, rq4_condition):\n"
        "    assert rq4_aircraft.name == 'navion' and rq4_condition.name == 'h500'\n")
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("key", sorted(cr2144.DATA_FILES))
def test_cr2144_b747_data_files_are_the_generator_output(key):
    """linear/data/b747*.toml are what tests/cr2144.py writes from the printed tables now
    (regenerate: python tests/cr2144.py --write)."""
    shipped = cr2144.DATA_FILES[key].read_text(encoding="utf-8")
    diff = text_difference(shipped, cr2144.data_file_text(key))   # at golden.GOLDEN_RTOL
    assert diff is None, f"{cr2144.DATA_FILES[key].name} is stale ({diff})"


# ----------------------------------------------------------------------------------------------
# NT-33A: NASA CR-2144 Section II, flight condition 1
# ----------------------------------------------------------------------------------------------
#: Table II-4 (elevator denominator) and II-8 (aileron denominator), as printed (celikgo/galata's
#: transcription); the lateral identification is fixed by App. A's worked example of this very
#: condition, "(s + .0318)(s + 2.20)(s^2 + 2 x .0609 x 1.13 s + 1.13^2)".
CR2144_NT33A_MODES = {("short_period", "wn"): "1.59", ("short_period", "zeta"): "0.622",
                      ("phugoid", "wn"): "0.172", ("phugoid", "zeta"): "0.0948",
                      ("roll", "inv_tau"): "2.20", ("spiral", "inv_tau"): "0.0318",
                      ("dutch_roll", "wn"): "1.13", ("dutch_roll", "zeta"): "0.0609"}


@pytest.fixture(scope="module")
def nt33a():
    ac = load_aircraft("nt33a")
    cond = FlightCondition.named(ac, "sea_level")
    return ac, cond, build_linear_model(ac, cond)


@pytest.mark.parametrize("mode,quantity", list(CR2144_NT33A_MODES))
def test_cr2144_nt33a_fc1_modes(nt33a, mode, quantity):
    """Full-model roots at ISA sea level (trim alpha 2.148 deg) against Tables II-4 / II-8.

    CR-2144 evaluates its model at alpha = 2.20 deg with C_L = 0.813 = W/(qS) (no thrust term),
    0.052 deg above the level trim; the difference is inside the input envelope (the file is
    deliberately not anchored: anchoring moves the phugoid zeta +0.6 %).
    """
    ac, cond, lm = nt33a
    text = CR2144_NT33A_MODES[(mode, quantity)]
    ours = mode_value(getattr(lm.modes, mode).eigenvalue, quantity)
    allowed = printed_tolerance(text) + input_envelope(ac, cond, lm, mode, quantity)
    assert abs(ours - float(text)) <= allowed, _table([(f"{mode} {quantity}", ours, float(text), allowed)])


#: Tables II-3 (body axes, ft, s) and II-7 (body axes, primed, US rudder), as printed.
CR2144_NT33A_DIMENSIONAL = {
    "X_u": "-0.0391", "Z_u": "-0.248", "M_u": "0.000318", "X_w": "0.0815", "Z_w": "-0.936",
    "M_w": "-0.00827", "M_wdot": "-0.00152", "M_q": "-0.694", "X_de": "0.516", "Z_de": "-13.4",
    "M_de": "-4.19", "Y_v": "-0.125", "L'_beta": "-5.49", "N'_beta": "0.667", "L'_p": "-2.03",
    "N'_p": "-0.116", "L'_r": "0.641", "N'_r": "-0.207", "L'_da": "6.01", "N'_da": "0.0286",
    "Y_dr": "0.0295", "L'_dr": "-0.0125", "N'_dr": "-1.24"}
#: Unit of each printed value in SI: ft -> m where a length is in the numerator or denominator.
_FT_UNITS = {"M_u": 1 / M_PER_FT, "M_w": 1 / M_PER_FT, "M_wdot": 1 / M_PER_FT, "X_de": M_PER_FT,
             "Z_de": M_PER_FT}
#: The US rudder of the tables against this project's (the loader flipped the file's printed signs).
_US_RUDDER = {"Y_dr", "L'_dr", "N'_dr"}


@pytest.mark.parametrize("key", list(CR2144_NT33A_DIMENSIONAL))
def test_cr2144_nt33a_fc1_dimensional_derivatives(key):
    """Our force model's body-axis dimensional derivatives at CR-2144's own point against Tables II-3/II-7.

    The point is CR-2144's: alpha = 2.20 deg, zero elevator, C_L = 0.813, at its density
    rho = 2 Q/V^2 (Q = 61.7 psf, 0.13 % below ISA sea level's 61.78). Table II-7 checks what
    the loader did to the printed stability-axis data: the rotation to body axes by alpha_ref,
    the US rudder sign and Ixz = +integral(x z dm) (primed L' = (L + (Ixz/Ix) N)/D).
    """
    ac = load_aircraft("nt33a")
    rho = 2 * 61.7 / 228.0**2 * SLUGFT3_KGM3
    cond = FlightCondition.from_isa(0.0, ac.reference.speed_kt, density_kg_m3=rho)
    ours = body_axis_derivatives(ac, reference_state(ac, cond))[key] / _FT_UNITS.get(key, 1.0)
    env = derivative_envelope(ac, cond, key) / _FT_UNITS.get(key, 1.0)
    if key in _US_RUDDER:
        ours = -ours
    text = CR2144_NT33A_DIMENSIONAL[key]
    allowed = printed_tolerance(text) + env
    assert abs(ours - float(text)) <= allowed, _table([(key, ours, float(text), allowed)])


# ----------------------------------------------------------------------------------------------
# Boeing 747: NASA CR-2144 Section IX, FC9 and FC3
# ----------------------------------------------------------------------------------------------
_CR2144_747_MODES = {"phugoid_wn": ("phugoid", "wn"), "phugoid_zeta": ("phugoid", "zeta"),
                     "short_period_wn": ("short_period", "wn"), "short_period_zeta": ("short_period", "zeta"),
                     "spiral_inv_tau": ("spiral", "inv_tau"), "roll_inv_tau": ("roll", "inv_tau"),
                     "dutch_roll_wn": ("dutch_roll", "wn"), "dutch_roll_zeta": ("dutch_roll", "zeta")}


@pytest.fixture(scope="module", params=["fc9", "fc3"])
def b747(request):
    ac = load_aircraft(cr2144.NAMES[request.param])
    cond = FlightCondition.named(ac, "cr2144_density")
    return request.param, ac, cond, build_linear_model(ac, cond)


@pytest.mark.parametrize("published", list(_CR2144_747_MODES))
def test_cr2144_b747_modes(b747, published):
    """Full-model roots at CR-2144's density against Tables IX-5 (elevator) and IX-9 (aileron).

    # SOURCE: CR-2144's q-bar (177 psf at 774 ft/s, FC9) implies rho = 0.30454 kg/m^3, 0.62 %
    above ISA at 40,000 ft (more than q-bar's rounding, 0.28 %); its derivatives are reproduced
    only there ([conditions.cr2144_density], the anchor: trim at alpha0 with zero elevator). At
    ISA 40,000 ft the short-period wn is 0.59 % low and the roll 1/T 0.69 % low, outside the
    envelope. The envelope here comes from the 747 file's precisions: the half-units of the printed
    dimensional derivatives propagated through the conversion (tests/cr2144.py).
    """
    key, ac, cond, lm = b747
    mode, quantity = _CR2144_747_MODES[published]
    text = cr2144.printed(key).text[published]
    ours = mode_value(getattr(lm.modes, mode).eigenvalue, quantity)
    allowed = printed_tolerance(text) + input_envelope(ac, cond, lm, mode, quantity)
    assert abs(ours - float(text)) <= allowed, _table([(f"{key} {mode} {quantity}", ours, float(text), allowed)])


def test_cr2144_b747_lateral_matrices(b747):
    """The lateral model (beta, p, r, phi; aileron, rudder) is CR-2144's primed Table IX-8 model.

    CR-2144's form (App. A): beta' = Y_v beta + (W0/U0... ) -- at the reference, in body axes,
    beta' = Y_v beta + sin(a0) p - cos(a0) r + g cos(theta0)/V phi + Y*_dr dr, p' = L'_beta beta +
    L'_p p + L'_r r + L'_da da + L'_dr dr, r' likewise with N'. Entries agree to the 6 significant
    digits the file is written with (2e-5 relative); the rudder column with CR-2144's sign
    flipped (trailing edge left positive there, nose right here).
    """
    key, ac, cond, lm = b747
    d = cr2144.printed(key).values()
    lat = lm.lateral
    names = list(lat.state_labels)
    A = np.asarray(lat.A)
    B = np.asarray(lat.B)
    i = {n: names.index(n) for n in ("beta", "p", "r")}
    j = {n: list(lat.input_labels).index(n) for n in ("aileron", "rudder")}
    expected = {("p", "beta"): d["L_beta"], ("p", "p"): d["L_p"], ("p", "r"): d["L_r"],
                ("r", "beta"): d["N_beta"], ("r", "p"): d["N_p"], ("r", "r"): d["N_r"],
                ("beta", "beta"): d["Y_v"]}
    for (row, col), value in expected.items():
        assert A[i[row], i[col]] == pytest.approx(value, rel=2e-5), (row, col)
    controls = {("p", "aileron"): d["L_da"], ("r", "aileron"): d["N_da"], ("p", "rudder"): -d["L_dr"],
                ("r", "rudder"): -d["N_dr"], ("beta", "rudder"): -d["Y_dr"]}
    for (row, col), value in controls.items():
        assert B[i[row], j[col]] == pytest.approx(value, rel=2e-5), (row, col)


# ----------------------------------------------------------------------------------------------
# Navion: Nelson (1998) App. B; FlightGear's LaRCsim navion_aero.c
# ----------------------------------------------------------------------------------------------
#: FlightGear src/FDM/LaRCsim/navion_aero.c (Bruce Jackson, from Stanford AA271 notes): the
#: Navion's dimensional derivatives at 176 ft/s, sea level (ft, s, rad; aileron "+ left TE down",
#: i.e. positive rolls right wing down; rudder "+ trailing edge left").
LARCSIM_NAVION = {"X_u": "-0.0451", "X_w": "0.03607", "Z_u": "-0.3697", "Z_w": "-2.0244", "Z_de": "-28.17",
                  "M_w": "-0.05", "M_q": "-2.0767", "M_de": "-11.1892", "Y_v": "-0.2543",
                  "L_beta": "-15.982", "L_p": "-8.402", "L_r": "2.193", "L_da": "28.984", "L_dr": "2.548",
                  "N_beta": "4.495", "N_p": "-0.3498", "N_r": "-0.7605", "N_da": "-0.2218", "N_dr": "-4.597"}
#: LaRCsim's rudder is trailing edge left positive (nose left): our nose-right derivatives flipped.
_LARCSIM_RUDDER = {"L_dr", "N_dr"}
#: SOURCE disagreements between App. B's dimensionless values and LaRCsim's dimensional ones:
#: derivative -> (the file's derivative, the value LaRCsim's number implies).
LARCSIM_DISAGREES = {
    "M_de": ("derivatives.longitudinal.Cm_de", -0.8694),   # App. B -0.923: 6 % stronger
    "L_dr": ("derivatives.lateral.Cl_dr", -0.01179),       # App. B 0.107 (US sign) = C_lr: ERRATA?
    "N_beta": ("derivatives.lateral.Cn_beta", 0.07012),    # App. B 0.071: 1.8 half-units lower
}


#: Nelson's constants (woodentoken/lpv_273b Nelson_example.m): rho = 0.002378 slug/ft^3 and
#: m = W/(32.2 ft/s^2), 0.05 % and 0.08 % off ISA's 0.0023769 and W/g0; Y_v (0.13 % off with
#: ISA and g0) needs them.
NELSON_RHO_SLUGFT3 = 0.002378
NELSON_G_FPS2 = 32.2


def nelson_constants(ac):
    """(aircraft with m = W/32.2 ft/s^2, sea-level condition with rho = 0.002378 slug/ft^3)."""
    mass = dataclasses.replace(ac.mass, mass_kg=ac.mass.mass_kg * cr2144.G_FPS2 / NELSON_G_FPS2)
    cond = FlightCondition.from_isa(0.0, ac.reference.speed_kt, density_kg_m3=NELSON_RHO_SLUGFT3 * SLUGFT3_KGM3)
    return dataclasses.replace(ac, mass=mass), cond


def _larcsim_ours(ac, key: str) -> float:
    ac, cond = nelson_constants(ac)
    value = body_axis_derivatives(ac, reference_state(ac, cond))[key]
    value /= _FT_UNITS.get(key, 1.0)
    return -value if key in _LARCSIM_RUDDER else value


@pytest.mark.parametrize("key", [k for k in LARCSIM_NAVION if k not in LARCSIM_DISAGREES])
def test_larcsim_navion_dimensional_derivatives(key):
    """The primary published Navion reference: FlightGear's LaRCsim navion_aero.c, derivative by derivative.

    Our force model is evaluated at Nelson's reference state (alpha = 0, zero elevator, C_L0 = 0.41,
    thrust = drag) with his constants (rho = 0.002378 slug/ft^3, m = W/32.2: :func:`nelson_constants`):
    Nelson's X_w = -(C_Dalpha - C_L0) qS/(m u0) and Z_u = -2 C_L0 qS/(m u0) use the
    printed C_L0 (the level trim at ISA has C_L = 0.406 and X_w 10 % smaller). The tolerance is
    LaRCsim's printed half-unit plus the envelope of App. B's printed digits. Three derivatives
    disagree beyond it; test_larcsim_navion_source_disagreements states them.
    """
    ac = load_aircraft("navion")
    ours = _larcsim_ours(ac, key)
    text = LARCSIM_NAVION[key]
    env = derivative_envelope(*nelson_constants(ac), key) / _FT_UNITS.get(key, 1.0)
    allowed = printed_tolerance(text) + env
    assert abs(ours - float(text)) <= allowed, _table([(key, ours, float(text), allowed)])


@pytest.mark.parametrize("key", list(LARCSIM_DISAGREES))
def test_larcsim_navion_source_disagreements(key):
    """# SOURCE: three LaRCsim numbers do not follow from App. B's printed dimensionless values.

    M_de = -11.1892 1/s^2 is C_mde = -0.869, not -0.923 (all three App. B transcriptions print
    -0.923); L_dr = 2.548 1/s^2 is |C_ldr| = 0.0118, not 0.107 (# ERRATA, suspected: App. B's
    0.107 equals its C_lr; it enters no mode); N_beta = 4.495 1/s^2 is C_nbeta = 0.0701, not 0.071
    (Nelson's lateral roots follow it: test_nelson_navion_lateral_roots). Each disagrees beyond
    the printed precision with the file's value, and agrees within it once that one
    dimensionless value is replaced by the one LaRCsim implies.
    """
    ac = load_aircraft("navion")
    text = LARCSIM_NAVION[key]
    name, implied = LARCSIM_DISAGREES[key]
    allowed = printed_tolerance(text) + derivative_envelope(*nelson_constants(ac), key) / _FT_UNITS.get(key, 1.0)
    assert abs(_larcsim_ours(ac, key) - float(text)) > allowed
    replaced = ac.with_derivatives({name: implied})
    allowed = (printed_tolerance(text)
               + derivative_envelope(*nelson_constants(replaced), key) / _FT_UNITS.get(key, 1.0))
    assert abs(_larcsim_ours(replaced, key) - float(text)) <= allowed


#: Nelson's Navion roots, as recalled (UNVERIFIED: no copy of the book or of a public
#: transcription of its root tables was found; see the test docstrings).
NELSON_NAVION_ROOTS = {("short_period", "re"): "-2.51", ("short_period", "im"): "2.59",
                       ("phugoid", "re"): "-0.017", ("phugoid", "im"): "0.213",
                       ("roll", "re"): "-8.435", ("spiral", "re"): "-0.0088",
                       ("dutch_roll", "re"): "-0.487", ("dutch_roll", "im"): "2.335"}


def _nelson_form(ac, changes=None):
    """Nelson's matrices: our model at his reference state (see :func:`reference_state`)."""
    ac = ac.with_derivatives(changes) if changes else ac
    cond = FlightCondition.from_isa(0.0, ac.reference.speed_kt)
    return ac, cond, build_linear_model(ac, cond, trim=reference_state(ac, cond))


def _check_roots(ac, cond, lm, keys):
    rows = []
    for mode, quantity in keys:
        text = NELSON_NAVION_ROOTS[(mode, quantity)]
        ours = mode_value(getattr(lm.modes, mode).eigenvalue, quantity)
        allowed = printed_tolerance(text) + input_envelope(ac, cond, lm, mode, quantity)
        rows.append((f"{mode} {quantity}", ours, float(text), allowed))
    bad = [r for r in rows if abs(r[1] - r[2]) > r[3]]
    return rows, bad


def test_nelson_navion_short_period():
    """Nelson's short period, -2.51 +/- 2.59i, from his matrix form: Z_q = Z_wdot = 0.

    UNVERIFIED SOURCE: the roots are a recollection of Nelson's worked example; no copy of the book
    was at hand and no public transcription of the roots was found (the dimensional cross-check
    above, against LaRCsim, is the verifiable one). They are corroborated: Nelson's longitudinal
    matrix (his eq. 4.51 form) drops Z_q, and our model with C_Lq = 0 at his reference state
    gives -2.5085 +/- 2.5914i, the recalled roots to their digits. The full model keeps
    C_Lq = 3.8 and trims level at ISA: -2.4960 +/- 2.5564i (Im 1.3 % lower): that difference is
    Z_q alone (the trimmed full model with C_Lq = 0 matches too).
    """
    ac = load_aircraft("navion")
    keys = [("short_period", "re"), ("short_period", "im")]
    rows, bad = _check_roots(*_nelson_form(ac, {"CL_q": 0.0}), keys)
    assert not bad, _table(rows)
    cond = FlightCondition.named(ac, "sea_level")
    no_zq = ac.with_derivatives({"CL_q": 0.0})
    rows, bad = _check_roots(no_zq, cond, build_linear_model(no_zq, cond), keys)
    assert not bad, _table(rows)
    full = build_linear_model(ac, cond).modes.short_period.eigenvalue
    assert full.real == pytest.approx(-2.4960, abs=5e-5) and full.imag == pytest.approx(2.5564, abs=5e-5)
    rows, bad = _check_roots(ac, cond, build_linear_model(ac, cond), keys)
    assert [r[0] for r in bad] == ["short_period re", "short_period im"]     # Z_q, stated


def test_nelson_navion_phugoid():
    """Nelson's phugoid, -0.017 +/- 0.213i (UNVERIFIED recollection, see the short-period test).

    Nelson's matrix form (Z_q = 0, at his reference state with C_L0 = 0.41) gives
    -0.01705 +/- 0.21289i. The full model (C_Lq = 3.8, level trim at ISA: C_L 0.406,
    alpha -0.054 deg) gives -0.01673 +/- 0.21389i: Im 0.42 % higher, beyond the printed 0.213's
    half-unit; both the dropped Z_q and the rounded C_L0 move it.
    """
    ac = load_aircraft("navion")
    keys = [("phugoid", "re"), ("phugoid", "im")]
    rows, bad = _check_roots(*_nelson_form(ac, {"CL_q": 0.0}), keys)
    assert not bad, _table(rows)
    cond = FlightCondition.named(ac, "sea_level")
    full = build_linear_model(ac, cond).modes.phugoid.eigenvalue
    assert full.real == pytest.approx(-0.016730, abs=5e-7) and full.imag == pytest.approx(0.213892, abs=5e-7)


def test_nelson_navion_lateral_roots():
    """Nelson's lateral roots: roll -8.435, spiral -0.0088, Dutch roll -0.487 +/- 2.335i (UNVERIFIED).

    # SOURCE: they follow Nelson's dimensional N_beta = 4.495 1/s^2 (= LaRCsim's), i.e.
    C_nbeta = 0.0701, not App. B's printed 0.071: with 0.0701 every root is within its printed
    digits plus the envelope, in Nelson's form and in the full trimmed model. With the file's
    0.071 the Dutch-roll Im comes out 2.3467 (0.50 % high, 1.2 x the allowance).
    """
    ac = load_aircraft("navion")
    keys = [("roll", "re"), ("spiral", "re"), ("dutch_roll", "re"), ("dutch_roll", "im")]
    implied = {"Cn_beta": LARCSIM_DISAGREES["N_beta"][1]}
    rows, bad = _check_roots(*_nelson_form(ac, implied), keys)
    assert not bad, _table(rows)
    cond = FlightCondition.named(ac, "sea_level")
    moved = ac.with_derivatives(implied)
    rows, bad = _check_roots(moved, cond, build_linear_model(moved, cond), keys)
    assert not bad, _table(rows)
    rows, bad = _check_roots(ac, cond, build_linear_model(ac, cond), keys)
    assert [r[0] for r in bad] == ["dutch_roll im"], _table(rows)


# ----------------------------------------------------------------------------------------------
# JSBSim: every published aircraft writes, loads cleanly, trims and linearizes at its conditions
# ----------------------------------------------------------------------------------------------
#: (aircraft, condition): the published conditions, and the low ones that must trim.
PUBLISHED_CONDITIONS = [("navion", "sea_level"), ("navion", "h500"), ("nt33a", "sea_level"),
                        ("b747", "cr2144_density"), ("b747", "fc9"), ("b747_fc3", "cr2144_density")]
#: Mode agreement between JSBSim's linearization and the analytic model at the same state, once
#: FGTrim's residual normal acceleration is accounted for (see the test) [-].
JSBSIM_MODE_RTOL = 3e-6


def _residual_corrected_modes(lm, trim):
    """The analytic modes with FGTrim's residual in d(alpha')/dV.

    FGTrim stops at |w'| < 1e-3 ft/s^2, so the trimmed state has a residual normal acceleration
    a_n = -u' sin(alpha) + w' cos(alpha). JSBSim's Jacobian there contains its part of
    alpha' = a_n/V + ..., d(alpha')/dV = -a_n/V^2, which the analytic model (linearized about the
    equilibrium it assumes) omits. For the slow Navion at sea level (a_n = -2.6e-4 m/s^2) that term
    is 1.3e-5 of d(alpha')/dV and moves the phugoid zeta by 9.6e-6.
    """
    a, V = trim.alpha_rad, trim.speed_mps
    a_n = -trim.udot_mps2 * math.sin(a) + trim.wdot_mps2 * math.cos(a)
    lon = lm.longitudinal
    names = list(lon.state_labels)
    A = np.array(lon.A, dtype=float)
    A[names.index("alpha"), names.index("V")] -= a_n / V**2
    corrected = ct.ss(A, lon.B, lon.C, lon.D, states=names, inputs=list(lon.input_labels),
                      outputs=list(lon.output_labels))
    return identify_modes(corrected, lm.lateral), a_n


@pytest.mark.jsbsim
@pytest.mark.parametrize("name,condition", PUBLISHED_CONDITIONS)
def test_jsbsim_flies_the_published_aircraft(name, condition, tmp_path):
    """Write, load with no warning, trim free of the ground, linearize: modes agree with the analytic model.

    The check of ``rq4-verify linearize`` (every mode within ``[linearization] mode_rtol``) in the
    file's default frame, and every mode within 3e-6 relative once FGTrim's residual is accounted
    for (:func:`_residual_corrected_modes`; without it the largest is the Navion's sea-level phugoid
    zeta, 9.6e-6).
    """
    from rq4verify.compare.linearization import compare_modes, compare_with_jsbsim
    from rq4verify.nonlinear.fdm import LogRecorder, load_model
    from rq4verify.nonlinear.linearize import central_difference
    from rq4verify.nonlinear.trim import trim_fdm

    ac = load_aircraft(name)
    cond = FlightCondition.named(ac, condition)
    model = load_model(ac, tmp_path, debug_level=1)
    rec = LogRecorder()
    rec.records = model.log
    assert len(model.log) > 20 and rec.warnings() == []
    trim = trim_fdm(model, cond)
    fdm = model.fdm
    assert not any(fdm[f"gear/unit[{i}]/WOW"] for i in range(int(fdm["gear/num-units"])))
    assert all(fdm[f"gear/unit[{i}]/compression-ft"] == 0.0 for i in range(int(fdm["gear/num-units"])))
    cmp = compare_with_jsbsim(ac, cond, central_difference(model, trim))
    from rq4verify.compare.verdicts.modes import mode_checks
    from rq4verify.compare.verdicts.tolerances import default_tolerances
    checks = mode_checks(cmp.analytic_modes, cmp.jsbsim_modes, default_tolerances())
    assert all(k.passed for k in checks), [k for k in checks if not k.passed]
    c = FlightCondition.from_isa(cond.altitude_m, cond.speed_kt, density_kg_m3=trim.density_kg_m3,
                                 gravity_mps2=trim.gravity_mps2)
    at = trim_point_at(ac, c, trim.alpha_rad, trim.theta_rad, trim.elevator_rad, trim.thrust_N)
    corrected, a_n = _residual_corrected_modes(build_linear_model(ac, c, trim=at), trim)
    diffs = compare_modes(corrected, cmp.jsbsim_modes)
    worst = max(diffs, key=lambda d: abs(d.rel_diff))
    assert all(abs(d.rel_diff) <= JSBSIM_MODE_RTOL for d in diffs), (
        f"residual a_n = {a_n:.3g} m/s^2; worst {worst.mode} {worst.quantity} {worst.rel_diff:.3g}")
