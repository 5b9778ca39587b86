# Simulated annealing on the embedded problem: FixedEmbeddingComposite over MockDWaveSampler,
# with dwave-samplers' SimulatedAnnealingSampler substituted for the QPU. A classical stand-in,
# not a QPU emulation (single-spin moves freeze on embedded one-hot problems): device_kind=simulated.
#   atmexp solver=embedded_sa solver.num_sweeps=2000 solver.num_gauges=4
defaults:
  - /schema.solver.embedded_sa
name: embedded_sa
