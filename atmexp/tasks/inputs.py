"""A run's inputs as recorded: the trajectory day and the instance it solves."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from atmexp.data.datasets import file_sha256
from atmexp.instances.instance import Instance


@lru_cache(maxsize=8)
def _day_digest(path: str, size: int, mtime_ns: int) -> str:
    # size and mtime are in the key so that a rewritten file is hashed again
    return file_sha256(path)


def log_inputs(rec, cfg, instance: Instance | None = None) -> None:
    """The run's inputs as MLflow datasets: the trajectory day (name, path, sha256) when the run
    reads it, and the instance (name, fingerprint) when it solves one. The digest column shows
    the first 16 hex digits; the full sha256 is in the dataset's source."""
    dataset = getattr(cfg, "dataset", None)
    kind = getattr(getattr(cfg, "instance", None), "kind", None)
    path = Path(dataset.path) if dataset is not None and getattr(dataset, "path", None) else None
    if path is not None and path.is_file() and (instance is None or kind == "component"):
        st = path.stat()
        digest = _day_digest(str(path.resolve()), st.st_size, st.st_mtime_ns)
        rec.log_dataset(
            name=path.name,
            digest=digest[:16],
            context="trajectories",
            source={"uri": str(path.resolve()), "sha256": digest, "dataset": dataset.name},
        )
    if instance is not None:
        rec.log_dataset(
            name=instance.name or "instance",
            digest=instance.fingerprint[:16],
            context="instance",
            source={"uri": instance.source or "config", "fingerprint": instance.fingerprint},
            profile={"num_flights": instance.num_flights, "num_conflicts": instance.num_conflicts},
        )


def log_instance(rec, cfg, instance: Instance) -> None:
    """The instance as the artifact ``instance.json`` and, with the day it came from, as the
    run's dataset inputs (:func:`log_inputs`)."""
    rec.log_json(instance.to_dict(), "instance.json")
    log_inputs(rec, cfg, instance)
