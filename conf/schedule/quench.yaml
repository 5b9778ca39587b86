# Anneal to s_q, then quench to s = 1 at schedule.slope (per us, at most 1 / min(annealing_time_range)).
defaults:
  - /schema.schedule.quench
kind: quench
