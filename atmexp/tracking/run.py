"""One MLflow run: params, metrics, tags and artifacts, written in batches through the store retry.

Artifacts are first written completely to a private temporary folder and only then handed to
MLflow, so a run never shows a half-written file.
"""

from __future__ import annotations

import gzip
import json
import math
import tempfile
import time
import traceback
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from atmexp.tracking.store import retry

if TYPE_CHECKING:
    from mlflow.tracking import MlflowClient

PARENT_TAG = "mlflow.parentRunId"


def _chunks(items: list, size: int) -> Iterable[list]:
    for k in range(0, len(items), size):
        yield items[k : k + size]


def _clip(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 15] + "...[truncated]"


class RunRecorder:
    """Writes one run. Create with :meth:`start`; end with :meth:`finish` or :meth:`fail`."""

    def __init__(self, client: MlflowClient, run_id: str):
        self.client = client
        self.run_id = run_id

    @classmethod
    def start(
        cls,
        client: MlflowClient,
        experiment_id: str,
        *,
        run_name: str | None = None,
        parent_run_id: str | None = None,
        tags: Mapping[str, str] | None = None,
    ) -> RunRecorder:
        all_tags = dict(tags or {})
        if parent_run_id:
            all_tags[PARENT_TAG] = parent_run_id
        run = retry(client.create_run, experiment_id, tags=all_tags, run_name=run_name)
        return cls(client, run.info.run_id)

    @property
    def artifact_uri(self) -> str:
        return retry(self.client.get_run, self.run_id).info.artifact_uri

    def log_params(self, params: Mapping[str, Any]) -> None:
        from mlflow.entities import Param
        from mlflow.utils.validation import MAX_PARAM_VAL_LENGTH, MAX_PARAMS_TAGS_PER_BATCH

        items = [Param(k, _clip(str(v), MAX_PARAM_VAL_LENGTH)) for k, v in sorted(params.items())]
        for chunk in _chunks(items, MAX_PARAMS_TAGS_PER_BATCH):
            retry(self.client.log_batch, self.run_id, params=chunk)

    def set_tags(self, tags: Mapping[str, Any]) -> None:
        from mlflow.entities import RunTag
        from mlflow.utils.validation import MAX_PARAMS_TAGS_PER_BATCH, MAX_TAG_VAL_LENGTH

        items = [RunTag(k, _clip(str(v), MAX_TAG_VAL_LENGTH)) for k, v in sorted(tags.items())]
        for chunk in _chunks(items, MAX_PARAMS_TAGS_PER_BATCH):
            retry(self.client.log_batch, self.run_id, tags=chunk)

    def log_metrics(self, metrics: Mapping[str, float], *, step: int = 0) -> None:
        from mlflow.entities import Metric
        from mlflow.utils.validation import MAX_METRICS_PER_BATCH

        now = int(time.time() * 1000)
        items = [Metric(k, float(v), now, step) for k, v in sorted(metrics.items()) if v is not None]
        for chunk in _chunks(items, MAX_METRICS_PER_BATCH):
            retry(self.client.log_batch, self.run_id, metrics=chunk)

    def log_file(self, path: str | Path, artifact_path: str | None = None) -> None:
        retry(self.client.log_artifact, self.run_id, str(path), artifact_path)

    def log_dir(self, path: str | Path, artifact_path: str | None = None) -> None:
        retry(self.client.log_artifacts, self.run_id, str(path), artifact_path)

    def log_bytes(self, data: bytes, name: str, artifact_path: str | None = None) -> None:
        with tempfile.TemporaryDirectory(prefix="atmexp-artifact-") as tmp:
            target = Path(tmp) / name
            target.write_bytes(data)
            self.log_file(target, artifact_path)

    def log_text(self, text: str, name: str, artifact_path: str | None = None) -> None:
        self.log_bytes(text.encode("utf-8"), name, artifact_path)

    def log_json(self, obj: Any, name: str, artifact_path: str | None = None, *, compress: bool = False) -> None:
        self.log_bytes(json_bytes(obj, compress=compress), name, artifact_path)

    def log_dataset(
        self,
        *,
        name: str,
        digest: str,
        source: Mapping[str, Any],
        context: str,
        profile: Mapping[str, Any] | None = None,
    ) -> None:
        """Record an input of the run as an MLflow dataset (the runs table's Dataset column).
        ``digest`` is cut to MLflow's 36 characters; put a longer one in ``source``."""
        from mlflow.entities import Dataset, DatasetInput, InputTag
        from mlflow.exceptions import MlflowException

        dataset = Dataset(
            name=name,
            digest=digest[:36],
            source_type="local",
            source=json.dumps(dict(source)),
            profile=json.dumps(dict(profile)) if profile else None,
        )
        inputs = [DatasetInput(dataset, tags=[InputTag("mlflow.data.context", context)])]
        for attempt in range(5):
            try:
                retry(self.client.log_inputs, self.run_id, datasets=inputs)
                return
            except MlflowException as exc:
                # Parallel jobs of one sweep log the same day: the store adds the dataset on its first
                # use, and the second insert of the pair fails; on the next try it exists already.
                if attempt == 4 or not any(t in str(exc) for t in ("UNIQUE constraint", "duplicate key")):
                    raise
                time.sleep(0.05 * (attempt + 1))

    def finish(self) -> None:
        retry(self.client.set_terminated, self.run_id, "FINISHED")

    def fail(self, error: BaseException, *, status: str = "FAILED") -> None:
        """End the run as FAILED (or KILLED), keeping the error and its traceback on the run."""
        message = f"{type(error).__name__}: {error}"
        tb = "".join(traceback.format_exception(type(error), error, error.__traceback__))
        try:
            self.set_tags({"atmexp.error": message.splitlines()[0] if message else type(error).__name__})
            self.log_text(tb, "error.txt")
        finally:
            retry(self.client.set_terminated, self.run_id, status)


def json_bytes(obj: Any, *, compress: bool = False) -> bytes:
    """A JSON artifact's bytes: indented, or compact and gzipped (mtime 0: the same bytes each time)."""
    data = json.dumps(obj, indent=None if compress else 1, allow_nan=True).encode("utf-8")
    return gzip.compress(data, mtime=0) if compress else data


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mapping → {"a.b.c": value}; lists are kept as their JSON text."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        elif isinstance(value, (list, tuple)):
            out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def finite_or_nan(value: float) -> float:
    """Infinities become NaN: not every MLflow store can hold them."""
    return value if math.isfinite(value) or math.isnan(value) else float("nan")
