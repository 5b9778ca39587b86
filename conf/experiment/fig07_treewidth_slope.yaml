# @package _global_
# Fig. 7: the treewidth-size slope gamma vs d_max.
# One dataset_stats job per d_max on the shipped synthetic day; the parent run redraws the figure.
#   atmexp -m experiment=fig07_treewidth_slope
defaults:
  - override /task: dataset_stats
  - override /hydra/launcher: atmexp_joblib

tracking:
  experiment: fig07_treewidth_slope
aggregate:
  group_by: [task.max_delays]
  figure: fig07_treewidth_slope
hydra:
  sweeper:
    params:
      task.max_delays: "[6],[9],[12],[15],[18],[24],[36],[48],[60]"
