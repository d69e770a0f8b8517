# Quick study (README example, well under a minute on one core): inlet orifice and
# output-chamber volume of the EP brake vs the emergency stop from 30 km/h (fill limited by the
# pneumatics, not by a jerk-limited target), 64 Latin-hypercube variants.
scenario: ../scenarios/emergency_80kmh.yaml
design: {kind: lhs, samples: 64, seed: 1}
parameters:
  ep_brake.inlet_valve.orifice.diameter_m: {low: 0.002, high: 0.004}
  ep_brake.output_chamber.volume_m3: {low: 1.0e-4, high: 3.0e-4}
  scenario.initial_speed_kmh: {low: 25, high: 35}
metrics: [stopping_distance_m, equivalent_response_time_s, bc_build_up_time_s_3, bc_overshoot_pct_3, max_jerk_m_s3]
objectives: {bc_build_up_time_s_3: minimize, stopping_distance_m: minimize}
constraints: {bc_overshoot_pct_3: {max: 10}}
chunk_size: 32
