# Instance → QUBO → embedding only: logical and physical qubits over `embedding.tries` embeddings.
#   atmexp task=embed embedding.target=chimera_c12 discretization.delay_step=3
defaults:
  - /schema.task.embed
name: embed
