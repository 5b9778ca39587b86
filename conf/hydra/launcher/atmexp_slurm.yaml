# Sweep jobs as SLURM jobs through Hydra's submitit launcher (pip install -e '.[slurm]').
# Jobs report to a shared tracking server, never to a local SQLite file:
#   atmexp -m hydra/launcher=atmexp_slurm tracking=server tracking.uri=http://mlflow-host:5000 ...
# Other sbatch settings, e.g. the partition, are the launcher's own keys (hydra.launcher.partition=NAME).
defaults:
  - submitit_slurm
timeout_min: 240
cpus_per_task: 2
mem_gb: 8
array_parallelism: 64
