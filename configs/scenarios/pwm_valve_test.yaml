# Bench PWM valve test of one EP unit (issue 3; physics.md §2.3), no train motion:
#   hilbench valve-test configs/scenarios/pwm_valve_test.yaml --out runs/pwm
# PWM on the inlet valve, 1.6 s period = 0.4 s charging + 1.2 s holding, from a vented
# cylinder until V2 reaches 95 % of the supply pressure (gauge).
name: pwm_valve_test
config: ../default.yaml          # relative to this file; its ep_brake section is used
period_s: 1.6
on_time_s: 0.4
first_pulse_s: 0.1
stop_fraction_of_supply: 0.95
max_duration_s: 60.0
step_s: 0.001
sample_period_s: 0.01
