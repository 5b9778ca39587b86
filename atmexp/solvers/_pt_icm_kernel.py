"""numba kernels of ``solver=pt_icm`` (:mod:`atmexp.solvers.pt_icm` states the maths).

The model is an Ising model in CSR form, symmetric, explicit zeros removed: ``h[i]`` and, for
``p`` in ``indptr[i]:indptr[i+1]``, the coupling ``w[p]`` between ``i`` and ``nbr[p]``. Its energy
is E(s) = Σ h_i s_i + Σ_{i<j} J_ij s_i s_j. Every replica keeps its local fields
f_i = h_i + Σ_j J_ij s_j, so a flip costs ΔE = −2 s_i f_i and an accepted one O(degree).

Random numbers come from xoshiro256** with a state of four uint64 per read, owned by the read, so
a read's result depends on its seed alone, never on which thread runs it.
"""

from __future__ import annotations

import math

import numpy as np

from atmexp._numba import numba

# Below exp(-40) ≈ 4e-18 a proposal cannot be accepted by a 53-bit uniform draw anyway; skipping
# the draw saves most of the cold replicas' work.
_MAX_EXPONENT = 40.0
# A state replaces the best one only when lower by more than the incremental-energy rounding error.
_TOLERANCE = 1e-9
# Fields and energies are recomputed from scratch this often, so rounding cannot accumulate.
_REFRESH_SWEEPS = 256

_U5 = np.uint64(5)
_U7 = np.uint64(7)
_U9 = np.uint64(9)
_U11 = np.uint64(11)
_U17 = np.uint64(17)
_U19 = np.uint64(19)
_U45 = np.uint64(45)
_U57 = np.uint64(57)
_U1 = np.uint64(1)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53


@numba.njit(cache=True, nogil=True)
def next_u64(state):
    """xoshiro256** (Blackman and Vigna): the next 64 random bits; advances ``state``."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    x = s1 * _U5
    result = ((x << _U7) | (x >> _U57)) * _U9
    t = s1 << _U17
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << _U45) | (s3 >> _U19)
    state[0] = s0
    state[1] = s1
    state[2] = s2
    state[3] = s3
    return result


@numba.njit(cache=True, nogil=True)
def uniform(state):
    """A uniform double in [0, 1) from the top 53 bits."""
    return (next_u64(state) >> _U11) * _TO_UNIT


@numba.njit(cache=True, nogil=True)
def local_fields(s, f, h, indptr, nbr, w):
    """Fill ``f`` with the local fields of ``s``; return E(s) = (Σ h_i s_i + Σ s_i f_i) / 2."""
    e = 0.0
    for i in range(h.size):
        acc = h[i]
        for p in range(indptr[i], indptr[i + 1]):
            acc += w[p] * s[nbr[p]]
        f[i] = acc
        e += s[i] * (h[i] + acc)
    return 0.5 * e


@numba.njit(cache=True, nogil=True)
def _flip(i, s, f, indptr, nbr, w):
    """Flip spin ``i`` and update the neighbours' fields; return the energy change."""
    de = -2.0 * s[i] * f[i]
    v = -s[i]
    s[i] = v
    for p in range(indptr[i], indptr[i + 1]):
        f[nbr[p]] += 2.0 * w[p] * v
    return de


@numba.njit(cache=True, nogil=True)
def _copy(src, dst):
    # A loop, not dst[:] = src: slice assignment costs seconds of compile time.
    for i in range(src.size):
        dst[i] = src[i]


@numba.njit(cache=True, nogil=True)
def metropolis_sweep(s, f, e, beta, indptr, nbr, w, state, best_e, best_s):
    """One sequential Metropolis sweep at ``beta``; returns the new energy. Any state lower than
    ``best_e[0]`` seen on the way is copied to ``best_s``."""
    for i in range(s.size):
        de = -2.0 * s[i] * f[i]
        if de > 0.0:
            x = beta * de
            if x > _MAX_EXPONENT or uniform(state) >= math.exp(-x):
                continue
        e += _flip(i, s, f, indptr, nbr, w)
        if e < best_e[0] - _TOLERANCE:
            best_e[0] = e
            _copy(s, best_s)
    return e


