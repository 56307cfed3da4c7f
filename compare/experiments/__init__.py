"""What is flown: the experiment design of every JSBSim record, derived from the aircraft.

* :mod:`.design` -- integration steps, output rates, fit starts, the identification
  experiments and the input amplitudes of the open-loop runs (:func:`design_experiments`);
* :mod:`.closed_loop` -- the closed-loop (SAS) identification experiments and step;
* :mod:`.closed_loop_time` -- the closed-loop steps and doublets and their amplitudes.
"""
