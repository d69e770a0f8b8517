# Brake requirements for the default train (3-car Mc–T–Mc B-type metro, configs/default.yaml).
# Read by `hilbench report DIR --requirements FILE` (this file is the default).  Format and
# verdict rules: hilbench/report/requirements.py; metric definitions: hilbench/report/metrics.py
# (README "Brake test report").
#
# Origin tags: [S#]/[M]/[G] as in /shared/reference/physics.md (sourced / from memory, unchecked /
# engineering estimate to replace with the customer's value); [spec] = stated in the project's
# issue 7 as the customer requirement.  EN 13452-1 states performance as mean deceleration plus
# response-time requirements and EN 14531-1 gives the calculation methods, but their clause text
# was not available (physics.md §5): every [G] limit below is to be checked against them.
#
# Modes are matched against summary.json "mode" (release / service / emergency / valve-test, e.g.
# "service, blended"): a criterion applies when every word of its mode is in the session's.
#
# Rail condition (`adhesion:` of a criterion, classes dry / wet / low, from summary.json
# "adhesion"): stopping performance, comfort and blending limits are stated for dry rail, where
# the demanded deceleration is within the available adhesion; on wet or low-adhesion rail the
# stop is adhesion-limited and the wheel-slide protection (WSP) criteria apply instead.
# Pneumatic criteria (BC response, setpoint, overshoot, release) apply on every rail; their
# metrics ignore a bogie while its WSP is active (hilbench/report/metrics.py, target_steps.py).
settings:
  # Nominal initial speed for corrected_stopping_distance_m: 80 km/h, the top speed of a B-type
  # metro used in the emergency cross-checks of physics.md §4 [S14].
  nominal_initial_speed_m_s: 22.222
  # A fixed μ (summary.json "adhesion": number) at or above the design braking adhesion counts
  # as dry: the brake's demand is designed to need at most μ_design = 0.16 [G] (design braking
  # adhesion 0.15–0.18 dry, ≈ 0.10 wet, 0.05–0.08 in EN 15595-type low-adhesion tests, physics.md
  # §1.5 [G/M]; the controller's control.blending.design_adhesion), so the performance limits are
  # meaningful there; below it the run is a low-adhesion (WSP) run.
  dry_adhesion_min: 0.16

