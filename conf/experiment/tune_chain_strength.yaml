# @package _global_
# J_F tuned by Optuna instead of Fig. 14's grid: the same instance (nearest N_f = 5, N_c = 5, Δ_d = 6)
# and emulated 2000Q at 10^4 reads; Optuna's seeded TPE sampler picks n_trials values of J_F
# (units of the largest embedded coefficient) for one embedding (embedding.seed) and maximises p.
# The best trial goes to the parent run (optuna_best.json, best_success_probability,
# best_chain_strength); the study to the Optuna storage (outputs/optuna.db beside outputs/mlflow.db).
#   atmexp -m experiment=tune_chain_strength
#   atmexp -m experiment=tune_chain_strength 'penalty.conflict=interval(0.5,4)'    # λ_conflict too
#   atmexp -m experiment=tune_chain_strength hydra.sweeper.objective=t99_us hydra.sweeper.direction=minimize
defaults:
  - override /solver: qpu_emulator
  - override /hydra/launcher: atmexp_joblib
  - override /hydra/sweeper: optuna

instance:
  max_delay: 18
  num_flights: 5
  num_conflicts: 5
discretization:
  delay_step: 6
embedding:
  target: chimera_c16
  tries: 1
  chain_strength_mode: relative
solver:
  num_reads: 10000
tracking:
  experiment: tune_chain_strength
aggregate:
  group_by: [embedding.chain_strength]
  metrics: [success_probability, success_probability_unrepaired, chain_break_fraction, intact_fraction, c_max]
  figure: fig14_jf_sweep
hydra:
  sweeper:
    objective: success_probability
    direction: maximize
    n_trials: 20
    n_startup_trials: 5  # random trials before TPE models the search: few, for one or two keys
    seed: 0
    params:
      # wider than Fig. 14's grid (0.125 ... 1.25): its best is at the grid's lower end on embedding 0
      embedding.chain_strength: interval(0.05, 1.5)
