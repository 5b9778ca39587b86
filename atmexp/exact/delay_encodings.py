r"""The three MaxSAT encodings of one part of the exact delay problem (each checks the others in
the tests). The first two share the ladder of each a_i (:mod:`atmexp.exact.ladder`):

- ``order`` (ladder, the default): Boolean y_{i,v} ⇔ a_i ≥ v for v = 1..N_d, with
  y_{i,v+1} → y_{i,v}. D/Δ_d = Σ_{i,v} y_{i,v}, so each y_{i,v} carries a unit soft clause ¬y_{i,v}.
  For a forbidden interval [p, q] of a_i − a_j and each value b of a_j, the forbidden values of a_i
  form the interval [p + b, q + b], excluded by the single clause
  ¬y_{j,b} ∨ y_{j,b+1} ∨ ¬y_{i,p+b} ∨ y_{i,q+b+1} (constant literals dropped): O(N_d) clauses per
  conflict.
- ``order_side``: the same ladder; the interval is a_i − a_j ≤ p − 1 ∨ a_i − a_j ≥ q + 1 with a
  side literal s: s → (y_{i,v} → y_{j,v−p+1}) and ¬s → (y_{j,v} → y_{i,v+q+1}) for each v,
  2(N_d + 1) ternary clauses per conflict, which propagate bounds before either value is fixed.
  Not the default: RC2 alone proves higher bounds with it on the synthetic day's hardest part, but
  the full solve (probe, LNS, resume) reaches the optimum later with it.
- ``direct`` (one-hot): x_{i,l} with exactly-one per flight, a binary clause per forbidden value
  pair, and soft clauses ¬x_{i,l} of weight l.

In every encoding RC2's cost is Σ_u c_u a_u in steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from pysat.formula import WCNF, IDPool

from atmexp.exact.delay_parts import DelayPart
from atmexp.exact.ladder import forbid, integer, ladder, value


def order_wcnf(part: DelayPart, forbid_form: str = "support") -> tuple[WCNF, list[list[int]]]:
    """(formula, ladder y_u per flight) of the order encoding, its conflicts in ``forbid_form``."""
    pool = IDPool()
    y = [ladder(pool, ("y", u), part.nd) for u in range(len(part.flights))]
    wcnf = WCNF()
    for u, yu in enumerate(y):
        integer(wcnf, yu, 1 if part.costs is None else part.costs[u])
    for u, w, ivs in part.pairs:
        for p, q in ivs:
            side = pool.id(("s", u, w, p)) if forbid_form == "side" else None
            forbid(wcnf, y[u], y[w], p, q, side=side)
    return wcnf, y


def order_values(model: list[int], part: DelayPart, y: list[list[int]]) -> list[int]:
    """a_u (steps) per flight from a model of :func:`order_wcnf`."""
    true = {lit for lit in model if lit > 0}
    return [value(true, yu) for yu in y]


def direct_wcnf(part: DelayPart) -> tuple[WCNF, list[list[int]]]:
    """(formula, one-hot x_u per flight) of the direct encoding."""
    nd = part.nd
    pool = IDPool()
    x = [[pool.id(("x", u, l)) for l in range(nd + 1)] for u in range(len(part.flights))]
    wcnf = WCNF()
    for u in range(len(part.flights)):
        wcnf.append(list(x[u]))
        for l in range(nd + 1):
            for m in range(l + 1, nd + 1):
                wcnf.append([-x[u][l], -x[u][m]])
        c = 1 if part.costs is None else part.costs[u]
        for l in range(1, nd + 1) if c else ():
            wcnf.append([-x[u][l]], weight=c * l)
    for u, w, ivs in part.pairs:
        for p, q in ivs:
            for a in range(nd + 1):
                for b in range(max(a - q, 0), min(a - p, nd) + 1):
                    wcnf.append([-x[u][a], -x[w][b]])
    return wcnf, x


def direct_values(model: list[int], part: DelayPart, x: list[list[int]]) -> list[int]:
    """a_u (steps) per flight from a model of :func:`direct_wcnf`."""
    true = {lit for lit in model if lit > 0}
    return [next(l for l in range(part.nd + 1) if x[u][l] in true) for u in range(len(part.flights))]


@dataclass(frozen=True)
class DelayEncoding:
    """``build(part)`` → (formula, variables), ``values(model, part, variables)`` → a per flight;
    ``forbid_form``: the ladder clauses (:func:`atmexp.exact.ladder.forbid`) of the LNS
    sub-problems solved beside it (direct has no ladder; its LNS uses the default's)."""

    build: Callable[[DelayPart], tuple[WCNF, list[list[int]]]]
    values: Callable[[list[int], DelayPart, list[list[int]]], list[int]]
    forbid_form: str


DELAY_ENCODINGS: dict[str, DelayEncoding] = {
    "order": DelayEncoding(order_wcnf, order_values, "support"),
    "order_side": DelayEncoding(lambda part: order_wcnf(part, "side"), order_values, "side"),
    "direct": DelayEncoding(direct_wcnf, direct_values, "support"),
}
ENCODINGS: tuple[str, ...] = tuple(DELAY_ENCODINGS)
