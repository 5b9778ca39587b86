# Sweep jobs as Ray tasks through Hydra's Ray launcher (make ray, or pip install -e '.[ray]'), on a
# running Ray cluster: the one RAY_ADDRESS names (host:port), else the one `ray start --head`
# started on this machine; with none there the sweep stops ("address: local" starts a private one).
#   atmexp -m hydra/launcher=atmexp_ray tracking=server tracking.uri=http://mlflow-host:5001 ...
# Jobs on other nodes need atmexp installed and the sweep dir on a shared file system, as on SLURM.
defaults:
  - ray
ray:
  init:
    address: auto
    # The launcher asks for a 75 MiB object store unless told; Ray refuses any size when joining.
    object_store_memory: null
  remote:
    num_cpus: 2
