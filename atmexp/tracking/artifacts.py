"""Reading an earlier run back: its params, metrics, tags and chosen artifacts (for replay)."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from atmexp.errors import UserError
from atmexp.tracking.store import client_for, retry


@dataclass(frozen=True)
class RunSnapshot:
    run_id: str
    status: str
    params: dict
    metrics: dict
    tags: dict
    files: dict[str, Path]


def fetch_run(uri: str, run_id: str, names: list[str], *, dest: str | None = None) -> RunSnapshot:
    """Download the artifacts ``names`` that exist on run ``run_id`` (others are left out)."""
    client = client_for(uri)  # imports MLflow under the store's lock
    from mlflow.exceptions import MlflowException

    try:
        run = retry(client.get_run, run_id)
    except MlflowException:
        raise UserError(f"task.run_id={run_id!r}: no such run in {uri}") from None
    present = {a.path for a in retry(client.list_artifacts, run_id)}
    dest = dest or tempfile.mkdtemp(prefix=f"atmexp-replay-{run_id[:8]}-")
    files = {n: Path(retry(client.download_artifacts, run_id, n, dest)) for n in names if n in present}
    return RunSnapshot(
        run_id, run.info.status, dict(run.data.params), dict(run.data.metrics), dict(run.data.tags), files
    )
