"""Issue 22, item 1: every planned check is judged or counted as not judged, with its reason.

The findings reproduced first: ``steps --amplitude-deg 5`` exited 0 with "PASS: every checked
channel within its tolerance" while its elevator rows had no tolerance (h NRMSE 26.8 %), ``run
--amplitude-deg 5`` reported 87/88 checks instead of 98 with the note "response-size classes None,
small", and failure lines printed ``4.472805256366548 %``.
"""

import json
import re
import subprocess
import sys
from argparse import Namespace

import numpy as np
import pytest

import rq4verify as rq
from rq4verify.compare.verdicts.checks import (EXIT_CHECK_FAILED, EXIT_NOT_JUDGED, EXIT_OK, Check, Verdict,
                                      format_value, not_judged_check)
from rq4verify.compare.commands._common import verdict_exit
from rq4verify.compare.time.metrics import compare_run
from rq4verify.compare.time.simulation import linear_response
from rq4verify.compare.verdicts.time import run_checks, size_classes, window_rules
from rq4verify.compare.verdicts.tolerances import default_tolerances
from rq4verify.linear.model import build_linear_model
from rq4verify.linear.signals import InputSignal


def _check(status):
    if status == "not_judged":
        return not_judged_check("a.b", "time_domain", "%", "response beyond every class")
    return Check("a.b", "time_domain", 1.0, 2.0, "%", status == "passed")


@pytest.mark.parametrize("statuses, word, code, allowed_code", [
    (("passed", "passed"), "PASS", EXIT_OK, EXIT_OK),
    (("passed", "failed", "not_judged"), "FAIL", EXIT_CHECK_FAILED, EXIT_CHECK_FAILED),
    (("passed", "not_judged"), "NOT JUDGED", EXIT_NOT_JUDGED, EXIT_OK),
])
def test_verdict_counts_the_three_states_and_decides_the_exit_code(statuses, word, code, allowed_code):
    v = Verdict.of([_check(s) for s in statuses])
    assert (v.n_passed, v.n_failed, v.n_not_judged) == (statuses.count("passed"), statuses.count("failed"),
                                                        statuses.count("not_judged"))
    assert v.word == word
    assert v.line() == (f"{word}: {v.n_passed} passed, {v.n_failed} failed, {v.n_not_judged} not judged "
                        f"of {len(statuses)} checks")
    assert v.exit_code() == code and v.exit_code(allow_not_judged=True) == allowed_code
    assert EXIT_NOT_JUDGED == 3     # the README's exit-code table


def test_a_not_judged_check_never_passes_and_says_why():
    with pytest.raises(ValueError, match="cannot pass"):
        Check("x", "s", None, None, "%", True, not_judged="no class")
    with pytest.raises(ValueError, match="needs its reason"):
        not_judged_check("x", "s", "%", "")
    c = not_judged_check("x", "s", "%", "response beyond every class", value=26.8)
    assert not c.passed and c.status == "not_judged"
    assert c.to_dict()["status"] == "not_judged" and c.to_dict()["not_judged"]


def test_numbers_are_printed_at_the_precision_of_their_tolerance():
    """Finding: 'FAILED ...: 4.472805256366548 % > 3'."""
    assert format_value(4.472805256366548, 3.0) == "4.47"
    assert format_value(0.27420685384235144, 0.2) == "0.274"
    assert format_value(0.0123456, 0.01) == "0.0123"
    assert format_value(None, 1.0) == "n/a" and format_value(float("nan")) == "n/a"
    c = Check("time.elevator_step.h_m.nrmse", "time_domain", 4.472805256366548, 3.0, "%", False)
    assert c.describe(note=False) == "time.elevator_step.h_m.nrmse: 4.47 % > 3.00 %"


def test_json_commands_list_failed_and_not_judged_checks_on_stderr(capsys):
    """Finding: 'run --json prints no failed checks on stderr, though the README says it does'."""
    checks = [_check("passed"), Check("f.x", "s", 4.4728, 3.0, "%", False),
              not_judged_check("n.y", "s", "%", "beyond every class (peak abs(dV/V) 17.7 % > 5 %)")]
    code = verdict_exit(Namespace(json=True, allow_not_judged=False), checks)
    out, err = capsys.readouterr()
    assert out == "" and code == EXIT_CHECK_FAILED
    assert "FAILED f.x: 4.47 % > 3.00 %" in err
    assert "NOT JUDGED n.y: not judged: beyond every class (peak abs(dV/V) 17.7 % > 5 %)" in err


def _comparison(amplitude_deg):
    """A 300 s elevator step of ``amplitude_deg`` compared with the linear model (the 'nonlinear'
    history is the linear response itself: what is judged here is the size, not the error)."""
    ac = rq.default_aircraft()
    model = build_linear_model(ac, rq.FlightCondition.named(ac, "mission"), altitude_coupled=True)
    step = InputSignal.from_degrees("elevator", "step", amplitude_deg)
    t = np.arange(0.0, 300.0, 0.05)
    history = linear_response(model, [step], t, 1.0 / 120.0)
    tol = default_tolerances()
    return compare_run(history, 1.0 / 120.0, [step], model, "altitude-coupled", size_classes(tol),
                       window_rules(tol), condition_name="mission")


def test_a_response_beyond_every_class_is_not_judged_with_its_size():
    """Finding: at 5 deg the elevator channels had no tolerance and were dropped without a word."""
    small, large = _comparison(0.1), _comparison(5.0)
    tol = default_tolerances()
    judged, unjudged = run_checks(small, "elevator_step", tol), run_checks(large, "elevator_step", tol)
    assert [c.name for c in judged] == [c.name for c in unjudged]        # the plan does not move
    assert len(unjudged) == 5 and all(c.status == "passed" for c in judged)
    assert all(c.status == "not_judged" for c in unjudged)
    reason = unjudged[0].not_judged
    assert "beyond the largest NRMSE class 'one_degree'" in reason
    speed = float(re.search(r"peak abs\(dV/V\) ([0-9.]+) %", reason).group(1))
    assert speed == pytest.approx(100 * large.response_size["speed_rel"], rel=1e-2) and speed > 5.0


