r"""The published annealing functions A(s), B(s) of D-Wave QPUs (``data/anneal_schedules/``).

A QPU anneals

.. math::  H(s) = -\frac{A(s)}{2} \sum_i σ^x_i + \frac{B(s)}{2}\Big(\sum_i h_i σ^z_i
           + \sum_{i<j} J_{ij} σ^z_i σ^z_j\Big),

with A/h, B/h in GHz tabulated by D-Wave on a grid of the anneal fraction s ∈ [0, 1]; between
grid points they are interpolated linearly. The sources are in ``data/anneal_schedules/README.md``;
their use by the QPU emulator is in docs/emulator.md.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache

import numpy as np

from atmexp.paths import project_root

#: Where the tables are, relative to the project root.
SCHEDULE_DIR = "data/anneal_schedules"

#: Name → its table (file stem under :data:`SCHEDULE_DIR`).
DEVICES: dict[str, str] = {
    "DW_2000Q_6": "DW_2000Q_6_standard",
    "Advantage_system4.1": "Advantage_system4_standard",
    "Advantage_system4.1_fast": "Advantage_system4_fast",
    "Advantage2_system1": "Advantage2_system1_standard",
}

#: k_B / h in GHz per kelvin: k_B·T/h = 20.837 GHz · T/K.
BOLTZMANN_GHZ_PER_K = 20.836619


@dataclass(frozen=True, eq=False)
class AnnealingFunctions:
    """A(s), B(s) of one device in GHz (energy/h) on the grid ``s`` (increasing, from 0 to 1)."""

    name: str
    s: np.ndarray
    a: np.ndarray
    b: np.ndarray

    def A(self, s) -> np.ndarray:  # noqa: N802 - the published symbol
        """The driver energy A(s)/h, GHz (linear between the grid points)."""
        return np.interp(s, self.s, self.a)

    def B(self, s) -> np.ndarray:  # noqa: N802 - the published symbol
        """The problem energy B(s)/h, GHz (linear between the grid points)."""
        return np.interp(s, self.s, self.b)

    def s_where_ratio(self, ratio: float) -> float:
        """The first grid s with A(s)/B(s) ≤ ``ratio`` (A/B falls monotonically on every table).

        >>> round(annealing_functions("DW_2000Q_6").s_where_ratio(1.0), 2)
        0.41
        """
        below = np.flatnonzero(self.a / self.b <= ratio)
        return float(self.s[below[0]]) if below.size else 1.0


def kelvin_to_ghz(temperature_k: float) -> float:
    """k_B·T/h in GHz. 12 mK → 0.25 GHz.

    >>> round(kelvin_to_ghz(0.012), 3)
    0.25
    """
    return BOLTZMANN_GHZ_PER_K * temperature_k


@cache
def annealing_functions(name: str) -> AnnealingFunctions:
    """The published A(s), B(s) of device ``name`` (a key of :data:`DEVICES`); ``ValueError``
    names the known ones for any other."""
    if name not in DEVICES:
        raise ValueError(f"no annealing functions for {name!r}; known: {', '.join(DEVICES)}")
    path = project_root() / SCHEDULE_DIR / f"{DEVICES[name]}.csv"
    with path.open(newline="") as f:
        rows = [[float(x) for x in row[:3]] for row in list(csv.reader(f))[1:] if row]
    s, a, b = (np.array(col) for col in zip(*rows))
    if s[0] != 0.0 or s[-1] != 1.0 or np.any(np.diff(s) <= 0):
        raise ValueError(f"{path}: s must rise from 0 to 1")
    for arr in (s, a, b):
        arr.setflags(write=False)
    return AnnealingFunctions(name, s, a, b)
