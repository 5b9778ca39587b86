# @package _global_
# The paper appendix's encodings of a flight's delay, side by side: one-hot (the study's), domain
# wall and binary, on the I_18 components of at most 50 flights at Δ_d = 3, 6, 9. Per run: logical
# qubits, ancillas and couplers, the logical C_max; physical qubits, longest chain and embedded C_max
# on Chimera C16 (best of 5 embeddings), Pegasus P16 and Zephyr Z15; the emulator's p and T99 at
# 10^4 reads on C16. Penalty weights: each encoding's certified (proven-valid) smallest weights, so
# that p is measured against a proven optimum in every encoding.
#   atmexp -m experiment=encodings_compare
defaults:
  - override /solver: qpu_emulator
  - override /penalty: certified
  - override /hydra/launcher: atmexp_joblib

task:
  compare_targets: [chimera_c16, pegasus_p16, zephyr_z15]
instance:
  max_delay: 18
  max_flights: 50
embedding:
  target: chimera_c16
  tries: 5
  timeout_s: 60.0
  measure: true                    # the embedding sizes are reported, whatever the solver
  chain_strength: 1.0              # |J_F| = the largest embedded |coefficient|: the same scale in
  chain_strength_mode: relative    # every encoding (their coefficients differ by large factors)
solver:
  num_reads: 10000
tracking:
  experiment: encodings_compare
aggregate:
  group_by: [encoding.name, discretization.delay_step, num_flights]
  metrics: [logical_qubits, ancilla_qubits, logical_couplers, c_max_logical, physical_qubits_chimera_c16,
            max_chain_length_chimera_c16, c_max_chimera_c16, physical_qubits_pegasus_p16, max_chain_length_pegasus_p16,
            c_max_pegasus_p16, physical_qubits_zephyr_z15, max_chain_length_zephyr_z15, c_max_zephyr_z15,
            success_probability, t99_us]
  figure: encodings_compare
  options:
    targets: ${task.compare_targets}   # the table's and figure's targets, the sampled one first
    baseline: one_hot                  # physical qubits are also given as a ratio to this encoding
    large_flights: 5                   # *_large columns: the instances of at least this many flights
hydra:
  sweeper:
    params:
      instance.rank: range(0,28)
      discretization.delay_step: 3,6,9
      encoding: one_hot,domain_wall,binary
