# @package _global_
# Fig. 5: the degree-fit slope alpha (exponential fit of the degree density) vs d_max.
# One dataset_stats job per d_max on the shipped synthetic day; the parent run redraws the figure.
#   atmexp -m experiment=fig05_degree_exponent
defaults:
  - override /task: dataset_stats
  - override /hydra/launcher: atmexp_joblib

tracking:
  experiment: fig05_degree_exponent
aggregate:
  group_by: [task.max_delays]
  figure: fig05_degree_exponent
hydra:
  sweeper:
    params:
      task.max_delays: "[6],[9],[12],[15],[18],[24],[36],[48],[60]"
