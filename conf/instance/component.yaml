# A connected component of the dataset's conflict graph at d_max = max_delay (the study's I_<d_max>).
# Pick it by index (components numbered by ascending size, then flight list); or by rank, the
# rank-th non-trivial component with at most max_flights flights and max_conflicts conflicts (for
# sweeps over a set of instances); or leave both null to take the non-trivial component nearest to
# (num_flights, num_conflicts).
#   atmexp instance=component instance.max_delay=18 instance.index=40
#   atmexp -m instance.rank=range(0,10) instance.max_flights=7 instance.max_conflicts=9
defaults:
  - /schema.instance.component
kind: component
num_flights: 8
num_conflicts: 12
