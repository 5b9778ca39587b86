"""The manoeuvre models (flexible and exclusive avoidance) against brute force from their definitions."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from atmexp.data.trajdata import write_trajdata
from atmexp.data.trajectories import Trajectories
from atmexp.exact.delay_maxsat import solve_delays
from atmexp.exact.qubo_maxsat import qubo_minimum
from atmexp.instances.generator import random_instance
from atmexp.instances.instance import Instance
from atmexp.models import MODELS
from atmexp.models.exclusive_avoidance import exclusive_problem
from atmexp.models.flexible_avoidance import flexible_problem
from atmexp.models.manoeuvre import (
    ManoeuvreDelays,
    extra_path_nm,
    manoeuvre_delays,
    manoeuvre_minutes,
    round_up_to_step,
    trajectory_speeds,
)
from atmexp.models.problem import Resolution
from atmexp.qubo.encodings import ENCODINGS
from atmexp.qubo.grid import DelayGrid
from atmexp.qubo.model import PenaltyWeights

GRID = DelayGrid(delay_step=3, max_delay=6)
DT = 3


def instance(seed: int, nf: int | None = None, nc: int | None = None) -> Instance:
    """A small random instance with random (possibly tied) first minutes of each conflict."""
    rng = np.random.default_rng(seed)
    nf = nf or int(rng.integers(2, 5))
    nc = nc or int(rng.integers(nf - 1, min(nf + 1, 4) + 1))
    inst = random_instance(num_flights=nf, num_conflicts=nc, time_window=6, max_spread=4, seed=seed)
    times = tuple((int(rng.integers(0, 20)), int(rng.integers(0, 20))) for _ in range(nc))
    return replace(inst, conflict_times=times)


def random_delays(inst: Instance, seed: int) -> ManoeuvreDelays:
    rng = np.random.default_rng(seed + 1000)
    return ManoeuvreDelays({(f, k): int(rng.choice([3, 6])) for k, pair in enumerate(inst.conflicts) for f in pair})


# ------------------------------------------------------------------ brute force from the definitions


def path(inst: Instance, f: int) -> list[int]:
    ks = [k for k, pair in enumerate(inst.conflicts) if f in pair]
    return sorted(ks, key=lambda k: (inst.conflict_times[k][inst.conflicts[k].index(f)], k))


def propagate(inst: Instance, dep: dict, moved: dict, dl: ManoeuvreDelays) -> tuple[dict, dict]:
    at, arrival = {}, {}
    for f in inst.flights:
        acc = dep[f]
        for k in path(inst, f):
            at[(f, k)] = acc
            acc += dl[(f, k)] * moved[(f, k)]
        arrival[f] = acc
    return at, arrival


def real(inst: Instance, at: dict) -> list[bool]:
    return [
        lo <= at[(i, k)] - at[(j, k)] <= hi
        for k, ((i, j), (lo, hi)) in enumerate(zip(inst.conflicts, inst.forbidden_differences(DT)))
    ]


def brute_flexible(inst, dl, both=False):
    best = None
    keys = [(f, k) for k, pair in enumerate(inst.conflicts) for f in pair]
    for d in itertools.product(GRID.values, repeat=inst.num_flights):
        dep = dict(zip(inst.flights, d))
        for a in itertools.product((0, 1), repeat=len(keys)):
            moved = dict(zip(keys, a))
            cost = sum(d) + sum(dl[fk] * m for fk, m in moved.items())
            if best is not None and cost >= best[0]:
                continue
            at, _ = propagate(inst, dep, moved, dl)
            ok = True
            for k, ((i, j), r) in enumerate(zip(inst.conflicts, real(inst, at))):
                n = moved[(i, k)] + moved[(j, k)]
                if (n == 2 and not both) or (r and n == 0):
                    ok = False
            if ok:
                best = (cost, dep, moved)
    return best


def brute_exclusive(inst, dl):
    """Enumerates d, the designations a_k and which conflicts are real (r_k), keeping the (d, a, r)
    whose propagated delays make exactly the conflicts r real."""
    best, nc = None, inst.num_conflicts
    for d in itertools.product(GRID.values, repeat=inst.num_flights):
        dep = dict(zip(inst.flights, d))
        for a in itertools.product((0, 1), repeat=nc):
            for r in itertools.product((0, 1), repeat=nc):
                moved = {}
                for k, (i, j) in enumerate(inst.conflicts):
                    moved[(i, k)], moved[(j, k)] = r[k] * a[k], r[k] * (1 - a[k])
                cost = sum(d) + sum(dl[fk] * m for fk, m in moved.items())
                if best is not None and cost >= best[0]:
                    continue
                at, _ = propagate(inst, dep, moved, dl)
                if list(map(int, real(inst, at))) == list(r):
                    best = (cost, dep, moved)
    return best


def build(kind: str, inst: Instance, dl: ManoeuvreDelays, grid: DelayGrid = GRID):
    if kind == "exclusive":
        return exclusive_problem(inst, grid, dl)
    return flexible_problem(inst, grid, dl, both_may_move=kind == "both")


def brute(kind, inst, dl):
    return brute_exclusive(inst, dl) if kind == "exclusive" else brute_flexible(inst, dl, both=kind == "both")


def check(kind: str, inst: Instance, res: Resolution, problem=None) -> list[str]:
    name = "exclusive_avoidance" if kind == "exclusive" else "flexible_avoidance"
    model = MODELS.get(name)()
    cfg = model.Config()
    if kind == "both":
        cfg.both_may_move = True
    return model.check_resolution(inst, GRID, res, cfg, delta_t=DT, problem=problem)


KINDS = ("flexible", "both", "exclusive")


# ------------------------------------------------------------------ tests


def test_manoeuvre_geometry():
    # Legs of w / sin β replacing 2 w / tan β of track.
    for w, beta in ((30.0, 30.0), (10.0, 60.0), (30.0, 90.0), (5.0, 10.0)):
        b = math.radians(beta)
        assert extra_path_nm(w, beta) == pytest.approx(2 * (w / math.sin(b) - w / math.tan(b)))
    assert extra_path_nm(30.0, 90.0) == pytest.approx(60.0)
    assert extra_path_nm(30.0, 30.0) == pytest.approx(16.0769515)
    assert manoeuvre_minutes(16.0769515, 480.0) == pytest.approx(2.00961894)
    assert [round_up_to_step(t, 3) for t in (0.1, 2.0096, 3.0, 3.0000000001, 3.1, 6.0)] == [3, 3, 3, 3, 6, 6]
    assert round_up_to_step(2.0096, 6) == 6 and round_up_to_step(6.5, 6) == 12
    inst = instance(3)
    model = MODELS.get("flexible_avoidance")()
    for kt, step, want in ((480.0, 3, 3), (240.0, 3, 6), (480.0, 6, 6), (160.0, 3, 9)):
        dl = manoeuvre_delays(inst, DelayGrid(step, 12), model.Config(speed_kt=kt))
        assert set(dl.delays.values()) == {want} and dl.source == f"constant_{kt:g}kt"
        assert len(dl.delays) == 2 * inst.num_conflicts


def test_speed_from_trajectories(tmp_path):
    # Flight 0 along the equator at 0.1° of longitude per minute, flight 1 at 0.2°: great-circle
    # 2πR·0.1/360 km per minute = 360.2 kt and twice that.
    n = 40
    traj = Trajectories(
        flight=np.repeat([0, 1], n),
        minute=np.tile(np.arange(100, 100 + n), 2),
        latitude=np.zeros(2 * n),
        longitude=np.concatenate([0.1 * np.arange(n), 0.2 * np.arange(n)]),
        altitude=np.full(2 * n, 35000.0),
        names=("A", "B"),
    )
    path_ = write_trajdata(traj, tmp_path / "day.trajdata")
    inst = Instance(
        flights=(0, 1),
        conflicts=((0, 1),),
        time_limits=((0, 0),),
        conflict_times=((110, 120),),
        source=f"{path_} d_max=6 component 0",
    )
    v0 = 2 * math.pi * 6371.21 * 0.1 / 360 * 60 / 1.852
    speeds = trajectory_speeds(traj, inst)
    assert speeds[(0, 0)] == pytest.approx(v0, rel=1e-6) and speeds[(1, 0)] == pytest.approx(2 * v0, rel=1e-6)
    cfg = MODELS.get("exclusive_avoidance")().Config()
    dataset = SimpleNamespace(path=str(path_), on_error="raise")
    dl = manoeuvre_delays(inst, GRID, cfg, dataset=dataset)
    # 16.08 NM: 2.68 min at 360 kt (rounded up to 3), 1.34 min at 720 kt (3).
    assert dl.source == "trajectories" and dl.speeds[(0, 0)] == pytest.approx(v0, rel=1e-4)
    assert dl.delays == {(0, 0): 3, (1, 0): 3}
    dl6 = manoeuvre_delays(inst, DelayGrid(1, 6), cfg, dataset=dataset)
    assert dl6.delays == {(0, 0): 3, (1, 0): 2}
    # A random instance (or speed=constant) uses the configured speed.
    assert manoeuvre_delays(replace(inst, source="random"), GRID, cfg, dataset=dataset).source == "constant_480kt"
    assert manoeuvre_delays(inst, GRID, replace(cfg, speed="constant"), dataset=dataset).source == "constant_480kt"


@pytest.mark.parametrize("solver", ["rc2", "cpsat"])
@pytest.mark.parametrize("kind", KINDS)
def test_exact_equals_brute_force(kind, solver):
    """RC2's WCNF and CP-SAT's model (atmexp/models/cpsat.py: the accumulated delays as linear rows,
    not RC2's ladders) both find the brute-force optimum, or infeasibility."""
    solved = 0
    for seed in range(40):
        inst = instance(seed)
        dl = random_delays(inst, seed)
        problem = build(kind, inst, dl)
        sol = problem.solve_exact(solver=solver, seed=seed)
        assert sol.solver == ("ortools-cpsat" if solver == "cpsat" else "pysat-rc2")
        want = brute(kind, inst, dl)
        if want is None:
            assert sol.status == "infeasible", (seed, sol)
            continue
        solved += 1
        assert sol.status == "optimal" and sol.total_delay == pytest.approx(want[0]), (seed, sol.total_delay, want)
        assert problem.is_feasible(sol.delays)
        res = problem.resolution(sol.delays)
        assert res.total_delay == pytest.approx(want[0]) and check(kind, inst, res, problem) == []
        # The brute force's optimum, written as a resolution without the problem, passes the check.
        at, arrival = propagate(inst, want[1], want[2], dl)
        mine = Resolution(
            departure=want[1],
            at_conflict=at,
            arrival_delay=arrival,
            manoeuvres=sum(want[2].values()),
            total_delay=float(want[0]),
        )
        assert check(kind, inst, mine, problem) == []
    assert solved >= 30


def test_relations_between_models():
    strict = {"flexible<departure": 0, "exclusive<departure": 0, "flexible<exclusive": 0}
    for seed in range(30):
        rng = np.random.default_rng(seed)
        nf = int(rng.integers(3, 7))
        inst = random_instance(
            num_flights=nf, num_conflicts=int(rng.integers(nf - 1, nf + 3)), time_window=6, seed=100 + seed
        )
        inst = replace(
            inst, conflict_times=tuple((int(rng.integers(0, 30)), int(rng.integers(0, 30))) for _ in inst.conflicts)
        )
        dl = ManoeuvreDelays.constant(inst, 3)
        dep = solve_delays(inst, grid=GRID)
        flex = flexible_problem(inst, GRID, dl).solve_exact()
        excl = exclusive_problem(inst, GRID, dl).solve_exact()
        if dep.status == "optimal":
            assert flex.status == excl.status == "optimal"
            assert flex.total_delay <= dep.total_delay and excl.total_delay <= dep.total_delay
            strict["flexible<departure"] += flex.total_delay < dep.total_delay
            strict["exclusive<departure"] += excl.total_delay < dep.total_delay
        if excl.status == "optimal":
            assert flex.status == "optimal" and flex.total_delay <= excl.total_delay
            strict["flexible<exclusive"] += flex.total_delay < excl.total_delay
    # The relations are not all ties: manoeuvres pay off, and flexibility over exclusive too.
    assert strict["flexible<departure"] > 0 and strict["exclusive<departure"] > 0, strict


TINY = [
    Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),), conflict_times=((0, 0),)),
    Instance(
        flights=(0, 1), conflicts=((0, 1), (0, 1)), time_limits=((-1, 0), (3, 4)), conflict_times=((0, 5), (9, 2))
    ),
    Instance(
        flights=(0, 1, 2), conflicts=((0, 1), (1, 2)), time_limits=((0, 0), (2, 2)), conflict_times=((0, 0), (5, 1))
    ),
]


