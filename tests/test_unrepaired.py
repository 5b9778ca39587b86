"""p without chain-break repair (``success_probability_unrepaired``) and ``intact_fraction``:
hand-built raw physical reads whose shares are known, the emulator end to end, and the fig14/fig16
figures drawing both curves."""

from __future__ import annotations

import math

import dimod
import networkx as nx
import numpy as np
import pytest
from conftest import FAST

from atmexp.data.study import study_statistics
from atmexp.instances.generator import random_instance
from atmexp.metrics.evaluate import Bootstrap, evaluate
from atmexp.plots.aggregate.annealing import fig14_jf_sweep, fig16_success_vs_cmax
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.solvers.embedded import reunembed, sample_embedded
from atmexp.solvers.sampling import Samples

BOOT = Bootstrap(resamples=50)


@pytest.fixture(scope="module")
def tiny():
    """Two flights, delays {0, 6}: four logical variables with a unique optimum (found by brute
    force), chains of length 2 but for the last variable (length 1)."""
    inst = random_instance(num_flights=2, num_conflicts=1, seed=0)
    q = build_qubo(inst, grid=DelayGrid(delay_step=6, max_delay=6), weights=PenaltyWeights())
    exact = dimod.ExactSolver().sample(q.bqm)
    e_min = float(exact.first.energy)
    optima = [s for s, e in exact.data(["sample", "energy"]) if math.isclose(e, e_min)]
    assert len(optima) == 1
    variables = list(q.variables)
    chains = {v: (2 * k, 2 * k + 1) for k, v in enumerate(variables[:-1])}
    chains[variables[-1]] = (2 * len(variables) - 2,)
    return q, e_min, dict(optima[0]), chains


def energy(q, logical: dict) -> float:
    return float(q.bqm.energy(logical))


def physical(chains, logical: dict, *, broken: str | None = None) -> dict:
    """Spins of the chains' qubits for a BINARY logical state; ``broken``: that variable's chain
    disagrees (first qubit +1, second -1)."""
    out = {}
    for v, chain in chains.items():
        for qubit in chain:
            out[qubit] = 2 * logical[v] - 1
        if v == broken:
            out[chain[0]], out[chain[1]] = +1, -1
    return out


@pytest.fixture(scope="module")
def reads(tiny):
    """Raw reads (SPIN, physical) with their occurrences and what each should count as."""
    q, e_min, opt, chains = tiny
    v0, v2 = list(chains)[0], list(chains)[2]
    non_opt = dict(opt, **{v0: 1 - opt[v0]})  # one variable off the optimum: not optimal
    assert energy(q, non_opt) > e_min
    # broken chain on v0 in an otherwise optimal state: repair picks the better value, the optimum
    assert min(energy(q, dict(opt, **{v0: b})) for b in (0, 1)) == pytest.approx(e_min)
    # broken chain on v2 in a state already off the optimum at v0: neither value is optimal
    assert all(energy(q, dict(non_opt, **{v2: b})) > e_min + 1e-9 for b in (0, 1))
    rows = [  # (physical sample, occurrences, intact, optimal unrepaired, optimal after repair)
        (physical(chains, opt), 3, True, True, True),
        (physical(chains, opt, broken=v0), 2, False, False, True),
        (physical(chains, non_opt), 4, True, False, False),
        (physical(chains, non_opt, broken=v2), 1, False, False, False),
    ]
    return rows


def raw_sampleset(rows) -> dimod.SampleSet:
    labels = sorted(rows[0][0])
    return dimod.SampleSet.from_samples(
        ([[r[0][v] for v in labels] for r in rows], labels),
        dimod.SPIN,
        energy=np.zeros(len(rows)),
        num_occurrences=[r[1] for r in rows],
    )


def shares(rows, total: int) -> tuple[float, float, float]:
    """(intact, unrepaired p, repaired p) counted by hand from the rows' labels."""
    return tuple(sum(r[1] for r in rows if r[k]) / total for k in (2, 3, 4))


