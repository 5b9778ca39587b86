r"""A model's own problem (:class:`~atmexp.models.general.GeneralProblem`) as a CP-SAT model: the
exact optimum by OR-Tools beside RC2's (docs/model.md §8), and the reads of ``solver=cpsat``.

Variables X_u ∈ {0, …, size_u − 1}, each as Booleans [X_u = l] with exactly one true (the value
view of :func:`~atmexp.models.general.value_wcnf`); the objective Σ_u c_u(X_u) in integer units of
:data:`~atmexp.models.general.COST_UNIT`; every nogood (a conjunction of X_u = l) a clause of its
negations. A manoeuvre model (:class:`~atmexp.models.manoeuvre.AccumulatedProblem`) adds its
accumulated delays as linear rows instead of the WCNF's unary ladders:

.. math::  A_{f,k_t} = X_{d_f} + \sum_{t' < t} m_{t'}\,x_{f,k_{t'}}, \qquad
           X_{D_k} = A_{i,k} - A_{j,k} + \mathrm{const}_k,

with X read as Σ_l l·[X = l]; a value of D_k outside its range is then no assignment, as the
WCNF's clause [¬x, ¬y] makes it. Presolve keeps every feasible assignment
(``keep_all_feasible_solutions_in_presolve``, as in :mod:`atmexp.exact.cpsat_model`), so OPTIMAL
rests on the search's own proof.
"""

from __future__ import annotations

import math
import time
from fractions import Fraction

from atmexp.exact.delay_maxsat import DelaySolution


def value_model(problem):
    """(CP-SAT model, [X_u = l] by (key, l)) of ``problem``'s variables and costs (module docstring)."""
    from ortools.sat.python import cp_model

    from atmexp.models.general import COST_UNIT

    model = cp_model.CpModel()
    b = {(v.key, l): model.new_bool_var(f"{v.key}={l}") for v in problem.variables for l in range(v.size)}
    terms = []
    for v in problem.variables:
        model.add_exactly_one([b[(v.key, l)] for l in range(v.size)])
        for l, c in enumerate(v.cost):
            units = round(Fraction(c) / COST_UNIT)
            if units:
                terms.append(int(units) * b[(v.key, l)])
    model.minimize(sum(terms) if terms else 0)
    return model, b


def index_of(problem, b, key: str):
    """X_key as a linear expression Σ_l l·[X_key = l]."""
    return sum(l * b[(key, l)] for l in range(1, problem.var[key].size))


def add_nogoods(model, b, nogoods) -> None:
    for ng in nogoods:
        model.add_bool_or([b[kv].Not() for kv in ng])


def add_accumulated_rows(problem, model, b) -> None:
    """The manoeuvre models' A_{f,k} and D_k rows (module docstring)."""
    acc = {}
    for f, path in problem.paths.items():
        cur = index_of(problem, b, problem.d_key(f))
        for k, key, m in path:
            acc[(f, k)] = cur
            cur = cur + m * b[(key, 1)]
    for row in problem.rows:
        i, j = problem.base.conflicts[row.k]
        model.add(index_of(problem, b, problem.D_key(row.k)) == acc[(i, row.k)] - acc[(j, row.k)] + row.const)


def solve_value_model(
    problem, model, b, *, t0: float, timeout_s: float | None, num_workers: int = 1, seed: int = 0
) -> DelaySolution:
    """CP-SAT on ``model`` (from :func:`value_model`), as the RC2 path's
    :class:`~atmexp.exact.DelaySolution` of variable indices: the optimum, infeasible, or on the
    time limit the best assignment and CP-SAT's bound."""
    from atmexp.exact.cpsat_model import proven_bound, run_cpsat
    from atmexp.models.general import COST_UNIT

    # 0 or None: no deadline, as on the RC2 path
    left = max(timeout_s - (time.perf_counter() - t0), 1e-3) if timeout_s else None
    status, solver = run_cpsat(model, time_limit_s=left, num_workers=num_workers, seed=seed)
    elapsed = time.perf_counter() - t0
    n = len(model.proto.constraints)

    def values():
        return {v.key: next(l for l in range(v.size) if solver.value(b[(v.key, l)])) for v in problem.variables}

    def solution(*args, **kw):
        return DelaySolution(*args, time_s=elapsed, encoding="cpsat", num_clauses=n, solver="ortools-cpsat", **kw)

    if status == "optimal":
        best = values()
        total = problem.cost(best)
        return solution("optimal", total, best, total, upper_bound=total, best_delays=best)
    if status == "infeasible":
        return solution("infeasible", None, None, math.inf)
    lower = float(proven_bound(solver) * COST_UNIT)
    if status == "feasible":
        best = values()
        return solution("timeout", None, None, lower, upper_bound=problem.cost(best), best_delays=best)
    return solution("timeout", None, None, lower)
