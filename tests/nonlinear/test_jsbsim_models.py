"""JSBSim models as the aircraft (issue 26, part A): resolution, trim, derivative extraction,
FGLinearization and the three-model comparison.

Reference tests of three kinds:

* round trip: every shipped data file -> the JSBSim model this project writes -> extracted
  derivatives = the file's own (relative 1e-6: the generated model implements each value exactly;
  what is left is the finite differences' round-off, <= 1e-7 measured);
* JSBSim's own fleet against JSBSim's own FGLinearization at the same trim (737, global5000,
  c172x: 0.1 % in omega and tau, 0.005 in zeta; the fly-by-wire f16: 5 %);
* bad input: an unknown model (closest names), a root without the model, a model that does not
  load, a model whose controls cannot be driven, ground initialization files.

A loaded, trimmed model is cached per module (loading and trimming take ~10 ms, extracting
0.1-1 s).
"""

from __future__ import annotations

import math
import os
import tomllib

import pytest

from rq4verify.aircraft_xml import write_aircraft
from rq4verify.compare.cli import EXIT_BAD_INPUT, main
from rq4verify.compare.jsbsim_linearization import compare_jsbsim_linearization as _compare
from rq4verify.compare.verdicts.modes import jsbsim_linearization_checks
from rq4verify.compare.verdicts.tolerances import default_tolerances
from rq4verify.linear import load_aircraft
from rq4verify.linear.aero import body_lateral_derivatives
from rq4verify.linear.aircraft_data import parse_aircraft
from rq4verify.linear.errors import InputError
from rq4verify.linear.flight_condition import FlightCondition
from rq4verify.linear.model import build_linear_model, trim_point_at
from rq4verify.linear.packaged import PACKAGED_AIRCRAFT

pytestmark = pytest.mark.jsbsim

TOL = default_tolerances()
#: ``[jsbsim_linearization]`` of the packaged tolerances: a pure-gain FCS, an FCS with state.
MODE_TOLERANCES = TOL.jsbsim_linearization.mode_tolerances(False)
DYNAMIC_FCS_TOLERANCES = TOL.jsbsim_linearization.mode_tolerances(True)


def compare_jsbsim_linearization(model, trim, ext, lin):
    """The comparison with the packaged tolerances' attribution scale."""
    return _compare(model, trim, ext, lin, mode_tolerances=MODE_TOLERANCES)


def _passed(cmp) -> bool:
    """No mode check failed; a quantity neither model has is not judged (never passed)."""
    checks = jsbsim_linearization_checks(cmp, TOL)
    return all(c.passed or "neither model has" in c.not_judged for c in checks)

jsbsim_model = pytest.importorskip("rq4verify.nonlinear.jsbsim_model")
extract = pytest.importorskip("rq4verify.nonlinear.extract")
jsblin = pytest.importorskip("rq4verify.nonlinear.jsbsim_linearization")

#: Fleet cruise conditions of the comparisons: (altitude [m], TAS [kt]).
CONDITIONS = {"737": (9144.0, 450.0), "global5000": (9144.0, 450.0), "c172x": (1219.2, 100.0),
              "f16": (6096.0, 450.0)}


@pytest.fixture(scope="module")
def fleet():
    """model name -> (model, trim, extraction, linearization, comparison), computed once."""
    cache = {}

    def get(name):
        if name not in cache:
            h, v = CONDITIONS[name]
            model = jsbsim_model.load_jsbsim_aircraft(jsbsim_model.resolve_model(f"jsbsim:{name}"))
            trim = jsbsim_model.trim_jsbsim(model, FlightCondition.from_isa(h, v))
            ext = extract.extract_derivatives(model, trim)
            lin = jsblin.fglinearization(model)
            cache[name] = (model, trim, ext, lin, compare_jsbsim_linearization(model, trim, ext, lin))
        return cache[name]
    yield get
    for model, *_ in cache.values():
        model.close()


# --- round trip --------------------------------------------------------------------------------
#: Relative tolerance of a round-tripped value (the generated XML writes each value with repr,
#: JSBSim evaluates it in double precision; the differences' round-off is <= 1e-7 measured).
ROUND_TRIP_RTOL = 1e-6
#: Absolute floor for derivatives that are exactly zero [1/rad]: the round-off bound
#: 16 eps |f| / h of a central difference with h = 1e-4 and |f| ~ 1 is 4e-11; 1e-9 leaves margin.
ROUND_TRIP_ATOL = 1e-9