@pytest.mark.parametrize("method", ["minimize_energy", "discard"])
def test_hand_built_reads_give_the_hand_counted_shares(tiny, reads, method):
    q, e_min, _, chains = tiny
    raw = raw_sampleset(reads)
    total = 12  # 10 reads came back of 12 requested: the missing two count as failures
    logical = reunembed(raw, q.bqm, chains, chain_break=method)
    samples = Samples(
        logical,
        "hand",
        "simulated",
        total,
        wall_s=1.0,
        time_per_read_us=20.0,
        t99_basis="anneal_time",
        raw=raw,
        chains=chains,
    )
    m = evaluate(q, e_min, samples, bootstrap=BOOT)
    intact, unrepaired, repaired = shares(reads, total)
    assert (intact, unrepaired, repaired) == pytest.approx((7 / 12, 3 / 12, 5 / 12))
    assert m.values["intact_fraction"] == pytest.approx(intact)
    assert m.values["success_probability_unrepaired"] == pytest.approx(unrepaired)
    # minimize_energy repairs the broken optimal read; discard drops it (then p is the unrepaired p)
    assert m.values["success_probability"] == pytest.approx(repaired if method == "minimize_energy" else unrepaired)
    assert m.tags["unrepaired"].startswith("raw reads")


class FixedReads(dimod.Sampler, dimod.Structured):
    """A structured device that returns the given raw reads whatever it is programmed with."""

    def __init__(self, rows, nodes):
        self.rows = rows
        self._graph = nx.complete_graph(nodes)

    @property
    def nodelist(self):
        return sorted(self._graph.nodes)

    @property
    def edgelist(self):
        return sorted(self._graph.edges)

    @property
    def properties(self):
        return {}

    @property
    def parameters(self):
        return {"num_reads": []}

    def sample(self, bqm, num_reads=1, **kw):
        labels = sorted(bqm.variables)
        samples = [[r[0][v] for v in labels] for r in self.rows]
        return dimod.SampleSet.from_samples(
            (samples, labels),
            dimod.SPIN,
            energy=bqm.energies((samples, labels)),
            num_occurrences=[r[1] for r in self.rows],
        )


def test_through_the_embedding_composite(tiny, reads):
    """The same reads as a device's answer through FixedEmbeddingComposite (sample_embedded)."""
    q, e_min, _, chains = tiny
    qubits = sorted(qb for c in chains.values() for qb in c)
    out = sample_embedded(
        q.bqm, FixedReads(reads, qubits), chains=chains, chain_strength=1.0, chain_break="minimize_energy", num_reads=10
    )
    samples = Samples(
        out.logical,
        "hand",
        "simulated",
        10,
        wall_s=1.0,
        time_per_read_us=20.0,
        t99_basis="anneal_time",
        raw=out.raw,
        chains=chains,
    )
    m = evaluate(q, e_min, samples, bootstrap=BOOT).values
    intact, unrepaired, repaired = shares(reads, 10)
    assert m["intact_fraction"] == pytest.approx(intact)
    assert m["success_probability_unrepaired"] == pytest.approx(unrepaired)
    assert m["success_probability"] == pytest.approx(repaired)


def test_chains_of_one_qubit_keep_the_raw_reads_physical(tiny, reads):
    """Every chain one qubit (a two-flight instance can embed so): dwave-system relabels such a
    sample set in place when it unembeds; the raw reads kept must still carry the qubits' labels,
    and with nothing to break every read is intact, so both p are the hand-counted optimal share."""
    q, e_min, opt, _ = tiny
    chains = {v: (10 + k,) for k, v in enumerate(q.variables)}
    v0 = list(chains)[0]
    rows = [(physical(chains, opt), 3), (physical(chains, dict(opt, **{v0: 1 - opt[v0]})), 7)]
    out = sample_embedded(
        q.bqm,
        FixedReads(rows, sorted(c[0] for c in chains.values())),
        chains=chains,
        chain_strength=1.0,
        chain_break="minimize_energy",
        num_reads=10,
    )
    assert sorted(out.raw.variables) == sorted(c[0] for c in chains.values())
    samples = Samples(
        out.logical,
        "hand",
        "simulated",
        10,
        wall_s=1.0,
        time_per_read_us=20.0,
        t99_basis="anneal_time",
        raw=out.raw,
        chains=chains,
    )
    m = evaluate(q, e_min, samples, bootstrap=BOOT).values
    assert m["intact_fraction"] == 1.0
    assert m["success_probability_unrepaired"] == pytest.approx(0.3)
    assert m["success_probability"] == pytest.approx(0.3)