@numba.njit(cache=True, nogil=True)
def icm_move(sa, sb, fa, fb, indptr, nbr, w, start, stack, mark, stamp):
    """Houdayer's move: grow the cluster of sites with s^a_i ≠ s^b_i connected through nonzero
    couplings from ``start`` (which must have s^a ≠ s^b) and flip it in both replicas.

    ``stack`` (n ints) is scratch; ``mark`` holds ``stamp`` for sites already in the cluster, so
    it never needs clearing if every call gets a new stamp. Returns (ΔE_a, ΔE_b, cluster size);
    ΔE_a + ΔE_b = 0 up to rounding. Flipping a member in both replicas keeps s^a ≠ s^b there, so
    the growth test stays valid while the cluster is being flipped.
    """
    dea = 0.0
    deb = 0.0
    size = 0
    mark[start] = stamp
    stack[0] = start
    top = 1
    while top > 0:
        top -= 1
        i = stack[top]
        dea += _flip(i, sa, fa, indptr, nbr, w)
        deb += _flip(i, sb, fb, indptr, nbr, w)
        size += 1
        for p in range(indptr[i], indptr[i + 1]):
            j = nbr[p]
            if mark[j] != stamp and sa[j] != sb[j]:
                mark[j] = stamp
                stack[top] = j
                top += 1
    return dea, deb, size


@numba.njit(cache=True, nogil=True)
def _keep_if_best(r, s, e, best_e, best_s):
    if e[r] < best_e[0] - _TOLERANCE:
        best_e[0] = e[r]
        _copy(s[r], best_s)


@numba.njit(cache=True, nogil=True)
def pt_icm_read(h, indptr, nbr, w, betas, num_sweeps, icm_every, num_icm, state, best_s, swap_accepted, counters):
    """One independent PT-ICM run: two replicas at each of the ascending ``betas``, from random
    states; ICM on the ``num_icm`` largest betas every ``icm_every`` sweeps.

    Writes the lowest-energy state seen to ``best_s``, the accepted exchanges of each adjacent
    pair (out of 2 ``num_sweeps`` attempts) to ``swap_accepted``, and to ``counters`` the number
    of cluster moves and of sites they flipped. Returns the best energy (model units).
    """
    n = h.size
    nt = betas.size
    m = 2 * nt
    s = np.empty((m, n), np.int8)
    f = np.empty((m, n), np.float64)
    e = np.empty(m, np.float64)
    for r in range(m):
        bits = np.uint64(0)
        for i in range(n):
            if i % 64 == 0:
                bits = next_u64(state)
            s[r, i] = 1 if (bits >> np.uint64(i % 64)) & _U1 else -1
        e[r] = local_fields(s[r], f[r], h, indptr, nbr, w)
    # slot[c, k]: the replica of chain c at betas[k]; an exchange swaps slots, not states.
    slot = np.empty((2, nt), np.int64)
    for c in range(2):
        for k in range(nt):
            slot[c, k] = c * nt + k
    best_e = np.empty(1, np.float64)
    best_e[0] = np.inf
    for r in range(m):
        _keep_if_best(r, s, e, best_e, best_s)
    stack = np.empty(n, np.int64)
    mark = np.zeros(n, np.int64)
    differ = np.empty(n, np.int64)
    stamp = 0
    for sweep in range(num_sweeps):
        for c in range(2):
            for k in range(nt):
                r = slot[c, k]
                e[r] = metropolis_sweep(s[r], f[r], e[r], betas[k], indptr, nbr, w, state, best_e, best_s)
        if num_icm > 0 and (sweep + 1) % icm_every == 0:
            for k in range(nt - num_icm, nt):
                a = slot[0, k]
                b = slot[1, k]
                count = 0
                for i in range(n):
                    if s[a, i] != s[b, i]:
                        differ[count] = i
                        count += 1
                if count == 0:
                    continue
                start = differ[min(int(uniform(state) * count), count - 1)]
                stamp += 1
                dea, deb, size = icm_move(s[a], s[b], f[a], f[b], indptr, nbr, w, start, stack, mark, stamp)
                e[a] += dea
                e[b] += deb
                counters[0] += 1
                counters[1] += size
                _keep_if_best(a, s, e, best_e, best_s)
                _keep_if_best(b, s, e, best_e, best_s)
        for c in range(2):
            for k in range(nt - 1):
                a = slot[c, k]
                b = slot[c, k + 1]
                x = (betas[k] - betas[k + 1]) * (e[a] - e[b])
                if x >= 0.0 or uniform(state) < math.exp(x):
                    slot[c, k] = b
                    slot[c, k + 1] = a
                    swap_accepted[k] += 1
        if (sweep + 1) % _REFRESH_SWEEPS == 0:
            for r in range(m):
                e[r] = local_fields(s[r], f[r], h, indptr, nbr, w)
    return best_e[0]
