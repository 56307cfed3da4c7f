"""Verdicts: where a measurement meets a tolerance (the only room that judges).

* :mod:`.tolerances` -- the one typed reader of ``compare/data/tolerances.toml`` (and of a
  user's partial file merged over it);
* :mod:`.checks` -- :class:`Check`, one verified quantity, and the generic rules
  (:func:`~.checks.within`, relative and absolute checks);
* :mod:`.modes` -- trim, linearization, closed-loop and identified modes, integrator bias,
  a JSBSim model's extraction against its FGLinearization;
* :mod:`.time` -- NRMSE of the time-domain runs, open and closed loop (and the size classes and
  windows they are measured with);
* :mod:`.frequency` -- Bode magnitude and phase, Bode-fit modes, broken-loop margins (and the
  lines a comparison keeps);
* :mod:`.sas` -- the SAS design's targets, the XML read back, flying-qualities levels.
"""
