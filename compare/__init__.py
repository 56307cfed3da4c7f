"""Where the linear and nonlinear sides meet: comparisons, runs, reports and the CLI.

The rooms, bottom to top; a room imports only the rooms below it (docs/architecture.md, checked
by tests/test_layout.py):

* :mod:`.io`, :mod:`.constants` -- JSON output; stage names and amplitude limits;
* :mod:`.time`, :mod:`.frequency`, :mod:`.linearization`, :mod:`.jsbsim_linearization` --
  analysis, measurements only: time-domain runs against the linear model (NRMSE, windows,
  gains, ERA), multisine sweeps, H1 estimates and Bode fits, broken loops, JSBSim's
  linearizations against the analytic model;
* :mod:`.flying` -- the plan of JSBSim records and the executors they fly on;
* :mod:`.verdicts` -- where a measurement meets a tolerance: ``Check``, the tolerances, the rules;
* :mod:`.reference` -- the seed report's tables reproduced;
* :mod:`.experiments` -- what is flown: steps, rates, amplitudes, experiments, record plans;
* :mod:`.runs` -- the jobs (plan -> fly -> analyse -> judge -> result): the main job, SAS,
  sweeps, batches, uncertainty, the stand-alone flights and sweeps (data only);
* :mod:`.report` -- everything that draws or writes documents;
* :mod:`.commands`, :mod:`.cli` -- the ``rq4-verify`` command line.

The public entry points are re-exported by :mod:`rq4verify`.
"""
