"""Where the linear and nonlinear sides meet: comparisons, runs, reports and the CLI.

* :mod:`.linearization` -- JSBSim's linearization against the analytic model;
* :mod:`.time` -- time-domain runs against the linear model (NRMSE, windows, gains, ERA);
* :mod:`.frequency` -- multisine sweeps, H1 estimates and Bode fits;
* :mod:`.reference` -- the seed report's tables reproduced;
* :mod:`.runs` -- the main job, sweeps, batches and their executors (data only);
* :mod:`.report` -- everything that draws or writes documents;
* :mod:`.constants`, :mod:`.tolerances`, :mod:`.checks`, :mod:`.io` -- shared names, the one
  tolerance reader, pass/fail checks, JSON output;
* :mod:`.cli`, :mod:`.commands` -- the ``rq4-verify`` command line.

The public entry points are re-exported by :mod:`rq4verify`.
"""
