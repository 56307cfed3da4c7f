"""``rq4-verify run --aircraft jsbsim:NAME`` (compare/runs/jsbsim_run.py): a fleet model's whole job
(slow) and the bad input it refuses."""

from __future__ import annotations

import json

import pytest

from rq4verify.compare.cli import EXIT_BAD_INPUT, main

pytestmark = pytest.mark.jsbsim
pytest.importorskip("rq4verify.nonlinear.jsbsim_model")


@pytest.mark.slow
def test_737_run_end_to_end(tmp_path, capsys):
    """The 737 at its cruise_init file: trim, extraction, FGLinearization, the designed steps
    through its commands against the bare airframe driven by the measured surfaces (its yaw
    damper left in), the linearity envelope; every check passes (measured: 23 of 23)."""
    out = tmp_path / "out"
    assert main(["run", "--aircraft", "jsbsim:737", "--out", str(out)]) == 0
    assert "PASS: 23 passed, 0 failed, 0 not judged of 23 checks" in capsys.readouterr().out
    d = json.loads((out / "summary.json").read_text())
    assert d["feedback"]["mode"].startswith("left in")
    assert d["feedback"]["loops"]["rudder"]["r"] == pytest.approx(-0.35, rel=1e-6)   # the yaw damper
    names = [c["name"] for c in d["checks"]]
    for surface, channels in (("elevator", ("u_mps", "alpha_deg", "theta_deg", "q_dps", "h_m")),
                              ("aileron", ("beta_deg", "p_dps", "r_dps", "phi_deg", "psi_deg")),
                              ("rudder", ("beta_deg", "p_dps", "r_dps", "phi_deg", "psi_deg"))):
        for ch in channels:
            assert f"time.{surface}_step.{ch}.nrmse" in names
    # the rudder the plant saw is the measured one (command less the damper's 0.35 r): its history
    # differs from the commanded step, and the comparison is driven by it
    rud = next(c for c in d["comparisons"] if c["surface"] == "rudder")
    assert "measured surfaces" in rud["label"] and rud["input_delay_steps"] == 0
    env = {(e["surface"], e["channel"]): e for e in d["linearity_envelope"]}
    assert len(env) == 15
    for e in env.values():
        lim1, lim3 = e["limits_deg"]["1%"], e["limits_deg"]["3%"]
        assert lim1 is None or lim3 is None or lim1 <= lim3        # the 3 % class holds at least as far
        assert e["tolerances"] == {"1%": 0.01, "3%": 0.03}
    assert env[("aileron", "p_dps")]["limits_deg"]["1%"] >= 0.3
    assert (out / "report.html").is_file() and "Linearity envelope" in (out / "report.md").read_text()


