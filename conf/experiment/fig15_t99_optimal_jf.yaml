# @package _global_
# Fig. 15: median T99 with the instance's optimal J_F (best of a relative J_F sweep) against the
# fixed J_F = -1 in absolute units, on the emulated 2000Q, per Δ_d.
#   atmexp -m experiment=fig15_t99_optimal_jf
defaults:
  - override /solver: qpu_emulator
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  max_flights: 12
embedding:
  target: chimera_c16
  tries: 5
solver:
  num_reads: 10000
tracking:
  experiment: fig15_t99_optimal_jf
aggregate:
  group_by: [embedding.chain_strength_mode, embedding.chain_strength, discretization.delay_step]
  metrics: [success_probability, t99_us]
  figure: fig15_t99_optimal_jf
hydra:
  sweeper:
    params:
      instance.rank: range(0,22)
      discretization.delay_step: 3,6,9
      embedding.chain_strength_mode: relative,absolute
      embedding.chain_strength: 0.25,0.5,1.0
