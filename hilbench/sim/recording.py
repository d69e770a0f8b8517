"""A run's samples and stop events, filled by a runner and written by :mod:`hilbench.sim.outputs`.

Runners (model-only, closed-loop) preallocate a :class:`SimRecording` before they start, so a
partial run (error, Ctrl-C, time limit) still has its rows and events to write.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from hilbench.layout import Block, Field, FloatArray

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
    "EVENTS",
    "EventView",
    "event_view",
]

#: the event vector (filled inside the njit loops)
EVENTS = Block(
    "EVENTS",
    (
        Field("initiated", "EV_INITIATED", unit="0/1", doc="the brake was initiated"),
        Field("t_init_s", "EV_T_INIT", unit="s", doc="time of brake initiation"),
        Field("v0_m_s", "EV_V0", unit="m/s", doc="lead car speed at brake initiation"),
        Field("x_init_m", "EV_X_INIT", unit="m", doc="lead car position at brake initiation"),
        Field("stopped", "EV_STOPPED", unit="0/1", doc="the train came to a standstill"),
        Field("t_stop_s", "EV_T_STOP", unit="s", doc="time of standstill"),
        Field("x_stop_m", "EV_X_STOP", unit="m", doc="lead car position at standstill"),
    ),
    size_const="N_EV",
    view="EventView",
)

# >>> constants EVENTS
EV_INITIATED = 0  # initiated 0/1
EV_T_INIT = 1  # t_init_s s
EV_V0 = 2  # v0_m_s m/s
EV_X_INIT = 3  # x_init_m m
EV_STOPPED = 4  # stopped 0/1
EV_T_STOP = 5  # t_stop_s s
EV_X_STOP = 6  # x_stop_m m
N_EV = 7
# <<< constants EVENTS


# >>> view EVENTS
class EventView(NamedTuple):
    """Named views of ``EVENTS`` (:func:`event_view`)."""

    initiated: FloatArray  # 0/1 the brake was initiated
    t_init_s: FloatArray  # s time of brake initiation
    v0_m_s: FloatArray  # m/s lead car speed at brake initiation
    x_init_m: FloatArray  # m lead car position at brake initiation
    stopped: FloatArray  # 0/1 the train came to a standstill
    t_stop_s: FloatArray  # s time of standstill
    x_stop_m: FloatArray  # m lead car position at standstill


def event_view(a: FloatArray) -> EventView:
    """Views of the EVENTS fields of ``a[..., i]``: a vector or rows of them."""
    return EventView(
        a[..., EV_INITIATED],
        a[..., EV_T_INIT],
        a[..., EV_V0],
        a[..., EV_X_INIT],
        a[..., EV_STOPPED],
        a[..., EV_T_STOP],
        a[..., EV_X_STOP],
    )


# <<< view EVENTS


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
        return bool(event_view(self.events).initiated)

    @property
    def stopped(self) -> bool:
        return bool(event_view(self.events).stopped)

    @property
    def t_init_s(self) -> float:
        return float(event_view(self.events).t_init_s) if self.initiated else math.nan

    @property
    def v0_m_s(self) -> float:
        return float(event_view(self.events).v0_m_s) if self.initiated else math.nan

    @property
    def t_stop_s(self) -> float:
        return float(event_view(self.events).t_stop_s) if self.stopped else math.nan

    @property
    def stopping_distance_m(self) -> float:
        ev = event_view(self.events)
        return float(ev.x_stop_m - ev.x_init_m) if self.stopped else math.nan
