"""The QPU emulator: sampler conformance, control path (auto-scale, noise), dynamics, timing."""

from __future__ import annotations

import dimod
import dimod.testing
import dwave_networkx as dnx
import networkx as nx
import numpy as np
import pytest
from dwave.samplers import SimulatedAnnealingSampler
from dwave.system import FixedEmbeddingComposite
from dwave.system.testing import MockDWaveSampler

from atmexp.embedding.chain_breaks import chain_break_method
from atmexp.embedding.minor import find_embedding, source_graph
from atmexp.exact import solve_delays
from atmexp.exact.reference import reference_from_delays
from atmexp.instances.generator import random_instance
from atmexp.metrics.success import is_optimal
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.solvers.emulator import QpuEmulatorSampler, auto_scale_factor

CHIMERA = dnx.chimera_graph(2)  # 32 qubits, bipartite
QUIET = dict(noise_h_sigma=0.0, noise_j_sigma=0.0)


def random_bqm(graph: nx.Graph, *, seed: int, vartype=dimod.SPIN, density: float = 1.0) -> dimod.BinaryQuadraticModel:
    rng = np.random.default_rng(seed)
    edges = [e for e in graph.edges if rng.random() < density]
    nodes = sorted({v for e in edges for v in e})
    return dimod.BinaryQuadraticModel(
        {v: rng.uniform(-1, 1) for v in nodes}, {e: rng.uniform(-1, 1) for e in edges}, rng.uniform(-1, 1), vartype
    )


def hit_rate(ss: dimod.SampleSet, energy: float) -> float:
    occ = ss.record.num_occurrences
    return float(occ[np.isclose(ss.record.energy, energy)].sum() / occ.sum())


def test_sampler_conformance():
    qpu = QpuEmulatorSampler(CHIMERA, seed=0)
    dimod.testing.assert_sampler_api(qpu)
    dimod.testing.assert_structured_api(qpu)
    assert qpu.properties["topology"] == {"type": "chimera", "shape": [2, 2, 4]}
    assert qpu.properties["h_range"] == [-2.0, 2.0] and qpu.properties["j_range"] == [-1.0, 1.0]
    for vartype in (dimod.SPIN, dimod.BINARY):
        bqm = random_bqm(CHIMERA, seed=1, vartype=vartype, density=0.7)
        ss = qpu.sample(bqm, num_reads=50, seed=3)
        dimod.testing.assert_sampleset_energies(ss, bqm)
        assert ss.vartype is vartype and ss.record.num_occurrences.sum() == 50
    # The default sample_ising / sample_qubo mixins work too.
    ss = qpu.sample_ising({0: 1.0}, {(0, 4): -0.5}, num_reads=5, seed=1)
    dimod.testing.assert_sampleset_energies(ss, dimod.BinaryQuadraticModel.from_ising({0: 1.0}, {(0, 4): -0.5}))


def test_non_bipartite_hardware_and_precision_info():
    from atmexp.qubo.ising import c_max

    graph = dnx.pegasus_graph(2)
    qpu = QpuEmulatorSampler(graph, seed=0)
    assert qpu.properties["topology"] == {"type": "pegasus", "shape": [2]}
    bqm = random_bqm(graph, seed=8, density=0.5)
    ss = qpu.sample(bqm, num_reads=20, seed=1)
    dimod.testing.assert_sampleset_energies(ss, bqm)
    info = ss.info["emulator"]
    assert info["sweep_order"] == "sequential"
    numpy_info = QpuEmulatorSampler(graph, seed=0, kernel="numpy").sample(bqm, num_reads=20, seed=1).info["emulator"]
    assert numpy_info["num_spin_colours"] > 2 and numpy_info["sweep_order"] == "colour classes"
    assert info["c_max_programmed"] == pytest.approx(c_max(bqm))  # C_max is scale-invariant
    assert info["noise_to_min_coefficient"] == pytest.approx(
        (1 / 30) / min(info["min_abs_h_programmed"], info["min_abs_j_programmed"])
    )


