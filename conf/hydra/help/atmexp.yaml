# `atmexp --help`: atmexp's own header, the groups to compose from (tasks and experiments among
# them), and the config the command line would run.
app_name: atmexp

header: |
  atmexp: an experiment engine for quantum-annealing studies of air-traffic deconfliction.

  It reproduces, varies and extends Stollenwerk et al., "Quantum Annealing Applied to De-Conflicting
  Optimal Trajectories for Air Traffic Management": trajectories -> conflicts -> instances -> a
  conflict-resolution model (departure delays, or the appendix's manoeuvres and path shapes:
  docs/models.md) -> its QUBO in a chosen encoding -> minor embedding -> sampling (offline QPU
  emulator by default, a real D-Wave QPU, or classical heuristics) -> certified exact optimum ->
  metrics, every run recorded in MLflow.

  Usage:
    atmexp [group=option ...] [key=value ...]        one run (the default: task=pipeline)
    atmexp -m key=a,b other=c,d [hydra/launcher=joblib]   a sweep: one MLflow parent run, a child per job
    atmexp -m experiment=NAME                        one of the study's figures or tables (below;
                                                     the older +experiment=NAME works too)
    atmexp task=NAME                                 another task (the task group below), e.g.
                                                     task=replay task.run_id=<run id>
    atmexp --cfg job [overrides]                     print the composed config and stop

  The documentation site (`make docs`, or docs/ in the checkout) documents every group, task and
  experiment, with measured runtimes; `make ui` opens the MLflow UI on the runs.

footer: |
  Hydra's own flags: atmexp --hydra-help

template: |
  ${hydra.help.header}
  == Config groups (group=option) ==
  $APP_CONFIG_GROUPS
  == Config (override any key: key=value) ==
  $CONFIG
  ${hydra.help.footer}
