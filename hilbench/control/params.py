"""Brake-control parameters (config section ``control``), physics.md §3.

Pressures that a BCU engineer sets are gauge kPa in the config (``_kpa_g`` for
levels, ``_kpa`` for differences) and speeds km/h (``_kmh``), as on the BCU's own
parameter sheet; :func:`hilbench.control.pack.pack_control` converts them to SI
absolute values once.  Sourced values live in ``configs/control.yaml``, every [G]
value in ``configs/placeholders.yaml`` under ``control:``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from hilbench.config.loader import param
from hilbench.control.layout import EB_RING_CAP
from hilbench.control.sheet import BcuSheetParams

__all__ = [
    "ControlParams",
    "DemandParams",
    "LoadParams",
    "BlendingParams",
    "PressureParams",
    "ValveParams",
    "WspParams",
    "FallbackParams",
    "ValveTestParams",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class DemandParams:
    """Brake demand (§3.1, §3.5, §3.9)."""

    service_steps: int = param(
        unit="1", source="[S15]", ge=1, le=32, doc="master-controller service steps B1..Bn; a_req = n/N·a_max"
    )
    service_decel_max_m_s2: float = param(
        unit="m/s²", source="[M]", gt=0, le=2.0, doc="deceleration of the full service step"
    )
    emergency_decel_m_s2: float = param(
        unit="m/s²", source="[M]", gt=0, le=2.5, doc="emergency brake deceleration (not jerk-limited)"
    )
    jerk_max_m_s3: float = param(unit="m/s³", source="[S12]", gt=0, le=10.0, doc="|da/dt| limit of the service demand")
    command_delay_s: float = param(
        0.0,
        unit="s",
        source="[G]",
        ge=0,
        le=0.99,
        doc="dead time of the service/release command: train-line "
        "transmission and BCU input decoding (PWM/analogue, debounce); "
        "emergency (hard-wired loop) is not delayed",
    )

    def __post_init__(self) -> None:
        if self.emergency_decel_m_s2 < self.service_decel_max_m_s2:
            raise ValueError(
                "emergency_decel_m_s2: expected >= service_decel_max_m_s2, "
                f"got {self.emergency_decel_m_s2} < {self.service_decel_max_m_s2}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class LoadParams:
    """Load weighing (§3.2).  The AW0/AW3 calibration points come from the train (BrakeChain)."""

    rotating_mass_factor_trailer: float = param(
        unit="1", source="[G]", ge=0, le=0.5, doc="ρ of a trailer; F_dem = (1+ρ)·m·a"
    )
    rotating_mass_factor_motor: float = param(unit="1", source="[G]", ge=0, le=0.5, doc="ρ of a motor car")
    filter_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=60,
        doc="first-order filter on the air-spring pressure (body pitch while braking)",
    )
    implausible_margin_kpa: float = param(
        unit="kPa", source="[G]", gt=0, doc="signal outside [p_AW0 - m, p_AW3 + m] is a load-signal fault"
    )
    fallback_load: Literal["AW0", "AW3"] = param(source="[G]", doc="car mass assumed while the load signal is faulty")


@dataclass(frozen=True, slots=True, kw_only=True)
class BlendingParams:
    """Electric-priority blending and fade-out (§3.3, §3.4)."""

    design_adhesion: float = param(
        unit="1", source="[G]", gt=0, le=0.4, doc="μ the electric request and trailer air may rely on"
    )
    trailer_cover_fraction: float = param(
        unit="1", source="[G]", ge=0, le=1, doc="share of the trailers' demand the motor cars' electric brake carries"
    )
    fade_start_kmh: float = param(
        unit="km/h", source="[G]", gt=0, doc="BCU-side electric request starts ramping down (v_f1)"
    )
    fade_end_kmh: float = param(unit="km/h", source="[G]", ge=0, doc="BCU-side electric request reaches zero (v_f0)")
    prefill_lead_time_s: float = param(
        unit="s", source="[G]", ge=0, le=5, doc="air pre-fill starts when v <= v_f1 + a_cmd·lead"
    )
    prefill_margin_kpa: float = param(
        unit="kPa", source="[G]", ge=-50, le=50, doc="pre-fill pressure above the return-spring (zero-force) pressure"
    )
    ebrake_dead_time_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=0.9,
        doc="TCU response the blending models: dead time from request to "
        "achieved force, bus cycles and latency included (§1.6, §3.10)",
    )
    ebrake_lag_s: float = param(
        unit="s", source="[G]", ge=0, le=2, doc="TCU response the blending models: first-order lag after the dead time"
    )
    build_up_lag_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=2,
        doc="a rising blended demand is followed through a first-order lag of this "
        "time constant after the TCU dead time (the electric request compensates "
        "the TCU lag down to it); a falling one at once",
    )
    air_response_time_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=1,
        doc="air covers the electric shortfall predicted this far ahead (lag of the BC behind a ramping target)",
    )
    rate_filter_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=1,
        doc="first-order filter on the rate of the wanted electric force (feeds the request's lead)",
    )

    def __post_init__(self) -> None:
        if self.fade_end_kmh >= self.fade_start_kmh:
            raise ValueError(
                f"fade_end_kmh: expected < fade_start_kmh ({self.fade_start_kmh}), got {self.fade_end_kmh}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class PressureParams:
    """Target BC pressure limits (§3.6)."""

    bc_max_kpa_g: float = param(
        unit="kPa(g)",
        source="[G]",
        gt=0,
        le=1000,
        doc="absolute ceiling of any target (above the load's emergency maximum)",
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class ValveParams:
    """Three-state inlet/exhaust control with hysteresis and pulse-length PWM (§3.7).

    The pulse length comes from the settled V1 error and an estimated BC pressure
    rate: t_on = gain·|e|/rate + lag; after each pulse the valves lap for ``settle_s``
    (V1 equalises with the cylinder) and a pulse + lap lasts at least ``pwm_period_s``,
    so near the target this is PWM at that period with a duty ∝ |e|.
    """

    lap_band_kpa: float = param(unit="kPa", source="[G]", gt=0, doc="ε_h: an approach ends at |e| <= ε_h")
    error_band_kpa: float = param(unit="kPa", source="[G]", gt=0, doc="ε: a lapped controller acts at |e| > ε")
    pwm_period_s: float = param(unit="s", source="[G]", gt=0, le=2, doc="shortest pulse + lap period")
    min_pulse_s: float = param(unit="s", source="[G]", gt=0, doc="shortest valve pulse")
    max_pulse_s: float = param(unit="s", source="[G]", gt=0, le=10, doc="longest pulse before V1 is read again")
    settle_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=2,
        doc="minimum lap after a pulse before V1 is trusted (V1 overshoots while charging)",
    )
    settle_rate_kpa_s: float = param(
        unit="kPa/s", source="[G]", gt=0, doc="V1 counts as settled once it changes slower than this"
    )
    settle_max_s: float = param(unit="s", source="[G]", gt=0, le=5, doc="longest wait for V1 to settle after a pulse")
    pulse_gain: float = param(
        unit="1", source="[G]", gt=0, le=1, doc="share of the estimated pulse applied (< 1 approaches from one side)"
    )
    fill_rate_kpa_s: float = param(unit="kPa/s", source="[G]", gt=0, doc="initial BC rate estimate, inlet open")
    vent_rate_kpa_s: float = param(unit="kPa/s", source="[G]", gt=0, doc="initial BC rate estimate, exhaust open")
    valve_lag_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=0.2,
        doc="opening/closing asymmetry (ramp) added to every pulse; a dead time shifts both edges",
    )
    rate_adapt_gain: float = param(
        unit="1",
        source="[G]",
        ge=0,
        le=1,
        doc="per-pulse update of the rate estimates from the measured step (0 = off)",
    )
    release_band_kpa: float = param(
        unit="kPa", source="[G]", gt=0, doc="full release: vent until V1 is within this of atmosphere ..."
    )
    release_tail_s: float = param(
        unit="s", source="[G]", ge=0, le=10, doc="... and for this long after (V1 reads low while venting)"
    )
    slack_fill_s: float = param(
        unit="s",
        source="[G]",
        ge=0,
        le=2,
        doc="inlet time the cylinders' slack stroke takes, added to a fill pulse that "
        "starts below the zero-force pressure (return spring at the working "
        "stroke: the slack lies in the ε below it; in proportion to the part of "
        "that band still ahead); 0 for rigid cylinders",
    )

    def __post_init__(self) -> None:
        if self.lap_band_kpa >= self.error_band_kpa:
            raise ValueError(
                f"lap_band_kpa: expected < error_band_kpa ({self.error_band_kpa}), got {self.lap_band_kpa}"
            )
        if self.min_pulse_s > self.max_pulse_s:
            raise ValueError(f"min_pulse_s: expected <= max_pulse_s ({self.max_pulse_s}), got {self.min_pulse_s}")
        if self.settle_max_s < self.settle_s:
            raise ValueError(f"settle_max_s: expected >= settle_s ({self.settle_s}), got {self.settle_max_s}")
        if self.min_pulse_s > self.pwm_period_s:
            raise ValueError(f"min_pulse_s: expected <= pwm_period_s ({self.pwm_period_s}), got {self.min_pulse_s}")


@dataclass(frozen=True, slots=True, kw_only=True)
class WspParams:
    """Rule-based wheel-slide protection per bogie (§3.8)."""

    speed_diff_abs_kmh: float = param(unit="km/h", source="[G]", ge=0, doc="Δv criterion, fixed part")
    speed_diff_rel: float = param(unit="1", source="[G]", ge=0, lt=1, doc="Δv criterion, share of v_ref")
    slip_max: float = param(unit="1", source="[G]", gt=0, lt=1, doc="slip criterion (v_ref - v)/v_ref")
    wheel_decel_max_m_s2: float = param(unit="m/s²", source="[G]", gt=0, doc="wheel deceleration criterion")
    reaccel_m_s2: float = param(unit="m/s²", source="[G]", gt=0, doc="re-acceleration that ends a dump")
    reapply_speed_diff_kmh: float = param(
        unit="km/h", source="[G]", gt=0, doc="re-apply once every axle is within this of v_ref"
    )
    reapply_pulse_s: float = param(unit="s", source="[G]", gt=0)
    reapply_period_s: float = param(unit="s", source="[G]", gt=0)
    safety_timer_s: float = param(
        unit="s", source="[S11]", gt=0, doc="max continuous hold/dump before WSP yields authority"
    )
    min_speed_kmh: float = param(unit="km/h", source="[G]", ge=0, doc="WSP inactive below this v_ref")
    ref_decel_limit_m_s2: float = param(
        unit="m/s²", source="[G]", gt=0, doc="slope limit of the reference speed (falling)"
    )
    ref_accel_limit_m_s2: float = param(
        unit="m/s²", source="[G]", gt=0, doc="slope limit of the reference speed (rising)"
    )
    decel_filter_s: float = param(unit="s", source="[G]", ge=0, doc="first-order filter on wheel decel")

    def __post_init__(self) -> None:
        if self.reapply_pulse_s >= self.reapply_period_s:
            raise ValueError(
                f"reapply_pulse_s: expected < reapply_period_s ({self.reapply_period_s}), got {self.reapply_pulse_s}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class FallbackParams:
    """Behaviour while the train command is stale (``inputs_valid = 0``) or malformed."""

    stale_hold_s: float = param(unit="s", source="[G]", ge=0, le=10, doc="keep the last valid command this long")
    stale_action: Literal["emergency", "hold"] = param(
        source="[G]", doc="after stale_hold_s: emergency, or keep holding"
    )
    latch_emergency: bool = param(source="[G]", doc="fallback emergency stays until a valid release command")


@dataclass(frozen=True, slots=True, kw_only=True)
class ValveTestParams:
    """Valve-test mode (PWM pass-through from the bench)."""

    max_speed_kmh: float = param(
        unit="km/h", source="[G]", ge=0, doc="valve test refused (treated as a bad command) above this speed"
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class ControlParams:
    """Everything the BCU logic needs; ``bcu_sheet`` is its view of the vehicle (see BrakeChain)."""

    cycle_s: float = param(unit="s", source="[G]", gt=0, le=0.1, doc="controller cycle")
    demand: DemandParams
    load: LoadParams
    blending: BlendingParams
    pressure: PressureParams
    valves: ValveParams
    wsp: WspParams
    fallback: FallbackParams
    valve_test: ValveTestParams
    bcu_sheet: BcuSheetParams

    def __post_init__(self) -> None:
        ring_s = (EB_RING_CAP - 2) * self.cycle_s
        if self.blending.ebrake_dead_time_s > ring_s * (1 + 1e-9):
            raise ValueError(
                f"blending.ebrake_dead_time_s: expected <= {ring_s:g} s ({EB_RING_CAP - 2} "
                f"controller cycles), got {self.blending.ebrake_dead_time_s}"
            )
        for name, value in (
            ("valves.min_pulse_s", self.valves.min_pulse_s),
            ("valves.pwm_period_s", self.valves.pwm_period_s),
            ("wsp.reapply_pulse_s", self.wsp.reapply_pulse_s),
        ):
            if value < self.cycle_s * (1 - 1e-9):
                raise ValueError(f"{name}: expected >= cycle_s ({self.cycle_s} s), got {value}")
