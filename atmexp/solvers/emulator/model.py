"""Model preparation: the problem as the emulator programs it, scaled into hardware units and
put in update order, with its clusters (*Auto-scaling* and *Dynamics* in
:mod:`atmexp.solvers.emulator`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import dimod
import networkx as nx
import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from atmexp.qubo.ising import ZERO_TOLERANCE
from atmexp.solvers.emulator.settings import EmulatorSettings


def auto_scale_factor(h: np.ndarray, j: np.ndarray, *, h_range: Sequence[float], j_range: Sequence[float]) -> float:
    """1/α of *Auto-scaling* (:mod:`atmexp.solvers.emulator`): the factor that makes the largest
    coefficient fill its range.

    >>> auto_scale_factor(np.array([4.0, -1.0]), np.array([0.5]), h_range=(-2, 2), j_range=(-1, 1))
    0.5
    >>> round(auto_scale_factor(np.array([0.0]), np.array([-3.0]), h_range=(-2, 2), j_range=(-1, 1)), 12)
    0.333333333333
    >>> auto_scale_factor(np.array([0.25]), np.array([]), h_range=(-2, 2), j_range=(-1, 1))  # scales up
    8.0
    """
    h, j = np.asarray(h, dtype=float), np.asarray(j, dtype=float)
    ratios = [0.0]
    for c, (lo, hi) in ((h, h_range), (j, j_range)):
        if c.size:
            ratios += [float(np.max(c)) / hi, float(np.min(c)) / lo]
    alpha = max(ratios)
    return 1.0 / alpha if alpha > 0 else 1.0


def precision(h: np.ndarray, j: np.ndarray, *, sigma_h: float, sigma_j: float) -> dict[str, float]:
    """Precision of the programmed (scaled, noiseless) problem against the control errors.

    ``c_max_programmed`` is C_max (docs/model.md §4) of the programmed coefficients, equal to that of the
    model passed in, since C_max is scale-invariant; what auto-scaling changes is where the
    smallest coefficients sit against the fixed σ: ``noise_to_min_coefficient`` is
    max(σ_h / min|h|, σ_J / min|J|) in hardware units (≥ 1: the smallest terms are below the noise).
    """
    out: dict[str, float] = {}
    ratios, noise = [1.0], [0.0]
    for name, c, sigma in (("h", h, sigma_h), ("j", j, sigma_j)):
        mags = np.abs(c)
        mags = mags[mags > ZERO_TOLERANCE]
        if mags.size:
            out[f"min_abs_{name}_programmed"] = float(mags.min())
            out[f"max_abs_{name}_programmed"] = float(mags.max())
            ratios.append(float(mags.max() / mags.min()))
            noise.append(sigma / float(mags.min()))
    out["c_max_programmed"] = max(ratios)
    out["noise_to_min_coefficient"] = max(noise)
    return out


def programmed_scaling(
    bqm: dimod.BinaryQuadraticModel, *, h_range: Sequence[float], j_range: Sequence[float], auto_scale: bool = True
) -> dict[str, float]:
    """What a QPU programs for ``bqm`` (SPIN form): ``auto_scale_factor`` (1/α; 1 with
    ``auto_scale`` off) and ``c_max_programmed`` (:func:`precision`), the values the emulator
    reports in ``info["emulator"]``, for a device that reports neither.

    >>> bqm = dimod.BinaryQuadraticModel({0: 4.0, 1: 0.5}, {(0, 1): -1.0}, 0.0, "SPIN")
    >>> programmed_scaling(bqm, h_range=(-2, 2), j_range=(-1, 1))
    {'auto_scale_factor': 0.5, 'c_max_programmed': 8.0}
    """
    spin = bqm if bqm.vartype is dimod.SPIN else bqm.change_vartype(dimod.SPIN, inplace=False)
    h, (_, _, j), _ = spin.to_numpy_vectors()
    scale = auto_scale_factor(h, j, h_range=h_range, j_range=j_range) if auto_scale else 1.0
    c_max = precision(h * scale, j * scale, sigma_h=0.0, sigma_j=0.0)["c_max_programmed"]
    return {"auto_scale_factor": float(scale), "c_max_programmed": float(c_max)}


def colour_classes(n: int, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """A proper colouring of the graph on range(n) with the given edges; colour per node.

    Two colours when the graph is bipartite (Chimera); otherwise DSATUR, which on Pegasus and
    Zephyr subgraphs needs only a handful. Fewer classes means fewer passes per sweep.
    """
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(zip(rows.tolist(), cols.tolist()))
    if nx.is_bipartite(g):
        colour = nx.bipartite.color(g)
    else:
        colour = nx.greedy_color(g, strategy="saturation_largest_first")
    return np.array([colour[i] for i in range(n)], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class OrderedModel:
    """The SPIN model in update order, scaled into hardware units.

    Qubits are permuted so that each colour class is contiguous (``class_bounds``); ``clusters``
    lists each multi-qubit cluster's qubits, clusters of one colour class together
    (``cluster_class_sizes`` clusters per class). A sweep visits qubits 0 … n−1, then the
    clusters in this order.
    """

    labels: list  # internal index → BQM variable
    h: np.ndarray  # scaled, float32
    u: np.ndarray
    v: np.ndarray
    j: np.ndarray  # scaled, float32
    class_bounds: np.ndarray  # starts of the qubit colour classes, and n
    clusters: list[np.ndarray]
    cluster_class_sizes: list[int]

    @property
    def num_clusters(self) -> int:
        return len(self.clusters)

    @property
    def max_cluster_size(self) -> int:
        return max((len(c) for c in self.clusters), default=1)

    @property
    def clustered_qubits(self) -> int:
        return sum(len(c) for c in self.clusters)


def find_clusters(
    n: int, u: np.ndarray, v: np.ndarray, j: np.ndarray, chains: list[np.ndarray] | None, fraction: float
) -> list[np.ndarray]:
    """Multi-qubit clusters: the given chains, or the connected components of the couplers with
    J ≤ ``fraction`` · min J (the strongest ferromagnetic bonds)."""
    if chains is not None:
        return [c for c in chains if len(c) > 1]
    if not len(j) or j.min() >= 0:
        return []
    strong = j <= fraction * j.min()
    adj = sp.coo_matrix((np.ones(int(strong.sum())), (u[strong], v[strong])), shape=(n, n))
    _, label = connected_components(adj, directed=False)
    order = np.argsort(label, kind="stable")
    groups = np.split(order, np.flatnonzero(np.diff(label[order])) + 1)
    return [g for g in groups if len(g) > 1]


def order_model(
    variables: list,
    h0: np.ndarray,
    u0: np.ndarray,
    v0: np.ndarray,
    j0: np.ndarray,
    *,
    scale: float,
    chains_idx: list[np.ndarray] | None,
    settings: EmulatorSettings,
    colour: bool,
) -> OrderedModel:
    """The SPIN model (``variables``, h0, couplers (u0[e], v0[e]) of j0 as dimod's
    ``to_numpy_vectors`` gives them) in update order: by colour classes (``colour``, for the numpy
    kernel, which updates a class at once), else in the model's own order (the compiled kernel
    updates one qubit or cluster after another, for which any fixed order is a valid sweep)."""
    n = len(variables)
    u0, v0 = u0.astype(np.int64), v0.astype(np.int64)
    # Qubits of one colour class are made contiguous, so a class is a slice of the state.
    colours = colour_classes(n, u0, v0) if colour else np.zeros(n, np.int64)
    perm = np.argsort(colours, kind="stable")
    inv = np.empty(n, np.int64)
    inv[perm] = np.arange(n)
    u, v = inv[u0], inv[v0]
    j = (j0 * scale).astype(np.float32)
    bounds = np.r_[0, np.flatnonzero(np.diff(colours[perm])) + 1, n].astype(np.int64)
    ordered: list[np.ndarray] = []
    sizes: list[int] = []
    if settings.cluster_moves:
        given = None if chains_idx is None else [inv[c] for c in chains_idx]
        clusters = find_clusters(n, u, v, j, given, settings.cluster_bond_fraction)
        if clusters:
            owner = np.full(n, -1, np.int64)
            for c, members in enumerate(clusters):
                owner[members] = c
            cu, cv = owner[u], owner[v]
            between = (cu >= 0) & (cv >= 0) & (cu != cv)
            ccol = (
                colour_classes(len(clusters), cu[between], cv[between]) if colour else np.zeros(len(clusters), np.int64)
            )
            for colour_k in np.unique(ccol):
                chosen = np.flatnonzero(ccol == colour_k)
                ordered += [clusters[c] for c in chosen]
                sizes.append(len(chosen))
    return OrderedModel(
        [variables[k] for k in perm], (h0[perm] * scale).astype(np.float32), u, v, j, bounds, ordered, sizes
    )