def _truth(aircraft, alpha_rad):
    """The data file's derivatives as the extraction states them: body axes at the trim alpha."""
    lat = body_lateral_derivatives(aircraft, alpha_rad)
    out = {f: getattr(aircraft.longitudinal, f) for f in aircraft.longitudinal.__dataclass_fields__}
    out.update({f: getattr(lat, f) for f in lat.__dataclass_fields__})
    out["Cn_beta"] = lat.Cn_beta + lat.CnT_beta     # the generated XML puts C_nT_beta into yaw
    out["CnT_beta"] = 0.0
    return out


@pytest.mark.parametrize("name", sorted(PACKAGED_AIRCRAFT))
def test_round_trip_every_shipped_aircraft(name, tmp_path):
    """Data file -> generated JSBSim model -> extraction gives back the file's own derivatives."""
    ac = load_aircraft(name)
    write_aircraft(ac, tmp_path)
    spec = jsbsim_model.resolve_model(f"jsbsim:{ac.name}", tmp_path)
    assert not spec.installed and spec.xml_path.is_file()
    ref = ac.reference
    with jsbsim_model.load_jsbsim_aircraft(spec) as model:
        trim = jsbsim_model.trim_jsbsim(model, FlightCondition.from_isa(ref.altitude_m, ref.speed_kt))
        ext = extract.extract_derivatives(model, trim)
    truth = _truth(ac, trim.alpha_rad)
    bad = []
    for key, d in ext.derivatives.items():
        t = truth[key]
        err = abs(d.value - t)
        if not err <= ROUND_TRIP_RTOL * abs(t) + ROUND_TRIP_ATOL:
            bad.append((key, d.value, t, err))
        assert err <= d.error, (key, err, d.error)     # the error estimate covers the truth
        group = "longitudinal" if key in ac.longitudinal.__dataclass_fields__ else "lateral"
        printed = ac.precision.get(f"derivatives.{group}.{key}")
        if printed:   # and within the printed precision (stated, or half the last digit)
            assert err <= printed, (key, err, printed)
        assert not d.breakpoint, key       # the generated model is linear: no table breakpoint
    assert not bad, f"worst: {sorted(bad, key=lambda b: -b[3])[:5]}"
    got = ext.aircraft
    for f in ("mass_kg", "Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2", "Ixz_kg_m2"):
        assert getattr(got.mass, f) == pytest.approx(getattr(ac.mass, f), rel=ROUND_TRIP_RTOL,
                                                     abs=1e-6), f
    for f in ("wing_area_m2", "chord_m", "span_m"):
        assert getattr(got.geometry, f) == pytest.approx(getattr(ac.geometry, f), rel=1e-12), f
    p, q = got.propulsion, ac.propulsion
    assert p.speed_exponent == pytest.approx(q.speed_exponent, rel=ROUND_TRIP_RTOL, abs=1e-9)
    assert p.thrust_offset_m == pytest.approx(q.thrust_offset_m, rel=ROUND_TRIP_RTOL, abs=1e-9)
    assert p.thrust_angle_rad == pytest.approx(q.thrust_angle_rad, abs=1e-9)
    # the generated FCS: surface = limit x command, this project's conventions
    for ctl in ("elevator", "aileron", "rudder"):
        cm = ext.controls[ctl]
        assert cm.sign == 1.0 and cm.passes_to_settle == 1
        assert cm.gearing_rad == pytest.approx(getattr(ac.controls, f"{ctl}_limit_rad"), rel=1e-12)
        assert all(v == 0.0 for v in cm.fcs_gain.values())
    # the written file is the object: loading its text gives the same AircraftData
    again = parse_aircraft(tomllib.loads(ext.data_file_text))
    assert again.longitudinal == got.longitudinal and again.lateral == got.lateral


