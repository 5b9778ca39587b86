"""A sweep is one parent run; each job is a child run of it.

The parent is opened before any job starts, and its id is written to ``<sweep dir>/mlflow_parent.json``
so that every job finds it, whichever process, node or launcher runs the job.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from atmexp.atomic import atomic_path
from atmexp.tracking.run import PARENT_TAG, RunRecorder
from atmexp.tracking.store import client_for, import_mlflow, open_experiment, retry

PARENT_FILE = "mlflow_parent.json"


@dataclass(frozen=True)
class ParentRef:
    """Where a sweep's parent run is; ``swept``: the keys the sweep varies (they name its jobs)."""

    tracking_uri: str
    experiment_id: str
    run_id: str
    swept: tuple[str, ...] = ()


def write_parent_ref(sweep_dir: Path, ref: ParentRef) -> None:
    sweep_dir.mkdir(parents=True, exist_ok=True)
    with atomic_path(sweep_dir / PARENT_FILE, what="sweep record") as tmp:
        tmp.write_text(json.dumps(ref.__dict__))


def read_parent_ref(sweep_dir: Path) -> ParentRef | None:
    try:
        fields = json.loads((sweep_dir / PARENT_FILE).read_text())
    except FileNotFoundError:
        return None
    return ParentRef(**{**fields, "swept": tuple(fields.get("swept", ()))})


FINGERPRINT_TAG = "atmexp.fingerprint"
SWEEP_FINGERPRINT_TAG = "atmexp.sweep_fingerprint"
MAX_RUNS = 50_000  # per search: far above any sweep's size


def open_parent(
    uri: str,
    experiment: str,
    *,
    artifact_location: str | None,
    run_name: str,
    tags: dict,
    params: dict,
    sweep_fingerprint: str,
    swept: tuple[str, ...] = (),
    resume: bool = True,
) -> tuple[ParentRef, bool]:
    """(parent, resumed): with ``resume``, the latest parent of the same sweep fingerprint is
    reopened (rerunning a sweep's command continues that sweep); otherwise a new parent starts,
    and an earlier parent of the same sweep still marked RUNNING (its sweep was killed) is marked
    KILLED with the tag ``atmexp.superseded_by``, so no abandoned sweep looks in progress."""
    client, exp_id = open_experiment(uri, experiment, artifact_location=artifact_location)
    where = f"tags.`{SWEEP_FINGERPRINT_TAG}` = '{sweep_fingerprint}'"
    # Resuming needs the latest parent of any status; a forced start, the abandoned (RUNNING) ones.
    previous = retry(
        client.search_runs,
        [exp_id],
        filter_string=where if resume else f"{where} and attributes.status = 'RUNNING'",
        order_by=["attributes.start_time DESC"],
        max_results=1 if resume else MAX_RUNS,
    )
    if resume and previous:
        run_id = previous[0].info.run_id
        retry(client.update_run, run_id, status="RUNNING")
        return ParentRef(uri, exp_id, run_id, tuple(swept)), True
    tags = {"atmexp.role": "sweep", SWEEP_FINGERPRINT_TAG: sweep_fingerprint, **tags}
    rec = RunRecorder.start(client, exp_id, run_name=run_name, tags=tags)
    rec.log_params(params)
    for old in previous:
        retry(client.set_tag, old.info.run_id, "atmexp.superseded_by", rec.run_id)
        retry(client.set_terminated, old.info.run_id, status="KILLED")
    return ParentRef(uri, exp_id, rec.run_id, tuple(swept)), False


def children(ref: ParentRef, *, where: str = "", max_results: int = MAX_RUNS) -> list:
    """The child runs of the parent (MLflow ``Run`` objects), newest first; ``where`` narrows the
    search with further MLflow filter clauses."""
    import_mlflow()
    from mlflow.entities import ViewType

    clauses = [f"tags.`{PARENT_TAG}` = '{ref.run_id}'", *([where] if where else [])]
    return retry(
        client_for(ref.tracking_uri).search_runs,
        [ref.experiment_id],
        filter_string=" and ".join(clauses),
        run_view_type=ViewType.ACTIVE_ONLY,
        order_by=["attributes.start_time DESC"],
        max_results=max_results,
    )


def latest_children(ref: ParentRef) -> list:
    """The newest child per job fingerprint: what the sweep's outcome is after any resumes."""
    seen, out = set(), []
    for run in children(ref):
        fp = run.data.tags.get(FINGERPRINT_TAG, run.info.run_id)
        if fp not in seen:
            seen.add(fp)
            out.append(run)
    return out


def finished_child(ref: ParentRef, job_fingerprint: str):
    """A FINISHED child of the parent with this job fingerprint, or None.

    One filtered query per job: fetching every child instead made resuming a sweep quadratic
    (a 372-job sweep spent minutes per job just deciding to skip it)."""
    runs = children(
        ref, where=f"tags.`{FINGERPRINT_TAG}` = '{job_fingerprint}' and attributes.status = 'FINISHED'", max_results=1
    )
    return runs[0] if runs else None


def close_parent(ref: ParentRef, *, tags: dict, metrics: dict | None = None) -> None:
    rec = RunRecorder(client_for(ref.tracking_uri), ref.run_id)
    rec.set_tags(tags)
    if metrics:
        rec.log_metrics(metrics)
    rec.finish()


# A rank sweep's params do not say which component a job got; its instance fingerprint does.
ROW_TAGS = ("instance_fingerprint",)


def run_row(run) -> dict:
    """A child run as a flat row: run_id, status, its instance's fingerprint, params and metrics by name."""
    identity = {k: run.data.tags[k] for k in ROW_TAGS if k in run.data.tags}
    return {"run_id": run.info.run_id, "status": run.info.status, **identity, **run.data.params, **run.data.metrics}


def fetch_artifact(ref: ParentRef, run_id: str, path: str, dest: str) -> Path | None:
    """Download one artifact of a run of this sweep's store, or None when it does not exist."""
    client = client_for(ref.tracking_uri)
    try:
        return Path(retry(client.download_artifacts, run_id, path, dest))
    except Exception:  # a missing artifact: the figure leaves that run out
        return None


@dataclass(frozen=True)
class ParentRun:
    """The latest sweep parent of one experiment, and a way to fetch its artifacts."""

    uri: str
    run: object

    def fetch(self, dest: Path) -> list[Path]:
        client = client_for(self.uri)
        out: list[Path] = []
        stack = [None]
        while stack:
            folder = stack.pop()
            for art in retry(client.list_artifacts, self.run.info.run_id, folder):
                if art.is_dir:
                    stack.append(art.path)
                elif art.path.endswith((".png", ".csv")):
                    out.append(Path(retry(client.download_artifacts, self.run.info.run_id, art.path, str(dest))))
        return out


def latest_parent_runs(uri: str, experiments: list[str]) -> dict[str, ParentRun]:
    """{experiment name: its newest sweep parent run} for the experiments that exist in the store."""
    client = client_for(uri)
    out: dict[str, ParentRun] = {}
    for name in experiments:
        exp = retry(client.get_experiment_by_name, name)
        if exp is None:
            continue
        runs = retry(
            client.search_runs,
            [exp.experiment_id],
            filter_string="tags.`atmexp.role` = 'sweep'",
            order_by=["attributes.start_time DESC"],
            max_results=1,
        )
        if runs:
            out[name] = ParentRun(uri, runs[0])
    return out