def test_empty_model_and_raw_answer_mode():
    qpu = QpuEmulatorSampler(CHIMERA, seed=0)
    ss = qpu.sample(dimod.BinaryQuadraticModel("SPIN"), num_reads=3)
    assert len(ss.variables) == 0
    raw = qpu.sample(random_bqm(CHIMERA, seed=2), num_reads=7, seed=1, answer_mode="raw")
    assert len(raw) == 7 and set(raw.record.num_occurrences) == {1}


def test_rejects_what_the_hardware_lacks():
    qpu = QpuEmulatorSampler(CHIMERA, seed=0)
    with pytest.raises(ValueError, match="coupler"):
        qpu.sample(dimod.BinaryQuadraticModel({}, {(0, 1): 1.0}, 0.0, "SPIN"))  # same-side pair: no coupler
    with pytest.raises(ValueError, match="qubit"):
        qpu.sample(dimod.BinaryQuadraticModel({999: 1.0}, {}, 0.0, "SPIN"))
    with pytest.raises(ValueError):
        qpu.sample(dimod.BinaryQuadraticModel({0: 3.0}, {}, 0.0, "SPIN"), auto_scale=False)
    with pytest.raises(ValueError):
        qpu.sample(dimod.BinaryQuadraticModel({0: 1.0}, {}, 0.0, "SPIN"), annealing_time=0.1)
    with pytest.raises(TypeError):
        qpu.sample(dimod.BinaryQuadraticModel({0: 1.0}, {}, 0.0, "SPIN"), no_such_parameter=1)


def test_deterministic_given_seed():
    qpu = QpuEmulatorSampler(CHIMERA)
    bqm = random_bqm(CHIMERA, seed=4)
    a = qpu.sample(bqm, num_reads=40, seed=11, answer_mode="raw")
    b = qpu.sample(bqm, num_reads=40, seed=11, answer_mode="raw")
    c = qpu.sample(bqm, num_reads=40, seed=12, answer_mode="raw")
    assert np.array_equal(a.record.sample, b.record.sample)
    assert not np.array_equal(a.record.sample, c.record.sample)
    # A constructor seed makes a sequence of unseeded calls reproducible.
    s1, s2 = QpuEmulatorSampler(CHIMERA, seed=5), QpuEmulatorSampler(CHIMERA, seed=5)
    for _ in range(2):
        assert np.array_equal(
            s1.sample(bqm, num_reads=10, answer_mode="raw").record.sample,
            s2.sample(bqm, num_reads=10, answer_mode="raw").record.sample,
        )


@pytest.mark.parametrize("refresh", ["read", "programming", "call"])
def test_noise_modes_are_deterministic_and_differ_from_noiseless(refresh):
    bqm = random_bqm(CHIMERA, seed=9)
    qpu = QpuEmulatorSampler(
        CHIMERA, noise_refresh=refresh, reads_per_programming=10, batch_size=8, noise_h_sigma=0.5, noise_j_sigma=0.5
    )
    a, b = (qpu.sample(bqm, num_reads=30, seed=4, annealing_time=2.0, answer_mode="raw") for _ in range(2))
    assert np.array_equal(a.record.sample, b.record.sample)
    quiet = QpuEmulatorSampler(CHIMERA, batch_size=8, **QUIET).sample(
        bqm, num_reads=30, seed=4, annealing_time=2.0, answer_mode="raw"
    )
    assert not np.array_equal(a.record.sample, quiet.record.sample)


def test_energies_are_those_of_the_original_model():
    qpu = QpuEmulatorSampler(CHIMERA, seed=0, noise_h_sigma=0.3, noise_j_sigma=0.3)
    bqm = random_bqm(CHIMERA, seed=6, vartype=dimod.BINARY)
    bqm.scale(7.5)  # forces a non-trivial auto-scale factor
    ss = qpu.sample(bqm, num_reads=30, seed=2)
    assert ss.info["emulator"]["auto_scale_factor"] != 1.0
    np.testing.assert_allclose(ss.record.energy, bqm.energies((ss.record.sample, ss.variables)))


