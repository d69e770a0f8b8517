"""The train mechanics over ``LANES`` variants side by side: the batched studies' train.

One call of :func:`train_step_lanes` advances ``LANES`` independent trains (each its own
packed parameters, state, BC pressures and e-brake demands; one ``dt_s``) by one step with
:func:`hilbench.physics.train.step_body` — the body :func:`~hilbench.physics.train.train_step`
runs for one train (``w = 1`` over views of its ``x`` and ``y``) — with ``w = LANES`` and the
lane loops innermost, compiled with ``noalias`` array arguments, so LLVM turns the loops per
bogie and per car body (and the shoe μ(v) table) into SIMD code (the recipe of
:mod:`hilbench.physics.ep_lanes`; the dead-time rings and the slide-friction ``exp`` of
sliding wheels stay scalar, in loops of their own).  No fast-math flags here or
in ``train_step``: every lane computes bit for bit what ``train_step`` computes for its
variant (``tests/physics/test_train_lanes.py``).

Lane layout (slot ``s`` of lane ``l`` at ``block[s*LANES + l]``); each block is its own array
(:class:`TrainLanes`), the slots are those of the 1-D ``x`` / ``y`` block it mirrors
(constants in :mod:`hilbench.physics.train`):

=========  ===========================  =====================================================
array      1-D block                    slots
=========  ===========================  =====================================================
``xq``     ``x[X_Q0 : X_WX0]``          body/frame coordinates, then rates (X_Q0.., X_QD0..)
``xw``     ``x[X_WX0 : X_EF0]``         wheelset x, ẋ, Ω, mode: ``LW_X/LW_V/LW_OM/LW_MODE + a``
``xa``     ``x[X_EF0 : X_RING0]``       e-brake forces, ring position, time, accumulators
``ring``   ``x[X_RING0 :]``             not interleaved: car k of lane l at
                                        ``ring[(l*N_CARS + k)*stride + i]``, i < the lane's
                                        ``P_RING_CAP`` (``stride`` = the largest capacity)
``p``      ``p``                        ``p[j*LANES + l]``
``bc``     ``bc_pressure_pa[6]``        ``bc[b*LANES + l]`` (Pa abs)
``eb``     ``ebrake_cmd_n[3]``          ``eb[k*LANES + l]`` (N)
``yt``     ``y[:Y_AXLE_SPEED0]``        train outputs, slot = ``Y_*``
``ya``     ``y[Y_AXLE_SPEED0 : 116]``   axle outputs, ``LY_* + a``
``yc``     ``y[Y_EBRAKE_ACHIEVED0:128]``  car outputs, ``LC_* + k``
``ycp``    ``y[Y_COUPLER_FORCE0:130]``  coupler forces
``yg``     ``y[Y_GEN_FORCE0:]``         generalized forces
=========  ===========================  =====================================================

Variants may differ in every parameter, including the e-brake dead time (so the ring
capacity: per lane) and the nominal step ``P_STEP_NOM``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hilbench.jit import NOALIAS, njit
from hilbench.physics.ep_lanes import LANES
from hilbench.physics.train import (
    XA_N,
    XQ_N,
    XW_N,
    YA_N,
    YC_N,
    YCP_N,
    YG_N,
    YT_N,
    step_body,
)
from hilbench.physics.train_layout import (
    N_BOGIES,
    N_CARS,
    P_LEN,
    P_RING_CAP,
    X_EF0,
    X_RING0,
    X_WX0,
    Y_AXLE_SPEED0,
    Y_COUPLER_FORCE0,
    Y_EBRAKE_ACHIEVED0,
    Y_GEN_FORCE0,
)

Arr = npt.NDArray[np.float64]

__all__ = ["LANES", "TrainLanes", "train_step_lanes", "put_lane", "get_lane", "get_lane_y", "put_inputs", "ring_stride"]


def ring_stride(ps: list[Arr]) -> int:
    """The ring stride of a set of variants' packed parameters: the largest dead-time ring capacity."""
    return max(int(p[P_RING_CAP]) for p in ps)


class TrainLanes:
    """The lane arrays of ``LANES`` trains whose dead-time rings hold at most ``stride`` slots per car."""

    def __init__(self, stride: int) -> None:
        w = LANES
        self.stride = stride
        self.xq = np.zeros(XQ_N * w)
        self.xw = np.zeros(XW_N * w)
        self.xa = np.zeros(XA_N * w)
        self.ring = np.zeros(w * N_CARS * stride)
        self.p = np.zeros(P_LEN * w)
        self.bc = np.zeros(N_BOGIES * w)
        self.eb = np.zeros(N_CARS * w)
        self.yt = np.zeros(YT_N * w)
        self.ya = np.zeros(YA_N * w)
        self.yc = np.zeros(YC_N * w)
        self.ycp = np.zeros(YCP_N * w)
        self.yg = np.zeros(YG_N * w)


