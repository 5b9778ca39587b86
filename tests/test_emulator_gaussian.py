"""The emulator's vectorised Box–Muller (:mod:`atmexp.solvers.emulator.gaussian`) gives the C library's
float32 fields bit for bit: the polynomials' error bound checked on every input the generator can
draw, the rounding test on hard cases, and a batch's start against the plain C-library loop."""

from __future__ import annotations

import numpy as np
import pytest

from atmexp._numba import numba
from atmexp.solvers.emulator import kernel_numba as kern
from atmexp.solvers.emulator.gaussian import field_pair, field_pair_libm, log_poly, sincos_poly

# the bound gaussian's rounding test relies on (its error term has 2^-40, 16× more)
BOUND = 2.0**-44


@numba.njit
def _every_log(k):
    got, libm = np.empty(k.shape[0]), np.empty(k.shape[0])
    for t in range(k.shape[0]):
        u1 = (np.float64(k[t]) + 1.0) * 2.0**-24
        got[t], libm[t] = log_poly(u1), np.log(u1)
    return got, libm


@numba.njit
def _every_sincos(k):
    got, libm = np.empty((2, k.shape[0])), np.empty((2, k.shape[0]))
    for t in range(k.shape[0]):
        x = 2.0 * np.pi * (np.float64(k[t]) * 2.0**-24)
        got[0, t], got[1, t] = sincos_poly(x)
        libm[0, t], libm[1, t] = np.sin(x), np.cos(x)
    return got, libm


def _relative_error(got, libm):
    zero = libm == 0
    assert np.array_equal(got[zero], libm[zero])  # log 1 = 0 and sin 0 = 0 exactly
    return float(np.max(np.abs(got[~zero] - libm[~zero]) / np.abs(libm[~zero])))


def test_log_within_the_bound_on_every_u1():
    got, libm = _every_log(np.arange(2**24, dtype=np.int64))
    assert _relative_error(got, libm) <= BOUND


def test_sin_and_cos_within_the_bound_on_every_u2():
    got, libm = _every_sincos(np.arange(2**24, dtype=np.int64))
    assert _relative_error(got[0], libm[0]) <= BOUND
    assert _relative_error(got[1], libm[1]) <= BOUND


@numba.njit
def _pairs(ha, hb, u1, u2, sigma):
    out = np.empty((4, ha.shape[0]), np.float32)
    unsure = np.empty(ha.shape[0], np.bool_)
    for t in range(ha.shape[0]):
        out[0, t], out[1, t], unsure[t] = field_pair(ha[t], hb[t], u1[t], u2[t], sigma)
        out[2, t], out[3, t] = field_pair_libm(ha[t], hb[t], u1[t], u2[t], sigma)
    return out, unsure


@pytest.mark.parametrize("case", ["typical", "cancelling", "midpoint", "zero_field", "noiseless"])
def test_a_pair_is_the_c_librarys_unless_marked_unsure(case):
    rng = np.random.default_rng(7)
    m = 200_000
    u1 = (rng.integers(0, 2**24, m) + 1.0) * 2.0**-24
    u2 = rng.integers(0, 2**24, m) * 2.0**-24
    sigma = 0.0 if case == "noiseless" else 0.05
    ha = rng.normal(size=m).astype(np.float32).astype(float)
    hb = rng.normal(size=m).astype(np.float32).astype(float)
    if case == "cancelling":  # h within 0.1 % of −ρ·cos θ: the sum loses some 10 bits
        rho = sigma * np.sqrt(-2.0 * np.log(u1)) * (1 + 1e-3 * rng.uniform(-1, 1, m))
        ha = (-rho * np.cos(2 * np.pi * u2)).astype(np.float32).astype(float)
        hb = (-rho * np.sin(2 * np.pi * u2)).astype(np.float32).astype(float)
    if case == "midpoint":  # h + ρ·cos θ on a float32 rounding boundary, give or take a few ulps
        rho = sigma * np.sqrt(-2.0 * np.log(u1))
        f = rng.normal(size=m).astype(np.float32)
        mid = f.astype(float) + 0.5 * (np.nextafter(f, np.float32(np.inf)).astype(float) - f)
        ha = mid - rho * np.cos(2 * np.pi * u2)
        hb = mid - rho * np.sin(2 * np.pi * u2)
    if case == "zero_field":
        ha[:] = hb[:] = 0.0
    out, unsure = _pairs(ha, hb, u1, u2, sigma)
    sure = ~unsure
    assert np.array_equal(out[0, sure].view(np.int32), out[2, sure].view(np.int32))
    assert np.array_equal(out[1, sure].view(np.int32), out[3, sure].view(np.int32))
    # where marked unsure, start_batch recomputes by the C library: rare, but for cancelling sums
    # (some 17 % here, whose last 10 bits the error bound cannot vouch for)
    if case == "midpoint":
        assert unsure.all()
    else:
        assert unsure.mean() < (0.5 if case == "cancelling" else 1e-3), unsure.mean()