def test_auto_scale_factor():
    qpu = QpuEmulatorSampler(CHIMERA, seed=0)
    ss = qpu.sample(dimod.BinaryQuadraticModel({0: 4.0}, {(0, 4): 0.5}, 0.0, "SPIN"), num_reads=2)
    assert ss.info["emulator"]["auto_scale_factor"] == pytest.approx(0.5)
    ss = qpu.sample(dimod.BinaryQuadraticModel({0: 0.5}, {(0, 4): -3.0}, 0.0, "SPIN"), num_reads=2)
    assert ss.info["emulator"]["auto_scale_factor"] == pytest.approx(1 / 3)
    assert auto_scale_factor(np.array([-1.0]), np.array([0.25]), h_range=(-2, 2), j_range=(-1, 1)) == 2.0
    assert auto_scale_factor(np.zeros(2), np.zeros(0), h_range=(-2, 2), j_range=(-1, 1)) == 1.0
    ss = qpu.sample(dimod.BinaryQuadraticModel({0: 0.5}, {}, 0.0, "SPIN"), num_reads=2, auto_scale=False)
    assert ss.info["emulator"]["auto_scale_factor"] == 1.0


def test_timing_model():
    qpu = QpuEmulatorSampler(
        CHIMERA,
        seed=0,
        readout_time_us=100.0,
        delay_between_reads_us=20.0,
        programming_time_us=9000.0,
        programming_thermalization_us=1000.0,
    )
    ss = qpu.sample(random_bqm(CHIMERA, seed=7), num_reads=25, annealing_time=50.0)
    t = ss.info["timing"]
    assert t["qpu_anneal_time_per_sample"] == 50.0
    assert t["qpu_sampling_time"] == pytest.approx(25 * (50.0 + 100.0 + 20.0))
    assert t["qpu_programming_time"] == pytest.approx(10000.0)
    assert t["qpu_access_time"] == pytest.approx(10000.0 + t["qpu_sampling_time"])
    t = qpu.sample(
        random_bqm(CHIMERA, seed=7), num_reads=2, readout_thermalization=5.0, programming_thermalization=0.0
    ).info["timing"]
    assert t["qpu_delay_time_per_sample"] == 25.0 and t["qpu_programming_time"] == 9000.0
    info = ss.info["emulator"]
    assert info["device_kind"] == "simulated"
    assert info["noise_realisations_h"] == 25 and info["noise_realisations_j"] == 1  # 100 reads per programming
    # the 50 µs linear anneal through the 2000Q's A(s), B(s): 20 sweeps/µs times ∫ A/(A + B) dt
    assert info["num_sweeps"] == 388 and info["beta_schedule"] == "annealing_functions"
    assert info["settings"]["noise_h_sigma"] == pytest.approx(1 / 30)


def boltzmann(bqm: dimod.BinaryQuadraticModel, beta: float) -> dict:
    ex = dimod.ExactSolver().sample(bqm)
    w = np.exp(-beta * (ex.record.energy - ex.record.energy.min()))
    return {tuple(s): p for s, p in zip(ex.record.sample, w / w.sum())}


