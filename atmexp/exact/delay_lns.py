r"""Large-neighbourhood search for upper bounds on the exact delay problem (one reduced part).

Works in step units on a :class:`~atmexp.exact.delay_parts.DelayPart` (a_u − a_w ∉ [p, q] per merged
interval, a_u ∈ {0, …, N_d}). Starting from a feasible assignment, it repeatedly frees a connected
neighbourhood of k flights, keeps every other flight fixed, and re-optimises the freed flights
exactly (order-encoded RC2 on the sub-problem, where a fixed neighbour turns each of its intervals
into a forbidden value range of the freed flight). The current assignment restricted to the freed
flights is feasible for the sub-problem, so the total never increases and every accepted
assignment is feasible on the whole part: the result is a valid upper bound (never a proof; the
lower bound always comes from the complete solve).
"""

from __future__ import annotations

import random
import time

from pysat.formula import WCNF, IDPool

from atmexp.exact.ladder import exclude, forbid, integer, ladder, value
from atmexp.exact.rc2 import TimedRC2, run


def _sub_wcnf(nd: int, free: list[int], nbr, a: list[int], forbid_form: str) -> tuple[WCNF, list[list[int]]]:
    """Order encoding of the sub-problem over ``free`` with every other flight fixed at ``a``; a
    free pair's intervals take the ``forbid_form`` clauses (:func:`atmexp.exact.ladder.forbid`)."""
    pos = {u: k for k, u in enumerate(free)}
    pool = IDPool()
    y = [ladder(pool, k, nd) for k in range(len(free))]
    wcnf = WCNF()
    for yk in y:
        integer(wcnf, yk)
    for k, u in enumerate(free):
        for w, p, q in nbr[u]:
            if w not in pos:
                exclude(wcnf, y[k], a[w] + p, a[w] + q)
            elif pos[w] > k:  # each free pair once (nbr lists it from both sides)
                side = pool.id(("s", k, pos[w], p)) if forbid_form == "side" else None
                forbid(wcnf, y[k], y[pos[w]], p, q, side=side)
    return wcnf, y


def improve(
    nd: int,
    nbr,
    a: list[int],
    *,
    deadline: float,
    size: int = 10,
    max_size: int = 22,
    seed: int = 0,
    max_stall: int = 40,
    solver: str = "g3",
    forbid_form: str = "support",
) -> list[int]:
    """Improve the feasible assignment ``a`` (steps) by LNS until ``deadline``; returns the best
    (feasible) assignment found. The neighbourhood grows by 4 flights after ``max_stall``
    consecutive non-improving moves, up to ``max_size``, where the next stall ends the search."""
    rng = random.Random(seed)
    a = list(a)
    n = len(a)
    adj = [sorted({w for w, _, _ in nbr[u]}) for u in range(n)]
    stall = 0
    while time.perf_counter() < deadline and n:
        if stall >= max_stall:
            if size >= min(max_size, n):
                break
            size, stall = size + 4, 0
        # seed: a delayed flight (most of the objective sits there), then grow a connected set
        delayed = [u for u in range(n) if a[u] > 0]
        if not delayed:
            break
        start = rng.choice(delayed)
        free, seen = [start], {start}
        frontier = list(adj[start])
        k = min(size, n)
        while len(free) < k and frontier:
            w = frontier.pop(rng.randrange(len(frontier)))
            if w in seen:
                continue
            seen.add(w)
            free.append(w)
            frontier.extend(x for x in adj[w] if x not in seen)
        cur = sum(a[u] for u in free)
        wcnf, y = _sub_wcnf(nd, free, nbr, a, forbid_form)
        with TimedRC2(wcnf, solver=solver, exhaust=True, minz=False) as rc2:
            model = run(rc2, None)  # a small sub-problem: the caller's deadline bounds the loop
        if model is None:  # cannot happen: the current values are feasible
            stall += 1
            continue
        true = {lit for lit in model if lit > 0}
        vals = [value(true, yk) for yk in y]
        if sum(vals) < cur:
            for u, v in zip(free, vals):
                a[u] = v
            stall = 0
        else:
            for u, v in zip(free, vals):  # equal cost: move anyway (plateau walk)
                a[u] = v
            stall += 1
    return a


def is_feasible(nd: int, nbr, a: list[int]) -> bool:
    return all(0 <= a[u] <= nd for u in range(len(a))) and all(
        not (p <= a[u] - a[w] <= q) for u in range(len(a)) for w, p, q in nbr[u]
    )


__all__ = ["improve", "is_feasible"]
