r"""Raw conflict detection: every pair of trajectory points of different flights that are close
in space, in altitude and in time.

Two points (i, s) and (j, t) of flights i ≠ j form a *raw conflict* for a maximum delay d_max when
all three strict inequalities hold (docs/model.md §2):

.. math::

    \mathrm{gc}(x_{i,s}, x_{j,t}) < Δ_x, \qquad |h_{i,s} - h_{j,t}| < 1000\,\mathrm{ft},
    \qquad |s - t| < d_{max} + Δ_t

with the great-circle distance gc computed by the haversine formula
(:func:`~atmexp.data.geodesy.great_circle_km`, Earth radius 6371.21 km, Δ_x = 30 NM = 55.56 km,
Δ_t = 3 min). Rows are reported once per unordered point pair, as (i, j, s, t) with i < j and s
flight i's minute, sorted by (i, j, s, t).

Since the time window W = d_max + Δ_t is strict, the raw conflicts for a smaller d_max are exactly
the rows with |s − t| < d + Δ_t of those for a larger one (:meth:`RawConflicts.restrict`): detect
once at the largest d_max and derive the rest.

How it misses nothing: the search is exact, not a coarse grid. Points are binned by altitude
(bins of 1000 ft) and time (slabs of W minutes), so a conflicting pair lies in the same or in
adjacent bins of both; within each such pair of cells a KD-tree over 3-D unit vectors returns
every pair whose chord is below the chord of Δ_x (inflated by a relative 1e-6, far above the
rounding error of either formula). The final decision on distance is then the haversine value
itself, so the result depends on one formula only and equals a brute-force check that uses it.

>>> import numpy as np
>>> from atmexp.data.trajectories import Trajectories
>>> traj = Trajectories(flight=np.array([0, 1]), minute=np.array([10, 70]),
...                     latitude=np.array([50.0, 50.1]), longitude=np.array([-30.0, -30.0]),
...                     altitude=np.array([35000.0, 35000.0]), names=("A", "B"))
>>> raw = detect_raw_conflicts(traj, max_delay=60)
>>> raw.num_rows, raw.restrict(57).num_rows
(1, 0)

Time: about linear in the number of points plus the number of raw conflicts; the 984-flight
synthetic day (≈ 450k points, ≈ 5M raw conflicts at d_max = 60) takes a few seconds on 2 cores.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from atmexp.data.geodesy import great_circle_km, to_unit
from atmexp.data.trajectories import Trajectories
from atmexp.standards import DELTA_ALT_FT, DELTA_T_MIN, DELTA_X_KM, EARTH_RADIUS_KM

# Relative inflation of the chord radius of the KD-tree prefilter: the chord and the haversine
# value each carry a relative rounding error near 1e-15, so 1e-6 can never drop a true pair.
_CHORD_SLACK = 1e-6


@dataclass(frozen=True, eq=False)
class RawConflicts:
    """Raw conflict rows (i, j, s, t), i < j, sorted by (i, j, s, t), for ``max_delay``.

    ``delta_t`` is the temporal separation that was used: rows satisfy |s − t| < max_delay + delta_t.
    """

    i: np.ndarray
    j: np.ndarray
    s: np.ndarray
    t: np.ndarray
    max_delay: int
    delta_t: int = DELTA_T_MIN

    def __post_init__(self) -> None:
        n = len(self.i)
        for name in ("j", "s", "t"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"column {name} has {len(getattr(self, name))} rows, i has {n}")
        for arr in (self.i, self.j, self.s, self.t):
            arr.setflags(write=False)

    @property
    def num_rows(self) -> int:
        return len(self.i)

    def __len__(self) -> int:
        return len(self.i)

    def restrict(self, max_delay: int) -> RawConflicts:
        """The raw conflicts for a smaller ``max_delay``: the rows with |s − t| < max_delay + Δ_t.

        Exact (not an approximation) because every condition is strict; order is kept.
        """
        if max_delay > self.max_delay:
            raise ValueError(
                f"cannot restrict raw conflicts detected at d_max={self.max_delay} to a larger "
                f"d_max={max_delay}; detect at the largest d_max"
            )
        if max_delay == self.max_delay:
            return self
        keep = np.abs(self.s - self.t) < max_delay + self.delta_t
        return RawConflicts(
            i=self.i[keep],
            j=self.j[keep],
            s=self.s[keep],
            t=self.t[keep],
            max_delay=max_delay,
            delta_t=self.delta_t,
        )

    def as_set(self) -> set[tuple[int, int, int, int]]:
        """The rows as a Python set of (i, j, s, t); for tests and small days only."""
        return set(zip(self.i.tolist(), self.j.tolist(), self.s.tolist(), self.t.tolist()))


class _RowPacking:
    """Packs a row (i, j, s, t) into one int64 whose order is the (i, j, s, t) order.

    Sorting one int64 column (SIMD quicksort, keys are distinct) is an order of magnitude
    faster than a four-key lexsort; bit fields make packing and unpacking shifts and masks.
    """

    def __init__(self, num_flights: int, minute_min: int, minute_max: int) -> None:
        self.m0 = int(minute_min)
        self.fbits = max(1, int(num_flights - 1).bit_length())
        self.tbits = max(1, int(minute_max - minute_min).bit_length())
        self.fits = 2 * (self.fbits + self.tbits) <= 63

    def pack(self, i: np.ndarray, j: np.ndarray, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        key = i << self.fbits
        key |= j
        key <<= self.tbits
        key |= s - self.m0
        key <<= self.tbits
        key |= t - self.m0
        return key

    def unpack(self, key: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        tmask = (1 << self.tbits) - 1
        t = (key & tmask) + self.m0
        key = key >> self.tbits
        s = (key & tmask) + self.m0
        key >>= self.tbits
        j = key & ((1 << self.fbits) - 1)
        key >>= self.fbits
        return key, j, s, t


def detect_raw_conflicts(
    traj: Trajectories,
    *,
    max_delay: int,
    delta_x_km: float = DELTA_X_KM,
    delta_t: int = DELTA_T_MIN,
    delta_alt_ft: float = DELTA_ALT_FT,
    earth_radius_km: float = EARTH_RADIUS_KM,
    workers: int | None = None,
) -> RawConflicts:
    """All raw conflicts of ``traj`` for ``max_delay`` (docs/model.md §2), exact.

    ``workers`` threads run the per-cell KD-tree queries (default: the CPU count, at most 8); the
    result does not depend on it. Raises ``ValueError`` for a negative ``max_delay`` or
    non-positive thresholds.
    """
    if max_delay < 0:
        raise ValueError(f"max_delay must be >= 0, got {max_delay}")
    if delta_x_km <= 0 or delta_t <= 0 or delta_alt_ft <= 0 or earth_radius_km <= 0:
        raise ValueError("separation thresholds and the Earth radius must be positive")
    window = int(max_delay) + int(delta_t)
    n = traj.num_points
    empty = np.zeros(0, dtype=np.int64)
    if n == 0:
        return RawConflicts(empty, empty.copy(), empty.copy(), empty.copy(), int(max_delay), int(delta_t))

    flight = np.asarray(traj.flight, dtype=np.int64)
    minute = np.asarray(traj.minute, dtype=np.int64)
    lat = np.asarray(traj.latitude, dtype=np.float64)
    lon = np.asarray(traj.longitude, dtype=np.float64)
    alt = np.asarray(traj.altitude, dtype=np.float64)

    # A pair with |Δalt| < δ_alt and |Δt| < W lies in the same or adjacent bins of each.
    abin = np.floor(alt / delta_alt_ft).astype(np.int64)
    tbin = (minute - minute.min()) // window
    order = np.lexsort((tbin, abin))
    abin_o, tbin_o = abin[order], tbin[order]
    starts = np.flatnonzero(np.r_[True, (abin_o[1:] != abin_o[:-1]) | (tbin_o[1:] != tbin_o[:-1])])
    ends = np.r_[starts[1:], n]
    cell_index = {(int(abin_o[a]), int(tbin_o[a])): c for c, a in enumerate(starts)}
    alt_o = alt[order]
    cell_alt_min = np.minimum.reduceat(alt_o, starts)
    cell_alt_max = np.maximum.reduceat(alt_o, starts)

    # Work on cell-sorted copies: every job then reads two contiguous slices.
    flight, minute, lat, lon, alt = flight[order], minute[order], lat[order], lon[order], alt_o
    xyz = to_unit(lat, lon)
    angle = min(delta_x_km / earth_radius_km, np.pi)
    radius = 2.0 * np.sin(angle / 2.0) * (1.0 + _CHORD_SLACK)
    packing = _RowPacking(int(flight.max()) + 1, int(minute.min()), int(minute.max()))

    # Half stencil over (altitude bin, time slab): each unordered cell pair once.
    jobs: list[tuple[int, int]] = []
    for c, a in enumerate(starts):
        ab, tb = int(abin_o[a]), int(tbin_o[a])
        jobs.append((c, c))
        for dab, dtb in ((0, 1), (1, -1), (1, 0), (1, 1)):
            o = cell_index.get((ab + dab, tb + dtb))
            if o is None:
                continue
            if dab and cell_alt_min[o] - cell_alt_max[c] >= delta_alt_ft:
                continue  # e.g. flight levels exactly 1000 ft apart: never a conflict
            jobs.append((c, o))
    # Build every tree before the threads start, so they only read.
    trees = {
        c: cKDTree(xyz[starts[c] : ends[c]], balanced_tree=False, compact_nodes=False)
        for c in sorted({c for job in jobs for c in job})
    }

    def run(job: tuple[int, int]) -> tuple[np.ndarray, ...]:
        c, o = job
        if c == o:
            p = trees[c].query_pairs(radius, output_type="ndarray")
            u, v = p[:, 0], p[:, 1]
        else:
            m = trees[c].sparse_distance_matrix(trees[o], radius, output_type="ndarray")
            u, v = m["i"].astype(np.int64), m["j"].astype(np.int64)
        u = u + starts[c]
        v = v + starts[o]
        keep = (flight[u] != flight[v]) & (np.abs(minute[u] - minute[v]) < window)
        keep &= np.abs(alt[u] - alt[v]) < delta_alt_ft
        u, v = u[keep], v[keep]
        d = great_circle_km(lat[u], lon[u], lat[v], lon[v], earth_radius_km=earth_radius_km)
        keep = d < delta_x_km
        u, v = u[keep], v[keep]
        fu, fv = flight[u], flight[v]
        swap = fu > fv
        i = np.where(swap, fv, fu)
        j = np.where(swap, fu, fv)
        s = np.where(swap, minute[v], minute[u])
        t = np.where(swap, minute[u], minute[v])
        if packing.fits:
            return (packing.pack(i, j, s, t),)
        return i, j, s, t

    if workers is None:
        workers = min(os.cpu_count() or 1, 8)
    if workers > 1 and len(jobs) > 1:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            parts = list(pool.map(run, jobs))
    else:
        parts = [run(job) for job in jobs]

    if packing.fits:
        key = np.concatenate([p[0] for p in parts])
        key.sort()  # keys are distinct, so the unstable SIMD sort is deterministic
        i, j, s, t = packing.unpack(key)
    else:
        i, j, s, t = (np.concatenate([p[k] for p in parts]) for k in range(4))
        sort = np.lexsort((t, s, j, i))
        i, j, s, t = i[sort], j[sort], s[sort], t[sort]
    return RawConflicts(i=i, j=j, s=s, t=t, max_delay=int(max_delay), delta_t=int(delta_t))
