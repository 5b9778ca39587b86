# minorminer heuristic embedding: `tries` seeded attempts (timeout_s each), fewest physical qubits kept.
# The settings every embedding strategy shares (embedding=clique and embedding=fixed refer here):
# target: chimera_c12 (D-Wave 2X) | chimera_c16 (2000Q) | pegasus_p16 (Advantage) | zephyr_z15 (Advantage2)
#         | solver_properties (a saved DWaveSampler().properties JSON in properties_file)
# missing qubits: target_yield (share kept, drawn with target_seed) and/or faulty_qubits: [ids]
# chain_strength: |J_F| (J_F = -chain_strength), in the units of chain_strength_mode:
#   absolute | relative (to the largest embedded |coefficient|) | uniform_torque_compensation (prefactor)
# chain_break: minimize_energy | majority_vote | discard
# cache: reuse an embedding computed before for the same (QUBO structure, target, settings, seed)
# measure: embed for a solver on the logical QUBO too (sa, tabu, ...), for the sizes alone; a solver
#          that samples the embedded problem always embeds (docs/configuration.md)
defaults:
  - /schema.embedding.minorminer
strategy: minorminer
