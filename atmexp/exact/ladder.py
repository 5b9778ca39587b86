r"""Order (ladder) encoding of bounded integers and of forbidden differences between them.

An integer a ∈ {0, …, N_d} is the chain y_v ⇔ a ≥ v (v = 1..N_d) with y_{v+1} → y_v; "a ≥ v" is
the constant true for v ≤ 0 and false for v > N_d, and :func:`clause` folds those constants away.

A forbidden interval a_u − a_w ∉ [p, q] is the disjunction a_u − a_w ≤ p − 1 ∨ a_u − a_w ≥ q + 1.
Two clause sets express it, both O(N_d) per interval:

- ``side``: a fresh literal s picks the side,
  s → (a_u ≥ v → a_w ≥ v − p + 1) and ¬s → (a_w ≥ v → a_u ≥ v + q + 1) for v = 0..N_d: ternary
  clauses. Once s is set, unit propagation moves the bounds of either integer from the bounds of
  the other (the difference constraint of that side), and learnt clauses can speak of sides.
- ``support``: for each value b of a_w, the values [p + b, q + b] of a_u are excluded by
  ¬(a_w ≥ b) ∨ (a_w ≥ b + 1) ∨ ¬(a_u ≥ p + b) ∨ (a_u ≥ q + b + 1); this propagates only once a_w
  is fixed.

:mod:`atmexp.exact.delay_maxsat` calls the two the ``order_side`` and ``order`` encodings and gives
the measurements.
"""

from __future__ import annotations

from collections.abc import Iterable

from pysat.formula import WCNF, IDPool


def ladder(pool: IDPool, key: object, nd: int) -> list[int]:
    """[0, y_1, …, y_{N_d}] for one integer; index v is the literal of a ≥ v."""
    return [0] + [pool.id((key, v)) for v in range(1, nd + 1)]


def geq(y: list[int], v: int) -> int | bool:
    """The literal of a ≥ v, or the constant it equals outside 1..N_d."""
    return True if v <= 0 else False if v >= len(y) else y[v]


def neg(lit: int | bool) -> int | bool:
    return (not lit) if isinstance(lit, bool) else -lit


def clause(wcnf: WCNF, lits: Iterable[int | bool]) -> None:
    """Append the clause, dropping false constants; a true constant satisfies it (nothing added)."""
    out = []
    for lit in lits:
        if lit is True:
            return
        if lit is not False:
            out.append(lit)
    wcnf.append(out)


def integer(wcnf: WCNF, y: list[int], cost: int = 1) -> None:
    """The chain y_{v+1} → y_v and a soft clause ¬y_v of weight ``cost`` per step, so the cost
    counts cost·a (none when ``cost`` is 0)."""
    for v in range(1, len(y) - 1):
        wcnf.append([-y[v + 1], y[v]])
    if cost:
        for v in range(1, len(y)):
            wcnf.append([-y[v]], weight=cost)


def forbid(wcnf: WCNF, yu: list[int], yw: list[int], p: int, q: int, *, side: int | None) -> None:
    """Clauses for a_u − a_w ∉ [p, q]: the ``side`` form with literal ``side``, else ``support``."""
    nd = len(yu) - 1
    if side is not None:
        for v in range(nd + 1):
            clause(wcnf, (-side, neg(geq(yu, v)), geq(yw, v - p + 1)))
            clause(wcnf, (side, neg(geq(yw, v)), geq(yu, v + q + 1)))
        return
    for b in range(nd + 1):
        lo, hi = max(p + b, 0), min(q + b, nd)
        if lo <= hi:
            clause(wcnf, (neg(geq(yw, b)), geq(yw, b + 1), neg(geq(yu, lo)), geq(yu, hi + 1)))


def exclude(wcnf: WCNF, yu: list[int], lo: int, hi: int) -> None:
    """a_u ∉ [lo, hi] (a neighbour fixed at a value makes one interval of a_u forbidden)."""
    lo, hi = max(lo, 0), min(hi, len(yu) - 1)
    if lo <= hi:
        clause(wcnf, (neg(geq(yu, lo)), geq(yu, hi + 1)))


def value(true: set[int], y: list[int]) -> int:
    """a from the set of true literals of a model."""
    return sum(1 for v in range(1, len(y)) if y[v] in true)
