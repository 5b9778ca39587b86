# The offline QPU emulator (the default; no QPU is reachable from here). It auto-scales the embedded
# problem into h in [-2, 2], J in [-1, 1], adds Gaussian control errors fixed in hardware units
# (sigma ~ 1/30, the 2000Q's precision), anneals with chain-aware cluster moves and reports QPU-like
# timing. Every run is tagged device_kind=simulated. See atmexp/solvers/emulator.py.
defaults:
  - qpu_emulator_schema
name: qpu_emulator
num_reads: 10000
anneal_time_us: 20.0
seed: 0
num_gauges: 0            # spin-reversal gauges; must divide num_reads
noise_h_sigma: 0.03333333333333333
noise_j_sigma: 0.03333333333333333
noise_refresh: programming  # programming (dh per read, dJ per reads_per_programming) | read | call
reads_per_programming: 100   # a call of num_reads is emulated as num_reads/100 programmings
sweeps_per_us: 10.0      # Monte Carlo sweeps per microsecond of anneal time
beta_start: 0.1          # inverse temperature schedule, in hardware energy units
beta_end: 8.0
cluster_moves: true
batch_size: 256
