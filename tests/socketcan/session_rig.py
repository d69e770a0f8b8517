"""A bench on vcan0 from separate processes: ``hilbench emulate`` (two processes) and ``hilbench run``.

The rig writes its own configuration (the scenario's vehicle config with the bus on
SocketCAN vcan0 and every BCU external), starts the emulators and waits for their
"ready" lines, and runs sessions in their own process while the test watches the trace
grow, injects frames with ``cansend`` or kills an emulator.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import sys
import threading
import time
import traceback
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

import hilbench.cli.main as cli
from hilbench.paths import SCENARIO_DIR

__all__ = [
    "BASE_SCENARIO",
    "SPEED_KMH",
    "write_scenario",
    "write_bus_config",
    "Emulators",
    "SessionProc",
    "ForkedCli",
    "vcan_bus",
    "SessionResult",
    "RUN_FLAGS",
    "REFERENCE_ENV",
    "reference_session",
    "host_reference",
    "sources_key",
]

BASE_SCENARIO = SCENARIO_DIR / "ep_compound_45kmh.yaml"
SPEED_KMH = 15.0  # the EP compound stop from a lower speed: ~730 cycles, affordable in the tcg VM
READY_TIMEOUT_S = 300.0
SESSION_TIMEOUT_S = 400.0
RUN_FLAGS = ("--no-report", "--no-live")  # the brake test report and live view are tested elsewhere
REFERENCE_ENV = "HILBENCH_TIER_REFERENCE"
"""A folder where scripts/test ran :func:`reference_session` on the host before the VM boot."""


class ForkedCli:
    """``hilbench ARGS...`` in a forked child process: its own PID, sockets and signals.

    Forked rather than exec'd so the child starts with the parent's imported modules and
    compiled numba kernels: in the tcg VM a fresh interpreter spends ~40 s importing
    numpy/numba/python-can, six of them several minutes.  The child runs exactly
    ``hilbench.cli.main.main(ARGS)``, output to ``log``.
    """

    def __init__(self, argv: list[str], log: Path) -> None:
        self.log = log
        self.returncode: int | None = None
        others = [t.name for t in threading.enumerate() if t is not threading.current_thread()]
        assert not others, f"fork with threads running ({others}): the child could inherit a held lock"
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # child: must never return into pytest (a second pytest on the same files)
            signal.signal(signal.SIGINT, signal.SIG_DFL)  # no KeyboardInterrupt here: a SIGINT before
            rc = 70  # main() installs its handler just ends it
            try:
                try:
                    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
                    os.dup2(fd, 1)
                    os.dup2(fd, 2)
                    sys.stdout = sys.stderr = open(1, "w", buffering=1, closefd=False)  # noqa: SIM115
                    logging.root.handlers.clear()  # pytest's capture handlers: let main() log to stderr
                    rc = cli.main(argv)
                except BaseException:  # noqa: BLE001 - report whatever happened, then leave
                    traceback.print_exc()
                sys.stdout.flush()
            finally:
                os._exit(rc)
        self.pid = pid

    def output(self) -> str:
        # the forked child creates the log: it may not exist yet right after the fork
        return self.log.read_text(errors="replace") if self.log.exists() else ""

    def poll(self) -> int | None:
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout_s: float) -> int:
        deadline = time.monotonic() + timeout_s
        while self.poll() is None:
            if time.monotonic() > deadline:
                self.kill()
                raise AssertionError(f"hilbench still running after {timeout_s} s: {self.output()[-800:]}")
            time.sleep(0.1)
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, sig: int) -> None:
        if self.poll() is None:
            os.kill(self.pid, sig)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)
        while self.poll() is None:
            time.sleep(0.05)


def write_scenario(
    dirpath: Path, *, time_limit_s: float | None = None, name: str = "scenario", **overrides: Any
) -> Path:
    """BASE_SCENARIO from SPEED_KMH, its vehicle config made absolute (optionally cut short,
    other scenario keys overridden)."""
    data = yaml.safe_load(BASE_SCENARIO.read_text())
    data["name"] = f"{data['name']}_from_{SPEED_KMH:g}kmh"
    data["initial_speed_kmh"] = SPEED_KMH
    data["config"] = str((BASE_SCENARIO.parent / data["config"]).resolve())
    if time_limit_s is not None:
        data["time_limit_s"] = time_limit_s
    data.update(overrides)
    path = dirpath / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def write_bus_config(dirpath: Path, name: str, vehicle_config: Path, **bus: Any) -> Path:
    """``extends`` the vehicle config; ``bus`` overrides (e.g. interface, nodes, timeouts)."""
    path = dirpath / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"extends": [str(vehicle_config)], "bus": bus}, sort_keys=False))
    return path


def vcan_bus(lockstep_timeout_s: float) -> dict[str, Any]:
    return {
        "interface": "socketcan",
        "channel": "vcan0",
        "lockstep_timeout_s": lockstep_timeout_s,
        "nodes": {f"BCU{i}": "external" for i in range(1, 7)},
    }


class Emulators:
    """``hilbench emulate --config C`` processes on vcan0, each with its own log: the BCUs in
    ``alone`` one per process (a test can kill one BCU's process), the others together in one
    (``--in-process``: one bus connection, frames between them delivered inside the process).

    Not six processes: each ``hilbench emulate`` loads the bench (YAML, DBC) and warms its
    kernels, 0.3-0.7 s of host CPU, and then wakes for every frame on the bus; under tcg six
    of them took 73-100 s to be ready and slowed every lock-step cycle.  Three processes on
    the bus (the PC, the five, the one) still exercise SocketCAN between separate sockets.
    """

    def __init__(self, config: Path, logdir: Path, *, alone: tuple[int, ...] = ()) -> None:
        together = tuple(n for n in range(1, 7) if n not in alone)
        groups = [g for g in (together, *((n,) for n in alone)) if g]
        self.procs: dict[tuple[int, ...], ForkedCli] = {}
        for g in groups:
            argv = ["emulate", "--config", str(config), *(a for n in g for a in ("--bcu", str(n)))]
            if len(g) > 1:
                argv.append("--in-process")
            self.procs[g] = ForkedCli(argv, logdir / f"emulate_bcu{''.join(map(str, g))}.txt")

    def _group(self, n: int) -> tuple[int, ...]:
        return next(g for g in self.procs if n in g)

    def output(self, n: int) -> str:
        return self.procs[self._group(n)].output()

    def wait_ready(self, timeout_s: float = READY_TIMEOUT_S) -> float:
        """Seconds until every emulator process printed its ready line (after its warm-up)."""
        t0 = time.monotonic()
        while True:
            waiting = [g for g, p in self.procs.items() if "ready on socketcan:vcan0" not in p.output()]
            if not waiting:
                return time.monotonic() - t0
            dead = [g for g in waiting if self.procs[g].poll() is not None]
            if dead:
                p = self.procs[dead[0]]
                raise AssertionError(f"emulator of BCU{dead[0]} exited with {p.returncode}: {p.output()[-800:]}")
            if time.monotonic() - t0 > timeout_s:
                raise AssertionError(f"emulators of BCU{waiting} not ready within {timeout_s} s")
            time.sleep(0.2)

    def kill(self, n: int) -> None:
        """SIGKILL BCU ``n``'s process: the BCU dies without a word, as a controller losing power would."""
        g = self._group(n)
        assert g == (n,), f"BCU{n} shares its process with BCU{g}: start it in `alone`"
        self.procs[g].kill()

    def stop(self) -> dict[tuple[int, ...], str]:
        """SIGINT every live emulator (each prints its statistics line), return all outputs."""
        for p in self.procs.values():
            p.send_signal(signal.SIGINT)
        for p in self.procs.values():
            try:
                p.wait(timeout_s=60)
            except AssertionError:
                pass
        return {g: p.output() for g, p in self.procs.items()}


@dataclass
class SessionResult:
    out: Path
    returncode: int
    output: str

    @property
    def summary(self) -> dict[str, Any]:
        return json.loads((self.out / "summary.json").read_text())


class SessionProc:
    """``hilbench run CONFIG --scenario S --lockstep|--realtime --out DIR`` in its own process."""

    def __init__(self, config: Path, scenario: Path, out: Path, *, lockstep: bool = True) -> None:
        self.out = out
        self.trace = out / "trace.log"
        self._parsed = 0  # bytes of the trace parsed by trace_frames
        self._payloads: defaultdict[int, list[bytes]] = defaultdict(list)
        out.mkdir(parents=True, exist_ok=True)
        mode = ["--lockstep"] if lockstep else ["--realtime"]
        self.proc = ForkedCli(
            ["run", str(config), "--scenario", str(scenario), *mode, "--out", str(out), *RUN_FLAGS],
            out.parent / f"{out.name}.txt",
        )

    def trace_frames(self, frame_id: int) -> list[bytes]:
        """Payloads of one standard ID in the trace so far (flushed every few cycles).

        Parses only the lines appended since the last call (a line not yet complete waits for
        the next): the tests poll this every 0.5 s while the session runs, and re-reading the
        whole growing trace each time took CPU from the session's processes under tcg."""
        if not self.trace.exists():
            return []
        with self.trace.open("rb") as f:
            if f.seek(0, os.SEEK_END) < self._parsed:  # a new file: start over
                self._parsed, self._payloads = 0, defaultdict(list)
            f.seek(self._parsed)
            chunk = f.read()
        end = chunk.rfind(b"\n") + 1
        self._parsed += end
        for line in chunk[:end].decode(errors="replace").splitlines():
            ident, _, data = line.split()[2].partition("#") if line.count(" ") >= 2 else ("", "", "")
            if len(ident) == 3 and not data.startswith("R"):
                self._payloads[int(ident, 16)].append(bytes.fromhex(data))
        return list(self._payloads[frame_id])

    def wait_until(self, what: str, done: Callable[[], bool], timeout_s: float = SESSION_TIMEOUT_S) -> None:
        t0 = time.monotonic()
        while not done():
            if self.proc.poll() is not None:
                raise AssertionError(
                    f"session ended ({self.proc.returncode}) before {what}: {self.proc.output()[-800:]}"
                )
            if time.monotonic() - t0 > timeout_s:
                raise AssertionError(f"no {what} after {timeout_s} s")
            time.sleep(0.5)

    def interrupt(self) -> None:
        self.proc.send_signal(signal.SIGINT)

    def wait(self, timeout_s: float = SESSION_TIMEOUT_S) -> SessionResult:
        rc = self.proc.wait(timeout_s)
        return SessionResult(self.out, rc, self.proc.output())


def sources_key() -> str:
    """The key of hilbench's sources (the numba cache folder's name): a reference run by other
    sources is not this code's reference.  Read from ``numba.config.CACHE_DIR``, which
    ``import hilbench.jit`` sets to ``cache_dir()``: computing it again reads and hashes every
    hilbench source (0.7 s on the host, ~6,500 stat calls: many seconds under tcg over the VM's 9p)."""
    import numba

    import hilbench.jit  # noqa: F401  (sets numba.config.CACHE_DIR)

    return Path(numba.config.CACHE_DIR).name  # type: ignore[attr-defined]  # numba.config is untyped


def reference_session(dirpath: Path, *, name: str = "reference", **scenario: Any) -> Path:
    """The tier's scenario on python-can's in-process virtual bus, emulators in process, lock-step
    (deterministic: the same figures on the host and in the VM).  Also loads every kernel the
    tier's sessions use into this process.  Returns the session folder."""
    dirpath.mkdir(parents=True, exist_ok=True)
    path = write_scenario(dirpath, name=f"{name}_scenario", **scenario)
    vehicle = Path(yaml.safe_load(path.read_text())["config"])
    config = write_bus_config(dirpath, f"{name}_virtual", vehicle, interface="virtual")
    out = dirpath / name
    rc = cli.main(["run", str(config), "--scenario", str(path), "--lockstep", "--out", str(out), *RUN_FLAGS])
    if rc != 0:
        raise AssertionError(f"the reference session on the virtual bus ended with {rc} ({out})")
    (out / "sources.key").write_text(sources_key() + "\n")
    return out


def host_reference() -> Path | None:
    """The reference folder scripts/test made on the host for these sources (None: none)."""
    base = os.environ.get(REFERENCE_ENV)
    if not base:
        return None
    out = Path(base) / "reference"
    key = out / "sources.key"
    if not (out / "summary.json").is_file() or not key.is_file() or key.read_text().strip() != sources_key():
        return None
    return out


if __name__ == "__main__":  # scripts/test: python -m tests.socketcan.session_rig DIR (on the host)
    reference_session(Path(sys.argv[1]))
