"""The per-cycle signals.csv line equals what Samples.columns + np.savetxt give (byte for byte)."""

from __future__ import annotations

import numpy as np

from hilbench.runtime.session import Samples
from hilbench.runtime.signal_rows import RowFormatter
from hilbench.sim.outputs import csv_rows
from hilbench.units import P_ATM_PA


def test_lines_equal_the_whole_table():
    s = Samples(64)
    rng = np.random.default_rng(7)
    s.y[:] = rng.normal(0.0, 1e5, s.y.shape)
    s.extra[:] = rng.normal(0.0, 100.0, s.extra.shape)
    s.y[3] = P_ATM_PA  # at atmosphere: the gauge columns are exactly 0, not 1e-14
    s.y[4] = -0.0
    s.n = 64
    f = RowFormatter(s)
    names, data = s.columns()
    assert f.names == names
    assert "".join(f.line(i) for i in range(s.n)) == csv_rows(data)
