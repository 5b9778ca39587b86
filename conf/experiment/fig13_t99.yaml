# @package _global_
# Fig. 13: median T99 vs N_f and N_c per Δ_d on the QPU emulator, emulating the D-Wave 2X (C12)
# and 2000Q (C16): 10^4 reads, λ = 1, J_F = -1 absolute, 5 embeddings, minimize-energy chain breaks.
#   atmexp -m experiment=fig13_t99
defaults:
  - override /solver: qpu_emulator
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  max_flights: 20
embedding:
  tries: 5
  chain_strength: 1.0
  chain_strength_mode: absolute
  chain_break: minimize_energy
solver:
  num_reads: 10000
tracking:
  experiment: fig13_t99
aggregate:
  group_by: [embedding.target, discretization.delay_step, num_flights]
  metrics: [success_probability, t99_us, c_max]
  figure: fig13_t99
hydra:
  sweeper:
    params:
      instance.rank: range(0,25)
      discretization.delay_step: 3,6,9
      embedding.target: chimera_c12,chimera_c16
