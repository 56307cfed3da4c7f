"""``rq4-verify export``: every format re-imported by an independent reader reproduces the models.

The JSON is read with ``json``, the .mat with ``scipy.io.loadmat`` (as MATLAB
would see it: structs, cell arrays of char), the .py module is imported in a
fresh interpreter; each rebuilds its matrices, which must be the exported ones
bit for bit, and their eigenvalues the modes of the analytic model. The mode
approximations are checked against independent computations (generalized
eigenvalue problems of the full model with the neglected derivatives set to
zero, the closed forms of the textbooks).
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import control as ct
import numpy as np
import pytest
import scipy.linalg
from scipy.io import loadmat

from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.linear.approximations import mode_approximations
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, dimensional_derivatives, longitudinal_statespace
from rq4verify.linear.modes import identify_modes
from rq4verify.vocabulary import unit_of

CONDITIONS = ("mission", "seed")
MODEL_NAMES = ("longitudinal", "longitudinal_altitude", "lateral")


@pytest.fixture(scope="module")
def models(rq4a):
    """The analytic models each export must reproduce, per condition."""
    out = {}
    for name in CONDITIONS:
        lm = build_linear_model(rq4a, FlightCondition.named(rq4a, name))
        # the exported longitudinal models carry the throttle input (issue 26)
        out[name] = {"longitudinal": longitudinal_statespace(rq4a, lm.trim, throttle=True),
                     "lateral": lm.lateral,
                     "longitudinal_altitude": longitudinal_statespace(rq4a, lm.trim, True, throttle=True),
                     "model": lm}
    return out


def _export(tmp_path, condition, suffix, *extra):
    out = tmp_path / f"rq4a_{condition}.{suffix}"
    assert main(["export", "--condition", condition, "--out", str(out), *extra]) == 0
    assert out.is_file()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []   # no temp file left
    return out


def _assert_same_system(sys_rebuilt: ct.StateSpace, sys_ref: ct.StateSpace, units=None):
    for m in "ABCD":
        np.testing.assert_array_equal(np.asarray(getattr(sys_rebuilt, m)), np.asarray(getattr(sys_ref, m)),
                                      err_msg=f"{m} differs")
    # the file's names are the live model's: one name per quantity, the unit in it (u_mps, alpha_rad, ...)
    assert list(sys_rebuilt.state_labels) == list(sys_ref.state_labels)
    assert list(sys_rebuilt.input_labels) == list(sys_ref.input_labels)
    assert list(sys_rebuilt.output_labels) == list(sys_ref.output_labels)
    assert list(sys_ref.state_labels)[:2] in (["u_mps", "alpha_rad"], ["beta_rad", "p_rad_s"])


def _assert_modes(lon, lat, ref_model):
    """Modes of the rebuilt (lon, lat) equal the analytic model's (eigenvalues to 1e-12 relative)."""
    got = identify_modes(lon, lat)
    for name, mode in ref_model.modes.items():
        other = getattr(got, name)
        assert abs(other.eigenvalue - mode.eigenvalue) <= 1e-12 * abs(mode.eigenvalue), name


UNITS = {"u_mps": "m/s", "alpha_rad": "rad", "theta_rad": "rad", "q_rad_s": "rad/s", "h_m": "m",
         "beta_rad": "rad", "p_rad_s": "rad/s", "r_rad_s": "rad/s", "phi_rad": "rad", "psi_rad": "rad",
         "elevator_rad": "rad", "aileron_rad": "rad", "rudder_rad": "rad", "throttle": "-"}


@pytest.mark.parametrize("condition", CONDITIONS)
def test_json_round_trip(tmp_path, models, condition):
    path = _export(tmp_path, condition, "json")
    d = json.loads(path.read_text(encoding="utf-8"))
    assert d["schema"] == 1 and d["aircraft"] == "rq4a"
    assert d["condition"]["altitude_m"] == models[condition]["model"].condition.altitude_m
    assert d["trim"]["alpha_rad"] == models[condition]["model"].trim.alpha_rad
    rebuilt = {}
    for name in MODEL_NAMES:
        m = d["models"][name]
        for kind in ("state", "input", "output"):
            assert [UNITS[s] for s in m[f"{kind}s"]] == m[f"{kind}_units"]
            assert [unit_of(s) for s in m[f"{kind}s"]] == m[f"{kind}_units"]     # the unit in the name
        rebuilt[name] = ct.ss(np.array(m["A"]), np.array(m["B"]), np.array(m["C"]), np.array(m["D"]),
                              states=m["states"], inputs=m["inputs"], outputs=m["outputs"])
        _assert_same_system(rebuilt[name], models[condition][name])
    _assert_modes(rebuilt["longitudinal"], rebuilt["lateral"], models[condition]["model"])
    # the file's own modes are the model's, complex numbers as [re, im]
    sp = d["models"]["longitudinal"]["modes"]["short_period"]
    lam = models[condition]["model"].modes.short_period.eigenvalue
    assert sp["eigenvalue"] == [lam.real, lam.imag]
    # altitude-coupled model: the height mode, a real root
    assert d["models"]["longitudinal_altitude"]["modes"]["height"]["zeta"] is None
    assert {a["name"] for a in d["approximations"]} == {a.name for a in
                                                         mode_approximations(models[condition]["model"])}


