r"""The emulator's compiled anneal (numba): batches of reads, vectorised across the reads.

The moves are those of :mod:`atmexp.solvers.emulator` (*Dynamics*): per sweep at inverse
temperature β, a Metropolis proposal for every qubit and for every cluster, taken with probability

.. math::  P = \min(1, e^{-β ΔE}) = 2^{\min(0,\; 2 β \log_2(e)\, g)}, \qquad ΔE = -2 g,

where g = s_i f_i for a qubit (f_i = h̃_i + Σ_j J̃_ij s_j) and, for a cluster c,

.. math::  g_c = \sum_{i∈c} s_i \Big(\tilde h_i + \sum_{j∉c} \tilde J_{ij} s_j\Big)
              = \sum_{i∈c} s_i \big(f_i - \textstyle\sum_{j∈c} \tilde J_{ij} s_j\big).

The order within a sweep differs from the numpy kernel's (all qubits by colour class, then all
clusters by colour class): here each cluster's qubits are proposed one after another and then the
cluster as a whole, and the qubits in no cluster last. No spin outside a cluster moves between its
members' proposals and its own, so the outer fields f_i − Σ_{j∈c} J̃_ij s_j computed for the
members' moves are exact for the cluster's, which saves recomputing every bond leaving it. Every
move satisfies detailed balance for H̃, so any fixed order is a valid sweep with the same
stationary distribution; that p agrees with the numpy kernel's within its sampling error is
checked in ``tests/test_emulator.py`` and ``bench/bench_emulator.py``.

Random streams: read k of a call has its own xoshiro128+ generator (Blackman and Vigna; period
2^128 − 1), seeded by SplitMix64 from (call key, k); it draws the read's initial spins, its field
errors δh and every acceptance. The coupler errors δJ of programming p come from a SplitMix64
stream of (call key, p). So a read's result depends on the seed and its index only: not on the
batch it ran in, nor on the number of threads.

Why the loops look as they do: the state is (qubits × reads) float32 and every inner loop runs over
the reads of a batch, so LLVM makes SIMD code of it, which needs every step vectorisable:

- u ∈ {0, …, 2^24 − 1} is the top 24 bits of the read's generator;
- 2^x for x ∈ [−25, 0] is 2^k · 2^f with k = round(x), 2^f from Cephes' ``exp2f`` polynomial on
  [−½, ½] (relative error below 2·10^-7, float32's resolution) in Horner's form with fused
  multiply-adds (:func:`atmexp._numba.fma32`: six dependent steps where there were twelve,
  on the loop's longest chain), and the threshold P·2^24 is 2^f
  with k + 24 added to its exponent bits: exact (the same float as p·2^(k+24)), and 8 of the
  flip loop's 66 instructions per vector fewer than forming 2^(k+24) as float(1 << (k + 25)) / 2,
  whose shift numba types as int64 and so computes in 64-bit lanes;
- the move is taken when u + 1 ≤ P·2^24, i.e. with probability ⌊P·2^24⌋/2^24, as in the numpy
  kernel (moves less likely than 2^-24 are never taken);
- a qubit's couplers are padded to 6 + a multiple of 4 (zero couplings to an all-zero state row),
  so that a Chimera qubit's field is one pass over the reads; that pass adds the qubit's real
  couplers only (a branch on its degree, once per move, not per read): an embedded qubit has some
  4 of Chimera's 6, and adding zeros leaves the same float;
- a cluster member's new spin times its outer field is added to the cluster's gain in the
  member's own flip loop, not in a pass over the members afterwards, so the outer fields are one
  row, not one per member;
- the acceptance step of a lane is one inlined helper of scalars (:func:`_take`), for the qubit,
  the member and the cluster moves alike;
- the reads of a batch share one programming's couplings (scalars in the inner loops), except
  with ``noise_refresh="read"`` (:func:`anneal_per_read`);
- one call anneals several programmings' batches side by side (lanes ``seg[p]:seg[p+1]`` with
  couplings ``J[p]``): a move costs a fixed latency plus a cost per vector, and the latency is then
  paid once for all of them;
- the helpers are inlined (a call per move with its array arguments cost about as much as the
  move of one vector), and the two hot kernels are compiled with two vectors per loop iteration
  (:func:`atmexp._numba.interleaved`).

No ``fastmath``: the arithmetic is IEEE float32 lane by lane, so results do not depend on the
vector width, and the fused multiply-adds (IEEE's fusedMultiplyAdd, one rounding) not on whether
the CPU has an FMA instruction. The initial fields' Box–Muller gives the C library's log, cos and
sin results bit for bit, by vectorised polynomials and a rounding test
(:mod:`atmexp.solvers.emulator.gaussian`).
"""

