"""Elementwise sin, cos, arcsin, arccos, arctan2, exp and power that give the same bits on every
x86-64 CPU, for the synthetic day's generator.

numpy picks its float64 transcendental loops by CPU at run time: on an AVX-512 machine
``np.sin``, ``np.exp``, ``np.arctan2`` … run SIMD code (SVML) whose last bits differ from the
AVX2 and scalar loops. A day generated from them is a slightly different day on each kind of
machine (the shipped day regenerated on a Zen 3 gave 883,071 raw conflicts at d_max = 6, not
882,720). These are numba ufuncs that call the C library's functions one element at a time, and
glibc's choice among its own variants (FMA or not) is the same on every CPU since Haswell and
Zen. numba would vectorise them with Intel's SVML if ``icc_rt`` were installed, so
:mod:`atmexp._numba` switches that off (``NUMBA_DISABLE_INTEL_SVML``) before numba is
imported; where it was imported earlier with SVML on, the ufuncs fall back to Python's ``math``
module, which calls the same C functions.

>>> float(sin(0.5)) == __import__("math").sin(0.5), float(arctan2(1.0, -1.0))
(True, 2.356194490192345)
"""

from __future__ import annotations

import math

import numpy as np

from atmexp._numba import numba

_F1 = ["float64(float64)"]
_F2 = ["float64(float64, float64)"]

if numba.config.USING_SVML:
    sin, cos, arcsin, arccos, exp = (np.vectorize(f, otypes=[float]) for f in
                                     (math.sin, math.cos, math.asin, math.acos, math.exp))
    arctan2 = np.vectorize(math.atan2, otypes=[float])
    power = np.vectorize(math.pow, otypes=[float])
else:
    @numba.vectorize(_F1, cache=True)
    def sin(x):
        return math.sin(x)

    @numba.vectorize(_F1, cache=True)
    def cos(x):
        return math.cos(x)

    @numba.vectorize(_F1, cache=True)
    def arcsin(x):
        return math.asin(x)

    @numba.vectorize(_F1, cache=True)
    def arccos(x):
        return math.acos(x)

    @numba.vectorize(_F1, cache=True)
    def exp(x):
        return math.exp(x)

    @numba.vectorize(_F2, cache=True)
    def arctan2(y, x):
        return math.atan2(y, x)

    @numba.vectorize(_F2, cache=True)
    def power(x, y):
        return math.pow(x, y)

__all__ = ["arccos", "arcsin", "arctan2", "cos", "exp", "power", "sin"]
