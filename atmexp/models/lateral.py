r"""Geometry of the ``global_lateral`` model: a departure delay plus a lateral sinusoidal path
shape θ_i per flight from a finite set (MODEL.md §8, after Rodionova et al. 2016, whose formula is
not in our sources; this shape is ours).

**Shape.** Flight i's cruise polyline P_i(u), with u ∈ [0, L_i] its along-track arc length
(L_i the great-circle length of the polyline), is displaced perpendicular to its local track,
along the Earth's surface, by the signed offset

.. math::  w_i(u) = θ_i \sin(π u / L_i), \qquad P'_i(u) = \cos(w_i/R)\, P_i(u) + \sin(w_i/R)\, r_i(u)

on the unit sphere, θ_i in NM (1 NM = 1.852 km), θ_i > 0 to the right of the direction of flight,
r_i(u) the unit vector to the right of the track, R = 6371.21 km. So the endpoints stay fixed and
the point at u moves by exactly |w_i(u)| of great-circle distance. θ = 0 is the original path.
The right vector is the bisector of the two adjacent segments' at each minute point and is
interpolated along each segment: a per-segment normal would tear the displaced path at every
vertex and add spurious length.

**Timing.** ``speed="profile"`` (default): the flight covers the displaced image of each original
minute segment k at that segment's own ground speed ℓ_k km/min, so it keeps the wind's speed
profile along the track. ``speed="constant"``: it flies the whole displaced path at
v_i = L_i / N_i (N_i its minutes of cruise). The two agree when the ground speed is constant.
The shaped trajectory is resampled at one point per minute from the flight's first minute,
n = 0, …, round(T'_i) (T'_i its new, fractional cruise time; a sample past T'_i is the
endpoint), altitude taken at the same along-track position. The extra
flight time is

.. math::  τ_i(θ) = T'_i(θ) - N_i \quad(\text{constant: } (L'_i(θ) - L_i) / v_i),

exactly 0 at θ = 0. Along a great circle at constant speed
:math:`L' = \int_0^L \sqrt{\cos^2(w/R) + w'^2}\,du`, so for small θ

.. math::  τ ≈ \frac{(π θ)^2}{4 L v}\Big(1 - \frac{L^2}{π^2 R^2}\Big)

(the last factor, 0.91 for a 6000 km path, is the sphere: a path held off a great circle is
shorter). On a curved track (geodesic curvature κ) L' ≈ L − ∫κ w du + …, first order in θ: τ is
then not symmetric in θ, and is negative for a shape towards the inside of a turn whose gain
exceeds the ½∫w'² du the bulge costs. τ is reported as computed, sign included (it is what the
resampled trajectory flies). A wind-optimal path is stationary for flight time under the real
wind, so the odd part of τ is an artefact of holding the ground speed; :func:`even_extra_minutes`
gives the even part (τ(θ) + τ(−θ))/2, ≥ 0 up to the small sphere term, as a cost candidate.

**Conflicts.** :func:`pair_conflicts` and :func:`global_conflict_table` run the same
:func:`~atmexp.conflicts.detect.detect_raw_conflicts` and
:func:`~atmexp.conflicts.cluster.cluster_conflicts` on the shaped trajectories; a conflict k of
the pair (i at θ_φ, j at θ_ψ) forbids the delay indices (α, β) with
Δ_d(α − β) ∈ B_k = [−Δ_t − Δ_max + 1, Δ_t − Δ_min − 1]. :func:`check_conflict_free` re-checks a
solution independently, at the level of trajectory points.

>>> import numpy as np
>>> from atmexp.data.trajectories import Trajectories
>>> n = np.arange(101)
>>> traj = Trajectories(flight=np.zeros(101, dtype=np.int64), minute=n, latitude=np.zeros(101),
...                     longitude=n * 0.15, altitude=np.full(101, 35000.0), names=("A",))
>>> extra_minutes(traj, 0, 0.0), round(extra_minutes(traj, 0, 60.0), 3)
(0.0, 1.079)
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Iterable, Literal

import numpy as np

from atmexp.conflicts.cluster import cluster_conflicts
from atmexp.conflicts.detect import detect_raw_conflicts
from atmexp.data.trajectories import Trajectories
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN, EARTH_RADIUS_KM, NM_KM

log = logging.getLogger(__name__)

Speed = Literal["profile", "constant"]
SPEEDS = ("profile", "constant")

# Sub-points per minute segment of the dense polyline that carries the shape: the displaced path
# is smooth at this scale (segments ≈ 15 km, shape wavelength ≈ 2 L), so τ converges long before.
DEFAULT_SUBSTEPS = 8

_PROGRESS_S = 30.0


@dataclass(frozen=True, eq=False)
class ShapedFlight:
    """One flight flown with shape ``theta_nm``: one point per minute (``minute`` absolute, from
    the flight's first minute), ``extra_minutes`` = τ (may be fractional, negative on a curved
    track's inside)."""

    flight: int
    theta_nm: float
    minute: np.ndarray
    latitude: np.ndarray
    longitude: np.ndarray
    altitude: np.ndarray
    extra_minutes: float

    def __post_init__(self) -> None:
        for arr in (self.minute, self.latitude, self.longitude, self.altitude):
            arr.setflags(write=False)


def _flight_rows(traj: Trajectories, flight: int) -> slice:
    if not 0 <= flight < traj.num_flights:
        raise ValueError(f"flight {flight} is not in 0..{traj.num_flights - 1}")
    f = np.asarray(traj.flight)
    a, b = np.searchsorted(f, flight, "left"), np.searchsorted(f, flight, "right")
    if a == b:
        raise ValueError(f"flight {flight} has no trajectory points")
    return slice(int(a), int(b))


def _unit(lat_deg: np.ndarray, lon_deg: np.ndarray) -> np.ndarray:
    phi, lam = np.radians(lat_deg), np.radians(lon_deg)
    return np.column_stack((np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)))


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _arc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between unit vectors, rows of a and b; atan2 keeps full precision for short arcs."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ij,ij->i", a, b))


