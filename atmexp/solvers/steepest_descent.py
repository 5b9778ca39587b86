"""``solver=steepest_descent``: dwave-samplers' steepest descent from uniformly random states on the
logical QUBO, the local-minimum baseline; ``device_kind=classical``."""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.solvers.base import SOLVERS, Solver, SolverConfig


@dataclass
class SteepestDescentConfig(SolverConfig):
    name: str = "steepest_descent"


@SOLVERS.register("steepest_descent")
class SteepestDescent(Solver):
    Config = SteepestDescentConfig

    def sampler(self, target):
        from dwave.samplers import SteepestDescentSolver

        return SteepestDescentSolver()
