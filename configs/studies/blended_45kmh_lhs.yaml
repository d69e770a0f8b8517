# The issue-13 performance study (hilbench benchmark --only study.e2e): 1,000 Latin-hypercube
# variants of the blended 45 km/h service stop, the issue's example metrics.
scenario: ../scenarios/ep_compound_45kmh.yaml
design: {kind: lhs, samples: 1000, seed: 1}
parameters:
  ep_brake.inlet_valve.orifice.diameter_m: {low: 0.002, high: 0.004}
  ep_brake.output_chamber.volume_m3: {low: 1.0e-4, high: 3.0e-4}
metrics: [stopping_distance_m, equivalent_response_time_s, bc_build_up_time_s_3]
chunk_size: 64
