"""The departure-delay QUBO against hand-worked energies and a from-the-definition evaluation."""

from __future__ import annotations

import itertools

import dimod
import numpy as np
import pytest

from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo, c_max
from atmexp.qubo.model import label

PAIR = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
GRID = DelayGrid(delay_step=3, max_delay=6)


def onehot(q, delays):
    return q.assignment(delays)


@pytest.mark.parametrize(
    "delays,energy",
    [({0: 0, 1: 0}, 1.0), ({0: 0, 1: 3}, 0.5), ({0: 3, 1: 0}, 0.5), ({0: 6, 1: 6}, 3.0), ({0: 6, 1: 0}, 1.0)],
)
def test_hand_worked_valid_assignments(delays, energy):
    q = build_qubo(PAIR, grid=GRID, weights=PenaltyWeights())
    assert q.bqm.energy(onehot(q, delays)) == pytest.approx(energy)


def test_hand_worked_broken_encoding():
    q = build_qubo(PAIR, grid=GRID, weights=PenaltyWeights())
    zeros = {v: 0 for v in q.bqm.variables}
    assert q.bqm.energy(zeros) == pytest.approx(2.0)  # two empty flights: encoding 1 + 1
    # flight 0 has l=0 and l=1 on, flight 1 has l=0: encoding 1, delay 3/6, conflict x00·x10 = 1
    x = dict(zeros, **{label(0, 0): 1, label(0, 1): 1, label(1, 0): 1})
    assert q.bqm.energy(x) == pytest.approx(2.5)


def test_hand_worked_minutes_and_weights():
    q = build_qubo(PAIR, grid=GRID, weights=PenaltyWeights(encoding=2, conflict=5, delay=1, delay_scale="minutes"))
    assert q.bqm.energy(onehot(q, {0: 0, 1: 3})) == pytest.approx(3.0)
    assert q.bqm.energy(onehot(q, {0: 0, 1: 0})) == pytest.approx(5.0)
    assert q.bqm.energy({v: 0 for v in q.bqm.variables}) == pytest.approx(4.0)


def test_parallel_conflict_forbidden_band():
    # (Δmin, Δmax) = (-4, 1): B = [-3, 6]; on {0,3,6} only d1 - d0 = 6 is free
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((-4, 1),))
    q = build_qubo(inst, grid=GRID, weights=PenaltyWeights())
    free = [(a, b) for a in GRID.values for b in GRID.values if q.bqm.energy(onehot(q, {0: a, 1: b})) < 1 + (a + b) / 6]
    assert free == [(0, 6)]


def f_from_definition(inst, grid, w, x):
    """f evaluated straight from docs/model.md §4 (loops, no dimod)."""
    nd, step = grid.num_steps, grid.delay_step
    unit = grid.max_delay if w.delay_scale == "normalized" else 1
    f_delay = sum(step * l * x[(i, l)] for i in inst.flights for l in range(nd + 1)) / unit
    f_enc = sum((sum(x[(i, l)] for l in range(nd + 1)) - 1) ** 2 for i in inst.flights)
    f_conf = 0
    for (i, j), (lo, hi) in zip(inst.conflicts, inst.forbidden_differences()):
        for a in range(nd + 1):
            for b in range(nd + 1):
                if lo <= step * (a - b) <= hi:
                    f_conf += x[(i, a)] * x[(j, b)]
    return w.delay * f_delay + w.encoding * f_enc + w.conflict * f_conf


@pytest.mark.parametrize("seed", [3, 4])
def test_every_assignment_matches_definition(seed):
    inst = random_instance(
        num_flights=3, num_conflicts=4, time_window=6, max_spread=4, parallel_fraction=0.5, seed=seed
    )
    grid = DelayGrid(delay_step=3, max_delay=9)
    w = PenaltyWeights(encoding=1.5, conflict=0.7, delay=1.3)
    q = build_qubo(inst, grid=grid, weights=w)
    keys = [(i, l) for i in inst.flights for l in range(grid.num_steps + 1)]
    assert q.bqm.num_variables == len(keys) == 12
    bits = np.array(list(itertools.product([0, 1], repeat=len(keys))), dtype=np.int8)
    energies = q.bqm.energies((bits, [label(*k) for k in keys]))
    expected = [f_from_definition(inst, grid, w, dict(zip(keys, row))) for row in bits]
    np.testing.assert_allclose(energies, expected, rtol=1e-12, atol=1e-12)


def test_several_conflicts_of_one_pair_add_up():
    inst = Instance(flights=(0, 1), conflicts=((0, 1), (0, 1)), time_limits=((0, 0), (0, 0)))
    q = build_qubo(inst, grid=GRID, weights=PenaltyWeights())
    assert q.bqm.energy(onehot(q, {0: 0, 1: 0})) == pytest.approx(2.0)


def test_ising_offset_converts_exactly():
    q = build_qubo(PAIR, grid=GRID, weights=PenaltyWeights())
    x = onehot(q, {0: 0, 1: 3})
    s = {v: 2 * b - 1 for v, b in x.items()}
    assert q.bqm.spin.energy(s) == pytest.approx(q.bqm.energy(x), abs=1e-12)


def test_c_max_hand_computed():
    bqm = dimod.BinaryQuadraticModel({"a": 0.5, "b": -2.0, "c": 0.0}, {("a", "b"): 1.0, ("b", "c"): -3.0}, 0, "SPIN")
    assert c_max(bqm) == pytest.approx(4.0)  # h: 2/0.5 = 4, J: 3/1 = 3; the zero h is ignored
    # BINARY x_a x_b → SPIN: h_a = h_b = 1/4, J = 1/4
    assert c_max(dimod.BinaryQuadraticModel({}, {("a", "b"): 1.0}, 0, "BINARY")) == pytest.approx(1.0)


def test_decode_flags_encoding_and_conflicts():
    q = build_qubo(PAIR, grid=GRID, weights=PenaltyWeights())
    rows = [onehot(q, {0: 0, 1: 3}), onehot(q, {0: 0, 1: 0}), {v: 0 for v in q.variables}]
    x = np.array([[r[v] for v in q.variables] for r in rows])
    d = q.decode(x)
    assert d.encoding_ok.tolist() == [True, True, False]
    assert d.feasible.tolist() == [True, False, False]
    assert d.total_delay.tolist() == [3, -1, -1]
