# Tabu search (dwave-samplers) on the logical QUBO; solver.timeout_ms per read.
defaults:
  - /schema.solver.tabu
name: tabu
