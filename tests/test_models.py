"""The ``model`` group: each model's exact optimum against brute force written from its definition
(not from the problem atmexp builds), its QUBO's minimum, the independent conflict check, and the
relation "contains departure delays" on many small random instances."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from atmexp.errors import UserError
from atmexp.exact.delay_maxsat import solve_delays
from atmexp.exact.qubo_maxsat import qubo_minimum
from atmexp.exact.validity import certified_weights
from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.models import MODELS
from atmexp.models.interstitial_delay import InterstitialConfig, InterstitialDelay
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.qubo.encodings import ENCODINGS

GRID = DelayGrid(delay_step=3, max_delay=6)
#: The models whose schedules include every departure-delay schedule (all manoeuvres off, θ = 0).
CONTAIN_DEPARTURE_DELAYS = (
    "departure_delay",
    "exclusive_avoidance",
    "flexible_avoidance",
    "global_lateral",
    "interstitial_delay",
)


def needs_trajectories(name: str) -> bool:
    """Whether the model's config rules refuse an instance without trajectories (instance=random)."""
    model, rules = MODELS.get(name), MODELS.rules(name)
    try:
        if rules is not None:
            rules(model.Config(), SimpleNamespace(instance=SimpleNamespace(kind="random")))
    except UserError:
        return True
    return False


def with_times(inst: Instance, seed: int) -> Instance:
    """The instance with random first minutes per conflict, so that path order ≠ index order."""
    rng = np.random.default_rng(seed)
    return replace(
        inst, conflict_times=tuple((int(rng.integers(0, 50)), int(rng.integers(0, 50))) for _ in inst.conflicts)
    )


def small_instances(count: int, *, seed0: int = 0):
    out = []
    for s in range(count):
        nf = 2 + s % 3
        nc = nf - 1 + s % 2
        out.append(with_times(random_instance(num_flights=nf, num_conflicts=nc, seed=seed0 + s), seed0 + s))
    return out


def is_real(inst: Instance, k: int, di: int, dj: int) -> bool:
    lo, hi = inst.forbidden_differences()[k]
    return lo <= di - dj <= hi


def brute_departure(inst: Instance, grid: DelayGrid) -> float:
    best = math.inf
    for d in itertools.product(grid.values, repeat=inst.num_flights):
        delay = dict(zip(inst.flights, d))
        if not any(is_real(inst, k, delay[i], delay[j]) for k, (i, j) in enumerate(inst.conflicts)):
            best = min(best, sum(d))
    return best


def brute_interstitial(inst: Instance, grid: DelayGrid, max_step: int) -> float:
    """Enumerate, per flight, its departure delay and the accumulated delays at its conflicts in
    path order (each increase in [0, max_step], all on the grid), then every combination."""
    per_flight = []
    for f in inst.flights:
        ks = inst.conflicts_of(f)
        seqs = []
        for seq in itertools.product(grid.values, repeat=len(ks) + 1):
            if all(0 <= b - a <= max_step for a, b in zip(seq, seq[1:])):
                seqs.append({"last": seq[-1], **{k: v for k, v in zip(ks, seq[1:])}})
        per_flight.append(seqs)
    best = math.inf
    for combo in itertools.product(*per_flight):
        at = dict(zip(inst.flights, combo))
        if not any(is_real(inst, k, at[i][k], at[j][k]) for k, (i, j) in enumerate(inst.conflicts)):
            best = min(best, sum(c["last"] for c in combo))
    return best


def optimum(sol) -> float:
    return sol.total_delay if sol.status == "optimal" else math.inf


@pytest.mark.parametrize("max_interstitial", [None, 3, 0])
def test_interstitial_exact_equals_brute_force(max_interstitial):
    cfg = InterstitialConfig(max_interstitial=max_interstitial)
    for inst in small_instances(24):
        problem = InterstitialDelay().build(inst, GRID, cfg)
        sol = solve_delays(problem, grid=GRID)
        expected = brute_interstitial(inst, GRID, GRID.max_delay if max_interstitial is None else max_interstitial)
        assert optimum(sol) == expected, inst
        if sol.status == "optimal":
            res = InterstitialDelay().resolution(problem, sol.delays)
            assert res.total_delay == expected
            assert InterstitialDelay().check_resolution(inst, GRID, res, cfg) == []


def test_models_with_departure_delays_are_never_worse():
    """δ = 0 everywhere is a departure-delay schedule, so these optima are ≤ the study's, and
    max_interstitial = 0 gives exactly the study's optimum; on some instances delaying between
    conflicts does strictly better."""
    improved = 0
    grid = DelayGrid(delay_step=3, max_delay=6)
    for s in range(40):
        nf = 3 + s % 3
        inst = with_times(random_instance(num_flights=nf, num_conflicts=2 * nf, seed=100 + s), s)
        dep = optimum(solve_delays(inst, grid=grid))
        assert dep == brute_departure(inst, grid)
        for name in MODELS.names():
            model = MODELS.get(name)
            if name not in CONTAIN_DEPARTURE_DELAYS or needs_trajectories(name):
                continue  # global_lateral: tests/test_global_lateral.py, on trajectories
            got = optimum(solve_delays(model().build(inst, grid, model.Config()), grid=grid))
            assert got <= dep, (name, inst)
            improved += name == "interstitial_delay" and got < dep
        frozen = InterstitialDelay().build(inst, grid, InterstitialConfig(max_interstitial=0))
        assert optimum(solve_delays(frozen, grid=grid)) == dep
    assert improved > 0


