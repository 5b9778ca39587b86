r"""The reduction of the exact delay problem into independent parts (keeps every optimum).

Conflict k forbids a_i − a_j ∈ [⌈lo_k/Δ_d⌉, ⌊hi_k/Δ_d⌋] ∩ [−N_d, N_d] (a_i = d_i / Δ_d); when
that is empty it can never become real on the grid and is dropped. The intervals of one pair are
merged when they overlap or touch (their union forbids the same assignments). The remaining
constraint graph splits into connected components; they share no constraint, so D* is the sum of
their optima, the problem is infeasible iff one of them is, and a flight left without constraints
takes a_i = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from atmexp.instances.instance import Instance
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN


@dataclass(frozen=True)
class DelayPart:
    """One connected part of the reduced problem, in step units: a_u − a_v ∉ [p, q] per interval."""

    flights: tuple[int, ...]  # global flight ids, index u = position
    pairs: tuple[tuple[int, int, tuple[tuple[int, int], ...]], ...]  # (u, v, merged intervals), u < v
    nd: int
    costs: tuple[int, ...] | None = None  # c_u in the cost Σ c_u a_u; None: all 1 (the study's)

    def cost(self, a: list[int]) -> int:
        return sum(a) if self.costs is None else sum(c * v for c, v in zip(self.costs, a))

    def neighbours(self) -> list[list[tuple[int, int, int]]]:
        """Per flight u: (w, p, q) meaning a_u − a_w ∈ [p, q] is forbidden."""
        nbr: list[list[tuple[int, int, int]]] = [[] for _ in self.flights]
        for u, v, ivs in self.pairs:
            for p, q in ivs:
                nbr[u].append((v, p, q))
                nbr[v].append((u, -q, -p))
        return nbr


def _merged_intervals(
    instance: Instance, grid: DelayGrid, delta_t: int
) -> dict[tuple[int, int], tuple[tuple[int, int], ...]]:
    """The forbidden intervals of a_i − a_j per pair (i, j), clipped to the grid and merged."""
    nd, step = grid.num_steps, grid.delay_step
    raw: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for (i, j), (lo, hi) in zip(instance.conflicts, instance.forbidden_differences(delta_t)):
        p, q = max(math.ceil(lo / step), -nd), min(math.floor(hi / step), nd)
        if p <= q:
            raw.setdefault((i, j), []).append((p, q))
    merged: dict[tuple[int, int], tuple[tuple[int, int], ...]] = {}
    for key, ivs in raw.items():
        ivs.sort()
        out = [list(ivs[0])]
        for p, q in ivs[1:]:
            if p <= out[-1][1] + 1:
                out[-1][1] = max(out[-1][1], q)
            else:
                out.append([p, q])
        merged[key] = tuple((p, q) for p, q in out)
    return merged


def _components(flights, pairs) -> dict[int, list[int]]:
    """The flights touched by ``pairs``, by connected component (union-find), in flight order."""
    parent = {f: f for f in flights}

    def find(f: int) -> int:
        while parent[f] != f:
            parent[f] = parent[parent[f]]
            f = parent[f]
        return f

    for i, j in pairs:
        parent[find(i)] = find(j)
    touched = {f for pair in pairs for f in pair}
    groups: dict[int, list[int]] = {}
    for f in flights:
        if f in touched:
            groups.setdefault(find(f), []).append(f)
    return groups


def reduce_instance(
    instance: Instance, grid: DelayGrid, delta_t: int = DELTA_T_MIN
) -> tuple[list[DelayPart], tuple[int, ...]]:
    """(parts with constraints, smallest first; flights without any): the module docstring."""
    merged = _merged_intervals(instance, grid, delta_t)
    groups = _components(instance.flights, merged)
    cost_of = dict(zip(instance.flights, instance.cost_weights))
    parts = []
    for flights in groups.values():
        idx = {f: u for u, f in enumerate(flights)}
        fset = set(flights)
        pairs = tuple((idx[i], idx[j], ivs) for (i, j), ivs in sorted(merged.items()) if i in fset)
        costs = tuple(cost_of[f] for f in flights)
        parts.append(DelayPart(tuple(flights), pairs, grid.num_steps, None if all(c == 1 for c in costs) else costs))
    parts.sort(key=lambda p: (len(p.flights), len(p.pairs)))
    touched = {f for pair in merged for f in pair}
    free = tuple(f for f in instance.flights if f not in touched)
    return parts, free