def all_values(problem):
    keys = [v.key for v in problem.variables]
    for combo in itertools.product(*(range(v.size) for v in problem.variables)):
        yield dict(zip(keys, combo))


TRIANGLE = Instance(
    flights=(0, 1, 2),
    conflicts=((0, 1), (0, 2), (1, 2)),
    time_limits=((0, 0),) * 3,
    conflict_times=((0, 0), (4, 0), (6, 6)),
)
#: (instance, grid) small enough for the exact QUBO minimum (≤ 20-odd bits).
QMIN = [(TINY[0], GRID), (TINY[1], DelayGrid(3, 3)), (TINY[2], DelayGrid(3, 3))]


def mixed_delays(inst: Instance) -> ManoeuvreDelays:
    return ManoeuvreDelays({(f, k): 3 + 3 * ((f + k) % 2) for k, pair in enumerate(inst.conflicts) for f in pair})


def weights_above(total: float, grid: DelayGrid) -> tuple[float, PenaltyWeights]:
    e_star = total / grid.max_delay
    return e_star, PenaltyWeights(encoding=e_star + 0.5, conflict=e_star + 0.5, delay=1.0)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("encoding", ["one_hot", "binary"])
def test_qubo_energies_on_every_value_combination(kind, encoding):
    for inst in TINY[:2]:
        problem = build(kind, inst, mixed_delays(inst))
        sol = problem.solve_exact()
        assert sol.status == "optimal"
        e_star, weights = weights_above(sol.total_delay, GRID)
        q = problem.build_qubo(weights=weights, encoding=ENCODINGS.get(encoding)())
        assert q.certifies(e_star)
        labels = list(q.bqm.variables)
        cols = [b for bits in q.flight_bits for b in bits]
        vals = list(all_values(problem))
        rows = [q.assignment(v) for v in vals]
        energies = q.bqm.energies((np.array([[r[x] for x in labels] for r in rows]), labels))
        decoded = q.decode(np.array([[r[x] for x in cols] for r in rows]))
        nogoods = problem.nogood_list
        lam = min(weights.encoding, weights.conflict)
        costs = []
        for v, e, ok, total in zip(vals, energies, decoded.feasible, decoded.total_delay):
            feasible = problem.is_feasible(v)
            assert feasible == (not any(all(v[key] == l for key, l in ng) for ng in nogoods))
            assert bool(ok) == feasible
            delay = problem.cost(v) / GRID.max_delay
            if feasible:
                costs.append(problem.cost(v))
                assert e == pytest.approx(delay) and total == pytest.approx(problem.cost(v))
            else:
                assert e >= delay + lam - 1e-9
        assert min(costs) == pytest.approx(sol.total_delay)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("encoding", ["one_hot", "binary"])