@pytest.mark.parametrize("name", ["one_hot", "domain_wall", "binary"])
def test_interstitial_qubo_minimum_is_the_optimum(name):
    """With certified weights the exact QUBO minimum decodes to an optimal, conflict-free schedule."""
    enc = ENCODINGS.get(name)()
    checked = 0
    for inst in small_instances(8, seed0=7):
        if inst.num_flights > 3:
            continue
        problem = InterstitialDelay().build(inst, GRID, InterstitialConfig())
        expected = brute_interstitial(inst, GRID, GRID.max_delay)
        if expected == math.inf:
            continue
        cw = certified_weights(problem, grid=GRID, encoding=enc)
        q = build_qubo(problem, grid=GRID, weights=cw.weights, encoding=enc)
        m = qubo_minimum(q.bqm, timeout_s=120)
        assert m.status == "optimal"
        x = np.array([[m.sample[v] for v in q.variables]])
        decoded = q.decode(x)
        assert decoded.feasible[0]
        assert decoded.total_delay[0] == expected
        res = InterstitialDelay().resolution(problem, dict(zip(problem.flights, decoded.delays[0].tolist())))
        assert InterstitialDelay().check_resolution(inst, GRID, res, InterstitialConfig()) == []
        checked += 1
    assert checked >= 3


def test_qubit_count_formula():
    inst = with_times(random_instance(num_flights=4, num_conflicts=5, seed=3), 3)
    problem = InterstitialDelay().build(inst, GRID, InterstitialConfig())
    ints = inst.num_flights + 2 * inst.num_conflicts
    q = build_qubo(problem, grid=GRID, weights=PenaltyWeights())
    assert q.num_logical_qubits == ints * (GRID.num_steps + 1)
    dw = build_qubo(problem, grid=GRID, weights=PenaltyWeights(), encoding=ENCODINGS.get("domain_wall")())
    assert dw.num_logical_qubits == ints * GRID.num_steps


def test_the_independent_check_catches_a_real_conflict():
    # Flights 0 and 1 meet at Δ = 0: B = [−2, 2]. Arriving with D_0 = D_1 = 3 is a real conflict
    # whatever the departure delays were.
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
    model, cfg = InterstitialDelay(), InterstitialConfig()
    problem = model.build(inst, GRID, cfg)
    bad = model.resolution(problem, {0: 0, 1: 3, 2: 0, 3: 3})
    assert model.check_resolution(inst, GRID, bad, cfg) == ["conflict 0 (0, 1) is real"]
    # A delay before the first conflict is a departure delay in effect (d_i's split is arbitrary).
    good = model.resolution(problem, {0: 0, 1: 3, 2: 0, 3: 0})
    assert model.check_resolution(inst, GRID, good, cfg) == [] and good.manoeuvres == 0 and good.departure[0] == 3


def test_interstitial_delays_between_conflicts_are_counted_and_bounded():
    # Flight 0 meets flight 1 at minute 10 and flight 2 at minute 40 (both at Δ = 0, B = [−2, 2]):
    # waiting 6 minutes after the first meeting resolves the second (a delay of 3 at departure, both).
    inst = Instance(
        flights=(0, 1, 2), conflicts=((0, 1), (0, 2)), time_limits=((0, 0), (0, 0)), conflict_times=((10, 10), (40, 40))
    )
    model = InterstitialDelay()
    problem = model.build(inst, GRID, InterstitialConfig())
    assert problem.variables == ((0, None), (0, 0), (0, 1), (1, None), (1, 0), (2, None), (2, 1))
    res = model.resolution(problem, {0: 0, 1: 0, 2: 6, 3: 0, 4: 3, 5: 0, 6: 0})
    assert res.manoeuvres == 1 and res.total_delay == 6 + 3 + 0
    assert model.check_resolution(inst, GRID, res, InterstitialConfig()) == []
    wrong = model.check_resolution(inst, GRID, res, InterstitialConfig(max_interstitial=3))
    assert wrong == ["flight 0: interstitial delay 6 min before conflict 1 is outside [0, 3]"]
    sol = solve_delays(problem, grid=GRID)
    assert sol.status == "optimal" and sol.total_delay == brute_interstitial(inst, GRID, GRID.max_delay) == 3  # d_0 = 3


