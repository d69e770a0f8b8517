"""Batched closed-loop integration: a chunk of variants through the same compiled loop.

Each variant's :class:`~hilbench.sim.cl_pack.ClSystem` and
:class:`~hilbench.sim.cl_pack.ClState` arrays are stacked into 2-D/3-D arrays (one row per
variant; train states padded to the longest); one compiled call then runs every variant from
its first row to standstill or its time limit.  The variants go through ``LANES`` (4) lanes:
the lanes' rows advance together, each row being what ``hilbench sim``'s
``hilbench.sim.closed_loop._run_rows`` does — :func:`~hilbench.sim.closed_loop.cycle_start`
(the BCUs), ``n_sub`` × (EP step, :func:`~hilbench.sim.closed_loop.mechanics_step`),
:func:`~hilbench.sim.closed_loop.record_row` — except that the EP brakes of the four lanes
advance in one SIMD call (:func:`hilbench.physics.ep_lanes.ep_advance_lanes`, bit for bit
``ep_advance`` per lane), the trains one by one (``train_step``).  A lane whose variant stops or reaches its time limit takes the
next variant.  So a variant's numbers are the same, bit for bit, whether it runs alone or in
a batch.  Variants that cannot share a call (another step, controller cycle or EP sub-step
count) go in separate calls.  ``parallel=True`` splits the variants over the cores (numba
``prange``, each part its own lanes); Dask workers use the serial form.

Each variant records into its runner's own (lazily zeroed) arrays, passed by address
(:func:`hilbench.jit.f64_rows`): the lanes are compiled without reference counting
(``_nrt=False``), which a typed list of arrays needs; counting the views the lanes take per
step and per row was ≈ 18 % of the kernel's time (perf, 2026-12-24).  After the call the
runner's state arrays are views into the stacks, so ``runner.recording()`` and the metrics
work as for a single run.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hilbench.jit import f64_rows, get_num_threads, njit, prange, typed_list
from hilbench.physics import ep_lanes as el
from hilbench.physics import pneumatics_layout as pl
from hilbench.physics.ep_lanes import LANES
from hilbench.physics.pneumatics import ep_step_consts
from hilbench.physics.train_layout import N_Y, X_RING0
from hilbench.sim.cl_pack import SC_DT, SC_N_SUB, ClState, ClSystem
from hilbench.sim.closed_loop import N_R, NB, ClosedLoopRun, cycle_start, mechanics_step, record_row

__all__ = ["step_batch"]


def _lanes(
    ids,
    work,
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
    ts,
    rows,
    ry,
    rr,
    cap,
    ks,
):
    """Run the variants ``ids`` (equal step, cycle and EP sub-steps) through the lanes to their ends.

    ``ry``, ``rr``: the addresses of each variant's record arrays (``cap`` rows of ``N_Y`` and
    ``N_R`` columns); ``work``: the lanes' arrays (:func:`_work`)."""
    w = LANES
    n_units = NB
    e_xa, e_xu, e_xr, e_p, e_k, e_scratch, e_inl, e_exh, lane_v, stopped, mode, dem, xs = work  # fresh (_work)
    v0 = ids[0]
    nxt = 0
    for lane in range(w):  # every lane starts valid (a copy of the first variant), then takes its own
        v = v0
        if nxt < ids.shape[0]:
            v = ids[nxt]
            nxt += 1
            lane_v[lane] = v
        el.put_lane(xe[v], se[v], ks[v], lane, e_xa, e_xu, e_xr, e_p, e_k)
    dt = ssc[v0, SC_DT]
    n_sub = int(ssc[v0, SC_N_SUB])
    active = min(w, ids.shape[0])
    while active > 0:
        for lane in range(w):
            v = lane_v[lane]
            if v < 0:
                continue
            st = ClState(x[v, : nx[v]], y[v], xe[v], s[v], bs[v], u[v], yc[v], inl[v], exh[v], bc[v], v1[v], af[v],
                         ed[v], ev[v], av[v], ac[v], cc[v], ts[v])  # fmt: skip
            for b in range(n_units):
                st.v1[b] = el.lanes_v1_pressure_pa(e_xu, b, lane)
            mode[lane], dem[lane] = cycle_start(ClSystem(sp[v], se[v], sc[v], spt[v], spm[v], spd[v], ssc[v]), st)
            for b in range(n_units):
                e_inl[b * w + lane] = st.inlet[b]
                e_exh[b * w + lane] = st.exhaust[b]
            stopped[lane] = False
        for i in range(n_sub):
            el.ep_advance_lanes(e_xa, e_xu, e_xr, e_p, e_k, e_scratch, n_units, e_inl, e_exh, dt)
            for lane in range(w):  # the trains one by one: hilbench sim's train step
                v = lane_v[lane]
                if v < 0 or stopped[lane]:
                    continue
                bcv = bc[v]
                for b in range(n_units):
                    bcv[b] = el.lanes_bc_pressure_pa(e_xu, b, lane)
                if mechanics_step(x[v, : nx[v]], sp[v], bcv, ed[v], dt, y[v], ev[v], i == n_sub - 1, xs):
                    stopped[lane] = True  # the EP state at the stop: the lane runs on, unrecorded
                    el.get_lane(e_xa, e_xu, e_xr, lane, xe[v])
        for lane in range(w):
            v = lane_v[lane]
            if v < 0:
                continue
            st = ClState(x[v, : nx[v]], y[v], xe[v], s[v], bs[v], u[v], yc[v], inl[v], exh[v], bc[v], v1[v], af[v],
                         ed[v], ev[v], av[v], ac[v], cc[v], ts[v])  # fmt: skip
            row = rows[v]
            record_row(st, row, f64_rows(ry[v], cap[v], N_Y), f64_rows(rr[v], cap[v], N_R), mode[lane], dem[lane])
            rows[v] = row + 1
            if stopped[lane] or row + 1 >= cap[v]:
                if not stopped[lane]:
                    el.get_lane(e_xa, e_xu, e_xr, lane, xe[v])
                if nxt < ids.shape[0]:
                    v = ids[nxt]
                    nxt += 1
                    lane_v[lane] = v
                    el.put_lane(xe[v], se[v], ks[v], lane, e_xa, e_xu, e_xr, e_p, e_k)
                else:
                    lane_v[lane] = -1
                    active -= 1


