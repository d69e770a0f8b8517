"""Re-simulation: the PC-side model driven by a trace's BCU frames, compared with its PC frames.

The trace is cut into cycles at the PC's ``PC_TrainCmd`` (the last PC frame of every
cycle).  Per cycle k, as the PC does in a session (:class:`hilbench.runtime.pc.PcNode`):
the recorded frames that the PC did not send (BCU status, demand, blending, driver
command) go into the PC node first, then the train model advances one cycle, then the
PC node encodes its frames of cycle k with the recorded train command (mode, demand,
blended: an input, not a model output) - and each of these is compared, signal by
signal, with the frame of the same ID the PC sent in the recording.

A recorded lock-step session re-simulates exactly (same code, same inputs, same
order): every error is 0.  Per-signal tolerance: 2 units of the signal's DBC
resolution unless overridden (``<Message>.<Signal>`` fnmatch patterns).  Outputs in
``out_dir``: ``signals.csv``, ``summary.json``, ``config.resolved.yaml`` (as ``hilbench
sim``/``run``) and ``diff.json`` (per signal: max and RMS error, tolerance, time of
the largest error and of the first error above tolerance; the verdict).  Times are
the model's (s from the start of the session).
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cantools.database.can import Message as DbcMessage

from hilbench import __version__
from hilbench.errors import ReplayError
from hilbench.physics.train_params import LOAD_CASES
from hilbench.protocol import layout as lay
from hilbench.protocol.dbc import decode_numbers
from hilbench.replay.badinput import BadInput
from hilbench.replay.traces import Trace
from hilbench.runtime.bench import Bench
from hilbench.runtime.pc import PcNode
from hilbench.runtime.session import RunSpec, _Samples
from hilbench.sim.outputs import write_session, write_summary_json
from hilbench.sim.recording import SimRecording
from hilbench.sim.summary import summarize
from hilbench.transport.frames import FLAG_ERROR, FLAG_REMOTE, Frame

DIFF_JSON = "diff.json"
PC_NODE = "PC"
DEFAULT_TOLERANCE_LSB = 2.0


@dataclass(slots=True)
class SignalDiff:
    """Running comparison of one PC signal (re-simulated - recorded)."""

    name: str
    unit: str
    tolerance: float
    n: int = 0
    max_abs: float = 0.0
    sum_sq: float = 0.0
    t_max_s: float | None = None
    first_exceeded_s: float | None = None
    first_exceeded_error: float | None = None

    def add(self, error: float, t_s: float) -> None:
        e = abs(error)
        self.n += 1
        self.sum_sq += error * error
        if e > self.max_abs or self.t_max_s is None:
            self.max_abs, self.t_max_s = e, t_s
        if e > self.tolerance * (1 + 1e-9) + 1e-12 and self.first_exceeded_s is None:  # float noise at the limit
            self.first_exceeded_s, self.first_exceeded_error = t_s, error

    @property
    def passed(self) -> bool:
        return self.first_exceeded_s is None

    def as_dict(self) -> dict[str, Any]:
        def t(v: float | None) -> float | None:
            return None if v is None else round(v, 6)

        return {
            "unit": self.unit,
            "tolerance": self.tolerance,
            "samples": self.n,
            "max_abs_error": self.max_abs,
            "rms_error": math.sqrt(self.sum_sq / self.n) if self.n else None,
            "time_of_max_s": t(self.t_max_s),
            "first_divergence_time_s": t(self.first_exceeded_s),
            "error_at_first_divergence": self.first_exceeded_error,
            "passed": self.passed,
        }


@dataclass(slots=True)
class ResimResult:
    diffs: dict[str, SignalDiff]
    cycles: int = 0
    missing_in_trace: dict[str, int] = field(default_factory=dict)
    summary: dict[str, Any] = field(default_factory=dict)
    #: per PC message: recorded frames shorter / longer than the DBC message (compared on the
    #: signals wholly within the recorded bytes, as cantools' allow_truncated decodes them)
    short: dict[str, int] = field(default_factory=dict)
    long: dict[str, int] = field(default_factory=dict)

    @property
    def failed(self) -> list[SignalDiff]:
        """Signals out of tolerance, earliest first divergence first."""
        bad = [d for d in self.diffs.values() if not d.passed]
        return sorted(bad, key=lambda d: (d.first_exceeded_s or 0.0, d.name))

    @property
    def passed(self) -> bool:
        return not self.failed and not self.missing_in_trace


def tolerance_for(name: str, scale: float, overrides: list[tuple[str, float]]) -> float:
    """The last matching ``(pattern, tolerance)`` override, else 2 resolution steps."""
    for pattern, value in reversed(overrides):
        if fnmatch.fnmatchcase(name, pattern):
            return value
    return DEFAULT_TOLERANCE_LSB * abs(scale)


class _Compared:
    """The PC messages compared: decoder, data-signal names and their diffs."""

    def __init__(self, bench: Bench, overrides: list[tuple[str, float]]) -> None:
        self.by_id: dict[int, tuple[DbcMessage, tuple[str, ...]]] = {}
        self.diffs: dict[str, SignalDiff] = {}
        for name, info in bench.dbc.messages.items():
            if PC_NODE not in info.senders or name == lay.TRAIN_CMD:
                continue
            msg = bench.dbc.cantools_message(name)
            self.by_id[info.frame_id] = (msg, info.signals)
            for sig_name in info.signals:
                sig = msg.get_signal_by_name(sig_name)
                full = f"{name}.{sig_name}"
                self.diffs[full] = SignalDiff(full, sig.unit or "", tolerance_for(full, sig.scale, overrides))

    def compare(self, frame_id: int, resim: bytes, recorded: bytes, t_s: float, result: ResimResult) -> None:
        msg, signals = self.by_id[frame_id]
        a = decode_numbers(msg, resim)
        name = msg.name
        if len(recorded) != msg.length:
            other = result.short if len(recorded) < msg.length else result.long
            other[name] = other.get(name, 0) + 1
        b = decode_numbers(msg, recorded, allow_truncated=True)
        for s in signals:
            if s in b:
                self.diffs[f"{name}.{s}"].add(float(a[s]) - float(b[s]), t_s)


def _constant(command: tuple[float, float, float]) -> Callable[[float], tuple[float, float, float]]:
    """The PC's command source for one re-simulated cycle: the recorded command."""
    return lambda _t: command


