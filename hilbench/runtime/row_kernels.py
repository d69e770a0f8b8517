"""Compiled per-cycle work of the session's sample rows: the row itself and its signals.csv text.

* :func:`samples_row` fills one row of :class:`~hilbench.runtime.session.Samples` (train
  outputs ``y`` and the 40 BCU-side columns) from the PC's arrays — the numpy expressions
  it replaces, element by element in the same order (one call instead of a dozen small
  numpy operations).
* :func:`row_text` writes one signals.csv line into a byte buffer: each column is one
  stored value ``x`` as ``(x − P)·k`` (:class:`~hilbench.runtime.signal_rows.RowFormatter`'s
  row map), printed as Python's ``"%.9g" % v`` prints it — the same characters, tested
  against it.  The nine significant digits come from one correctly rounded float64
  product (or quotient) by one or two exact powers of ten, so they are exact unless the product
  lies within 1e-6 of a rounding tie; there, and for magnitudes outside [1e-36, 1e52)
  (more than two roundings), the kernel refuses the cell and the caller prints that cell
  with ``%`` in Python.  nan/inf/−0 print as ``nan``/``inf``/``-0``.

No clock or I/O here; the caller owns the buffer and writes it to the file.
"""

from __future__ import annotations

import math

import numpy as np

from hilbench.jit import njit
from hilbench.units import P_ATM_PA

__all__ = ["samples_row", "row_text", "CELL_MAX", "POW10"]

