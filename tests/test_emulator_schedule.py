"""The emulator under anneal schedules: the device's A(s), B(s), the sweeps a schedule becomes,
reverse annealing (initial_state, reinitialize_state), timing, and the dwave-samplers backends."""

from __future__ import annotations

import dimod
import networkx as nx
import numpy as np
import pytest
from test_emulator_behaviour import _bench  # tests/ is on the path (pytest's rootdir-relative import)

from atmexp.schedules.functions import DEVICES, annealing_functions, kelvin_to_ghz
from atmexp.schedules.validate import ScheduleError
from atmexp.solvers.emulator import QpuEmulatorSampler
from atmexp.solvers.emulator.schedule import driver_rate, linear_path, path_of, thermal_sweeps, uniform_sweeps

RING = nx.cycle_graph(8)
KT = kelvin_to_ghz(0.012)
OPTIONS = dict(sweeps_per_us=10.0, kt_ghz=KT, min_sweeps=10)


def frustrated_ring() -> dimod.BinaryQuadraticModel:
    """8 spins on a ring, random ±1 couplings and ±0.3 fields (seeded): a few energy levels."""
    rng = np.random.default_rng(0)
    return dimod.BinaryQuadraticModel(
        {i: 0.3 * float(rng.choice([-1, 1])) for i in RING},
        {e: float(rng.choice([-1, 1])) for e in RING.edges},
        0.0,
        "SPIN",
    )


def energy_shares(ss: dimod.SampleSet) -> dict[float, float]:
    out: dict[float, float] = {}
    for e, c in zip(np.round(ss.record.energy, 6), ss.record.num_occurrences):
        out[float(e)] = out.get(float(e), 0.0) + float(c)
    total = sum(out.values())
    return {e: c / total for e, c in out.items()}


def share_of(ss: dimod.SampleSet, state: dict) -> float:
    hits = sum(
        int(c) for row, c in zip(ss.record.sample, ss.record.num_occurrences) if dict(zip(ss.variables, row)) == state
    )
    return hits / int(ss.record.num_occurrences.sum())


def reverse(s_star: float, pause: float, *, ramp_back: float | None = None) -> list[list[float]]:
    """1 → s* at the steepest allowed slope (1/µs), a pause, then back to 1 (over ``ramp_back`` µs)."""
    down = 1.0 - s_star
    back = down if ramp_back is None else ramp_back
    return [[0.0, 1.0], [down, s_star], [down + pause, s_star], [down + pause + back, 1.0]]


# --- the published functions --------------------------------------------------------------------


@pytest.mark.parametrize("name", list(DEVICES))
def test_tables_load_and_have_the_annealing_shape(name):
    f = annealing_functions(name)
    assert f.s[0] == 0 and f.s[-1] == 1 and np.all(np.diff(f.s) > 0)
    assert f.a[0] > 10 * f.b[0] and f.a[-1] < 1e-3 * f.b[-1]  # driver first, problem last
    assert np.all(np.diff(f.a / f.b) <= 0)  # A/B falls monotonically: one freeze-out


def test_crossings_are_where_the_tables_put_them():
    assert annealing_functions("DW_2000Q_6").s_where_ratio(1.0) == pytest.approx(0.405, abs=0.005)
    assert annealing_functions("DW_2000Q_6").s_where_ratio(0.01) == pytest.approx(0.69, abs=0.01)
    assert annealing_functions("Advantage_system4.1").s_where_ratio(0.01) == pytest.approx(0.58, abs=0.01)
    assert kelvin_to_ghz(0.012) == pytest.approx(0.25, abs=0.001)
    with pytest.raises(ValueError, match="DW_2000Q_6"):
        annealing_functions("DW_2X")


# --- a schedule into sweeps ------------------------------------------------------------------------


def test_thermal_sweeps_follow_b_and_the_driver():
    f = annealing_functions("DW_2000Q_6")
    sw = thermal_sweeps(linear_path(20.0), f, **OPTIONS)
    assert np.allclose(sw.betas, f.B(sw.s) / (2 * KT))  # β = B(s)/(2 k_B T)
    assert np.all(np.diff(sw.t) > 0) and np.all(np.diff(sw.betas) > 0)
    # the sweep density ∝ r(s): the number of sweeps is ρ ∫ r dt
    s = np.linspace(0, 1, 20001)
    assert len(sw) == round(10.0 * 20.0 * np.mean(driver_rate(f, s)))
    # no sweep after freeze-out
    assert sw.s[-1] < f.s_where_ratio(0.005)


