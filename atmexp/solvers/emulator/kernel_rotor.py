r"""The emulator's rotor dynamics (``dynamics="rotor"``), compiled: spin-vector Monte Carlo with
transverse-field-limited moves (SVMC-TF) and chain cluster moves.

Each qubit is a classical rotor at angle θ_i; in units of k_B·T the weight of a state is
e^{−E} with

.. math::  E = H_p \Big(\sum_i \tilde h_i \cos θ_i + \sum_{(i,j)} \tilde J_{ij} \cos θ_i \cos θ_j\Big)
              - H_d \sum_i |\sin θ_i|,
           \qquad H_p = \frac{B(s)}{2 k_B T},\; H_d = \frac{A(s)}{2 k_B T},

the device's Hamiltonian with σ^z → cos θ and σ^x → |sin θ| (Shin, Smith, Smolin and Vazirani
2014; the TF variant after Albash et al. 2015). A read's answer is the sign of cos θ_i. The angles
take the 256 values 2πk/256 (k an int32, ``cos``/``|sin|`` from tables), as in dwave-samplers'
``RotorModelAnnealingSampler``. Per sweep, with ρ = H_d/H_p = A/B:

- every qubit proposes k → k + d, d uniform on {−m, …, m}, m = ⌊128·ρ + ½⌋ (every k when
  ρ ≥ 1), taken with P = min(1, e^{−ΔE}); as A/B → 0 the window closes (m = 0 below ρ = 1/256) and
  the spins freeze where the device's tables say;
- every cluster (a chain) proposes, with probability ρ (1 where A ≥ B), the reflection
  θ_i → π − θ_i of all its members (k → 128 − k), which reverses each cos θ_i and keeps each
  |sin θ_i|, so ΔE = −2 H_p Σ_{i∈c} cos θ_i·outer_i (outer_i: the field on i from outside the
  cluster), taken with P = min(1, e^{−ΔE}). A chain turns over as one logical rotor at a rate
  that falls with the driver like its members' window, and so freezes with them; a reflection
  that had to stay inside the window itself would need every member near the equator, which an
  aligned chain never is after A = B, and it lost nearly every ground state of the study's
  embedded instances (docs/emulator.md).

Both proposals are symmetric and the chance of proposing a reflection does not depend on the
state, so every move keeps detailed balance for E at fixed s (checked against the exact
distribution in ``tests/test_emulator_rotor.py``). The order of
a sweep, the random streams, the couplings and the fields are those of the thermal kernel
(:mod:`atmexp.solvers.emulator.kernel_numba`, whose field passes are reused on the rows cos θ),
so the control errors, the programmings and the seeding are shared with it.
"""

from __future__ import annotations

import numpy as np

from atmexp._numba import fma32, interleaved, numba
from atmexp.solvers.emulator.kernel_numba import LOG2E, _next24, _outer_field, _qubit_field, _take, _xoshiro

STEPS = 256
HALF = STEPS // 2
_STEP = np.float32(np.pi / HALF)


@numba.njit(cache=True, nogil=True, inline="always")
def _sin_quarter(a):
    """sin(π a/128) for an integer a ∈ [0, 64] (float32): Taylor to x^11 on [0, π/2], error below
    10^-7, in Horner's form with fused multiply-adds (vectorises, where a table lookup would be a
    gather per lane)."""
    x = np.float32(a) * _STEP
    z = x * x
    p = fma32(np.float32(-2.5052108e-8), z, np.float32(2.7557319e-6))
    p = fma32(p, z, np.float32(-1.9841270e-4))
    p = fma32(p, z, np.float32(8.3333333e-3))
    p = fma32(p, z, np.float32(-1.6666667e-1))
    return fma32(p * z, x, x)


@numba.njit(cache=True, nogil=True, inline="always")
def angle(k):
    """(cos θ, |sin θ|) of angle step k ∈ [0, 255], θ = 2πk/256, by symmetry from a quarter turn."""
    a = k & np.int32(127)
    sn = _sin_quarter(min(a, np.int32(HALF) - a))
    b = (k + np.int32(64)) & np.int32(255)
    a = b & np.int32(127)
    c = _sin_quarter(min(a, np.int32(HALF) - a))
    return (c if b < np.int32(HALF) else -c), sn


@numba.njit(cache=True)
def _tables():
    c = np.empty(STEPS, np.float32)
    s = np.empty(STEPS, np.float32)
    for k in range(STEPS):
        c[k], s[k] = angle(np.int32(k))
    return c, s


