"""The bitrate check against the real ``ip`` tool and kernel (not a mocked subprocess).

vcan0 has no bit timing: nothing to compare.  can0, where present, is qemu's emulated Kvaser
PCI card (SJA1000 driver) that scripts/vcan-vm adds: a CAN device with real bit timing.  The
test sets its bitrate with iproute2 while it is down, and never brings it up (nothing is sent).
"""

from __future__ import annotations

import json
import shutil
import subprocess

import pytest

from hilbench.errors import TransportError
from hilbench.transport import bus as tbus

pytestmark = pytest.mark.socketcan

VM_CAN0_BITRATE = 500_000


def _ip_json(dev: str) -> str:
    ip = shutil.which("ip")
    assert ip is not None, "the socketcan tier needs iproute2's ip"
    out = subprocess.run([ip, "-details", "-json", "link", "show", dev], capture_output=True, text=True, check=False)
    if out.returncode != 0:
        pytest.skip(f"no {dev} on this kernel ({out.stderr.strip()})")
    return out.stdout


def test_vcan_has_no_bit_timing_in_the_real_ip_output() -> None:
    text = _ip_json("vcan0")
    assert json.loads(text)[0]["linkinfo"]["info_kind"] == "vcan"  # the layout the parser reads
    assert tbus.socketcan_bitrate(text) is None
    tbus.check_socketcan_bitrate("vcan0", 125_000)  # nothing to compare: no error


def test_a_missing_device_is_left_to_the_open() -> None:
    tbus.check_socketcan_bitrate("hbnone0", 500_000)  # ip fails; open_bus then names the device


def test_a_real_can_device_reports_its_bitrate_and_a_mismatch_is_refused() -> None:
    kind = json.loads(_ip_json("can0"))[0].get("linkinfo", {}).get("info_kind")
    if kind != "can":
        pytest.skip(f"can0 is not a CAN controller with bit timing (info_kind {kind!r})")
    ip = shutil.which("ip")
    assert ip is not None
    if json.loads(_ip_json("can0"))[0].get("operstate") not in ("DOWN", None):
        pytest.skip("can0 is up: this test only configures a device that is down")
    r = subprocess.run(
        [ip, "link", "set", "can0", "type", "can", "bitrate", str(VM_CAN0_BITRATE)],
        capture_output=True,
        text=True,
        check=False,
    )
    if r.returncode != 0:
        pytest.skip(f"cannot set the bitrate of can0: {r.stderr.strip()}")
    text = _ip_json("can0")
    actual = json.loads(text)[0]["linkinfo"]["info_data"]["bittiming"]["bitrate"]
    assert tbus.socketcan_bitrate(text) == actual == VM_CAN0_BITRATE
    tbus.check_socketcan_bitrate("can0", VM_CAN0_BITRATE)  # matching: no error
    with pytest.raises(
        TransportError,
        match=rf"can0: bitrate mismatch: the device runs at {VM_CAN0_BITRATE} "
        r"bit/s, bus.bitrate is 250000",
    ):
        tbus.check_socketcan_bitrate("can0", 250_000)
