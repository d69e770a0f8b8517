# Model-only axle-load check (issue 2): empty train (AW0) from 80 km/h, constant 1 m/s²
# braking on level dry track.  The friction-brake chain is inverted every step so the
# train decelerates at the target with equal torque on every axle (the couplers carry
# the Mc/T mass difference); compare the axle loads with physics.md §1.8.
name: axle_load_80kmh
initial_speed_kmh: 80.0
load_case: AW0
gradient_permille: 0.0
adhesion: dry
time_limit_s: 60.0
output_period_s: 0.01
step_s: 0.001
brake_initiation_time_s: 1.0
brake:
  kind: constant_deceleration
  deceleration_m_s2: 1.0
  distribution: uniform