# --- the whole command line (JSBSim) ---------------------------------------------------------

USER_TEXT_LEAKS = re.compile(r"\bNone\b|<[A-Za-z_.]+ object at 0x|\barray\(|np\.float64|\bnan\b")


def repr_leaks(text: str) -> list[str]:
    """Python reprs in a text meant for a person."""
    return sorted({m.group(0) for m in USER_TEXT_LEAKS.finditer(text)})


def json_texts(doc) -> list[str]:
    """Every string of a JSON document's notes, reasons, messages and summaries."""
    out = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            if isinstance(v, str) and k in ("note", "notes", "reason", "message", "summary", "not_judged"):
                out.append(v)
            elif k == "notes" and isinstance(v, list):
                out += [x for x in v if isinstance(x, str)]
            else:
                out += json_texts(v)
    elif isinstance(doc, list):
        for v in doc:
            out += json_texts(v)
    return out


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "rq4verify.compare.cli", *map(str, args)],
                          capture_output=True, text=True, **kw)


@pytest.mark.slow
def test_run_at_5_deg_plans_the_default_checks_and_does_not_pass(tmp_path):
    """``run --amplitude-deg 5``: as many checks as the default run, every elevator NRMSE check not
    judged with its size, a non-zero exit; and no Python repr in its text, report or notes."""
    default = _cli("run", "--quiet", "--out", tmp_path / "default")
    large = _cli("run", "--quiet", "--amplitude-deg", 5, "--out", tmp_path / "large")
    assert default.returncode == 0, default.stderr[-3000:]
    assert large.returncode in (EXIT_CHECK_FAILED, EXIT_NOT_JUDGED), large.stderr[-3000:]
    d = json.loads((tmp_path / "default" / "summary.json").read_text())
    s = json.loads((tmp_path / "large" / "summary.json").read_text())
    assert s["n_checks"] == d["n_checks"] == len(d["checks"]) == len(s["checks"])
    assert [c["name"] for c in s["checks"]] == [c["name"] for c in d["checks"]]
    elevator = [c for c in s["checks"] if c["name"].startswith("time.elevator_")]
    assert len(elevator) == 10 and all(c["status"] == "not_judged" for c in elevator)
    assert all("peak abs(dV/V)" in c["not_judged"] for c in elevator)
    assert s["n_not_judged"] >= 10 and s["verdict"] in ("FAIL", "NOT JUDGED")
    line = large.stdout.splitlines()[0]
    assert re.match(r"(FAIL|NOT JUDGED): \d+ passed, \d+ failed, \d+ not judged of "
                    rf"{d['n_checks']} checks at mission \(10000 m, 320 kt TAS\)", line), line
    assert large.stderr.count("NOT JUDGED time.elevator_") == 10
    for folder in ("default", "large"):
        texts = [(tmp_path / folder / "report.md").read_text(), (tmp_path / folder / "report.html").read_text()]
        texts += json_texts(json.loads((tmp_path / folder / "summary.json").read_text()))
        assert not repr_leaks("\n".join(texts)), repr_leaks("\n".join(texts))
    assert not repr_leaks(large.stdout + large.stderr)


@pytest.mark.slow
def test_steps_at_5_deg_lists_every_elevator_check_as_not_judged(tmp_path):
    proc = _cli("steps", "--quiet", "--amplitude-deg", 5)
    assert proc.returncode == EXIT_NOT_JUDGED, proc.stderr[-2000:]
    assert "NOT JUDGED: 20 passed, 0 failed, 10 not judged of 30 checked channels at mission" in proc.stdout
    assert proc.stdout.count("NOT JUDGED\n") + proc.stdout.count("  NOT JUDGED") >= 10
    assert proc.stderr.count("NOT JUDGED time.elevator_") == 10
    allowed = _cli("steps", "--quiet", "--amplitude-deg", 5, "--allow-not-judged", "--json")
    assert allowed.returncode == EXIT_OK
    doc = json.loads(allowed.stdout)
    assert (doc["n_passed"], doc["n_failed"], doc["n_not_judged"]) == (20, 0, 10)
    assert allowed.stderr.count("NOT JUDGED time.elevator_") == 10
    assert not repr_leaks(proc.stdout + proc.stderr)


def test_fast_commands_print_no_python_repr(tmp_path, capsys):
    """No ``None`` or repr in the text and JSON notes of the commands that need no long JSBSim run."""
    bad = tmp_path / "ac.toml"
    from rq4verify.linear.aircraft_data import packaged_aircraft_bytes
    bad.write_text(packaged_aircraft_bytes("rq4a").decode().replace("Cn_beta = { value = 0.007",
                                                                    "Cn_beta = { value = 0.0071"))
    for args in (("linear",), ("linear", "--condition", "seed"), ("audit",), ("trim",),
                 ("linearize", "--aircraft", "navion"), ("linear", "--aircraft", bad)):
        from rq4verify.compare.cli import main   # in-process: the console script's entry point
        capsys.readouterr()
        assert main([str(a) for a in args]) == 0, (args, capsys.readouterr().err[-2000:])
        out, err = capsys.readouterr()
        assert main([str(a) for a in args] + ["--json"]) == 0
        texts = json_texts(json.loads(capsys.readouterr().out))
        assert not repr_leaks(out + err + "\n".join(texts)), (args, repr_leaks(out + err + "\n".join(texts)))
