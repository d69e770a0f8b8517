"""Records against one simulation: the weighted residual vector of a fit.

Per channel sample: √w · (simulated − measured) / σ, the simulated signal interpolated
linearly at the record's times (held at its last value after the end of a simulation that
stopped early, e.g. at standstill).  Per scalar: √w · (simulated − measured) / σ, the
simulated value being the summary figure or the signal's mean over the window.  A figure
the simulation does not produce (e.g. no standstill) counts as MISSING_RESIDUAL σ.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hilbench.calibrate.model import Sim
from hilbench.calibrate.records import Channel, Record, Scalar
from hilbench.errors import HilbenchError

__all__ = ["MISSING_RESIDUAL", "Layout", "layout", "residuals", "simulated_channel", "simulated_scalar"]

MISSING_RESIDUAL = 1e3


@dataclass(frozen=True, slots=True)
class Layout:
    """Which slice of the residual vector belongs to which record (and channel/scalar)."""

    records: tuple[Record, ...]
    slices: tuple[tuple[slice, ...], ...]
    """Per record: one slice per channel, then one per scalar."""
    size: int


def layout(records: Sequence[Record]) -> Layout:
    i = 0
    out = []
    for r in records:
        sl = []
        for c in r.channels:
            sl.append(slice(i, i + c.t.size))
            i += c.t.size
        for _ in r.scalars:
            sl.append(slice(i, i + 1))
            i += 1
        out.append(tuple(sl))
    return Layout(tuple(records), tuple(out), i)


def simulated_channel(sim: Sim, c: Channel) -> np.ndarray:
    return np.asarray(np.interp(c.t, sim.t, sim.signals[c.signal]), dtype=np.float64)


def simulated_scalar(sim: Sim, s: Scalar) -> float | None:
    if s.summary_key is not None:
        v = sim.summary.get(s.summary_key)
        return None if v is None else float(v)
    if not (s.signal is not None and s.window_s is not None):
        raise HilbenchError("internal error: expected s.signal is not None and s.window_s is not None")
    t0, t1 = s.window_s
    y = sim.signals[s.signal]
    inside = (sim.t >= t0) & (sim.t <= t1)
    if inside.any():
        return float(np.mean(y[inside]))
    return float(np.interp(0.5 * (t0 + t1), sim.t, y))


def residuals(sim: Sim, lay: Layout) -> np.ndarray:
    r = np.empty(lay.size)
    for rec, slices in zip(lay.records, lay.slices):
        k = 0
        for c in rec.channels:
            r[slices[k]] = np.sqrt(c.weight) * (simulated_channel(sim, c) - c.y) / c.sigma
            k += 1
        for s in rec.scalars:
            v = simulated_scalar(sim, s)
            r[slices[k]] = MISSING_RESIDUAL if v is None else np.sqrt(s.weight) * (v - s.value) / s.sigma
            k += 1
    return r
