"""The conflict graph and its connected components, the study's instances (docs/model.md §3).

Vertices are the flights with at least one conflict; an edge (i, j) joins a pair with at least
one conflict (several conflicts of one pair give one edge, whose ``conflicts`` attribute counts
them). Flights with none are *isolated* (the "trivial components").

Components are numbered 0, 1, … by ascending (size, sorted flight list): the smallest first and,
among equal sizes, the lexicographically smaller flight list first. Each component carries its
:class:`~atmexp.instances.instance.Instance`: flights sorted, conflicts (i, j) with
(Δ_min, Δ_max), ordered by (i, j, Δ_min, Δ_max); and a ``trivial`` flag, true when all-zero
delays are already conflict-free (``Instance.is_trivial``).

>>> import numpy as np
>>> from atmexp.conflicts.cluster import cluster_conflicts
>>> from atmexp.conflicts.detect import RawConflicts
>>> a = lambda *v: np.array(v)
>>> raw = RawConflicts(i=a(0, 2, 3), j=a(5, 3, 4), s=a(10, 7, 50), t=a(10, 7, 40), max_delay=60)
>>> comps = components(cluster_conflicts(raw), num_flights=7)
>>> [c.flights for c in comps], [c.trivial for c in comps]
([(0, 5), (2, 3, 4)], [False, False])
>>> isolated_flights(cluster_conflicts(raw), num_flights=7).tolist()
[1, 6]
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from atmexp.conflicts.cluster import Conflicts
from atmexp.instances.instance import Instance


@dataclass(frozen=True)
class Component:
    """Component ``index`` (in the numbering above) of the conflict graph at ``max_delay``."""

    index: int
    max_delay: int
    instance: Instance
    trivial: bool

    @property
    def flights(self) -> tuple[int, ...]:
        return self.instance.flights

    @property
    def num_flights(self) -> int:
        return self.instance.num_flights

    @property
    def num_conflicts(self) -> int:
        return self.instance.num_conflicts


def conflict_graph(conflicts: Conflicts) -> nx.Graph:
    """networkx Graph on the flights with a conflict; edge attribute ``conflicts`` counts them."""
    g = nx.Graph()
    if len(conflicts) == 0:
        return g
    pairs, counts = np.unique(np.column_stack((conflicts.i, conflicts.j)), axis=0, return_counts=True)
    g.add_nodes_from(np.unique(pairs).tolist())
    g.add_edges_from((int(i), int(j), {"conflicts": int(c)}) for (i, j), c in zip(pairs, counts))
    return g


def flights_in_graph(conflicts: Conflicts) -> np.ndarray:
    """Sorted flight indices with at least one conflict."""
    return np.union1d(conflicts.i, conflicts.j).astype(np.int64)


def isolated_flights(conflicts: Conflicts, *, num_flights: int) -> np.ndarray:
    """Sorted flight indices in 0..num_flights−1 without any conflict."""
    return np.setdiff1d(np.arange(num_flights, dtype=np.int64), flights_in_graph(conflicts))


@dataclass(frozen=True)
class ComponentLabels:
    """Component of every conflict, in the numbering above, without building instances.

    ``flights[k]`` is component k's sorted flight array and ``conflict_component[c]`` the
    component of conflict c.
    """

    flights: tuple[np.ndarray, ...]
    conflict_component: np.ndarray

    @property
    def sizes(self) -> np.ndarray:
        return np.array([len(f) for f in self.flights], dtype=np.int64)

    @property
    def conflict_counts(self) -> np.ndarray:
        return np.bincount(self.conflict_component, minlength=len(self.flights)).astype(np.int64)


def component_labels(conflicts: Conflicts) -> ComponentLabels:
    """Connected components of the conflict graph (sparse union-find, no networkx)."""
    verts = flights_in_graph(conflicts)
    if len(verts) == 0:
        return ComponentLabels(flights=(), conflict_component=np.zeros(0, dtype=np.int64))
    ci = np.searchsorted(verts, conflicts.i)
    cj = np.searchsorted(verts, conflicts.j)
    n = len(verts)
    adj = coo_matrix((np.ones(len(ci), dtype=np.int8), (ci, cj)), shape=(n, n))
    ncomp, label = connected_components(adj, directed=False)
    # Vertices are sorted, so a stable sort by label lists each component's flights sorted.
    by_label = np.argsort(label, kind="stable")
    bounds = np.r_[0, np.cumsum(np.bincount(label, minlength=ncomp))]
    groups = [verts[by_label[bounds[k] : bounds[k + 1]]] for k in range(ncomp)]
    rank = sorted(range(ncomp), key=lambda k: (len(groups[k]), groups[k].tolist()))
    new_index = np.empty(ncomp, dtype=np.int64)
    new_index[rank] = np.arange(ncomp)
    return ComponentLabels(
        flights=tuple(groups[k] for k in rank),
        conflict_component=new_index[label[ci]],
    )


def components(
    conflicts: Conflicts,
    *,
    num_flights: int,
    include_isolated: bool = False,
    name_prefix: str = "",
) -> list[Component]:
    """The components of the conflict graph, numbered by ascending (size, sorted flight list).

    With ``include_isolated`` every isolated flight is a component of one flight and no
    conflicts; being the smallest, they come first. Instance names are
    ``f"{name_prefix}d{max_delay}_c{index}"``.
    """
    labels = component_labels(conflicts)
    groups = list(labels.flights)
    comp_of = labels.conflict_component
    if include_isolated:
        iso = isolated_flights(conflicts, num_flights=num_flights)
        groups = [np.array([f], dtype=np.int64) for f in iso.tolist()] + groups
        comp_of = comp_of + len(iso)
    order = np.lexsort((conflicts.delta_max, conflicts.delta_min, conflicts.j, conflicts.i, comp_of))
    bounds = np.searchsorted(comp_of[order], np.arange(len(groups) + 1))
    ci, cj = conflicts.i.tolist(), conflicts.j.tolist()
    lo, hi = conflicts.delta_min.tolist(), conflicts.delta_max.tolist()
    s0, t0 = conflicts.s_min.tolist(), conflicts.t_min.tolist()
    out = []
    for k, flights in enumerate(groups):
        rows = order[bounds[k] : bounds[k + 1]].tolist()
        inst = Instance(
            flights=tuple(flights.tolist()),
            conflicts=tuple((ci[r], cj[r]) for r in rows),
            time_limits=tuple((lo[r], hi[r]) for r in rows),
            name=f"{name_prefix}d{conflicts.max_delay}_c{k}",
            conflict_times=tuple((s0[r], t0[r]) for r in rows),
        )
        out.append(Component(index=k, max_delay=conflicts.max_delay, instance=inst, trivial=inst.is_trivial))
    return out