#: cos θ and |sin θ| of the 256 angles, as the kernel computes them
COS, SIN = _tables()
_k = np.arange(STEPS)
#: the ±1 answer of angle k: the sign of cos θ; k = 64 (+1) and k = 192 (−1) split the ties evenly
SPIN = np.where((_k < STEPS // 4) | (_k > 3 * STEPS // 4) | (_k == STEPS // 4), 1, -1).astype(np.int8)


@numba.njit(cache=True, nogil=True)
def start_angles(K, S, lo, hi, random, s0, s1, s2, s3):
    """Angles ``K`` of lanes lo … hi − 1 from their spins ``S[:n]`` (+1 → θ = 0, −1 → θ = π) or,
    with ``random``, uniform from each lane's generator (after its spins and fields); ``S`` becomes
    cos θ."""
    n = K.shape[0]
    L, U = np.uint64(lo), np.uint64(hi)
    for i in range(n):
        for r in range(L, U):
            if random:
                k = np.int32(_next24(s0, s1, s2, s3, r) & 255)
            else:
                k = np.int32(0) if S[i, r] > 0 else np.int32(HALF)
            K[i, r] = k
            S[i, r] = angle(k)[0]


@numba.njit(cache=True, nogil=True, inline="always")
def _rotate(S, K, i, g, bp, bd, span, top, m, s0, s1, s2, s3):
    """Per read r: propose k → k + d for qubit i (field g[r]) and take it with P = 2^min(0, x),
    x = bd·Δ|sin θ| − bp·g·Δcos θ (bp = H_p·log2 e, bd = H_d·log2 e). The loop is inside the
    helper, as in the thermal kernel's: an inlined helper per lane given the arrays would count
    their references in the loop, which stops it vectorising."""
    for r in range(g.shape[0]):
        u, s0[r], s1[r], s2[r], s3[r] = _xoshiro(s0[r], s1[r], s2[r], s3[r])
        k = K[i, r]
        d = min(np.int32(np.float32(u) * span), top)
        kn = (k + d - m) & np.int32(255)
        cn, sn = angle(kn)
        _, so = angle(k)  # again rather than from a third state array, which stops the loop vectorising
        c = S[i, r]
        x = bd * (sn - so) - bp * g[r] * (cn - c)
        take, s0[r], s1[r], s2[r], s3[r] = _take(x, s0[r], s1[r], s2[r], s3[r])
        K[i, r] = kn if take else k
        S[i, r] = cn if take else c


@numba.njit(cache=True, nogil=True)
def anneal_rotor(
    S,
    K,
    H,
    J,
    seg,
    ptr,
    nbr,
    eid,
    deg,
    cptr,
    members,
    iptr,
    inbr,
    ieid,
    free,
    hp,
    hd,
    s0,
    s1,
    s2,
    s3,
    scratch,
):
    """Anneal the angles ``K`` (n × R, int32 steps) and their cosines ``S`` ((n + 1) × R, row n
    zeros) in place through the sweeps' fields ``hp``, ``hd`` (module docstring). The other arguments are those of
    :func:`atmexp.solvers.emulator.kernel_numba.anneal_shared`; ``scratch`` (3 × R): the field,
    the cluster gain and a member's outer field."""
    R = S.shape[1]
    field, gain, outer = scratch[0], scratch[1], scratch[2]
    for t in range(hp.shape[0]):
        bp = np.float32(hp[t] * LOG2E)
        bd = np.float32(hd[t] * LOG2E)
        c2 = np.float32(2.0 * hp[t] * LOG2E)
        if hd[t] >= hp[t]:
            m, top, span, lim = np.int32(0), np.int32(STEPS - 1), np.float32(STEPS * 2.0**-24), np.float32(2.0**24)
        else:
            m = np.int32(np.floor(HALF * hd[t] / hp[t] + 0.5))
            top, span = np.int32(2 * m), np.float32((2 * m + 1) * 2.0**-24)
            lim = np.float32(hd[t] / hp[t] * 2.0**24)
        for q in range(cptr.shape[0] - 1):
            for r in range(R):
                gain[r] = 0.0
            for mm in range(cptr[q], cptr[q + 1]):
                i = members[mm]
                _qubit_field(S, H, J, seg, i, ptr, nbr, eid, deg, field)
                _outer_field(S, J, seg, field, iptr, inbr, ieid, mm, outer)
                _rotate(S, K, i, field, bp, bd, span, top, m, s0, s1, s2, s3)
                for r in range(R):  # a pass of its own: in the move's loop it stops it vectorising
                    gain[r] += S[i, r] * outer[r]
            for r in range(R):
                u, s0[r], s1[r], s2[r], s3[r] = _xoshiro(s0[r], s1[r], s2[r], s3[r])
                take, s0[r], s1[r], s2[r], s3[r] = _take(c2 * gain[r], s0[r], s1[r], s2[r], s3[r])
                gain[r] = np.float32(-1.0) if take and np.float32(u) < lim else np.float32(1.0)
            for mm in range(cptr[q], cptr[q + 1]):
                i = members[mm]
                for r in range(R):
                    if gain[r] < 0:
                        S[i, r] = -S[i, r]
                        K[i, r] = (np.int32(HALF) - K[i, r]) & np.int32(255)
        for f in range(free.shape[0]):
            i = free[f]
            _qubit_field(S, H, J, seg, i, ptr, nbr, eid, deg, field)
            _rotate(S, K, i, field, bp, bd, span, top, m, s0, s1, s2, s3)


anneal_rotor = interleaved(anneal_rotor)


@numba.njit(cache=True, nogil=True)
def spins_of(K, spin_t, out, first, lo, reads):
    """``out[first + r] = spin_t[K[:, lo + r]]`` for r < reads: the answers of a batch's lanes."""
    n = K.shape[0]
    for r in range(reads):
        for i in range(n):
            out[first + r, i] = spin_t[K[i, lo + r]]
