"""The public API: rq4verify.__all__, lazily loaded, and its documented example."""

import doctest
import subprocess
import sys

import rq4verify


def test_import_lists_the_api_without_jsbsim_or_pyplot(tmp_path):
    """From another directory: the API is listed, and importing it loads neither JSBSim nor pyplot."""
    code = ("import sys, rq4verify as r; print(len(r.__all__), 'run_validation' in r.__all__, "
            "'jsbsim' in sys.modules, 'matplotlib.pyplot' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    n, has_main, jsbsim, pyplot = out.stdout.split()
    assert int(n) == len(rq4verify.__all__) and has_main == "True"
    assert (jsbsim, pyplot) == ("False", "False")


def test_every_public_name_resolves():
    for name in rq4verify.__all__:
        assert getattr(rq4verify, name) is not None, name
    assert set(rq4verify.__all__) <= set(dir(rq4verify))


def test_the_api_names_the_project_objects():
    from rq4verify.compare.runs.pipeline import run_validation
    from rq4verify.nonlinear.runner import Simulator
    from rq4verify.linear.model import trim_analytic
    from rq4verify.nonlinear.trim import trim_in_jsbsim

    assert rq4verify.run_validation is run_validation
    assert rq4verify.Simulator is Simulator and rq4verify.trim_in_jsbsim is trim_in_jsbsim
    assert rq4verify.trim_analytic is trim_analytic and not hasattr(rq4verify, "trim")
    assert issubclass(rq4verify.DataFileError, (rq4verify.Rq4VerifyError, ValueError))


def test_module_docstring_example():
    result = doctest.testmod(rq4verify, verbose=False)
    assert result.attempted >= 1 and result.failed == 0


def test_unknown_name_is_an_attribute_error():
    import pytest

    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        rq4verify.nope  # noqa: B018
