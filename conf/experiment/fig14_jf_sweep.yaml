# @package _global_
# Fig. 14: success probability vs the chain coupling J_F (in units of the largest embedded
# coefficient, J_F = -chain_strength) for an instance near N_f = 5, N_c = 5, Δ_d = 6, on the
# emulated 2000Q; the maximum over 5 embeddings per J_F.
#   atmexp -m experiment=fig14_jf_sweep
defaults:
  - override /solver: qpu_emulator
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  num_flights: 5
  num_conflicts: 5
discretization:
  delay_step: 6
embedding:
  target: chimera_c16
  tries: 1
  chain_strength_mode: relative
solver:
  num_reads: 10000
tracking:
  experiment: fig14_jf_sweep
aggregate:
  group_by: [embedding.chain_strength]
  metrics: [success_probability, success_probability_unrepaired, chain_break_fraction, intact_fraction, c_max]
  figure: fig14_jf_sweep
hydra:
  sweeper:
    params:
      embedding.chain_strength: 0.125,0.25,0.375,0.5,0.625,0.75,0.875,1.0,1.125,1.25
      embedding.seed: range(0,5)
