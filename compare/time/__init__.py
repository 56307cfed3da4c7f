"""Time-domain comparison: JSBSim runs against the linear model flown the same way.

* :mod:`.simulation` -- the linear model at JSBSim's trim, sampled like a JSBSim run
  (:func:`linear_response`);
* :mod:`.windows` -- comparison windows from the physics (phugoid, Dutch roll, small angles);
* :mod:`.metrics` -- per-channel agreement (NRMSE, peaks, steady values): :func:`compare_run`;
* :mod:`.gains` -- static gains against long runs, or why they cannot be reached;
* :mod:`.envelope` -- NRMSE against amplitude: where each channel leaves its class;
* :mod:`.steps` -- the report's steps and ramps on every surface (:func:`fly_steps`);
* :mod:`.modefit` -- modes identified from free responses (ERA) against the eigenvalues;
* :mod:`.companion` -- the linear model stepped as JSBSim's integrators step it: the
  discrete roots a run shows (the integrator bias and its prediction).

JSBSim is imported only inside the functions that fly (``fly_steps``,
``identify_modes_nonlinear``); the modules import without it.
"""