from __future__ import annotations

import numpy as np

from atmexp._numba import fma32, interleaved, numba
from atmexp.solvers.emulator.gaussian import field_pair, field_pair_libm

LOG2E = 1.4426950408889634
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@numba.njit(cache=True, nogil=True)
def _splitmix64(x):
    """(next state, output) of SplitMix64 (Steele, Lea and Flood 2014)."""
    x = np.uint64(x + np.uint64(0x9E3779B97F4A7C15))
    z = x
    z = np.uint64((z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9))
    z = np.uint64((z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB))
    return x, np.uint64(z ^ (z >> np.uint64(31)))


@numba.njit(cache=True, nogil=True)
def coupler_errors(key, programming, sigma, E):
    """δJ of one programming: E draws of N(0, σ²) (Box–Muller on a SplitMix64 stream of
    (key, programming)), float32."""
    x = np.uint64(key ^ np.uint64(np.uint64(programming) * np.uint64(0xD1B54A32D192ED03)))
    out = np.empty(E, np.float32)
    for e in range(0, E, 2):
        x, a = _splitmix64(x)
        x, b = _splitmix64(x)
        u1 = (np.float64(a >> np.uint64(11)) + 1.0) * 2.0**-53
        u2 = np.float64(b >> np.uint64(11)) * 2.0**-53
        rad = sigma * np.sqrt(-2.0 * np.log(u1))
        out[e] = np.float32(rad * np.cos(2.0 * np.pi * u2))
        if e + 1 < E:
            out[e + 1] = np.float32(rad * np.sin(2.0 * np.pi * u2))
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _xoshiro(a0, a1, a2, a3):
    """One xoshiro128+ step of a lane's state (a0, a1, a2, a3): the top 24 bits of its output and
    the next state. Scalars in and out: an inlined helper given the state arrays would count their
    references inside the flip loops, which stops them vectorising."""
    out = np.uint32(a0 + a3)
    t = np.uint32(a1 << np.uint32(9))
    a2 ^= a0
    a3 ^= a1
    a1 ^= a2
    a0 ^= a3
    a2 ^= t
    a3 = np.uint32((a3 << np.uint32(11)) | (a3 >> np.uint32(21)))
    return np.int32(out >> np.uint32(8)), a0, a1, a2, a3


@numba.njit(cache=True, nogil=True, inline="always")
def _next24(s0, s1, s2, s3, r):
    """xoshiro128+ step of lane r; its top 24 bits."""
    u, s0[r], s1[r], s2[r], s3[r] = _xoshiro(s0[r], s1[r], s2[r], s3[r])
    return u


