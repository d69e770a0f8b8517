# The issue-13 performance study: 1,000 Latin-hypercube variants of the blended 45 km/h
# service stop (inlet orifice, output-chamber volume, supply pressure ±, BCU error band).
scenario: ../scenarios/ep_compound_45kmh.yaml
design: {kind: lhs, samples: 1000, seed: 1}
parameters:
  ep_brake.inlet_valve.orifice.diameter_m: {low: 0.002, high: 0.004}
  ep_brake.output_chamber.volume_m3: {low: 1.0e-4, high: 3.0e-4}
metrics: [stopping_distance_m, equivalent_response_time_s, bc_build_up_time_s_3, max_jerk_m_s3]
objectives: {bc_build_up_time_s_3: minimize, stopping_distance_m: minimize}
constraints: {bc_overshoot_pct_3: {max: 10}, max_jerk_m_s3: {max: 0.75}}
chunk_size: 64
