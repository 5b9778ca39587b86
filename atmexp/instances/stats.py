r"""Graph statistics the study reported (docs/model.md §3): the degree fit α and the treewidth slope γ.

- **α** — the published "power-law exponent" is the least-squares slope of log10(density) against
  degree, with degrees binned in width 5 (an exponential fit, see docs/model.md slip 4):

  .. math::  \log_{10} ρ(k) = a + α\,k, \qquad ρ(k) = \frac{n_k}{5 N}

  where n_k counts the vertices whose degree falls in the bin with centre k, N all vertices, and
  empty bins are left out.
- **treewidth** per component: exact where affordable (the bounds meet, or a subset dynamic
  programme for small components), else bracketed by the minor-min-width lower bound and the better
  of networkx's min-fill-in and min-degree upper bounds. Each value says which (``exact``).
- **γ** — the least-squares slope of treewidth (the upper bound where not exact, as the study used
  min-fill-in) against component size, over all components.

Both fits report their standard errors from the regression.

>>> import networkx as nx
>>> treewidth(nx.cycle_graph(6))
Treewidth(lower=2, upper=2, exact=True)
>>> treewidth(nx.complete_graph(5)).upper
4
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np
from networkx.algorithms.approximation import treewidth_min_degree, treewidth_min_fill_in
from scipy import stats as sps

EXACT_LIMIT = 16  # vertices; the subset DP costs O(2^n · n^2) bit operations
DEGREE_BIN = 5


@dataclass(frozen=True)
class Fit:
    """Least-squares line y = intercept + slope·x, with the slope's standard error."""

    slope: float
    stderr: float
    intercept: float
    points: int


@dataclass(frozen=True)
class Treewidth:
    lower: int
    upper: int
    exact: bool

    @property
    def value(self) -> int:
        """The exact value, else the upper bound (the study's min-fill-in convention)."""
        return self.upper


def _fit(x: np.ndarray, y: np.ndarray) -> Fit:
    if len(x) < 2 or np.ptp(x) == 0:
        return Fit(float("nan"), float("nan"), float("nan"), len(x))
    res = sps.linregress(x, y)
    stderr = float(res.stderr) if len(x) > 2 else float("nan")
    return Fit(float(res.slope), stderr, float(res.intercept), len(x))


def degree_histogram(degrees: np.ndarray, *, bin_width: int = DEGREE_BIN) -> tuple[np.ndarray, np.ndarray]:
    """(bin centres, density n_k / (bin_width · N)) over the non-empty bins."""
    degrees = np.asarray(degrees)
    if len(degrees) == 0:
        return np.empty(0), np.empty(0)
    counts = np.bincount(degrees // bin_width)
    keep = np.flatnonzero(counts)
    centres = keep * bin_width + (bin_width - 1) / 2.0
    return centres, counts[keep] / (bin_width * len(degrees))


def degree_fit(degrees: np.ndarray, *, bin_width: int = DEGREE_BIN) -> Fit:
    """α: slope of log10(density) against degree."""
    centres, density = degree_histogram(degrees, bin_width=bin_width)
    return _fit(centres, np.log10(density))


def treewidth_slope(sizes: np.ndarray, widths: np.ndarray) -> Fit:
    """γ: slope of treewidth against component size."""
    return _fit(np.asarray(sizes, dtype=float), np.asarray(widths, dtype=float))


def minor_min_width(g: nx.Graph) -> int:
    """A treewidth lower bound (MMW / MMD+ with the min-d rule): contract a min-degree vertex into its
    min-degree neighbour, repeatedly, and keep the largest minimum degree seen."""
    adj = {v: set(nb) - {v} for v, nb in g.adj.items()}
    best = 0
    while len(adj) > 1:
        v = min(adj, key=lambda u: (len(adj[u]), repr(u)))
        best = max(best, len(adj[v]))
        if not adj[v]:
            del adj[v]
            continue
        u = min(adj[v], key=lambda w: (len(adj[w]), repr(w)))
        for w in adj[v]:
            adj[w].discard(v)
            if w != u:
                adj[w].add(u)
                adj[u].add(w)
        del adj[v]
    return best


def _exact_dp(g: nx.Graph) -> int:
    """Exact treewidth by the O*(2^n) recurrence TW(S) = min_{v∈S} max(TW(S∖v), |Q(S∖v, v)|), where
    Q(S, v) are the vertices outside S ∪ {v} reachable from v through S (Bodlaender et al. 2012)."""
    nodes = list(g.nodes)
    n = len(nodes)
    index = {v: k for k, v in enumerate(nodes)}
    nbr = [0] * n
    for a, b in g.edges:
        if a != b:
            nbr[index[a]] |= 1 << index[b]
            nbr[index[b]] |= 1 << index[a]

    def q_size(s: int, v: int) -> int:
        seen, frontier, out = 1 << v, 1 << v, 0
        while frontier:
            k = (frontier & -frontier).bit_length() - 1
            frontier &= frontier - 1
            reach = nbr[k] & ~seen
            seen |= reach
            frontier |= reach & s
            out |= reach & ~s
        return bin(out).count("1")

    full = (1 << n) - 1
    tw = {0: -1}
    for size in range(1, n + 1):
        layer = {}
        for s in _subsets_of_size(n, size):
            best = n
            rest = s
            while rest:
                bit = rest & -rest
                rest ^= bit
                prev = s ^ bit
                cand = max(tw[prev], q_size(prev, bit.bit_length() - 1))
                if cand < best:
                    best = cand
            layer[s] = best
        tw = layer if size < n else {full: layer[full]}
    return max(tw[full], 0)


def _subsets_of_size(n: int, k: int):
    s = (1 << k) - 1
    limit = 1 << n
    while s < limit:
        yield s
        c = s & -s
        r = s + c
        s = (((r ^ s) >> 2) // c) | r


def treewidth(g: nx.Graph, *, exact_limit: int = EXACT_LIMIT) -> Treewidth:
    """Treewidth of ``g``: exact when the bounds meet or ``g`` has at most ``exact_limit`` vertices."""
    if g.number_of_nodes() <= 1:
        return Treewidth(0, 0, True)
    upper = min(treewidth_min_fill_in(g)[0], treewidth_min_degree(g)[0])
    lower = minor_min_width(g)
    if lower == upper:
        return Treewidth(lower, upper, True)
    if g.number_of_nodes() <= exact_limit:
        value = _exact_dp(g)
        return Treewidth(value, value, True)
    return Treewidth(lower, upper, False)


def component_treewidths(
    graph: nx.Graph, comps, *, exact_limit: int = EXACT_LIMIT, cache: dict | None = None, progress=None
) -> list[Treewidth]:
    """:func:`treewidth` of every component's subgraph of the conflict graph ``graph``, in the order
    of ``comps``; components with the same edges (at several d_max) are solved once through
    ``cache``. ``progress`` wraps the iteration (e.g. :func:`atmexp.progress.progress`)."""
    cache = {} if cache is None else cache
    out = []
    for comp in progress(comps) if progress else comps:
        sub = graph.subgraph(comp.flights)
        key = tuple(sorted(tuple(sorted(e)) for e in sub.edges))
        if key not in cache:
            cache[key] = treewidth(sub, exact_limit=exact_limit)
        out.append(cache[key])
    return out
