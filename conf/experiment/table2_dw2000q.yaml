# @package _global_
# Table II: the largest instances embeddable on the D-Wave 2000Q (Chimera C16) per Δ_d, near the study's sizes;
# average physical qubits over 5 minorminer embeddings, beside the study's numbers.
#   atmexp -m experiment=table2_dw2000q
defaults:
  - override /task: embed
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  num_conflicts: null
embedding:
  target: chimera_c16
  tries: 5
  timeout_s: 60.0
  measure: true                    # the embedding sizes are reported, whatever the solver
tracking:
  experiment: table2_dw2000q
aggregate:
  group_by: [discretization.delay_step, instance.num_flights]
  metrics: [logical_qubits, physical_qubits, physical_qubits_mean]
  figure: table2_dw2000q
hydra:
  sweeper:
    params:
      discretization.delay_step: 3,6,9
      instance.num_flights: 19,50,64