def test_a_pause_thermalises_only_before_freeze_out():
    f = annealing_functions("DW_2000Q_6")
    base = thermal_sweeps(path_of([[0, 0], [20, 1]]), f, **OPTIONS)
    early = thermal_sweeps(path_of([[0, 0], [6, 0.3], [26, 0.3], [40, 1]]), f, **OPTIONS)
    late = thermal_sweeps(path_of([[0, 0], [18, 0.9], [38, 0.9], [40, 1]]), f, **OPTIONS)
    at_pause = np.isclose(early.s, 0.3)
    assert at_pause.sum() == pytest.approx(10 * 20 * driver_rate(f, np.array([0.3]))[0], abs=1)
    assert np.allclose(early.betas[at_pause], f.B(0.3) / (2 * KT))
    assert len(late) == len(base)  # 20 µs at s = 0.9 move nothing


def test_reverse_schedule_from_a_frozen_state_has_no_sweeps_and_uniform_sweeps_do():
    f = annealing_functions("DW_2000Q_6")
    assert len(thermal_sweeps(path_of(reverse(0.95, 5.0)), f, **OPTIONS)) == 0
    sw = uniform_sweeps(path_of(reverse(0.95, 5.0)), f, **OPTIONS)
    assert len(sw) == round(10 * (0.05 + 5 + 0.05))
    assert np.allclose(sw.hd, f.A(sw.s) / (2 * KT)) and np.allclose(sw.hp, f.B(sw.s) / (2 * KT))


# --- the sampler's keywords ------------------------------------------------------------------------


def test_properties_and_parameters_name_the_schedule_keywords():
    qpu = QpuEmulatorSampler(RING, seed=0)
    assert qpu.properties["max_anneal_schedule_points"] == 12
    for name in ("anneal_schedule", "initial_state", "reinitialize_state"):
        assert name in qpu.parameters and name in qpu.properties["parameters"]
    assert set(qpu.parameters["anneal_schedule"]) <= set(qpu.properties)


def test_schedules_are_checked_as_on_a_qpu():
    qpu, bqm = QpuEmulatorSampler(RING, seed=0), frustrated_ring()
    with pytest.raises(ValueError, match="mutually exclusive"):
        qpu.sample(bqm, annealing_time=20.0, anneal_schedule=[[0, 0], [20, 1]])
    with pytest.raises(ScheduleError) as err:
        qpu.sample(bqm, anneal_schedule=[[0, 0], [0.5, 1]])
    assert err.value.rule == "duration_range"
    with pytest.raises(ScheduleError) as err:
        qpu.sample(bqm, anneal_schedule=reverse(0.5, 1.0))  # reverse, no initial state
    assert err.value.rule == "initial_state"
    with pytest.raises(ScheduleError) as err:
        qpu.sample(bqm, anneal_schedule=[[0, 0], [20, 1]], initial_state=dict.fromkeys(RING, 1))
    assert err.value.rule == "reverse_start"
    with pytest.raises(ValueError, match="reverse anneal"):
        qpu.sample(bqm, initial_state=dict.fromkeys(RING, 1))
    with pytest.raises(ValueError, match="no value for variable"):
        qpu.sample(bqm, anneal_schedule=reverse(0.5, 1.0), initial_state={0: 1})
    with pytest.raises(ValueError, match="takes"):
        qpu.sample(bqm, anneal_schedule=reverse(0.5, 1.0), initial_state=dict.fromkeys(RING, 0))


