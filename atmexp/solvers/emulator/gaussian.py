r"""The emulator's Box–Muller field errors, vectorised, with the C library's results bit for bit.

A read's field error pair is, in float64 and then rounded once to float32,

.. math::  (h_a + ρ \cos θ,\; h_b + ρ \sin θ), \qquad ρ = σ\sqrt{-2 \ln u_1}, \quad θ = 2π u_2,

with u_1, u_2 from the read's generator (:mod:`atmexp.solvers.emulator.kernel_numba`). The C
library's ``log``, ``cos`` and ``sin`` are calls that no loop vectorises, and they dominate a
batch's start (``docs/emulator.md``). Here they are Cephes' polynomials (Moshier, *Methods and Programs for Mathematical
Functions*, 1989: ``log``, and ``sin``/``cos`` after a three-part Cody–Waite reduction by π/4), which
vectorise; the result is then checked as in Ziv's rounding test:

- the polynomials differ from the C library by a relative error of at most 2^-44 on every input
  the generator can draw (u_1, u_2 take 2^24 values each; ``tests/test_emulator_gaussian.py`` checks
  all of them against this machine's C library: some 2^-49 for sin and cos, 2^-52 for log);
- so the float64 value v differs from the C library's by less than
  :math:`E = 2^{-40} ρ|\cos θ| + 2^{-50}|v|` (the polynomials' error, with room, plus the roundings);
- float32(v) is then the C library's float32 unless a rounding boundary of float32 (a midpoint
  between two floats) lies within E of v; for those few pairs (some 4 in 10^5) it is computed
  again with the C library's functions.

So the fields, and every sample, are what the C library's Box–Muller gives, from loops that
vectorise.
"""

from __future__ import annotations

import numpy as np

from atmexp._numba import numba

_SQRTH = 0.70710678118654752440
_FOPI = 1.27323954473516268615  # 4/π
# π/4 in three parts, the first two of 24 bits: y·DP1 and y·DP2 are exact for the octants y ≤ 8
_DP1 = 7.85398125648498535156e-1
_DP2 = 3.77489470793079817668e-8
_DP3 = 2.69515142907905952645e-15


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def log_poly(x):
    """ln x for a normal float64 x > 0: x = f·2^e with f ∈ [√½, √2), ln(1 + (f − 1)) by Cephes'
    rational approximation, e·ln 2 in two parts."""
    bits = np.float64(x).view(np.int64)
    e = np.int32(bits >> np.int64(52)) - np.int32(1022)
    f = np.int64((bits & np.int64(0x000FFFFFFFFFFFFF)) | np.int64(0x3FE0000000000000)).view(np.float64)
    if f < _SQRTH:
        e -= np.int32(1)
        f = f + f - 1.0
    else:
        f = f - 1.0
    z = f * f
    p = (
        (
            ((1.01875663804580931796e-4 * f + 4.97494994976747001425e-1) * f + 4.70579119878881725854e0) * f
            + 1.44989225341610930846e1
        )
        * f
        + 1.79368678507819816313e1
    ) * f + 7.70838733755885391666e0
    q = (
        (((f + 1.12873587189167450590e1) * f + 4.52279145837532221105e1) * f + 8.29875266912776603211e1) * f
        + 7.11544750618563894466e1
    ) * f + 2.31251620126765340583e1
    ed = np.float64(e)
    y = f * (z * p / q) - ed * 2.121944400546905827679e-4 - 0.5 * z
    return (f + y) + ed * 0.693359375


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def sincos_poly(x):
    """(sin x, cos x) for float64 x ∈ [0, 2π]: z = x − j·π/4 for the even octant j nearest x,
    Cephes' polynomials in z ∈ [−π/4, π/4], and the quadrant's swap and signs."""
    j = np.int32(x * _FOPI)
    j = (j + np.int32(1)) & np.int32(-2)
    y = np.float64(j)
    z = ((x - y * _DP1) - y * _DP2) - y * _DP3
    zz = z * z
    ps = (
        (
            ((1.58962301576546568060e-10 * zz - 2.50507477628578072866e-8) * zz + 2.75573136213857245213e-6) * zz
            - 1.98412698295895385996e-4
        )
        * zz
        + 8.33333333332211858878e-3
    ) * zz - 1.66666666666666307295e-1
    pc = (
        (
            ((-1.13585365213876817300e-11 * zz + 2.08757008419747316778e-9) * zz - 2.75573141792967388112e-7) * zz
            + 2.48015872888517045348e-5
        )
        * zz
        - 1.38888888888730564116e-3
    ) * zz + 4.16666666666665929218e-2
    s = z + z * zz * ps
    c = 1.0 - 0.5 * zz + zz * zz * pc
    q = (j >> np.int32(1)) & np.int32(3)
    odd = (q & np.int32(1)) != 0
    sn = c if odd else s
    cs = s if odd else c
    if q == 1 or q == 2:
        cs = -cs
    if q >= 2:
        sn = -sn
    return sn, cs


@numba.njit(cache=True, nogil=True, inline="always")
def _ambiguous(v, fv, magnitude):
    """Whether a float64 within 2^-40·magnitude + 2^-50·|v| of v might round to another float32
    than fv = float32(v): a midpoint between fv and a neighbour lies that close (or fv is 0)."""
    a = abs(v)
    bits = np.float32(abs(fv)).view(np.int32)
    f = np.float64(abs(fv))
    up = np.float64(np.int32(bits + np.int32(1)).view(np.float32))
    down = np.float64(np.int32(bits - np.int32(1)).view(np.float32))
    e = magnitude * 2.0**-40 + a * 2.0**-50
    return (a - 0.5 * (f + down) <= e) | (0.5 * (f + up) - a <= e) | (bits == 0)


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def field_pair(ha, hb, u1, u2, sigma):
    """(float32(ha + ρ cos θ), float32(hb + ρ sin θ), whether either may differ from
    :func:`field_pair_libm`'s) by the polynomials."""
    rho = sigma * np.sqrt(-2.0 * log_poly(u1))
    sn, cs = sincos_poly(2.0 * np.pi * u2)
    a = ha + rho * cs
    b = hb + rho * sn
    fa, fb = np.float32(a), np.float32(b)
    return fa, fb, _ambiguous(a, fa, rho * abs(cs)) | _ambiguous(b, fb, rho * abs(sn))


@numba.njit(cache=True, nogil=True, inline="always")
def field_pair_libm(ha, hb, u1, u2, sigma):
    """(float32(ha + ρ cos θ), float32(hb + ρ sin θ)) by the C library's log, cos and sin."""
    rho = sigma * np.sqrt(-2.0 * np.log(u1))
    return np.float32(ha + rho * np.cos(2.0 * np.pi * u2)), np.float32(hb + rho * np.sin(2.0 * np.pi * u2))
