"""``hilbench calibrate``: fit model parameters to bench and field records (issue 10).

* :mod:`~hilbench.calibrate.fitparams` — ``--fit KEY.PATH[=LO:HI]``: key paths as in
  ``hilbench sweep``, start values from the scenario's config, bounds;
* :mod:`~hilbench.calibrate.records` — records: a ``signals.csv`` (``--map`` for other names
  and units), a CAN trace with a DBC, a session folder, a YAML of scalar field results;
* :mod:`~hilbench.calibrate.model` — one simulation of the scenario with given parameter
  values (valve test, closed loop or model only), in memory;
* :mod:`~hilbench.calibrate.residuals` — record vs simulation on the record's time base;
* :mod:`~hilbench.calibrate.fit` — bounded least squares (scipy, trust-region reflective),
  parallel finite-difference Jacobian, covariance, identifiability;
* :mod:`~hilbench.calibrate.outputs` — ``calibration.json``, ``calibrated.yaml``;
* :mod:`~hilbench.calibrate.page` — ``calibration.html``;
* :mod:`~hilbench.calibrate.study` — ``calibration.yaml`` (records, fits, weights, windows);
* :mod:`~hilbench.calibrate.uncertainty` — ``hilbench sim --uncertainty``: the fitted
  covariance propagated to the summary metrics by sampling.
"""