def test_run_on_a_model_whose_controls_cannot_be_driven_names_the_property(undrivable_root, capsys):
    """The generated RQ-4A without its pitch channel: exit 2 naming the pitch-trim command,
    nothing written."""
    out = undrivable_root / "out"
    code = main(["run", "--aircraft", "jsbsim:rq4a", "--jsbsim-root", str(undrivable_root), "--altitude-m", "10000",
                 "--speed-kt", "320", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert "'fcs/pitch-trim-cmd-norm'" in err and "Traceback" not in err
    assert not out.exists()


def test_run_refuses_the_sas_stage_on_a_jsbsim_model(capsys):
    assert main(["run", "--aircraft", "jsbsim:737", "--sas"]) == EXIT_BAD_INPUT
    assert "does not take --sas" in capsys.readouterr().err


@pytest.mark.slow
def test_steps_on_a_jsbsim_model_give_every_failed_channel_its_cause(tmp_path, capsys):
    """``steps --aircraft jsbsim:c172p --condition reset01``: the designed step on each surface as
    ``run`` flies it, without the envelope; 15 channels (measured: 11 pass, 4 fail), each failed
    one with a measured cause (the amplitude candidates are flown for a step that fails), and the
    histories and figures written."""
    out = tmp_path / "steps"
    code = main(["steps", "--aircraft", "jsbsim:c172p", "--condition", "reset01", "--json", "--out", str(out)])
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and doc["n_checks"] == 15 and doc["aircraft"] == "jsbsim:c172p"
    failed = [c["name"] for c in doc["checks"] if c["status"] == "failed"]
    assert failed and set(failed) == set(doc["causes"]), (failed, list(doc["causes"]))
    assert {c["surface"] for c in doc["comparisons"]} == {"elevator", "aileron", "rudder"}
    assert len(list(out.glob("*.csv"))) == 3 and (out / "steps.json").exists()


def _mirrored(response, steps_deg=(0.5, -0.49), t_end_s=10.0, window_end_s=8.0):
    """A designed step and its mirror (histories with a measured elevator and a q channel), and a
    comparison whose q channel has the linear response's peak-to-peak of the designed step."""
    from types import SimpleNamespace

    import numpy as np
    import pandas as pd

    from rq4verify.compare.runs.jsbsim_run import _Flown
    from rq4verify.compare.time.measured import SURFACE_COLUMN
    from rq4verify.linear.signals import InputSignal

    t = np.arange(0.0, t_end_s, 1.0 / 120.0)
    runs = [pd.DataFrame({"t_s": t, SURFACE_COLUMN["elevator"]: np.full_like(t, s), "q_dps": response(s, t)})
            for s in steps_deg]
    pp = float(np.ptp(response(steps_deg[0], t)[t <= window_end_s]))
    window = SimpleNamespace(end_s=window_end_s)
    comparison = SimpleNamespace(channels=[SimpleNamespace(channel="q_dps", peak_to_peak_linear=pp, window=window)])
    flown = _Flown("elevator", InputSignal.from_degrees("elevator", "step", steps_deg[0]), comparison, runs[0],
                   mirror=runs[1])
    return flown, comparison


def test_a_response_linear_in_the_input_has_no_amplitude_part():
    """Superposition: a response proportional to the measured surface step, its mirror matched to 2 %,
    leaves nothing (the division by each run's own measured step removes the mismatch)."""
    import numpy as np

    from rq4verify.compare.runs.jsbsim_run import _amplitude_causes
    flown, c = _mirrored(lambda s, t: s * (1.0 - np.exp(-t)) * np.cos(t))
    (cause,) = _amplitude_causes(flown, c)
    assert cause.kind == "amplitude" and cause.channels == ("q_dps",)
    assert cause.share == pytest.approx(0.0, abs=1e-12)


def test_a_quadratic_response_is_measured_as_its_even_part():
    """y = L s + Q s^2: half the difference per degree, times the step, is Q s^2 (even in s) --
    measured against the linear response's peak-to-peak over the window, not the record."""
    import numpy as np

    from rq4verify.compare.runs.jsbsim_run import _amplitude_causes
    shape = lambda t: 1.0 - np.exp(-t)                       # noqa: E731
    lin, quad, s = 2.0, 0.4, 0.5
    flown, c = _mirrored(lambda a, t: lin * a * shape(t) + quad * a * a * shape(t), steps_deg=(s, -s))
    (cause,) = _amplitude_causes(flown, c)
    t = np.arange(0.0, 8.0 + 1e-9, 1.0 / 120.0)
    expected = np.sqrt(np.mean((quad * s * s * shape(t)) ** 2)) / c.channels[0].peak_to_peak_linear
    assert cause.share == pytest.approx(expected, rel=1e-9)
    assert f"{100 * expected:.2f} %" in cause.text and "(measured elevator -0.5 deg against +0.5 deg)" in cause.text


def _scaled(nonlinear, linear, steps_deg=(0.1, 0.0101), t_end_s=14.0, window_end_s=12.0):
    """The designed step and its copy at about a tenth (comparisons with a measured aileron, a
    nonlinear and a linear p channel), no mirror."""
    from types import SimpleNamespace

    import numpy as np
    import pandas as pd

    from rq4verify.compare.runs.jsbsim_run import _Flown
    from rq4verify.compare.time.measured import SURFACE_COLUMN
    from rq4verify.linear.signals import InputSignal

    t = np.arange(0.0, t_end_s, 1.0 / 120.0)
    frames = [(pd.DataFrame({"t_s": t, SURFACE_COLUMN["aileron"]: np.full_like(t, s), "p_dps": nonlinear(s, t)}),
               pd.DataFrame({"t_s": t, "p_dps": linear(s, t)})) for s in steps_deg]
    pp = float(np.ptp(linear(steps_deg[0], t)[t <= window_end_s]))
    window = SimpleNamespace(end_s=window_end_s)
    channels = [SimpleNamespace(channel="p_dps", peak_to_peak_linear=pp, window=window)]
    big, small = (SimpleNamespace(channels=channels, nonlinear=n, linear=lin) for n, lin in frames)
    flown = _Flown("aileron", InputSignal.from_degrees("aileron", "step", steps_deg[0]), big, frames[0][0],
                   scaled=small)
    return flown, big


def test_a_linear_model_error_is_proportional_and_has_no_homogeneity_part():
    """A wrong linear model (its gain 5 % off, its time constant 10 % off) against a linear flight:
    its error per degree is the same at both sizes, so nothing is measured, however large the
    NRMSE is."""
    import numpy as np

    from rq4verify.compare.runs.jsbsim_run import _amplitude_causes
    flown, c = _scaled(lambda s, t: 3.0 * s * (1.0 - np.exp(-t / 0.5)),
                       lambda s, t: 3.15 * s * (1.0 - np.exp(-t / 0.55)))
    (cause,) = _amplitude_causes(flown, c)
    assert cause.kind == "amplitude" and cause.channels == ("p_dps",)
    assert cause.share == pytest.approx(0.0, abs=1e-12)
    assert "at +0.1 deg and at +0.0101 deg (the step at 1/10)" in cause.text


def test_an_odd_nonlinearity_the_mirror_misses_is_measured_by_the_scaled_step():
    """y = L s + N s|s| (odd: the mirror's half-difference is zero) against the linear L s: the
    two errors per degree differ by N (s - s_small), so the share is that times the designed step s,
    RMS over the window, against the linear peak-to-peak; the mirror measures nothing."""
    import numpy as np

    from rq4verify.compare.runs.jsbsim_run import _amplitude_causes, _homogeneity_causes
    shape = lambda t: 1.0 - np.exp(-t)                       # noqa: E731
    L, N, s, s_small = 2.0, 0.3, 0.1, 0.0101
    flown, c = _scaled(lambda a, t: (L * a + N * a * abs(a)) * shape(t), lambda a, t: L * a * shape(t),
                       steps_deg=(s, s_small))
    (cause,) = _homogeneity_causes(flown, c)
    t = np.arange(0.0, 12.0 + 1e-9, 1.0 / 120.0)
    expected = np.sqrt(np.mean((N * (s - s_small) * s * shape(t)) ** 2)) / c.channels[0].peak_to_peak_linear
    assert cause.share == pytest.approx(expected, rel=1e-9)
    assert f"{100 * expected:.2f} %" in cause.text
    mirror = flown.history.assign(p_dps=-flown.history["p_dps"],
                                  **{"aileron_deg": -flown.history["aileron_deg"]})
    import dataclasses
    mirrored = dataclasses.replace(flown, mirror=mirror)
    shares = {("mirror" if "mirrored" in x.text else "scaled"): x.share for x in _amplitude_causes(mirrored, c)}
    assert shares["mirror"] == pytest.approx(0.0, abs=1e-12) and shares["scaled"] == pytest.approx(expected)


def test_a_scaled_step_that_did_not_move_or_moved_the_other_way_gives_no_candidate():
    import numpy as np

    from rq4verify.compare.runs.jsbsim_run import _homogeneity_causes
    for small in (0.0, -0.01):
        flown, c = _scaled(lambda s, t: s * np.ones_like(t), lambda s, t: s * np.ones_like(t), steps_deg=(0.1, small))
        assert _homogeneity_causes(flown, c) == []


def test_no_mirror_or_a_mirror_that_did_not_move_gives_no_candidate():
    import numpy as np

    from rq4verify.compare.runs.jsbsim_run import _Flown, _amplitude_causes
    flown, c = _mirrored(lambda s, t: s * np.ones_like(t), steps_deg=(0.5, 0.0))
    assert _amplitude_causes(flown, c) == []
    assert _amplitude_causes(_Flown("elevator", flown.command, c, flown.history), c) == []


def test_sas_on_a_jsbsim_model_says_how_to_design_on_its_derivatives(capsys):
    assert main(["sas", "--aircraft", "jsbsim:737"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "rq4-verify derive --aircraft jsbsim:737 --out model.toml" in err and "Traceback" not in err


@pytest.mark.slow
def test_a_model_without_a_dutch_roll_keeps_its_lateral_steps_not_judged(tmp_path, capsys):
    """The XB-70 at 9000 m, 311.5 kt (the fleet's cruise point): its extracted lateral model has two
    real roots where the Dutch roll would be, so nothing sizes the lateral windows: the aileron and
    rudder steps are not flown and their 10 channels are not judged, with that reason (exit 3);
    the rest of the job runs (was: exit 2 for the whole model)."""
    out = tmp_path / "out"
    code = main(["run", "--aircraft", "jsbsim:XB-70", "--altitude-m", "9000", "--speed-kt", "311.5",
                 "--out", str(out)])
    assert code == 3
    d = json.loads((out / "summary.json").read_text())
    lateral = [c for c in d["checks"] if c["name"].startswith(("time.aileron_step.", "time.rudder_step."))]
    assert len(lateral) == 10
    assert all("amplitude is not designed: the lateral model has no Dutch roll" in c["not_judged"]
               for c in lateral)
    assert any(c["name"].startswith("jsbsim_linearization.") for c in d["checks"])
