"""The scalable delay solver: reduction, the encodings, RC2 options, bounds and sound timeouts."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
import pytest

from atmexp.exact.delay_maxsat import solve_delays
from atmexp.exact.delay_parts import reduce_instance
from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid


def feasible_set(inst: Instance, grid: DelayGrid) -> set[tuple[int, ...]]:
    out = set()
    for d in itertools.product(grid.values, repeat=inst.num_flights):
        if inst.is_conflict_free(dict(zip(inst.flights, d))):
            out.add(d)
    return out


def test_reduction_keeps_the_feasible_set():
    # Two overlapping conflicts on one pair, one that can never become real at d_max = 6
    # (Δ_min = 40: forbidden differences far outside ±6), and a flight left free.
    inst = Instance(
        flights=(0, 1, 2, 3), conflicts=((0, 1), (0, 1), (1, 2), (2, 3)), time_limits=((0, 1), (2, 4), (40, 41), (3, 3))
    )
    grid = DelayGrid(delay_step=3, max_delay=6)
    parts, free = reduce_instance(inst, grid)
    assert [p.flights for p in parts] == [(0, 1), (2, 3)] and free == ()
    assert parts[0].pairs[0][2] == ((-2, 0),)  # [-6,1] ∪ [-8,-1] in minutes → steps [-2, 0], merged
    reduced = Instance(flights=inst.flights, conflicts=((0, 1), (0, 1), (2, 3)), time_limits=((0, 1), (2, 4), (3, 3)))
    assert feasible_set(inst, grid) == feasible_set(reduced, grid)


@pytest.mark.parametrize("seed", range(8))
def test_order_and_direct_agree_on_medium_instances(seed):
    rng = np.random.default_rng(50 + seed)
    nf = int(rng.integers(8, 16))
    inst = random_instance(
        num_flights=nf,
        num_conflicts=int(rng.integers(nf, 3 * nf)),
        time_window=15,
        max_spread=8,
        parallel_fraction=0.4,
        seed=seed,
    )
    step = int(rng.choice([1, 2, 3, 6]))
    grid = DelayGrid(delay_step=step, max_delay=18)
    a = solve_delays(inst, grid=grid, encoding="order")
    b = solve_delays(inst, grid=grid, encoding="direct")
    c = solve_delays(inst, grid=grid, encoding="order", exhaust=False, minz=False, heuristic=False, solver="m22")
    d = solve_delays(inst, grid=grid, encoding="order_side", solver="g4")
    assert a.status == b.status == c.status == d.status
    if a.status == "optimal":
        assert a.total_delay == b.total_delay == c.total_delay == d.total_delay
        for s in (a, b, c, d):
            assert inst.is_conflict_free(s.delays) and sum(s.delays.values()) == s.total_delay
            assert s.upper_bound == s.lower_bound == s.total_delay


def test_many_conflicts_on_one_pair_add_up():
    # B = [0, 4] and [-4, 0]: each alone is resolved by a 1-minute delay, together |d_0 − d_1| ≥ 5.
    inst = Instance(flights=(0, 1), conflicts=((0, 1), (0, 1)), time_limits=((-2, -2), (2, 2)))
    assert solve_delays(inst, grid=DelayGrid(delay_step=1, max_delay=18)).total_delay == 5
    assert solve_delays(inst, grid=DelayGrid(delay_step=1, max_delay=4)).status == "infeasible"
    one = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((-2, -2),))
    assert solve_delays(one, grid=DelayGrid(delay_step=1, max_delay=18)).total_delay == 1


def test_timeout_bounds_are_sound():
    inst = random_instance(num_flights=30, num_conflicts=120, time_window=12, max_spread=8, seed=3)
    grid = DelayGrid(delay_step=1, max_delay=20)
    exact = solve_delays(inst, grid=grid)
    assert exact.status in ("optimal", "infeasible")
    for t in (0.01, 0.05, 0.2):
        sol = solve_delays(inst, grid=grid, timeout_s=t)
        assert sol.time_s < t + 5.0
        if exact.status == "infeasible":
            assert sol.status in ("infeasible", "timeout") and sol.best_delays is None
            continue
        assert sol.lower_bound <= exact.total_delay <= sol.upper_bound
        if sol.status == "timeout":
            assert sol.total_delay is None and sol.delays is None
            if sol.best_delays is not None:
                assert inst.is_conflict_free(sol.best_delays)
                assert sum(sol.best_delays.values()) == sol.upper_bound


def test_heuristic_upper_bound_is_feasible():
    inst = random_instance(num_flights=25, num_conflicts=60, time_window=12, seed=11)
    sol = solve_delays(inst, grid=DelayGrid(delay_step=2, max_delay=30))
    assert sol.status == "optimal" and inst.is_conflict_free(sol.best_delays)
    assert all(v % 2 == 0 and 0 <= v <= 30 for v in sol.delays.values())


def test_unknown_solver_and_encoding_are_refused():
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
    with pytest.raises(ValueError):
        solve_delays(inst, grid=DelayGrid(delay_step=1, max_delay=3), solver="cd19")
    with pytest.raises(ValueError):
        solve_delays(inst, grid=DelayGrid(delay_step=1, max_delay=3), encoding="log")
    assert math.isinf(solve_delays(inst, grid=DelayGrid(delay_step=3, max_delay=3)).upper_bound) is False


@pytest.mark.parametrize("seed", range(6))
def test_feasibility_check_agrees_with_brute_force(seed):
    # CaDiCaL's sliced feasibility check (tiny slices, so it resumes many times) vs enumeration.
    from atmexp.exact import delay_start as dm

    rng = np.random.default_rng(300 + seed)
    nf = int(rng.integers(3, 6))
    inst = random_instance(
        num_flights=nf,
        num_conflicts=int(rng.integers(nf, 3 * nf)),
        time_window=8,
        max_spread=5,
        parallel_fraction=0.5,
        seed=seed,
    )
    grid = DelayGrid(delay_step=int(rng.choice([2, 3])), max_delay=6)
    feasible = bool(feasible_set(inst, grid))
    parts, _ = reduce_instance(inst, grid)
    old = dm.FEASIBILITY_CONFLICTS
    dm.FEASIBILITY_CONFLICTS = 1
    try:
        answers = []
        for part in parts:
            wcnf, y = dm._order_wcnf(part)
            answers.append(dm._sat_feasible(part, wcnf, y, "g3", None))
    finally:
        dm.FEASIBILITY_CONFLICTS = old
    assert all(a is not None for a in answers)
    assert (all(a is not False for a in answers)) == feasible
    for part, a in zip(parts, answers):
        if a is not False:
            assert all(not (p <= a[u] - a[w] <= q) for u, w, ivs in part.pairs for p, q in ivs)


@pytest.mark.parametrize("seed", range(6))
def test_lns_keeps_feasibility_and_never_worsens(seed):
    from atmexp.exact import delay_start as dm
    from atmexp.exact.delay_lns import improve, is_feasible

    inst = random_instance(
        num_flights=16, num_conflicts=45, time_window=12, max_spread=8, parallel_fraction=0.4, seed=400 + seed
    )
    grid = DelayGrid(delay_step=1, max_delay=12)
    exact = solve_delays(inst, grid=grid)
    total = 0
    for part in reduce_instance(inst, grid)[0]:
        nbr = part.neighbours()
        wcnf, y = dm._order_wcnf(part)
        start = dm._sat_feasible(part, wcnf, y, "g3", None)
        if start is False:
            assert exact.status == "infeasible"
            return
        better = improve(
            part.nd, nbr, start, deadline=time.perf_counter() + 1.0, size=4, max_size=8, max_stall=5, seed=seed
        )
        assert is_feasible(part.nd, nbr, better) and sum(better) <= sum(start)
        total += sum(better)
    assert exact.status == "optimal" and total >= exact.total_delay


@pytest.mark.parametrize("seed", range(4))
def test_lns_phase_keeps_the_optimum(seed, monkeypatch):
    # Force the probe → LNS → resumed-RC2 path on every part; the optimum must not change.
    from atmexp.exact import delay_maxsat as dm

    monkeypatch.setattr(dm, "RC2_PROBE_S", 0.0)
    monkeypatch.setattr(dm, "LNS_MAX_S", 0.3)
    rng = np.random.default_rng(500 + seed)
    nf = int(rng.integers(10, 18))
    inst = random_instance(
        num_flights=nf,
        num_conflicts=int(rng.integers(nf, 3 * nf)),
        time_window=15,
        max_spread=8,
        parallel_fraction=0.4,
        seed=seed,
    )
    grid = DelayGrid(delay_step=int(rng.choice([1, 2, 3])), max_delay=18)
    a = solve_delays(inst, grid=grid, encoding="order")
    b = solve_delays(inst, grid=grid, encoding="direct", heuristic=False)
    assert a.status == b.status
    if a.status == "optimal":
        assert a.total_delay == b.total_delay and inst.is_conflict_free(a.delays)
