"""Choosing one component of the conflict graph as the instance.

By ``index`` (the docs/model.md §3 numbering); by ``rank`` among the non-trivial components with at
most ``max_flights`` flights and ``max_conflicts`` conflicts (in index order); or as the
non-trivial component nearest to a target size (N_f, N_c): the one minimising
|N_f − n_f|/n_f + |N_c − n_c|/n_c, ties broken by index.
"""

from __future__ import annotations

from collections.abc import Sequence

from atmexp.errors import UserError
from atmexp.instances.graph import Component


def select_component(
    comps: Sequence[Component],
    *,
    index: int | None = None,
    rank: int | None = None,
    max_flights: int | None = None,
    max_conflicts: int | None = None,
    num_flights: int | None = None,
    num_conflicts: int | None = None,
    where: str = "instance",
) -> Component:
    """The chosen component; a UserError names the key when the choice is impossible."""
    if not comps:
        raise UserError(f"{where}: the conflict graph has no components")
    if index is not None:
        if not 0 <= index < len(comps):
            raise UserError(f"{where}.index={index} is out of range; allowed values: 0..{len(comps) - 1}")
        return comps[index]
    if rank is not None:
        pool = [
            c
            for c in comps
            if not c.trivial
            and (max_flights is None or c.num_flights <= max_flights)
            and (max_conflicts is None or c.num_conflicts <= max_conflicts)
        ]
        if not 0 <= rank < len(pool):
            raise UserError(
                f"{where}.rank={rank} is out of range: {len(pool)} non-trivial components match "
                f"(max_flights={max_flights}, max_conflicts={max_conflicts}); allowed values: "
                f"0..{len(pool) - 1}"
            )
        return pool[rank]
    if num_flights is None and num_conflicts is None:
        raise UserError(f"{where}: give {where}.index, or {where}.num_flights and/or {where}.num_conflicts")
    candidates = [c for c in comps if not c.trivial]
    if not candidates:
        raise UserError(f"{where}: every component is trivial at this d_max")

    def distance(c: Component) -> tuple[float, int]:
        d = 0.0
        if num_flights is not None:
            d += abs(c.num_flights - num_flights) / max(num_flights, 1)
        if num_conflicts is not None:
            d += abs(c.num_conflicts - num_conflicts) / max(num_conflicts, 1)
        return d, c.index

    return min(candidates, key=distance)
