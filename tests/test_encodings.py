"""The three encodings against their definitions, on every assignment of small cases.

Reference values are worked out independently of atmexp's builder: delays and conflicts evaluated
by loops over the grid, the encodings' states written out from docs/model.md §8, and the QUBO minimum by
dimod's brute-force ExactSolver.
"""

from __future__ import annotations

import itertools

import dimod
import numpy as np
import pytest

from atmexp.exact.delay_maxsat import solve_delays
from atmexp.exact.infeasible import infeasible_minimum
from atmexp.exact.validity import certified_weights, validity_map
from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo
from atmexp.qubo.encodings import ENCODINGS, bit_width
from atmexp.qubo.encodings.binary import Binary
from atmexp.qubo.encodings.domain_wall import DomainWall
from atmexp.qubo.encodings.one_hot import OneHot
from atmexp.standards import DELTA_T_MIN

NAMES = ("one_hot", "domain_wall", "binary")


def states(n):
    return np.array(list(itertools.product([0, 1], repeat=n)), dtype=np.int8)


def conflicts_real(inst, delays):
    return sum(
        lo <= delays[i] - delays[j] <= hi for (i, j), (lo, hi) in zip(inst.conflicts, inst.forbidden_differences())
    )


def by_hand(name, a, nd):
    """The bits of index a, written out from docs/model.md §8 (not from the encoding's code)."""
    if name == "one_hot":
        return tuple(int(l == a) for l in range(nd + 1))
    if name == "domain_wall":
        return tuple(1 if l <= a else 0 for l in range(1, nd + 1))
    return tuple((a >> k) & 1 for k in range(bit_width(nd)))


def test_registry_lists_the_three():
    assert ENCODINGS.names() == ("binary", "domain_wall", "one_hot")


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("nd", [1, 2, 3, 6, 7])
def test_states_decode_and_band_indicators(name, nd):
    enc = ENCODINGS.get(name)()
    bits = enc.bits(0, nd)
    assert len(bits) == {"one_hot": nd + 1, "domain_wall": nd, "binary": bit_width(nd)}[name]
    x = states(len(bits))
    valid, a = enc.decode(x, nd)
    expected = {by_hand(name, v, nd): v for v in range(nd + 1)}
    for row, ok, idx in zip(map(tuple, x), valid, a):
        assert ok == (row in expected)
        assert idx == expected.get(row, -1)
    for v in range(nd + 1):
        assert enc.state(v, nd) == by_hand(name, v, nd)
    # Products as the builder defines them; on valid states every band indicator is [lo <= a <= hi].
    for lo in range(nd + 1):
        for hi in range(lo, nd + 1):
            form = enc.band(0, lo, hi, nd)
            for v in range(nd + 1):
                assignment = dict(zip(bits, by_hand(name, v, nd)))
                value = sum(c * (1 if u is None else _basis(u, assignment)) for u, c in form.items())
                assert value == pytest.approx(float(lo <= v <= hi)), (lo, hi, v)


def _basis(label, assignment):
    """A bit, or a binary product "b[i,0*2]" evaluated as the product of its bits."""
    if label in assignment:
        return assignment[label]
    flight, ks = label[2:-1].split(",")
    return int(all(assignment[f"b[{flight},{k}]"] for k in ks.split("*")))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_valid_assignments_cost_delay_plus_conflicts(name, seed):
    inst = random_instance(
        num_flights=3, num_conflicts=4, time_window=6, max_spread=4, parallel_fraction=0.5, seed=seed
    )
    grid = DelayGrid(delay_step=3, max_delay=9)
    w = PenaltyWeights(encoding=1.5, conflict=0.7, delay=1.3)
    q = build_qubo(inst, grid=grid, weights=w, encoding=ENCODINGS.get(name)())
    for d in itertools.product(grid.values, repeat=3):
        delays = dict(zip(inst.flights, d))
        expected = 1.3 * sum(d) / 9 + 0.7 * conflicts_real(inst, delays)
        assert q.bqm.energy(q.assignment(delays)) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_qubit_counts(name):
    inst = random_instance(num_flights=5, num_conflicts=7, seed=3)
    grid = DelayGrid(delay_step=3, max_delay=18)  # N_d = 6
    q = build_qubo(inst, grid=grid, weights=PenaltyWeights(), encoding=ENCODINGS.get(name)())
    bits = {"one_hot": 7, "domain_wall": 6, "binary": 3}[name]
    assert q.num_logical_qubits == 5 * bits + q.num_ancillas
    assert (q.num_ancillas > 0) == (name == "binary")
    assert q.variables[: 5 * bits] == tuple(v for i in inst.flights for v in q.encoding.bits(i, 6))
    assert set(q.variables) == set(q.bqm.variables)