def _cycles(
    frames: Iterator[Frame], cmd_id: int, pc_ids: set[int]
) -> Iterator[tuple[list[Frame], dict[int, bytes], Frame]]:
    """(frames for the PC node, the PC's recorded frames by ID, the train command) per cycle."""
    inbound: list[Frame] = []
    sent: dict[int, bytes] = {}
    for frame in frames:
        fid = frame.arbitration_id
        if frame.is_extended_id or frame.flags & (FLAG_REMOTE | FLAG_ERROR) or fid not in pc_ids:
            inbound.append(frame)
        elif fid == cmd_id:
            yield inbound, sent, frame
            inbound, sent = [], {}
        else:
            sent[fid] = frame.data


def resimulate(
    trace: Trace,
    bench: Bench,
    spec: RunSpec,
    out_dir: Path,
    *,
    tolerances: list[tuple[str, float]] | None = None,
    bad: BadInput | None = None,
) -> ResimResult:
    """Re-simulate ``trace`` with ``bench`` from the initial state of ``spec``; write ``out_dir``.

    :raises ReplayError: the trace does not start at cycle 0, skips a cycle, or was
        recorded with another load case.
    """
    bad = bad or BadInput()
    cfg = bench.bus
    pc = PcNode(
        bench,
        initial_speed_m_s=spec.initial_speed_m_s,
        load_case=spec.load_case,
        track=spec.track,
        lockstep=True,
        init_time_s=spec.brake_initiation_time_s,
    )
    pc.valve_test = list(spec.valve_test) if spec.valve_test is not None else None
    compared = _Compared(bench, tolerances or [])
    cmd_info = bench.dbc.message(lay.TRAIN_CMD)
    cmd_msg = bench.dbc.cantools_message(lay.TRAIN_CMD)
    pc_ids = {i.frame_id for i in bench.dbc.messages.values() if PC_NODE in i.senders}
    samples = _Samples(int(spec.time_limit_s / cfg.cycle_s) + 2)
    emergency_decel = bench.control.demand.emergency_decel_m_s2
    result = ResimResult(diffs=compared.diffs)
    command = (0.0, 0.0, 0.0)
    t_first: float | None = None
    for k, (inbound, sent, cmd_frame) in enumerate(_cycles(trace.frames(bad), cmd_info.frame_id, pc_ids)):
        if t_first is None:
            t_first = inbound[0].t_s if inbound else cmd_frame.t_s
        now_ns = round((cmd_frame.t_s - t_first) * 1e6) * 1000  # µs-resolution trace times
        for f in inbound:
            pc.on_frame(
                f.arbitration_id,
                f.data,
                round((f.t_s - t_first) * 1e6) * 1000,
                extended=f.is_extended_id,
                remote=bool(f.flags & FLAG_REMOTE),
                error=bool(f.flags & FLAG_ERROR),
            )
        cmd = decode_numbers(cmd_msg, cmd_frame.data)
        if int(cmd["Cycle"]) != k % 256:
            raise ReplayError(
                f"{trace.path}: {trace.where(cmd_frame.pos)}: {lay.TRAIN_CMD} of cycle "
                f"{int(cmd['Cycle'])} where cycle {k % 256} was expected (re-simulation needs the "
                "whole session from its first cycle)"
            )
        if k == 0 and LOAD_CASES[int(cmd["LoadCase"])] != spec.load_case:
            raise ReplayError(
                f"{trace.path}: recorded with load case {LOAD_CASES[int(cmd['LoadCase'])]}, the "
                f"scenario says {spec.load_case}"
            )
        pc.mechanics(now_ns)
        samples.add(pc, emergency_decel)
        command = (float(cmd["Mode"]), float(cmd["BrakeDemand"]), float(cmd["Blended"]))
        t_s = pc.time_s
        for fid, data in pc.frames(k, _constant(command)):
            if fid == cmd_info.frame_id:
                continue
            recorded = sent.get(fid)
            if recorded is None:
                name = compared.by_id[fid][0].name
                result.missing_in_trace[name] = result.missing_in_trace.get(name, 0) + 1
                continue
            compared.compare(fid, bytes(data), recorded, t_s, result)
        result.cycles = k + 1
    if result.cycles == 0:
        raise ReplayError(f"{trace.path}: no {lay.TRAIN_CMD} frame: not a hilbench session trace")
    result.summary = _write(out_dir, bench, spec, trace, samples, pc, result)
    return result


