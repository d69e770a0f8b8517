"""CRC-8/AUTOSAR and alive counter: catalogue value, bitwise hand computation, status vectors."""

from __future__ import annotations

import pytest

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.codec import TxFrame
from hilbench.protocol.dbc import load_bench_dbc
from hilbench.protocol.e2e import E2eChecker, E2eSender, E2eStatus, crc8_autosar, frame_crc


def crc8_bitwise(data: bytes) -> int:
    """CRC-8/AUTOSAR bit by bit: poly 0x2F, init 0xFF, MSB first, xorout 0xFF."""
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x2F) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def test_catalogue_check_value():
    # reveng catalogue, CRC-8/AUTOSAR: check = 0xDF for "123456789"
    assert crc8_bitwise(b"123456789") == 0xDF
    assert crc8_autosar(b"123456789") == 0xDF


def test_crc_of_a_zero_byte_by_hand():
    # init 0xFF ^ 0x00 = FF; per bit: MSB set -> (x<<1)^2F, else x<<1:
    # FF->D1->8D->35->6A->D4->87->21->42 ; xorout: 42 ^ FF = BD
    assert crc8_bitwise(b"\x00") == 0xBD
    assert crc8_autosar(b"\x00") == 0xBD


@pytest.fixture(scope="module")
def dbc():
    return load_bench_dbc(DEFAULT_DBC)


@pytest.mark.parametrize(
    "name,values",
    [
        ("PC_TrainCmd", [1, 2, 0.8, 17, 1]),
        ("BCU3_Status", [512.25, 301.0, 300.0, 1, 0, 0, 0, 17]),
        ("PC_AxleSpeed_B6", [12.5, 12.4975, 12.5]),
    ],
)
def test_frame_crc_matches_bitwise_hand_computation(dbc, name, values):
    tx = TxFrame(dbc, name)
    for expected_counter in (0, 1, 2):
        data = tx.encode(values)
        data_id = dbc.message(name).data_id
        assert data[1] & 0x0F == expected_counter
        assert data[0] == crc8_bitwise(bytes([data_id & 0xFF, data_id >> 8]) + bytes(data[1:]))
        assert frame_crc(data_id, data) == data[0]


def test_counter_wraps_and_checker_accepts_every_frame():
    tx, rx = E2eSender(0x1234), E2eChecker(0x1234, 4)
    seen = []
    for i in range(40):
        data = bytearray([0, 0x50, i & 0xFF, 7])
        tx.protect(data)
        seen.append(data[1] & 0x0F)
        assert data[1] & 0xF0 == 0x50  # high nibble of byte 1 untouched
        assert rx.check(data) == (E2eStatus.INITIAL if i == 0 else E2eStatus.OK)
    assert seen[:17] == list(range(16)) + [0]


def _frame(tx: E2eSender, payload: int) -> bytearray:
    data = bytearray([0, 0, payload, 0])
    tx.protect(data)
    return data


def test_fault_injection_vectors():
    tx, rx = E2eSender(0x0101), E2eChecker(0x0101, 4)
    sent = []

    def check(payload):
        data = _frame(tx, payload)
        sent.append(data[1] & 0x0F)
        return rx.check(data)

    assert [check(1), check(2)] == [E2eStatus.INITIAL, E2eStatus.OK]
    tx.inject("freeze", count=2)
    assert [check(3), check(4)] == [E2eStatus.FROZEN, E2eStatus.FROZEN]
    assert check(5) == E2eStatus.OK
    tx.inject("skip", count=1)
    assert [check(6), check(7)] == [E2eStatus.SKIPPED, E2eStatus.OK]  # re-synchronised after the jump
    tx.inject("corrupt_crc")
    assert [check(i) for i in range(3)] == [E2eStatus.CRC_ERROR] * 3
    tx.clear()
    assert check(8) == E2eStatus.SKIPPED  # three counters went by behind the bad CRCs
    assert check(9) == E2eStatus.OK
    assert sent == [0, 1, 1, 1, 2, 4, 5, 6, 7, 8, 9, 10]


def test_wrong_data_id_and_length_are_refused():
    tx = E2eSender(0x0202)
    data = _frame(tx, 1)
    assert E2eChecker(0x0203, 4).check(data) == E2eStatus.CRC_ERROR
    assert E2eChecker(0x0202, 5).check(data) == E2eStatus.WRONG_LENGTH


def test_single_bit_flips_are_all_detected():
    tx = E2eSender(0xB200)
    good = bytearray(8)
    good[2:] = b"\x11\x22\x33\x44\x55\x66"
    tx.protect(good)
    for bit in range(64):
        bad = bytearray(good)
        bad[bit // 8] ^= 1 << (bit % 8)
        assert frame_crc(0xB200, bad) != bad[0], bit


def test_unknown_disturbance_mode_refused():
    with pytest.raises(ValueError, match="disturbance mode"):
        E2eSender(1).inject("random")