def test_one_hot_is_the_study_bqm():
    """The one-hot BQM equals, coefficient for coefficient and in the same order, docs/model.md §4 built
    term by term (the builder atmexp had before encodings existed)."""

    def study(inst, grid):
        nd, step = grid.num_steps, grid.delay_step
        linear, quadratic, offset = {}, {}, 0.0
        lab = lambda i, l: f"d[{i},{l}]"  # noqa: E731
        for i in inst.flights:
            offset += 1.0
            for l in range(nd + 1):
                linear[lab(i, l)] = 1.0 * step * l / grid.max_delay - 1.0
            for l in range(nd + 1):
                for m in range(l + 1, nd + 1):
                    quadratic[(lab(i, l), lab(i, m))] = 2.0
        for (i, j), (lo, hi) in zip(inst.conflicts, inst.forbidden_differences()):
            for a in range(nd + 1):
                for b in range(nd + 1):
                    if lo <= step * (a - b) <= hi:
                        quadratic[(lab(i, a), lab(j, b))] = quadratic.get((lab(i, a), lab(j, b)), 0.0) + 1.0
        return dimod.BinaryQuadraticModel(linear, quadratic, offset, dimod.BINARY)

    for seed in range(5):
        inst = random_instance(num_flights=6, num_conflicts=10, seed=seed, parallel_fraction=0.5)
        for step in (3, 6, 9):
            grid = DelayGrid(delay_step=step, max_delay=18)
            ours, ref = build_qubo(inst, grid=grid, weights=PenaltyWeights()).bqm, study(inst, grid)
            assert list(ours.linear.items()) == list(ref.linear.items())
            assert list(ours.quadratic.items()) == list(ref.quadratic.items())
            assert ours.offset == ref.offset


def test_domain_wall_costs_at_most_four_couplers_per_value():
    """Per conflict and value l of the first flight, one product of two differences: ≤ 4 couplers
    per value with a forbidden band, where one-hot needs one per forbidden pair."""
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((-4, 1),))  # B = [-3, 6]
    for step, d_max in ((1, 12), (3, 18), (2, 10)):
        grid = DelayGrid(delay_step=step, max_delay=d_max)
        lo, hi = inst.forbidden_differences()[0]
        values = sum(grid.forbidden_band(l, lo, hi) is not None for l in range(grid.num_steps + 1))
        unit_conflict = PenaltyWeights(encoding=0.0, delay=0.0)
        dw = build_qubo(inst, grid=grid, weights=unit_conflict, encoding=DomainWall()).bqm
        one_hot = build_qubo(inst, grid=grid, weights=unit_conflict).bqm
        dw_couplers = sum(1 for v in dw.quadratic.values() if v)
        assert dw_couplers <= 4 * values
        assert sum(1 for v in one_hot.quadratic.values() if v) == len(grid.forbidden_pairs(lo, hi))
        if step == 1:
            assert dw_couplers < len(grid.forbidden_pairs(lo, hi))  # a wide band: domain wall is cheaper


@pytest.mark.parametrize("seed", range(4))
def test_domain_wall_conflict_bound_on_every_state(seed):
    """f_conflict,k ≥ −(3/2)(P_i + P_j) once a flight is invalid, and ∈ {0, 1} on valid states."""
    rng = np.random.default_rng(seed)
    lo = int(rng.integers(-8, 4))
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((lo, lo + int(rng.integers(0, 5))),))
    grid = DelayGrid(delay_step=1, max_delay=5)
    enc = DomainWall()
    q = build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=0.0, delay=0.0), encoding=enc)
    x = states(len(q.variables))
    conflict = q.bqm.energies((x, list(q.variables)))
    ups = lambda bits: int(np.sum((bits[:-1] == 0) & (bits[1:] == 1)))  # noqa: E731
    for row, c in zip(x, conflict):
        p_i, p_j = ups(row[:5]), ups(row[5:])
        if p_i == p_j == 0:
            assert c in (0.0, 1.0)
        else:
            assert c >= -1.5 * (p_i + p_j) - 1e-12
            if min(p_i, p_j) == 0:
                assert c >= -1.0 - 1e-12