criteria:
  # ---- stopping performance ---------------------------------------------------------------
  - id: service_mean_deceleration
    metric: mean_deceleration_m_s2
    mode: service
    adhesion: dry        # performance is stated for dry rail (μ = 0.05 gives at most 0.49 m/s²)
    # Full service only (commanded ≥ 0.95 m/s²; full service is 1.0 m/s² [M: GB/T 7928-2003
    # §6.19, physics.md §4]); a lower brake step is not held to the full-service figure.
    min_demand_m_s2: 0.95
    min: 0.8
    marginal: 0.05
    required: true
    # [spec] issue 7.  v0²/2s includes the response time: at 80 km/h, a_e = 1.0 m/s² and
    # t_e = 1.5 s give 0.88 m/s², so 0.8 leaves room for t_e ≈ 2.4 s (physics.md §5).
    source: "[spec] issue 7; full service 1.0 m/s² [M] GB/T 7928-2003 §6.19"

  - id: emergency_mean_deceleration
    metric: mean_deceleration_m_s2
    mode: emergency
    adhesion: dry
    min: 1.2
    marginal: 0.05
    required: true
    # 1.2 m/s² class [M]/[S14]; Changzhou cross-check 280 t, 80 km/h, ≤ 205 m ⇒ v²/2s ≈ 1.20.
    # Applies at every load case, AW3 included: a brake chain that cannot reach it at AW3 under
    # the 450 kPa(g) BC cap is a finding, not a reason to lower the limit.
    source: "[spec] issue 7; [M]/[S14] physics.md §3.9, §4"

  # ---- comfort ------------------------------------------------------------------------------
  - id: service_jerk
    metric: max_jerk_m_s3
    mode: service        # not on emergency: EB is not jerk-limited (physics.md §3.5)
    # Dry rail: under WSP the deceleration is set by adhesion and the dump/re-apply cycles, not by
    # the jerk limiter.  The electric/air hand-over of a blended stop is in scope (it is service).
    adhesion: dry
    max: 0.75
    marginal: 0.05
    source: "[S12] physics.md §3.5, §4 (typical spec, Transport Authority comfort limit)"

  # ---- brake-cylinder response, per bogie ------------------------------------------------------
  # Pneumatic: every rail condition; a bogie whose WSP acts before its BC settles is not computed.
  - id: emergency_bc_delay
    metric: bc_delay_time_s
    mode: emergency
    max: 0.5
    marginal: 0.05
    source: "[G] EP valve dead time + V1→BC fill; check against EN 13452-1 response-time clause"

  - id: emergency_bc_build_up
    metric: bc_build_up_time_s
    mode: emergency
    max: 1.5
    marginal: 0.1
    source: "[G] configured build-up time for EB (10→90 %); replace with the customer's value"

  - id: service_bc_build_up
    metric: bc_build_up_time_s
    mode: service
    min_demand_m_s2: 0.95
    # Service demand is jerk-limited: 1.0 m/s² at 0.75 m/s³ takes 1.33 s, i.e. ≈ 1.07 s for
    # 10→90 % before any pneumatic lag, hence a longer limit than for EB.
    max: 2.0
    marginal: 0.1
    source: "[G] configured full-service build-up time; derived from the jerk limit [S12]"

  - id: emergency_equivalent_response_time
    metric: equivalent_response_time_s
    mode: emergency
    adhesion: dry        # on the total brake force, which WSP limits on low adhesion
    max: 2.0
    marginal: 0.2
    # The reference pure-air stop fits t_e = 1.5–2.0 s (physics.md §5).
    source: "[G] physics.md §5 calibration pairs; EN 14531-1 t_e = t_a + t_b/2 [M]"

  - id: bc_setpoint
    metric: bc_setpoint_error_kpa
    # mean(BC − target) over the last 1 s of every window where the target has been held ≥ 2 s
    # (≥ 20 kPa, WSP inactive); skipped when the target is never held that long (the motor
    # bogies of a blended stop, whose target only settles just before standstill).
    # Three-state valve control holds within the hysteresis ε = 5–10 kPa [G] around the target
    # measured in V1 (physics.md §3.7, §8.4), so the BC may sit a little further off.
    max_abs: 15.0
    marginal: 5.0
    source: "[G] physics.md §3.7 hysteresis band"

  - id: bc_overshoot
    metric: bc_overshoot_pct
    # Excursion beyond the new target over target steps ≥ 100 kPa (levels held ≥ 0.5 s, the
    # target itself monotone, WSP inactive), as % of the step; the blending hand-over in which
    # the trailer target rises and falls back is no step and is not judged.
    max: 10.0
    marginal: 2.0
    source: "[G] typical EP controller acceptance value"

  - id: bc_release
    metric: bc_release_time_s
    max: 3.0
    marginal: 0.3
    source: "[G] release 90→10 %; only evaluated when the record contains a release"

  # ---- electric / air blending ------------------------------------------------------------------
  - id: blending_continuity
    metric: blending_max_shortfall_pct
    mode: service
    adhesion: dry        # on low adhesion the achieved deceleration is adhesion-limited
    max: 10.0
    marginal: 3.0
    # Total effort must stay continuous through the electric fade-out (physics.md §3.4,
    # ecosystem §5.2 item 2); only evaluated when the record has an electric fade-out.
    source: "[G] physics.md §3.4 fade-out with air pre-fill; prEN 13452-1 §5.7.4 [M]"

  - id: friction_substitution
    metric: friction_substitution_time_s
    adhesion: dry
    max: 1.5
    marginal: 0.2
    # Friction must take over on electric-brake loss (prEN 13452-1 §5.7.4, clause value not
    # available); only evaluated when the record has an electric-force step.
    source: "[G] prEN 13452-1 §5.7.4 [M]"

  # ---- wheel-slide protection: wet / low-adhesion rail ---------------------------------------------
  - id: wsp_safety_timer
    metric: wsp_max_dump_time_s
    adhesion: [wet, low]
    max: 7.0
    marginal: 0.5
    source: "[S11] Open Rails 7 s continuous-dump limit; EN 15595 safety timer [M]"

  - id: wsp_activation
    metric: wsp_event_count
    # A WSP test (scenario wsp_*) on low adhesion is evidence only if the WSP acted: with μ = 0.05
    # a full-service demand (≈ 0.1 g) exceeds the adhesion, so no activation means undetected slides.
    scenario: ["wsp_*"]
    adhesion: [wet, low]
    min: 1
    required: true
    source: "[G] test validity; EN 15595 low-adhesion test conditions [M]"

  - id: wsp_distance_penalty
    metric: wsp_distance_penalty_pct
    adhesion: [wet, low]
    max: 25.0
    marginal: 5.0
    source: "[G] needs settings.reference_stopping_distance_m (same stop on dry rail)"

  - id: wsp_no_spurious_activation
    metric: wsp_event_count
    # On dry rail the demand is within adhesion (design μ 0.16 < Curtius–Kniffler dry μ 0.33 → 0.22
    # from 0 to 80 km/h [S11]), so any WSP activation is a false slide detection that releases
    # brake force.
    adhesion: dry
    max: 0
    source: "[G] from the design adhesion; EN 15595: WSP must not degrade braking at good adhesion [M]"

  # ---- timing evidence (real-time sessions with timing.json) ----------------------------------------
  # Loop lateness has no limit here: on shared VMs p99 is 18–39 ms at a 5 ms period
  # (ecosystem §4.4 [meas]); the report shows its histogram.
  - id: loop_overruns
    metric: loop_overruns
    max: 0
    source: "[G] bench rule: no missed loop deadline in an accepted run"

  - id: cycle_time
    metric: cycle_time_max_deviation_pct
    max: 10.0
    marginal: 2.0
    source: "[G] per-message cycle time vs DBC GenMsgCycleTime (CANoe TSL-style check, ecosystem §5.2 item 7)"
