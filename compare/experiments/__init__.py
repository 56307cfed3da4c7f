"""What is flown: the experiment design of every JSBSim record, derived from the aircraft.

* :mod:`.rules` -- the step and output-rate rules (integration steps, output rates, the
  integrator's start-up frames), each value a :class:`~.rules.Derived` with its reason;
* :mod:`.experiment` -- the one :class:`~.experiment.Experiment` type (a doublet, then an ERA
  fit), open loop and closed loop;
* :mod:`.amplitudes` -- the one amplitude policy (open- and closed-loop runs) and the accepted range;
* :mod:`.design` -- :func:`~.design.design_experiments`: all of it for one aircraft and condition;
* :mod:`.closed_loop` -- the SAS runs' step, doublets and loop-break excitation;
* :mod:`.plans` -- the record planners (steps and ramps, identification, frequency sweeps).
"""
