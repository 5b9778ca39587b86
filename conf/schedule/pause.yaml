# Anneal to s_p, pause t_p us, finish: (0,0) (s_p T, s_p) (s_p T + t_p, s_p) (T + t_p, 1), T = solver.anneal_time_us.
#   atmexp -m schedule=pause schedule.s_p=0.3,0.4,0.5 schedule.t_p=10
defaults:
  - /schema.schedule.pause
kind: pause
