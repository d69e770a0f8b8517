# Section file merged by configs/default.yaml (see README "Configuration").
# The bench CAN bus: `hilbench run`, `hilbench emulate`, `hilbench check`.  The DBC is the
# source of truth for nodes, IDs, cycle times and scaling; this section says how the bus is
# opened, which BCU is emulated or external, and how faults are handled.  No physical [G]
# values here.
bus:
  interface: virtual          # python-can interface: virtual (in process), socketcan (vcan0/can0), pcan, ...
  channel: hilbench0          # vcan0 / can0 with socketcan
  bitrate: 500000             # bit/s; on SocketCAN read back from the device and compared
  dbc: ../dbc/hilbench.dbc    # relative to this file
  cycle_s: 0.010              # controller / CAN cycle of the PC loop
  mechanics_dt_s: 0.001       # train model step (10 per cycle)
  stale_after_cycles: 3       # data stale, and its BCU alarmed, after 3 of the message's cycle times
  freshness_cycles: {}        # per message, e.g. {BCU1_Demand: 4}: stale after N of its cycle times (else 3)
  e2e_max_delta_counter: 3    # E2E: a counter jump up to 3 is 0..2 lost frames (AUTOSAR MaxDeltaCounter)
  max_echo_lag_cycles: 2      # real time: a BCU status may echo a PC cycle at most 2 cycles old
  lockstep_timeout_s: 2.0     # lock-step: wall time to wait for an external BCU's answer
  nodes: {BCU1: emulated, BCU2: emulated, BCU3: emulated, BCU4: emulated, BCU5: emulated, BCU6: emulated}
  controller_only: []         # BCUs whose pneumatics the PC simulates (controller-only bench option)
  blending_master: BCU1
  safe_state: emergency       # on a supervision alarm: emergency demand to the remaining BCUs (or none)
  safe_state_electric: hold_until_air  # emergency concept: keep the electric brake until the air covers it (or drop)
  command_source: scenario    # scenario time profile, or bus: the driver's brake controller message
  command_message: DRV_BrakeCtrl
  command_mode_signal: Mode
  command_demand_signal: BrakeDemand
  trace_format: log           # log (candump -L), asc or blf
  flush_every_cycles: 10
  max_bus_load: 0.8           # alarm above 80 % measured bus load (100 ms windows)
  max_unknown_frames_per_s: 50  # alarm above 50 frames/s with IDs outside the DBC (babbling node)
  allow_network_interface: false  # udp_multicast/socketcand bridge CAN over IP: explicit opt-in only
  guard_window_s: 0.3         # live bus: listen 0.3 s before sending, refuse if our IDs are already on it
  realtime: {cpu: -1, fifo_priority: 0, lock_memory: false, freeze_gc: true}
