"""Normalized eigenvalue sensitivities of every mode, ranked (linear.sensitivity, issue 13 item 2)."""

import json
import math

import pytest

from rq4verify.compare.cli import main
from rq4verify.linear.determinacy import eigenvalue_sensitivities, sensitivity_parameters
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.sensitivity import mode_sensitivities


@pytest.fixture(scope="module")
def seed_sens(rq4a):
    return mode_sensitivities(rq4a, FlightCondition.named(rq4a, "seed"))


def test_parameters_are_every_derivative_then_mass_and_reference(rq4a):
    keys = sensitivity_parameters(rq4a)
    assert keys[:31] == rq4a.derivative_keys() and len(keys) == 31 + 5 + 2
    assert keys[31:] == ("mass.mass_kg", "mass.Ixx_kg_m2", "mass.Iyy_kg_m2", "mass.Izz_kg_m2",
                         "mass.Ixz_kg_m2", "reference.CL", "reference.CD")


def test_an_anchored_reference_cl_is_held_when_the_mass_changes(rq4a):
    """At the anchor (seed) the nominal trims at alpha_ref; 1 % more mass trims 1 % higher in C_L
    at the same C_L(alpha_ref) = W/(qS) of the nominal mass (the aerodynamics do not move)."""
    c = FlightCondition.named(rq4a, "seed")
    cl_ref = rq4a.parameter_value("reference.CL")
    assert cl_ref == pytest.approx(0.15405, abs=1e-5) and rq4a.reference.CL == 0.154
    heavy = rq4a.with_parameters({"mass.mass_kg": 1.01 * rq4a.mass.mass_kg})
    assert heavy.reference.anchor_condition is None and heavy.reference.CL == cl_ref
    t0, t1 = build_linear_model(rq4a, c).trim, build_linear_model(heavy, c).trim
    assert abs(t0.alpha_rad) < 1e-12
    assert t1.CL == pytest.approx(1.01 * t0.CL, rel=1e-3)
    # the trimmed lift slope: the elevator that holds the higher alpha (de = -Cm_alpha a / Cm_de)
    # takes back C_Lde of it, a = C_Lalpha - C_Lde Cm_alpha / Cm_de = 5.92 per rad
    lon = rq4a.longitudinal
    a_trim = lon.CL_alpha - lon.CL_de * lon.Cm_alpha / lon.Cm_de
    assert t1.alpha_rad == pytest.approx(0.01 * t0.CL / a_trim, rel=0.01)
    with pytest.raises(KeyError):
        rq4a.with_parameters({"mass.wingspan_m": 1.0})


@pytest.mark.parametrize("frame", ["stability", "body_fixed"])
@pytest.mark.parametrize("key", ["mass.mass_kg", "mass.Ixx_kg_m2", "mass.Iyy_kg_m2", "mass.Izz_kg_m2",
                                 "mass.Ixz_kg_m2", "reference.CL", "reference.CD"])
def test_mass_and_reference_sensitivities_equal_a_finite_difference(rq4a, frame, key):
    """w^H dA v / (w^H v) against (lambda(C + d) - lambda(C - d)) / 2d for every mode, mission."""
    ac = rq4a.with_derivative_frame(frame)
    c = FlightCondition.named(ac, "mission")
    sens = eigenvalue_sensitivities(ac, c, derivatives=[key])
    v = ac.parameter_value(key)
    d = 1e-5 * abs(v) if key.startswith("mass.") else 1e-5
    sides = [build_linear_model(ac.with_parameters({key: v + k * d}), c).modes for k in (1, -1)]
    for mode, lam in sens.eigenvalues.items():
        s = sens.for_mode(mode)[0]
        fd = (getattr(sides[0], mode).eigenvalue - getattr(sides[1], mode).eigenvalue) / (2 * d)
        # compared normalized, (C/lambda) dlambda/dC: 1e-5 relative (the O(d^2) truncation), or
        # 1e-7 for a parameter that barely moves the mode (eigenvalue rounding ~1e-16 relative
        # over a 1e-5 relative step)
        n_s, n_fd = s.normalized(lam), v / lam * fd
        assert abs(n_s - n_fd) <= 1e-5 * abs(n_fd) + 1e-7, (mode, n_s, n_fd)


def test_roll_and_short_period_follow_their_closed_forms(seed_sens):
    """Roll subsidence 1/tau ~ -L_p / Ix (Nelson, *Flight Stability and Automatic Control*, 2nd
    ed., sec. 5.4, single-degree roll approximation): S = +1 for C_lp, -1 for Ixx. Short period
    wn^2 ~ (Z_a M_q / (m V) - M_a) / Iy (sec. 4.4): d ln wn / d ln Iy = -1/2."""
    roll = seed_sens["roll"]
    assert [d.name for d in roll.top(2)] == ["Cl_p", "Ixx_kg_m2"]
    assert roll.driver("Cl_p").dln_inverse_tau_dln_C == pytest.approx(1.0, abs=0.01)
    assert roll.driver("Ixx_kg_m2").dln_inverse_tau_dln_C == pytest.approx(-1.0, abs=0.01)
    sp = seed_sens["short_period"]
    assert sp.driver("Iyy_kg_m2").dln_wn_dln_C == pytest.approx(-0.5, abs=0.005)
    # the other large one: wn^2 is mostly -M_alpha/Iy, so d ln wn / d ln Cm_alpha ~ +1/2
    assert sp.driver("Cm_alpha").dln_wn_dln_C == pytest.approx(0.5, abs=0.05)
    assert {d.name for d in sp.top(2)} == {"Iyy_kg_m2", "Cm_alpha"}


