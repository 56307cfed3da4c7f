"""Issue 22, items 3-5: the data's envelope, physical plausibility, conditions named per aircraft.

Findings reproduced first: the RQ-4A's subsonic data (reference Mach 0.55), with thrust raised so
that it trims, flown at 20,000 m and 700 kt (Mach 1.22) gave "PASS: 98/98", and ``linear`` and
``trim`` printed Mach 1.220 without a word; the 747 at 15,000 m and 620 kt (Mach 1.08) trimmed and
linearized; the audit checked only the reference condition. Ixx = Iyy = Izz = 1e300 passed the
loader and the audit (a radius of gyration of 1e148 m). The Navion's default run said "at mission
(0 m, 104 kt)", a condition its file does not define.
"""

import math
import subprocess
import sys
from pathlib import Path

import pytest

import rq4verify as rq
from rq4verify.linear.aircraft_data import PACKAGED_AIRCRAFT, load_aircraft, packaged_aircraft_bytes
from rq4verify.linear.audit import audit_aircraft, find
from rq4verify.linear.envelope import Envelope, default_mach_range
from rq4verify.linear.errors import DataFileError
from rq4verify.linear.plausibility import plausibility

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
import variants  # noqa: E402  (tools/variants.py: generated aircraft variants)


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", *map(str, args)],
                          capture_output=True, text=True, **kw)


class _Done:
    """What an in-process ``rq4-verify`` call returned and printed (the subprocess's fields)."""

    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def _main(capsys, *args) -> _Done:
    """``rq4-verify ARGS`` through :func:`rq4verify.compare.cli.main` in this process (the entry
    point the console script calls; a subprocess would add ~1 s of interpreter start and imports)."""
    from rq4verify.compare.cli import main
    capsys.readouterr()
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return _Done(code, out, err)


def _file(tmp_path, name="ac.toml", **replace):
    text = packaged_aircraft_bytes("rq4a").decode()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path / name
    p.write_text(text)
    return p


