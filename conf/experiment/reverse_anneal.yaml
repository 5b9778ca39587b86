# @package _global_
# Beyond the study: reverse annealing. p against the turning point s* of a reverse
# anneal (s = 1 → s*, hold 10 µs, back to 1; every read from the same classical state) started
# from a greedy state (schedule.initial_state=steepest_descent: the best of 100 steepest descents)
# and from an SA state (sa: the best of 100 simulated-annealing reads), on pause_sweep's instances
# (components 28, 31, 36, 39 of I_18 at Δ_d = 6, certified penalty weights) at J_F = -0.5
# relative, 10^4 reads each, on the emulated 2000Q (DW_2000Q_6, Chimera C16) and Advantage
# (Advantage_system4.1, Pegasus P16).
#   atmexp -m experiment=reverse_anneal
defaults:
  - override /solver: qpu_emulator
  - override /schedule: reverse
  - override /penalty: certified
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
discretization:
  delay_step: 6
embedding:
  tries: 1
  chain_strength_mode: relative
  chain_strength: 0.5
schedule:
  hold_us: 10.0
  reinitialize_state: true
solver:
  num_reads: 10000
  # the device's A(s), B(s) follow the hardware target swept below (aggregate.options.devices)
  annealing_functions: ${aggregate.options.devices.${embedding.target}}
metrics:
  bootstrap_resamples: 500
tracking:
  experiment: reverse_anneal
aggregate:
  group_by: [embedding.target, schedule.initial_state, schedule.s_star]
  metrics: [success_probability, t99_us, initial_state_energy, schedule_duration_us]
  figure: reverse_anneal
  options:
    devices:
      chimera_c16: DW_2000Q_6
      pegasus_p16: Advantage_system4.1
hydra:
  sweeper:
    params:
      embedding.target: chimera_c16,pegasus_p16
      instance.index: 28,31,36,39
      schedule.initial_state: steepest_descent,sa
      schedule.s_star: 0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9
