# @package _global_
# The paper appendix's conflict-resolution models side by side on the same instances: departure
# delays (the study's), interstitial delays, flexible and exclusive avoidance (local manoeuvres)
# and global lateral shapes, on the I_18 components of at most 20 flights at Δ_d = 6. Per run: the
# exact optimum total delay (departure delays plus manoeuvre and path-change time) or that the grid
# has none; logical qubits, ancillas, couplers and C_max; physical qubits on Chimera C16 and
# Pegasus P16; the emulator's p at 10^4 reads on C16. One-hot, certified weights.
#   atmexp -m experiment=models_compare
defaults:
  - override /solver: qpu_emulator
  - override /penalty: certified
  - override /hydra/launcher: atmexp_joblib

task:
  compare_targets: [chimera_c16, pegasus_p16]
instance:
  max_delay: 18
  max_flights: 20
discretization:
  delay_step: 6
embedding:
  target: chimera_c16
  tries: 2                         # the manoeuvre and global models reach thousands of qubits:
  timeout_s: 20.0                  # past C16's reach, a failed search should not take minutes
  measure: true                    # the embedding sizes are reported, whatever the solver
  chain_strength: 1.0
  chain_strength_mode: relative
solver:
  num_reads: 10000
tracking:
  experiment: models_compare
aggregate:
  group_by: [model.name, num_flights]
  metrics: [optimal_total_delay, optimal_manoeuvres, logical_qubits, ancilla_qubits, logical_couplers, c_max_logical,
            physical_qubits_chimera_c16, c_max_chimera_c16, physical_qubits_pegasus_p16, c_max_pegasus_p16,
            success_probability, t99_us]
  figure: models_compare
  options:
    targets: ${task.compare_targets}
    baseline: departure_delay
hydra:
  sweeper:
    params:
      instance.rank: range(0,25)
      model: departure_delay,interstitial_delay,flexible_avoidance,exclusive_avoidance,global_lateral
