"""Live view of a session and operator commands, in lock-step (virtual time, no wall-clock asserts)."""

from __future__ import annotations

import io
import json

import pytest

from hilbench.control.layout import MODE_EMERGENCY, MODE_RELEASE, MODE_SERVICE
from hilbench.report.live import OperatorCommand
from hilbench.runtime.live_link import LiveLink, OperatorOverride
from hilbench.runtime.session import Session


def _profile(t: float) -> tuple[float, float, float]:
    return (1.0, 0.5, 1.0) if t >= 0.2 else (0.0, 0.0, 1.0)


def test_operator_override_maps_keys_like_a_brake_controller():
    o = OperatorOverride(_profile, 1.0, 7, 1.2)
    assert o(1.0) == (1.0, 0.5, 1.0)  # the scenario until the operator acts
    o.apply(OperatorCommand("brake_step", 4))
    assert o(1.0) == (float(MODE_SERVICE), 4 / 7, 1.0)
    o.apply(OperatorCommand("emergency"))
    assert o(1.0) == (float(MODE_EMERGENCY), 1.2, 0.0)  # emergency is pure air
    o.apply(OperatorCommand("release"))
    assert o(1.0) == (float(MODE_RELEASE), 0.0, 0.0)
    o.apply(OperatorCommand("brake_step", 0))
    assert o(1.0)[0] == float(MODE_RELEASE)


def test_session_live_view_and_operator_emergency_and_stop(bench, short_spec, tmp_path):
    spec = short_spec(time_limit_s=3.0)
    override = OperatorOverride(spec.command, 1.0, 7, 1.2)
    spec = type(spec)(**{**{f: getattr(spec, f) for f in spec.__dataclass_fields__}, "command": override})
    stream = io.StringIO()
    sessions: list[Session] = []
    live = LiveLink(
        override, lambda reason: sessions[0].flag.request(reason), stream=stream, keys=False, every_cycles=5
    )
    session = Session(bench, spec, lockstep=True, out_dir=tmp_path / "s", live=live)
    sessions.append(session)
    live.commands.put(OperatorCommand("emergency"))  # acted on at the first cycle
    snaps: list = []
    real_put = live.slot.put
    live.slot.put = lambda snap: (snaps.append(snap), real_put(snap))[1]  # type: ignore[method-assign]

    stop_after = 120

    def on_cycle_stop(k, *a, **kw):
        if k == stop_after:
            live.commands.put(OperatorCommand("stop"))
        return orig(k, *a, **kw)

    orig = live.on_cycle
    live.on_cycle = on_cycle_stop  # type: ignore[method-assign]
    summary = session.run()
    assert summary["interrupted"] == "operator"
    assert stop_after <= session.cycles <= stop_after + 2 * live.every
    # snapshots every 5 cycles, showing the operator's emergency and the real state
    assert len(snaps) >= stop_after // 5
    assert snaps[-1].command == "emergency"
    assert snaps[-1].speed_m_s < snaps[0].speed_m_s
    assert len(snaps[-1].bc_pressure_kpa) == 6 and max(snaps[-1].bc_pressure_kpa) > 100.0
    # the BCUs received the emergency: the recorded command is the emergency deceleration
    import numpy as np

    sig = np.genfromtxt(tmp_path / "s" / "signals.csv", delimiter=",", names=True)
    assert sig["brake_demand_m_s2"][5] == 1.2
    # an operator stop is a normal end (issue 11.2): the folder is complete and says who stopped it
    on_disk = json.loads((tmp_path / "s" / "summary.json").read_text())
    assert on_disk["complete"] is True and on_disk["interrupted"] == "operator" and on_disk["verdict"] == "pass"


def test_realtime_session_fills_p99_lateness_and_counts_distance_from_initiation(bench, short_spec, tmp_path):
    """Defects (issue 11.5, 11.8): p99 was always '-', distance counted from t = 0."""
    spec = short_spec(time_limit_s=0.6)
    override = OperatorOverride(spec.command, 1.0, 7, 1.2)
    spec = type(spec)(**{**{f: getattr(spec, f) for f in spec.__dataclass_fields__}, "command": override})
    live = LiveLink(override, lambda reason: None, stream=io.StringIO(), keys=False, every_cycles=5)
    snaps: list = []
    real_put = live.slot.put
    live.slot.put = lambda snap: (snaps.append(snap), real_put(snap))[1]  # type: ignore[method-assign]
    Session(bench, spec, lockstep=False, out_dir=tmp_path / "s", live=live).run()
    late = [s for s in snaps if s.lateness_p99_s is not None]
    assert late and all(s.lateness_p99_s >= 0.0 for s in late)
    before = [s for s in snaps if s.t_s < spec.brake_initiation_time_s - 0.02]
    after = [s for s in snaps if s.t_s > spec.brake_initiation_time_s + 0.05]
    assert before and all(s.distance_m == 0.0 and s.t_init_s is None for s in before)
    assert after and all(s.t_init_s == pytest.approx(spec.brake_initiation_time_s, abs=0.011) for s in after)
    v0 = spec.initial_speed_m_s  # at most v0·(t − t0) since initiation (the train only slows)
    assert all(0.0 < s.distance_m <= v0 * (s.t_s - s.t_init_s) + 1e-6 for s in after)
