# Emergency brake from 80 km/h, fully loaded (AW3), level dry track: pure air, not
# jerk-limited, load-compensated, WSP active (physics.md §3.1, §3.9).  Cross-checks:
# Changzhou 80 km/h → ≤ 205 m (1.20 m/s²) [S14]; Shanghai EB ≤ 180 m fully loaded [S24].
# Expectation from the calibrated chain (README Calibration): every target clamped at the
# 450 kPa(g) cap, ≈ 0.61 m/s² (v0²/2s), ≈ 400 m — the 1.2 m/s² class FAILS; the limit stays.
name: emergency_80kmh
config: ../vehicle.yaml          # the vehicle's tread-brake cylinders (piston, slack)
initial_speed_kmh: 80
load_case: AW3
gradient_permille: 0
adhesion: dry
time_limit_s: 60
brake_initiation_time_s: 1.0
brake:
  kind: driver_demand
  blending: pure_air
  steps:
    - {time_s: 0.0, mode: emergency}
