"""The chunked run loop both ``hilbench sim`` runners share (closed loop and model only).

A runner's compiled kernel advances rows ``[row, end)`` and returns the next free row (it
may stop early at standstill).  Python only loops over chunks of ~5 s simulated time, so a
stop request (Ctrl-C, checked between chunks) ends the run with everything recorded so far.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from hilbench.sim.recording import EV_STOPPED

__all__ = ["CHUNK_S", "run_chunks"]

log = logging.getLogger(__name__)

CHUNK_S = 5.0
"""Simulated time per compiled call between two stop checks, s."""


def run_chunks(
    name: str,
    rows: int,
    n_max: int,
    period_s: float,
    events: np.ndarray,
    advance: Callable[[int, int], int],
    stop: Callable[[], bool],
    now_s: Callable[[], float],
) -> int:
    """Advance until standstill (``events[EV_STOPPED]``), ``n_max`` rows or ``stop()``; returns the rows."""
    chunk = max(1, int(round(CHUNK_S / period_s)))
    while rows < n_max and not events[EV_STOPPED]:
        if stop():
            log.warning("%s: stopped on request at t = %.2f s", name, now_s())
            break
        rows = int(advance(rows, min(rows + chunk, n_max)))
    return rows
