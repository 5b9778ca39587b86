# Simulated annealing (dwave-samplers) on the logical QUBO: solver.num_reads, solver.num_sweeps, solver.seed.
defaults:
  - /schema.solver.sa
name: sa
