# @package _global_
# Fig. 8: minimum total delay vs Δ_d for several d_max on an I_18 instance near the study's
# 19 flights / 47 conflicts (top), and d0_max of every non-trivial I_18 instance (bottom), exact.
#   atmexp -m experiment=fig08_discretization
defaults:
  - override /task: discretization
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  num_flights: 19
  num_conflicts: 47
task:
  workers: 1
tracking:
  experiment: fig08_discretization
aggregate:
  group_by: [task.parts]
  figure: fig08_discretization
hydra:
  sweeper:
    params:
      task.parts: "[grid],[d0max]"