def test_no_reads_intact_and_no_reference(tiny, reads):
    q, e_min, _, chains = tiny
    broken = [r for r in reads if not r[2]]
    raw = raw_sampleset(broken)
    samples = Samples(
        reunembed(raw, q.bqm, chains, chain_break="minimize_energy"),
        "hand",
        "simulated",
        3,
        wall_s=1.0,
        time_per_read_us=20.0,
        t99_basis="anneal_time",
        raw=raw,
        chains=chains,
    )
    m = evaluate(q, e_min, samples, bootstrap=BOOT).values
    assert m["intact_fraction"] == 0.0 and m["success_probability_unrepaired"] == 0.0
    assert m["success_probability"] == pytest.approx(2 / 3)
    m = evaluate(q, None, samples, bootstrap=BOOT).values  # no reference: no p of either kind
    assert m["intact_fraction"] == 0.0 and "success_probability_unrepaired" not in m


def test_logical_solver_logs_nan(tiny):
    q, e_min, opt, _ = tiny
    logical = dimod.SampleSet.from_samples_bqm(opt, q.bqm)
    samples = Samples(logical, "sa", "classical", 1, wall_s=1.0, time_per_read_us=1.0, t99_basis="wall_time_per_read")
    m = evaluate(q, e_min, samples, bootstrap=BOOT)
    assert m.values["success_probability"] == 1.0 and m.values["chain_break_fraction"] == 0.0
    assert math.isnan(m.values["success_probability_unrepaired"]) and math.isnan(m.values["intact_fraction"])
    assert m.tags["unrepaired"].startswith("not applicable")


def test_emulator_run_and_its_replay_log_unrepaired_p(cli):
    """No emulator sample values are assumed: only the relations between the metrics."""
    res = cli(*FAST)
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    m = run.data.metrics
    assert 0.0 <= m["success_probability_unrepaired"] <= m["success_probability"]
    assert 0.0 <= m["intact_fraction"] <= 1.0
    assert m["success_probability_unrepaired"] <= m["intact_fraction"]
    if m["chain_break_fraction"] == 0.0:
        assert m["intact_fraction"] == 1.0
    assert run.data.tags["unrepaired"].startswith("raw reads")
    # replay re-unembeds the raw reads: with discard, p is the unrepaired p of the original run
    res = cli(
        "task=replay",
        f"task.run_id={run.info.run_id}",
        "embedding.chain_break=discard",
        "metrics.bootstrap_resamples=50",
    )
    assert res.returncode == 0, res.stderr
    (replay,) = [r for r in cli.runs() if r.info.run_id != run.info.run_id]
    r = replay.data.metrics
    assert r["success_probability"] == pytest.approx(m["success_probability_unrepaired"])
    assert r["success_probability_unrepaired"] == pytest.approx(m["success_probability_unrepaired"])
    assert r["intact_fraction"] == pytest.approx(m["intact_fraction"])


# ----------------------------------------------------------------------------- figures


def _row(fp, strength, p, pu, *, c_max=5.0, intact=0.5, cbf=0.1):
    return {
        "status": "FINISHED",
        "instance_fingerprint": fp,
        "discretization.delay_step": "6",
        "embedding.chain_strength": str(strength),
        "success_probability": p,
        "success_probability_unrepaired": pu,
        "intact_fraction": intact,
        "chain_break_fraction": cbf,
        "c_max": c_max,
        "num_flights": 5.0,
    }


