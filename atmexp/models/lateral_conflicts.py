r"""Conflicts of the ``global_lateral`` model's shaped flights (shapes: :mod:`atmexp.models.lateral`).

:func:`pair_conflicts` and :func:`global_conflict_table` run the same
:func:`~atmexp.conflicts.detect.detect_raw_conflicts` and
:func:`~atmexp.conflicts.cluster.cluster_conflicts` on the shaped trajectories; a conflict k of
the pair (i at θ_φ, j at θ_ψ) forbids the delay indices (α, β) with
Δ_d(α − β) ∈ B_k = [−Δ_t − Δ_max + 1, Δ_t − Δ_min − 1]. :func:`check_conflict_free` re-checks a
solution independently, at the level of trajectory points.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from atmexp.conflicts.cluster import cluster_conflicts
from atmexp.conflicts.detect import detect_raw_conflicts
from atmexp.data.trajectories import Trajectories
from atmexp.models.lateral import (
    DEFAULT_SUBSTEPS,
    Speed,
    extra_minutes,
    shape_trajectory,
    shaped_trajectories,
    trajectories_of,
)
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN

log = logging.getLogger(__name__)

_PROGRESS_S = 30.0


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
    ``tau_even[(f, φ)]``: its even part (:func:`~atmexp.models.lateral.even_extra_minutes`).
    Conflicts were detected and clustered at ``max_delay``.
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
            sf = shape_trajectory(traj, f, th, speed=speed, substeps=substeps)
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
    pseudo = trajectories_of(traj, parts, tuple(f"{f}@{th}" for f in used for th in thetas))
    raw = detect_raw_conflicts(pseudo, max_delay=max_delay, delta_t=delta_t)
    # Pseudo-flight a = rank·K + φ, so a < b between different flights means flight i < j.
    fi, fj = raw.i // ntheta, raw.j // ntheta
    keep = fi != fj
    if wanted is not None:
        ua = np.asarray(used, dtype=np.int64)
        gi, gj = ua[fi], ua[fj]
        keep &= np.fromiter(((a, b) in wanted for a, b in zip(gi.tolist(), gj.tolist())), bool, len(gi))
    raw = type(raw)(
        i=raw.i[keep], j=raw.j[keep], s=raw.s[keep], t=raw.t[keep], max_delay=raw.max_delay, delta_t=raw.delta_t
    )
    c = cluster_conflicts(raw, rule=rule)
    if time.monotonic() - started > _PROGRESS_S:
        log.info(
            "global_conflict_table: %d raw rows, %d conflicts (%.0f s)",
            raw.num_rows,
            c.num_conflicts,
            time.monotonic() - started,
        )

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
        flights=flights,
        thetas=thetas,
        grid=grid,
        max_delay=int(max_delay),
        delta_t=int(delta_t),
        rule=rule,
        speed=speed,
        pairs=kept,
        forbidden=dict(sorted(forbidden.items())),
        conflicts=conflicts,
        tau=tau,
        tau_even=tau_even,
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
    shaped = shaped_trajectories(
        traj, {f: float(shapes.get(f, 0.0)) for f in flights}, keep_others=False, speed=speed, substeps=substeps
    )
    shift = np.zeros(traj.num_flights, dtype=np.int64)
    for f in flights:
        d = delays.get(f, 0)
        if int(d) != d:
            raise ValueError(f"delay of flight {f} must be an integer number of minutes, got {d}")
        shift[f] = int(d)
    moved = Trajectories(
        flight=np.asarray(shaped.flight),
        minute=np.asarray(shaped.minute) + shift[np.asarray(shaped.flight)],
        latitude=np.asarray(shaped.latitude),
        longitude=np.asarray(shaped.longitude),
        altitude=np.asarray(shaped.altitude),
        names=shaped.names,
    )
    c = cluster_conflicts(detect_raw_conflicts(moved, max_delay=0, delta_t=delta_t))
    return [
        RealConflict(*row)
        for row in zip(
            c.i.tolist(),
            c.j.tolist(),
            c.s_min.tolist(),
            c.s_max.tolist(),
            c.t_min.tolist(),
            c.t_max.tolist(),
            c.rows.tolist(),
        )
    ]
