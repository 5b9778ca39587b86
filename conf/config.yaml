# atmexp's root config. Each group mirrors a pipeline stage; see README "Config groups".
defaults:
  - config_schema
  - task: pipeline
  - dataset: synthetic_nat
  - instance: component
  - model: departure_delay
  - discretization: default
  - encoding: one_hot
  - penalty: unit
  - embedding: minorminer
  - schedule: linear
  - solver: qpu_emulator
  - metrics: default
  - tracking: local
  - _self_
  # experiment=NAME (conf/experiment/NAME.yaml, `# @package _global_`): one of the study's sweeps.
  # Last, after _self_, so that its values override the groups' and this file's.
  - experiment: null
  - override hydra/help: atmexp

# Stage results (conflicts, instances, embeddings, exact optima) cached by fingerprint; null disables.
cache_dir: ${project_root:}/outputs/cache

hydra:
  job:
    chdir: false
  run:
    dir: ${project_root:}/outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
  sweep:
    dir: ${project_root:}/outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
  callbacks:
    mlflow_sweep:
      _target_: atmexp.callbacks.MlflowSweepCallback
