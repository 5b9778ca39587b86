# Steepest descent (dwave-samplers) from random states on the logical QUBO: the local-minimum baseline.
defaults:
  - /schema.solver.steepest_descent
name: steepest_descent
