"""Decimal text of many numbers at once (numpy): the CSV cells and time column of a block of rows.

A number is given as its magnitude ``A`` (a non-negative integer), its number of decimals ``N``
and its sign: the text is ``-`` if negative, the digits of ``A // 10**N``, and for ``N > 0`` a
point and the ``N`` digits of ``A % 10**N`` (zero-padded) - what ``format(A / 10**N, f".{N}f")``
prints for an exact decimal, and ``format(A, "d")`` for ``N = 0``.  The digits are written one
position at a time over the whole block (at most 19 passes), not one number at a time.
"""

from __future__ import annotations

import numpy as np

_ZERO = ord("0")
_MINUS = ord("-")
_POINT = ord(".")
_POW10 = np.array([10**j for j in range(19)], dtype=np.int64)
MAX_MAGNITUDE = 10**18 - 1
"""Largest magnitude written (int64 digits)."""


def int_digits(a: np.ndarray) -> np.ndarray:
    """Digits of each non-negative int64 ``a`` (1 for 0)."""
    return np.searchsorted(_POW10[1:], a, side="right").astype(np.int64) + 1


def fixed_text(
    magnitude: np.ndarray, decimals: np.ndarray | int, negative: np.ndarray | None, sep: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(bytes of every number one after the other, each followed by ``sep`` if given; and the
    length of each text, ``sep`` not counted).  ``magnitude``: int64 in 0..:data:`MAX_MAGNITUDE`.

    Every number is laid out right-aligned in a row of a (numbers, 8 * words) grid of uint64 words:
    the digits of the magnitude (``% 10``, ``// 10``, one pass per digit position), then each
    column from the right (a digit, or the point; or-ed into its word), the sign; the text is the grid's cells within each
    number's length, taken in row order (one boolean selection).
    """
    a = np.asarray(magnitude, dtype=np.int64)
    n = a.size
    if not n:
        return np.zeros(0, dtype=np.uint8), np.zeros(0, dtype=np.int64)
    dec = np.broadcast_to(np.asarray(decimals, dtype=np.int64), a.shape)
    n_digits = int_digits(np.array([a.max()]))[0] + int(dec.max())  # enough for every number
    digits = np.zeros((n_digits + 2, n), dtype=np.uint8)  # row p: digit of 10**p (two of zeros)
    n_used = np.zeros(n, dtype=np.int8)  # significant digits of the magnitude
    rest = a.astype(np.uint32) if int(a.max()) < 1 << 32 else a.copy()  # uint32 division: 4x faster
    for p in range(n_digits):
        q = rest // 10
        digits[p] = rest - q * 10
        n_used += rest > 0
        rest = q
    digits += _ZERO
    d8 = dec.astype(np.int8)
    n_int = np.maximum(n_used - d8, 1)
    neg = np.zeros(n, dtype=bool) if negative is None else np.asarray(negative, dtype=bool)
    length = neg + n_int + np.where(d8 > 0, d8 + 1, 0).astype(np.int8)
    width = int(length.max()) + (1 if sep is not None else 0)
    n_words = (width + 7) // 8
    span = 8 * n_words  # bytes per number in the grid: its text right-aligned, then sep
    words = np.zeros((n, n_words), dtype=np.uint64)  # little-endian: byte b of word w is column 8w + b
    end = span - (1 if sep is not None else 0)  # the column after the last character
    if sep is not None:
        words[:, n_words - 1] = np.uint64(sep) << np.uint64(56)
    plain = d8 == 0
    pointed = ~plain
    for j in range(1, int(length.max()) + 1):  # the j-th character from the right
        char = np.where(plain | (j <= d8), digits[j - 1], digits[j - 2] if j > 1 else digits[0])
        char = np.where(pointed & (j == d8 + 1), _POINT, char)
        c = end - j
        words[:, c // 8] |= char.astype(np.uint64) << np.uint64(8 * (c % 8))
    grid = words.view(np.uint8).reshape(n, span)
    if neg.any():
        r = np.flatnonzero(neg)
        grid[r, end - length[r]] = _MINUS
    col = np.arange(span, dtype=np.int8)
    used = col[None, :] >= (end - length).astype(np.int8)[:, None]
    return grid[used], length.astype(np.int64)


def micro_text(seconds: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``format(s, ".6f")`` of every float64 ``s`` as :func:`fixed_text` output, or None when that
    cannot be told for all of them without Python's formatting (see :func:`micro_ticks`)."""
    micro = micro_ticks(seconds)
    return None if micro is None else fixed_text(micro, 6, None)


def micro_ticks(seconds: np.ndarray) -> np.ndarray | None:
    """The microseconds (int64) ``format(s, ".6f")`` writes for every float64 ``s``, or None when
    that cannot be told for all of them without Python's formatting: negative, beyond 1e11 s, or
    within 1e-6 µs of a half microsecond.  The whole seconds are split off exactly (``s - floor(s)``),
    so ``fraction * 1e6`` is within 1e-9 µs of the exact value and rounds as ``s`` does."""
    whole = np.floor(seconds)
    scaled = (seconds - whole) * 1e6
    if seconds.size and (
        not (seconds.min() >= 0.0 and seconds.max() < 1e11) or (np.abs(scaled - np.floor(scaled) - 0.5) < 1e-6).any()
    ):
        return None
    micro: np.ndarray = whole.astype(np.int64) * 1_000_000 + np.rint(scaled).astype(np.int64)
    return micro
