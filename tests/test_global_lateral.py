"""global_lateral on random days the rest of atmexp never sees: the exact optimum against a brute
force that re-runs conflict detection on every shaped, delayed schedule; the QUBO's minimum; the
relation to departure delays."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import numpy as np
import pytest
from test_conflicts import random_day

from atmexp.conflicts.cluster import cluster_conflicts
from atmexp.conflicts.detect import detect_raw_conflicts
from atmexp.exact.delay_maxsat import solve_delays
from atmexp.exact.qubo_maxsat import qubo_minimum
from atmexp.instances.graph import components
from atmexp.models.global_lateral import GlobalLateral, GlobalLateralConfig
from atmexp.models.lateral_conflicts import check_conflict_free
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo

GRID = DelayGrid(delay_step=9, max_delay=18)
THETAS = [-60.0, 0.0, 60.0]


@pytest.fixture(scope="module")
def days(tmp_path_factory):
    """(dataset config, trajectories, small non-trivial components) for six random days."""
    from atmexp.data.trajdata import read_trajdata, write_trajdata

    out = []
    for seed in (21, 22, 23, 24, 25, 26):
        path = tmp_path_factory.mktemp(f"day{seed}") / "day.trajdata.gz"
        write_trajdata(random_day(seed, d_max=GRID.max_delay), path)
        traj, _ = read_trajdata(path)
        conflicts = cluster_conflicts(detect_raw_conflicts(traj, max_delay=GRID.max_delay), rule="study")
        comps = [c.instance for c in components(conflicts, num_flights=traj.num_flights) if not c.trivial]
        out.append((SimpleNamespace(path=str(path), on_error="raise"), traj, comps))
    return out


def build(inst, dataset, thetas=THETAS):
    return GlobalLateral().build(inst, GRID, GlobalLateralConfig(thetas_nm=list(thetas)), dataset=dataset)


def brute_force(inst, traj, problem, thetas=THETAS):
    """Every (d, θ) schedule, judged by conflict detection on the shaped, delayed trajectories."""
    tau = {f: [v.cost for v in problem.variables if v.key == f"t{f}"][0] for f in inst.flights}
    best = math.inf
    choices = list(itertools.product(range(GRID.num_steps + 1), range(len(thetas))))
    for combo in itertools.product(choices, repeat=inst.num_flights):
        cost = sum(GRID.delay_step * a + tau[f][p] for f, (a, p) in zip(inst.flights, combo))
        if cost >= best:
            continue
        delays = {f: GRID.delay_step * a for f, (a, _) in zip(inst.flights, combo)}
        shapes = {f: thetas[p] for f, (_, p) in zip(inst.flights, combo)}
        if not check_conflict_free(traj, delays, shapes, inst.flights):
            best = cost
    return best


def test_exact_equals_brute_force_by_redetection(days):
    checked = 0
    for dataset, traj, comps in days:
        for inst in [c for c in comps if c.num_flights <= 3][:3]:
            problem = build(inst, dataset)
            sol = problem.solve_exact()
            expected = brute_force(inst, traj, problem)
            got = sol.total_delay if sol.status == "optimal" else math.inf
            assert got == pytest.approx(expected, abs=1e-9), inst
            by_cpsat = problem.solve_exact(solver="cpsat")  # atmexp/models/cpsat.py: its nogoods as clauses
            assert by_cpsat.solver == "ortools-cpsat"
            assert (by_cpsat.total_delay if by_cpsat.status == "optimal" else math.inf) == pytest.approx(expected), inst
            if sol.status == "optimal":
                res = GlobalLateral().resolution(problem, sol.delays)
                assert (
                    GlobalLateral().check_resolution(
                        inst, GRID, res, GlobalLateralConfig(thetas_nm=THETAS), problem=problem
                    )
                    == []
                )
            checked += 1
    assert checked >= 5


def test_never_worse_than_departure_delays(days):
    """θ = 0 is in the set, so every departure-delay schedule is a global one of the same cost."""
    seen = 0
    for dataset, _, comps in days:
        for inst in [c for c in comps if c.num_flights <= 6]:
            dep = solve_delays(inst, grid=GRID)
            sol = build(inst, dataset).solve_exact()
            d = dep.total_delay if dep.status == "optimal" else math.inf
            g = sol.total_delay if sol.status == "optimal" else math.inf
            assert g <= d + 1e-9, inst
            seen += 1
            # With θ = 0 alone the model is the departure-delay model.
            only = build(inst, dataset, thetas=[0.0]).solve_exact()
            assert (only.total_delay if only.status == "optimal" else math.inf) == d
    assert seen >= 10


def test_qubo_minimum_decodes_to_the_optimum(days):
    dataset, traj, comps = days[0]
    inst = next(c for c in comps if c.num_flights == 2)
    problem = build(inst, dataset)
    sol = problem.solve_exact()
    assert sol.status == "optimal"
    e_star = sol.total_delay / GRID.max_delay
    for name in ("one_hot", "binary"):
        from atmexp.qubo.encodings import ENCODINGS

        q = build_qubo(
            problem,
            grid=GRID,
            weights=PenaltyWeights(encoding=e_star + 0.1, conflict=e_star + 0.1),
            encoding=ENCODINGS.get(name)(),
        )
        assert q.certifies(e_star)
        # The optimum's energy is E*, and the QUBO minimum equals it and decodes to a feasible optimum.
        assert q.bqm.energy(q.assignment(sol.delays)) == pytest.approx(e_star, abs=1e-9)
        m = qubo_minimum(q.bqm, timeout_s=120)
        assert m.status == "optimal" and m.energy == pytest.approx(e_star, abs=1e-9)
        decoded = q.decode(np.array([[m.sample[v] for v in q.variables]]))
        assert decoded.feasible[0] and decoded.total_delay[0] == pytest.approx(sol.total_delay)
    # Pair bits are the ancillas; the flights' bits are N_f (N_d + 1 + N_θ) in one-hot.
    q = build_qubo(problem, grid=GRID, weights=PenaltyWeights())
    assert q.num_logical_qubits - q.num_ancillas == inst.num_flights * (GRID.num_steps + 1 + len(THETAS))
