# The standard anneal: s(t) = t / T over solver.anneal_time_us, sent as annealing_time alone (the default).
defaults:
  - /schema.schedule.linear
kind: linear
