# Reverse anneal from a classical state: (0,1) down to s_star, hold hold_us, back to 1.
# initial_state: exact | sa | steepest_descent | run (with schedule.run_id=<MLflow run id>).
defaults:
  - /schema.schedule.reverse
kind: reverse
