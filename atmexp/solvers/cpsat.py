r"""``solver=cpsat``: OR-Tools' CP-SAT as a heuristic sampler of the logical QUBO; ``device_kind=classical``.

A read is one CP-SAT search, seeded with ``solver.seed`` + the read's index, of

.. math::  \min_{x \in \{0,1\}^n} \; c + \sum_u h_u x_u + \sum_{u<v} J_{uv} x_u x_v

(the QUBO's own variables, so a read is a sample of the QUBO as every other solver's, and p, R99 and
TTS mean the same, docs/model.md §7). Each product is a Boolean z_{uv} tied to x_u x_v on the side
the objective pushes it: for J_{uv} > 0 the clause ¬x_u ∨ ¬x_v ∨ z_{uv} (x_u x_v ≤ z_{uv}), for
J_{uv} < 0 the implications z_{uv} → x_u and z_{uv} → x_v (z_{uv} ≤ x_u x_v); in both cases the
minimum has z_{uv} = x_u x_v. A read stops at its optimum (CP-SAT's proof) or after
``solver.time_limit_s`` seconds, and returns the best bits found (a read that found none is all
zeros); ``solver.num_workers`` search threads (1: a deterministic read for a given seed). The time per
read is the measured wall time, as for the other logical solvers.
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.errors import UserError
from atmexp.solvers.base import SOLVERS, Solver, SolverConfig, positive


@dataclass
class CPSATConfig(SolverConfig):
    name: str = "cpsat"
    num_reads: int = 10
    time_limit_s: float = 1.0
    num_workers: int = 1


def cpsat_read(bqm, *, seed: int, time_limit_s: float, num_workers: int = 1) -> dict:
    """One read: the best bits (variable → 0/1) CP-SAT finds for the binary ``bqm``."""
    from ortools.sat.python import cp_model

    model = cp_model.CpModel()
    x = {v: model.new_bool_var(f"x{k}") for k, v in enumerate(bqm.variables)}
    terms = [(h, x[v]) for v, h in bqm.iter_linear() if h]
    for u, v, j in bqm.iter_quadratic():
        if not j:
            continue
        z = model.new_bool_var("")
        if j > 0:
            model.add_bool_or([x[u].Not(), x[v].Not(), z])
        else:
            model.add_implication(z, x[u])
            model.add_implication(z, x[v])
        terms.append((j, z))
    model.minimize(sum(c * var for c, var in terms) if terms else 0)
    solver = cp_model.CpSolver()
    solver.parameters.random_seed = seed
    solver.parameters.num_workers = num_workers
    solver.parameters.max_time_in_seconds = time_limit_s
    status = solver.solve(model)
    found = status in (cp_model.OPTIMAL, cp_model.FEASIBLE)
    return {v: int(solver.value(b)) if found else 0 for v, b in x.items()}


class CPSATSampler:
    """A dimod-style sampler: ``num_reads`` independent :func:`cpsat_read`\\ s seeded seed + r."""

    parameters = {"num_reads": [], "seed": [], "time_limit_s": [], "num_workers": []}
    properties: dict = {}

    def sample(self, bqm, *, num_reads: int = 1, seed: int = 0, time_limit_s: float = 1.0, num_workers: int = 1):
        import dimod

        binary = bqm if bqm.vartype is dimod.BINARY else bqm.change_vartype(dimod.BINARY, inplace=False)
        reads = [
            cpsat_read(binary, seed=seed + r, time_limit_s=time_limit_s, num_workers=num_workers)
            for r in range(num_reads)
        ]
        samples = [[s[v] for v in binary.variables] for s in reads]
        out = dimod.SampleSet.from_samples_bqm((samples, list(binary.variables)), binary)
        return out if bqm.vartype is dimod.BINARY else out.change_vartype(bqm.vartype, inplace=False)


@SOLVERS.register("cpsat")
class CPSAT(Solver):
    Config = CPSATConfig

    @classmethod
    def check(cls, cfg, root):
        super().check(cfg, root)
        positive("solver.time_limit_s", cfg.time_limit_s)
        if cfg.num_workers < 1:
            raise UserError(f"solver.num_workers={cfg.num_workers} must be >= 1")

    def sampler(self, target):
        return CPSATSampler()

    def parameters(self):
        return {"time_limit_s": self.cfg.time_limit_s, "num_workers": self.cfg.num_workers}