def _matlab_names(obj, path="S"):
    """Every struct field name under ``obj`` (a loadmat struct array), with its path."""
    out = []
    if isinstance(obj, np.ndarray) and obj.dtype.names:
        for f in obj.dtype.names:
            out.append((path, f))
            out += _matlab_names(obj[0, 0][f], f"{path}.{f}")
    return out


@pytest.mark.parametrize("condition", CONDITIONS)
def test_mat_round_trip_through_loadmat(tmp_path, models, condition):
    path = _export(tmp_path, condition, "mat")
    raw = loadmat(path)                  # as MATLAB sees it: 1x1 struct arrays, cells as object arrays
    names = [("S", k) for k in raw if not k.startswith("__")]
    for k in raw:
        if not k.startswith("__"):
            names += _matlab_names(raw[k], k)
    bad = [f"{p}.{f}" for p, f in names if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,30}", f)]
    assert not bad, f"not MATLAB identifiers of <= 31 characters: {bad}"
    for name in MODEL_NAMES:
        s = raw[name][0, 0]
        cell = s["StateName"]
        assert cell.dtype == object and cell.shape == (len(models[condition][name].state_labels), 1)
        names = list(models[condition][name].state_labels)
        assert [c[0] for c in cell[:, 0]] == names  # char arrays
        assert [c[0] for c in s["StateUnit"][:, 0]] == [UNITS[x] for x in names]
    S = loadmat(path, simplify_cells=True)
    rebuilt = {}
    for name in MODEL_NAMES:
        m = S[name]
        A, B, C, D = (np.atleast_2d(m[k]) for k in "ABCD")
        B = B.reshape(A.shape[0], -1)
        D = D.reshape(C.shape[0], -1)
        as_list = lambda v: [v] if isinstance(v, str) else list(v)   # noqa: E731 (1-element cells)
        rebuilt[name] = ct.ss(A, B, C, D, states=as_list(m["StateName"]), inputs=as_list(m["InputName"]),
                              outputs=as_list(m["OutputName"]))
        _assert_same_system(rebuilt[name], models[condition][name])
    _assert_modes(rebuilt["longitudinal"], rebuilt["lateral"], models[condition]["model"])
    ref = models[condition]["model"]
    assert S["longitudinal"]["modes"]["short_period"]["eigenvalue"] == ref.modes.short_period.eigenvalue
    assert math.isnan(S["longitudinal"]["modes"]["short_period"]["time_to_double_s"])   # None -> NaN
    assert S["trim"]["elevator_rad"] == ref.trim.elevator_rad
    assert S["condition"]["speed_mps"] == ref.condition.speed_mps
    ap = S["approximations"]["short_period_2state"]
    assert list(ap["states"]) == ["alpha_rad", "q_rad_s"] and ap["A"].shape == (2, 2)
    assert ap["full"]["eigenvalue"] == ref.modes.short_period.eigenvalue


_IMPORT = r"""
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("exported", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
out = {}
for name in ("longitudinal", "longitudinal_altitude", "lateral"):
    s = getattr(m, name)()
    out[name] = {"A": s.A.tolist(), "B": s.B.tolist(), "C": s.C.tolist(), "D": s.D.tolist(),
                 "states": list(s.state_labels), "inputs": list(s.input_labels),
                 "outputs": list(s.output_labels), "type": type(s).__name__}
out["trim_alpha_rad"] = m.TRIM["alpha_rad"]
out["sp"] = [m.MODES["longitudinal"]["short_period"]["eigenvalue"][0],
             m.MODES["longitudinal"]["short_period"]["eigenvalue"][1]]
out["approximations"] = sorted(m.APPROXIMATIONS)
print(json.dumps(out))
"""


