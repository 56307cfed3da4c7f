"""Where the linear and nonlinear sides meet: comparisons, runs, reports and the CLI.

The rooms, bottom to top (docs/architecture.md: what each holds and what it may import):

* :mod:`.io`, :mod:`.constants` -- JSON output; stage names and amplitude limits;
* :mod:`.flying` -- the plan of JSBSim records and the executors they fly on;
* :mod:`.time`, :mod:`.frequency`, :mod:`.linearization`, :mod:`.jsbsim_linearization` --
  analysis: time-domain runs against the linear model (NRMSE, windows, gains, ERA), multisine
  sweeps, H1 estimates and Bode fits, JSBSim's linearization against the analytic model, and
  a JSBSim model's three linear models (extraction, FGLinearization, its rigid-body form);
* :mod:`.reference` -- the seed report's tables reproduced;
* :mod:`.experiments` -- what is flown: steps, rates, amplitudes, identification experiments;
* :mod:`.verdicts` -- where a measurement meets a tolerance: ``Check``, the tolerances;
* :mod:`.runs` -- the jobs: the main job, SAS, sweeps, batches, uncertainty (data only);
* :mod:`.report` -- everything that draws or writes documents;
* :mod:`.cli`, :mod:`.commands` -- the ``rq4-verify`` command line.

The public entry points are re-exported by :mod:`rq4verify`.
"""
