# @package _global_
# Fig. 3: histograms of the component sizes (log2 bins) per d_max.
# One dataset_stats job per d_max on the shipped synthetic day; the parent run redraws the figure.
#   atmexp -m experiment=fig03_size_histograms
defaults:
  - override /task: dataset_stats
  - override /hydra/launcher: atmexp_joblib

tracking:
  experiment: fig03_size_histograms
aggregate:
  group_by: [task.max_delays]
  figure: fig03_size_histograms
hydra:
  sweeper:
    params:
      task.max_delays: "[6],[9],[12],[15],[18],[24],[36],[48],[60]"
