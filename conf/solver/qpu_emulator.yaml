# The offline QPU emulator (the default; no QPU is reachable from here). It auto-scales the embedded
# problem into h in [-2, 2], J in [-1, 1], adds Gaussian control errors fixed in hardware units
# (noise_h_sigma, noise_j_sigma ~ 1/30, the 2000Q's precision), anneals with chain-aware cluster
# moves and reports QPU-like timing. Every run is tagged device_kind=simulated.
# Its settings (noise_refresh, reads_per_programming, sweeps_per_us, beta_range, batch_size, ...) and
# their defaults have one source, EmulatorSettings in atmexp/solvers/emulator/settings.py; list them with
#   atmexp solver=qpu_emulator --cfg job
defaults:
  - /schema.solver.qpu_emulator
name: qpu_emulator
