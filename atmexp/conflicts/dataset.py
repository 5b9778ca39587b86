"""The clustered conflicts of a configured dataset at one d_max, cached by the file's content."""

from __future__ import annotations

from atmexp.cache import DiskCache
from atmexp.data.datasets import file_sha256, load_dataset


def dataset_conflicts(dataset_cfg, max_delay: int, *, cache: DiskCache | None = None):
    """(number of flights, clustered conflicts at ``max_delay``) of the dataset, cached by the
    file's sha256 and the reading and clustering settings."""
    from atmexp.conflicts.cluster import cluster_conflicts
    from atmexp.conflicts.detect import detect_raw_conflicts

    def compute():
        traj, _ = load_dataset(dataset_cfg)
        raw = detect_raw_conflicts(traj, max_delay=max_delay)
        return traj.num_flights, cluster_conflicts(raw, rule=dataset_cfg.cluster_rule)

    if cache is None or not cache.enabled:
        return compute()
    key = {
        "file": file_sha256(dataset_cfg.path),
        "on_error": dataset_cfg.on_error,
        "rule": dataset_cfg.cluster_rule,
        "max_delay": max_delay,
    }
    return cache.get_or_compute("conflicts", key, compute)[0]
