"""Validity maps against brute force (every assignment of ≤ 18 qubits), box shape, thresholds."""

from __future__ import annotations

import dimod
import pytest

from atmexp.exact.infeasible import infeasible_minimum
from atmexp.exact.validity import _box_shaped, certified_weights, validity_map
from atmexp.instances import Instance
from atmexp.instances.generator import random_instance
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo

LAMBDAS = (0.1, 0.3, 0.5, 0.7, 1.0, 1.5)


class BruteForce:
    """Every assignment's (f_delay, f_encoding, f_conflict), enumerated once by dimod.ExactSolver."""

    def __init__(self, inst: Instance, grid: DelayGrid):
        parts = {
            name: build_qubo(inst, grid=grid, weights=PenaltyWeights(**w))
            for name, w in (
                ("delay", dict(encoding=0.0, conflict=0.0, delay=1.0)),
                ("encoding", dict(encoding=1.0, conflict=0.0, delay=0.0)),
                ("conflict", dict(encoding=0.0, conflict=1.0, delay=0.0)),
            )
        }
        q = parts["delay"]
        ss = dimod.ExactSolver().sample(q.bqm)
        samples = ss.record.sample[:, [ss.variables.index(v) for v in q.variables]]
        self.terms = {k: p.bqm.energies((samples, list(q.variables))) for k, p in parts.items()}
        self.feasible = q.decode(samples).feasible

    def valid(self, lam_e: float, lam_c: float) -> bool:
        """Valid iff every minimiser of f is feasible."""
        f = self.terms["delay"] + lam_e * self.terms["encoding"] + lam_c * self.terms["conflict"]
        if not self.feasible.any():
            return False
        e_feas, e_inf = f[self.feasible].min(), f[~self.feasible].min()
        return bool(e_inf > e_feas + 1e-9 * max(1.0, abs(e_feas)))


def brute_validity(inst: Instance, grid: DelayGrid, lam_e: float, lam_c: float) -> bool:
    return BruteForce(inst, grid).valid(lam_e, lam_c)


@pytest.mark.parametrize("seed", range(3))
def test_map_equals_brute_force(seed):
    inst = random_instance(num_flights=3, num_conflicts=3, time_window=5, max_spread=3, seed=seed)
    grid = DelayGrid(delay_step=3, max_delay=15)  # 3 flights × 6 values = 18 qubits
    vm = validity_map(
        inst, grid=grid, lambdas_encoding=LAMBDAS, lambdas_conflict=LAMBDAS, refine_steps=2, exact_steps=2, workers=1
    )
    assert vm.status == "ok"
    bf = BruteForce(inst, grid)
    for a, le in enumerate(LAMBDAS):
        for b, lc in enumerate(LAMBDAS):
            assert vm.valid[a][b] == bf.valid(le, lc), (le, lc)
    for bp in vm.boundary:  # refined points agree with brute force too
        args = (bp.invalid, bp.fixed) if bp.axis == "encoding" else (bp.fixed, bp.invalid)
        assert not bf.valid(*args)
        args = (bp.valid, bp.fixed) if bp.axis == "encoding" else (bp.fixed, bp.valid)
        assert bf.valid(*args)
        if bp.switch is not None:  # exact: invalid at the switch, valid just above
            at = (bp.switch, bp.fixed) if bp.axis == "encoding" else (bp.fixed, bp.switch)
            above = (bp.switch + 1e-7, bp.fixed) if bp.axis == "encoding" else (bp.fixed, bp.switch + 1e-7)
            assert not bf.valid(*at) and bf.valid(*above)


def test_single_conflict_thresholds_are_exact_and_the_region_a_box():
    # D* = 3 minutes: E_feas = 3/6. Breaking the encoding (the delayed flight with no bit set)
    # costs λ_e, accepting the conflict at zero delay costs λ_c: both switch at exactly 1/2 = Δd/d_max.
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
    grid = DelayGrid(delay_step=3, max_delay=6)
    vm = validity_map(inst, grid=grid, lambdas_encoding=LAMBDAS, lambdas_conflict=LAMBDAS, refine_steps=3, workers=2)
    assert vm.feasible_energy == pytest.approx(0.5)
    assert vm.box_shaped is True
    assert vm.switch_encoding == pytest.approx(0.5) and vm.switch_conflict == pytest.approx(0.5)
    assert vm.threshold_encoding == pytest.approx(0.5 + 0.2 / 8) and vm.threshold_encoding_invalid == pytest.approx(0.5)
    # the tie at exactly 1/2 is invalid: one minimiser breaks a constraint
    assert not brute_validity(inst, grid, 0.5, 1.0) and brute_validity(inst, grid, 0.5 + 1e-6, 1.0)
    m = infeasible_minimum(build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=0.5, conflict=1.0)))
    assert m.energy == pytest.approx(0.5) and m.encoding_violations == 1


