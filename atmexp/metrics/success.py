r"""Success probability, R99 and T99 (docs/model.md §6).

p is the share of reads whose decoded logical energy equals the certified optimum E* (relative
tolerance 1e-9). Then

.. math::  R_{99} = \max\Big(1, \frac{\ln(1 - 0.99)}{\ln(1 - p)}\Big), \qquad T_{99} = R_{99}\, T_{anneal}

Conventions, recorded as tags on every run because MLflow stores cannot all hold infinities:

- p = 1: R99 = 1 (one read suffices; the max(1, ·) above makes the formula continuous there).
- p = 0: R99 is infinite. The stand-in is the R99 of p = 1/N for N reads, the resolution limit of
  the experiment: a finite *lower bound* on the true R99 ("at least this many"), flagged by the tag
  ``r99_censored=true``.

>>> round(r99(0.5, num_reads=100), 3)
6.644
>>> r99(1.0, num_reads=100)
1.0
>>> round(r99(0.0, num_reads=100), 1)  # p = 0 → stand-in p = 1/100
458.2
"""

from __future__ import annotations

import math

import numpy as np

TARGET = 0.99
ENERGY_RTOL = 1e-9
R99_CONVENTION = "p=1: R99=1; p=0: R99 of p=1/num_reads (a lower bound), tagged r99_censored"


def is_optimal(energies: np.ndarray, reference: float) -> np.ndarray:
    """Reads whose energy equals ``reference`` within the relative tolerance."""
    return np.isclose(energies, reference, rtol=ENERGY_RTOL, atol=ENERGY_RTOL * max(1.0, abs(reference)))


def success_probability(hits: np.ndarray, occurrences: np.ndarray, *, total_reads: int) -> float:
    """Σ occurrences of successful rows / total reads (reads dropped by discard count as failures)."""
    return float(np.sum(occurrences[hits])) / total_reads


def r99(p: float, *, num_reads: int) -> float:
    """R99 with the conventions above."""
    if p <= 0.0:
        p = 1.0 / num_reads
    if p >= 1.0:
        return 1.0
    return max(1.0, math.log(1.0 - TARGET) / math.log(1.0 - p))


def t99_us(p: float, *, num_reads: int, time_per_read_us: float) -> float:
    return r99(p, num_reads=num_reads) * time_per_read_us