def test_annealing_time_alone_is_the_linear_schedule_and_geometric_is_kept_on_request():
    qpu, bqm = QpuEmulatorSampler(RING, seed=0), frustrated_ring()
    a = qpu.sample(bqm, num_reads=50, seed=4, answer_mode="raw")
    b = qpu.sample(bqm, num_reads=50, seed=4, answer_mode="raw", anneal_schedule=[[0, 0], [20, 1]])
    assert np.array_equal(a.record.sample, b.record.sample)  # bit for bit, the same A(s), B(s) sweeps
    assert a.info["emulator"]["beta_schedule"] == b.info["emulator"]["beta_schedule"] == "annealing_functions"
    assert a.info["emulator"]["num_sweeps"] == len(
        thermal_sweeps(linear_path(20), annealing_functions("DW_2000Q_6"), **{**OPTIONS, "sweeps_per_us": 20.0})
    )
    geo = QpuEmulatorSampler(RING, seed=0, beta_schedule="geometric").sample(bqm, num_reads=50, seed=4)
    assert geo.info["emulator"]["beta_schedule"] == "geometric" and geo.info["emulator"]["num_sweeps"] == 400


def test_timing_charges_the_whole_schedule_and_the_reinitialisation():
    bqm = frustrated_ring()
    qpu = QpuEmulatorSampler(RING, seed=0, reinitialize_time_us=7.0)
    fwd = qpu.sample(bqm, num_reads=10, anneal_schedule=[[0, 0], [5, 0.4], [55, 0.4], [60, 1]]).info["timing"]
    assert fwd["qpu_anneal_time_per_sample"] == 60.0
    assert fwd["qpu_sampling_time"] == pytest.approx(10 * (60.0 + 198.4 + 20.54))
    start = dict.fromkeys(RING, 1)
    rev = qpu.sample(bqm, num_reads=10, anneal_schedule=reverse(0.5, 10.0), initial_state=start).info["timing"]
    assert rev["qpu_anneal_time_per_sample"] == pytest.approx(11.0)
    assert rev["qpu_delay_time_per_sample"] == pytest.approx(20.54 + 7.0)
    kept = qpu.sample(
        bqm, num_reads=10, anneal_schedule=reverse(0.5, 10.0), initial_state=start, reinitialize_state=False
    ).info["timing"]
    assert kept["qpu_delay_time_per_sample"] == pytest.approx(20.54)


# --- reverse annealing -----------------------------------------------------------------------------

READS = 4000


def excited_state(bqm: dimod.BinaryQuadraticModel) -> dict:
    """A state one spin flip above the ground state."""
    ground = dict(dimod.ExactSolver().sample(bqm).first.sample)
    ground[0] = -ground[0]
    return ground


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_reverse_to_s_near_one_returns_the_initial_state(kernel):
    """From s* = 0.95, past the 2000Q's freeze-out (A/B < 0.01 from s ≈ 0.69), no read moves: the
    share returned must be 1 up to 4σ of a binomial at p = 0.999 (the bound "nearly every read")."""
    bqm, start = frustrated_ring(), excited_state(frustrated_ring())
    ss = QpuEmulatorSampler(RING, seed=1, kernel=kernel).sample(
        bqm, num_reads=READS, anneal_schedule=reverse(0.95, 20.0), initial_state=start
    )
    assert share_of(ss, start) >= 0.999 - 4 * np.sqrt(0.999 * 0.001 / READS)
    assert ss.info["emulator"]["reverse_anneal"] and ss.info["emulator"]["reinitialize_state"]


