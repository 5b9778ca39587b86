"""Opening the MLflow run of one job, with the resolved config as params and provenance as tags."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from atmexp.tracking.provenance import provenance_tags
from atmexp.tracking.run import RunRecorder, flatten
from atmexp.tracking.store import open_experiment
from atmexp.tracking.sweep import ParentRef

log = logging.getLogger(__name__)


def open_job_run(
    *,
    config: Mapping[str, Any],
    config_yaml: str,
    tracking_uri: str | None,
    experiment: str,
    artifact_location: str | None,
    run_name: str | None,
    tags: Mapping[str, str],
    root: Path,
    parent: ParentRef | None = None,
    hydra_dir: Path | None = None,
) -> RunRecorder:
    """Start the run (a child of the sweep's ``parent`` when there is one) and log the config.

    Params are the flattened resolved ``config``; the resolved YAML and Hydra's ``.hydra/`` folder
    become artifacts.
    """
    uri = tracking_uri or (parent.tracking_uri if parent else None)
    if uri is None:
        raise ValueError("no tracking URI")
    client, exp_id = open_experiment(uri, experiment, artifact_location=artifact_location)
    if parent and parent.tracking_uri != uri:
        log.warning(
            "job tracks to %s, not to its sweep's store %s; it will not be a child run", uri, parent.tracking_uri
        )
        parent = None
    all_tags = {**provenance_tags(root), **tags}
    rec = RunRecorder.start(
        client, exp_id, run_name=run_name, parent_run_id=parent.run_id if parent else None, tags=all_tags
    )
    rec.log_params(flatten(config))
    rec.log_text(config_yaml, "config.yaml")
    if hydra_dir is not None and hydra_dir.is_dir():
        rec.log_dir(hydra_dir, ".hydra")
    return rec