@numba.njit(cache=True, nogil=True, error_model="numpy")
def start_batch(key, first_read, S, H, lo, hi, h, sigma_h, fixed_h, s0, s1, s2, s3):
    """Seed the generators of lanes lo … hi − 1 as those of reads first_read …
    first_read + hi − lo − 1, draw their initial spins into ``S[:n]`` (row n zeros) and their
    fields h + δh into ``H`` (n × lanes); with ``fixed_h`` (one realisation for the whole call)
    ``H`` is left as given. Each read draws its spins, then its fields (:mod:`.gaussian`), in
    qubit order; the loops run over the lanes innermost, along the rows of ``S`` and ``H``, which
    leaves every read's stream as it was and lets the generator step vectorise. (The whole arrays
    and a lane range, not a slice of columns: a slice's rows have a stride numba does not know,
    and its loops then do not vectorise.)"""
    n = h.shape[0]
    L, U = np.uint64(lo), np.uint64(hi)  # unsigned: no wraparound test per index, which stops vectorising
    for r in range(L, U):
        x = np.uint64(key + np.uint64(first_read + np.int64(r) - lo) * _GOLDEN)
        x, a = _splitmix64(x)
        x, b = _splitmix64(x)
        s0[r], s1[r] = np.uint32(a & np.uint64(0xFFFFFFFF)), np.uint32(a >> np.uint64(32))
        s2[r], s3[r] = np.uint32(b & np.uint64(0xFFFFFFFF)), np.uint32(b >> np.uint64(32)) | np.uint32(1)
    for i in range(n):
        for r in range(L, U):
            S[i, r] = np.float32(1.0) if _next24(s0, s1, s2, s3, r) & 1 else np.float32(-1.0)
    for r in range(L, U):
        S[n, r] = 0.0
    if fixed_h:
        return
    # the generator steps in one vectorised loop, the pairs in another, and the rare pairs whose
    # float32 the polynomials cannot vouch for again by the C library
    u1 = np.empty(hi)
    u2 = np.empty(hi)
    unsure = np.empty(hi, np.bool_)
    for i in range(0, n, 2):
        for r in range(L, U):
            u1[r] = (np.float64(_next24(s0, s1, s2, s3, r)) + 1.0) * 2.0**-24
            u2[r] = np.float64(_next24(s0, s1, s2, s3, r)) * 2.0**-24
        ha = np.float64(h[i])
        b = min(i + 1, n - 1)  # a last odd row's sine lands on itself, then is overwritten
        hb = np.float64(h[b])
        any_unsure = False
        for r in range(L, U):
            fa, fb, unsure[r] = field_pair(ha, hb, u1[r], u2[r], sigma_h)
            H[b, r] = fb
            H[i, r] = fa
            any_unsure |= unsure[r]
        if any_unsure:
            for r in range(L, U):
                if unsure[r]:
                    fa, fb = field_pair_libm(ha, hb, u1[r], u2[r], sigma_h)
                    H[b, r] = fb
                    H[i, r] = fa


@numba.njit(cache=True, nogil=True, inline="always")
def _threshold(x):
    """P·2^24 for P = 2^x, x ∈ [−25, 0] (module docstring): 2^f by the polynomial, then k + 24
    added to its exponent bits, exact since 2^f ∈ [0.7, 1.42]."""
    k = np.int32(np.floor(x + np.float32(0.5)))
    f = x - np.float32(k)
    p = fma32(np.float32(1.535336188319500e-4), f, np.float32(1.339887440266574e-3))
    p = fma32(p, f, np.float32(9.618437357674640e-3))
    p = fma32(p, f, np.float32(5.550332471162809e-2))
    p = fma32(p, f, np.float32(2.402264791363012e-1))
    p = fma32(p, f, np.float32(6.931472028550421e-1))
    p = fma32(p, f, np.float32(1.0))
    return np.int32(np.float32(p).view(np.int32) + np.int32((k + np.int32(24)) << np.int32(23))).view(np.float32)


@numba.njit(cache=True, nogil=True, inline="always")
def _take(x, a0, a1, a2, a3):
    """Whether a lane with generator state (a0, a1, a2, a3) takes a move of P = 2^min(0, x):
    u + 1 ≤ P·2^24, u the top 24 bits of its next xoshiro128+ output; and the advanced state."""
    x = min(x, np.float32(0.0))
    x = max(x, np.float32(-25.0))
    thr = _threshold(x)
    u, a0, a1, a2, a3 = _xoshiro(a0, a1, a2, a3)
    return np.float32(u) + np.float32(1.0) <= thr, a0, a1, a2, a3


