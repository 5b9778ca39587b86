"""``solver=tabu``: dwave-samplers' multistart tabu search on the logical QUBO, ``timeout_ms`` per
read, seeded; ``device_kind=classical``."""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.solvers.base import SOLVERS, Solver, SolverConfig, positive


@dataclass
class TabuConfig(SolverConfig):
    name: str = "tabu"
    num_reads: int = 100
    timeout_ms: int = 20


@SOLVERS.register("tabu")
class Tabu(Solver):
    Config = TabuConfig

    @classmethod
    def check(cls, cfg, root):
        super().check(cfg, root)
        positive("solver.timeout_ms", cfg.timeout_ms, low=1)

    def sampler(self, target):
        from dwave.samplers import TabuSampler

        return TabuSampler()

    def parameters(self):
        return {"timeout": self.cfg.timeout_ms}
