# The study's Section III (Figs. 1-7) for the configured dataset, logged to MLflow.
#   atmexp task=dataset_stats [dataset=trajdata dataset.path=...] [task.max_delays=[18,60]]
defaults:
  - /schema.task.dataset_stats
name: dataset_stats