@pytest.mark.parametrize("condition", CONDITIONS)
def test_py_module_rebuilds_statespace_in_a_fresh_interpreter(tmp_path, models, condition):
    path = _export(tmp_path, condition, "py")
    proc = subprocess.run([sys.executable, "-c", _IMPORT, str(path)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    rebuilt = {}
    for name in MODEL_NAMES:
        m = d[name]
        assert m["type"] == "StateSpace"
        rebuilt[name] = ct.ss(np.array(m["A"]), np.array(m["B"]), np.array(m["C"]), np.array(m["D"]),
                              states=m["states"], inputs=m["inputs"], outputs=m["outputs"])
        _assert_same_system(rebuilt[name], models[condition][name])
    _assert_modes(rebuilt["longitudinal"], rebuilt["lateral"], models[condition]["model"])
    ref = models[condition]["model"]
    assert d["trim_alpha_rad"] == ref.trim.alpha_rad
    lam = ref.modes.short_period.eigenvalue
    assert d["sp"] == [lam.real, lam.imag]
    assert d["approximations"] == sorted(a.name for a in mode_approximations(ref))


def test_format_errors_exit_2_and_write_nothing(tmp_path, capsys):
    for argv, said in ((["--out", str(tmp_path / "m.txt")], "cannot tell the format"),
                       (["--format", "json", "--out", str(tmp_path / "m.mat")], "contradicts"),
                       (["--format", "json", "--out", str(tmp_path)], "is a directory"),
                       (["--altitude-m", "15000", "--speed-kt", "200", "--out", str(tmp_path / "m.json")],
                        "no level trim")):
        assert main(["export", *argv]) == EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert said in err and err.count("\n") == 1, err
    assert list(tmp_path.iterdir()) == []


def test_format_flag_overrides_an_unknown_suffix(tmp_path, models):
    out = tmp_path / "model.txt"
    assert main(["export", "--condition", "seed", "--format", "json", "--out", str(out)]) == 0
    d = json.loads(out.read_text(encoding="utf-8"))
    np.testing.assert_array_equal(np.array(d["models"]["lateral"]["A"]), models["seed"]["lateral"].A)


# --- the approximations against independent computations ----------------------------
def _finite_generalized_eigs(A, E):
    w = scipy.linalg.eig(A, E, right=False)
    return sorted((complex(x) for x in w if np.isfinite(x)), key=lambda z: (round(z.imag, 9), z.real))


def _approx(model):
    return {a.name: a for a in mode_approximations(model)}


def _sorted(eigs):
    return sorted((complex(x) for x in eigs), key=lambda z: (round(z.imag, 9), z.real))


@pytest.mark.parametrize("condition", CONDITIONS)
def test_approximations_match_their_defining_equations(models, condition):
    """Each reduction recomputed as a descriptor system E x' = A x (E singular where a derivative
    is neglected, the row replaced where a textbook replaces it): same finite eigenvalues."""
    lm = models[condition]["model"]
    ap = _approx(lm)
    lon = models[condition]["longitudinal"]
    A = np.asarray(lon.A)                       # (V, alpha, theta, q)
    # quasi-static phugoid: alpha' = q' = 0
    E = np.diag([1.0, 0.0, 1.0, 0.0])
    np.testing.assert_allclose(_sorted(ap["phugoid_2state_quasistatic"].eigenvalues),
                               _finite_generalized_eigs(A, E), rtol=1e-9)
    # classical phugoid: alpha = 0 (its column removed) and alpha' = 0; pitching moment row dropped
    # unknowns (V, theta, q); equations V', 0 = alpha row, theta' = q
    A3 = A[np.ix_([0, 1, 2], [0, 2, 3])]
    E3 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    np.testing.assert_allclose(_sorted(ap["phugoid_2state"].eigenvalues),
                               _finite_generalized_eigs(A3, E3), rtol=1e-9)
    # lateral (beta, p, r, phi): spiral with beta' = p' = r' = 0
    lat = np.asarray(models[condition]["lateral"].A)[:4, :4]
    np.testing.assert_allclose(_sorted(ap["spiral_1state"].eigenvalues),
                               _finite_generalized_eigs(lat, np.diag([0.0, 0.0, 0.0, 1.0])), rtol=1e-9)
    # McRuer: the beta row becomes 0 = sin(a0) p - cos(a0) r + (g cos(th0)/V) phi
    t = lm.trim
    c = t.condition
    Am = lat.copy()
    Am[0] = [0.0, math.sin(t.alpha_rad), -math.cos(t.alpha_rad),
             c.gravity_mps2 * math.cos(t.theta_rad) / c.speed_mps]
    np.testing.assert_allclose(_sorted(ap["roll_2state_mcruer"].eigenvalues),
                               _finite_generalized_eigs(Am, np.diag([0.0, 1.0, 1.0, 1.0])), rtol=1e-9)
    # roll: lambda_R = L'_p = (Iz L_p + Ixz N_p) / (Ix Iz - Ixz^2) (Etkin & Reid 1996, eq. (6.8,8))
    dd = dimensional_derivatives(lm.aircraft, t).values
    mp = lm.aircraft.mass
    Lp_primed = ((mp.Izz_kg_m2 * dd["Lr_p"] + mp.Ixz_kg_m2 * dd["N_p"])
                 / (mp.Ixx_kg_m2 * mp.Izz_kg_m2 - mp.Ixz_kg_m2 ** 2))
    assert ap["roll_1state"].approximate.eigenvalue.real == pytest.approx(Lp_primed, rel=1e-12)
    # Lanchester: omega = sqrt(2) g / V, i.e. the period pi sqrt(2) V / g (Etkin & Reid eq. (6.3,5))
    lan = ap["phugoid_lanchester"].approximate
    assert lan.wn_rad_s == pytest.approx(math.sqrt(2.0) * c.gravity_mps2 / c.speed_mps, rel=1e-14)
    assert lan.zeta == pytest.approx(t.CD / (math.sqrt(2.0) * t.CL), rel=1e-14)
    # the truncations: eigenvalues of the kept rows and columns
    for name, idx, full in (("short_period_2state", [1, 3], A), ("dutch_roll_2state", [0, 2], lat),
                            ("dutch_roll_3state", [0, 1, 2], lat)):
        np.testing.assert_allclose(_sorted(ap[name].eigenvalues),
                                   _sorted(np.linalg.eigvals(full[np.ix_(idx, idx)])), rtol=1e-12)


@pytest.mark.parametrize("condition", CONDITIONS)
def test_approximation_errors(models, condition):
    """The errors against the full model are what the theory says they should be."""
    lm = models[condition]["model"]
    ap = _approx(lm)
    m = lm.modes
    # short period: the speed coupling it drops moves the roots by O((omega_ph/omega_sp)^2)
    sep = (m.phugoid.wn_rad_s / m.short_period.wn_rad_s) ** 2
    assert ap["short_period_2state"].eigenvalue_error_rel < 2.0 * sep
    # every error is measured against the same full mode
    for a in ap.values():
        assert a.full == getattr(m, a.mode)
        assert a.eigenvalue_error_rel == pytest.approx(
            abs(a.approximate.eigenvalue - a.full.eigenvalue) / abs(a.full.eigenvalue), rel=1e-15)
    # the quasi-static phugoid keeps the speed-dependent pitching moment that Lanchester's
    # and the classical 2-state forms drop (Cm_u = 0.063 for the RQ-4A): it is the better one
    errs = {k: ap[k].eigenvalue_error_rel for k in ("phugoid_lanchester", "phugoid_2state",
                                                     "phugoid_2state_quasistatic")}
    assert errs["phugoid_2state_quasistatic"] < min(errs["phugoid_lanchester"], errs["phugoid_2state"])
    # keeping p (3-state) recovers part of the Dutch roll's roll coupling the 2-state drops
    assert ap["dutch_roll_3state"].eigenvalue_error_rel < ap["dutch_roll_2state"].eigenvalue_error_rel


def test_readme_approximation_table(models):
    """The README's table (Exporting the linear models), mission condition, to its printed digits."""
    ap = _approx(models["mission"]["model"])
    # (approximation, value, printed half-digit): omega_n [rad/s] or tau [s]; then the error [%]
    rows = (("short_period_2state", 4.944, 5e-4, +0.01, 5e-3), ("phugoid_lanchester", 0.0842, 5e-5, -22.4, 0.05),
            ("phugoid_2state", 0.0969, 5e-5, -10.7, 0.05), ("phugoid_2state_quasistatic", 0.1085, 5e-5, -0.01, 5e-3),
            ("dutch_roll_2state", 0.551, 5e-4, -11.3, 0.05), ("dutch_roll_3state", 0.6045, 5e-5, -2.7, 0.05),
            ("roll_1state", 0.2865, 5e-5, +0.03, 5e-3), ("roll_2state_mcruer", 0.2544, 5e-5, -11.2, 0.05),
            ("spiral_2state_mcruer", 19810.0, 5.0, -1.2, 0.05), ("spiral_1state", 18930.0, 5.0, -5.6, 0.05))
    for name, value, half, err_pct, err_half in rows:
        a = ap[name]
        oscillatory = a.full.wn_rad_s is not None
        got = a.approximate.wn_rad_s if oscillatory else a.approximate.tau_s
        err = a.wn_error_rel if oscillatory else a.tau_error_rel
        assert got == pytest.approx(value, abs=half), name
        assert 100 * err == pytest.approx(err_pct, abs=err_half), name
    seed = _approx(models["seed"]["model"])
    assert 100 * seed["phugoid_lanchester"].wn_error_rel == pytest.approx(-36, abs=0.5)
    assert 100 * seed["phugoid_2state"].wn_error_rel == pytest.approx(-16, abs=0.5)
