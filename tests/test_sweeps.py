"""Sweeps at scale: parallel jobs lose no run; an interrupted sweep resumes without redoing work."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

QUICK = [
    "instance=random",
    "instance.num_flights=4",
    "instance.num_conflicts=4",
    "solver=sa",
    "solver.num_reads=50",
    "solver.num_sweeps=50",
    "embedding.tries=1",
    "metrics.bootstrap_resamples=50",
]
METRICS = {
    "success_probability",
    "r99",
    "t99_us",
    "optimal_total_delay",
    "feasible_fraction",
    "time_sampling_s",
}


def sweep_runs(cli):
    runs = cli.runs()
    parents = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId")]
    return parents, kids


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_twenty_parallel_jobs_lose_no_run(cli):
    res = cli(*QUICK, "solver.seed=range(0,20)", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", multirun=True)
    assert res.returncode == 0, res.stderr[-2000:]
    parents, kids = sweep_runs(cli)
    assert len(parents) == 1 and len(kids) == 20
    assert sorted(int(k.data.params["solver.seed"]) for k in kids) == list(range(20))
    assert all(k.info.status == "FINISHED" and METRICS <= set(k.data.metrics) for k in kids)
    client = cli.client()
    names = {a.path for a in client.list_artifacts(parents[0].info.run_id)}
    assert {"summary.csv", "aggregate.csv"} <= names


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_interrupted_sweep_resumes_without_redoing_finished_jobs(cli):
    # Eight quick jobs: the kill lands after two have finished, with room to spare, even when the
    # store is slow to answer the first poll (a sweep of four sometimes finished before the kill).
    seeds = list(range(8))
    args = [*QUICK, f"solver.seed={','.join(map(str, seeds))}"]
    cmd = [
        sys.executable,
        "-m",
        "atmexp",
        "-m",
        f"tracking.uri={cli.uri}",
        f"hydra.sweep.dir={cli.tmp / 'sweep1'}",
        *args,
    ]
    proc = subprocess.Popen(
        cmd, cwd=cli.tmp, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 300
    parent_file = cli.tmp / "sweep1" / "mlflow_parent.json"
    while time.time() < deadline:
        time.sleep(0.5)
        # Only read the store once the sweep has created it: a second process creating one SQLite
        # store at the same time is exactly the race the sweep callback exists to avoid.
        if not parent_file.exists():
            continue
        _, kids = sweep_runs(cli)
        if sum(k.info.status == "FINISHED" for k in kids) >= 2:
            break
    os.killpg(proc.pid, signal.SIGKILL)  # no chance to clean up: like a node lost mid-sweep
    proc.wait()
    _, before = sweep_runs(cli)
    finished_before = {k.data.tags["atmexp.fingerprint"]: k.info.run_id for k in before if k.info.status == "FINISHED"}
    assert 2 <= len(finished_before) < len(seeds)

    res = cli(*args, multirun=True)  # the same command (a new sweep dir, as after a restart)
    assert res.returncode == 0, res.stderr[-2000:]
    parents, kids = sweep_runs(cli)
    assert len(parents) == 1  # the same parent run, resumed
    done = [k for k in kids if k.info.status == "FINISHED"]
    assert sorted(int(k.data.params["solver.seed"]) for k in done) == seeds
    for fp, run_id in finished_before.items():  # not redone
        assert [k.info.run_id for k in done if k.data.tags["atmexp.fingerprint"] == fp] == [run_id]
    # the job killed mid-run never looks complete
    assert all(k.info.status in ("FINISHED", "RUNNING") for k in kids)

    forced = cli(*args, "+force=true", multirun=True)
    assert forced.returncode == 0, forced.stderr[-2000:]
    parents, kids = sweep_runs(cli)
    assert len([k for k in kids if k.info.status == "FINISHED"]) >= 2 * len(seeds)  # everything ran again


@pytest.mark.e2e
def test_forced_sweep_marks_the_abandoned_parent_killed(tmp_path):
    """+force=true after a killed sweep: the old parent (still RUNNING) becomes KILLED and names its
    successor; a FINISHED parent of the same sweep keeps its status."""
    from mlflow.tracking import MlflowClient

    from atmexp.tracking.sweep import open_parent

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    kw = dict(artifact_location=None, run_name="s", tags={}, params={}, sweep_fingerprint="f" * 64)
    done, _ = open_parent(uri, "e", **kw)
    client = MlflowClient(uri)
    client.set_terminated(done.run_id, status="FINISHED")
    abandoned, resumed = open_parent(uri, "e", resume=False, **kw)
    assert not resumed  # (a killed sweep leaves its parent RUNNING, as this one is)
    new, resumed = open_parent(uri, "e", resume=False, **kw)
    assert not resumed and new.run_id not in (done.run_id, abandoned.run_id)
    old = client.get_run(abandoned.run_id)
    assert old.info.status == "KILLED" and old.data.tags["atmexp.superseded_by"] == new.run_id
    assert client.get_run(done.run_id).info.status == "FINISHED"
    assert client.get_run(new.run_id).info.status == "RUNNING"
