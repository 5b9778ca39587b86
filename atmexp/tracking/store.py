"""The MLflow tracking store: creating it safely, and retrying through SQLite's write lock.

Only ``atmexp.tracking`` talks to MLflow. Two processes that create one SQLite store at once race
in MLflow's schema migration, so creation happens under an exclusive file lock beside the database
(and, in a sweep, once in the parent process before any job starts). Later writes from parallel
jobs can still meet SQLite's "database is locked"; :func:`retry` waits and tries again.
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import random
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar
from urllib.parse import unquote, urlparse

if TYPE_CHECKING:
    from mlflow.tracking import MlflowClient

log = logging.getLogger(__name__)

T = TypeVar("T")
_TRANSIENT = ("database is locked", "database table is locked", "busy", "Connection refused", "timed out")


def sqlite_path(uri: str) -> Path | None:
    """The database file of a ``sqlite:///`` URI, or None for other stores."""
    if not uri.startswith("sqlite:"):
        return None
    path = unquote(urlparse(uri).path)
    # sqlite:////abs/x.db parses to path '//abs/x.db'
    return Path("/" + path.lstrip("/")) if uri.startswith("sqlite:////") else Path(path.lstrip("/"))


def default_artifact_location(uri: str) -> str | None:
    """Artifacts beside a local SQLite store (``<db dir>/artifacts``); the server decides otherwise."""
    db = sqlite_path(uri)
    return (db.parent / "artifacts").resolve().as_uri() if db else None


def retry(fn: Callable[..., T], *args, attempts: int = 12, **kwargs) -> T:
    """Call ``fn`` (under :data:`MLFLOW_LOCK`) and retry transient store errors with jittered
    exponential back-off (≈ 1 min)."""
    import_mlflow()
    from mlflow.exceptions import MlflowException

    delay = 0.05
    for attempt in range(attempts):
        try:
            with MLFLOW_LOCK:
                return fn(*args, **kwargs)
        except (MlflowException, OSError) as exc:
            text = str(exc)
            if attempt == attempts - 1 or not any(t in text for t in _TRANSIENT):
                raise
            log.debug("tracking store busy (%s); retrying", text.splitlines()[0])
            time.sleep(delay * (1 + random.random()))
            delay = min(delay * 2, 8.0)
    raise AssertionError("unreachable")


@contextlib.contextmanager
def _store_lock(uri: str) -> Iterator[None]:
    db = sqlite_path(uri)
    if db is None:
        yield
        return
    db.parent.mkdir(parents=True, exist_ok=True)
    with open(db.with_name(db.name + ".lock"), "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


#: Held by every call into MLflow (:func:`retry`, :func:`import_mlflow`, :func:`client_for`). A
#: job's run is written from a background thread (:mod:`atmexp.tracking.deferred`) while the job
#: may use MLflow itself (replay reads an earlier run), and MLflow imports modules on first use:
#: two threads importing its circular modules at once see them half initialised ("cannot import
#: name … from partially initialized module", protobuf descriptors "not loaded").
MLFLOW_LOCK = threading.RLock()


def import_mlflow() -> None:
    """Import MLflow's client modules (under :data:`MLFLOW_LOCK`)."""
    with MLFLOW_LOCK:
        import mlflow.entities  # noqa: F401
        import mlflow.exceptions  # noqa: F401
        import mlflow.tracking  # noqa: F401
        import mlflow.utils.validation  # noqa: F401


def client_for(uri: str) -> MlflowClient:
    """An MLflow client of the store ``uri`` (MLflow is imported on first use: about a second)."""
    import_mlflow()
    from mlflow.tracking import MlflowClient

    with MLFLOW_LOCK:
        return MlflowClient(tracking_uri=uri)


def open_experiment(uri: str, name: str, *, artifact_location: str | None = None) -> tuple[MlflowClient, str]:
    """A client for ``uri`` and the id of experiment ``name``, creating store and experiment if needed."""
    with _store_lock(uri):
        client = client_for(uri)
        exp = retry(client.get_experiment_by_name, name)
        if exp is not None:
            if exp.lifecycle_stage == "deleted":
                retry(client.restore_experiment, exp.experiment_id)
            return client, exp.experiment_id
        location = artifact_location or default_artifact_location(uri)
        return client, retry(client.create_experiment, name, artifact_location=location)
