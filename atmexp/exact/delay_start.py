r"""The feasible start of each part of the exact delay problem, and its local descent.

**Feasibility first.** Before any optimisation, every part gets a feasible assignment or a proof
that none exists (:func:`feasible_start`): a greedy pass (each flight, most constrained first,
takes its smallest free value), else a SAT call on the hard clauses of the order encoding with
every y set false by preference. That call uses CaDiCaL in slices of ``FEASIBILITY_CONFLICTS``
conflicts (:func:`atmexp.exact.rc2.sat_within`), which decides the synthetic day's largest
components where the interruptible back-ends give no answer. One infeasible part makes the
instance infeasible.

**Descent.** A feasible assignment is lowered flight by flight to a local minimum
(:func:`descend`: a flight moves to its smallest value compatible with all others). Every
assignment here is feasible, so its total is an upper bound on the part's optimum.
"""

from __future__ import annotations

import numpy as np
from pysat.formula import WCNF

from atmexp.exact.delay_encodings import order_values as _order_values
from atmexp.exact.delay_encodings import order_wcnf as _order_wcnf
from atmexp.exact.delay_parts import DelayPart
from atmexp.exact.rc2 import sat_within

FEASIBILITY_CONFLICTS = 20_000  # CaDiCaL conflicts per slice of the feasibility check


def _free_values(u: int, a: list[int], nbr: list[list[tuple[int, int, int]]], nd: int, known) -> np.ndarray:
    """Values of a_u compatible with the flights w for which ``known(w)``."""
    ok = np.ones(nd + 1, dtype=bool)
    for w, p, q in nbr[u]:
        if known(w):
            lo, hi = max(a[w] + p, 0), min(a[w] + q, nd)
            if lo <= hi:
                ok[lo : hi + 1] = False
    return np.flatnonzero(ok)


def descend(a: list[int], nbr, nd: int) -> list[int]:
    """Lower flights one at a time to their smallest compatible value until none moves."""
    a = list(a)
    moved = True
    while moved:
        moved = False
        for u in range(len(a)):
            v = int(_free_values(u, a, nbr, nd, lambda w: True)[0])  # a[u] itself is compatible
            if v < a[u]:
                a[u], moved = v, True
    return a


def _greedy(part: DelayPart, nbr) -> list[int] | None:
    nd, n = part.nd, len(part.flights)
    a = [0] * n
    placed = [False] * n
    for u in sorted(range(n), key=lambda u: -len(nbr[u])):
        free = _free_values(u, a, nbr, nd, lambda w: placed[w])
        if not len(free):
            return None
        a[u], placed[u] = int(free[0]), True
    return a


def _sat_feasible(part: DelayPart, wcnf: WCNF, y, solver: str, deadline: float | None) -> list[int] | None | bool:
    """A model of the hard clauses (order encoding), preferring small delays; False if UNSAT, None
    when undecided at ``deadline``. ``solver`` is the back-end when CaDiCaL is unavailable."""
    phases = [-y[u][v] for u in range(len(part.flights)) for v in range(1, part.nd + 1)]
    model = sat_within(
        wcnf.hard, phases=phases, deadline=deadline, solver=solver, slice_conflicts=FEASIBILITY_CONFLICTS
    )
    if model is None or model is False:
        return model
    return _order_values(model, part, y)


def feasible_start(part: DelayPart, *, solver: str, deadline: float | None) -> list[int] | None | bool:
    """A feasible assignment of ``part`` (steps), False when none exists, None when undecided at
    ``deadline``: greedy, else SAT (module docstring)."""
    start = _greedy(part, part.neighbours())
    if start is not None:
        return start
    wcnf, y = _order_wcnf(part)
    return _sat_feasible(part, wcnf, y, solver, deadline)