def test_fig14_draws_both_curves(tmp_path):
    # two embeddings per J_F; at the weakest J_F the repaired p is the largest, unrepaired p the smallest
    rows = [
        _row("a", 0.125, 0.62, 0.05, intact=0.1, cbf=0.53),
        _row("a", 0.125, 0.30, 0.02),
        _row("a", 0.5, 0.40, 0.35),
        _row("a", 0.5, 0.20, 0.15),
        _row("a", 1.0, 0.10, 0.10),
        _row("a", 1.0, 0.05, 0.05),
    ]
    out = fig14_jf_sweep(rows, study=study_statistics(), options={}, fetch=None, out=tmp_path / "f.png")
    table = {e["j_f"]: e for e in out.tables["fig14_curves"]}
    assert sorted(table) == [-1.0, -0.5, -0.125]
    assert table[-0.125]["p_max"] == 0.62 and table[-0.125]["p_unrepaired_max"] == 0.05
    assert table[-0.125]["p_unrepaired_of_p_max"] == 0.05 and table[-0.125]["chain_break_fraction_of_p_max"] == 0.53
    assert table[-0.5]["p_median"] == pytest.approx(0.30) and table[-0.5]["p_unrepaired_median"] == pytest.approx(0.25)
    assert out.metrics["jf_opt"] == -0.125 and out.metrics["jf_opt_interior"] == 0.0
    assert out.metrics["jf_opt_unrepaired"] == -0.5 and out.metrics["jf_opt_unrepaired_interior"] == 1.0
    assert out.metrics["p_unrepaired_at_jf_opt"] == 0.05
    assert (tmp_path / "f.png").stat().st_size > 0
    # runs without the metric (older runs): the repaired curve alone, no unrepaired metrics
    old = [{k: v for k, v in r.items() if k != "success_probability_unrepaired"} for r in rows]
    out = fig14_jf_sweep(old, study=study_statistics(), options={}, fetch=None, out=tmp_path / "g.png")
    assert "jf_opt_unrepaired" not in out.metrics and out.metrics["jf_opt"] == -0.125
    assert all(math.isnan(e["p_unrepaired_max"]) for e in out.tables["fig14_curves"])


def test_fig14_plots_the_unrepaired_lines(tmp_path, monkeypatch):
    """The figure itself carries both series (the lines drawn on the axes)."""
    import matplotlib.pyplot as plt

    drawn = {}
    original = plt.Axes.plot

    def spy(self, *args, **kw):
        drawn[kw.get("label")] = list(args[1]) if len(args) > 1 else None
        return original(self, *args, **kw)

    monkeypatch.setattr(plt.Axes, "plot", spy)
    rows = [_row("a", 0.25, 0.5, 0.1), _row("a", 1.0, 0.2, 0.2)]
    fig14_jf_sweep(rows, study=study_statistics(), options={}, fetch=None, out=tmp_path / "f.png")
    assert drawn["max over embeddings (the study's)"] == [0.2, 0.5]
    assert drawn["max, unrepaired (chains intact)"] == [0.2, 0.1]
    assert drawn["median, unrepaired"] == [0.2, 0.1]


def test_fig16_best_over_jf_for_both(tmp_path):
    rows = [
        _row("a", 0.25, 0.50, 0.05, c_max=4.0),
        _row("a", 1.0, 0.30, 0.25, c_max=10.0),
        _row("b", 0.25, 0.10, 0.00, c_max=28.0),
        _row("b", 1.0, 0.05, 0.04, c_max=40.0),
    ]
    out = fig16_success_vs_cmax(
        rows, study=study_statistics(), options={"precision_limit": 30}, fetch=None, out=tmp_path / "g.png"
    )
    points = {e["instance_fingerprint"]: e for e in out.tables["fig16_points"]}
    assert (points["a"]["p"], points["a"]["p_unrepaired_same_run"], points["a"]["p_unrepaired"]) == (0.50, 0.05, 0.25)
    assert (points["a"]["c_max"], points["a"]["c_max_unrepaired"]) == (4.0, 10.0)
    assert points["b"]["j_f_unrepaired"] == -1.0
    assert out.metrics["p_median_below_half_limit"] == 0.50 and out.metrics["p_median_near_limit"] == 0.10
    assert out.metrics["p_unrepaired_median_below_half_limit"] == 0.25
    assert out.metrics["p_unrepaired_median_near_limit"] == 0.04
