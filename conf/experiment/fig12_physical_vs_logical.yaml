# @package _global_
# Fig. 12: physical vs logical qubits of the I_18 QUBOs embedded on the D-Wave 2000Q (C16),
# best of 5 minorminer embeddings, Δ_d = 3, 6, 9.
#   atmexp -m experiment=fig12_physical_vs_logical
defaults:
  - override /task: embed
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  max_flights: 64
embedding:
  target: chimera_c16
  tries: 5
  timeout_s: 60.0
  measure: true                    # the embedding sizes are reported, whatever the solver
tracking:
  experiment: fig12_physical_vs_logical
aggregate:
  group_by: [discretization.delay_step]
  metrics: [logical_qubits, physical_qubits, max_chain_length]
  figure: fig12_physical_vs_logical
hydra:
  sweeper:
    params:
      instance.rank: range(0,30)
      discretization.delay_step: 3,6,9
