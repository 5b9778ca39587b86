# A D-Wave QPU solver through the Solver API (Ocean's DWaveSampler): Leap, or the local service of
# emulated QPUs (make sapi; docs/qpu.md). Endpoint and token the Ocean way: DWAVE_API_ENDPOINT and
# DWAVE_API_TOKEN, or a profile of the dwave config (solver.profile). The run embeds on the
# solver's working graph: the solver is the one of embedding.target's topology (or qpu_solver).
# Before any work it checks the token, the endpoint, the solver and the hardware limits.
#   atmexp solver=dwave_qpu
#   atmexp solver=dwave_qpu embedding.target=pegasus_p16 solver.num_reads=100000      # 10 calls
#   atmexp solver=dwave_qpu embedding.target=device solver.qpu_solver=Advantage2_system1.6 solver.profile=leap
defaults:
  - /schema.solver.dwave_qpu
name: dwave_qpu