def _write(
    out_dir: Path, bench: Bench, spec: RunSpec, trace: Trace, samples: _Samples, pc: PcNode, result: ResimResult
) -> dict[str, Any]:
    names, data = samples.columns()
    summary = summarize(SimRecording(names=names, data=data, n_rows=samples.n, events=pc.ev.copy()))
    failed = result.failed
    verdict = (
        "pass"
        if result.passed
        else (
            f"fail: {failed[0].name} exceeds {failed[0].tolerance:g} {failed[0].unit} at "
            f"{failed[0].first_exceeded_s:.3f} s"
            if failed
            else f"fail: frames missing in the trace: {result.missing_in_trace}"
        )
    )
    summary.update(
        scenario=spec.name,
        scenario_file=spec.scenario_file,
        load_case=spec.load_case,
        mode=spec.mode,
        session="resim",
        gradient_permille=spec.track.gradient_permille,
        adhesion=spec.track.adhesion,
        complete=True,
        config_file=str(bench.resolved.path),
        config_hash=bench.resolved.sha256,
        dbc_file=str(bench.dbc.path),
        dbc_hash=bench.dbc.sha256,
        hilbench_version=__version__,
        trace=str(trace.path),
        cycles=result.cycles,
        verdict=verdict,
    )
    write_session(out_dir, names=names, data=data, summary=summary, resolved_config=bench.resolved.text)
    write_summary_json(
        out_dir / DIFF_JSON,
        {
            "trace": str(trace.path),
            "cycles": result.cycles,
            "verdict": verdict,
            "passed": result.passed,
            "signals": {n: d.as_dict() for n, d in result.diffs.items()},
            "out_of_tolerance": [d.name for d in failed],
            "frames_missing_in_trace": result.missing_in_trace,
            "default_tolerance": f"{DEFAULT_TOLERANCE_LSB:g} x signal resolution",
        },
    )
    return summary


__all__ = ["DIFF_JSON", "ResimResult", "SignalDiff", "resimulate", "tolerance_for"]