@numba.njit(cache=True, nogil=True, inline="always")
def _flip_qubit(S, i, g, c, s0, s1, s2, s3):
    """Per read r: flip S[i, r] with P = 2^min(0, c·g[r]·S[i, r]), g the qubit's field. Rows are
    indexed rather than sliced: a view per move costs its reference counting in the hot loop."""
    for r in range(g.shape[0]):
        si = S[i, r]
        take, s0[r], s1[r], s2[r], s3[r] = _take(c * g[r] * si, s0[r], s1[r], s2[r], s3[r])
        S[i, r] = -si if take else si


@numba.njit(cache=True, nogil=True, inline="always")
def _flip_member(S, i, g, c, s0, s1, s2, s3, outer, gain):
    """:func:`_flip_qubit` for a cluster's member, adding s_i·outer[r] (its new spin times its field
    from outside the cluster) to the cluster's gain in the same pass."""
    for r in range(g.shape[0]):
        si = S[i, r]
        take, s0[r], s1[r], s2[r], s3[r] = _take(c * g[r] * si, s0[r], s1[r], s2[r], s3[r])
        si = -si if take else si
        S[i, r] = si
        gain[r] += si * outer[r]


@numba.njit(cache=True, nogil=True, inline="always")
def _cluster_sign(g, c, s0, s1, s2, s3):
    """Per read r: the cluster move with gain g[r] is taken with P = 2^min(0, c·g[r]); g[r] becomes
    the sign to multiply the cluster's spins by (−1 taken, +1 not)."""
    for r in range(g.shape[0]):
        take, s0[r], s1[r], s2[r], s3[r] = _take(c * g[r], s0[r], s1[r], s2[r], s3[r])
        g[r] = np.float32(-1.0) if take else np.float32(1.0)


@numba.njit(cache=True, nogil=True, inline="always")
def _qubit_field(S, H, J, seg, i, ptr, nbr, eid, deg, field):
    """field = h̃_i + Σ_j J̃_ij s_j for every read (couplers in a first pass of up to 6, then passes
    of 4); the reads ``seg[p]:seg[p+1]`` take programming p's couplings ``J[p]``. The first pass
    adds the qubit's deg[i] couplers only, not the zero padding: that is the same float, and an
    embedded qubit averages some 4 couplers of its 6."""
    k = ptr[i]
    d = deg[i]
    j0, j1, j2, j3, j4, j5 = nbr[k], nbr[k + 1], nbr[k + 2], nbr[k + 3], nbr[k + 4], nbr[k + 5]
    e0, e1, e2, e3, e4, e5 = eid[k], eid[k + 1], eid[k + 2], eid[k + 3], eid[k + 4], eid[k + 5]
    for p in range(seg.shape[0] - 1):
        w0, w1, w2, w3, w4, w5 = J[p, e0], J[p, e1], J[p, e2], J[p, e3], J[p, e4], J[p, e5]
        lo, hi = np.uint64(seg[p]), np.uint64(seg[p + 1])
        if d >= 6:
            for r in range(lo, hi):
                field[r] = (
                    H[i, r]
                    + w0 * S[j0, r]
                    + w1 * S[j1, r]
                    + w2 * S[j2, r]
                    + w3 * S[j3, r]
                    + w4 * S[j4, r]
                    + w5 * S[j5, r]
                )
        elif d == 5:
            for r in range(lo, hi):
                field[r] = H[i, r] + w0 * S[j0, r] + w1 * S[j1, r] + w2 * S[j2, r] + w3 * S[j3, r] + w4 * S[j4, r]
        elif d == 4:
            for r in range(lo, hi):
                field[r] = H[i, r] + w0 * S[j0, r] + w1 * S[j1, r] + w2 * S[j2, r] + w3 * S[j3, r]
        elif d == 3:
            for r in range(lo, hi):
                field[r] = H[i, r] + w0 * S[j0, r] + w1 * S[j1, r] + w2 * S[j2, r]
        elif d == 2:
            for r in range(lo, hi):
                field[r] = H[i, r] + w0 * S[j0, r] + w1 * S[j1, r]
        else:
            for r in range(lo, hi):
                field[r] = H[i, r] + w0 * S[j0, r]
    for k in range(ptr[i] + 6, ptr[i + 1], 4):
        j0, j1, j2, j3 = nbr[k], nbr[k + 1], nbr[k + 2], nbr[k + 3]
        e0, e1, e2, e3 = eid[k], eid[k + 1], eid[k + 2], eid[k + 3]
        for p in range(seg.shape[0] - 1):
            w0, w1, w2, w3 = J[p, e0], J[p, e1], J[p, e2], J[p, e3]
            for r in range(np.uint64(seg[p]), np.uint64(seg[p + 1])):
                field[r] += w0 * S[j0, r] + w1 * S[j1, r] + w2 * S[j2, r] + w3 * S[j3, r]


