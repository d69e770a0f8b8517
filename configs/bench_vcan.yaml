# Bench over SocketCAN vcan0 with every BCU external (e.g. six `hilbench emulate` processes,
# or real BCUs on can0 with `channel: can0`).  Start the emulators first and wait for their
# "ready" lines, then the PC side:
#   hilbench emulate --config configs/bench_vcan.yaml        # one process per BCU
#   hilbench run configs/bench_vcan.yaml --lockstep --out runs/vcan
extends: default.yaml
bus:
  interface: socketcan
  channel: vcan0
  lockstep_timeout_s: 5.0     # s: generous for slow hosts (the vcan VM runs the host's Python ~20x slower)
  nodes: {BCU1: external, BCU2: external, BCU3: external, BCU4: external, BCU5: external, BCU6: external}
