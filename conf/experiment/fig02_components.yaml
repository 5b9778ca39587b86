# @package _global_
# Fig. 2: connected components and isolated flights vs d_max, with the raw/clustered/graph counts beside the study's.
# One dataset_stats job per d_max on the shipped synthetic day; the parent run redraws the figure.
#   atmexp -m experiment=fig02_components
defaults:
  - override /task: dataset_stats
  - override /hydra/launcher: atmexp_joblib

tracking:
  experiment: fig02_components
aggregate:
  group_by: [task.max_delays]
  figure: fig02_components
hydra:
  sweeper:
    params:
      task.max_delays: "[6],[9],[12],[15],[18],[24],[36],[48],[60]"
