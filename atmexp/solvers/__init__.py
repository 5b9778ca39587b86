"""Samplers, each a named option of the ``solver`` group: classical heuristics on the logical QUBO,
and samplers of the embedded problem (the QPU emulator, simulated annealing on the hardware graph,
a real D-Wave QPU). All of them are dimod samplers; :mod:`atmexp.solvers.base` is their interface."""
