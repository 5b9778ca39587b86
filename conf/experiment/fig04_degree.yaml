# @package _global_
# Fig. 4: the degree distribution of the conflict graph at d_max = 60 with its exponential fit,
# for the study's clustering rule and the paper's strict rule.
#   atmexp -m experiment=fig04_degree
defaults:
  - override /task: dataset_stats
  - override /hydra/launcher: atmexp_joblib

task:
  max_delays: [60]
tracking:
  experiment: fig04_degree
aggregate:
  group_by: [dataset.cluster_rule]
  figure: fig04_degree
hydra:
  sweeper:
    params:
      dataset.cluster_rule: study,strict
