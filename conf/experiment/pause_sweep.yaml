# @package _global_
# Beyond the study: does a pause in the anneal help? p and T99 against the pause point
# s_p (an early point, the two devices' A = B crossings at 0.28 and 0.41, and later ones) for
# pause lengths t_p of 2, 10 and 50 µs, at J_F = -0.5 and -1 (relative units, as Fig. 14), on
# Fig. 14's instance (component 28: N_f = 5, N_c = 5) and three larger I_18 components (31, 36,
# 39: 7, 9 and 12 flights) at Δ_d = 6 with certified penalty weights, 10^4 reads each, on the
# emulated 2000Q (DW_2000Q_6's A(s), B(s) on Chimera C16) and Advantage (Advantage_system4.1's on
# Pegasus P16). t_p = 0 is the unpaused baseline: the linear anneal (0, 0) → (T, 1), the same
# run as schedule=linear (docs/results/schedules.md).
#   atmexp -m experiment=pause_sweep
defaults:
  - override /solver: qpu_emulator
  - override /schedule: pause
  - override /penalty: certified
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
discretization:
  delay_step: 6
embedding:
  tries: 1
  chain_strength_mode: relative
solver:
  num_reads: 10000
  # the device's A(s), B(s) follow the hardware target swept below (aggregate.options.devices)
  annealing_functions: ${aggregate.options.devices.${embedding.target}}
metrics:
  bootstrap_resamples: 500
tracking:
  experiment: pause_sweep
aggregate:
  group_by: [embedding.target, embedding.chain_strength, schedule.t_p, schedule.s_p]
  metrics: [success_probability, t99_us, schedule_duration_us, chain_break_fraction]
  figure: pause_sweep
  options:
    devices:
      chimera_c16: DW_2000Q_6
      pegasus_p16: Advantage_system4.1
hydra:
  sweeper:
    params:
      embedding.target: chimera_c16,pegasus_p16
      instance.index: 28,31,36,39
      embedding.chain_strength: 0.5,1.0
      schedule.t_p: 0,2,10,50
      schedule.s_p: 0.2,0.3,0.4,0.5,0.6,0.8
