# OR-Tools CP-SAT on the logical QUBO's own bits: each read one search seeded solver.seed + read
# index, stopped at its optimum or after solver.time_limit_s; solver.num_workers threads (1:
# deterministic). solver=cpsat searches the problem itself (its job-shop view) instead.
defaults:
  - /schema.solver.cpsat_qubo
name: cpsat_qubo