def test_the_seed_spiral_is_driven_by_the_four_terms_of_its_criterion(rq4a, seed_sens):
    """The spiral root follows E = C_lbeta C_nr - C_nbeta C_lr (4e-6, the difference of two
    ~3.9e-4 products): each of the four has |S| ~ C_lbeta C_nr / E ~ 99, everything else < 1."""
    lat = rq4a.lateral
    e = lat.Cl_beta * lat.Cn_r - lat.Cn_beta * lat.Cl_r
    expected = lat.Cl_beta * lat.Cn_r / e
    sp = seed_sens["spiral"]
    top4 = sp.top(4)
    assert {d.name for d in top4} == {"Cl_beta", "Cn_r", "Cn_beta", "Cl_r"}
    for d in top4:
        assert d.magnitude == pytest.approx(expected, rel=0.03), d
    assert sp.drivers[4].magnitude < 1.0
    # signs: more weathercock stability C_nbeta or dihedral-opposing C_lr destabilize
    assert sp.driver("Cn_beta").dln_inverse_tau_dln_C < 0 < sp.driver("Cl_beta").dln_inverse_tau_dln_C
    # over its printed precision C_nbeta moves the root most (0.0005 is 7 % of 0.007)
    over = {d.name: d.relative_shift_over_precision for d in top4}
    assert max(over, key=over.get) == "Cn_beta" and over["Cn_beta"] > 5.0
    assert sp.driver("Ixx_kg_m2").relative_shift_over_precision is None


def test_table_has_every_mode_and_parameter(seed_sens):
    df = seed_sens.to_pandas()
    assert len(df) == 5 * 38
    assert set(df["mode"]) == {"short_period", "phugoid", "roll", "spiral", "dutch_roll"}
    first = df[df["rank"] == 1].set_index("mode")["parameter"].to_dict()
    assert first["roll"] == "Cl_p" and first["dutch_roll"] == "Izz_kg_m2"


def test_sensitivity_json_ranks_cn_beta_or_cl_r_in_the_spirals_top_three(capsys):
    """Issue 13's done-when: `sensitivity --condition seed --json`."""
    assert main(["sensitivity", "--condition", "seed", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["derivative_frame"] == "stability" and doc["top"] == 5
    spiral = doc["modes"]["spiral"]
    assert spiral["quantity"] == "d ln|1/tau|/d ln(C)"
    names = [d["name"] for d in spiral["drivers"]]
    assert len(names) == 5
    assert {"Cn_beta", "Cl_r"} & set(names[:3]), names
    sp = doc["modes"]["short_period"]
    assert {"dln_wn_dln_C", "dzeta_dln_C"} <= set(sp["drivers"][0])
    assert sp["wn_rad_s"] == pytest.approx(7.394, abs=1e-3)


def test_sensitivity_text_and_top(capsys):
    assert main(["sensitivity", "--condition", "mission", "--top", "2"]) == 0
    out = capsys.readouterr().out
    assert "spiral: tau" in out and "dutch_roll: wn" in out and "d ln|1/tau|/d ln C" in out
    block = out.split("\nroll: tau")[1].split("\n\n")[0].splitlines()
    assert len(block) == 1 + 1 + 2 and "Cl_p" in block[2]        # header, columns, two drivers
    assert main(["sensitivity", "--top", "-1"]) == 2
    assert "--top" in capsys.readouterr().err


def test_main_job_reports_the_drivers_of_each_mode(rq4a, tmp_path):
    """The linear stage of `rq4-verify run` ranks the drivers (summary.json `sensitivities`, the
    report's table) and its sign determinacy is unchanged by the extra parameters."""
    from rq4verify.compare.report.run_report import markdown_report
    from rq4verify.compare.runs.pipeline import run_validation
    from rq4verify.linear.determinacy import mode_determinacy

    c = FlightCondition.named(rq4a, "mission")
    res = run_validation(rq4a, c, tmp_path, stages=("audit", "linear"))
    top = res.summary()["sensitivities"]["modes"]
    assert [d["name"] for d in top["roll"]["drivers"][:2]] == ["Cl_p", "Ixx_kg_m2"]
    assert len(top["spiral"]["drivers"]) == 5
    md = markdown_report(res, {})
    section = md.split("## What drives each mode")[1].split("\n## ")[0]
    spiral_row = next(line for line in section.splitlines() if line.startswith("| spiral"))
    assert "Cn_beta = 0.007" in spiral_row and "% of λ" in spiral_row
    assert res.determinacy.to_dict() == mode_determinacy(rq4a, c).to_dict()
