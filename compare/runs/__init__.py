"""The jobs: plan -> fly -> analyse -> judge -> result (data only; the report writes them).

* :mod:`.pipeline` -- the main job (:func:`run_validation`);
* :mod:`.sas` -- the stability-augmentation job (:func:`run_sas`): a SAS designed on the
  linear model, written into the JSBSim FCS and verified there;
* :mod:`.sweep` -- trim sweeps over an altitude x speed grid (:func:`run_sweep`),
  with :mod:`.ranges` (grid axes), :mod:`.source` (a data file and its hash),
  :mod:`.points` (point keys, results and the resumable store) and :mod:`.fixed_gain`
  (a fixed-gain SAS over the grid);
* :mod:`.batch` -- a list of validation cases from a TOML file (:func:`run_batch`);
* :mod:`.uncertainty` -- the Monte Carlo over the derivatives' uncertainty.

The report layer (:mod:`rq4verify.compare.report`) writes what these return.
"""
