# @package _global_
# Fig. 11: validity maps of (λ_encoding, λ_conflict) for the small I_18 instances (up to 7 flights
# and 9 conflicts, as the study), Δ_d = 3, 6, 9, d_max = 18; box shape and threshold multiples.
#   atmexp -m experiment=fig11_validity_map
defaults:
  - override /task: validity_map
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  max_flights: 7
  max_conflicts: 9
task:
  workers: 1
penalty:
  map_lambdas: [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5]
tracking:
  experiment: fig11_validity_map
aggregate:
  group_by: [task.delay_steps]
  figure: fig11_validity_map
  options:
    panels: 16
hydra:
  sweeper:
    params:
      instance.rank: range(0,15)
      task.delay_steps: "[3],[6],[9]"
