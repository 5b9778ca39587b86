# A real D-Wave QPU through the same embedding path. Credentials: `dwave setup` or DWAVE_API_TOKEN.
# Without them the run stops before any work. Every raw sample set is saved as an artifact.
#   atmexp solver=dwave_qpu solver.qpu_solver=Advantage_system4.1 solver.profile=null
defaults:
  - /schema.solver.dwave_qpu
name: dwave_qpu