@njit(cache=True, inline="always")
def put_lane(x: Arr, p: Arr, lane: int, xq: Arr, xw: Arr, xa: Arr, ring: Arr, pl: Arr) -> None:
    """Copy one train's 1-D state ``x`` and packed parameters ``p`` into ``lane``.

    Its ring capacity ``p[P_RING_CAP]`` must not exceed the ring stride ``ring.shape[0] // (LANES*N_CARS)``."""
    w = LANES
    for j in range(XQ_N):
        xq[j * w + lane] = x[j]
    for j in range(XW_N):
        xw[j * w + lane] = x[X_WX0 + j]
    for j in range(XA_N):
        xa[j * w + lane] = x[X_EF0 + j]
    cap = int(p[P_RING_CAP])
    stride = ring.shape[0] // (w * N_CARS)
    for k in range(N_CARS):
        for i in range(cap):
            ring[(lane * N_CARS + k) * stride + i] = x[X_RING0 + k * cap + i]
    for j in range(P_LEN):
        pl[j * w + lane] = p[j]


@njit(cache=True, inline="always")
def get_lane(xq: Arr, xw: Arr, xa: Arr, ring: Arr, pl: Arr, lane: int, x: Arr) -> None:
    """Copy ``lane``'s state back into a 1-D train state ``x`` (of that lane's length, ``P_N_X``)."""
    w = LANES
    for j in range(XQ_N):
        x[j] = xq[j * w + lane]
    for j in range(XW_N):
        x[X_WX0 + j] = xw[j * w + lane]
    for j in range(XA_N):
        x[X_EF0 + j] = xa[j * w + lane]
    cap = int(pl[P_RING_CAP * w + lane])
    stride = ring.shape[0] // (w * N_CARS)
    for k in range(N_CARS):
        for i in range(cap):
            x[X_RING0 + k * cap + i] = ring[(lane * N_CARS + k) * stride + i]


@njit(cache=True, inline="always")
def get_lane_y(yt: Arr, ya: Arr, yc: Arr, ycp: Arr, yg: Arr, lane: int, y: Arr) -> None:
    """Copy ``lane``'s outputs into a 1-D output vector ``y`` (``N_Y``)."""
    w = LANES
    for j in range(YT_N):
        y[j] = yt[j * w + lane]
    for j in range(YA_N):
        y[Y_AXLE_SPEED0 + j] = ya[j * w + lane]
    for j in range(YC_N):
        y[Y_EBRAKE_ACHIEVED0 + j] = yc[j * w + lane]
    for j in range(YCP_N):
        y[Y_COUPLER_FORCE0 + j] = ycp[j * w + lane]
    for j in range(YG_N):
        y[Y_GEN_FORCE0 + j] = yg[j * w + lane]


@njit(cache=True, inline="always")
def put_inputs(bc_pressure_pa: Arr, ebrake_cmd_n: Arr, lane: int, bc: Arr, eb: Arr) -> None:
    """Copy one train's BC pressures [6] (Pa abs) and e-brake demands [3] (N) into ``lane``."""
    w = LANES
    for b in range(N_BOGIES):
        bc[b * w + lane] = bc_pressure_pa[b]
    for k in range(N_CARS):
        eb[k * w + lane] = ebrake_cmd_n[k]


@njit(cache=True, _nrt=False, error_model="numpy", **NOALIAS)
def train_step_lanes(
    xq: Arr,
    xw: Arr,
    xa: Arr,
    ring: Arr,
    p: Arr,
    bc_pressure_pa: Arr,
    ebrake_cmd_n: Arr,
    dt_s: float,
    yt: Arr,
    ya: Arr,
    yc: Arr,
    ycp: Arr,
    yg: Arr,
) -> None:
    """Advance every lane by ``dt_s`` (``train_step`` of each lane's train; arrays: :class:`TrainLanes`).

    The arrays must not overlap (``noalias``)."""
    step_body(
        xq, xw, xa, ring, ring.shape[0] // (LANES * N_CARS), p, bc_pressure_pa, ebrake_cmd_n, dt_s, LANES,
        yt, ya, yc, ycp, yg,
    )  # fmt: skip
