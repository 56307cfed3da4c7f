"""Verdicts: where a measurement meets a tolerance.

* :mod:`.tolerances` -- the one typed reader of ``compare/data/tolerances.toml``;
* :mod:`.checks` -- :class:`Check`, one verified quantity, and its generic rules;
* :mod:`.stages` -- the main job's checks: trim, linearization, time and frequency domain.
"""
