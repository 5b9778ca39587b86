"""The emulator's rotor dynamics (``dynamics=rotor``, atmexp/solvers/emulator/kernel_rotor.py):
its stationary distribution, its freeze-out, the quantum signature, and what it refuses."""

from __future__ import annotations

import dimod
import dwave_networkx as dnx
import numpy as np
import pytest

# tests/ is on the path (pytest's rootdir-relative import)
from test_emulator_behaviour import _bench
from test_emulator_schedule import RING, frustrated_ring

from atmexp.solvers.emulator import EmulatorSettings, QpuEmulatorSampler
from atmexp.solvers.emulator import kernel_rotor as rotor
from atmexp.solvers.emulator.compiled import anneal_compiled
from atmexp.solvers.emulator.model import order_model


def test_angle_tables_are_cos_and_abs_sin():
    k = np.arange(rotor.STEPS)
    assert np.abs(rotor.COS - np.cos(2 * np.pi * k / rotor.STEPS)).max() < 2e-7
    assert np.abs(rotor.SIN - np.abs(np.sin(2 * np.pi * k / rotor.STEPS))).max() < 2e-7
    assert rotor.SIN[0] == rotor.SIN[128] == rotor.COS[64] == rotor.COS[192] == 0
    assert list(rotor.SPIN[[0, 63, 64, 65, 191, 192, 193]]) == [1, 1, 1, -1, -1, -1, 1]


def _three_rotors():
    """Qubits 0–1 a ferromagnetic chain (J = −1), qubit 2 coupled to both, fields on all."""
    h = np.array([0.3, -0.2, 0.5])
    u, v, j = np.array([0, 0, 1]), np.array([1, 2, 2]), np.array([-1.0, 0.4, -0.3])
    return h, u, v, j


def _exact_spin_shares(h, u, v, j, hp, hd) -> np.ndarray:
    """P(sign pattern) of e^{−E} over all 256³ discretised angles (module docstring of
    kernel_rotor), patterns indexed by Σ_i [spin_i = +1]·2^i."""
    c = rotor.COS.astype(np.float64)
    s = rotor.SIN.astype(np.float64)
    k = np.arange(rotor.STEPS)
    c0, c1, c2 = np.meshgrid(c, c, c, indexing="ij", sparse=True)
    s0, s1, s2 = np.meshgrid(s, s, s, indexing="ij", sparse=True)
    cs = (c0, c1, c2)
    E = hp * (sum(h[i] * cs[i] for i in range(3)) + sum(j[e] * cs[u[e]] * cs[v[e]] for e in range(3)))
    logw = -E + hd * (s0 + s1 + s2)
    w = np.exp(logw - logw.max())
    up = (rotor.SPIN[k] == 1).astype(int)
    pattern = up[:, None, None] + 2 * up[None, :, None] + 4 * up[None, None, :]
    out = np.bincount(pattern.ravel(), weights=w.ravel(), minlength=8)
    return out / out.sum()


@pytest.mark.parametrize("hp, hd", [(1.0, 0.5), (0.6, 1.2)])
def test_fixed_fields_sample_the_rotor_boltzmann_distribution(hp, hd):
    """At fixed H_p, H_d (a window of 64 steps and reflections at rate 1/2; or every angle and
    every reflection), long runs from random angles must give each of the 8 answers with its
    exact probability, within 5σ of a binomial share: a wrong acceptance or an asymmetric move
    shifts them by far more."""
    h, u, v, j = _three_rotors()
    settings = EmulatorSettings(noise_h_sigma=0.0, noise_j_sigma=0.0, dynamics="rotor")
    model = order_model(
        [0, 1, 2], h, u, v, j, scale=1.0, chains_idx=[np.array([0, 1])], settings=settings, colour=False
    )
    assert model.num_clusters == 1
    reads, sweeps = 20_000, 300
    states, _ = anneal_compiled(
        model,
        num_reads=reads,
        betas=np.full(sweeps, hp),
        driver=np.full(sweeps, hd),
        settings=settings,
        seq=np.random.SeedSequence(11),
        num_threads=1,
    )
    order = [model.labels.index(q) for q in (0, 1, 2)]
    up = (states[:, order] == 1).astype(int)
    seen = np.bincount(up[:, 0] + 2 * up[:, 1] + 4 * up[:, 2], minlength=8) / reads
    want = _exact_spin_shares(h, u, v, j, hp, hd)
    assert np.all(np.abs(seen - want) <= 5 * np.sqrt(want * (1 - want) / reads) + 1e-4), (seen, want)


