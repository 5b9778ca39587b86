"""A small sweep through Hydra's submitit launcher (local executor) against a loopback MLflow
tracking server: the way a cluster sweep reports to a team's server."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from conftest import FAST
from mlflow.tracking import MlflowClient


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def tracking_server(tmp_path):
    port = free_port()
    mlflow = Path(sys.executable).with_name("mlflow")
    proc = subprocess.Popen(
        [
            str(mlflow),
            "server",
            "--backend-store-uri",
            f"sqlite:///{tmp_path / 'server.db'}",
            "--artifacts-destination",
            str(tmp_path / "server-artifacts"),
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--workers",
            "1",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=tmp_path,
    )
    uri = f"http://127.0.0.1:{port}"
    deadline = time.time() + 90
    while time.time() < deadline:
        try:
            with urllib.request.urlopen(f"{uri}/health", timeout=2) as r:
                if r.status == 200:
                    break
        except OSError:
            time.sleep(0.5)
    else:
        proc.kill()
        pytest.fail("the MLflow tracking server did not start within 90 s")
    yield uri
    proc.terminate()
    proc.wait(timeout=30)


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
@pytest.mark.e2e
def test_submitit_local_sweep_against_tracking_server(tmp_path, tracking_server):
    cmd = [
        sys.executable,
        "-m",
        "atmexp",
        "-m",
        "hydra/launcher=submitit_local",
        "hydra.launcher.timeout_min=10",
        "tracking=server",
        f"tracking.uri={tracking_server}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        "instance=random",
        "solver=sa",
        "discretization.delay_step=3,6",
        *FAST,
    ]
    res = subprocess.run(
        cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600, env={**os.environ, "PYTHONUNBUFFERED": "1"}
    )
    assert res.returncode == 0, res.stderr[-3000:]
    client = MlflowClient(tracking_server)
    exp = client.get_experiment_by_name("atmexp")
    runs = client.search_runs([exp.experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert sorted(k.data.params["discretization.delay_step"] for k in kids) == ["3", "6"]
    assert all(k.info.status == "FINISHED" and "success_probability" in k.data.metrics for k in kids)
    # artifacts went through the server too
    assert "instance.json" in {a.path for a in client.list_artifacts(kids[0].info.run_id)}