@pytest.mark.parametrize(
    "graph, settings",
    [
        (nx.cycle_graph(4), QUIET),  # bipartite, shared-coupling (CSR) path
        (nx.complete_graph(3), QUIET),  # odd cycle: three colours
        (nx.cycle_graph(4), dict(noise_h_sigma=1e-9, noise_j_sigma=1e-9, noise_refresh="read")),  # edge products
        (nx.cycle_graph(4), dict(noise_h_sigma=1e-9, noise_j_sigma=1e-9, reads_per_programming=500)),
        (nx.cycle_graph(4), dict(noise_h_sigma=1e-9, noise_j_sigma=1e-9, noise_refresh="call")),
    ],
)
def test_fixed_temperature_samples_boltzmann(graph, settings):
    """At constant β the moves (single-spin and cluster) sample exp(−β H) of the programmed problem."""
    beta = 1.0
    # Edge (0, 1) is the strongest ferromagnet: a two-qubit cluster, as a chain would be.
    quad = {e: (-1.0 if e == (0, 1) else 0.4) for e in graph.edges}
    bqm = dimod.BinaryQuadraticModel({0: 0.3, 1: -0.2, 2: 0.5}, quad, 0.0, "SPIN")
    qpu = QpuEmulatorSampler(
        graph, beta_schedule="geometric", beta_range=(beta, beta), min_sweeps=30, sweeps_per_us=0.01, seed=0, **settings
    )
    ss = qpu.sample(bqm, num_reads=6000, seed=1)
    assert ss.info["emulator"]["num_clusters"] == 1
    want = boltzmann(bqm, beta)  # exact coefficients are within hardware range: scale 1
    assert ss.info["emulator"]["auto_scale_factor"] == 1.0
    got = {tuple(s): n / 6000 for s, n in zip(ss.record.sample, ss.record.num_occurrences)}
    for state, p in want.items():
        assert abs(got.get(state, 0.0) - p) < 0.025, (state, got.get(state, 0.0), p)


def ferromagnet_with_field(seed: int) -> dimod.BinaryQuadraticModel:
    """Frustration-free: gauge-transformed ferromagnet on 16 qubits (unique ground state)."""
    g = dnx.chimera_graph(2, 2, 2)  # 16 qubits
    rng = np.random.default_rng(seed)
    gauge = {v: rng.choice([-1, 1]) for v in g.nodes}
    quad = {(u, v): -rng.uniform(0.5, 1.0) * gauge[u] * gauge[v] for u, v in g.edges}
    lin = {v: -0.2 * gauge[v] for v in g.nodes}
    return dimod.BinaryQuadraticModel(lin, quad, 0.0, "SPIN")


def test_noiseless_finds_the_ground_state_and_noise_hurts():
    g = dnx.chimera_graph(2, 2, 2)
    bqm = ferromagnet_with_field(3)
    ground = dimod.ExactSolver().sample(bqm).first.energy
    quiet = QpuEmulatorSampler(g, seed=0, **QUIET).sample(bqm, num_reads=500, seed=1)
    assert hit_rate(quiet, ground) > 0.9
    loud = QpuEmulatorSampler(g, seed=0, noise_h_sigma=1.0, noise_j_sigma=1.0).sample(bqm, num_reads=500, seed=1)
    assert hit_rate(loud, ground) < 0.5 * hit_rate(quiet, ground)


def test_chains_given_explicitly_match_the_couplings():
    bqm = ferromagnet_with_field(4)
    g = dnx.chimera_graph(2, 2, 2)
    qpu = QpuEmulatorSampler(g, seed=0)
    pairs = [[0, 2], [1, 3]]
    ss = qpu.sample(bqm, num_reads=5, seed=1, chains=pairs)
    assert ss.info["emulator"]["num_clusters"] == 2 and ss.info["emulator"]["clusters_from"] == "chains"
    with pytest.raises(ValueError):
        qpu.sample(bqm, num_reads=1, chains=[[0, 2], [2, 3]])


@pytest.fixture(scope="module")
def one_hot_embedded():
    inst = random_instance(num_flights=6, num_conflicts=8, seed=2)
    grid = DelayGrid(delay_step=6, max_delay=18)
    q = build_qubo(inst, grid=grid, weights=PenaltyWeights())
    ref = reference_from_delays(q, solve_delays(inst, grid=grid))
    target = dnx.chimera_graph(6)
    emb = find_embedding(
        source_graph(q.bqm.quadratic, q.bqm.variables), target, target_name="chimera_6", tries=1, timeout_s=20, seed=1
    )
    assert emb.ok and ref.certified
    return q, ref, target, dict(emb.chains)


