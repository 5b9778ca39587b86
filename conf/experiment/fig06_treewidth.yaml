# @package _global_
# Fig. 6: treewidth (exact, or its min-fill-in upper bound) vs component size per d_max.
# One dataset_stats job per d_max on the shipped synthetic day; the parent run redraws the figure.
#   atmexp -m experiment=fig06_treewidth
defaults:
  - override /task: dataset_stats
  - override /hydra/launcher: atmexp_joblib

tracking:
  experiment: fig06_treewidth
aggregate:
  group_by: [task.max_delays]
  figure: fig06_treewidth
hydra:
  sweeper:
    params:
      task.max_delays: "[6],[9],[12],[15],[18],[24],[36],[48],[60]"
