# @package _global_
# Fig. 16: success probability at the instance's optimal J_F against C_max of the embedded Ising
# model, for the embeddable I_18 instances on the emulated 2000Q (precision limit ~ 1/30).
#   atmexp -m experiment=fig16_success_vs_cmax
defaults:
  - override /solver: qpu_emulator
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  max_flights: 20
embedding:
  target: chimera_c16
  tries: 5
  chain_strength_mode: relative
solver:
  num_reads: 10000
tracking:
  experiment: fig16_success_vs_cmax
aggregate:
  group_by: [discretization.delay_step]
  metrics: [success_probability, success_probability_unrepaired, c_max]
  figure: fig16_success_vs_cmax
hydra:
  sweeper:
    params:
      instance.rank: range(0,25)
      discretization.delay_step: 3,6,9
      embedding.chain_strength: 0.25,0.5,0.75,1.0
