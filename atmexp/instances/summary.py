"""Per-d_max statistics of a day (the study's Section III counts), detecting only once.

Raw conflicts are detected once at the largest d_max; every smaller d_max takes the exact subset
with |s − t| < d + Δ_t (:meth:`RawConflicts.restrict`), then clusters, builds the graph and counts:

- ``raw_conflicts``: raw (point-pair) conflicts;
- ``clustered_conflicts`` = ``point_conflicts`` + ``parallel_conflicts``;
- ``flights_in_graph`` + ``isolated_flights`` = the number of flights;
- ``components``: connected components of the conflict graph, isolated flights excluded;
- ``largest_component_flights`` / ``_conflicts``: the last component in the docs/model.md §3 numbering
  (the largest; among equal sizes, the larger flight list).

Time: about 1–2 s for detection plus well under a second per d_max on the 984-flight day.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass

from atmexp.conflicts.cluster import Conflicts, cluster_conflicts
from atmexp.conflicts.detect import RawConflicts, detect_raw_conflicts
from atmexp.data.trajectories import Trajectories
from atmexp.instances.graph import component_labels, flights_in_graph
from atmexp.standards import DELTA_ALT_FT, DELTA_T_MIN, DELTA_X_KM, EARTH_RADIUS_KM, STUDY_MAX_DELAYS


@dataclass(frozen=True)
class DmaxSummary:
    """The study's counts for one d_max (see the module docstring)."""

    max_delay: int
    raw_conflicts: int
    clustered_conflicts: int
    point_conflicts: int
    parallel_conflicts: int
    flights_in_graph: int
    isolated_flights: int
    components: int
    largest_component_flights: int
    largest_component_conflicts: int

    def metrics(self) -> dict[str, int]:
        """Flat metric names ``<count>_dmax<d>``, as the dataset_stats task logs them."""
        return {f"{k}_dmax{self.max_delay}": v for k, v in asdict(self).items() if k != "max_delay"}


def summarize_conflicts(conflicts: Conflicts, *, raw_conflicts: int, num_flights: int) -> DmaxSummary:
    """The counts for one d_max from its clustered conflicts."""
    labels = component_labels(conflicts)
    in_graph = len(flights_in_graph(conflicts))
    sizes = labels.sizes
    counts = labels.conflict_counts
    return DmaxSummary(
        max_delay=conflicts.max_delay,
        raw_conflicts=int(raw_conflicts),
        clustered_conflicts=len(conflicts),
        point_conflicts=conflicts.num_point,
        parallel_conflicts=conflicts.num_parallel,
        flights_in_graph=in_graph,
        isolated_flights=int(num_flights) - in_graph,
        components=len(sizes),
        largest_component_flights=int(sizes[-1]) if len(sizes) else 0,
        largest_component_conflicts=int(counts[-1]) if len(counts) else 0,
    )


def conflicts_by_max_delay(
    traj: Trajectories,
    *,
    max_delays: Sequence[int] = STUDY_MAX_DELAYS,
    rule: str = "study",
    delta_x_km: float = DELTA_X_KM,
    delta_t: int = DELTA_T_MIN,
    delta_alt_ft: float = DELTA_ALT_FT,
    earth_radius_km: float = EARTH_RADIUS_KM,
    workers: int | None = None,
) -> Iterator[tuple[RawConflicts, Conflicts]]:
    """Yield (raw, clustered) per d_max in ascending order, detecting once at the largest.

    Raises ``ValueError`` for an empty ``max_delays``.
    """
    ds = sorted({int(d) for d in max_delays})
    if not ds:
        raise ValueError("max_delays is empty")
    full = detect_raw_conflicts(
        traj,
        max_delay=ds[-1],
        delta_x_km=delta_x_km,
        delta_t=delta_t,
        delta_alt_ft=delta_alt_ft,
        earth_radius_km=earth_radius_km,
        workers=workers,
    )
    for d in ds:
        raw = full.restrict(d)
        yield raw, cluster_conflicts(raw, rule=rule)


def dataset_summary(
    traj: Trajectories,
    *,
    max_delays: Sequence[int] = STUDY_MAX_DELAYS,
    rule: str = "study",
    delta_x_km: float = DELTA_X_KM,
    delta_t: int = DELTA_T_MIN,
    delta_alt_ft: float = DELTA_ALT_FT,
    earth_radius_km: float = EARTH_RADIUS_KM,
    workers: int | None = None,
) -> tuple[DmaxSummary, ...]:
    """The study's counts for every d_max in ``max_delays`` (ascending), detecting once.

    >>> import numpy as np
    >>> traj = Trajectories(flight=np.array([0, 1, 2]), minute=np.array([0, 8, 500]),
    ...     latitude=np.array([50.0, 50.0, 10.0]), longitude=np.array([-30.0, -30.2, 0.0]),
    ...     altitude=np.array([35000.0, 35000.0, 35000.0]), names=("A", "B", "C"))
    >>> [(s.max_delay, s.raw_conflicts, s.components, s.isolated_flights)
    ...  for s in dataset_summary(traj, max_delays=(3, 6))]
    [(3, 0, 0, 3), (6, 1, 1, 1)]
    """
    return tuple(
        summarize_conflicts(conf, raw_conflicts=raw.num_rows, num_flights=traj.num_flights)
        for raw, conf in conflicts_by_max_delay(
            traj,
            max_delays=max_delays,
            rule=rule,
            delta_x_km=delta_x_km,
            delta_t=delta_t,
            delta_alt_ft=delta_alt_ft,
            earth_radius_km=earth_radius_km,
            workers=workers,
        )
    )
