# The discretisation study (Figs. 8-10) with exact optima in place of CP and ICM.
#   atmexp task=discretization instance.num_flights=19 instance.num_conflicts=47
#   task.parts: grid | d0max | i60
defaults:
  - /schema.task.discretization
name: discretization