def test_binary_products_are_enforced():
    """A wrong ancilla always costs more than the same index bits with the ancillas at their
    products, on every state (so the ancillas never change the minimum)."""
    inst = Instance(flights=(0, 1), conflicts=((0, 1), (0, 1)), time_limits=((0, 2), (-3, -1)))
    grid = DelayGrid(delay_step=1, max_delay=6)  # N_d = 6: 3 bits, index 7 out of range
    q = build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=0.7, conflict=1.1), encoding=Binary())
    assert q.num_ancillas > 0
    x = states(len(q.variables))
    index = {v: c for c, v in enumerate(q.variables)}
    right = np.ones(len(x), dtype=bool)
    for p, u, v in q.terms.products:
        right &= x[:, index[p]] == x[:, index[u]] * x[:, index[v]]
    energies = q.bqm.energies((x, list(q.variables)))
    bits = [index[v] for b in q.flight_bits for v in b]
    keys = [tuple(row) for row in x[:, bits]]
    best_right = {k: e for k, e, ok in zip(keys, energies, right) if ok}
    assert len(best_right) == 2 ** len(bits)  # one consistent state per index pattern
    for k, e, ok in zip(keys, energies, right):
        if not ok:
            assert e > best_right[k] + 1e-9


def brute_optimum(inst, grid):
    best = None
    for d in itertools.product(grid.values, repeat=inst.num_flights):
        delays = dict(zip(inst.flights, d))
        if conflicts_real(inst, delays) == 0 and (best is None or sum(d) < best):
            best = sum(d)
    return best


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("seed", range(4))
def test_certified_weights_make_the_qubo_minimum_the_delay_optimum(name, seed):
    inst = random_instance(
        num_flights=3, num_conflicts=3 + seed % 2, time_window=6, max_spread=4, parallel_fraction=0.5, seed=10 + seed
    )
    grid = DelayGrid(delay_step=3, max_delay=9)
    enc = ENCODINGS.get(name)()
    cw = certified_weights(inst, grid=grid, encoding=enc)
    assert cw.total_delay == brute_optimum(inst, grid)
    q = build_qubo(inst, grid=grid, weights=cw.weights, encoding=enc)
    ss = dimod.ExactSolver().sample(q.bqm)
    x = ss.record.sample[:, [ss.variables.index(v) for v in q.variables]]
    best = np.isclose(ss.record.energy, ss.record.energy.min(), rtol=0, atol=1e-9)
    decoded = q.decode(x[best])
    assert decoded.feasible.all() and set(decoded.total_delay.tolist()) == {cw.total_delay}


def test_domain_wall_needs_its_weighted_penalty():
    """A flat penalty of 1 per broken wall is not enough at λ = 1: the QUBO minimum then breaks a
    wall (flight 1 has three conflicts), which is why domain wall weights its penalty per flight."""
    inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (1, 2), (1, 2)), time_limits=((-2, -1), (-3, -3), (3, 3)))
    grid = DelayGrid(delay_step=3, max_delay=9)

    class Flat(DomainWall):
        def penalty_weights(self, instance, grid, delta_t):
            return {}

    def minimiser_feasible(enc) -> bool:
        q = build_qubo(inst, grid=grid, weights=PenaltyWeights(), encoding=enc)
        ss = dimod.ExactSolver().sample(q.bqm)
        x = ss.record.sample[:, [ss.variables.index(v) for v in q.variables]]
        return bool(q.decode(x[np.argmin(ss.record.energy)][None, :]).feasible[0])

    assert not minimiser_feasible(Flat())
    assert minimiser_feasible(DomainWall())
    assert DomainWall().penalty_weights(inst, grid, DELTA_T_MIN) == {0: 2.5, 1: 5.5, 2: 4.0}