def p_embedded(child, q, ref, chains, reads: int) -> float:
    spin = q.bqm.spin
    ss = FixedEmbeddingComposite(child, embedding=chains).sample(
        spin,
        num_reads=reads,
        chain_strength=1.0,
        chain_break_method=chain_break_method("minimize_energy", spin, chains),
    )
    return float(ss.record.num_occurrences[is_optimal(ss.record.energy, ref.energy)].sum()) / reads


def test_under_fixed_embedding_beats_single_spin_annealing(one_hot_embedded):
    q, ref, target, chains = one_hot_embedded
    qpu = QpuEmulatorSampler(target, topology_type="chimera", topology_shape=(6, 6, 4), seed=3)
    p_emulator = p_embedded(qpu, q, ref, chains, reads=500)
    sweeps = qpu.num_sweeps(20.0)
    sa = MockDWaveSampler(
        nodelist=sorted(target.nodes),
        edgelist=sorted(target.edges),
        topology_type="chimera",
        topology_shape=[6, 6, 4],
        substitute_sampler=SimulatedAnnealingSampler(),
        substitute_kwargs={"num_sweeps": sweeps, "seed": 3},
        parameter_warnings=False,
    )
    p_sa = p_embedded(sa, q, ref, chains, reads=500)
    assert p_emulator > 0.05
    assert p_emulator > 4 * p_sa


@pytest.mark.parametrize("refresh", ["programming", "read", "call"])
def test_samples_do_not_depend_on_threads_or_batching(refresh):
    # Every read has its own random streams, so batches and threads only change the speed.
    bqm = random_bqm(CHIMERA, seed=3)
    kw = dict(noise_refresh=refresh, reads_per_programming=7, noise_h_sigma=0.2, noise_j_sigma=0.2)
    runs = [
        QpuEmulatorSampler(CHIMERA, num_threads=t, batch_size=b, **kw).sample(
            bqm, num_reads=45, seed=8, annealing_time=2.0, answer_mode="raw"
        )
        for t, b in ((1, 128), (2, 8), (2, 13))
    ]
    for other in runs[1:]:
        assert np.array_equal(runs[0].record.sample, other.record.sample)
    assert runs[1].info["emulator"]["threads"] == 2 and runs[0].info["emulator"]["kernel"] == "numba"


def test_samples_do_not_depend_on_programmings_per_kernel_call(monkeypatch):
    # Several programmings share one kernel call, each with its own couplings over its own lanes;
    # one per call must give the same samples, and so must a call per batch of padded lanes.
    import atmexp.solvers.emulator.compiled as compiled
    from atmexp.solvers.emulator import EmulatorSettings

    bqm = random_bqm(CHIMERA, seed=5)
    kw = dict(reads_per_programming=9, noise_h_sigma=0.2, noise_j_sigma=0.3)
    runs = []
    for per_call in (1, 3, 100):
        monkeypatch.setattr(compiled, "GROUP_BATCHES", per_call)
        runs.append(
            QpuEmulatorSampler(CHIMERA, num_threads=2, **kw)
            .sample(bqm, num_reads=80, seed=2, annealing_time=2.0, answer_mode="raw")
            .record.sample
        )
    assert all(np.array_equal(runs[0], other) for other in runs[1:])
    assert len(compiled._groups(compiled._batches(80, EmulatorSettings(**kw)), threads=2, per_read=False)) == 2
    assert not np.array_equal(runs[0][:40], runs[0][40:])


