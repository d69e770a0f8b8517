"""Issue 12 item 12: config loading never hangs or crashes: one line naming file/key/line, exit 2."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
import typing
from pathlib import Path

import pytest

import hilbench.cli.main as cli
from hilbench.config.plausibility import ceiling
from hilbench.paths import CONFIG_DIR, DEFAULT_DBC, ROOT, SCENARIO_DIR

DEFAULT = CONFIG_DIR / "default.yaml"

BOMB = "".join(
    f"{a}: &{a} [{','.join([f'*{p}'] * 9) if p else ','.join(['lol'] * 9)}]\n"
    for p, a in zip([None, *"abcdefgh"], "abcdefghi")
)


def check(capsys, path: Path, *extra: str) -> tuple[int, str]:
    rc = cli.main(["check", str(path), *extra])
    err = capsys.readouterr().err
    return rc, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_the_bomb_is_small_and_would_expand_to_a_billion_nodes():
    assert len(BOMB.encode()) < 500 and 9**9 > 3.8e8


@pytest.mark.timeout(120)
def test_alias_bomb_stops_with_bounded_memory(tmp_path):
    """In a child with a 1 GiB address-space limit (before: 970 MB RSS and rising)."""
    f = tmp_path / "bomb.yaml"
    f.write_text(BOMB)
    code = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))\n"
        "from hilbench.cli.main import main\n"
        f"sys.exit(main(['check', {str(f)!r}]))\n"
    )
    p = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=110,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
    )
    assert p.returncode == 2, p.stderr
    line = one_line(p.stderr)
    assert re.fullmatch(
        rf"hilbench: error: {re.escape(str(f))}:\d+: more than 200000 YAML nodes after alias "
        r"expansion .*",
        line,
    )
    # memory: bounded by the child's 1 GiB RLIMIT_AS above (an unbounded expansion ends in a
    # MemoryError, not this line). Not ru_maxrss of RUSAGE_CHILDREN: it is the largest child this
    # pytest process ever waited for (a wheel build, a Dask worker), so it fails in a long run.


CASES = {
    "self_alias": (
        "extends: {default}\nbus: &x\n  nodes: *x\n",
        r"{f}:2: an alias refers to a node that contains it \(recursive YAML\)",
    ),
    "not_utf8": (
        b"extends: {default}\nbus:\n  channel: caf\xe9\n",
        r"{f}:3: not UTF-8 text \(byte 0xe9 at column 15\)",
    ),
    "unknown_section": (
        "extends: {default}\nbsu:\n  channel: x\n",
        r"{f}:2: bsu: unknown section \(expected one of: .*\); did you mean bus\?",
    ),
    "duplicate_key": (
        "extends: {default}\nbus:\n  channel: a\n  channel: b\n",
        r"{f}:4: channel: duplicate key \(first given on line 3.*",
    ),
    "huge_volume": (
        "extends: {default}\nep_brake:\n  supply:\n    volume_m3: 1e300\n",
        r"{f}: ep_brake\.supply\.volume_m3: expected a value of magnitude <= 10 m3 .*got 1e\+300",
    ),
    "bus_overload": (
        "extends: {default}\nbus:\n  bitrate: 125000\n",
        r"{f}: bus\.bitrate: bus load, session frame set: 189\.1 % worst case at 125000 bit/s, "
        r"expected at most 80 % .*",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_config_one_line_exit_2(case, tmp_path, capsys):
    text, pattern = CASES[case]
    f = tmp_path / "c.yaml"
    if isinstance(text, bytes):
        f.write_bytes(text.replace(b"{default}", str(DEFAULT).encode()))
    else:
        f.write_text(text.format(default=DEFAULT))
    rc, err = check(capsys, f)
    assert rc == 2
    assert re.fullmatch("hilbench: error: " + pattern.format(f=re.escape(str(f))), one_line(err)), err


def test_bus_load_at_the_limit_passes_over_it_fails(tmp_path, capsys):
    """The default frame set is 47.3 % at 500 kbit/s: a limit of 0.47 fails, 0.50 passes."""
    for limit, rc_expected in ((0.50, 0), (0.47, 2)):
        f = tmp_path / f"c{limit}.yaml"
        f.write_text(f"extends: {DEFAULT}\nbus:\n  max_bus_load: {limit}\n")
        rc, err = check(capsys, f)
        assert rc == rc_expected, err


def test_dbc_message_with_dlc_64(tmp_path, capsys):
    text = DEFAULT_DBC.read_text()
    m = re.search(r"^BO_ (\d+) (\w+): 8 ", text, re.MULTILINE)
    assert m
    bad = text[: m.start()] + f"BO_ {m.group(1)} {m.group(2)}: 64 " + text[m.end() :]
    dbc = tmp_path / "bad.dbc"
    dbc.write_text(bad)
    f = tmp_path / "c.yaml"
    f.write_text(f"extends: {DEFAULT}\nbus:\n  dbc: bad.dbc\n")
    rc, err = check(capsys, f)
    line = text[: m.start()].count("\n") + 1
    assert rc == 2
    assert re.fullmatch(
        rf"hilbench: error: {re.escape(str(dbc))}:{line}: message {m.group(2)}: DLC 64: expected "
        r"0\.\.8 data bytes .*",
        one_line(err),
    ), err


def test_scenario_extends_a_base_in_another_folder(tmp_path):
    """The base's ``config: ../vehicle.yaml`` is relative to the base, not to the scenario extending it."""
    from hilbench.sim.scenario import load_scenario

    f = tmp_path / "mine.yaml"
    f.write_text(f"extends: {SCENARIO_DIR / 'ep_compound_45kmh.yaml'}\nname: mine\n")
    assert load_scenario(f).config_path == (CONFIG_DIR / "vehicle.yaml").resolve()
    g = tmp_path / "own.yaml"  # a config given in the extending file is relative to that file
    (tmp_path / "cfg.yaml").write_text(f"extends: {DEFAULT}\n")
    g.write_text(f"extends: {SCENARIO_DIR / 'ep_compound_45kmh.yaml'}\nname: own\nconfig: cfg.yaml\n")
    assert load_scenario(g).config_path == (tmp_path / "cfg.yaml").resolve()


