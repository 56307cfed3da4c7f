"""Flying records: the plan of independent JSBSim records and where they run.

* :mod:`.records` -- a :class:`RecordSpec` per record, flown (in parallel) and analysed
  in the worker that flew it (:func:`fly_records`);
* :mod:`.executor` -- in this process, on local processes or on a Dask cluster
  (:func:`run_tasks`).
"""
