r"""The exact delay problem as a CP-SAT model (OR-Tools), the job-shop view (docs/model.md §2–§4, §7).

Problem (the one :mod:`atmexp.exact.delay_maxsat` solves): minimise D = Σ_i c_i d_i over
d_i = Δ_d a_i, a_i ∈ {0, …, N_d}, subject to a_i − a_j ∉ [p, q] for every forbidden interval of
conflict k = (i, j) (B_k on the grid, clipped and merged per pair by
:func:`~atmexp.exact.delay_parts.reduce_instance`). The inputs are the same :class:`DelayPart`\ s
RC2 solves, so both serve every problem :func:`~atmexp.exact.delay_maxsat.solve_delays` reads
(the study's instance and every model's :class:`~atmexp.models.problem.ModelInstance`, with their
cost weights c_u); a :class:`~atmexp.exact.delay_maxsat.SolvesExactly` problem (the manoeuvre and
global models) builds its own CP-SAT model (:mod:`atmexp.models.cpsat`).

**Model.** One integer variable a_u ∈ [0, N_d] per flight of a part, as the start time of a job on
a machine in job-shop scheduling. The forbidden intervals [p_1, q_1], …, [p_m, q_m] of one pair
(u, w) leave a_u − a_w in the allowed intervals [l_1, h_1], …, [l_n, h_n] of [−N_d, N_d] ∖ ⋃_r
[p_r, q_r]. One allowed interval is two linear bounds l_1 ≤ a_u − a_w ≤ h_1. Several are a
disjunction: one Boolean b_s per allowed interval, l_s ≤ a_u − a_w ≤ h_s enforced by b_s, and
exactly one b_s true (the intervals are disjoint); for one band inside the range this is
a_u − a_w ≤ p − 1 ∨ a_u − a_w ≥ q + 1. The same constraint written as a linear expression in a
domain with holes (``add_linear_expression_in_domain``) is not used: OR-Tools 9.15's presolve
returned a wrong OPTIMAL on it (2 instead of 1, on the five-flight part in the tests), through its
dual reductions; they are also switched off (``keep_all_feasible_solutions_in_presolve``), so that
presolve removes no feasible assignment and an OPTIMAL status rests on the search's own proof. The
objective is Σ_u c_u a_u (steps).

**Result.** Per part: ``OPTIMAL`` gives the optimum with CP-SAT's proof; ``INFEASIBLE`` makes the
instance infeasible; on the time limit, ``FEASIBLE`` gives the best assignment and CP-SAT's proven
bound ⌈best_objective_bound⌉ (the objective is integral), ``UNKNOWN`` the bound alone. The parts
are summed into the same :class:`DelaySolution` the RC2 path returns (minutes; lower bound, upper
bound and best assignment on a timeout).
"""

from __future__ import annotations

import math
import time

from atmexp.exact.delay_maxsat import DelaySolution, PartResult, SolvesExactly, solve_delays, solve_parts
from atmexp.exact.delay_parts import DelayPart, reduce_instance
from atmexp.instances.instance import Instance
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN

__all__ = [
    "EXACT_SOLVERS",
    "build_part_model",
    "exact_delays",
    "proven_bound",
    "run_cpsat",
    "solve_delays_cpsat",
    "solve_part",
]

#: The exact delay solvers: python-sat's RC2 (:func:`solve_delays`) and CP-SAT (this module).
EXACT_SOLVERS: tuple[str, ...] = ("rc2", "cpsat")


def _allowed(ivs: tuple[tuple[int, int], ...], nd: int) -> list[list[int]]:
    """[−N_d, N_d] minus the merged, sorted, disjoint intervals ``ivs``: the allowed differences."""
    out, lo = [], -nd
    for p, q in ivs:
        if p > lo:
            out.append([lo, p - 1])
        lo = max(lo, q + 1)
    if lo <= nd:
        out.append([lo, nd])
    return out


def build_part_model(part: DelayPart):
    """(CP-SAT model, a_u per flight) of one part: the module docstring."""
    from ortools.sat.python import cp_model

    model = cp_model.CpModel()
    a = [model.new_int_var(0, part.nd, f"a{u}") for u in range(len(part.flights))]
    for u, w, ivs in part.pairs:
        diff = a[u] - a[w]
        allowed = _allowed(ivs, part.nd)
        if not allowed:
            model.add_bool_or([])  # every difference forbidden: no assignment
        elif len(allowed) == 1:
            ((lo, hi),) = allowed
            model.add(diff >= lo)
            model.add(diff <= hi)
        else:
            sides = [model.new_bool_var(f"s{u}_{w}_{k}") for k in range(len(allowed))]
            for b, (lo, hi) in zip(sides, allowed):
                model.add(diff >= lo).only_enforce_if(b)
                model.add(diff <= hi).only_enforce_if(b)
            model.add_exactly_one(sides)
    costs = part.costs if part.costs is not None else (1,) * len(a)
    model.minimize(sum(c * x for c, x in zip(costs, a)))
    return model, a