@numba.njit
def _start_with_libm(key, first_read, S, H, h, sigma_h, s0, s1, s2, s3):
    """A batch's start as written before the polynomials: C-library Box–Muller per lane."""
    n, R = h.shape[0], S.shape[1]
    for r in range(R):
        x = np.uint64(key + np.uint64(first_read + r) * kern._GOLDEN)
        x, a = kern._splitmix64(x)
        x, b = kern._splitmix64(x)
        s0[r], s1[r] = np.uint32(a & np.uint64(0xFFFFFFFF)), np.uint32(a >> np.uint64(32))
        s2[r], s3[r] = np.uint32(b & np.uint64(0xFFFFFFFF)), np.uint32(b >> np.uint64(32)) | np.uint32(1)
    for i in range(n):
        for r in range(R):
            S[i, r] = np.float32(1.0) if kern._next24(s0, s1, s2, s3, r) & 1 else np.float32(-1.0)
    S[n, :] = 0.0
    for i in range(0, n, 2):
        for r in range(R):
            u1 = (np.float64(kern._next24(s0, s1, s2, s3, r)) + 1.0) * 2.0**-24
            u2 = np.float64(kern._next24(s0, s1, s2, s3, r)) * 2.0**-24
            rad = sigma_h * np.sqrt(-2.0 * np.log(u1))
            H[i, r] = np.float32(h[i] + rad * np.cos(2.0 * np.pi * u2))
            if i + 1 < n:
                H[i + 1, r] = np.float32(h[i + 1] + rad * np.sin(2.0 * np.pi * u2))


@pytest.mark.parametrize("n", [1, 2, 57, 300])
def test_batch_start_is_the_c_library_loops_bit_for_bit(n):
    rng = np.random.default_rng(n)
    h = rng.normal(size=n).astype(np.float32)
    h[::3] = 0.0
    R, lo, hi = 40, 8, 37  # a lane range inside wider arrays, as the caller passes
    want = [np.zeros((n + 1, hi - lo), np.float32), np.zeros((n, hi - lo), np.float32)]
    want_gen = [np.zeros(hi - lo, np.uint32) for _ in range(4)]
    got = [np.full((n + 1, R), 9, np.float32), np.full((n, R), 9, np.float32)]
    got_gen = [np.zeros(R, np.uint32) for _ in range(4)]
    for first in (0, 12_345):
        _start_with_libm(np.uint64(99), first, *want, h, 0.3, *want_gen)
        kern.start_batch(np.uint64(99), first, *got, lo, hi, h, 0.3, False, *got_gen)
        assert np.array_equal(got[0][:, lo:hi], want[0])
        assert np.array_equal(got[1][:, lo:hi].view(np.int32), want[1].view(np.int32))
        assert all(np.array_equal(g[lo:hi], w) for g, w in zip(got_gen, want_gen))
        assert (got[1][:, :lo] == 9).all() and (got[1][:, hi:] == 9).all()  # other lanes untouched