# --- the fleet against FGLinearization ---------------------------------------------------------
@pytest.mark.parametrize("name", ["737", "global5000", "c172x"])
def test_extraction_matches_fglinearization(fleet, name):
    """Short period, phugoid, Dutch roll, roll and spiral within 0.1 % (omega, tau) and 0.005 (zeta)."""
    *_, cmp = fleet(name)
    assert cmp.tolerance_class == "pure-gain FCS"
    rows = [(a.mode, a.quantity, a.error) for a in cmp.agreement]
    assert {m for m, *_ in rows} == {"short_period", "phugoid", "dutch_roll", "roll", "spiral"}
    for mode, q, err in rows:
        assert err is not None and abs(err) <= MODE_TOLERANCES[q], (mode, q, err, rows)
    assert _passed(cmp)


def test_737_yaw_damper_is_the_fcs_feedback(fleet):
    """Bare airframe Dutch roll 2.065 rad/s, zeta 0.109; the yaw damper (0.35 rad per rad/s of r,
    JSBSim's 737 FCS) brings it to FGLinearization's 2.08 / 0.338 (issue 26's numbers)."""
    _, trim, ext, _, cmp = fleet("737")
    assert ext.controls["rudder"].fcs_gain["r"] * ext.controls["rudder"].sign == pytest.approx(0.35, rel=1e-9)
    bare = cmp.modes["extraction_bare"].dutch_roll
    assert bare.wn_rad_s == pytest.approx(2.065, abs=5e-4) and bare.zeta == pytest.approx(0.109, abs=5e-4)
    dr = cmp.modes["fglinearization"].dutch_roll
    assert dr.wn_rad_s == pytest.approx(2.08, abs=5e-3) and dr.zeta == pytest.approx(0.338, abs=5e-4)
    sp = cmp.modes["extraction"].short_period
    assert sp.wn_rad_s == pytest.approx(1.738, abs=5e-4) and sp.zeta == pytest.approx(0.392, abs=5e-4)
    assert math.degrees(trim.alpha_rad) == pytest.approx(2.16, abs=5e-3)
    # the altitude-coupled phugoid is the 0.063 / 0.036 (FGLinearization with Alt)
    ph = cmp.modes["fglinearization_altitude_coupled"].phugoid
    assert ph.wn_rad_s == pytest.approx(0.063, abs=5e-4) and ph.zeta == pytest.approx(0.036, abs=5e-4)


def test_c172x_differences_have_measured_causes(fleet):
    """The light aircraft: its Ixy, Iyz (not in the schema) explain what is left; the piston
    engine keeps its operating point through FGLinearization (mixture at InitRunning's own
    leaning), and FGLinearization's alpha row is the converged alpha-dot loop."""
    model, trim, ext, lin, cmp = fleet("c172x")
    assert [e.kind for e in trim.engines] == ["piston"] and all(e.running for e in trim.engines)
    assert lin.engine_states == ("rpm0",) and lin.engine_coupling < 1e-8
    assert lin.thrust_after_N == pytest.approx(lin.thrust_before_N, rel=1e-9)
    by = {a.cause: a for a in cmp.attributions}
    assert by["alphadot_row"].measured["fglinearization_matches"] == "converged"
    for a in cmp.agreement:
        assert abs(a.unexplained) <= 0.3 * MODE_TOLERANCES[a.quantity], a     # the causes account for the error
    sp = next(a for a in cmp.agreement if a.mode == "short_period" and a.quantity == "wn_rad_s")
    assert sp.cause == "outside_schema.products_of_inertia"
    assert ext.mass["Ixy_kg_m2"] != 0.0 and ext.mass["Iyz_kg_m2"] != 0.0


def test_f16_fly_by_wire_within_five_percent_with_its_cause(fleet):
    """The f16's FCS has state (PID integrators): no instantaneous gain; 5 % and the cause named."""
    *_, ext, _, cmp = fleet("f16")
    assert cmp.tolerance_class == "FCS with state"
    assert max(ext.fcs_dynamic.values()) > 1e-3
    for a in cmp.agreement:
        assert abs(a.error) <= DYNAMIC_FCS_TOLERANCES[a.quantity], a
    assert _passed(cmp)
    # its relaxed-stability pitch roots are real on both sides: the short period is not judged
    not_judged = [c.name for c in jsbsim_linearization_checks(cmp, TOL) if c.not_judged]
    assert not_judged == ["jsbsim_linearization.short_period.wn_rad_s", "jsbsim_linearization.short_period.zeta"]