@numba.njit(cache=True, nogil=True, inline="always")
def _outer_field(S, J, seg, field, iptr, inbr, ieid, m, outer):
    """outer = field − Σ_{j in the cluster} J̃_ij s_j: member m's field from outside its cluster."""
    k = iptr[m]
    if k == iptr[m + 1]:
        for r in range(field.shape[0]):
            outer[r] = field[r]
        return
    # the first pair of couplers with the copy, (field − (a + b)) as in a copy then a subtraction
    j0, j1 = inbr[k], inbr[k + 1]
    e0, e1 = ieid[k], ieid[k + 1]
    for p in range(seg.shape[0] - 1):
        w0, w1 = J[p, e0], J[p, e1]
        for r in range(np.uint64(seg[p]), np.uint64(seg[p + 1])):
            outer[r] = field[r] - (w0 * S[j0, r] + w1 * S[j1, r])
    for k in range(iptr[m] + 2, iptr[m + 1], 2):
        j0, j1 = inbr[k], inbr[k + 1]
        e0, e1 = ieid[k], ieid[k + 1]
        for p in range(seg.shape[0] - 1):
            w0, w1 = J[p, e0], J[p, e1]
            for r in range(np.uint64(seg[p]), np.uint64(seg[p + 1])):
                outer[r] -= w0 * S[j0, r] + w1 * S[j1, r]


@numba.njit(cache=True, nogil=True)
def anneal_shared(
    S, H, J, seg, ptr, nbr, eid, deg, cptr, members, iptr, inbr, ieid, free, betas, s0, s1, s2, s3, scratch
):
    """Anneal the ±1 float32 state ``S`` in place through ``betas``, for reads in groups that each
    share one programming.

    ``S`` is ((n + 1) × R): the qubits and a row of zeros (n); ``H`` (n × R): the reads' fields
    h̃; ``J`` (P × (E + 1)): the couplings J̃ of P programmings, J[:, E] = 0, programming p for the
    reads ``seg[p]:seg[p+1]``. Several programmings in one call give every move P independent
    runs over the reads, which the out-of-order core overlaps: the latency of a move, which one
    programming's 100 reads do not hide, is paid once for all P. Qubit i's couplers are
    ``nbr``/``eid`` over ``ptr[i]:ptr[i+1]`` (padded to 6 + a multiple of 4 with zero terms), deg[i]
    of them real.
    Cluster q's qubits are ``members[cptr[q]:cptr[q+1]]``; member m's couplers inside its cluster
    are ``inbr``/``ieid`` over ``iptr[m]:iptr[m+1]`` (padded to a multiple of 2). ``free``: the
    qubits in no cluster. ``s0..s3``: the reads' generators (advanced). ``scratch``
    (3 × R): the field, the cluster gain and a member's outer field, passed
    in rather than allocated here so that the caller can give each thread cache lines of its own.
    """
    R = S.shape[1]
    field, gain, outer = scratch[0], scratch[1], scratch[2]
    for t in range(betas.shape[0]):
        c = np.float32(2.0 * betas[t] * LOG2E)
        for q in range(cptr.shape[0] - 1):
            # the cluster's qubits one by one, then the cluster as a whole: the spins outside it
            # do not move in between, so the gain Σ s_i·outer_i, summed as each member moves, is
            # exact for the cluster move
            for r in range(R):
                gain[r] = 0.0
            for m in range(cptr[q], cptr[q + 1]):
                i = members[m]
                _qubit_field(S, H, J, seg, i, ptr, nbr, eid, deg, field)
                _outer_field(S, J, seg, field, iptr, inbr, ieid, m, outer)
                _flip_member(S, i, field, c, s0, s1, s2, s3, outer, gain)
            _cluster_sign(gain, c, s0, s1, s2, s3)
            for m in range(cptr[q], cptr[q + 1]):
                i = members[m]
                for r in range(R):
                    S[i, r] *= gain[r]
        for f in range(free.shape[0]):
            i = free[f]
            _qubit_field(S, H, J, seg, i, ptr, nbr, eid, deg, field)
            _flip_qubit(S, i, field, c, s0, s1, s2, s3)


