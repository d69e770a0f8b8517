"""can-utils (Debian ``can-utils``) as independent peers on a real SocketCAN channel.

``candump``, ``canplayer`` and ``cansend`` are C programs with their own frame
formatting and parsing, so agreeing with them checks hilbench and python-can against
something that shares none of their code.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import time
from pathlib import Path
from types import TracebackType

import can
import pytest

__all__ = [
    "CAN_UTILS",
    "require_can_utils",
    "recv_n",
    "is_probe",
    "Candump",
    "cansend",
    "cansend_spec",
    "frame_key",
    "wire_key",
    "FrameKey",
]

CAN_UTILS = ("candump", "canplayer", "cansend")
PROBE_ID = 0x7FE  # kept out of the frames under test; probe frames are dropped from recordings
RCVBUF_BYTES = 8 << 20
PEER_TIMEOUT_S = 60.0  # generous: inside the tcg VM everything runs ~20x slower

FrameKey = tuple[int, bool, bool, int, bytes]


def require_can_utils() -> None:
    missing = [p for p in CAN_UTILS if shutil.which(p) is None]
    if missing:
        pytest.fail(
            f"{', '.join(missing)} not found: install the Debian package can-utils (apt-get install can-utils)",
            pytrace=False,
        )


def is_probe(msg: can.Message) -> bool:
    return not msg.is_extended_id and msg.arbitration_id == PROBE_ID


def recv_n(
    bus: can.BusABC, n: int, timeout_s: float = PEER_TIMEOUT_S, *, drop_probes: bool = False
) -> list[can.Message]:
    """Exactly the next ``n`` frames (optionally not counting :class:`Candump`'s probes)."""
    got: list[can.Message] = []
    while len(got) < n:
        msg = bus.recv(timeout=timeout_s)
        assert msg is not None, f"received {len(got)} of {n} frames, then nothing for {timeout_s} s"
        if not (drop_probes and is_probe(msg)):
            got.append(msg)
    return got


def frame_key(msg: can.Message) -> FrameKey:
    """What identifies a classic CAN frame on the wire (timestamps and channel aside)."""
    data = b"" if msg.is_remote_frame else bytes(msg.data)
    return (msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame, msg.dlc, data)


def wire_key(msg: can.Message) -> tuple[object, ...]:
    """frame_key without the DLC of remote frames: python-can 4.6's candump writer drops it
    (``123#R``), see test_candump.py's xfail test."""
    key = frame_key(msg)
    return key[:3] if msg.is_remote_frame else key


def cansend(channel: str, msg: can.Message) -> None:
    spec = cansend_spec(msg)
    out = subprocess.run(["cansend", channel, spec], capture_output=True, text=True, timeout=PEER_TIMEOUT_S)
    assert out.returncode == 0, f"cansend {channel} {spec}: {out.stderr.strip()}"


def cansend_spec(msg: can.Message) -> str:
    """``cansend`` frame syntax: ``123#DEAD``, ``1F334455#11``, ``123#R`` / ``123#R4``."""
    ident = f"{msg.arbitration_id:08X}" if msg.is_extended_id else f"{msg.arbitration_id:03X}"
    if msg.is_remote_frame:
        return f"{ident}#R{msg.dlc if msg.dlc else ''}"
    return f"{ident}#{bytes(msg.data).hex().upper()}"


class Candump:
    """``candump -L CHANNEL`` recording to a file, synchronised with probe frames.

    On enter, probe frames are sent until candump has written one (so it is listening);
    on :meth:`stop`, a last probe is sent and awaited (so every earlier frame is on disk,
    the kernel keeps the order), then candump is stopped with SIGINT.
    """

    def __init__(self, bus: can.BusABC, channel: str, path: Path) -> None:
        self.bus = bus
        self.channel = channel
        self.path = path
        self._out = path.open("w")
        # -r: an 8 MiB socket buffer (~8000 frames): in the VM candump can be descheduled for
        # hundreds of cycles while a session keeps going; the default ~200 frames overflow
        self._proc = subprocess.Popen(
            ["candump", "-L", "-r", str(RCVBUF_BYTES), channel], stdout=self._out, stderr=subprocess.PIPE
        )
        self._probes = 0

    def __enter__(self) -> Candump:
        self._sync()
        return self

    def __exit__(self, et: type[BaseException] | None, e: BaseException | None, tb: TracebackType | None) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        self._out.close()

    def _last_probe(self) -> int:
        """Highest probe number candump has written so far (-1: none)."""
        tag = f" {self.channel} {PROBE_ID:03X}#"
        seen = [int(line.split("#", 1)[1], 16) for line in self.path.read_text().splitlines() if tag in line]
        return max(seen, default=-1)

    def _sync(self) -> None:
        """Send numbered probes until candump has written one sent by this call."""
        first = self._probes
        deadline = time.monotonic() + PEER_TIMEOUT_S
        while self._last_probe() < first:
            if self._proc.poll() is not None:
                err = self._proc.stderr.read().decode(errors="replace").strip() if self._proc.stderr else ""
                raise AssertionError(f"candump exited with {self._proc.returncode}: {err}")
            if time.monotonic() > deadline:
                raise AssertionError(f"candump wrote no probe frame within {PEER_TIMEOUT_S} s")
            self.bus.send(
                can.Message(arbitration_id=PROBE_ID, data=self._probes.to_bytes(2, "big"), is_extended_id=False)
            )
            self._probes += 1
            time.sleep(0.05)

    def stop(self) -> list[can.Message]:
        """Flush through a last probe, stop candump, return the recorded frames (probes dropped)."""
        self._sync()
        self._proc.send_signal(signal.SIGINT)
        self._proc.wait(timeout=PEER_TIMEOUT_S)
        self._out.close()
        return [m for m in can.LogReader(self.path) if not is_probe(m)]
