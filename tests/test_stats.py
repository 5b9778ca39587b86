"""Graph statistics: treewidth against brute force, the α and γ fits against hand computation."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest

from atmexp.errors import UserError
from atmexp.instances import Instance
from atmexp.instances.graph import Component
from atmexp.instances.select import select_component
from atmexp.instances.stats import _exact_dp, degree_fit, degree_histogram, minor_min_width, treewidth, treewidth_slope


def tw_by_orderings(g: nx.Graph) -> int:
    best = g.number_of_nodes()
    for order in itertools.permutations(g.nodes):
        h, width = nx.Graph(g), 0
        for v in order:
            nb = list(h.neighbors(v))
            width = max(width, len(nb))
            h.add_edges_from(itertools.combinations(nb, 2))
            h.remove_node(v)
        best = min(best, width)
    return best


@pytest.mark.parametrize("seed", range(25))
def test_treewidth_exact_and_bounds_against_all_orderings(seed):
    rng = np.random.default_rng(seed)
    g = nx.gnp_random_graph(int(rng.integers(2, 8)), float(rng.uniform(0.2, 0.9)), seed=seed)
    truth = tw_by_orderings(g)
    assert _exact_dp(g) == truth
    assert minor_min_width(g) <= truth
    tw = treewidth(g)
    assert tw.exact and tw.value == truth
    bracket = treewidth(g, exact_limit=0)
    assert bracket.lower <= truth <= bracket.upper
    assert bracket.exact == (bracket.lower == bracket.upper)


def test_known_treewidths():
    assert treewidth(nx.complete_graph(7)).value == 6
    assert treewidth(nx.balanced_tree(2, 4)).value == 1
    assert treewidth(nx.grid_2d_graph(4, 4)).value == 4


def test_degree_fit_hand_computed():
    # 40 vertices: 20 with degree 1 (bin 0-4), 10 with 6 (5-9), 10 with 12 (10-14)
    degrees = np.array([1] * 20 + [6] * 10 + [12] * 10)
    centres, density = degree_histogram(degrees)
    np.testing.assert_allclose(centres, [2, 7, 12])
    np.testing.assert_allclose(density, [20 / 200, 10 / 200, 10 / 200])
    fit = degree_fit(degrees)
    y = np.log10([0.1, 0.05, 0.05])
    slope = np.polyfit([2, 7, 12], y, 1)[0]
    assert fit.slope == pytest.approx(slope)


def test_treewidth_slope_exact_line():
    fit = treewidth_slope(np.array([2, 4, 6, 8]), np.array([1, 2, 3, 4]))
    assert fit.slope == pytest.approx(0.5) and fit.stderr == pytest.approx(0.0, abs=1e-12)


def comp(index, nf, nc, trivial=False):
    flights = tuple(range(100 * index, 100 * index + nf))
    conflicts = tuple((flights[0], flights[1]) for _ in range(nc))
    limits = ((10, 10),) * nc if trivial else ((0, 0),) * nc
    inst = Instance(flights=flights, conflicts=conflicts, time_limits=limits)
    return Component(index=index, max_delay=18, instance=inst, trivial=inst.is_trivial)


def test_select_by_index_and_nearest():
    comps = [comp(0, 2, 1), comp(1, 3, 2, trivial=True), comp(2, 5, 9), comp(3, 9, 20)]
    assert select_component(comps, index=2).index == 2
    assert select_component(comps, num_flights=3, num_conflicts=2).index == 0  # 1 is trivial
    assert select_component(comps, num_flights=8).index == 3
    with pytest.raises(UserError, match="instance.index=7"):
        select_component(comps, index=7)
