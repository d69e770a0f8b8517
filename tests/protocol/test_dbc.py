"""DBC validation (structure, E2E layout, bench requirements) and bus load."""

from __future__ import annotations

import re

import pytest

from hilbench.errors import DbcError
from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.busload import bus_load, frame_bits
from hilbench.protocol.dbc import load_bench_dbc
from hilbench.protocol.layout import BenchLayout, PhysicalRange, active_bus_load, check_bench, check_ranges

TEXT = DEFAULT_DBC.read_text()
DEFAULT = BenchLayout(motor_cars=(1, 3))


def _write(tmp_path, text):
    p = tmp_path / "bench.dbc"
    p.write_text(text)
    return p


def test_embedded_dbc_passes_every_check():
    dbc = load_bench_dbc(DEFAULT_DBC)
    check_bench(dbc, DEFAULT)
    check_bench(
        dbc,
        BenchLayout(motor_cars=(2,), blending_master="BCU4", controller_only=(1, 6), command_message="DRV_BrakeCtrl"),
    )
    assert {"PC", "BCU1", "BCU6"} <= set(dbc.nodes)
    assert all(dbc.messages[n].protected for n in DEFAULT.required())


def test_missing_signal_is_one_line(tmp_path):
    text = re.sub(r" SG_ RefSpeed : .*\n", "", TEXT, count=1)  # only from PC_AxleSpeed_B1
    dbc = load_bench_dbc(_write(tmp_path, text))
    with pytest.raises(DbcError) as e:
        check_bench(dbc, DEFAULT)
    assert str(e.value) == f"{tmp_path / 'bench.dbc'}: DBC lacks signal RefSpeed in message PC_AxleSpeed_B1"


def test_wrong_unit(tmp_path):
    text = TEXT.replace('[0|1023.75] "kPa" PC', '[0|1023.75] "bar" PC', 1)
    with pytest.raises(DbcError, match=r"message BCU1_Status: signal V1Pressure: expected unit 'kPa', got 'bar'"):
        check_bench(load_bench_dbc(_write(tmp_path, text)), DEFAULT)


def test_missing_message(tmp_path):
    text = re.sub(r"BO_ 514 BCU3_Status:.*?\n\n", "", TEXT, flags=re.S)
    text = "\n".join(line for line in text.splitlines() if " 514 " not in line) + "\n"
    with pytest.raises(DbcError, match=r"DBC lacks message BCU3_Status"):
        check_bench(load_bench_dbc(_write(tmp_path, text)), DEFAULT)


def test_missing_node(tmp_path):
    text = TEXT.replace("BU_: PC BCU1 BCU2 BCU3 BCU4 BCU5 BCU6 DRV", "BU_: PC BCU1 BCU2 BCU3 BCU4 BCU5 DRV")
    with pytest.raises(DbcError, match="DBC lacks node\\(s\\) BCU6|invalid DBC"):
        load_bench_dbc(_write(tmp_path, text))


def test_crc_signal_in_wrong_place(tmp_path):
    text = TEXT.replace(" SG_ CRC8 : 0|8@1+ (1,0) [0|255]", " SG_ CRC8 : 0|7@1+ (1,0) [0|127]", 1)
    with pytest.raises(DbcError, match=r"message DRV_BrakeCtrl: signal CRC8: expected bits 0\|8"):
        load_bench_dbc(_write(tmp_path, text))


def test_garbage_file_and_missing_file(tmp_path):
    with pytest.raises(DbcError, match="invalid DBC"):
        load_bench_dbc(_write(tmp_path, "BO_ this is not a dbc"))
    with pytest.raises(DbcError, match="cannot read DBC"):
        load_bench_dbc(tmp_path / "nope.dbc")


def test_master_must_be_a_transmitter(tmp_path):
    text = TEXT.replace("BO_TX_BU_ 392 : BCU1,BCU2,BCU3,BCU4,BCU5,BCU6;", "BO_TX_BU_ 392 : BCU1;")
    dbc = load_bench_dbc(_write(tmp_path, text))
    check_bench(dbc, DEFAULT)
    with pytest.raises(DbcError, match="BCU_AirForce_A: sender BCU4 not among its transmitters"):
        check_bench(dbc, BenchLayout(motor_cars=(1, 3), blending_master="BCU4"))


def test_range_check():
    dbc = load_bench_dbc(DEFAULT_DBC)
    check_ranges(dbc, [PhysicalRange("BCU1_Status", "BcPressure", 0.0, 800.0, "supply pressure")])
    with pytest.raises(DbcError, match=r"signal Achieved: range \[0, 163830\] N does not cover electric brake"):
        check_ranges(dbc, [PhysicalRange("PC_EBrake_C1", "Achieved", 0.0, 2e5, "electric brake F_e0")])


def test_frame_bits_literature_values():
    # Tindell/Davis worst case: 8-byte frame 135 bits (standard ID), 160 bits (extended ID)
    assert frame_bits(8) == 135
    assert frame_bits(8, extended=True) == 160
    assert frame_bits(0) == 55  # 47 fixed + floor(33/4) = 8 stuff bits
    assert frame_bits(8, worst_case_stuffing=False) == 111


def test_default_set_bus_load_within_half_of_500k():
    dbc = load_bench_dbc(DEFAULT_DBC)
    load = active_bus_load(dbc, DEFAULT, 500_000)
    # independent sum: frames per 10 ms window of the default set, bits from the literature formula
    per_10ms = (
        1 * frame_bits(5)
        + 6 * frame_bits(7)
        + 6 * frame_bits(8)  # 10 ms
        + (2 * frame_bits(5) + 6 * frame_bits(6) + 2 * frame_bits(7) + 2 * frame_bits(4)) / 2  # 20 ms
        + 3 * frame_bits(4) / 10
    )  # 100 ms
    assert load.bits_per_s == pytest.approx(per_10ms * 100)
    assert load.load <= 0.50
    assert bus_load([(8, 0.01, False)], 500_000).load == pytest.approx(135 * 100 / 500_000)
