"""Parts (e)-(g) of bench/emulator_behaviour.py on small instances: pauses, reverse anneals and the
best pause point by |J_F| under the emulator's A(s), B(s) dynamics (docs/emulator.md)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
READS = 3000
SEED = 11


def _bench():
    path = ROOT / "bench" / "emulator_behaviour.py"
    spec = importlib.util.spec_from_file_location("emulator_behaviour", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench():
    return _bench()


@pytest.fixture(scope="module")
def day_instance(bench):
    """The shipped day's component with 7 flights and 13 conflicts at d_max = 18 (28 logical
    qubits, embedded on chimera_c16), prepared as the bench prepares its instances."""
    _, insts = bench.instances(bench.DEFAULT_DAY)
    (inst,) = [i for i in insts if (i.num_flights, i.num_conflicts) == (7, 13)]
    prep = bench.prepare((inst, 60.0))
    assert prep.chains and prep.reference is not None
    return prep


def sigma(a: float, b: float, n: int = READS) -> float:
    """Standard error of the difference of two binomial shares of n reads each."""
    return float(np.sqrt(a * (1 - a) / n + b * (1 - b) / n))


def run(bench, prep, **kw):
    return bench.success(prep, chain_strength=1.0, mode="absolute", reads=READS, settings={}, seed=SEED, **kw)


def test_schedules_are_those_of_the_schedule_group(bench):
    # pause: (0, 0), (s_p T, s_p), (s_p T + t_p, s_p), (T + t_p, 1); reverse: r = (1 - s*) T
    assert bench.pause_schedule(0.5, 40.0) == [(0.0, 0.0), (10.0, 0.5), (50.0, 0.5), (60.0, 1.0)]
    assert bench.reverse_schedule(0.55) == [(0.0, 1.0), (9.0, 0.55), (19.0, 0.55), (28.0, 1.0)]
    assert bench.linear_schedule(20.0) == [(0.0, 0.0), (20.0, 1.0)]
    assert bench.crossing({}) == pytest.approx(0.405, abs=0.005)
    # no sweep after freeze-out: a pause at s = 0.9 leaves the 155 sweeps of the 20 us ramp
    assert (
        bench.num_sweeps(bench.pause_schedule(0.9, 40.0), {}) == bench.num_sweeps(bench.linear_schedule(20), {}) == 155
    )


def test_pause_effects_classifies_points():
    """pause_effects on hand-made results: the window is (crossing, 0.8); early <= 0.2, late >= 0.8."""
    bench = _bench()

    def r(p, half=0.01):
        return {"p": p, "ci": (p - half, p + half)}

    base = r(0.30)
    paused = {
        (0.2, 10.0): r(0.31),
        (0.5, 10.0): r(0.35),
        (0.5, 40.0): r(0.40),
        (0.7, 10.0): r(0.305),
        (0.7, 40.0): r(0.30),
        (0.9, 10.0): r(0.29),
    }
    eff = bench.pause_effects(base, paused, s_cross=0.405)
    assert set(eff["window"]) == {(0.5, 10.0), (0.5, 40.0), (0.7, 10.0), (0.7, 40.0)}
    assert eff["window_raised"] == 2
    assert eff["early_max_abs_dp"] == pytest.approx(0.01) and not eff["early_disjoint"]
    assert eff["late_max_abs_dp"] == pytest.approx(0.01) and not eff["late_disjoint"]
    assert eff["longer"] == {0.5: True, 0.7: False}
    assert eff["best"] == (0.5, 40.0)


def test_a_pause_after_the_crossing_raises_p_and_early_or_late_ones_do_not(bench, day_instance):
    """(e): against the explicit linear 20 us anneal (same A(s), B(s) dynamics), a 40 us pause at
    s_p = 0.5 raises p by more than 4σ of the difference; pauses at 0.2 and 0.9 change it by less
    than 4σ; at s_p = 0.5 the 40 us pause gives a higher p than a 1 us one by more than 3σ."""
    base = run(bench, day_instance, schedule=bench.linear_schedule(20.0))
    mid = run(bench, day_instance, schedule=bench.pause_schedule(0.5, 40.0))
    short = run(bench, day_instance, schedule=bench.pause_schedule(0.5, 1.0))
    early = run(bench, day_instance, schedule=bench.pause_schedule(0.2, 40.0))
    late = run(bench, day_instance, schedule=bench.pause_schedule(0.9, 40.0))
    assert mid["p"] - base["p"] > 4 * sigma(mid["p"], base["p"])
    assert bench.outside(mid, base)
    assert abs(early["p"] - base["p"]) < 4 * sigma(early["p"], base["p"])
    assert abs(late["p"] - base["p"]) < 4 * sigma(late["p"], base["p"])
    assert mid["p"] - short["p"] > 3 * sigma(mid["p"], short["p"])


def test_local_minimum_is_non_optimal_and_one_flip_stable(bench, day_instance):
    from atmexp.qubo import build_qubo

    lm = bench.local_minimum(day_instance, seed=SEED)
    spin = build_qubo(day_instance.instance, grid=bench.GRID, weights=bench.WEIGHTS).bqm.spin
    e = spin.energy(lm["state"])
    assert e == pytest.approx(lm["energy"]) and e > day_instance.reference + 1e-9
    for v in spin.variables:  # no single flip lowers the energy
        flipped = dict(lm["state"]) | {v: -lm["state"][v]}
        assert spin.energy(flipped) >= e - 1e-9


def test_reverse_anneal_has_a_window_of_s_star(bench, day_instance):
    """(f): from a non-optimal local minimum, reverse to s* = 0.5 (10 us there) beats the forward
    linear anneal of the same 30 us by more than 4σ; from s* = 0.8 (past freeze-out) every read
    returns the initial state's energy, so p = 0; from s* = 0.3 the start is forgotten and the
    reverse anneal is not above the forward one by 4σ."""
    lm = bench.local_minimum(day_instance, seed=SEED)
    start = {"initial_state": lm["state"], "initial_energy": lm["energy"]}
    out = {}
    for s_star in (0.3, 0.5, 0.8):
        sched = bench.reverse_schedule(s_star)
        out[s_star] = (
            run(bench, day_instance, schedule=sched, **start),
            run(bench, day_instance, schedule=bench.linear_schedule(sched[-1][0])),
        )
    rev, fwd = out[0.5]
    assert rev["p"] - fwd["p"] > 4 * sigma(rev["p"], fwd["p"])
    rev, fwd = out[0.8]
    assert rev["share_initial"] == 1.0 and rev["p"] == 0.0 and fwd["p"] > 0.05
    rev, fwd = out[0.3]
    assert rev["p"] - fwd["p"] < 4 * sigma(rev["p"], fwd["p"])


def test_best_pause_point_by_jf_is_in_the_grid(bench, capsys):
    """(g) is a report: per |J_F| it returns an s_p of the scanned grid, the argmax of p there."""
    from atmexp.instances.generator import random_instance

    prep = bench.prepare((random_instance(num_flights=4, num_conflicts=4, seed=1), 30.0))
    jf, grid = (1.0, 0.5), (0.4, 0.5, 0.6)
    results = [
        (key, prep, None, bench.success(prep, chain_strength=x, mode=mode, reads=300, settings={}, seed=SEED, **kw))
        for key, x, mode, kw in bench.jf_points(jf, grid)
    ]
    assert len(results) == len(jf) * (len(grid) + 1)
    out = bench.print_pause_by_jf(results, jf, grid)
    (best,) = [o["best_s_p"] for o in out.values()]
    assert set(best) == set(jf)
    for x in jf:
        ps = {key[1]: r["p"] for key, _, _, r in results if key[0] == x and key[1] != "linear"}
        assert best[x] in grid and ps[best[x]] == max(ps.values())
    assert "(g) the best pause point" in capsys.readouterr().out
    import json

    assert json.loads(json.dumps(bench.jsonable({(0.5, 40.0): out}))).keys() == {"0.5/40.0"}