def _config_classes() -> list[type]:
    from hilbench.control.params import ControlParams
    from hilbench.physics.pneumatic_params import EpBrakeParams
    from hilbench.physics.train_params import TrainParams
    from hilbench.sim.scenario import Scenario
    from hilbench.transport.config import BusConfig

    out: list[type] = []
    todo: list[type] = [TrainParams, EpBrakeParams, ControlParams, BusConfig, Scenario]
    while todo:
        cls = todo.pop()
        if cls in out:
            continue
        out.append(cls)
        for tp in typing.get_type_hints(cls).values():
            stack = [tp]
            while stack:
                t = stack.pop()
                if dataclasses.is_dataclass(t):
                    todo.append(t)  # type: ignore[arg-type]
                stack.extend(typing.get_args(t))
    return out


def test_every_numeric_parameter_has_an_upper_bound():
    """Its own ``le``/``lt`` beside the field, or the plausibility ceiling of its unit."""
    unbounded = []
    for cls in _config_classes():
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            args = {hints[f.name], *typing.get_args(hints[f.name])}
            if not args & {int, float} or any(dataclasses.is_dataclass(a) for a in args):
                continue
            m = f.metadata
            if (
                m.get("le") is None
                and m.get("lt") is None
                and ceiling(m.get("unit", "")) is None
                and f.name not in ("adhesion", "freshness_cycles")
            ):  # adhesion: 'dry'/'wet' or μ in (0, 1]; freshness_cycles: each 1..100; both checked in __post_init__
                unbounded.append(f"{cls.__name__}.{f.name} [{m.get('unit', '')}]")
    assert unbounded == []
