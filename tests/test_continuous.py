"""tdc_min and d0_max against brute force with a bound that is safe by an independent argument."""

from __future__ import annotations

import numpy as np
import pytest

from atmexp.exact.continuous import d0_max, unbounded_feasible, unbounded_optimum
from atmexp.exact.delay_maxsat import solve_delays
from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid


def staircase_bound(inst: Instance) -> int:
    """Total of d_u = u·K (u = rank of the flight), feasible when K exceeds every |B_k| bound."""
    k = 1 + max(max(abs(lo), abs(hi)) for lo, hi in inst.forbidden_differences())
    n = inst.num_flights
    d = {f: u * k for u, f in enumerate(inst.flights)}
    assert inst.is_conflict_free(d)
    return k * n * (n - 1) // 2


def brute_force(inst: Instance, horizon: int, cap: int | None = None) -> int | None:
    """min Σ d over d_i ∈ [0, horizon]; None if infeasible (or above ``cap``)."""
    return grid_brute_force(inst, range(horizon + 1), cap)


def grid_brute_force(inst: Instance, values, cap: int | None = None) -> int | None:
    """min Σ d over d_i ∈ ``values`` (ascending), branch and bound on the partial sum; None if
    infeasible (or above ``cap``)."""
    nbr = {f: [] for f in inst.flights}
    for (i, j), (lo, hi) in zip(inst.conflicts, inst.forbidden_differences()):
        nbr[j].append((i, lo, hi))  # i < j is placed first: d_i − d_j ∉ [lo, hi]
    order = sorted(inst.flights)
    best = [cap + 1 if cap is not None else None]

    def dfs(k: int, d: dict, total: int) -> None:
        if best[0] is not None and total >= best[0]:
            return
        if k == len(order):
            best[0] = total
            return
        f = order[k]
        for v in values:
            if best[0] is not None and total + v >= best[0]:
                break
            if all(not (lo <= d[i] - v <= hi) for i, lo, hi in nbr[f]):
                d[f] = v
                dfs(k + 1, d, total + v)
                del d[f]

    dfs(0, {}, 0)
    return best[0] if cap is None or (best[0] is not None and best[0] <= cap) else None


def tiny(seed: int) -> Instance:
    rng = np.random.default_rng(seed)
    nf = int(rng.integers(2, 5))
    return random_instance(
        num_flights=nf,
        num_conflicts=int(rng.integers(nf - 1, 2 * nf)),
        time_window=6,
        max_spread=4,
        parallel_fraction=0.5,
        seed=seed,
    )


@pytest.mark.parametrize("seed", range(10))
def test_tdc_min_equals_brute_force(seed):
    inst = tiny(seed)
    u = staircase_bound(inst)
    # every d_i ≤ D_∞ ≤ u, so the horizon u is safe for brute force
    expected = brute_force(inst, u, cap=u)
    got = unbounded_optimum(inst)
    assert got.status == "optimal" and got.total_delay == expected
    assert got.lower_bound == got.upper_bound == expected
    assert inst.is_conflict_free(got.delays) and sum(got.delays.values()) == expected


@pytest.mark.parametrize("seed", range(6))
def test_d0_max_is_the_smallest_horizon_reaching_tdc_min(seed):
    inst = tiny(100 + seed)
    res = d0_max(inst)
    assert res.status == "optimal"
    target = brute_force(inst, staircase_bound(inst))
    assert res.total_delay == target
    h = res.d0_max
    assert brute_force(inst, h) == target
    if h > 0:
        below = brute_force(inst, h - 1)
        assert below is None or below > target


def test_greedy_unbounded_assignment_is_feasible_and_first_horizon_does_not_matter():
    inst = random_instance(num_flights=12, num_conflicts=30, time_window=10, seed=5)
    d = unbounded_feasible(inst)
    assert inst.is_conflict_free(d) and min(d.values()) >= 0
    a = unbounded_optimum(inst, first_horizon=3)
    b = unbounded_optimum(inst, first_horizon=40)
    assert a.total_delay == b.total_delay
    # and the Δ_d = 1 optimum at a horizon at least that large agrees
    wide = solve_delays(inst, grid=DelayGrid(delay_step=1, max_delay=max(1, a.total_delay)))
    assert wide.total_delay == a.total_delay


def test_trivial_instance():
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((10, 10),))
    assert unbounded_optimum(inst).total_delay == 0 and d0_max(inst).d0_max == 0
