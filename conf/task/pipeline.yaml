# One experiment end to end: instance → QUBO → exact reference → embedding → samples → metrics.
#   task.exact_timeout_s (per exact solve; a timeout is recorded with its bound),
#   task.qubo_exact_max_variables (exact QUBO minimum when penalties are not certified),
#   task.compare_targets=[pegasus_p16,zephyr_z15] (also embed on these and log their sizes)
defaults:
  - /schema.task.pipeline
name: pipeline
