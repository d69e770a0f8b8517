"""The compiled batch encoder gives cantools' bytes (and the shared E2E sender's counter/CRC) on every bench message."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.batch_codec import TxBatch
from hilbench.protocol.codec import TxFrame
from hilbench.protocol.dbc import load_bench_dbc
from hilbench.protocol.e2e import E2eChecker, E2eStatus, frame_crc

DBC = load_bench_dbc(DEFAULT_DBC)
NAMES = sorted(DBC.messages)


def _values(rng: np.random.Generator, info, case: int) -> list[float]:
    """Random values in range, the limits, half-steps (rounding ties) and out-of-range/NaN."""
    out = []
    for lo, hi, res in zip(info.minimum, info.maximum, info.resolution):
        kind = (case + len(out)) % 6
        if kind == 0:
            v = lo
        elif kind == 1:
            v = hi
        elif kind == 2:  # a raw value and a half: the tie Python's round() sends to even
            v = lo + (math.floor(rng.uniform(0, (hi - lo) / res)) + 0.5) * res
        elif kind == 3:
            v = float(rng.choice([lo - 10 * res - 1.0, hi + 10 * res + 1.0, math.nan, math.inf, -math.inf]))
        else:
            v = rng.uniform(lo, hi)
        out.append(v)
    return out


def test_batch_bytes_equal_cantools_and_txframe_on_every_message():
    rng = np.random.default_rng(3)
    batch_frames = [TxFrame(DBC, n) for n in NAMES]
    ref = [TxFrame(DBC, n) for n in NAMES]  # the per-frame path (its own E2E sender)
    plain = [TxFrame(DBC, n, use_cantools=True) for n in NAMES]  # cantools encode(strict=False)
    batch = TxBatch.build(batch_frames)
    assert batch is not None  # every bench message is little-endian integers
    sent = np.zeros(len(NAMES), np.int64)
    for case in range(60):
        slots = [m for m in range(len(NAMES)) if rng.random() < 0.7]
        sent[slots] += 1
        rows = {}
        for m in slots:
            info = DBC.message(NAMES[m])
            rows[m] = _values(rng, info, case)
            batch.values[m, : len(rows[m])] = rows[m]
        got = batch.encode(slots)
        assert [fid for fid, _ in got] == [batch_frames[m].frame_id for m in slots]
        for (_, data), m in zip(got, slots):
            assert isinstance(data, bytearray)
            assert data == ref[m].encode(rows[m]) == plain[m].encode(rows[m]), (NAMES[m], rows[m])
            assert ref[m].e2e is None or batch.counter[m] == ref[m].e2e.counter
    assert batch.sent.tolist() == sent.tolist()


def test_batch_frames_pass_the_e2e_checker_in_sequence_and_wrap():
    name = "PC_TrainCmd"
    info = DBC.message(name)
    batch = TxBatch.build([TxFrame(DBC, name)])
    assert batch is not None
    checker = E2eChecker(info.data_id, info.dlc)
    for k in range(40):  # counter 0..15 wraps twice
        batch.values[0, :5] = (1.0, 0.0, 0.5, k % 256, 1.0)
        ((_, data),) = batch.encode([0])
        assert data[1] & 0x0F == k % 16
        assert data[0] == frame_crc(info.data_id, data)
        assert checker.check(data) is (E2eStatus.INITIAL if k == 0 else E2eStatus.OK)


def test_an_injected_disturbance_takes_the_sender_path_and_keeps_the_sequence():
    name = "PC_AxleSpeed_B1"
    info = DBC.message(name)
    tx, ref = TxFrame(DBC, name), TxFrame(DBC, name)
    batch = TxBatch.build([tx])
    assert batch is not None
    values = [10.0, 10.0, 10.0]
    batch.values[0, :3] = values
    for _ in range(3):
        assert batch.encode([0])[0][1] == ref.encode(values)
    tx.e2e.inject("corrupt_crc", count=1)
    ref.e2e.inject("corrupt_crc", count=1)
    bad = batch.encode([0])[0][1]
    assert bad == ref.encode(values) and bad[0] != frame_crc(info.data_id, bad)
    for _ in range(3):  # the disturbance is over: compiled again, the counter continues
        assert batch.encode([0])[0][1] == ref.encode(values)


@pytest.mark.parametrize("name", NAMES)
def test_batch_build_refuses_nothing_of_the_bench_dbc(name):
    assert TxBatch.build([TxFrame(DBC, name)]) is not None
    assert TxBatch.build([TxFrame(DBC, name, use_cantools=True)]) is None  # a cantools-only frame: per frame


# --- receive ------------------------------------------------------------------------------

from hilbench.protocol import layout as lay  # noqa: E402
from hilbench.protocol.batch_codec import RxBatch  # noqa: E402
from hilbench.protocol.codec import RxFrame, RxTable  # noqa: E402

S_ECHO = 7  # BCUn_Status.Cycle
RX_NAMES = [*(lay.status(b) for b in range(1, 7)), *(lay.demand(b) for b in range(1, 7)), *lay.AIR_FORCE]


class _Node:
    """A receiver as the PC builds it: status messages with the cycle-echo validator."""

    def __init__(self, max_lag: int) -> None:
        self.expected = -1
        self.max_lag = max_lag

        def echo(v: np.ndarray) -> str | None:  # the rule of PcNode._echo_check
            if self.expected < 0:
                return None
            lag = (self.expected - int(v[S_ECHO])) % 256
            return None if lag <= self.max_lag else f"delayed (echoes cycle {int(v[S_ECHO])}, expected {self.expected})"

        self.rx = [RxFrame(DBC, n, validator=echo if n.endswith("_Status") else None, max_delta=3) for n in RX_NAMES]
        self.table = RxTable(DBC, self.rx)
        self.status = np.zeros((6, 8))
        self.answered = np.zeros(6, bool)


class _Msg:
    __slots__ = ("arbitration_id", "data", "is_extended_id", "is_remote_frame", "is_error_frame")

    def __init__(self, fid: int, data: bytes, ext: bool = False, remote: bool = False, error: bool = False) -> None:
        self.arbitration_id, self.data = fid, bytearray(data)
        self.is_extended_id, self.is_remote_frame, self.is_error_frame = ext, remote, error


def _stream(rng: np.random.Generator, n: int) -> list[tuple[int, _Msg]]:
    """(echo expected, frame): good frames, bad CRC, repeats, jumps, wrong DLC, stale echoes, foreign IDs."""
    senders = {name: TxFrame(DBC, name) for name in RX_NAMES}
    out = []
    for k in range(n):
        name = RX_NAMES[int(rng.integers(len(RX_NAMES)))]
        tx, info = senders[name], DBC.message(name)
        values = [rng.uniform(lo, hi) for lo, hi in zip(info.minimum, info.maximum)]
        if name.endswith("_Status"):
            values[S_ECHO] = float((k - int(rng.choice([0, 0, 0, 1, 2, 5]))) % 256)
        fault = rng.random()
        if fault < 0.05:
            tx.e2e.inject("freeze", count=1)
        elif fault < 0.10:
            tx.e2e.inject("skip", count=1, gap=int(rng.integers(1, 5)))
        data = tx.encode(values)
        if 0.10 <= fault < 0.15:
            data[3] ^= 0x40  # bad CRC
        elif 0.15 <= fault < 0.18:
            data = data[:-1]  # wrong DLC
        msg = _Msg(tx.frame_id, bytes(data))
        if 0.18 <= fault < 0.20:
            msg = _Msg(0x7A0, b"\x01\x02")  # unknown ID
        elif 0.20 <= fault < 0.21:
            msg = _Msg(tx.frame_id, bytes(data), ext=True)
        elif 0.21 <= fault < 0.22:
            msg = _Msg(tx.frame_id, b"", remote=True)
        elif 0.22 <= fault < 0.23:
            msg = _Msg(0, b"", error=True)
        elif 0.23 <= fault < 0.24:
            msg = _Msg(DBC.message("PC_TrainCmd").frame_id, bytes(8))  # a DBC message this node does not take
        out.append((k % 256 if rng.random() < 0.9 else -1, msg))
    return out


def _feed(table: RxTable, m: _Msg, t_ns: int) -> RxFrame | None:
    return table.feed(
        m.arbitration_id, m.data, t_ns, extended=m.is_extended_id, remote=m.is_remote_frame, error=m.is_error_frame
    )


def _state(node: _Node) -> object:
    rx = [
        (r.frames, r.usable, r.rejected, r.last_fault, r.last_valid_ns, dict(r.faults), r.checker.last_counter)
        for r in node.rx
    ]
    values = [[repr(v) for v in r.values.tolist()] for r in node.rx]  # bit-exact, NaN included
    return rx, values, node.table.stats(), node.status.tolist(), node.answered.tolist()


@pytest.mark.parametrize("max_lag", [0, 2])
def test_batch_receive_leaves_what_per_frame_feed_leaves(max_lag):
    rng = np.random.default_rng(17 + max_lag)
    stream = _stream(rng, 3000)
    ref, fast = _Node(max_lag), _Node(max_lag)
    index = {r.frame_id: i for i, r in enumerate(fast.rx[:6])}
    batch = RxBatch.build(fast.table, echo={r.frame_id: S_ECHO for r in fast.rx[:6]}, sink=index, sink_width=8)
    assert batch is not None
    batch.sink[:] = fast.status
    fast.status = batch.sink
    i, t_ns = 0, 0
    while i < len(stream):
        expected = stream[i][0]
        chunk = []
        while i < len(stream) and stream[i][0] == expected and len(chunk) < int(rng.integers(1, 20)):
            chunk.append(stream[i][1])
            i += 1
        t_ns += 10_000_000
        ref.expected = fast.expected = expected
        ref.answered[:] = fast.answered[:] = False
        for m in chunk:  # the reference: PcNode.on_frame's per-frame logic around RxTable.feed
            rx = _feed(ref.table, m, t_ns)
            if rx is not None and rx.frame_id in index:
                j = index[rx.frame_id]
                ref.status[j] = rx.values
                if int(rx.values[S_ECHO]) == expected:
                    ref.answered[j] = True
        others: list[_Msg] = []

        def fallback(m: _Msg, others: list[_Msg] = others, t_ns: int = t_ns) -> None:
            others.append(m)
            _feed(fast.table, m, t_ns)

        batch.feed(chunk, t_ns, expected, max_lag, fallback)
        fast.answered |= batch.answered
        assert all(
            m.is_extended_id
            or m.is_remote_frame
            or m.is_error_frame
            or m.arbitration_id not in index
            and m.arbitration_id not in fast.table.by_id
            for m in others
        )
        assert _state(fast) == _state(ref)
    assert sum(r.faults.get("counter frozen", 0) for r in ref.rx) > 10  # the stream did exercise the faults
    assert sum(r.rejected for r in ref.rx) > 10 and sum(r.checker.lost for r in ref.rx) > 10


def test_batch_receive_after_per_frame_feed_continues_the_counter():
    """A frame taken by RxTable.feed between two batch calls: the batch goes on from its counter."""
    node = _Node(0)
    assert RxBatch.build(node.table, echo={}, sink={}, sink_width=8) is None  # validators it cannot compile
    batch = RxBatch.build(node.table, echo={r.frame_id: S_ECHO for r in node.rx[:6]}, sink={}, sink_width=8)
    assert batch is not None
    name = lay.demand(1)
    tx = TxFrame(DBC, name)
    frames = [bytes(tx.encode([100.0, 200.0, 1.0])) for _ in range(3)]
    batch.feed([_Msg(tx.frame_id, frames[0])], 1, -1, 0, lambda m: None)
    node.table.feed(tx.frame_id, frames[1], 2)
    batch.feed([_Msg(tx.frame_id, frames[2])], 3, -1, 0, lambda m: None)
    rx = node.table.by_id[tx.frame_id]
    assert (rx.frames, rx.usable, dict(rx.faults)) == (3, 3, {})