def _lerp(a: np.ndarray, b: np.ndarray, f: np.ndarray) -> np.ndarray:
    return _normalize(a + (b - a) * f[:, None])


def _right_vectors(p: np.ndarray) -> np.ndarray:
    """Unit right-of-track vector at each vertex: the bisector of the adjacent segments'."""
    cross = np.cross(p[:-1], p[1:])
    norm = np.linalg.norm(cross, axis=1)
    ok = norm > 1e-15
    if not ok.any():
        raise ValueError("flight does not move: its track direction is undefined")
    # A segment that does not move (repeated position) borrows the nearest moving one's track.
    idx = np.where(ok, np.arange(len(ok)), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.flatnonzero(ok)[0])
    idx[idx < 0] = first
    seg = -cross[idx] / norm[idx, None]  # right of a → b is −(a × b)/|a × b|
    r = np.empty_like(p)
    r[0], r[-1] = seg[0], seg[-1]
    r[1:-1] = seg[:-1] + seg[1:]
    r -= np.einsum("ij,ij->i", r, p)[:, None] * p
    return _normalize(r)


def _shape(
    traj: Trajectories, flight: int, theta_nm: float, *, speed: Speed, substeps: int
) -> ShapedFlight:
    if speed not in SPEEDS:
        raise ValueError(f"unknown speed model {speed!r}; expected one of {SPEEDS}")
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    rows = _flight_rows(traj, flight)
    minute = np.asarray(traj.minute)[rows]
    lat = np.asarray(traj.latitude)[rows]
    lon = np.asarray(traj.longitude)[rows]
    alt = np.asarray(traj.altitude)[rows]
    theta_nm = float(theta_nm)
    if theta_nm == 0.0 or len(minute) < 2:
        # Bitwise the original, so θ = 0 reproduces the original conflicts exactly.
        return ShapedFlight(flight, theta_nm, minute.copy(), lat.copy(), lon.copy(), alt.copy(), 0.0)
    if not np.all(np.diff(minute) == 1):
        raise ValueError(f"flight {flight}: minutes must be consecutive (one point per minute)")
    if not math.isfinite(theta_nm):
        raise ValueError(f"theta_nm must be finite, got {theta_nm}")
    n_seg = len(minute) - 1
    s = int(substeps)

    p = _unit(lat, lon)
    r = _right_vectors(p)
    frac = np.tile(np.arange(s) / s, n_seg)
    k = np.repeat(np.arange(n_seg), s)
    dense = np.vstack((_lerp(p[k], p[k + 1], frac), p[-1:]))
    right = r[k] * (1.0 - frac)[:, None] + r[k + 1] * frac[:, None]
    right = np.vstack((right, r[-1:]))
    right -= np.einsum("ij,ij->i", right, dense)[:, None] * dense
    right = _normalize(right)

    piece0 = _arc(dense[:-1], dense[1:]) * EARTH_RADIUS_KM
    u = np.r_[0.0, np.cumsum(piece0)]
    length = u[-1]
    # min(u, L − u) makes both endpoints exactly fixed (sin(π) is not 0 in floating point).
    w = theta_nm * NM_KM * np.sin(np.pi * np.minimum(u, length - u) / length)
    delta = w / EARTH_RADIUS_KM
    moved = np.cos(delta)[:, None] * dense + np.sin(delta)[:, None] * right
    moved[0], moved[-1] = dense[0], dense[-1]
    piece = _arc(moved[:-1], moved[1:]) * EARTH_RADIUS_KM

    if speed == "constant":
        seg_speed = np.full(len(piece), length / n_seg)
    else:
        seg_speed = np.add.reduceat(piece0, np.arange(0, len(piece0), s))[k]
    # A stationary minute keeps its minute (no distance, no speed to divide by).
    dt = np.where(seg_speed > 0, piece / np.where(seg_speed > 0, seg_speed, 1.0), 1.0 / s)
    extra = float(np.sum(np.where(seg_speed > 0, (piece - piece0) / np.where(seg_speed > 0, seg_speed, 1.0), 0.0)))
    t = np.r_[0.0, np.cumsum(dt)]
    total = t[-1]

    # The last sample is the minute nearest the arrival (clamped to the endpoint), so a tiny θ
    # changes the trajectory by a tiny amount instead of dropping or adding a point.
    n = np.arange(int(math.floor(total + 0.5)) + 1, dtype=np.float64)
    a = np.clip(np.searchsorted(t, n, "right") - 1, 0, len(t) - 2)
    span = t[a + 1] - t[a]
    f = np.clip(np.where(span > 0, (n - t[a]) / np.where(span > 0, span, 1.0), 0.0), 0.0, 1.0)
    pos = _lerp(moved[a], moved[a + 1], f)
    u_at = u[a] + f * (u[a + 1] - u[a])
    alt_out = np.interp(u_at, u[::s], alt)
    lat_out = np.degrees(np.arctan2(pos[:, 2], np.hypot(pos[:, 0], pos[:, 1])))
    lon_out = np.degrees(np.arctan2(pos[:, 1], pos[:, 0]))
    minute_out = minute[0] + n.astype(np.int64)
    return ShapedFlight(flight, theta_nm, minute_out, lat_out, lon_out, alt_out, extra)


