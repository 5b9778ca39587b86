r"""OR-Tools' CP-SAT as a heuristic sampler; ``device_kind=classical``. A read is one seeded CP-SAT
search under ``solver.time_limit_s``, on ``solver.num_workers`` threads (1: a deterministic read for
a given seed), and its time is the measured wall time, as for the other logical solvers; p, R99 and
TTS mean what they mean for every solver (docs/model.md §7).

``solver=cpsat`` searches the problem itself, not its QUBO: the job-shop view the exact stage's
CP-SAT choice solves (:mod:`atmexp.exact.cpsat_model`: an integer delay index per flight, each
conflict's forbidden band as a disjunction, the total delay as objective; a manoeuvre or global
model's own variables, costs and nogoods, :mod:`atmexp.models.cpsat`), seeded with ``solver.seed``
+ the read's index. The read is the best assignment it holds when it stops (its proven optimum, or
the best found in the time limit) written as the QUBO's bits (``Qubo.assignment``); a read that
found none is all zeros. It is the domain-specific classical solver beside the annealer.

``solver=cpsat_qubo`` searches the QUBO's own bits instead,

.. math::  \min_{x \in \{0,1\}^n} \; c + \sum_u h_u x_u + \sum_{u<v} J_{uv} x_u x_v,

each product a Boolean z_{uv} tied to x_u x_v on the side the objective pushes it: for J_{uv} > 0 the
clause ¬x_u ∨ ¬x_v ∨ z_{uv} (x_u x_v ≤ z_{uv}), for J_{uv} < 0 the implications z_{uv} → x_u and
z_{uv} → x_v (z_{uv} ≤ x_u x_v); in both cases the minimum has z_{uv} = x_u x_v. It samples any
QUBO, and so measures CP-SAT as a generic QUBO solver.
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


@dataclass
class CPSATQuboConfig(CPSATConfig):
    name: str = "cpsat_qubo"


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


class JobShopSampler:
    """Reads of the problem behind a QUBO: :func:`atmexp.exact.cpsat_model.solve_delays_cpsat`
    per read, seeded seed + r, its best assignment as the QUBO's bits."""

    parameters = {"num_reads": [], "seed": [], "time_limit_s": [], "num_workers": []}
    properties: dict = {}

    def sample_qubo(self, qubo, *, num_reads: int = 1, seed: int = 0, time_limit_s: float = 1.0, num_workers: int = 1):
        import dimod

        from atmexp.exact.cpsat_model import solve_delays_cpsat

        variables = list(qubo.bqm.variables)
        samples = []
        for r in range(num_reads):
            sol = solve_delays_cpsat(
                qubo.instance,
                grid=qubo.grid,
                delta_t=qubo.delta_t,
                timeout_s=time_limit_s,
                num_workers=num_workers,
                seed=seed + r,
            )
            best = sol.delays if sol.status == "optimal" else sol.best_delays
            bits = qubo.assignment(best) if best is not None else {}
            samples.append([bits.get(v, 0) for v in variables])
        binary = qubo.bqm if qubo.bqm.vartype is dimod.BINARY else qubo.bqm.change_vartype(dimod.BINARY, inplace=False)
        return dimod.SampleSet.from_samples_bqm((samples, variables), binary)


class _CPSATBase(Solver):
    @classmethod
    def check(cls, cfg, root):
        super().check(cfg, root)
        positive("solver.time_limit_s", cfg.time_limit_s)
        if cfg.num_workers < 1:
            raise UserError(f"solver.num_workers={cfg.num_workers} must be >= 1")

    def parameters(self):
        return {"time_limit_s": self.cfg.time_limit_s, "num_workers": self.cfg.num_workers}


@SOLVERS.register("cpsat")
class CPSAT(_CPSATBase):
    """The job-shop view (module docstring): samples the problem, so :func:`~atmexp.solvers.sampling.sample`
    hands it the QUBO object."""

    Config = CPSATConfig
    samples_problem = True

    def sampler(self, target):
        return JobShopSampler()


@SOLVERS.register("cpsat_qubo")
class CPSATQubo(_CPSATBase):
    Config = CPSATQuboConfig

    def sampler(self, target):
        return CPSATSampler()
