"""``solver=pt_icm``: ground states against brute force, exact energies, seeds and threads, the
Houdayer move's energy conservation, config rules and an end-to-end run."""

from __future__ import annotations

import json

import dimod
import networkx as nx
import numba
import numpy as np
import pytest

from atmexp.config import validate
from atmexp.errors import UserError
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.solvers import _pt_icm_kernel as kernel
from atmexp.solvers.pt_icm import PtIcmSampler, icm_count, ising_arrays


def random_bqm(n: int, vartype: str, seed: int) -> dimod.BinaryQuadraticModel:
    """A dense-ish frustrated model with signed fields and couplings and an offset."""
    rng = np.random.default_rng(seed)
    bqm = dimod.generators.gnp_random_bqm(
        n, 0.6, vartype, random_state=seed, bias_generator=lambda k: rng.uniform(-1, 1, k)
    )
    bqm.offset = 0.75
    return bqm


def exact_minimum(bqm: dimod.BinaryQuadraticModel) -> float:
    return float(dimod.ExactSolver().sample(bqm).first.energy)


def check_exact(bqm: dimod.BinaryQuadraticModel, ss: dimod.SampleSet) -> None:
    assert ss.vartype is bqm.vartype and set(ss.variables) == set(bqm.variables)
    samples = [dict(zip(ss.variables, row)) for row in ss.record.sample]
    assert np.array_equal(ss.record.energy, [bqm.energy(s) for s in samples])
    allowed = {-1, 1} if bqm.vartype is dimod.SPIN else {0, 1}
    assert set(np.unique(ss.record.sample)) <= allowed


@pytest.mark.parametrize("vartype", ["SPIN", "BINARY"])
@pytest.mark.parametrize("n,seed", [(8, 1), (11, 2), (14, 3)])
def test_random_models_reach_the_brute_force_minimum(vartype, n, seed):
    bqm = random_bqm(n, vartype, seed)
    ss = PtIcmSampler().sample(bqm, num_reads=4, seed=seed)
    check_exact(bqm, ss)
    assert len(ss) == 4
    assert np.allclose(ss.record.energy, exact_minimum(bqm))  # every read: the ground state


def test_one_hot_delay_qubo_reaches_the_brute_force_minimum():
    inst = random_instance(num_flights=3, num_conflicts=2, seed=4)
    q = build_qubo(inst, grid=DelayGrid(delay_step=6, max_delay=18), weights=PenaltyWeights())
    assert q.bqm.vartype is dimod.BINARY and q.bqm.num_variables == 12
    ss = PtIcmSampler().sample(q.bqm, num_reads=5, seed=0)
    check_exact(q.bqm, ss)
    assert np.allclose(ss.record.energy, exact_minimum(q.bqm))


def test_info_reports_timing_settings_and_moves():
    bqm = random_bqm(12, "SPIN", 5)
    ss = PtIcmSampler().sample(bqm, num_reads=3, seed=11, num_temperatures=6, num_sweeps=40, icm_temperatures=3)
    info = ss.info["pt_icm"]
    assert info["wall_time_per_read_s"] > 0 and len(info["read_wall_s"]) == 3
    assert info["seed"] == 11 and info["num_sweeps"] == 40 and info["icm_temperatures"] == 3
    assert len(info["betas"]) == 6 and info["betas"] == sorted(info["betas"])
    assert len(info["swap_acceptance"]) == 5 and all(0 <= a <= 1 for a in info["swap_acceptance"])
    assert info["icm_moves"] > 0 and info["icm_mean_cluster_size"] >= 1
    assert info["energy_scale"] == pytest.approx(
        max(max(map(abs, bqm.linear.values())), max(map(abs, bqm.quadratic.values())))
    )
    json.dumps(ss.to_serializable())  # the pipeline stores the sample set with its info


