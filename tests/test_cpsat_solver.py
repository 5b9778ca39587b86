"""``solver=cpsat`` (the job-shop view) and ``solver=cpsat_qubo`` (the QUBO's bits): each read
against a brute-force optimum, and runs through the real CLI whose success probability and best
delay are checked against the certified optimum."""

from __future__ import annotations

import itertools

import dimod
import numpy as np
import pytest
from test_cpsat_exact import brute_force  # tests/ is on the path (pytest's rootdir-relative import)

from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.qubo.encodings import ENCODINGS
from atmexp.solvers.cpsat import CPSATSampler, JobShopSampler


def brute_minimum(bqm: dimod.BinaryQuadraticModel) -> float:
    variables = list(bqm.variables)
    return min(bqm.energy(dict(zip(variables, bits))) for bits in itertools.product((0, 1), repeat=len(variables)))


@pytest.mark.parametrize("seed", range(6))
def test_reads_reach_the_brute_force_minimum_of_a_random_qubo(seed):
    rng = np.random.default_rng(seed)
    n = 9
    linear = {f"v{u}": float(rng.normal()) for u in range(n)}
    quadratic = {
        (f"v{u}", f"v{w}"): float(rng.normal()) for u in range(n) for w in range(u + 1, n) if rng.random() < 0.5
    }
    bqm = dimod.BinaryQuadraticModel(linear, quadratic, 0.75, dimod.BINARY)
    out = CPSATSampler().sample(bqm, num_reads=3, seed=seed, time_limit_s=10.0)
    assert len(out) == 3
    assert np.allclose(out.record.energy, brute_minimum(bqm))
    spins = CPSATSampler().sample(bqm.change_vartype(dimod.SPIN, inplace=False), num_reads=1, time_limit_s=10.0)
    assert spins.vartype is dimod.SPIN and spins.first.energy == pytest.approx(brute_minimum(bqm))


@pytest.mark.parametrize("encoding", ["one_hot", "binary"])
def test_reads_of_a_delay_qubo(encoding):
    inst = random_instance(num_flights=3, num_conflicts=3, time_window=8, max_spread=4, seed=41)
    grid = DelayGrid(delay_step=3, max_delay=6)
    qubo = build_qubo(inst, grid=grid, weights=PenaltyWeights(), encoding=ENCODINGS.get(encoding)())
    assert qubo.num_logical_qubits <= 16
    out = CPSATSampler().sample(qubo.bqm, num_reads=2, seed=1, time_limit_s=10.0)
    assert np.allclose(out.record.energy, brute_minimum(qubo.bqm))


@pytest.mark.parametrize("seed", [5, 23, 61])
def test_job_shop_reads_are_the_brute_force_delay_optimum(seed):
    inst = random_instance(num_flights=4, num_conflicts=5, time_window=8, max_spread=4, seed=seed)
    grid = DelayGrid(delay_step=3, max_delay=9)
    qubo = build_qubo(inst, grid=grid, weights=PenaltyWeights(), encoding=ENCODINGS.get("one_hot")())
    out = JobShopSampler().sample_qubo(qubo, num_reads=3, seed=seed, time_limit_s=10.0)
    cols = [b for bits in qubo.flight_bits for b in bits]
    d = qubo.decode(np.array([[row[out.variables.index(b)] for b in cols] for row in out.record.sample]))
    want = brute_force(inst, grid)
    assert d.feasible.all() and np.all(d.total_delay == want), (d.total_delay, want)


def test_cli_cpsat_run_reaches_the_certified_optimum(cli):
    res = cli(
        "solver=cpsat",
        "solver.num_reads=4",
        "solver.time_limit_s=5",
        "instance=random",
        "instance.num_flights=5",
        "instance.num_conflicts=6",
        "instance.seed=4171",
        "discretization.delay_step=3",
        "metrics.bootstrap_resamples=50",
    )
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    m, tags = run.data.metrics, run.data.tags
    assert run.data.params["solver.name"] == "cpsat" and tags["device_kind"] == "classical"
    assert m["success_probability"] == 1.0
    assert m["best_total_delay"] == m["optimal_total_delay"]
    assert m["optimal_total_delay"] > 0 and tags["reference"] == "certified"
    # the time per read is the measured wall time: a read is at least one CP-SAT search
    assert tags["t99_basis"] == "wall_time_per_read" and m["time_per_read_us"] > 0
    assert m["t99_us"] == pytest.approx(m["r99"] * m["time_per_read_us"])


@pytest.mark.parametrize("solver", ["cpsat", "cpsat_qubo"])
def test_cli_cpsat_on_a_manoeuvre_model(cli, solver):
    """Both CP-SAT samplers on model=exclusive_avoidance, a component of the shipped day: every read
    at the certified optimum (the exact stage's RC2 optimum), no embedding computed."""
    res = cli(
        f"solver={solver}",
        "solver.num_reads=3",
        "solver.time_limit_s=10",
        "model=exclusive_avoidance",
        "instance.index=21",
        "penalty=certified",
        "metrics.bootstrap_resamples=50",
    )
    assert res.returncode == 0, res.stderr[-2000:]
    (run,) = cli.runs()
    m = run.data.metrics
    assert run.data.params["solver.name"] == solver and run.data.params["model.name"] == "exclusive_avoidance"
    assert m["success_probability"] == 1.0 and m["best_total_delay"] == m["optimal_total_delay"]