CELL_MAX = 17
"""Longest cell the kernel writes, separator included (``-1.23456789e+29,``)."""
POW10 = np.array([10.0**n for n in range(23)])
"""Exact float64 powers of ten (10**22 is the last exact one)."""
_LO, _HI = 1e-36, 1e52  # |v| range scaled by at most two exact powers of ten: 8 - X in [-43, 44]
_TIE = 1e-6  # two roundings move t < 1e9 by < 2.3e-7: a product this close to .5 may round either way
_DIG3 = np.array([[48 + i // 100, 48 + i // 10 % 10, 48 + i % 10] for i in range(1000)], np.uint8)
"""ASCII digits of 000..999."""


@njit(cache=True)
def samples_row(
    y_out: np.ndarray,
    e_out: np.ndarray,
    y: np.ndarray,
    bc_prev_pa: np.ndarray,
    status: np.ndarray,
    blocks: np.ndarray,
    wsp: int,
    ebrake_n: np.ndarray,
    brake_value: float,
) -> None:
    """One sample row: ``y_out[:] = y``; ``e_out`` the BCU-side columns (see ``Samples.add``)."""
    for j in range(y.shape[0]):
        y_out[j] = y[j]
    nb = bc_prev_pa.shape[0]
    for b in range(nb):
        e_out[b] = (bc_prev_pa[b] - P_ATM_PA) / 1e3
    for j in range(blocks.shape[0]):  # V1, target, inlet, exhaust: one block of the six bogies each
        for b in range(nb):
            e_out[nb + j * nb + b] = status[b, blocks[j]]
    base = nb + blocks.shape[0] * nb
    for b in range(nb):
        w = status[b, wsp]
        e_out[base + b] = 1.0 if (w >= 1.0 and w <= 3.0) else 0.0
    base += nb
    for c in range(ebrake_n.shape[0]):
        e_out[base + c] = ebrake_n[c] / 1e3
    e_out[base + ebrake_n.shape[0]] = brake_value


@njit(cache=True, inline="always")
def _put3(out: np.ndarray, pos: int, c0: int, c1: int, c2: int) -> int:
    out[pos] = c0
    out[pos + 1] = c1
    out[pos + 2] = c2
    return pos + 3


@njit(cache=True, inline="always")
def _scaled(a: float, k: int) -> float:
    """``a · 10**k`` with at most two roundings (|k| ≤ 44: by exact powers of ten)."""
    if k > 22:
        t = (a * POW10[22]) * POW10[k - 22]
    elif k >= 0:
        t = a * POW10[k]
    elif k >= -22:
        t = a / POW10[-k]
    else:
        t = (a / POW10[22]) / POW10[-k - 22]
    return float(t)


@njit(cache=True, inline="always")
def _g9(v: float, out: np.ndarray, pos: int, digits: np.ndarray) -> int:
    """``"%.9g" % v`` at ``out[pos:]``; the position after it, or −1 (Python must print it)."""
    if v != v:
        return _put3(out, pos, 110, 97, 110)  # nan
    neg = math.copysign(1.0, v) < 0.0
    a = abs(v)
    if neg:
        out[pos] = 45  # '-'
        pos += 1
    if a == 0.0:
        out[pos] = 48
        return pos + 1
    if a == math.inf:
        return _put3(out, pos, 105, 110, 102)  # inf
    if not (_LO <= a < _HI):
        return -1
    x = int(math.floor(math.log10(a)))
    for _ in range(2):  # log10 may be off by one next to a power of ten
        t = _scaled(a, 8 - x)
        if t < 1e8:
            x -= 1
        elif t >= 1e9:
            x += 1
        else:
            break
    t = _scaled(a, 8 - x)
    if not (1e8 <= t < 1e9):
        return -1
    f = math.floor(t)
    frac = t - f  # exact: t < 2**30
    if abs(frac - 0.5) < _TIE:
        return -1
    n = int(f) + (1 if frac > 0.5 else 0)
    if n >= 1_000_000_000:
        n //= 10
        x += 1
    q1 = n // 1_000_000  # three groups of three digits from a table: two divisions, not nine
    r = n - q1 * 1_000_000
    q2 = r // 1000
    q3 = r - q2 * 1000
    for i in range(3):
        digits[i] = _DIG3[q1, i]
        digits[3 + i] = _DIG3[q2, i]
        digits[6 + i] = _DIG3[q3, i]
    nd = 9
    while digits[nd - 1] == 48:  # trailing zeros (n > 0: the first digit is not 0)
        nd -= 1
    if -4 <= x < 9:  # fixed notation, trailing zeros (and a bare point) removed
        if x >= 0:
            for i in range(x + 1):
                out[pos] = digits[i] if i < nd else 48
                pos += 1
            if nd > x + 1:
                out[pos] = 46
                pos += 1
                for i in range(x + 1, nd):
                    out[pos] = digits[i]
                    pos += 1
        else:
            out[pos] = 48
            out[pos + 1] = 46
            pos += 2
            for _ in range(-x - 1):
                out[pos] = 48
                pos += 1
            for i in range(nd):
                out[pos] = digits[i]
                pos += 1
        return pos
    out[pos] = digits[0]
    pos += 1
    if nd > 1:
        out[pos] = 46
        pos += 1
        for i in range(1, nd):
            out[pos] = digits[i]
            pos += 1
    out[pos] = 101  # 'e'
    out[pos + 1] = 45 if x < 0 else 43
    pos += 2
    e = -x if x < 0 else x
    if e >= 100:
        out[pos] = 48 + e // 100
        pos += 1
    out[pos] = 48 + (e // 10) % 10
    out[pos + 1] = 48 + e % 10
    return pos + 2


@njit(cache=True)
def row_text(
    y: np.ndarray,
    extra: np.ndarray,
    src: np.ndarray,
    p: np.ndarray,
    k: np.ndarray,
    out: np.ndarray,
    pos: int,
    digits: np.ndarray,
    refused: np.ndarray,
) -> int:
    """Line of one sample row (``y``, ``extra``: its stored values) at ``out[pos:]``, comma-separated,
    newline-terminated; returns the position after it.

    Column ``c`` is ``(x − p[c]) · k[c]`` of ``x`` = stored value ``src[c]`` (``y`` then ``extra``).
    A cell the kernel refuses is left out: ``refused[0]`` counts them, ``refused[1 + 2r]`` is the
    byte position its text belongs at and ``refused[2 + 2r]`` its column (the caller prints it).
    ``out`` must hold ``CELL_MAX`` bytes per column from ``pos``; ``refused`` 1 + 2 per column."""
    ny = y.shape[0]
    n = src.shape[0]
    refused[0] = 0
    for c in range(n):
        s = src[c]
        x = y[s] if s < ny else extra[s - ny]
        end = _g9((x - p[c]) * k[c], out, pos, digits)
        if end < 0:
            r = refused[0]
            refused[1 + 2 * r] = pos
            refused[2 + 2 * r] = c
            refused[0] = r + 1
        else:
            pos = end
        out[pos] = 44 if c < n - 1 else 10
        pos += 1
    return pos
