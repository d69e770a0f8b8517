# Standard type-test matrix of the vehicle (hilbench campaign): load cases x initial speeds x
# brake modes x rail conditions, each run judged against configs/requirements/default.yaml.
# 4 x 3 x 4 x 2 = 96 stops.  Modes: hilbench/study/campaign.py MODES (service = full service B7
# blended, emergency, blended = B4 blended, pure_air = full service B7 without electric brake).
name: type_test
scenario: ../scenarios/ep_compound_45kmh.yaml   # config (vehicle.yaml), time base, initiation at 1 s
load_cases: [AW0, AW1, AW2, AW3]
speeds_kmh: [30, 60, 80]
modes: [service, emergency, blended, pure_air]
adhesion: [dry, wet]
time_limit_s: 90
chunk_size: 24