def shape_trajectory(
    traj: Trajectories,
    flight: int,
    theta_nm: float,
    *,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> ShapedFlight:
    """Flight ``flight`` of ``traj`` flown with lateral shape ``theta_nm`` (module docstring).

    θ = 0 returns the original points bitwise. Raises ``ValueError`` for an unknown flight, a
    flight whose minutes are not consecutive, or an unknown ``speed``.
    """
    return _shape(traj, flight, theta_nm, speed=speed, substeps=substeps)


def extra_minutes(
    traj: Trajectories,
    flight: int,
    theta_nm: float,
    *,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> float:
    """τ_i(θ): the extra cruise minutes of the shaped path (0.0 exactly at θ = 0)."""
    return _shape(traj, flight, theta_nm, speed=speed, substeps=substeps).extra_minutes


def even_extra_minutes(
    traj: Trajectories,
    flight: int,
    theta_nm: float,
    *,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> float:
    """(τ(θ) + τ(−θ)) / 2: τ without its first-order (track-curvature) part; see the module."""
    kw = dict(speed=speed, substeps=substeps)
    return 0.5 * (extra_minutes(traj, flight, theta_nm, **kw) + extra_minutes(traj, flight, -theta_nm, **kw))


def _table(traj: Trajectories, parts: list[tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
           names: tuple[str, ...]) -> Trajectories:
    """A Trajectories from (flight, minute, lat, lon, alt) parts given in increasing flight order."""
    if not parts:
        z = np.zeros(0)
        return Trajectories(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), z, z.copy(), z.copy(), names)
    return Trajectories(
        flight=np.concatenate([np.full(len(m), f, dtype=np.asarray(traj.flight).dtype) for f, m, *_ in parts]),
        minute=np.concatenate([m for _, m, *_ in parts]).astype(np.asarray(traj.minute).dtype, copy=False),
        latitude=np.concatenate([x[2] for x in parts]),
        longitude=np.concatenate([x[3] for x in parts]),
        altitude=np.concatenate([x[4] for x in parts]),
        names=names,
    )


def shaped_trajectories(
    traj: Trajectories,
    shapes: dict[int, float],
    *,
    keep_others: bool = True,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> Trajectories:
    """``traj`` with each flight f in ``shapes`` flown at shape ``shapes[f]`` (NM).

    Flight numbering and ``names`` are kept, so conflicts refer to the same global indices. Other
    flights are kept untouched (``keep_others=True``) or dropped (their index then has no points).
    """
    wanted = set(shapes) | (set(range(traj.num_flights)) if keep_others else set())
    parts = []
    for f in sorted(wanted):
        if f in shapes:
            sf = _shape(traj, f, shapes[f], speed=speed, substeps=substeps)
            parts.append((f, sf.minute, sf.latitude, sf.longitude, sf.altitude))
        else:
            rows = _flight_rows(traj, f)
            parts.append((f, np.asarray(traj.minute)[rows], np.asarray(traj.latitude)[rows],
                          np.asarray(traj.longitude)[rows], np.asarray(traj.altitude)[rows]))
    return _table(traj, parts, traj.names)


def pair_conflicts(
    traj: Trajectories,
    i: int,
    j: int,
    theta_i: float,
    theta_j: float,
    *,
    max_delay: int,
    rule: str = "study",
    delta_t: int = DELTA_T_MIN,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> list[tuple[int, int]]:
    """(Δ_min, Δ_max) of each clustered conflict of flights i < j, i flying θ_i and j θ_j (NM),
    in :func:`cluster_conflicts` order; detected at ``max_delay`` on those two flights only."""
    if not i < j:
        raise ValueError(f"need i < j, got i={i}, j={j}")
    two = shaped_trajectories(traj, {i: theta_i, j: theta_j}, keep_others=False, speed=speed, substeps=substeps)
    c = cluster_conflicts(detect_raw_conflicts(two, max_delay=max_delay, delta_t=delta_t, workers=1), rule=rule)
    return list(zip(c.delta_min.tolist(), c.delta_max.tolist()))


@dataclass(frozen=True, eq=False)
class GlobalConflictTable:
    """B_ij of the global model for ``flights`` × ``thetas`` on ``grid``.

    ``forbidden[(i, j, φ, ψ)]``: the sorted (α, β) delay-index pairs (α of flight i, β of j, in
    0..N_d) that make some conflict of i at θ_φ and j at θ_ψ real; only non-empty entries.
    ``conflicts[(i, j, φ, ψ)]``: the (Δ_min, Δ_max) of those conflicts, for every (φ, ψ) with one.
    ``pairs``: the pairs i < j with at least one forbidden tuple (only their entries are kept).
    ``tau[(f, φ)]``: τ_f(θ_φ) in minutes (signed, what the shaped trajectory flies);
    ``tau_even[(f, φ)]``: its even part (:func:`even_extra_minutes`). Conflicts were detected and clustered at ``max_delay``.
    """

    flights: tuple[int, ...]
    thetas: tuple[float, ...]
    grid: DelayGrid
    max_delay: int
    delta_t: int
    rule: str
    speed: str
    pairs: tuple[tuple[int, int], ...]
    forbidden: dict[tuple[int, int, int, int], tuple[tuple[int, int], ...]]
    conflicts: dict[tuple[int, int, int, int], tuple[tuple[int, int], ...]]
    tau: dict[tuple[int, int], float]
    tau_even: dict[tuple[int, int], float]

    @property
    def num_forbidden(self) -> int:
        return sum(len(v) for v in self.forbidden.values())

    def is_forbidden(self, i: int, j: int, phi: int, psi: int, alpha: int, beta: int) -> bool:
        """True when delays (α, β) with shapes (φ, ψ) leave a conflict of the pair real (i < j)."""
        return (alpha, beta) in set(self.forbidden.get((i, j, phi, psi), ()))


def global_conflict_table(
    traj: Trajectories,
    flights: Iterable[int],
    thetas: Iterable[float],
    grid: DelayGrid,
    *,
    max_delay: int,
    delta_t: int = DELTA_T_MIN,
    pairs: Iterable[tuple[int, int]] | None = None,
    rule: str = "study",
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> GlobalConflictTable:
    """The forbidden (α, β) per pair (i < j) of ``flights`` (or of ``pairs``) and shapes (φ, ψ).

    Every (flight, shape) becomes a pseudo-flight of one table and one exact detection runs over
    all of them: since a raw conflict is a property of two points alone, the rows of two
    pseudo-flights are exactly those of :func:`pair_conflicts` for that pair and those shapes,
    and its KD-tree over (altitude, time) cells is the spatial-temporal prefilter, exact by
    construction. Rows between two shapes of one flight are discarded before clustering
    (clustering is per pair). Raises ``ValueError`` when ``max_delay`` < ``grid.max_delay``
    (conflicts the grid's delays can make real would be missed).
    """
    flights = tuple(sorted({int(f) for f in flights}))
    thetas = tuple(float(x) for x in thetas)
    if max_delay < grid.max_delay:
        raise ValueError(f"max_delay={max_delay} < grid.max_delay={grid.max_delay}: conflicts would be missed")
    if not thetas:
        raise ValueError("thetas is empty")
    wanted: set[tuple[int, int]] | None = None
    if pairs is not None:
        fset = set(flights)
        wanted = set()
        for a, b in pairs:
            a, b = int(a), int(b)
            if a == b or a not in fset or b not in fset:
                raise ValueError(f"pair ({a}, {b}) is not two distinct flights of `flights`")
            wanted.add((min(a, b), max(a, b)))
        used = tuple(sorted({f for p in wanted for f in p}))
    else:
        used = flights
    ntheta = len(thetas)
    started = last = time.monotonic()

    tau: dict[tuple[int, int], float] = {}
    tau_even: dict[tuple[int, int], float] = {}
    parts = []
    for rank, f in enumerate(flights):
        for phi, th in enumerate(thetas):
            sf = _shape(traj, f, th, speed=speed, substeps=substeps)
            tau[(f, phi)] = sf.extra_minutes
            if f in used:
                parts.append((used.index(f) * ntheta + phi, sf.minute, sf.latitude, sf.longitude, sf.altitude))
        for phi, th in enumerate(thetas):
            neg = thetas.index(-th) if -th in thetas else None
            back = tau[(f, neg)] if neg is not None else extra_minutes(traj, f, -th, speed=speed, substeps=substeps)
            tau_even[(f, phi)] = 0.5 * (tau[(f, phi)] + back)
        if time.monotonic() - last > _PROGRESS_S:
            last = time.monotonic()
            log.info("global_conflict_table: shaped %d/%d flights (%.0f s)", rank + 1, len(flights), last - started)
    pseudo = _table(traj, parts, tuple(f"{f}@{th}" for f in used for th in thetas))
    raw = detect_raw_conflicts(pseudo, max_delay=max_delay, delta_t=delta_t)
    # Pseudo-flight a = rank·K + φ, so a < b between different flights means flight i < j.
    fi, fj = raw.i // ntheta, raw.j // ntheta
    keep = fi != fj
    if wanted is not None:
        ua = np.asarray(used, dtype=np.int64)
        gi, gj = ua[fi], ua[fj]
        keep &= np.fromiter(((a, b) in wanted for a, b in zip(gi.tolist(), gj.tolist())), bool, len(gi))
    raw = type(raw)(i=raw.i[keep], j=raw.j[keep], s=raw.s[keep], t=raw.t[keep],
                    max_delay=raw.max_delay, delta_t=raw.delta_t)
    c = cluster_conflicts(raw, rule=rule)
    if time.monotonic() - started > _PROGRESS_S:
        log.info("global_conflict_table: %d raw rows, %d conflicts (%.0f s)", raw.num_rows, c.num_conflicts,
                 time.monotonic() - started)

    by_key: dict[tuple[int, int, int, int], list[tuple[int, int]]] = {}
    for a, b, lo, hi in zip(c.i.tolist(), c.j.tolist(), c.delta_min.tolist(), c.delta_max.tolist()):
        key = (used[a // ntheta], used[b // ntheta], a % ntheta, b % ntheta)
        by_key.setdefault(key, []).append((lo, hi))
    forbidden: dict[tuple[int, int, int, int], tuple[tuple[int, int], ...]] = {}
    for key, lims in by_key.items():
        cells: set[tuple[int, int]] = set()
        for lo, hi in lims:
            cells.update(grid.forbidden_pairs(-delta_t - hi + 1, delta_t - lo - 1))
        if cells:
            forbidden[key] = tuple(sorted(cells))
    kept = tuple(sorted({(k[0], k[1]) for k in forbidden}))
    keptset = set(kept)
    conflicts = {k: tuple(v) for k, v in sorted(by_key.items()) if (k[0], k[1]) in keptset}
    return GlobalConflictTable(
        flights=flights, thetas=thetas, grid=grid, max_delay=int(max_delay), delta_t=int(delta_t),
        rule=rule, speed=speed, pairs=kept, forbidden=dict(sorted(forbidden.items())),
        conflicts=conflicts, tau=tau, tau_even=tau_even,
    )


@dataclass(frozen=True)
class RealConflict:
    """A conflict that remains under the delays and shapes: flights i < j, and the span of
    minutes on the delayed clock (``s`` of flight i, ``t`` of j) of its point pairs."""

    i: int
    j: int
    s_min: int
    s_max: int
    t_min: int
    t_max: int
    rows: int


def check_conflict_free(
    traj: Trajectories,
    delays: dict[int, int],
    shapes: dict[int, float],
    flights: Iterable[int],
    *,
    delta_t: int = DELTA_T_MIN,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> list[RealConflict]:
    """The real conflicts among ``flights`` flown with ``shapes`` (NM) and ``delays`` (minutes);
    empty when conflict-free. A flight missing from either dict has 0.

    Independent of the (Δ_min, Δ_max) bookkeeping: every flight's minutes are shifted by its
    delay and detection runs at max_delay = 0, whose time test |s − t| < 0 + Δ_t is the
    separation itself (two points are in conflict when they are within Δ_x, 1000 ft and Δ_t).
    Point pairs are clustered by the study rule only to report them compactly.
    """
    flights = sorted({int(f) for f in flights})
    shaped = shaped_trajectories(traj, {f: float(shapes.get(f, 0.0)) for f in flights},
                                 keep_others=False, speed=speed, substeps=substeps)
    shift = np.zeros(traj.num_flights, dtype=np.int64)
    for f in flights:
        d = delays.get(f, 0)
        if int(d) != d:
            raise ValueError(f"delay of flight {f} must be an integer number of minutes, got {d}")
        shift[f] = int(d)
    moved = Trajectories(
        flight=np.asarray(shaped.flight), minute=np.asarray(shaped.minute) + shift[np.asarray(shaped.flight)],
        latitude=np.asarray(shaped.latitude), longitude=np.asarray(shaped.longitude),
        altitude=np.asarray(shaped.altitude), names=shaped.names,
    )
    c = cluster_conflicts(detect_raw_conflicts(moved, max_delay=0, delta_t=delta_t))
    return [
        RealConflict(*row)
        for row in zip(c.i.tolist(), c.j.tolist(), c.s_min.tolist(), c.s_max.tolist(),
                       c.t_min.tolist(), c.t_max.tolist(), c.rows.tolist())
    ]
