"""The ladder clauses admit exactly the allowed values: every (a_u, a_w) checked by a SAT call."""

from __future__ import annotations

import itertools

import pytest
from pysat.formula import WCNF, IDPool
from pysat.solvers import Solver

from atmexp.exact.ladder import exclude, forbid, integer, ladder, value

ND = 5


def fixed(y: list[int], a: int) -> list[int]:
    """Assumptions that pin the ladder y to the value a."""
    return [y[v] if v <= a else -y[v] for v in range(1, len(y))]


@pytest.mark.parametrize("form", ["side", "support"])
@pytest.mark.parametrize("p,q", [(-2, 1), (0, 0), (-7, -5), (3, 9), (-9, 9), (-5, -5), (5, 5), (1, 4)])
def test_forbid_admits_exactly_the_allowed_differences(form, p, q):
    pool = IDPool()
    yu, yw = ladder(pool, "u", ND), ladder(pool, "w", ND)
    wcnf = WCNF()
    integer(wcnf, yu)
    integer(wcnf, yw)
    forbid(wcnf, yu, yw, p, q, side=pool.id("s") if form == "side" else None)
    with Solver(name="g4", bootstrap_with=wcnf.hard) as sat:
        for a, b in itertools.product(range(ND + 1), repeat=2):
            ok = sat.solve(assumptions=fixed(yu, a) + fixed(yw, b))
            assert ok == (not p <= a - b <= q), (a, b)
            if ok:
                true = {lit for lit in sat.get_model() if lit > 0}
                assert (value(true, yu), value(true, yw)) == (a, b)


@pytest.mark.parametrize("lo,hi", [(-3, 0), (2, 3), (4, 9), (0, 5), (6, 8)])
def test_exclude_removes_exactly_the_interval(lo, hi):
    pool = IDPool()
    y = ladder(pool, "u", ND)
    wcnf = WCNF()
    integer(wcnf, y)
    exclude(wcnf, y, lo, hi)
    with Solver(name="g4", bootstrap_with=wcnf.hard) as sat:
        allowed = [a for a in range(ND + 1) if sat.solve(assumptions=fixed(y, a))]
    assert allowed == [a for a in range(ND + 1) if not lo <= a <= hi]


def test_ladder_chain_and_cost():
    # the chain forbids a ≥ v+1 without a ≥ v, and the soft clauses count a (one per step)
    pool = IDPool()
    y = ladder(pool, "u", ND)
    wcnf = WCNF()
    integer(wcnf, y)
    assert len(wcnf.soft) == ND and all(w == 1 for w in wcnf.wght)
    with Solver(name="g4", bootstrap_with=wcnf.hard) as sat:
        assert not sat.solve(assumptions=[y[3], -y[2]])
        assert sat.solve(assumptions=[y[2], -y[3]])
