# @package _global_
# The study's Fig. 13 question asked of every solver: how the time to solution with 99 % confidence
# grows with the instance size, on the I_18 components (at most 20 flights) at Δ_d = 3, 6, 9, for
# the QPU emulator (emulated 2000Q, J_F = -1 absolute, 10^4 reads, minimize-energy chain breaks; on
# the anneal basis, T99 = R99 * 20 µs, and on wall clock), dwave-samplers' SA and tabu search, and
# PT-ICM, each at its config group's defaults. Per run: TTS99 in wall-clock seconds and in sweeps
# with bootstrap intervals; the parent's figure shows the median with 35/65 % bands vs N_f per
# solver and the fitted growth rate per solver.
#   atmexp -m experiment=tts_compare
defaults:
  - override /solver: qpu_emulator
  - override /hydra/launcher: atmexp_joblib

instance:
  max_delay: 18
  max_flights: 20
embedding:
  target: chimera_c16
  tries: 5
  chain_strength: 1.0
  chain_strength_mode: absolute
  chain_break: minimize_energy
tracking:
  experiment: tts_compare
aggregate:
  group_by: [solver.name, discretization.delay_step, num_flights]
  metrics: [success_probability, t99_us, tts99_wall_s, tts99_sweeps, time_per_read_us, sweeps_per_read]
  figure: tts_compare
hydra:
  sweeper:
    params:
      instance.rank: range(0,25)
      discretization.delay_step: 3,6,9
      solver: qpu_emulator,sa,tabu,pt_icm
