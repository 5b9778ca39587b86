# OR-Tools CP-SAT on the logical QUBO: each read one search seeded solver.seed + read index, stopped
# at its optimum or after solver.time_limit_s; solver.num_workers threads (1: deterministic).
defaults:
  - /schema.solver.cpsat
name: cpsat