def _work(n_res):
    """The arrays of one set of lanes: the EP brakes' lane arrays (state, parameters,
    constants, scratch, valve commands), the variant in each lane, its stop flag, the driver's
    mode and demand of the row, a mechanics step's entry state (``mechanics_step``)."""
    w = LANES
    return (
        np.zeros(pl.X_UNIT0 * w),
        np.zeros(NB * pl.UX_N * w),
        np.zeros(n_res * pl.RX_N * w),
        np.zeros(pl.P_N * w),
        np.zeros(el.N_K * w),
        np.zeros(el.N_S * w),
        np.zeros(NB * w),
        np.zeros(NB * w),
        np.full(w, -1, dtype=np.int64),
        np.zeros(w, dtype=np.bool_),
        np.zeros(w),
        np.zeros(w),
        np.empty(X_RING0),
    )


def _loop(parts, sp, se, *args):
    for i in prange(len(parts)):
        ids = parts[i]
        _lanes_c(ids, _work_c(int(se[ids[0], pl.P_N_RES])), sp, se, *args)


# no reference counting in the lanes (``_nrt=False``): every array they use is an argument or
# a view (of the stacks, of the records by address), so none is counted per step or per row
_lanes_c = njit(cache=True, error_model="numpy", _nrt=False)(_lanes)
_work_c = njit(cache=True)(_work)
_serial = njit(cache=True)(_loop)
_parallel = njit(cache=True, parallel=True)(_loop)


def _stack(arrays: Sequence[np.ndarray], fill: float = 0.0) -> np.ndarray:
    n = max(a.shape[0] for a in arrays)
    out = np.full((len(arrays), n, *arrays[0].shape[1:]), fill)
    for i, a in enumerate(arrays):
        out[i, : a.shape[0]] = a
    return out


def _groups(runners: Sequence[ClosedLoopRun], ks: np.ndarray, parts_per_group: int) -> list[np.ndarray]:
    """Indices of the runners that can share lanes (equal step, cycle, EP sub-steps), each
    group split into up to ``parts_per_group`` parts."""
    by_key: dict[tuple[float, ...], list[int]] = {}
    for i, r in enumerate(runners):
        key = (float(r.sys.sched[SC_DT]), float(r.sys.sched[SC_N_SUB]), *el.lane_key(r.pe, tuple(ks[i])))
        by_key.setdefault(key, []).append(i)
    parts = []
    for ids in by_key.values():
        n = max(1, min(parts_per_group, len(ids) // LANES))
        parts += [np.array(ids[j::n], dtype=np.int64) for j in range(n)]
    return parts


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
    ks = np.array([ep_step_consts(r.pe, float(r.sys.sched[SC_DT])) for r in runners], dtype=np.float64)
    for r in runners:  # each runner's own record, written in place by address
        for a, cols in ((r.out_y, N_Y), (r.out_r, N_R)):
            if a.dtype != np.float64 or a.ndim != 2 or a.shape[1] != cols or not a.flags.c_contiguous:
                raise ValueError(f"step_batch: a record must be C-contiguous float64 (rows, {cols}), got {a.shape}")
    ry = np.array([r.out_y.ctypes.data for r in runners], dtype=np.int64)
    rr = np.array([r.out_r.ctypes.data for r in runners], dtype=np.int64)
    cap = np.array([min(r.out_y.shape[0], r.out_r.shape[0]) for r in runners], dtype=np.int64)
    for r, c in zip(runners, cap):
        if r.rows >= c:  # the lanes write row r.rows first, unchecked
            raise ValueError(f"step_batch: a runner's record is full ({r.rows} of {c} rows): nothing left to run")
    parts = typed_list(_groups(runners, ks, get_num_threads() if parallel else 1))
    kernel: Any = _parallel if parallel else _serial
    kernel(parts, *sys_fields, st_fields[0], nx, *st_fields[1:], rows, ry, rr, cap, ks)
    for i, r in enumerate(runners):
        r.sys = ClSystem(*(f[i] for f in sys_fields))
        r.st = ClState(st_fields[0][i, : nx[i]], *(f[i] for f in st_fields[1:]))
        r.rows = int(rows[i])
