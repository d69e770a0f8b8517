"""Writes tests/data/traces/trace.* : 0.2 s of a small bus, one frame set in every format.

Frames (encoded with tests/data/traces/fixture.dbc where the DBC knows them):
A_Status (0x100) and B_Ext (0x18FF0010, 29-bit, big endian) every 10 ms, A_Mux
(0x101) every 20 ms alternating pages 0/1, B_Float (0x200, IEEE floats) every
50 ms, B_FD (0x300, CAN FD 64 bytes, BRS) every 100 ms, A_Heartbeat (0x400, no
signals) every 100 ms, IDs the DBC does not know (0x7FF, 0x1ABCDEF0), one remote
frame and one bus error frame.  Run via scripts/make-trace-fixtures [--out DIR].
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import cantools

from hilbench.replay.writers import write_trace
from hilbench.transport.frames import FLAG_BRS, FLAG_ERROR, FLAG_FD, FLAG_REMOTE, FLAG_RX, Frame

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "traces"
T0_S = 1_700_000_000.0
SUFFIXES = (".log", ".asc", ".blf", ".trc", ".csv", ".log.gz", ".asc.gz", ".blf.gz", ".trc.gz", ".csv.gz")


def frames() -> list[Frame]:
    db = cantools.database.load_file(DATA / "fixture.dbc")
    out: list[Frame] = []

    def add(t_ms: int, name: str, values: dict[str, float]) -> None:
        msg = db.get_message_by_name(name)
        data = msg.encode(values)
        flags = FLAG_RX | (FLAG_FD | FLAG_BRS if msg.is_fd else 0)
        out.append((T0_S + t_ms / 1000, msg.frame_id, msg.is_extended_frame, flags, data, len(data), "can0", 0))

    for k in range(20):
        t = 10 * k
        add(
            t,
            "A_Status",
            {
                "Speed": 20 - 0.25 * k,
                "Accel": -0.8 + 0.01 * k,
                "Pressure": 100 + 17.5 * k,
                "Mode": 1 if k < 15 else 2,
                "Counter": k,
            },
        )
        add(t + 1, "B_Ext", {"Position": 1.5 + 0.2 * k, "Delta": -k * 37, "Level": 50 + k / 2})
        if k % 2 == 0:
            page = (k // 2) % 2
            signal = {"Temp": -12.5 + k} if page == 0 else {"Volt": 24 + k / 10}
            add(t + 2, "A_Mux", {"Page": page, **signal, "Common": 200 - k})
        if k % 5 == 0:
            add(t + 3, "B_Float", {"Gain": math.pi * (k + 1), "Ratio": -1.5 / (k + 1)})
        if k % 10 == 0:
            add(t + 4, "B_FD", {"Word0": 0xDEADBEEF - k, "Last": k})
            add(t + 5, "A_Heartbeat", {})
        if k % 4 == 1:
            out.append((T0_S + (t + 6) / 1000, 0x7FF, False, FLAG_RX, bytes([k, 0xAA]), 2, "can0", 0))
            out.append((T0_S + (t + 7) / 1000, 0x1ABCDEF0, True, FLAG_RX, bytes(range(k % 8)), k % 8, "can0", 0))
    out.append((T0_S + 0.0555, 0x100, False, FLAG_RX | FLAG_REMOTE, b"", 8, "can0", 0))
    out.append((T0_S + 0.1234, 0x080, True, FLAG_RX | FLAG_ERROR, bytes(8), 8, "can0", 0))
    out.sort(key=lambda f: f[0])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=DATA, help="output directory (default tests/data/traces)")
    out_dir = parser.parse_args().out
    out_dir.mkdir(parents=True, exist_ok=True)
    fs = frames()
    for suffix in SUFFIXES:
        path = out_dir / f"trace{suffix}"
        write_trace(path, fs)
        print(f"wrote {path} ({len(fs)} frames in)")


if __name__ == "__main__":
    main()