@numba.njit(cache=True, nogil=True, inline="always")
def _qubit_field_per_read(S, H, JR, i, ptr, nbr, eid, field):
    """:func:`_qubit_field` with couplings per read ``JR`` (the first pass of 6 with its padding)."""
    R = field.shape[0]
    k = ptr[i]
    j0, j1, j2, j3, j4, j5 = nbr[k], nbr[k + 1], nbr[k + 2], nbr[k + 3], nbr[k + 4], nbr[k + 5]
    e0, e1, e2, e3, e4, e5 = eid[k], eid[k + 1], eid[k + 2], eid[k + 3], eid[k + 4], eid[k + 5]
    for r in range(R):
        field[r] = (
            H[i, r]
            + JR[e0, r] * S[j0, r]
            + JR[e1, r] * S[j1, r]
            + JR[e2, r] * S[j2, r]
            + JR[e3, r] * S[j3, r]
            + JR[e4, r] * S[j4, r]
            + JR[e5, r] * S[j5, r]
        )
    for k in range(ptr[i] + 6, ptr[i + 1], 4):
        j0, j1, j2, j3 = nbr[k], nbr[k + 1], nbr[k + 2], nbr[k + 3]
        e0, e1, e2, e3 = eid[k], eid[k + 1], eid[k + 2], eid[k + 3]
        for r in range(R):
            field[r] += JR[e0, r] * S[j0, r] + JR[e1, r] * S[j1, r] + JR[e2, r] * S[j2, r] + JR[e3, r] * S[j3, r]


@numba.njit(cache=True, nogil=True, inline="always")
def _outer_field_per_read(S, JR, field, iptr, inbr, ieid, m, outer):
    """:func:`_outer_field` with couplings per read ``JR``."""
    R = field.shape[0]
    for r in range(R):
        outer[r] = field[r]
    for k in range(iptr[m], iptr[m + 1], 2):
        j0, j1 = inbr[k], inbr[k + 1]
        e0, e1 = ieid[k], ieid[k + 1]
        for r in range(R):
            outer[r] -= JR[e0, r] * S[j0, r] + JR[e1, r] * S[j1, r]


@numba.njit(cache=True, nogil=True)
def anneal_per_read(
    S, H, JR, ptr, nbr, eid, deg, cptr, members, iptr, inbr, ieid, free, betas, s0, s1, s2, s3, scratch
):
    """:func:`anneal_shared` with couplings per read: ``JR`` ((E + 1) × R, row E zeros). ``deg`` is
    taken for the same index arguments and not used: the first pass here keeps its padding."""
    R = S.shape[1]
    field, gain, outer = scratch[0], scratch[1], scratch[2]
    for t in range(betas.shape[0]):
        c = np.float32(2.0 * betas[t] * LOG2E)
        for q in range(cptr.shape[0] - 1):
            # the cluster's qubits one by one, then the cluster as a whole: the spins outside it
            # do not move in between, so the gain Σ s_i·outer_i, summed as each member moves, is
            # exact for the cluster move
            for r in range(R):
                gain[r] = 0.0
            for m in range(cptr[q], cptr[q + 1]):
                i = members[m]
                _qubit_field_per_read(S, H, JR, i, ptr, nbr, eid, field)
                _outer_field_per_read(S, JR, field, iptr, inbr, ieid, m, outer)
                _flip_member(S, i, field, c, s0, s1, s2, s3, outer, gain)
            _cluster_sign(gain, c, s0, s1, s2, s3)
            for m in range(cptr[q], cptr[q + 1]):
                i = members[m]
                for r in range(R):
                    S[i, r] *= gain[r]
        for f in range(free.shape[0]):
            i = free[f]
            _qubit_field_per_read(S, H, JR, i, ptr, nbr, eid, field)
            _flip_qubit(S, i, field, c, s0, s1, s2, s3)


