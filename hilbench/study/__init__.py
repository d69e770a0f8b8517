"""Parameter studies and test campaigns at scale (``hilbench study``, ``hilbench campaign``).

:mod:`~hilbench.study.spec` (study files) → :mod:`~hilbench.study.design` (seeded runs) →
:mod:`~hilbench.study.engine` (chunks, local or Dask, resume) → :mod:`~hilbench.study.chunk`
(one task: :mod:`~hilbench.study.variants` builds, :mod:`~hilbench.study.kernel` steps the
chunk together, :mod:`~hilbench.study.metrics` computes the report's figures) →
:mod:`~hilbench.study.results` (``results.parquet``) → :mod:`~hilbench.study.report`
(``report.html``), :mod:`~hilbench.study.keep` (kept run folders),
:mod:`~hilbench.study.campaign` (type-test matrices), :mod:`~hilbench.study.sweep` (``hilbench sweep``:
``--set`` axes as a grid study).
"""