def test_explicit_betas_and_no_cluster_moves():
    bqm = random_bqm(10, "BINARY", 6)
    ss = PtIcmSampler().sample(bqm, num_reads=2, seed=1, betas=[8.0, 0.5, 2.0], icm_temperatures=0)
    info = ss.info["pt_icm"]
    assert info["betas"] == [0.5, 2.0, 8.0] and info["icm_moves"] == 0
    assert np.allclose(ss.record.energy, exact_minimum(bqm))


def test_models_without_couplings_or_variables():
    fields = dimod.BinaryQuadraticModel({"a": 1.0, "b": -2.0}, {}, 3.0, "SPIN")
    ss = PtIcmSampler().sample(fields, num_reads=2, seed=0)
    assert ss.first.sample == {"a": -1, "b": 1} and ss.first.energy == pytest.approx(0.0)
    empty = dimod.BinaryQuadraticModel("BINARY")
    assert len(PtIcmSampler().sample(empty, num_reads=2, seed=0)) == 2


def test_same_seed_same_samples_whatever_the_thread_count():
    bqm = random_bqm(14, "SPIN", 7)
    opts = dict(num_reads=6, seed=123, num_sweeps=3, num_temperatures=4)  # short: reads differ
    before = numba.get_num_threads()
    runs = []
    try:
        for threads in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
            numba.set_num_threads(threads)
            runs.append(PtIcmSampler().sample(bqm, **opts))
    finally:
        numba.set_num_threads(before)
    runs.append(PtIcmSampler().sample(bqm, num_threads=3, **opts))
    for ss in runs[1:]:
        assert np.array_equal(ss.record.sample, runs[0].record.sample)
        assert ss.info["pt_icm"]["swap_acceptance"] == runs[0].info["pt_icm"]["swap_acceptance"]
    assert len({row.tobytes() for row in runs[0].record.sample}) > 1  # reads are independent
    other = PtIcmSampler().sample(bqm, **{**opts, "seed": 124})
    assert not np.array_equal(other.record.sample, runs[0].record.sample)


def test_icm_move_conserves_the_pair_energy():
    bqm = random_bqm(40, "SPIN", 8)
    labels, h, indptr, nbr, w, scale = ising_arrays(bqm)
    n = len(labels)
    graph = nx.Graph([(i, int(j)) for i in range(n) for j in nbr[indptr[i] : indptr[i + 1]]])
    rng = np.random.default_rng(9)
    energy = lambda s: bqm.energy(dict(zip(labels, s.tolist())))  # noqa: E731
    mark = np.zeros(n, np.int64)
    for stamp in range(1, 21):
        sa = rng.choice(np.array([-1, 1], np.int8), n)
        sb = rng.choice(np.array([-1, 1], np.int8), n)
        fa, fb = np.empty(n), np.empty(n)
        ea, eb = kernel.local_fields(sa, fa, h, indptr, nbr, w), kernel.local_fields(sb, fb, h, indptr, nbr, w)
        assert (ea * scale + bqm.offset, eb * scale + bqm.offset) == pytest.approx((energy(sa), energy(sb)))
        differ = np.flatnonzero(sa != sb)
        start = int(rng.choice(differ))
        a0, b0, q0 = sa.copy(), sb.copy(), sa * sb
        dea, deb, size = kernel.icm_move(sa, sb, fa, fb, indptr, nbr, w, start, np.empty(n, np.int64), mark, stamp)
        flipped = set(np.flatnonzero(sa != a0).tolist())
        assert flipped == set(np.flatnonzero(sb != b0).tolist())  # the same cluster in both replicas
        assert flipped == nx.node_connected_component(graph.subgraph(differ.tolist()), start) and size == len(flipped)
        assert np.array_equal(sa * sb, q0)
        assert energy(sa) + energy(sb) == pytest.approx(energy(a0) + energy(b0), abs=1e-9)
        assert (energy(sa) - energy(a0), energy(sb) - energy(b0)) == pytest.approx((dea * scale, deb * scale), abs=1e-9)
        ga, gb = np.empty(n), np.empty(n)
        kernel.local_fields(sa, ga, h, indptr, nbr, w)
        kernel.local_fields(sb, gb, h, indptr, nbr, w)
        assert np.allclose(fa, ga) and np.allclose(fb, gb)  # the move kept the local fields


