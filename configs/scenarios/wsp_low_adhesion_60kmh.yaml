# Wheel-slide protection stop on a low-adhesion rail (μ = 0.05, an EN 15595-type test
# condition [G/M]): full service brake from 60 km/h, AW0, pure air.  The BCUs must detect the
# slides, dump and re-apply; no wheelset may stay locked longer than the WSP safety timer.
name: wsp_low_adhesion_60kmh
config: ../vehicle.yaml          # the vehicle's tread-brake cylinders (piston, slack)
initial_speed_kmh: 60
load_case: AW0
gradient_permille: 0
adhesion: 0.05
time_limit_s: 120
brake_initiation_time_s: 1.0
brake:
  kind: driver_demand
  blending: pure_air
  steps:
    - {time_s: 0.0, mode: service, service_step: 7}