def test_box_shape_detection_on_hand_built_maps():
    box = [[False, False, False], [False, True, True], [False, True, True]]
    assert _box_shaped(box) is True
    diagonal = [[False, False, True], [False, True, True], [True, True, True]]
    assert _box_shaped(diagonal) is False
    assert _box_shaped([[None, True], [True, True]]) is None


def test_infeasible_grid_gives_an_all_invalid_map():
    inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    vm = validity_map(
        inst, grid=DelayGrid(delay_step=18, max_delay=18), lambdas_encoding=(1.0, 2.0), lambdas_conflict=(1.0, 2.0)
    )
    assert vm.status == "infeasible" and not any(v for row in vm.valid for v in row)


def test_certified_weights_are_valid_and_just_above_the_bound():
    inst = random_instance(num_flights=3, num_conflicts=3, time_window=4, max_spread=3, seed=4)
    grid = DelayGrid(delay_step=3, max_delay=9)
    cw = certified_weights(inst, grid=grid)
    assert cw.status == "optimal"
    step_energy = 3 / 9
    assert cw.weights.encoding == pytest.approx(cw.optimum_energy + 0.01 * step_energy)
    assert brute_validity(inst, grid, cw.weights.encoding, cw.weights.conflict)
    minutes = certified_weights(inst, grid=grid, delay_scale="minutes", margin=0.5)
    assert minutes.weights.conflict == pytest.approx(minutes.total_delay + 1.5)
    with pytest.raises(ValueError):
        certified_weights(inst, grid=grid, margin=0.0)


@pytest.mark.parametrize("seed", range(3))
def test_infeasible_minimum_at_large_weights_equals_brute_force(seed):
    # The stratified RC2 of infeasible_minimum vs enumeration, where plain RC2 was slowest (λ ≥ 2.5).
    inst = random_instance(num_flights=3, num_conflicts=3, time_window=5, max_spread=3, seed=20 + seed)
    grid = DelayGrid(delay_step=3, max_delay=15)
    bf = BruteForce(inst, grid)
    for lam_e, lam_c in ((2.5, 2.5), (3.0, 0.7), (0.3, 4.0)):
        f = bf.terms["delay"] + lam_e * bf.terms["encoding"] + lam_c * bf.terms["conflict"]
        q = build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=lam_e, conflict=lam_c))
        r = infeasible_minimum(q)
        assert r.status == "optimal"
        assert r.energy == pytest.approx(float(f[~bf.feasible].min()), abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_bound_shortcut_and_solve_agree_with_brute_force(seed):
    # Both paths of infeasible_minimum: the candidate attaining min(λ_e, λ_c), and the RC2 solve.
    from atmexp.exact.infeasible import _bound_attained

    inst = random_instance(num_flights=3, num_conflicts=2 + seed % 2, time_window=4, max_spread=3, seed=40 + seed)
    grid = DelayGrid(delay_step=3, max_delay=12)
    bf = BruteForce(inst, grid)
    paths = set()
    for lam_e, lam_c in ((0.2, 0.3), (1.0, 1.0), (2.5, 2.5), (3.0, 0.4), (0.4, 3.0)):
        f = bf.terms["delay"] + lam_e * bf.terms["encoding"] + lam_c * bf.terms["conflict"]
        q = build_qubo(inst, grid=grid, weights=PenaltyWeights(encoding=lam_e, conflict=lam_c))
        paths.add(_bound_attained(q, 0.0) is not None)
        r = infeasible_minimum(q)
        assert r.status == "optimal"
        assert r.energy == pytest.approx(float(f[~bf.feasible].min()), abs=1e-9)
        assert r.energy == pytest.approx(float(q.bqm.energy(r.sample)), abs=1e-9)
        assert r.encoding_violations + r.conflict_violations >= 1
    assert True in paths  # the shortcut fires somewhere on this grid
