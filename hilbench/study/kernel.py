"""Batched closed-loop integration: a chunk of variants through the same compiled loop.

Each variant's :class:`~hilbench.sim.cl_pack.ClSystem` and
:class:`~hilbench.sim.cl_pack.ClState` arrays are stacked into 2-D/3-D arrays (one row per
variant; train states padded to the longest); one compiled call then loops over the
variants and runs each from its first row to standstill or its time limit through
``hilbench.sim.closed_loop._run_rows`` — the kernel ``hilbench sim`` runs, so a variant's
arithmetic is the same whether it runs alone or in a batch.  :func:`run_batch_parallel`
spreads the variants over the cores (numba ``prange``); Dask workers use the serial one.

Each variant records into its runner's own (lazily zeroed) arrays, passed as a typed list;
after the call the runner's state arrays are views into the stacks, so
``runner.recording()`` and the metrics work as for a single run.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hilbench.jit import njit, prange, typed_list
from hilbench.sim.cl_pack import ClState, ClSystem
from hilbench.sim.closed_loop import ClosedLoopRun, _run_rows

__all__ = ["step_batch"]


def _loop(
    sp,
    se,
    sc,
    spt,
    spm,
    spd,
    ssc,
    x,
    nx,
    y,
    xe,
    s,
    bs,
    u,
    yc,
    inl,
    exh,
    bc,
    v1,
    af,
    ed,
    ev,
    av,
    ac,
    cc,
    rows,
    out_y,
    out_r,
):
    for v in prange(sp.shape[0]):
        sy = ClSystem(sp[v], se[v], sc[v], spt[v], spm[v], spd[v], ssc[v])
        st = ClState(
            x[v, : nx[v]],
            y[v],
            xe[v],
            s[v],
            bs[v],
            u[v],
            yc[v],
            inl[v],
            exh[v],
            bc[v],
            v1[v],
            af[v],
            ed[v],
            ev[v],
            av[v],
            ac[v],
            cc[v],
        )
        rows[v] = _run_rows(sy, st, rows[v], out_y[v].shape[0], out_y[v], out_r[v])


_serial = njit(cache=True)(_loop)
_parallel = njit(cache=True, parallel=True)(_loop)


def _stack(arrays: Sequence[np.ndarray], fill: float = 0.0) -> np.ndarray:
    n = max(a.shape[0] for a in arrays)
    out = np.full((len(arrays), n, *arrays[0].shape[1:]), fill)
    for i, a in enumerate(arrays):
        out[i, : a.shape[0]] = a
    return out


def step_batch(runners: Sequence[ClosedLoopRun], *, parallel: bool = False) -> None:
    """Run every (fresh) runner to its end in one compiled call; their arrays become views."""
    if not runners:
        return
    for r in runners:
        if r.rows == 0:
            r.first_row()
    sys_fields = [
        _stack([getattr(r.sys, f) for r in runners], np.inf if f == "prof_t" else 0.0) for f in ClSystem._fields
    ]
    st_fields = [_stack([getattr(r.st, f) for r in runners]) for f in ClState._fields]
    nx = np.array([r.st.x.shape[0] for r in runners], dtype=np.int64)
    rows = np.array([r.rows for r in runners], dtype=np.int64)
    out_y, out_r = (
        typed_list([r.out_y for r in runners]),
        typed_list([r.out_r for r in runners]),
    )  # each runner's own record
    kernel: Any = _parallel if parallel else _serial
    kernel(*sys_fields, st_fields[0], nx, *st_fields[1:], rows, out_y, out_r)
    for i, r in enumerate(runners):
        r.sys = ClSystem(*(f[i] for f in sys_fields))
        r.st = ClState(st_fields[0][i, : nx[i]], *(f[i] for f in st_fields[1:]))
        r.rows = int(rows[i])
