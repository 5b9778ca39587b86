"""CP-SAT's exact delay optimum (atmexp.exact.cpsat_model) against brute force and RC2, for the
study's model and the interstitial-delay model, and the exact stage's choice between them."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from atmexp.cache import DiskCache
from atmexp.exact import solve_delays
from atmexp.exact.cpsat_model import _allowed, exact_delays, solve_delays_cpsat, solve_part
from atmexp.exact.delay_parts import DelayPart
from atmexp.instances.generator import random_instance
from atmexp.models.interstitial_delay import InterstitialConfig, InterstitialDelay
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.tasks.pipeline import ExactTaskConfig
from atmexp.tasks.stages import make_reference


def brute_force(problem, grid: DelayGrid):
    """min Σ c_u X_u over X ∈ grid^n with X_i − X_j ∉ [lo, hi] per constraint, by enumeration
    (None: infeasible)."""
    best = None
    bands = list(zip(problem.conflicts, problem.forbidden_differences()))
    for xs in itertools.product(grid.values, repeat=len(problem.flights)):
        x = dict(zip(problem.flights, xs))
        if all(not (lo <= x[i] - x[j] <= hi) for (i, j), (lo, hi) in bands):
            total = sum(c * x[f] for f, c in zip(problem.flights, problem.cost_weights))
            best = total if best is None else min(best, total)
    return best


def _instance(seed: int):
    rng = np.random.default_rng(3100 + seed)
    nf = int(rng.integers(3, 6))
    inst = random_instance(
        num_flights=nf,
        num_conflicts=int(rng.integers(nf - 1, 2 * nf)),
        time_window=10,
        max_spread=6,
        parallel_fraction=0.5,
        seed=3100 + seed,
    )
    step = int(rng.choice([1, 2, 3]))
    return inst, DelayGrid(delay_step=step, max_delay=6)


def _check(problem, grid, expected):
    cp = solve_delays_cpsat(problem, grid=grid)
    rc2 = solve_delays(problem, grid=grid)
    if expected is None:
        assert cp.status == rc2.status == "infeasible"
        assert cp.lower_bound == math.inf and cp.delays is None
        return
    assert cp.status == rc2.status == "optimal"
    assert cp.total_delay == rc2.total_delay == expected
    assert cp.lower_bound == cp.upper_bound == expected and cp.best_delays == cp.delays
    assert problem.is_conflict_free(cp.delays)
    assert all(d in grid.values for d in cp.delays.values())
    assert cp.num_parts == rc2.num_parts


@pytest.mark.parametrize("seed", range(10))
def test_cpsat_equals_rc2_and_brute_force_departure_delay(seed):
    inst, grid = _instance(seed)
    _check(inst, grid, brute_force(inst, grid))


@pytest.mark.parametrize(
    ("seed", "max_interstitial", "expected"),
    # (212, 3): interstitial delays beat departure delays (3 < 6); (218, 3): only they are feasible.
    [(212, 3, 3), (213, 6, 3), (218, 0, None), (218, 3, 9), (205, 0, 9)],
)
def test_cpsat_equals_rc2_and_brute_force_interstitial(seed, max_interstitial, expected):
    inst = random_instance(
        num_flights=3, num_conflicts=3, time_window=8, max_spread=4, parallel_fraction=0.5, seed=seed
    )
    grid = DelayGrid(delay_step=3, max_delay=6)
    problem = InterstitialDelay().build(inst, grid, InterstitialConfig(max_interstitial=max_interstitial))
    assert 0 in problem.cost_weights  # the model's weights reach both solvers
    assert brute_force(problem, grid) == expected
    _check(problem, grid, expected)


def test_allowed_is_the_complement_of_the_intervals():
    nd = 4
    for ivs in [((-1, 1),), ((-4, -2), (0, 1)), ((-4, 4),), ((2, 4),)]:
        got = {v for lo, hi in _allowed(ivs, nd) for v in range(lo, hi + 1)}
        assert got == {v for v in range(-nd, nd + 1) if not any(p <= v <= q for p, q in ivs)}


def test_part_whose_holed_domain_form_misled_cp_sat():
    """The five-flight part of the synthetic day (d_max = 18, Δ_d = 9) that CP-SAT's presolve
    solved wrongly in the holed-domain form: a = (1, 0, 0, 0, 0) is feasible, so D* = 1 step."""
    pairs = ((0, 4, ((-1, 0),)), (1, 2, ((1, 2),)), (1, 3, ((2, 2),)), (2, 3, ((1, 1),)), (3, 4, ((2, 2),)))
    part = DelayPart((610, 645, 676, 684, 754), pairs, 2)
    feasible = [
        a
        for a in itertools.product(range(3), repeat=5)
        if all(not any(p <= a[u] - a[w] <= q for p, q in ivs) for u, w, ivs in pairs)
    ]
    assert min(map(sum, feasible)) == 1
    status, values, lower, upper = solve_part(part, time_limit_s=None)
    assert (status, lower, upper) == ("optimal", 1.0, 1.0) and tuple(values) in feasible


def test_timeout_bounds_enclose_the_optimum():
    """Under a limit too short to finish, lower ≤ D* ≤ upper with a feasible best assignment."""
    inst = random_instance(num_flights=120, num_conflicts=320, time_window=40, max_spread=8, seed=5)
    grid = DelayGrid(delay_step=1, max_delay=18)
    opt = solve_delays_cpsat(inst, grid=grid)
    assert opt.status == "optimal" and opt.total_delay == solve_delays(inst, grid=grid).total_delay
    cut = solve_delays_cpsat(inst, grid=grid, timeout_s=0.1)
    assert cut.lower_bound <= opt.total_delay <= cut.upper_bound
    if cut.best_delays is not None:
        assert inst.is_conflict_free(cut.best_delays)
        assert sum(cut.best_delays.values()) == cut.upper_bound


def test_exact_stage_choice(tmp_path):
    inst, grid = _instance(1)
    qubo = build_qubo(inst, grid=grid, weights=PenaltyWeights())
    base = dict(exact_timeout_s=60.0, qubo_exact_max_variables=0)
    rc2 = make_reference(qubo, ExactTaskConfig(**base), DiskCache(str(tmp_path)))
    cp = make_reference(
        qubo, ExactTaskConfig(**base, exact_solver="cpsat", cpsat_num_workers=1, cpsat_seed=3), DiskCache(str(tmp_path))
    )
    assert cp.solution.solver == "ortools-cpsat" and rc2.solution.solver == "pysat-rc2"
    assert cp.total_delay == rc2.total_delay == brute_force(inst, grid)
    assert cp.energy == rc2.energy
    with pytest.raises(ValueError, match="exact_solver"):
        exact_delays(inst, grid=grid, exact_solver="gurobi")


def test_exact_solver_is_a_checked_task_key(compose_cfg):
    from atmexp.config import validate
    from atmexp.errors import UserError

    cfg = compose_cfg(["task.exact_solver=cpsat", "task.cpsat_num_workers=2"])
    validate(cfg)
    assert (cfg.task.exact_solver, cfg.task.cpsat_num_workers, cfg.task.cpsat_seed) == ("cpsat", 2, 0)
    with pytest.raises(UserError) as info:
        validate(compose_cfg(["task.exact_solver=gurobi"]))
    assert str(info.value) == "task.exact_solver='gurobi' is not allowed; allowed values: rc2, cpsat"
