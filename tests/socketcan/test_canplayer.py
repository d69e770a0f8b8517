"""``canplayer`` (can-utils) replays a hilbench trace onto vcan0; hilbench decodes what arrives.

The trace is written by hilbench's own encoder (:class:`~hilbench.protocol.codec.TxFrame`:
DBC scaling, alive counter, CRC-8) and recorder; canplayer parses that file with its own
C code and puts the frames on the kernel bus; a python-can receiver hands them to
hilbench's :class:`~hilbench.protocol.codec.RxTable`.  Every frame must pass the E2E check
and decode to the values that were encoded, within the DBC resolution.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import can
import numpy as np
import pytest

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.codec import RxFrame, RxTable, TxFrame
from hilbench.protocol.dbc import load_bench_dbc
from hilbench.runtime.recorder import TraceRecorder
from hilbench.transport.bus import frame_filters

from .conftest import CHANNEL, OpenVcan
from .peers import PEER_TIMEOUT_S, recv_n

pytestmark = pytest.mark.socketcan

MESSAGES = ("PC_TrainCmd", "PC_AxleSpeed_B1", "BCU1_Status")
CYCLES = 40
CYCLE_S = 0.002  # trace spacing; canplayer keeps it, nothing here measures it


def cycle_values(info, k: int) -> list[float]:  # type: ignore[no-untyped-def]
    """Deterministic in-range physical values for cycle k, on the signal's resolution grid."""
    out = []
    for j, (lo, hi, res) in enumerate(zip(info.minimum, info.maximum, info.resolution)):
        steps = int(round((hi - lo) / res))
        out.append(lo + ((k * 7 + j * 13) % (steps + 1)) * res)
    return out


def test_canplayer_replays_a_hilbench_trace_that_hilbench_decodes(
    open_vcan: OpenVcan, can_utils: None, tmp_path: Path
) -> None:
    dbc = load_bench_dbc(DEFAULT_DBC)
    tx = {name: TxFrame(dbc, name) for name in MESSAGES}
    expected: dict[str, list[list[float]]] = {name: [] for name in MESSAGES}
    trace = tmp_path / "replay.log"
    rec = TraceRecorder(trace, "log", channel=CHANNEL)
    t0 = 1_000.0
    for k in range(CYCLES):
        for name, frame in tx.items():
            values = cycle_values(frame.info, k)
            expected[name].append(values)
            rec.on_message_received(
                can.Message(
                    timestamp=t0 + k * CYCLE_S,
                    arbitration_id=frame.frame_id,
                    data=frame.encode(values),
                    is_extended_id=False,
                    channel=CHANNEL,
                )
            )
    rec.stop()

    ids = [f.frame_id for f in tx.values()]
    rx = open_vcan(can_filters=frame_filters(ids))
    player = subprocess.run(["canplayer", "-I", str(trace)], capture_output=True, text=True, timeout=PEER_TIMEOUT_S)
    assert player.returncode == 0, player.stderr
    got = recv_n(rx, CYCLES * len(MESSAGES))

    receivers = {name: RxFrame(dbc, name) for name in MESSAGES}
    table = RxTable(dbc, receivers.values())
    decoded: dict[str, list[np.ndarray]] = {name: [] for name in MESSAGES}
    for m in got:
        rxf = table.feed(m.arbitration_id, m.data, int(m.timestamp * 1e9), extended=m.is_extended_id)
        assert rxf is not None, f"frame {m} not usable: {table.stats()}"
        decoded[rxf.info.name].append(rxf.values.copy())

    for name in MESSAGES:
        info = dbc.message(name)
        r = receivers[name]
        assert (r.frames, r.usable, dict(r.faults)) == (CYCLES, CYCLES, {})
        want = np.array(expected[name])
        have = np.array(decoded[name])
        tol = np.array(info.resolution) / 2 + 1e-9
        assert np.all(np.abs(have - want) <= tol), f"{name}: decoded values differ from the encoded ones"
    assert not table.unknown_ids and table.error_frames == 0 and table.remote_frames == 0