class BruteParts:
    """E_feas and E_inf over every state, from unit-weight parts built by the encoding itself."""

    def __init__(self, inst, grid, enc):
        self.q = {
            k: build_qubo(inst, grid=grid, weights=PenaltyWeights(**w), encoding=enc)
            for k, w in (
                ("delay", dict(encoding=0.0, conflict=0.0)),
                ("encoding", dict(encoding=1.0, conflict=0.0, delay=0.0)),
                ("conflict", dict(encoding=0.0, conflict=1.0, delay=0.0)),
            )
        }
        q = self.q["delay"]
        x = states(len(q.variables))
        self.terms = {k: p.bqm.energies((x, list(q.variables))) for k, p in self.q.items()}
        feasible = q.decode(x).feasible
        index = {v: c for c, v in enumerate(q.variables)}
        for p, u, v in q.terms.products:  # a wrong ancilla is infeasible too
            feasible &= x[:, index[p]] == x[:, index[u]] * x[:, index[v]]
        self.feasible = feasible

    def energies(self, lam_e, lam_c):
        return self.terms["delay"] + lam_e * self.terms["encoding"] + lam_c * self.terms["conflict"]

    def valid(self, lam_e, lam_c):
        f = self.energies(lam_e, lam_c)
        e_feas, e_inf = f[self.feasible].min(), f[~self.feasible].min()
        return bool(e_inf > e_feas + 1e-9 * max(1.0, abs(e_feas)))


@pytest.mark.parametrize("name", ("domain_wall", "binary"))
def test_infeasible_minimum_and_validity_map_equal_brute_force(name):
    inst = random_instance(num_flights=3, num_conflicts=3, time_window=5, max_spread=3, seed=1)
    grid = DelayGrid(delay_step=3, max_delay=9)
    enc = ENCODINGS.get(name)()
    bf = BruteParts(inst, grid, enc)
    for lam_e, lam_c in ((0.2, 0.3), (1.0, 1.0), (2.5, 0.4), (0.4, 2.5)):
        r = infeasible_minimum(
            build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=lam_e, conflict=lam_c), encoding=enc)
        )
        assert r.energy == pytest.approx(float(bf.energies(lam_e, lam_c)[~bf.feasible].min()), abs=1e-9)
    lams = (0.1, 0.3, 0.6, 1.0, 1.5)
    vm = validity_map(
        inst, grid=grid, encoding=enc, lambdas_encoding=lams, lambdas_conflict=lams, refine_steps=2, exact_steps=2
    )
    assert vm.status == "ok"
    for a, le in enumerate(lams):
        for b, lc in enumerate(lams):
            assert vm.valid[a][b] == bf.valid(le, lc), (le, lc)
    for bp in vm.boundary:
        lo = (bp.invalid, bp.fixed) if bp.axis == "encoding" else (bp.fixed, bp.invalid)
        hi = (bp.valid, bp.fixed) if bp.axis == "encoding" else (bp.fixed, bp.valid)
        assert not bf.valid(*lo) and bf.valid(*hi)
    if name == "domain_wall":
        assert vm.switch_conflict is None  # not monotone in λ_conflict: no exact switch is claimed


def test_every_encoding_reaches_the_same_optimum_as_the_delay_solver():
    inst = random_instance(num_flights=4, num_conflicts=5, time_window=8, max_spread=4, seed=7)
    grid = DelayGrid(delay_step=3, max_delay=18)
    sol = solve_delays(inst, grid=grid)
    for name in NAMES:
        q = build_qubo(inst, grid=grid, weights=PenaltyWeights(), encoding=ENCODINGS.get(name)())
        decoded = q.decode(np.array([[q.assignment(sol.delays)[v] for v in q.variables]]))
        assert decoded.feasible[0] and decoded.total_delay[0] == sol.total_delay
    prints = {
        build_qubo(inst, grid=grid, weights=PenaltyWeights(), encoding=ENCODINGS.get(n)()).fingerprint for n in NAMES
    }
    assert len(prints) == 3  # no cache entry is shared between encodings


def test_conflict_degrees_count_only_conflicts_with_a_term():
    from atmexp.qubo.encodings import conflict_degrees

    # The second conflict forbids d_0 − d_1 ∈ [15, 17]: impossible on {0, ..., 6}.
    inst = Instance(flights=(0, 1), conflicts=((0, 1), (0, 1)), time_limits=((0, 0), (-20, -18)))
    assert conflict_degrees(inst, DelayGrid(delay_step=3, max_delay=6), DELTA_T_MIN) == {0: 1, 1: 1}
    assert isinstance(OneHot(), type(ENCODINGS.get("one_hot")()))
