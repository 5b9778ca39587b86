r"""The emulator's reference kernel (numpy and scipy.sparse): ``kernel="numpy"``.

The reference that the compiled kernel (:mod:`atmexp.solvers.emulator.kernel_numba`) is checked
against: the same Markov chain with other random streams and another order within a sweep
(``tests/test_emulator.py`` and ``bench/bench_emulator.py`` compare their success probabilities).

Reads are vectorised: a (qubits × reads) state in float32, one colour class updated for all reads
at once with sparse local-field products; reads are processed in batches of ``batch_size`` to
bound memory (about 16·(couplers + qubits)·batch_size bytes with per-read noise). Samples depend
on ``batch_size`` through the random stream.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from atmexp.solvers.emulator.settings import COUPLER_DRAW_READS


@dataclass
class _SpinClass:
    """Qubits start:stop (contiguous after the colour permutation) and their half-edges."""

    start: int
    stop: int
    indptr: np.ndarray  # CSR row pointer of the half-edges (sorted by their qubit in the class)
    nbr: np.ndarray  # other end of each half-edge (global index)
    eid: np.ndarray  # coupler id of each half-edge
    incidence: sp.csr_matrix  # (class size × half-edges) of ones: half-edge → its qubit

    @property
    def size(self) -> int:
        return self.stop - self.start


@dataclass
class _ClusterClass:
    """Non-adjacent clusters updated together."""

    spins: np.ndarray  # global indices, grouped by cluster
    member: sp.csr_matrix  # (clusters × spins) of ones: spin → its cluster
    cluster_of: np.ndarray  # local cluster index of each entry of ``spins``
    indptr: np.ndarray  # CSR row pointer of the boundary half-edges, rows = entries of ``spins``
    nbr: np.ndarray  # outer end of each boundary half-edge
    eid: np.ndarray  # coupler id of each boundary half-edge
    incidence: sp.csr_matrix  # (spins × boundary half-edges) of ones
    num_clusters: int

    @property
    def size(self) -> int:
        return len(self.spins)


@dataclass
class _Compiled:
    """The ordered model (:class:`atmexp.solvers.emulator.model.OrderedModel`) with its sparse operators."""

    h: np.ndarray
    j: np.ndarray
    spin_classes: list[_SpinClass]
    cluster_classes: list[_ClusterClass]


def compile_classes(ordered) -> _Compiled:
    """Half-edge structures of each qubit colour class and each cluster colour class."""
    n, u, v = len(ordered.h), ordered.u, ordered.v
    E = len(ordered.j)
    src = np.concatenate([u, v])
    dst = np.concatenate([v, u])
    eid = np.concatenate([np.arange(E), np.arange(E)])
    order = np.lexsort((dst, src))
    src, dst, eid = src[order], dst[order], eid[order]

    spin_classes = []
    for start, stop in zip(ordered.class_bounds[:-1], ordered.class_bounds[1:]):
        m = (src >= start) & (src < stop)
        s_, d_, e_ = src[m] - start, dst[m], eid[m]
        indptr = _indptr(s_, stop - start)
        spin_classes.append(_SpinClass(int(start), int(stop), indptr, d_, e_, _incidence(indptr)))

    cluster_classes: list[_ClusterClass] = []
    owner = np.full(n, -1, np.int64)
    for c, members in enumerate(ordered.clusters):
        owner[members] = c
    first = 0
    for size in ordered.cluster_class_sizes:
        chosen = ordered.clusters[first : first + size]
        first += size
        spins = np.concatenate(chosen)
        cluster_of = np.repeat(np.arange(len(chosen)), [len(c) for c in chosen])
        local = np.full(n, -1, np.int64)
        local[spins] = np.arange(len(spins))
        # Boundary half-edges: from a spin of a chosen cluster to a spin outside that cluster.
        m = (local[src] >= 0) & (owner[dst] != owner[src])
        s_, d_, e_ = local[src[m]], dst[m], eid[m]
        by_row = np.argsort(s_, kind="stable")
        s_, d_, e_ = s_[by_row], d_[by_row], e_[by_row]
        ns = len(spins)
        indptr = _indptr(s_, ns)
        cluster_classes.append(
            _ClusterClass(
                spins=spins,
                member=sp.csr_matrix((np.ones(ns, np.float32), (cluster_of, np.arange(ns))), shape=(len(chosen), ns)),
                cluster_of=cluster_of,
                indptr=indptr,
                nbr=d_,
                eid=e_,
                incidence=_incidence(indptr),
                num_clusters=len(chosen),
            )
        )
    return _Compiled(ordered.h, ordered.j, spin_classes, cluster_classes)


def _indptr(rows: np.ndarray, size: int) -> np.ndarray:
    """CSR row pointer of entries sorted by row."""
    return np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=size))]).astype(np.int64)


def _incidence(indptr: np.ndarray) -> sp.csr_matrix:
    """(rows × entries) of ones: sums each row's consecutive entries."""
    m = int(indptr[-1])
    return sp.csr_matrix((np.ones(m, np.float32), np.arange(m), indptr), shape=(len(indptr) - 1, m))