def test_icm_count_and_sampler_arguments():
    assert [icm_count(x, 16) for x in (0, 0.25, 0.5, 0.99, 1, 16)] == [0, 4, 8, 16, 1, 16]
    bqm = random_bqm(4, "SPIN", 0)
    with pytest.raises(ValueError, match="num_sweeps=0 must be >= 1"):
        PtIcmSampler().sample(bqm, num_sweeps=0)
    with pytest.raises(ValueError, match="unknown PtIcmSampler option"):
        PtIcmSampler().sample(bqm, num_sweps=10)
    with pytest.raises(ValueError, match="num_reads=0"):
        PtIcmSampler().sample(bqm, num_reads=0)


def test_composes_and_validates(compose_cfg):
    cfg = compose_cfg(["solver=pt_icm", "solver.betas=[0.5,2,8]", "solver.icm_temperatures=2"])
    validate(cfg)
    assert cfg.solver.name == "pt_icm" and list(cfg.solver.betas) == [0.5, 2.0, 8.0]
    from atmexp.solvers.base import SOLVERS

    solver = SOLVERS.get("pt_icm")(cfg.solver)
    params = solver.parameters()
    assert params["betas"] == [0.5, 2.0, 8.0] and params["icm_temperatures"] == 2
    assert solver.device_kind == "classical" and not solver.embedded and not solver.annealer


@pytest.mark.parametrize(
    "override,message",
    [
        ("solver.num_temperatures=1", "solver.num_temperatures=1 must be >= 2"),
        ("solver.beta_min=0", "solver.beta_min=0.0 must be finite and > 0"),
        ("solver.beta_max=0.5", "solver.beta_max=0.5 must be finite and >= solver.beta_min=1.0"),
        ("solver.betas=[2.0]", "solver.betas=[2.0] must hold >= 2 values"),
        ("solver.betas=[1.0,-1.0]", "solver.betas=[1.0, -1.0] must be finite and > 0"),
        ("solver.num_sweeps=0", "solver.num_sweeps=0 must be >= 1"),
        ("solver.icm_every=0", "solver.icm_every=0 must be >= 1"),
        ("solver.icm_temperatures=-0.5", "solver.icm_temperatures=-0.5 must be >= 0"),
        ("solver.icm_temperatures=1.5", "solver.icm_temperatures=1.5 must be a share in [0, 1) or a whole count <= 16"),
        ("solver.icm_temperatures=17", "solver.icm_temperatures=17.0 must be a share"),
        ("solver.num_reads=0", "solver.num_reads=0 must be >= 1"),
    ],
)
def test_config_errors_are_one_line(compose_cfg, override, message):
    cfg = compose_cfg(["solver=pt_icm", override])
    with pytest.raises(UserError) as err:
        validate(cfg)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_end_to_end_run_reaches_the_optimum(cli, tmp_path):
    path = tmp_path / "three.json"
    path.write_text(json.dumps({"flights": [0, 1, 2], "conflicts": [[0, 1], [1, 2]], "time_limits": [[0, 0], [-7, 0]]}))
    res = cli(
        "solver=pt_icm",
        "solver.num_reads=20",
        "instance=file",
        f"instance.path={path}",
        "discretization.delay_step=3",
        "metrics.bootstrap_resamples=100",
        "embedding.tries=1",
    )
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    m = run.data.metrics
    assert run.data.tags["device_kind"] == "classical" and run.data.params["solver.name"] == "pt_icm"
    assert m["optimal_total_delay"] == m["best_total_delay"] == 6
    assert m["success_probability"] == 1.0