def _run_kernel(h, u, v, j, clusters, hp, hd, *, reads=16_384, sweeps=300, seed=3):
    """The rotor kernel called directly (no noise, one programming): final angles (n × reads)."""
    from atmexp.solvers.emulator import kernel_numba as kern

    n = len(h)
    packed = kern.pack(n, u, v, clusters)
    index = [packed[k] for k in ("ptr", "nbr", "eid", "deg", "cptr", "members", "iptr", "inbr", "ieid", "free")]
    rng = np.random.default_rng(seed)
    gens = [rng.integers(1, 2**32, reads, dtype=np.uint64).astype(np.uint32) for _ in range(4)]
    K = rng.integers(0, rotor.STEPS, (n, reads)).astype(np.int32)
    S = np.zeros((n + 1, reads), np.float32)
    S[:n] = rotor.COS[K]
    H = np.repeat(np.asarray(h, np.float32)[:, None], reads, axis=1)
    J = np.append(np.asarray(j, np.float32), np.float32(0))[None, :]
    seg = np.array([0, reads], np.int64)
    rotor.anneal_rotor(
        S, K, H, J, seg, *index, np.full(sweeps, hp), np.full(sweeps, hd), *gens, np.zeros((3, reads), np.float32)
    )
    assert np.array_equal(S[:n], rotor.COS[K])  # the cosines kept in step with the angles
    return K


@pytest.mark.parametrize("hp, hd", [(1.0, 0.5), (2.0, 0.3), (0.6, 1.2)])
def test_kernel_samples_the_joint_angle_distribution(hp, hd):
    """A two-rotor chain (J = −0.8) with fields: the final angles, in 8 bins per rotor (64 joint
    bins), must have the exact e^{−E} probabilities within 5σ. This sees the driver term, which
    the answers' signs barely do (halving it fails here)."""
    h, u, v, j = np.array([0.4, -0.1]), np.array([0]), np.array([1]), np.array([-0.8])
    K = _run_kernel(h, u, v, j, [np.array([0, 1])], hp, hd)
    bins = rotor.STEPS // 8
    seen = np.bincount((K[0] // bins) * 8 + K[1] // bins, minlength=64) / K.shape[1]
    c, s = rotor.COS.astype(float), rotor.SIN.astype(float)
    logw = -hp * (h[0] * c[:, None] + h[1] * c[None, :] + j[0] * c[:, None] * c[None, :]) + hd * (
        s[:, None] + s[None, :]
    )
    w = np.exp(logw - logw.max())
    want = w.reshape(8, bins, 8, bins).sum(axis=(1, 3)).ravel() / w.sum()
    assert np.all(np.abs(seen - want) <= 5 * np.sqrt(want * (1 - want) / K.shape[1]) + 1e-4), np.abs(seen - want).max()


def test_rotor_finds_the_ground_state_and_records_its_dynamics():
    bqm = frustrated_ring()
    ground = dimod.ExactSolver().sample(bqm).first.energy
    ss = QpuEmulatorSampler(RING, seed=5, dynamics="rotor").sample(bqm, num_reads=300)
    assert ss.first.energy == pytest.approx(ground)
    info = ss.info["emulator"]
    assert info["dynamics"] == "rotor" and info["num_sweeps"] == 400 and info["device_kind"] == "simulated"
    again = QpuEmulatorSampler(RING, seed=5, dynamics="rotor", num_threads=2).sample(bqm, num_reads=300)
    assert np.array_equal(ss.record.sample, again.record.sample)  # the seed alone fixes the samples


def test_rotor_freezes_late_in_a_reverse_anneal():
    """From s* = 0.95 (A/B ≈ 10^-4 on the 2000Q) no rotor moves and no chain turns over: every
    read returns an excited initial state; from s* = 0.3 most reads leave it."""
    bqm = frustrated_ring()
    ex = dimod.ExactSolver().sample(bqm)
    start = dict(zip(ex.variables, ex.record.sample[np.argsort(ex.record.energy)[3]]))
    qpu = QpuEmulatorSampler(RING, seed=6, dynamics="rotor")

    def returned(s_star):
        down = 1.0 - s_star
        ss = qpu.sample(
            bqm,
            num_reads=500,
            anneal_schedule=[[0, 1], [down, s_star], [down + 5, s_star], [2 * down + 5, 1]],
            initial_state=start,
            answer_mode="raw",
        )
        return np.mean([dict(zip(ss.variables, row)) == start for row in ss.record.sample])

    assert returned(0.95) == 1.0
    assert returned(0.3) < 0.5


def test_rotor_suppresses_the_isolated_ground_state_of_boixo_et_al():
    """Boixo et al.'s instance (bench/emulator_behaviour.py part h) on the 2000Q schedule: the
    rotor dynamics returns the isolated ground state far less often than the mean clustered one
    (hardware: about 0.3 of it), where dwave-samplers' SA returns it as often (ratio ≈ 1)."""
    from dwave.samplers import SimulatedAnnealingSampler

    bench = _bench()
    bqm = bench.signature_instance()
    ss = QpuEmulatorSampler(dnx.chimera_graph(1), seed=2024, dynamics="rotor").sample(
        bqm, num_reads=3000, anneal_schedule=[[0.0, 0.0], [20.0, 1.0]]
    )
    sa = SimulatedAnnealingSampler().sample(bqm, num_reads=3000, seed=2024)
    assert bench.signature_ratio(ss)["ratio"] < 0.25
    assert bench.signature_ratio(sa)["ratio"] > 0.75


@pytest.mark.parametrize(
    "settings, named", [({"kernel": "numpy"}, "kernel=numba"), ({"noise_refresh": "read"}, "noise_refresh")]
)
def test_rotor_refuses_what_it_cannot_run(settings, named):
    with pytest.raises(ValueError, match=named):
        EmulatorSettings(dynamics="rotor", **settings)