def test_exact_qubo_minimum_decodes_to_the_optimum(kind, encoding):
    for inst, grid in QMIN:
        problem = build(kind, inst, mixed_delays(inst), grid)
        sol = problem.solve_exact()
        assert sol.status == "optimal"
        e_star, weights = weights_above(sol.total_delay, grid)
        q = problem.build_qubo(weights=weights, encoding=ENCODINGS.get(encoding)())
        m = qubo_minimum(q.bqm)
        assert m.energy == pytest.approx(e_star)
        d = q.decode(np.array([[m.sample[b] for bits in q.flight_bits for b in bits]]))
        assert d.feasible[0] and d.total_delay[0] == pytest.approx(sol.total_delay)
        # The certificate's premise: the penalty part alone is ≥ 0 on every state, invalid ones too.
        bare = problem.build_qubo(
            weights=PenaltyWeights(encoding=0.0, conflict=1.0, delay=0.0), encoding=ENCODINGS.get(encoding)()
        )
        assert qubo_minimum(bare.bqm).energy == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_cpsat_sampler_reads_are_the_brute_force_optimum(kind):
    """``solver=cpsat``'s reads (atmexp/solvers/cpsat.py, the job-shop view) written as QUBO bits:
    each decodes to a feasible resolution of the brute-force optimum's cost, at the QUBO energy of
    that cost."""
    from atmexp.solvers.cpsat import JobShopSampler

    for seed in (3, 11, 17):
        inst = instance(seed)
        dl = random_delays(inst, seed)
        want = brute(kind, inst, dl)
        if want is None:
            continue
        problem = build(kind, inst, dl)
        q = problem.build_qubo(weights=weights_above(want[0], GRID)[1], encoding=ENCODINGS.get("one_hot")())
        out = JobShopSampler().sample_qubo(q, num_reads=2, seed=seed, time_limit_s=10.0)
        cols = [b for bits in q.flight_bits for b in bits]
        d = q.decode(np.array([[row[out.variables.index(b)] for b in cols] for row in out.record.sample]))
        assert d.feasible.all() and np.allclose(d.total_delay, want[0]), (seed, d.total_delay, want[0])
        assert np.allclose(out.record.energy, want[0] / GRID.max_delay)


