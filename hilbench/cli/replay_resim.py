"""``hilbench replay TRACE --resim [--config C] [--scenario S] --out DIR``: the re-simulation part."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hilbench.errors import ConfigError
from hilbench.replay.badinput import BadInput
from hilbench.replay.resim import DIFF_JSON, resimulate
from hilbench.replay.traces import Trace


def _session_files(trace: Trace) -> tuple[Path | None, Path | None]:
    """(config, scenario) named by the summary.json beside the trace, if there is one."""
    summary = trace.path.parent / "summary.json"
    if not summary.is_file():
        return None, None
    try:
        data = json.loads(summary.read_text())
    except ValueError as e:
        raise ConfigError(f"{summary}: not JSON: {e}") from e
    config, scenario = data.get("config_file"), data.get("scenario_file")
    return (Path(config) if config else None), (Path(scenario) if scenario else None)


def _tolerances(items: list[str]) -> list[tuple[str, float]]:
    out = []
    for item in items:
        pattern, sep, value = item.rpartition("=")
        try:
            if not sep or not pattern:
                raise ValueError
            out.append((pattern, float(value)))
        except ValueError:
            raise ConfigError(
                f"--tolerance: expected PATTERN=VALUE (e.g. 'PC_AxleSpeed_*=0.01'), got {item!r}"
            ) from None
    return out


def run_resim(args: argparse.Namespace, trace: Trace) -> int:
    from hilbench.runtime.bench import load_bench
    from hilbench.runtime.command import run_spec
    from hilbench.sim.scenario import load_scenario

    if args.out is None:
        raise ConfigError("--resim needs --out DIR (the session folder to write)")
    config, scenario_path = _session_files(trace)
    scenario_path = args.scenario or scenario_path
    if scenario_path is None:
        raise ConfigError(f"--resim needs --scenario S: no summary.json beside {trace.path} names it")
    scenario = load_scenario(scenario_path)
    config = args.config or config or scenario.config_path
    bench = load_bench(config, max_speed_m_s=scenario.initial_speed_kmh / 3.6)
    spec = run_spec(scenario, bench.control, scenario_file=str(scenario_path))
    from hilbench.folder_lock import lock_folder

    with lock_folder(args.out):
        result = resimulate(
            trace, bench, spec, args.out, tolerances=_tolerances(args.tolerance), bad=BadInput(skip_bad=args.skip_bad)
        )
    n = len(result.diffs)
    worst = max(result.diffs.values(), key=lambda d: d.max_abs / d.tolerance if d.tolerance else d.max_abs)
    print(f"resim {trace.path}: {result.cycles} cycles, {n} PC signals compared with the recording -> {args.out}")
    for what, counts in (("short", result.short), ("long", result.long)):
        if counts:
            print(
                f"{what} recorded frames (compared on the signals within their bytes): "
                + ", ".join(f"{m} {k}" for m, k in sorted(counts.items()))
            )
    print(
        f"largest error: {worst.name} {worst.max_abs:.6g} {worst.unit} (tolerance {worst.tolerance:g}) "
        f"at {worst.t_max_s or 0.0:.3f} s"
    )
    if result.passed:
        print(f"pass: every signal within tolerance (details in {args.out / DIFF_JSON})")
        return 0
    for d in result.failed[:5]:
        print(
            f"FAIL {d.name}: {d.first_exceeded_error:+.6g} {d.unit} at {d.first_exceeded_s:.3f} s "
            f"(tolerance {d.tolerance:g}, max {d.max_abs:.6g} at {d.t_max_s:.3f} s)"
        )
    if len(result.failed) > 5:
        print(f"... {len(result.failed)} of {n} signals out of tolerance (see {args.out / DIFF_JSON})")
    for name, count in result.missing_in_trace.items():
        print(f"FAIL {name}: the model sent it {count} times where the trace has no such frame")
    return 1
