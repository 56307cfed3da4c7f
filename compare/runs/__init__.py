"""Running validations: the main job, its stages, trim sweeps, batches and the executors.

* :mod:`.pipeline` -- the main job (:func:`run_validation`), data only;
* :mod:`.stages` -- trim, linearization, time- and frequency-domain records and checks;
* :mod:`.records` -- the plan of independent JSBSim records, flown (in parallel) and
  analysed where flown (:func:`fly_records`);
* :mod:`.sweep` -- trim sweeps over an altitude x speed grid (:func:`run_sweep`),
  with :mod:`.ranges` (grid axes), :mod:`.source` (a data file and its hash) and
  :mod:`.points` (point keys, results and the resumable store);
* :mod:`.batch` -- a list of validation cases from a TOML file (:func:`run_batch`);
* :mod:`.executor` -- in this process, local processes or a Dask cluster.

The report layer (:mod:`rq4verify.compare.report`) writes what these return.
"""
