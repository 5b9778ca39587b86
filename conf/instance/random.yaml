# A seeded random instance (flights, conflicts, conflict time windows and spreads).
#   atmexp instance=random instance.num_flights=6 instance.num_conflicts=9 instance.seed=3
defaults:
  - /schema.instance.random
kind: random
