# @package _global_
# Figs. 9-10: optimal total delay of every non-trivial I_60 component vs Δ_d and vs N_f, proven
# by the exact solver where the study's ICM heuristic stopped at 12 flights. One job per Δ_d.
#   atmexp -m experiment=fig09_10_exact_vs_icm
defaults:
  - override /task: discretization
  - override /hydra/launcher: atmexp_joblib

task:
  parts: [i60]
  workers: 1
  timeout_s: 600.0
tracking:
  experiment: fig09_10_exact_vs_icm
aggregate:
  group_by: [task.i60_delay_steps]
  figure: fig09_10_exact_vs_icm
hydra:
  sweeper:
    params:
      task.i60_delay_steps: "[1],[4],[12],[20],[30],[60]"