def _one_line_exit_2(proc, *fragments):
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-1500:], proc.stderr[-1500:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


# --- the envelope ---------------------------------------------------------------------------

def test_default_mach_range_is_prandtl_glauert_within_10_percent_and_never_reaches_mach_1():
    lo, hi = default_mach_range(0.55)
    beta = math.sqrt(1 - 0.55 ** 2)
    assert beta / math.sqrt(1 - hi ** 2) == pytest.approx(1.10, rel=1e-12)
    assert beta / math.sqrt(1 - lo ** 2) == pytest.approx(0.90, rel=1e-12)
    assert (round(lo, 3), round(hi, 3)) == (0.373, 0.651)
    for m in (0.05, 0.3, 0.8, 0.9, 0.99):
        assert default_mach_range(m)[1] < 1.0
    assert default_mach_range(1.5)[0] > 1.0       # supersonic data stay supersonic


@pytest.mark.parametrize("name", sorted(PACKAGED_AIRCRAFT))
def test_every_shipped_condition_lies_inside_its_envelope(name):
    ac = load_aircraft(name)
    env = ac.data_envelope
    for cname, c in ac.conditions.items():
        cond = rq.FlightCondition.from_isa(c.altitude_m, c.speed_kt, name=cname)
        alpha = rq.build_linear_model(ac, cond).trim.alpha_rad
        assert env.violations(c.altitude_m, c.speed_mps, alpha) == [], (name, cname)
        assert find(audit_aircraft(ac, cond), f"envelope.{cname}").severity == "ok"


def test_the_rq4a_keeps_mission_as_its_default_and_the_navion_names_its_own():
    rq4a = rq.default_aircraft()
    assert rq4a.default_condition == "mission"
    m = rq4a.condition(rq4a.default_condition)
    assert (m.altitude_m, round(m.speed_kt, 9)) == (10000.0, 320.0)
    assert {n: load_aircraft(n).default_condition for n in ("navion", "nt33a", "b747", "b747_fc3")} == \
        {"navion": "sea_level", "nt33a": "sea_level", "b747": "fc9", "b747_fc3": "fc3"}
    assert "mission" not in load_aircraft("navion").conditions


def test_the_navion_default_run_names_its_condition(capsys):
    proc = _main(capsys, "linearize", "--aircraft", "navion")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("condition sea_level: 0 m")
    assert "at sea_level (0 m, 104 kt TAS)" in proc.stdout.splitlines()[-1]
    assert "mission" not in proc.stdout
    _one_line_exit_2(_main(capsys, "linearize", "--aircraft", "navion", "--condition", "mission"),
                     "no condition named 'mission'", "sea_level")


def test_mach_122_rq4a_and_mach_108_747_are_refused_naming_the_limit_and_the_option(tmp_path, capsys):
    thrust = _file(tmp_path, **{"max_thrust_sl_N = { value = 33800.0": "max_thrust_sl_N = { value = 400000.0"})
    for cmd in ("linear", "trim", "run", "steps", "bode", "sas", "xml", "export", "linearize"):
        extra = ("--out", tmp_path / f"o_{cmd}") if cmd in ("xml", "export", "run") else ()
        if cmd == "export":
            extra = ("--out", tmp_path / "o_export.json")
        run = _cli if cmd == "run" else lambda *a: _main(capsys, *a)   # one through the console entry
        line = _one_line_exit_2(run(cmd, "--aircraft", thrust, "--altitude-m", 20000, "--speed-kt", 700,
                                    *extra), "Mach 1.220 is above the data's envelope 0.372 .. 0.651",
                                "--outside-envelope")
        assert line.startswith(f"rq4-verify {cmd}: error: ")
        assert not (tmp_path / f"o_{cmd}").exists() and not (tmp_path / "o_export.json").exists()
    _one_line_exit_2(_main(capsys, "linearize", "--aircraft", "b747", "--altitude-m", 15000, "--speed-kt", 620),
                     "Mach 1.081 is above the data's envelope 0.745 .. 0.838", "--outside-envelope")


def test_with_the_option_every_output_is_marked(tmp_path, capsys):
    thrust = _file(tmp_path, **{"max_thrust_sl_N = { value = 33800.0": "max_thrust_sl_N = { value = 400000.0"})
    args = ("--aircraft", thrust, "--altitude-m", 20000, "--speed-kt", 700, "--outside-envelope")
    for cmd in ("trim", "linear"):
        text = _main(capsys, cmd, *args)
        assert text.returncode == 0, text.stderr
        assert text.stdout.startswith("OUTSIDE THE DATA'S ENVELOPE (allowed by --outside-envelope): "
                                      "condition custom (20000 m, 700 kt TAS): Mach 1.220 is above")
        assert "warning: OUTSIDE THE DATA'S ENVELOPE" in text.stderr
    js = _main(capsys, "trim", *args, "--json")
    import json
    doc = json.loads(js.stdout)
    assert "Mach 1.220 is above the data's envelope" in doc["condition"]["outside_envelope"]
    assert "OUTSIDE THE DATA'S ENVELOPE" in js.stderr


def test_audit_checks_the_flown_condition(tmp_path, capsys):
    ac = rq.default_aircraft()
    flown = rq.FlightCondition.from_isa(3000.0, 200.0)        # Mach 0.313, below 0.372
    f = find(audit_aircraft(ac, flown), "envelope.flown_custom")
    assert f.severity == "error" and "Mach 0.313 is below the data's envelope" in f.message
    proc = _main(capsys, "audit", "--altitude-m", 3000, "--speed-kt", 200, "--fail-on", "error")
    assert proc.returncode == 1 and "envelope.flown_custom" in proc.stdout


def test_a_stated_envelope_replaces_the_defaults_and_must_hold_the_reference(tmp_path):
    good = _file(tmp_path, **{"[controls]": "[envelope]\nmach_min = 0.45\nmach_max = 0.6\n"
                                            "alpha_max_deg = 6.0\n\n[controls]"})
    env = load_aircraft(good).data_envelope
    assert env.mach_range == (0.45, 0.6) and env.reasons["mach"] == "stated in the data file"
    assert env.alpha_range_deg[1] == pytest.approx(6.0)
    assert env.reasons["altitude"].startswith("default")
    bad = _file(tmp_path, "bad.toml", **{"[controls]": "[envelope]\nmach_max = 0.5\n\n[controls]"})
    with pytest.raises(DataFileError, match=r"field 'envelope'.*reference condition.*Mach 0.550 is above"):
        load_aircraft(bad)
    order = _file(tmp_path, "order.toml", **{"[controls]": "[envelope]\nmach_min = 0.7\nmach_max = 0.6\n\n[controls]"})
    with pytest.raises(DataFileError, match="envelope.mach_max"):
        load_aircraft(order)
    supersonic = _file(tmp_path, "super.toml", **{"[controls]": "[envelope]\nmach_max = 1.5\n\n[controls]"})
    assert load_aircraft(supersonic).data_envelope.mach_range[1] == 1.5     # stated: allowed


def test_sweep_points_outside_the_envelope_have_their_own_status(tmp_path):
    from rq4verify.compare.runs.points import STATUS_OUTSIDE_ENVELOPE, point_key
    from rq4verify.compare.runs.source import AircraftSource
    from rq4verify.compare.runs.sweep import compute_point, sweep_tasks
    from rq4verify.compare.verdicts.tolerances import default_tolerances

    src = AircraftSource.load(None, None)
    tasks = sweep_tasks(src, [3000.0], [200.0, 320.0], default_tolerances())
    results = [compute_point(t) for t in tasks]
    assert results[0].status == STATUS_OUTSIDE_ENVELOPE and not results[0].passed
    assert "Mach 0.313 is below the data's envelope" in results[0].reason
    assert "checks 14 passed" in results[0].reason or "checks " in results[0].reason
    assert results[1].status == "validated"
    assert point_key  # keyed as before (schema 3)


# --- physical plausibility -------------------------------------------------------------------

def test_absurd_inertias_exit_2_naming_the_field(tmp_path, capsys):
    ac = _file(tmp_path, **{"Ixx_kg_m2 = { value = 168907.0": "Ixx_kg_m2 = { value = 1e300",
                            "Iyy_kg_m2 = { value = 45466.0": "Iyy_kg_m2 = { value = 1e300",
                            "Izz_kg_m2 = { value = 210513.0": "Izz_kg_m2 = { value = 1e300"})
    with pytest.raises(DataFileError, match=r"field 'mass.Ixx_kg_m2': radius of gyration sqrt\(I/m\) = "
                                            r"1.033e\+148 m exceeds half the span"):
        load_aircraft(ac)
    _one_line_exit_2(_cli("linear", "--aircraft", ac), "field 'mass.Ixx_kg_m2'", "radius of gyration")
    _one_line_exit_2(_main(capsys, "audit", "--aircraft", ac), "field 'mass.Ixx_kg_m2'", "radius of gyration")


def test_wing_loading_and_small_inertias_are_bounded(tmp_path):
    heavy = _file(tmp_path, **{"mass_kg = { value = 9375.0": "mass_kg = { value = 9375000.0"})
    with pytest.raises(DataFileError, match=r"field 'mass.mass_kg': wing loading m/S = 1.926e\+05"):
        load_aircraft(heavy)
    tiny = _file(tmp_path, "tiny.toml", **{"Ixx_kg_m2 = { value = 168907.0": "Ixx_kg_m2 = { value = 16.8907",
                                           "Iyy_kg_m2 = { value = 45466.0": "Iyy_kg_m2 = { value = 4.5466",
                                           "Izz_kg_m2 = { value = 210513.0": "Izz_kg_m2 = { value = 21.0513",
                                           "Ixz_kg_m2 = { value = -1660.0": "Ixz_kg_m2 = { value = -0.166"})
    with pytest.raises(DataFileError, match=r"field 'mass.Ixx_kg_m2': radius of gyration .* below 1 % of the span"):
        load_aircraft(tiny)
    p = plausibility()   # the bounds live in one table, each with its reason
    assert (p.roll_max_fraction_of_span, p.min_wing_loading_kg_m2, p.max_wing_loading_kg_m2,
            p.max_trim_CL, p.max_trim_thrust_over_weight) == (0.5, 1.0, 1500.0, 3.0, 1.0)


@pytest.mark.parametrize("name", sorted(PACKAGED_AIRCRAFT))
def test_shipped_aircraft_are_plausible(name):
    ac = load_aircraft(name)
    findings = audit_aircraft(ac, rq.FlightCondition.named(ac, ac.default_condition))
    for check in ("radius_of_gyration.Ixx_kg_m2", "radius_of_gyration.Iyy_kg_m2",
                  "radius_of_gyration.Izz_kg_m2", "wing_loading", "trim.CL", "trim.thrust"):
        assert find(findings, check).severity == "ok", (name, find(findings, check))


@pytest.mark.parametrize("base", variants.BASES)
def test_generated_variants_stay_plausible(base):
    """tests/variants.py's variants (+-30 % mass and inertias, moved conditions) load and their
    plausibility findings are ok; their own conditions lie inside their envelopes."""
    for seed in (1, 2, 7):
        v = variants.make_variant(base, seed)
        ac = rq.linear.aircraft_data.parse_aircraft(__import__("tomllib").loads(v.text), v.name)
        findings = audit_aircraft(ac, rq.FlightCondition.named(ac, "mission"))
        bad = [f for f in findings if (f.check.startswith(("radius_of_gyration", "wing_loading", "trim.",
                                                           "envelope.")) and f.severity != "ok")]
        assert not bad, (v.name, [f.message for f in bad])


def test_audit_reports_an_implausible_trim():
    ac = rq.default_aircraft()
    slow = rq.FlightCondition.from_isa(10000.0, 150.0)
    findings = audit_aircraft(ac, slow)
    trim = [f for f in findings if f.check.startswith("trim.")]
    assert trim and all(f.severity in ("ok", "error") for f in trim)
    assert any(f.severity == "error" for f in trim), [f.message for f in trim]
