"""``hilbench.jit.f64_rows``: a kernel without reference counting writes a caller's array by address."""

from __future__ import annotations

import numpy as np

from hilbench.jit import f64_rows, njit


@njit(_nrt=False)
def _fill(address: int, rows: int, cols: int) -> float:
    a = f64_rows(address, rows, cols)
    total = 0.0
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            total += a[i, j]  # what was there
            a[i, j] = 10.0 * i + j
    return total


def test_rows_by_address_read_and_write_the_callers_array() -> None:
    a = np.ones((5, 3))
    before = float(a.sum())
    assert _fill(a.ctypes.data, 5, 3) == before
    np.testing.assert_array_equal(a, 10.0 * np.arange(5)[:, None] + np.arange(3)[None, :])


def test_rows_by_address_take_the_row_stride_from_the_column_count() -> None:
    a = np.zeros((4, 6))
    _fill(a[1:].ctypes.data, 2, 6)  # rows 1 and 2 of a (C order: row stride 6 × 8 bytes)
    expected = np.zeros((4, 6))
    expected[1:3] = 10.0 * np.arange(2)[:, None] + np.arange(6)[None, :]
    np.testing.assert_array_equal(a, expected)