_ACCEPT_BITS = 24


def _metropolis_accept(gain: np.ndarray, beta: float, bits: np.random.BitGenerator) -> np.ndarray:
    """Accept where u < exp(−β ΔE), ΔE = −2·gain (``gain`` is overwritten).

    u is a 24-bit uniform from the raw bit stream and the probability is floored to a multiple of
    2^-24 (moves less likely than e^-16.6 are never taken): a uniform float and an exponential
    variate cost 2-3x more. Exponents are clipped at −60 because exp() of float32 arguments
    below −87 leaves numpy's vector path.
    """
    gain *= np.float32(2.0 * beta)
    np.clip(gain, np.float32(-60.0), np.float32(0.0), out=gain)
    np.exp(gain, out=gain)
    gain *= np.float32(1 << _ACCEPT_BITS)
    threshold = gain.astype(np.int32)
    u = bits.random_raw((gain.size + 1) // 2).view(np.uint32)[: gain.size].reshape(gain.shape)
    u >>= np.uint32(32 - _ACCEPT_BITS)
    return u.view(np.int32) < threshold


def _flip(block: np.ndarray, where: np.ndarray) -> None:
    """s → −s where ``where``: an XOR of the float32 sign bit (a masked negative is 10x slower)."""
    np.bitwise_xor(block.view(np.uint32), np.left_shift(where, 31, dtype=np.uint32), out=block.view(np.uint32))


def anneal(
    model: _Compiled,
    *,
    num_reads: int,
    betas: np.ndarray,
    sigma_h: float,
    sigma_j: float,
    refresh: str,
    reads_per_programming: int,
    batch_size: int,
    rng: np.random.Generator,
    initial: np.ndarray | None = None,
    chained: bool = False,
) -> np.ndarray:
    """Final states, (num_reads × n) int8 in internal order. Each read starts from ``initial``
    (n ±1 spins, internal order) when given, else from random spins (drawn either way, so the
    stream is the same); with ``chained``, from the previous read's final state (the first read
    from ``initial``), one read per batch."""
    if chained:
        batch_size = 1
    start_state = None if initial is None else np.asarray(initial, np.float32).copy()
    n, E = len(model.h), len(model.j)
    out = np.empty((num_reads, n), dtype=np.int8)
    h_static = None
    shared = None
    if refresh == "call":
        h_static = model.h + np.float32(sigma_h) * rng.standard_normal(n, dtype=np.float32)
        shared = _field_operators(model, model.j + np.float32(sigma_j) * rng.standard_normal(E, dtype=np.float32))
    elif sigma_j == 0:
        shared = _field_operators(model, model.j)
    block = COUPLER_DRAW_READS[refresh](num_reads, reads_per_programming) or num_reads
    for start in range(0, num_reads, block):
        stop = min(start + block, num_reads)
        if refresh == "programming" and sigma_j > 0:
            shared = _field_operators(model, model.j + np.float32(sigma_j) * rng.standard_normal(E, dtype=np.float32))
        for first in range(start, stop, batch_size):
            R = min(batch_size, stop - first)
            if h_static is not None:
                hn = np.broadcast_to(h_static[:, None], (n, R))
            else:
                hn = np.broadcast_to(model.h[:, None], (n, R))
                if sigma_h > 0:
                    hn = hn + np.float32(sigma_h) * rng.standard_normal((n, R), dtype=np.float32)
            jn = None
            if shared is None:
                jn = model.j[:, None] + np.float32(sigma_j) * rng.standard_normal((E, R), dtype=np.float32)
            S = rng.integers(0, 2, size=(n, R), dtype=np.int8).astype(np.float32)
            S *= 2.0
            S -= 1.0
            if start_state is not None:
                S[:] = start_state[:, None]
            _run_batch(model, S, hn, shared, jn, betas, rng.bit_generator)
            out[first : first + R] = S.T
            if chained:
                start_state = S[:, -1].copy()
    return out


def _run_batch(
    model: _Compiled,
    S: np.ndarray,
    hn: np.ndarray,
    shared: tuple | None,
    jn: np.ndarray | None,
    betas: np.ndarray,
    bits: np.random.BitGenerator,
) -> None:
    """Anneal the (n × R) state ``S`` in place through ``betas``.

    Local fields come from ``shared`` CSR operators (one coupling set for the batch) or, with
    per-read couplings ``jn`` (E × R), from per-read edge products: 1.5-2.5x the cost, the price
    of fresh coupler errors for every read.
    """
    R = S.shape[1]
    spin_field = _local_fields(model.spin_classes, None if shared is None else shared[0], jn, R)
    clus_field = _local_fields(model.cluster_classes, None if shared is None else shared[1], jn, R)
    h_spin = [np.ascontiguousarray(hn[c.start : c.stop]) for c in model.spin_classes]
    h_clus = [np.ascontiguousarray(hn[c.spins]) for c in model.cluster_classes]
    for beta in betas:
        for cls, local, h in zip(model.spin_classes, spin_field, h_spin):
            block = S[cls.start : cls.stop]
            field = local(S)
            field += h
            field *= block
            _flip(block, _metropolis_accept(field, beta, bits))
        for cls, local, h in zip(model.cluster_classes, clus_field, h_clus):
            sub = S[cls.spins]
            field = local(S)
            field += h
            field *= sub
            gain = cls.member @ field
            _flip(sub, _metropolis_accept(gain, beta, bits)[cls.cluster_of])
            S[cls.spins] = sub


def _local_fields(classes, ops: list | None, jn: np.ndarray | None, R: int) -> list:
    """Per colour class, S ↦ Σ_j J_ij s_j for the class's spins: a shared CSR operator, or the
    per-read edge products with couplings ``jn`` (E × R) into a buffer reused every sweep."""
    if ops is not None:
        return [op.__matmul__ for op in ops]

    def per_read(c):
        js, buf = jn[c.eid], np.empty((len(c.nbr), R), np.float32)

        def field(S: np.ndarray) -> np.ndarray:
            prod = np.take(S, c.nbr, axis=0, out=buf)
            prod *= js
            return c.incidence @ prod

        return field

    return [per_read(c) for c in classes]


def _field_operators(model: _Compiled, j: np.ndarray) -> tuple[list, list]:
    """CSR local-field operators for one coupling set shared by all reads of a batch or call."""
    n = len(model.h)

    def op(c) -> sp.csr_matrix:
        return sp.csr_matrix((j[c.eid], c.nbr, c.indptr), shape=(c.size, n))

    return [op(c) for c in model.spin_classes], [op(c) for c in model.cluster_classes]