def run_cpsat(model, *, time_limit_s: float | None, num_workers: int = 1, seed: int = 0):
    """(status, solver) of one CP-SAT solve of ``model``: status optimal | infeasible | feasible
    (stopped by the limit with an assignment) | unknown (stopped without one); ``num_workers``
    threads, ``random_seed`` = ``seed``, presolve keeping every feasible assignment (module
    docstring); ``time_limit_s`` None or 0: no limit."""
    from ortools.sat.python import cp_model

    solver = cp_model.CpSolver()
    solver.parameters.num_workers = num_workers
    solver.parameters.random_seed = seed
    solver.parameters.keep_all_feasible_solutions_in_presolve = True  # no dual reductions (module docstring)
    if time_limit_s:
        solver.parameters.max_time_in_seconds = max(time_limit_s, 1e-3)
    status = solver.solve(model)
    if status == cp_model.MODEL_INVALID:  # pragma: no cover - a bug in a model builder
        raise RuntimeError(f"CP-SAT: invalid model: {model.validate()}")
    names = {cp_model.OPTIMAL: "optimal", cp_model.INFEASIBLE: "infeasible", cp_model.FEASIBLE: "feasible"}
    return names.get(status, "unknown"), solver


def proven_bound(solver) -> int:
    """CP-SAT's proven lower bound on an integral, non-negative objective."""
    return max(0, math.ceil(solver.best_objective_bound - 1e-6))


def solve_part(
    part: DelayPart,
    *,
    time_limit_s: float | None,
    num_workers: int = 1,
    seed: int = 0,
    hint: list[int] | None = None,
) -> tuple[str, list[int] | None, float, float]:
    """(status, best a (steps) or None, lower bound, upper bound) of one part, bounds in steps;
    status: optimal | infeasible | timeout. ``hint``: a start assignment for CP-SAT."""
    model, a = build_part_model(part)
    if hint is not None:
        for x, v in zip(a, hint):
            model.add_hint(x, v)
    status, solver = run_cpsat(
        model,
        time_limit_s=None if time_limit_s is None else max(time_limit_s, 1e-3),
        num_workers=num_workers,
        seed=seed,
    )
    if status == "optimal":
        values = [int(solver.value(x)) for x in a]
        cost = float(part.cost(values))
        return "optimal", values, cost, cost
    if status == "infeasible":
        return "infeasible", None, math.inf, math.inf
    lower = float(proven_bound(solver))
    if status == "feasible":
        values = [int(solver.value(x)) for x in a]
        return "timeout", values, lower, float(part.cost(values))
    return "timeout", None, lower, math.inf


def solve_delays_cpsat(
    instance: Instance,
    *,
    grid: DelayGrid,
    timeout_s: float | None = None,
    delta_t: int = DELTA_T_MIN,
    num_workers: int = 1,
    seed: int = 0,
) -> DelaySolution:
    """Minimise the total (weighted) delay of ``instance`` on ``grid`` with CP-SAT, part by part
    under one deadline of ``timeout_s``; the same statuses, bounds and fields as
    :func:`~atmexp.exact.delay_maxsat.solve_delays` (``encoding="cpsat"``, ``solver="ortools-cpsat"``,
    ``num_clauses``: the number of pair constraints). ``num_workers`` and ``seed`` are CP-SAT's
    (one worker and a fixed seed make the search deterministic).

    >>> from atmexp.instances import Instance
    >>> inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    >>> sol = solve_delays_cpsat(inst, grid=DelayGrid(delay_step=3, max_delay=6))
    >>> sol.status, sol.total_delay, sorted(sol.delays.values())
    ('optimal', 9, [0, 3, 6])
    """
    if isinstance(instance, SolvesExactly):
        return instance.solve_exact(timeout_s=timeout_s, solver="cpsat", num_workers=num_workers, seed=seed)
    t0 = time.perf_counter()
    deadline = t0 + timeout_s if timeout_s else None
    parts, free = reduce_instance(instance, grid, delta_t)

    def solve(part: DelayPart, index: int) -> PartResult:
        left = None if deadline is None else deadline - time.perf_counter()
        st, values, lo, hi = solve_part(part, time_limit_s=left, num_workers=num_workers, seed=seed)
        return PartResult(st, values if st == "optimal" else None, lo, hi, values, len(part.pairs))

    return solve_parts(
        instance,
        parts,
        free,
        step=grid.delay_step,
        t0=t0,
        deadline=deadline,
        solve=solve,
        encoding="cpsat",
        solver="ortools-cpsat",
        num_clauses=sum(len(p.pairs) for p in parts),
    )


def exact_delays(
    instance: Instance,
    *,
    grid: DelayGrid,
    exact_solver: str = "rc2",
    timeout_s: float | None = None,
    num_workers: int = 1,
    seed: int = 0,
) -> DelaySolution:
    """The exact stage's delay optimum by ``exact_solver`` (one of :data:`EXACT_SOLVERS`);
    ``num_workers`` and ``seed`` are CP-SAT's."""
    if exact_solver == "rc2":
        return solve_delays(instance, grid=grid, timeout_s=timeout_s)
    if exact_solver == "cpsat":
        return solve_delays_cpsat(instance, grid=grid, timeout_s=timeout_s, num_workers=num_workers, seed=seed)
    raise ValueError(f"exact_solver={exact_solver!r} is not one of {', '.join(EXACT_SOLVERS)}")