def test_rigid_body_model_of_the_extraction_matches_fglinearization(fleet):
    """The complete 6-DOF model of the extracted Jacobian reproduces FGLinearization (737: 1e-5)."""
    *_, cmp = fleet("737")
    res = next(a for a in cmp.attributions if a.cause == "fglinearization_residual")
    assert res.largest() < 1e-4


def test_extraction_writes_a_data_file_that_reproduces_the_trim(fleet):
    """The derived file's analytic trim is JSBSim's (its condition carries the specific force)."""
    _, trim, ext, _, _ = fleet("737")
    ac = ext.aircraft
    cond = FlightCondition.named(ac, "mission")
    assert cond.gravity_mps2 == pytest.approx(trim.specific_force_mps2, rel=1e-12)
    lm = build_linear_model(ac, cond)
    # the file's condition has ISA density, JSBSim's ISA constants give ~5e-6 more: the lift
    # coefficient and so alpha move by that share of C_L / C_L_alpha (FGTrim's own residual,
    # |w'| < 1e-3 ft/s^2, is 1e-8 rad)
    rel_rho = trim.density_kg_m3 / cond.density_kg_m3 - 1.0
    bound = abs(rel_rho) * ac.reference.CL / ac.longitudinal.CL_alpha + 1e-8
    assert lm.trim.alpha_rad == pytest.approx(trim.alpha_rad, abs=1.5 * bound)
    assert abs(lm.trim.elevator_rad) < 1e-5 * abs(trim.alpha_rad) + 1.5 * bound
    assert ac.extraction["model"] == "737" and ac.extraction["jsbsim_version"]
    # every derivative has its error estimate as the file's precision
    assert all(v >= 0 for v in ac.precision.values()) and len(ac.precision) >= 29


def test_throttle_input_of_an_extracted_model(fleet):
    """dT/d(throttle) of the file reproduces FGLinearization's B[V, ThtlCmd] (737: 1e-5)."""
    _, trim, ext, lin, _ = fleet("737")
    ac = ext.aircraft
    cond = trim.effective_condition()
    at = trim_point_at(ac, cond, trim.alpha_rad, trim.theta_rad, 0.0, trim.thrust_N)
    lon = build_linear_model(ac, cond, trim=at, throttle=True).longitudinal
    assert list(lon.input_labels) == ["elevator_rad", "throttle"]
    b_fgl = lin.B[lin.states.index("V"), lin.inputs.index("throttle")]
    b_ext = lon.B[0, 1]
    assert b_ext == pytest.approx(b_fgl, rel=1e-5)


# --- loading leaves the fleet alone ------------------------------------------------------------
def _snapshot(root):
    return {os.path.join(d, f): os.stat(os.path.join(d, f)).st_mtime_ns
            for d, _, files in os.walk(root) for f in files}


def test_nothing_is_written_into_the_package_folder():
    """The c172x has an <output> (JSBout172B.csv): it goes to a temporary folder, removed at close."""
    root = jsbsim_model.installed_root()
    before = _snapshot(root)
    with jsbsim_model.load_jsbsim_aircraft(jsbsim_model.resolve_model("jsbsim:c172x")) as model:
        trim = jsbsim_model.trim_jsbsim(model, FlightCondition.from_isa(1219.2, 100.0))
        jsblin.fglinearization(model)
        out = model.output_dir.path
        assert trim.engines[0].running
    assert _snapshot(root) == before
    assert not out.exists()


# --- bad input ---------------------------------------------------------------------------------
def test_unknown_model_gets_the_closest_names(capsys):
    with pytest.raises(InputError, match="closest: c172x, c172r, c172p"):
        jsbsim_model.resolve_model("jsbsim:c172")
    assert main(["trim", "--aircraft", "jsbsim:c172", "--altitude-m", "1000", "--speed-kt", "100"]) \
        == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "closest" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_root_without_the_model(tmp_path, capsys):
    (tmp_path / "aircraft" / "other").mkdir(parents=True)
    (tmp_path / "aircraft" / "other" / "other.xml").write_text("<fdm_config/>")
    with pytest.raises(InputError, match="no JSBSim model 'mine'.*closest: other|models there: other"):
        jsbsim_model.resolve_model("jsbsim:mine", tmp_path)
    assert main(["derive", "--aircraft", "jsbsim:mine", "--jsbsim-root", str(tmp_path)]) == EXIT_BAD_INPUT
    assert main(["trim", "--aircraft", "jsbsim:x", "--jsbsim-root", str(tmp_path / "nope")]) == EXIT_BAD_INPUT
    assert "not a directory" in capsys.readouterr().err