def test_compiled_kernel_agrees_with_the_numpy_reference(one_hot_embedded):
    # The same Markov chain with other random streams: p agrees within the reads' binomial error.
    q, ref, target, chains = one_hot_embedded
    reads = 4000
    p = {
        kernel: p_embedded(QpuEmulatorSampler(target, seed=5, kernel=kernel), q, ref, chains, reads=reads)
        for kernel in ("numba", "numpy")
    }
    sd = np.sqrt(p["numpy"] * (1 - p["numpy"]) / reads * 2)
    assert 0.05 < p["numpy"] < 0.95
    assert abs(p["numba"] - p["numpy"]) < 4 * sd, p


def test_unknown_kernel_lists_the_allowed_ones():
    with pytest.raises(ValueError, match="allowed values: numba, numpy"):
        QpuEmulatorSampler(CHIMERA, kernel="fortran")


@pytest.mark.parametrize("low", [-1, 0])
def test_histogram_is_numpys_unique_of_rows(low):
    from atmexp.solvers.emulator.rows import histogram as _histogram

    rng = np.random.default_rng(3)
    for width in (1, 7, 8, 9, 61):
        rows = rng.choice(np.array([low, 1], np.int8), size=(12, width))
        states = rows[rng.integers(0, 12, 400)]
        first, counts = _histogram(states)
        want, want_first, want_counts = np.unique(states, axis=0, return_index=True, return_counts=True)
        assert np.array_equal(states[first], want) and np.array_equal(counts, want_counts)
        assert np.array_equal(first, want_first)
    first, counts = _histogram(np.zeros((5, 0), np.int8))
    assert first.tolist() == [0] and counts.tolist() == [5]


def test_fma32_rounds_once():
    """(1 + 2^-12)² − 1 = 2^-11 + 2^-24 exactly, which float32 holds; rounding the product first
    (to 1 + 2^-11, a tie to even) loses the 2^-24."""
    from atmexp._numba import fma32, numba

    @numba.njit
    def fused(a, b, c):
        return fma32(a, b, c)

    a, one = np.float32(1 + 2.0**-12), np.float32(1.0)
    assert fused(a, a, -one) == np.float32(2.0**-11 + 2.0**-24)
    assert a * a - one == np.float32(2.0**-11)


@pytest.mark.parametrize("vartype", ["SPIN", "BINARY"])
def test_samples_come_in_sorted_label_order_with_their_own_energies(vartype):
    # The compiled path computes energies, histogram keys and dimod's label order per batch in
    # the worker threads; the sample set must be the one dimod would build from the reads.
    rng = np.random.default_rng(11)
    names = {v: f"q{k:03d}" for v, k in zip(CHIMERA.nodes, rng.permutation(CHIMERA.number_of_nodes()))}
    graph = nx.relabel_nodes(CHIMERA, names)
    order = list(graph.nodes)
    rng.shuffle(order)
    bqm = dimod.BinaryQuadraticModel(vartype)
    for v in order:
        bqm.add_variable(v, rng.uniform(-1, 1))
    for a, b in graph.edges:
        bqm.add_quadratic(a, b, rng.uniform(-1, 1))
    sampler = QpuEmulatorSampler(graph, num_threads=2, batch_size=16)
    raw = sampler.sample(bqm, num_reads=300, seed=4, annealing_time=1.0, answer_mode="raw")
    hist = sampler.sample(bqm, num_reads=300, seed=4, annealing_time=1.0)
    for ss in (raw, hist):
        assert list(ss.variables) == sorted(order)
        assert set(np.unique(ss.record.sample)) <= set(dimod.as_vartype(vartype).value)
        assert np.array_equal(ss.record.energy, bqm.energies((ss.record.sample, ss.variables)))
    counts: dict[bytes, int] = {}
    for row in raw.record.sample:
        counts[row.tobytes()] = counts.get(row.tobytes(), 0) + 1
    assert len(counts) < 300  # some reads repeat, so the histogram aggregates
    assert {row.tobytes(): int(k) for row, k in zip(hist.record.sample, hist.record.num_occurrences)} == counts
    assert np.all(np.diff(hist.record.energy) >= 0)
