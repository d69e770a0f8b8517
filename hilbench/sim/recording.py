"""A run's samples and stop events, filled by a runner and written by :mod:`hilbench.sim.outputs`.

Runners (model-only, closed-loop) preallocate a :class:`SimRecording` before they start, so a
partial run (error, Ctrl-C, time limit) still has its rows and events to write.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "SimRecording",
    "EV_INITIATED",
    "EV_T_INIT",
    "EV_V0",
    "EV_X_INIT",
    "EV_STOPPED",
    "EV_T_STOP",
    "EV_X_STOP",
    "N_EV",
]

# event vector (filled inside the njit loops)
EV_INITIATED = 0
EV_T_INIT = 1
EV_V0 = 2
EV_X_INIT = 3
EV_STOPPED = 4
EV_T_STOP = 5
EV_X_STOP = 6
N_EV = 7


@dataclass(slots=True)
class SimRecording:
    """Column names, a preallocated sample matrix (``n_rows`` valid rows) and the events."""

    names: tuple[str, ...]
    data: npt.NDArray[np.float64]
    n_rows: int = 0
    events: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros(N_EV))
    meta: dict[str, Any] = field(default_factory=dict)
    """Summary entries the runner adds (``mode``, ``load_case``, ...)."""
    error: str | None = None

    def column(self, name: str) -> npt.NDArray[np.float64]:
        return self.data[: self.n_rows, self.names.index(name)]

    @property
    def initiated(self) -> bool:
        return bool(self.events[EV_INITIATED])

    @property
    def stopped(self) -> bool:
        return bool(self.events[EV_STOPPED])

    @property
    def t_init_s(self) -> float:
        return float(self.events[EV_T_INIT]) if self.initiated else math.nan

    @property
    def v0_m_s(self) -> float:
        return float(self.events[EV_V0]) if self.initiated else math.nan

    @property
    def t_stop_s(self) -> float:
        return float(self.events[EV_T_STOP]) if self.stopped else math.nan

    @property
    def stopping_distance_m(self) -> float:
        return float(self.events[EV_X_STOP] - self.events[EV_X_INIT]) if self.stopped else math.nan