# the two hot kernels compiled with two vectors per loop iteration (bit-identical, faster)
anneal_shared = interleaved(anneal_shared)
anneal_per_read = interleaved(anneal_per_read)


def _ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The concatenation of range(starts[r], starts[r] + lengths[r]) over the rows r."""
    lengths = np.asarray(lengths, np.int64)
    offsets = np.cumsum(lengths) - lengths
    return np.repeat(np.asarray(starts, np.int64) - offsets, lengths) + np.arange(int(lengths.sum()), dtype=np.int64)


def _padded(
    lengths: np.ndarray, columns: list[np.ndarray], fill: list[int], *, first: int, step: int
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Rows of ``lengths[r]`` consecutive entries of ``columns`` (row after row), each row padded
    with ``fill`` to ``first`` + a multiple of ``step`` entries; the row pointer and the columns."""
    lengths = np.asarray(lengths, np.int64)
    padded = first + np.maximum(0, -(-(lengths - first) // step) * step)
    ptr = np.concatenate([[0], np.cumsum(padded)]).astype(np.int64)
    at = _ranges(ptr[:-1], lengths)  # entry k of row r goes to ptr[r] + k
    out = []
    for col, pad in zip(columns, fill):
        dense = np.full(int(ptr[-1]), pad, np.int64)
        dense[at] = col
        out.append(dense)
    return ptr, out


def pack(n: int, u: np.ndarray, v: np.ndarray, clusters: list[np.ndarray]) -> dict[str, np.ndarray]:
    """The index arrays of :func:`anneal_shared` for qubits range(n), couplers (u[e], v[e]) and
    ``clusters`` in update order. Padding entries point at state row n (zeros) and coupler E
    (zero), so that no padded row aliases the row being updated."""
    E = len(u)
    src = np.concatenate([u, v]).astype(np.int64)
    dst = np.concatenate([v, u]).astype(np.int64)
    edge = np.concatenate([np.arange(E), np.arange(E)])
    order = np.lexsort((dst, src))
    src, dst, edge = src[order], dst[order], edge[order]
    deg = np.bincount(src, minlength=n).astype(np.int64)
    # a qubit's first pass adds 6 couplers (Chimera's degree), the others 4
    ptr, (nbr, eid) = _padded(deg, [dst, edge], [n, E], first=6, step=4)
    owner = np.full(n, -1, np.int64)
    for q, qubits in enumerate(clusters):
        owner[qubits] = q
    members = np.concatenate(clusters).astype(np.int64) if clusters else np.zeros(0, np.int64)
    # member m's couplers inside its cluster, members in update order
    inside = (owner[src] >= 0) & (owner[src] == owner[dst])
    count = np.bincount(src[inside], minlength=n)
    pick = _ranges((np.cumsum(count) - count)[members], count[members])
    iptr, (inbr, ieid) = _padded(count[members], [dst[inside][pick], edge[inside][pick]], [n, E], first=0, step=2)
    cptr = np.concatenate([[0], np.cumsum([len(m) for m in clusters])]).astype(np.int64)
    free = np.flatnonzero(owner < 0).astype(np.int64)
    return {
        "ptr": ptr,
        "nbr": nbr,
        "eid": eid,
        "deg": deg,
        "cptr": cptr,
        "members": members,
        "iptr": iptr,
        "inbr": inbr,
        "ieid": ieid,
        "free": free,
    }
