"""The per-cycle signals.csv line equals what Samples.columns + np.savetxt give (byte for byte),
and the compiled cell printer prints what Python's ``%.9g`` prints."""

from __future__ import annotations

import numpy as np

from hilbench.runtime.row_kernels import CELL_MAX, _g9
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


def _g9_text(v: float) -> str | None:
    out, digits = np.zeros(CELL_MAX, np.uint8), np.zeros(9, np.uint8)
    n = _g9(v, out, 0, digits)
    return None if n < 0 else out[:n].tobytes().decode("ascii")


def test_compiled_cells_print_what_percent_g_prints():
    """Every magnitude, sign, integer, tie-prone eighth and edge value: the kernel's text is
    Python's ``%.9g`` or a refusal (then Python prints it); refusals stay rare."""
    rng = np.random.default_rng(11)
    vals = np.concatenate(
        [
            10 ** rng.uniform(-35.9, 51.9, 40_000) * rng.choice([-1.0, 1.0], 40_000),
            rng.integers(-(10**10), 10**10, 5_000).astype(float),
            rng.integers(-4000, 4000, 5_000) / 8.0,
            rng.normal(0.0, 1e5, 5_000),
            [0.0, -0.0, np.nan, np.inf, -np.inf, 1e-5, 1e-4, 99999999.95, 123456789.0, 1234567890.0, 0.1, 1e9],
            [1e8, 9.999999995e-5, 101325.0, 5e-324, 1e300, -1e-300, 2.5e-14, 9.99999999e29, 1e-20, -3.3e-17],
        ]
    )
    refused = 0
    for v in vals.tolist():
        text = _g9_text(v)
        if text is None:
            refused += 1
            continue
        assert text == "%.9g" % v, v  # noqa: UP031  # the printf form np.savetxt uses
    assert refused < 0.01 * vals.size  # the out-of-range edge values and true ties, not a fallback for all
    assert _g9_text(1e-20) == "1e-20" and _g9_text(-3.3e-17) == "-3.3e-17"  # small residuals: compiled


def test_refused_rows_are_printed_by_python():
    """Cells the kernel refuses (a tie at the 10th digit, extreme magnitudes; first, middle and last
    column) are printed by Python at their place: the line is still the '%.9g' text."""
    s = Samples(16)
    s.y[:] = 1.0
    s.extra[:] = 2.0
    s.y[0, 0] = 1234567.125  # 10 significant digits ending in 5: a rounding tie at 9 digits
    s.y[1, 0] = 1e-300
    s.y[1, 5] = -1e60
    s.extra[2, :] = 5e-324
    s.n = 3
    f = RowFormatter(s)
    names, data = s.columns()
    assert _g9_text(1234567.125) is None and _g9_text(1e-300) is None and _g9_text(5e-324) is None
    assert "".join(f.line(i) for i in range(s.n)) == csv_rows(data)


def test_samples_row_kernel_equals_the_numpy_expressions():
    """Samples.add (compiled) stores what the numpy expressions of the columns give, value for value."""
    from types import SimpleNamespace

    from hilbench.physics import train as tr
    from hilbench.runtime.pc import MODE_EMERGENCY, S_EXHAUST, S_INLET, S_TARGET, S_V1, S_WSP

    rng = np.random.default_rng(5)
    s = Samples(4)
    for i, mode in enumerate((1.0, float(MODE_EMERGENCY), 0.0)):
        status = rng.normal(0.0, 300.0, (6, 8))
        status[:, S_WSP] = [0.0, 1.0, 2.0, 3.0, 4.0, 0.5]
        pc = SimpleNamespace(
            y=rng.normal(0.0, 1e4, tr.N_Y),
            bc_prev=rng.uniform(P_ATM_PA, 6e5, 6),
            status=status,
            ebrake_cmd=rng.uniform(0.0, 8e4, 3),
            command=(mode, 0.7, 1.0),
        )
        s.add(pc, 1.3)
        e = s.extra[i]
        assert np.array_equal(s.y[i], pc.y)
        assert np.array_equal(e[0:6], (pc.bc_prev - P_ATM_PA) / 1e3)
        assert np.array_equal(e[6:30], status[:, [S_V1, S_TARGET, S_INLET, S_EXHAUST]].T.ravel())
        assert list(e[30:36]) == [0.0, 1.0, 1.0, 1.0, 0.0, 0.0]
        assert np.array_equal(e[36:39], pc.ebrake_cmd / 1e3)
        assert e[39] == (1.3 if mode == MODE_EMERGENCY else 0.7)
    assert s.n == 3


def test_a_sessions_streamed_signals_equal_the_whole_table_writer(tmp_path):
    """signals.csv of a lock-step session (compiled lines, streamed per flush) is byte for byte what
    the whole-table writer (np.savetxt '%.9g' of Samples.columns) gives for the same samples."""
    import dataclasses

    from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR
    from hilbench.runtime.bench import load_bench
    from hilbench.runtime.command import load_run_spec
    from hilbench.runtime.session import Session

    bench = load_bench(DEFAULT_CONFIG)
    spec = load_run_spec(SCENARIO_DIR / "ep_compound_45kmh.yaml", bench.control)
    session = Session(bench, dataclasses.replace(spec, time_limit_s=1.5), lockstep=True, out_dir=tmp_path)
    session.run()
    names, data = session.samples.columns()
    assert data.shape[0] == session.cycles > 100
    assert (tmp_path / "signals.csv").read_text() == ",".join(names) + "\n" + csv_rows(data)
