# OR-Tools CP-SAT on the problem itself (the job-shop view of the exact stage's CP-SAT model: a delay
# index per flight, each conflict's band a disjunction; a manoeuvre or global model's own variables
# and nogoods): each read one search seeded solver.seed + read index, stopped at its optimum or after
# solver.time_limit_s, its best assignment written as the QUBO's bits; solver.num_workers threads
# (1: deterministic). solver=cpsat_qubo searches the QUBO's bits instead.
defaults:
  - /schema.solver.cpsat
name: cpsat