def test_reverse_to_low_s_gives_the_forward_distribution():
    """From s* = 0.2 with a long pause the initial state is forgotten; then the way back to 1 is
    that of a forward anneal with the same pause and ramp, so each energy level's share must agree
    within 4σ of the difference of two binomial shares of READS reads each."""
    bqm, start = frustrated_ring(), excited_state(frustrated_ring())
    qpu = QpuEmulatorSampler(RING, seed=2)
    rev = qpu.sample(bqm, num_reads=READS, anneal_schedule=reverse(0.2, 20.0, ramp_back=16.0), initial_state=start)
    fwd = qpu.sample(bqm, num_reads=READS, anneal_schedule=[[0, 0], [0.8, 0.2], [20.8, 0.2], [36.8, 1.0]])
    a, b = energy_shares(rev), energy_shares(fwd)
    assert share_of(rev, start) < 0.5 * max(a.values())  # the initial state is not what comes back
    for e in set(a) | set(b):
        p = (a.get(e, 0.0) + b.get(e, 0.0)) / 2
        assert abs(a.get(e, 0.0) - b.get(e, 0.0)) <= 4 * np.sqrt(2 * p * (1 - p) / READS) + 1e-12, e


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_reinitialize_state_false_chains_the_reads(kernel):
    """A ferromagnetic ring without cluster moves, from all +1 to s* = 0.2: each read flips only
    some spins. Reinitialised, every read starts from +1 and the mean magnetisation stays
    positive; chained, the reads wander between the two ground states, so the chain's mean
    magnetisation is well below that. A BINARY model takes 0/1 initial states."""
    ferro = dimod.BinaryQuadraticModel({}, {e: -1.0 for e in RING.edges}, 0.0, "SPIN")
    qpu = QpuEmulatorSampler(RING, seed=3, cluster_moves=False, kernel=kernel)
    kw = dict(num_reads=400, anneal_schedule=reverse(0.2, 1.0), initial_state=dict.fromkeys(RING, 1), answer_mode="raw")
    fresh = qpu.sample(ferro, **kw).record.sample.mean()
    chained = qpu.sample(ferro, reinitialize_state=False, **kw).record.sample.mean()
    assert fresh > 0.5 and chained < fresh - 0.3
    binary = qpu.sample(
        dimod.BinaryQuadraticModel({}, {e: -1.0 for e in RING.edges}, 0.0, "BINARY"),
        num_reads=20,
        anneal_schedule=reverse(0.95, 1.0),
        initial_state=dict.fromkeys(RING, 1),
    )
    assert set(binary.record.sample.ravel().tolist()) == {1}


# --- the dwave-samplers backends -------------------------------------------------------------------


@pytest.mark.parametrize("dynamics", ["svmc", "svmc_tf", "sqa"])
def test_backends_find_the_ground_state(dynamics):
    bqm = frustrated_ring()
    ground = dimod.ExactSolver().sample(bqm).first.energy
    ss = QpuEmulatorSampler(RING, seed=5, dynamics=dynamics).sample(bqm, num_reads=300)
    assert ss.first.energy == pytest.approx(ground)
    assert ss.info["emulator"]["dynamics"] == dynamics and ss.info["emulator"]["num_sweeps"] == 400  # 20/µs
    assert ss.info["timing"]["qpu_anneal_time_per_sample"] == 20.0


def test_svmc_tf_freezes_where_plain_svmc_does_not():
    """SVMC-TF's angle moves shrink with A/B, so from s* = 0.95 it returns the initial state;
    plain SVMC's uniform angle moves relax an excited spin even there (docs/emulator.md)."""
    bqm, start = frustrated_ring(), excited_state(frustrated_ring())
    kw = dict(num_reads=500, anneal_schedule=reverse(0.95, 5.0), initial_state=start)
    tf = QpuEmulatorSampler(RING, seed=6, dynamics="svmc_tf").sample(bqm, **kw)
    plain = QpuEmulatorSampler(RING, seed=6, dynamics="svmc").sample(bqm, **kw)
    assert share_of(tf, start) > 0.95 and share_of(plain, start) < 0.5


def test_unknown_dynamics_lists_the_allowed_ones():
    with pytest.raises(ValueError, match="svmc_tf"):
        QpuEmulatorSampler(RING, dynamics="quantum")


# --- Boixo et al.'s instance (bench/emulator_behaviour.py part h) -----------------------------------


def test_signature_instance_has_16_clustered_and_one_isolated_ground_state():
    import dwave_networkx as dnx

    bench = _bench()
    bqm = bench.signature_instance()
    chimera = dnx.chimera_graph(1)
    assert all(chimera.has_edge(u, v) for u, v in bqm.quadratic)  # native: one cell, no chains
    ex = dimod.ExactSolver().sample(bqm)
    ground = ex.lowest()
    assert ground.first.energy == -8.0 and len(ground) == 17
    core = [ground.variables.index(q) for q in bench.SIGNATURE_CORE]
    clustered = np.all(ground.record.sample[:, core] == -1, axis=1)
    assert clustered.sum() == 16
    assert np.all(ground.record.sample[~clustered] == 1)  # the isolated state: every spin +1
    r = bench.signature_ratio(ground)  # one read of each ground state
    assert r["p_isolated"] == pytest.approx(1 / 17) and r["ratio"] == pytest.approx(1.0)