def test_unsorted_flights_build():
    inst = Instance(flights=(1, 0), conflicts=((0, 1),), time_limits=((0, 0),))
    problem = InterstitialDelay().build(inst, GRID, InterstitialConfig())
    assert solve_delays(problem, grid=GRID).total_delay == 3


def test_path_order_comes_from_the_conflict_minutes():
    inst = Instance(
        flights=(0, 1, 2), conflicts=((0, 1), (0, 2)), time_limits=((0, 0), (0, 0)), conflict_times=((40, 40), (10, 12))
    )
    assert inst.conflicts_of(0) == [1, 0]
    assert replace(inst, conflict_times=None).conflicts_of(0) == [0, 1]
    assert Instance.from_dict(inst.to_dict()).conflict_times == inst.conflict_times
    assert Instance.from_dict(inst.to_dict()).fingerprint == replace(inst, conflict_times=None).fingerprint


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_cli_runs_each_model_and_logs_it(module_cli):
    base = [
        "instance=random",
        "instance.num_flights=3",
        "instance.num_conflicts=3",
        "instance.seed=5",
        "discretization.delay_step=3",
        "discretization.max_delay=9",
        "solver=sa",
        "solver.num_reads=300",
    ]
    names = [n for n in MODELS.names() if not needs_trajectories(n)]
    for name in names:
        res = module_cli(*base, f"model={name}", "penalty=certified")
        assert res.returncode == 0, res.stderr[-2000:]
    runs = {r.data.tags["model"]: r for r in module_cli.runs() if r.data.params.get("instance.kind") == "random"}
    assert set(runs) == set(names)
    dep = runs["departure_delay"].data.metrics["optimal_total_delay"]
    for name, run in runs.items():
        m = run.data.metrics
        assert run.info.status == "FINISHED"
        for key in (
            "optimal_total_delay",
            "logical_qubits",
            "ancilla_qubits",
            "manoeuvres_used",
            "best_conflict_free",
            "success_probability",
            "c_max_logical",
        ):
            assert key in m, (name, key)
        assert m["best_conflict_free"] == 1.0
        assert run.data.tags["optimum_conflict_free"] == "true"
        assert m["num_flights"] == 3
        if name in CONTAIN_DEPARTURE_DELAYS:
            assert m["optimal_total_delay"] <= dep


def test_cli_runs_the_trajectory_models_on_a_component(module_cli):
    """Models that change paths need the dataset's trajectories; a small component of the day."""
    base = [
        "instance.num_flights=2",
        "instance.num_conflicts=1",
        "discretization.delay_step=9",
        "solver=sa",
        "solver.num_reads=300",
        "embedding.tries=1",
        "embedding.timeout_s=10",
    ]
    for name in [n for n in MODELS.names() if needs_trajectories(n)]:
        res = module_cli(*base, f"model={name}")
        assert res.returncode == 0, res.stderr[-2000:]
        run = next(r for r in module_cli.runs() if r.data.tags["model"] == name)
        m = run.data.metrics
        assert run.info.status == "FINISHED" and m["best_conflict_free"] == 1.0
        assert m["optimal_total_delay"] <= m["best_total_delay"] + 1e-9
        assert run.data.tags["optimum_conflict_free"] == "true"
    res = module_cli("model=global_lateral", "instance=random")
    assert res.returncode == 2 and "allowed values of instance: component" in res.stderr


def test_bad_model_options_fail_in_one_line(module_cli):
    res = module_cli("model.name=teleport")
    assert res.returncode == 2
    assert "model.name='teleport' is not allowed; allowed values: departure_delay" in res.stderr
    assert "Traceback" not in res.stderr
    res = module_cli("model=interstitial_delay", "model.consistency_weight=0.5")
    assert res.returncode == 2 and "model.consistency_weight=0.5 must be >= 1" in res.stderr
    res = module_cli("model=interstitial_delay", "task=discretization")
    assert res.returncode == 2 and "allowed values: departure_delay" in res.stderr


def test_replay_rebuilds_the_model(cli):
    """A replayed run re-reads the model from the recorded config: same problem, same optimum,
    and the model's own metrics again."""
    base = [
        "instance=random",
        "instance.num_flights=3",
        "instance.num_conflicts=4",
        "instance.seed=9",
        "discretization.delay_step=3",
        "discretization.max_delay=6",
        "solver=sa",
        "solver.num_reads=200",
        "model=interstitial_delay",
    ]
    assert cli(*base).returncode == 0
    (original,) = cli.runs()
    res = cli("task=replay", f"task.run_id={original.info.run_id}", "metrics.bootstrap_resamples=100")
    assert res.returncode == 0, res.stderr[-2000:]
    (replay,) = [r for r in cli.runs() if r.info.run_id != original.info.run_id]
    assert replay.data.tags["model"] == "interstitial_delay"
    for key in ("optimal_total_delay", "logical_qubits", "best_total_delay", "manoeuvres_used", "best_conflict_free"):
        assert replay.data.metrics[key] == original.data.metrics[key], key