def test_model_that_does_not_load_says_why(tmp_path, capsys):
    folder = tmp_path / "aircraft" / "broken"
    folder.mkdir(parents=True)
    (folder / "broken.xml").write_text('<?xml version="1.0"?>\n<fdm_config name="broken" '
                                       'version="2.0" release="ALPHA">\n</fdm_config>\n')
    with pytest.raises(InputError, match="could not load.*metrics"):
        jsbsim_model.load_jsbsim_aircraft(jsbsim_model.resolve_model("jsbsim:broken", tmp_path))
    assert main(["trim", "--aircraft", "jsbsim:broken", "--jsbsim-root", str(tmp_path),
                 "--altitude-m", "1000", "--speed-kt", "100"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "metrics" in err and len(err.strip().splitlines()) == 1


def test_model_whose_controls_cannot_be_driven_names_the_property(rq4a, undrivable_root):
    """The generated RQ-4A without its pitch channel: pitch trim moves nothing."""
    spec = jsbsim_model.resolve_model("jsbsim:rq4a", undrivable_root)
    with jsbsim_model.load_jsbsim_aircraft(spec) as model:
        with pytest.raises(InputError, match="'fcs/pitch-trim-cmd-norm' moves no FCS position"):
            jsbsim_model.trim_jsbsim(model, FlightCondition.named(rq4a, "mission"))


def test_initialization_files_by_name():
    """Airborne files give the condition; ground ones are refused with the reason; unknown list."""
    spec = jsbsim_model.resolve_model("jsbsim:737")
    cond, source = jsbsim_model.jsbsim_condition(spec, "cruise_init")
    assert cond.altitude_m == pytest.approx(9144.0, abs=1.0) and "cruise_init" in source
    with pytest.raises(InputError, match="ground initialization"):
        jsbsim_model.jsbsim_condition(spec, "reset00")
    with pytest.raises(InputError, match="cruise_init .9144 m.*reset00 .not usable"):
        jsbsim_model.jsbsim_condition(spec, "nope")
    default, source = jsbsim_model.jsbsim_condition(spec, None)
    assert default.name == "cruise_init" and "first airborne" in source


def test_jsbsim_aircraft_on_a_command_that_does_not_take_it(capsys):
    assert main(["uncertainty", "--aircraft", "jsbsim:737"]) == EXIT_BAD_INPUT
    assert "does not take a JSBSim model yet" in capsys.readouterr().err
    assert main(["trim", "--jsbsim-root", "/tmp"]) == EXIT_BAD_INPUT


# --- the commands ------------------------------------------------------------------------------
def test_derive_command_writes_a_data_file_every_command_reads(tmp_path, capsys):
    out = tmp_path / "737.toml"
    assert main(["derive", "--aircraft", "jsbsim:737", "--condition", "cruise_init",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Cm_alphadot" in text and "written" in text
    ac = load_aircraft(out)
    assert ac.longitudinal.Cm_alphadot == pytest.approx(-16.0, rel=1e-9)   # the 737's Cmadot
    assert ac.longitudinal.Cm_q == pytest.approx(-27.0, rel=1e-9)
    assert main(["linear", "--aircraft", str(out), "--json"]) == 0


def test_linearize_and_export_commands(tmp_path, capsys):
    """The 737 (FGLinearization 0.5 s; the c172x's piston steady states take 4 s)."""
    assert main(["linearize", "--aircraft", "jsbsim:737", "--altitude-m", "9144", "--speed-kt",
                 "450"]) == 0
    text = capsys.readouterr().out
    assert "h [m]" in text and "FAIL" not in text and "yaw" not in text.lower().split("fcs class")[0]
    out = tmp_path / "737.json"
    assert main(["export", "--aircraft", "jsbsim:737", "--altitude-m", "9144", "--speed-kt", "450",
                 "--out", str(out)]) == 0
    import json
    d = json.loads(out.read_text())
    fgl = d["models"]["jsbsim_fglinearization"]
    # the export's names (the unit in each) where JSBSim's state is one of ours, JSBSim's otherwise
    assert fgl["states"] == ["u_mps", "alpha_rad", "theta_rad", "q_rad_s", "beta_rad", "phi_rad", "p_rad_s",
                             "psi_rad", "r_rad_s", "latitude", "longitude", "h_m"]
    assert fgl["state_units"][0] == "m/s" and fgl["state_units"][-1] == "m"
    assert fgl["inputs"] == ["throttle", "aileron_cmd", "elevator_cmd", "rudder_cmd"]
    assert d["models"]["longitudinal"]["inputs"] == ["elevator_rad", "throttle"]
    assert d["models"]["jsbsim_rigid_body"]["states"] == ["u_mps", "alpha_rad", "theta_rad", "q_rad_s",
                                                          "beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]


# --- flying a JSBSim model through its commands -------------------------------------------------
def test_simulator_flies_through_the_commands_and_logs_the_measured_surfaces(fleet):
    """737: an elevator step logs the elevator as commanded (no pitch feedback); a rudder step
    logs the rudder the yaw damper moves, input - 0.35 r (JSBSim's 737 FCS)."""
    import numpy as np

    from rq4verify.linear.signals import HISTORY_COLUMNS, InputSignal
    from rq4verify.nonlinear.jsbsim_runner import JsbsimSimulator

    _, _, ext, _, _ = fleet("737")
    amp = math.radians(0.1)
    with JsbsimSimulator(jsbsim_model.resolve_model("jsbsim:737"),
                         FlightCondition.from_isa(*CONDITIONS["737"]), controls=ext.controls) as sim:
        elev = sim.run([InputSignal("elevator", "step", amp, 0.5)], 4.0).history
        rud = sim.run([InputSignal("rudder", "step", amp, 0.5)], 4.0).history
    assert list(elev.columns) == list(HISTORY_COLUMNS)
    after = elev["t_s"] >= 0.5 + 1.0 / 120
    np.testing.assert_allclose(elev.loc[after, "elevator_deg"], 0.1, rtol=1e-9)
    assert elev["q_dps"].abs().max() > 1e-3 and rud["r_dps"].abs().max() > 1e-3
    # the damper acts on r one frame late: the logged rudder is 0.1 - 0.35 r within the change
    # of 0.35 r over one output sample
    r = rud.loc[after, "r_dps"].to_numpy()
    damper = 0.1 - 0.35 * r
    bound = 0.35 * np.max(np.abs(np.diff(r))) + 1e-9
    assert np.max(np.abs(rud.loc[after, "rudder_deg"].to_numpy() - damper)) <= bound
    assert rud["rudder_deg"].iloc[-1] < 0.095          # the damper really takes some rudder back


@pytest.mark.slow
def test_every_fleet_model_verifies_or_says_why():
    """Every model of the installed fleet, at its first airborne initialization file or the cruise
    rule: it trims, extracts and compares, or stops with a user-facing reason (exit 2 kind:
    no engine, cannot be driven, no trim, does not load) -- never an internal error. The
    comparison's remaining differences carry a measured cause or are within tolerance."""
    from rq4verify.linear.errors import Rq4VerifyError
    verified, reasons = [], {}
    for name in jsbsim_model.model_names(jsbsim_model.installed_root()):
        spec = jsbsim_model.resolve_model(f"jsbsim:{name}")
        try:
            try:
                cond, _ = jsbsim_model.jsbsim_condition(spec, None)
            except InputError:
                with jsbsim_model.load_jsbsim_aircraft(spec) as m0:
                    cond = jsbsim_model.cruise_condition(m0)
            with jsbsim_model.load_jsbsim_aircraft(spec) as model:
                trim = jsbsim_model.trim_jsbsim(model, cond)
                ext = extract.extract_derivatives(model, trim)
                lin = jsblin.fglinearization(model)
                cmp = compare_jsbsim_linearization(model, trim, ext, lin)
        except Rq4VerifyError as exc:
            reasons[name] = str(exc)
            continue
        verified.append(name)
        passed = {c.name: c.passed or bool(c.not_judged) for c in jsbsim_linearization_checks(cmp, TOL)}
        for a in cmp.agreement:
            assert passed[f"jsbsim_linearization.{a.mode}.{a.quantity}"] or a.cause, (name, a)
    assert {"737", "global5000", "c172x", "f16"} <= set(verified)
    assert len(verified) >= 20, (verified, reasons)