@pytest.mark.parametrize("kind", KINDS)
def test_manoeuvres_resolve_what_departure_delays_cannot(kind):
    # Three flights pairwise in conflict at the same minutes: departure delays alone need (0, 3, 6),
    # 9 min on {0, 3, 6}, and have no schedule on {0, 3}; manoeuvres do it for less.
    dl = ManoeuvreDelays.constant(TRIANGLE, 3)
    assert solve_delays(TRIANGLE, grid=GRID).total_delay == 9
    assert solve_delays(TRIANGLE, grid=DelayGrid(3, 3)).status == "infeasible"
    want = brute(kind, TRIANGLE, dl)
    sol = build(kind, TRIANGLE, dl).solve_exact()
    assert sol.status == "optimal" and sol.total_delay == want[0] < 9


def test_qubit_counts():
    inst = instance(5, nf=3, nc=3)
    dl = random_delays(inst, 5)
    nd = GRID.num_steps
    for kind, per_conflict in (("flexible", 2), ("both", 3), ("exclusive", 3)):
        problem = build(kind, inst, dl)
        m = {
            f: {k: sum(dl[(f, k2)] for k2 in path(inst, f)[: path(inst, f).index(k)]) // 3 for k in path(inst, f)}
            for f in inst.flights
        }
        sizes = [2 * nd + m[i][k] + m[j][k] + 1 for k, (i, j) in enumerate(inst.conflicts)]
        q = problem.build_qubo(weights=PenaltyWeights(), encoding=ENCODINGS.get("one_hot")())
        assert q.bqm.num_variables == inst.num_flights * (nd + 1) + per_conflict * inst.num_conflicts + sum(sizes)
        assert q.num_ancillas == {"flexible": 0, "both": 1, "exclusive": 2}[kind] * inst.num_conflicts


@pytest.mark.parametrize("kind", KINDS)
def test_check_resolution_rejects_corrupted(kind):
    # Conflict 0 is real at zero delays; conflict 1 (reached later by both flights) is not.
    inst = Instance(
        flights=(0, 1), conflicts=((0, 1), (0, 1)), time_limits=((0, 0), (12, 12)), conflict_times=((0, 0), (10, 10))
    )
    dl = ManoeuvreDelays.constant(inst, 3)
    problem = build(kind, inst, dl)
    sol = problem.solve_exact()
    res = problem.resolution(sol.delays)
    assert sol.total_delay == 3 and check(kind, inst, res, problem) == []
    zero = {0: 0, 1: 0}
    none = {fk: 0 for fk in dl.delays}

    def res_of(dep, moved, **change):
        at, arrival = propagate(inst, dep, moved, dl)
        base = Resolution(
            departure=dep,
            at_conflict=at,
            arrival_delay=arrival,
            manoeuvres=sum(moved.values()),
            total_delay=float(sum(arrival.values())),
        )
        return replace(base, **change)

    assert any("real and nobody" in w for w in check(kind, inst, res_of(zero, none), problem))
    both = {**none, (0, 0): 1, (1, 0): 1}
    wrong = check(kind, inst, res_of(zero, both), problem)
    assert (wrong == []) if kind == "both" else any("both flights" in w for w in wrong)
    extra = {**none, (0, 0): 1, (1, 1): 1}  # a manoeuvre at conflict 1, which is not real
    wrong = check(kind, inst, res_of(zero, extra), problem)
    assert (wrong == []) if kind != "exclusive" else any("not real" in w for w in wrong)
    good = res_of(zero, {**none, (0, 0): 1})
    assert check(kind, inst, good, problem) == []
    assert check(kind, inst, replace(good, departure={0: 1, 1: 0}), problem)
    assert check(kind, inst, replace(good, at_conflict={**good.at_conflict, (1, 1): 3}), problem)
    assert check(kind, inst, replace(good, total_delay=0.0), problem)


def test_registered_models_build_and_contain_departure_delays():
    inst = instance(7)
    for name in ("flexible_avoidance", "exclusive_avoidance"):
        model = MODELS.get(name)()
        problem = model.build(inst, GRID, model.Config(), delta_t=DT, dataset=None, cache=None)
        # Contains departure delays: the departure-delay optimum with nobody manoeuvring is a
        # feasible schedule of the model, at the same cost.
        dep = solve_delays(inst, grid=GRID, delta_t=DT)
        values = {v.key: 0 for v in problem.variables}
        values.update({problem.d_key(f): d // GRID.delay_step for f, d in dep.delays.items()})
        for row in problem.rows:
            D = problem.D_key(row.k)
            values[D] = row.const + sum(c * values[key] for key, c in row.terms if key != D)
        assert problem.is_feasible(values) and problem.cost(values) == dep.total_delay
        assert problem.data["speed"] == "constant_480kt"
        assert {d for _, _, d in problem.data["manoeuvre_delays"]} == {3}
        sol = problem.solve_exact()
        res = model.resolution(problem, sol.delays)
        assert model.check_resolution(inst, GRID, res, model.Config(), delta_t=DT, problem=problem) == []


def test_certified_binary_weights_are_valid():
    """With the smallest certified weights (E* + margin) the exact QUBO minimum is the optimum's
    energy in binary too: costs linear in the index are written without product variables."""
    from atmexp.exact.qubo_maxsat import qubo_minimum
    from atmexp.exact.validity import certified_weights
    from atmexp.qubo import build_qubo
    from atmexp.qubo.encodings.binary import Binary

    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((10, 10),))
    grid = DelayGrid(3, 6)
    for make in (flexible_problem, exclusive_problem):
        problem = make(inst, grid, ManoeuvreDelays.constant(inst, 3))
        cw = certified_weights(problem, grid=grid, encoding=Binary())
        assert cw.weights is not None
        q = build_qubo(problem, grid=grid, weights=cw.weights, encoding=Binary())
        m = qubo_minimum(q.bqm, timeout_s=120)
        assert m.status == "optimal" and m.energy == pytest.approx(cw.optimum_energy, abs=1e-9)
        # No idle product qubits: every variable of the BQM has a term.
        assert all(q.bqm.degree(v) or q.bqm.linear[v] for v in q.bqm.variables)
