"""The batched train kernel (``train_step_lanes``): each lane is bit for bit the 1-D ``train_step``
of its own variant after every step (state and outputs), through braking with e-brake on the
motor cars, wheels that lock and slide and re-adhere, a gradient, standstill, different load
cases, adhesion conditions and e-brake dead times (so ring capacities: per lane) side by side,
one variant packed for another nominal step; the lanes' ring padding is never touched."""

from __future__ import annotations

import dataclasses

import numpy as np
from train_support import default_params

from hilbench.physics import train as tr
from hilbench.physics import train_lanes as tl
from hilbench.physics.train_params import Track, TrainParams
from hilbench.units import kmh_to_m_s, kpa_gauge_to_pa_abs

DT = 0.001
STEPS = 3000
W = tl.LANES
PAD = 7.25  # sentinel in the ring padding of the lanes with a shorter ring


def with_dead_time(params: TrainParams, dead_time_s: float) -> TrainParams:
    cars = {}
    for name, car in params.car_types.items():
        if car.electric_brake is not None:
            car = dataclasses.replace(
                car, electric_brake=dataclasses.replace(car.electric_brake, dead_time_s=dead_time_s)
            )
        cars[name] = car
    return dataclasses.replace(params, car_types=cars)


# (load case, track, e-brake dead time s, nominal step the ring is packed for s, initial speed km/h,
#  BC kPa(g), e-demand per car N, brakes released from 1.6 s to 2.0 s)
GROUPS = [
    [
        ("AW0", Track(), 0.12, DT, 60.0, 180.0, 15e3, True),
        ("AW3", Track(adhesion=0.05), 0.30, DT, 50.0, 350.0, 0.0, True),  # locks and slides, re-adheres on release
        (
            "AW2",
            Track(adhesion="wet", gradient_permille=-30.0),
            0.05,
            0.0005,
            70.0,
            250.0,
            25e3,
            True,
        ),  # dt ≠ packed step
        ("AW1", Track(gradient_permille=20.0), 0.50, DT, 3.0, 300.0, 10e3, False),  # stops uphill, then stands
    ],
    [
        ("AW1", Track(adhesion=0.04, gradient_permille=20.0), 0.40, DT, 40.0, 250.0, 40e3, True),  # slides, re-adheres
        ("AW0", Track(), 0.0, DT, 2.0, 300.0, 10e3, True),  # stops within 0.2 s, stands, released on the level
        ("AW3", Track(adhesion="wet"), 0.20, DT, 80.0, 200.0, 30e3, True),
        ("AW2", Track(gradient_permille=-10.0), 0.08, DT, 30.0, 120.0, 20e3, False),
    ],
]


def inputs(variant: tuple, i: int) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[type-arg]
    """BC pressures per bogie and e-brake demand per car at step ``i``: applied after 0.1 s,
    staggered per bogie, (released from 1.6 s, reapplied at 2.0 s)."""
    *_, bc_kpa, demand_n, release = variant
    t = i * DT
    on = t >= 0.1 and not (release and 1.6 <= t < 2.0)
    bc = np.array([kpa_gauge_to_pa_abs(bc_kpa * (1.0 - 0.05 * b) if on else 0.0) for b in range(tr.N_BOGIES)])
    eb = np.full(tr.N_CARS, demand_n if on else 0.0)
    return bc, eb


def run_group(variants: list[tuple]) -> dict[str, np.ndarray]:  # type: ignore[type-arg]
    base = default_params()
    ps = [
        tr.pack_train(with_dead_time(base, dead), load, track, step_s=step) for load, track, dead, step, *_ in variants
    ]
    xs = [tr.train_initial_state(p, kmh_to_m_s(v[4])) for p, v in zip(ps, variants, strict=True)]
    caps = [int(p[tr.P_RING_CAP]) for p in ps]
    assert len(set(caps)) == W  # every lane its own ring capacity
    lanes = tl.TrainLanes(tl.ring_stride(ps))
    lanes.ring[:] = PAD
    for lane in range(W):
        tl.put_lane(xs[lane], ps[lane], lane, lanes.xq, lanes.xw, lanes.xa, lanes.ring, lanes.p)
    ys = [np.zeros(tr.N_Y) for _ in range(W)]
    x_lane = [np.zeros_like(x) for x in xs]
    y_lane = np.zeros(tr.N_Y)
    speed = np.zeros((STEPS, W))
    sliding = np.zeros((STEPS, W), dtype=int)
    stopped = np.zeros((STEPS, W), dtype=bool)
    ebrake = np.zeros((STEPS, W))
    for i in range(STEPS):
        for lane in range(W):
            bc, eb = inputs(variants[lane], i)
            tl.put_inputs(bc, eb, lane, lanes.bc, lanes.eb)
            tr.train_step(xs[lane], ps[lane], bc, eb, DT, ys[lane])
        tl.train_step_lanes(lanes.xq, lanes.xw, lanes.xa, lanes.ring, lanes.p, lanes.bc, lanes.eb, DT,
                            lanes.yt, lanes.ya, lanes.yc, lanes.ycp, lanes.yg)  # fmt: skip
        for lane in range(W):
            tl.get_lane(lanes.xq, lanes.xw, lanes.xa, lanes.ring, lanes.p, lane, x_lane[lane])
            tl.get_lane_y(lanes.yt, lanes.ya, lanes.yc, lanes.ycp, lanes.yg, lane, y_lane)
            assert np.array_equal(x_lane[lane], xs[lane]), f"x of lane {lane} differs at step {i}"
            assert np.array_equal(y_lane, ys[lane]), f"y of lane {lane} differs at step {i}"
            y = ys[lane]
            speed[i, lane] = y[tr.Y_SPEED]
            sliding[i, lane] = np.count_nonzero(y[tr.Y_SLIDING0 : tr.Y_SLIDING0 + tr.N_AXLES])
            stopped[i, lane] = y[tr.Y_STOPPED] == 1.0
            ebrake[i, lane] = y[tr.Y_EBRAKE_ACHIEVED0 : tr.Y_EBRAKE_ACHIEVED0 + tr.N_CARS].sum()
    stride = lanes.stride
    for lane, cap in enumerate(caps):
        ring = lanes.ring[lane * tr.N_CARS * stride : (lane + 1) * tr.N_CARS * stride].reshape(tr.N_CARS, stride)
        assert np.all(ring[:, cap:] == PAD), f"lane {lane} wrote into its ring padding"
        assert ring[:, :cap].any() == (variants[lane][6] > 0.0), f"lane {lane}'s ring holds its demands"
    return {"speed": speed, "sliding": sliding, "stopped": stopped, "ebrake": ebrake}


def readhered(sliding: np.ndarray) -> np.ndarray:
    """Per lane: a step after which fewer axles slide (an axle re-adheres)."""
    return (np.diff(sliding, axis=0) < 0).any(axis=0)  # type: ignore[no-any-return]


def test_first_group_every_lane_equals_train_step_bit_for_bit() -> None:
    r = run_group(GROUPS[0])
    # the run went through what it claims (from the 1-D runs' outputs)
    assert r["sliding"][:, 1].any() and readhered(r["sliding"])[1]
    assert r["stopped"][:, 3].sum() > 300
    assert (r["ebrake"][:, 0] > 0.0).any() and (r["ebrake"][:, 2] > 0.0).any()


def test_second_group_every_lane_equals_train_step_bit_for_bit() -> None:
    r = run_group(GROUPS[1])
    assert r["sliding"][:, 0].any() and readhered(r["sliding"])[0]
    assert r["stopped"][:, 1].sum() > 300
    assert (r["ebrake"][:, 2] > 0.0).any()
