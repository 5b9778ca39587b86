"""RC2's optimum against brute force in every encoding, and certification."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from atmexp.exact import solve_delays
from atmexp.exact.delay_maxsat import ENCODINGS
from atmexp.exact.reference import reference_from_delays
from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo


def brute_force_delays(inst: Instance, grid: DelayGrid):
    """(optimal total delay, number of optimal assignments) by enumeration; None if infeasible."""
    best, count = None, 0
    for d in itertools.product(grid.values, repeat=inst.num_flights):
        delays = dict(zip(inst.flights, d))
        ok = all(
            not (lo <= delays[i] - delays[j] <= hi)
            for (i, j), (lo, hi) in zip(inst.conflicts, inst.forbidden_differences())
        )
        if ok:
            total = sum(d)
            if best is None or total < best:
                best, count = total, 1
            elif total == best:
                count += 1
    return best


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("seed", range(12))
def test_rc2_equals_brute_force(seed, encoding):
    rng = np.random.default_rng(1000 + seed)
    nf = int(rng.integers(3, 6))
    inst = random_instance(
        num_flights=nf,
        num_conflicts=int(rng.integers(nf - 1, 2 * nf)),
        time_window=10,
        max_spread=6,
        parallel_fraction=0.5,
        seed=seed,
    )
    step = int(rng.choice([1, 2, 3, 6]))
    grid = DelayGrid(delay_step=step, max_delay=6 if step < 6 else 12)
    expected = brute_force_delays(inst, grid)
    sol = solve_delays(inst, grid=grid, encoding=encoding)
    if expected is None:
        assert sol.status == "infeasible"
    else:
        assert sol.status == "optimal" and sol.total_delay == expected
        assert inst.is_conflict_free(sol.delays)
        assert all(d in grid.values for d in sol.delays.values())


def test_infeasible_grid_is_reported():
    # three mutually conflicting flights at Δ = 0 need three distinct delays; {0, 18} has two
    inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    for enc in ENCODINGS:
        assert solve_delays(inst, grid=DelayGrid(delay_step=18, max_delay=18), encoding=enc).status == "infeasible"
    assert solve_delays(inst, grid=DelayGrid(delay_step=3, max_delay=6)).total_delay == 9


def qubo_minimum(qubo):
    bits = np.array(list(itertools.product([0, 1], repeat=qubo.bqm.num_variables)), dtype=np.int8)
    return qubo.bqm.energies((bits, list(qubo.variables))).min()


@pytest.mark.parametrize("seed", range(4))
def test_certified_reference_is_the_qubo_minimum(seed):
    inst = random_instance(num_flights=3, num_conflicts=3, time_window=4, max_spread=3, seed=seed)
    grid = DelayGrid(delay_step=3, max_delay=9)
    q = build_qubo(inst, grid=grid, weights=PenaltyWeights())
    ref = reference_from_delays(q, solve_delays(inst, grid=grid))
    assert ref.certified
    assert ref.energy == pytest.approx(qubo_minimum(q), abs=1e-9)


def test_too_small_penalties_are_not_certified():
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
    grid = DelayGrid(delay_step=3, max_delay=6)
    q = build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=0.2, conflict=0.2, delay_scale="minutes"))
    ref = reference_from_delays(q, solve_delays(inst, grid=grid))
    assert ref.total_delay == 3 and not ref.certified
    # and indeed the true minimum breaks a constraint: below the reference energy 3
    assert qubo_minimum(q) < ref.energy


def test_timeout_returns_bound_not_optimum():
    inst = random_instance(num_flights=60, num_conflicts=600, time_window=15, max_spread=10, seed=7)
    sol = solve_delays(inst, grid=DelayGrid(delay_step=1, max_delay=60), timeout_s=0.05)
    assert sol.status in ("timeout", "optimal")
    if sol.status == "timeout":
        assert sol.total_delay is None and sol.lower_bound >= 0
