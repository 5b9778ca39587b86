"""Scaling out with real services: `make server` on a PostgreSQL store, and a sweep on a Ray cluster.

Both are slow (``make test-all``, or ``pytest -m slow tests/test_scale_out.py``). Each installs
what it needs through the Makefile (``make postgres``, ``make ray``: both safe to rerun) and is
skipped, with the reason, where that cannot be done here. Every service runs on 127.0.0.1 on free
ports with its own temporary folder, and is stopped at the end, failed test or not.
"""

from __future__ import annotations

import contextlib
import os
import pwd
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient
from test_sweeps import QUICK

pytestmark = [pytest.mark.slow, pytest.mark.e2e]

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tail(path: Path, lines: int = 40) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return "(no log)"


def make_or_skip(target: str, what: str) -> None:
    """Run ``make <target>``; skip the test, saying why, when it cannot install ``what`` here."""
    if shutil.which("make") is None:
        pytest.skip(f"`make {target}` installs {what}, and this machine has no make")
    res = subprocess.run(["make", "-C", str(ROOT), target], capture_output=True, text=True, timeout=1800)
    if res.returncode != 0:
        lines = [ln for ln in (res.stderr + res.stdout).splitlines() if ln.strip()][-4:]
        pytest.skip(f"`make {target}` could not install {what} (exit {res.returncode}): " + " | ".join(lines))


def stop_group(proc: subprocess.Popen, grace: float = 30) -> None:
    """End a process started with ``start_new_session=True`` and everything it started."""
    if proc.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)


@contextlib.contextmanager
def make_server(backend: str, tmp: Path) -> Iterator[str]:
    """``make server`` on ``backend`` with its own port and artifacts root; yields its URI."""
    port = free_port()
    log = tmp / "server.log"
    with open(log, "w") as out:
        proc = subprocess.Popen(
            [
                "make",
                "-C",
                str(ROOT),
                "server",
                f"SERVER_BACKEND={backend}",
                f"SERVER_PORT={port}",
                f"SERVER_ARTIFACTS={tmp / 'server-artifacts'}",
            ],
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
    uri = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + 600  # `make server` first reinstalls .venv when pyproject.toml changed
        while True:
            try:
                with urllib.request.urlopen(f"{uri}/health", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None:
                pytest.fail(f"`make server` exited with {proc.returncode} before /health answered:\n{tail(log)}")
            if time.time() > deadline:
                pytest.fail(f"`make server` did not answer /health within 600 s:\n{tail(log)}")
            time.sleep(0.5)
        yield uri
    finally:
        stop_group(proc)


def sweep(tmp: Path, *args: str, env: dict | None = None, timeout: float = 1800) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "atmexp", "-m", f"hydra.sweep.dir={tmp / 'sweep'}", *args]
    return subprocess.run(
        cmd,
        cwd=tmp,
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
    )


def parent_and_children(uri: str):
    """The store's one sweep parent and its children (asserting there is exactly one parent)."""
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name("atmexp")
    assert exp is not None, f"no experiment 'atmexp' in {uri}"
    runs = client.search_runs([exp.experiment_id], max_results=1000)
    parents = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    assert len(parents) == 1, [r.data.tags.get("atmexp.role") for r in runs]
    (parent,) = parents
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert len(runs) == 1 + len(kids), "a run of the sweep is no child of its parent"
    return parent, kids


# ---------------------------------------------------------------- PostgreSQL


class Postgres:
    """A throwaway PostgreSQL cluster (Debian's binaries) on 127.0.0.1, run as the ``postgres``
    system user when we are root (PostgreSQL refuses to run as root)."""

    def __init__(self, bindir: Path):
        self.bindir = bindir
        self.port = free_port()
        self.password = secrets.token_hex(12)
        self.as_postgres = os.geteuid() == 0
        self.base = Path(tempfile.mkdtemp(prefix="atmexp-pg-"))
        if self.as_postgres:
            pw = pwd.getpwnam("postgres")
            os.chown(self.base, pw.pw_uid, pw.pw_gid)
        self.data = self.base / "data"
        self.log = self.base / "postgres.log"
        self.uri = f"postgresql://mlflow:{self.password}@127.0.0.1:{self.port}/mlflow"

    def run(self, tool: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
        kw = dict(user="postgres", group="postgres", extra_groups=[]) if self.as_postgres else {}
        res = subprocess.run(
            [str(self.bindir / tool), *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd=self.base,
            stdin=subprocess.DEVNULL,
            env={"PATH": os.environ.get("PATH", ""), "HOME": str(self.base), "LC_ALL": "C"},
            **kw,
        )
        if res.returncode != 0:
            raise RuntimeError(
                f"{tool} {' '.join(args)} exited with {res.returncode}:\n{res.stderr}{res.stdout}\n{tail(self.log)}"
            )
        return res

    def start(self) -> None:
        self.run(
            "initdb",
            "-D",
            str(self.data),
            "-U",
            "postgres",
            "--auth-local=trust",
            "--auth-host=scram-sha-256",
            "-E",
            "UTF8",
            "--locale=C",
            "--no-sync",
        )
        opts = f"-c listen_addresses=127.0.0.1 -c port={self.port} -c unix_socket_directories={self.base} -c fsync=off"
        self.run("pg_ctl", "-D", str(self.data), "-l", str(self.log), "-o", opts, "-w", "-t", "60", "start")
        self.sql("postgres", f"CREATE ROLE mlflow LOGIN PASSWORD '{self.password}'")
        self.sql("postgres", "CREATE DATABASE mlflow OWNER mlflow")

    def sql(self, db: str, query: str) -> list[list[str]]:
        """Rows of ``query`` as the superuser, over the cluster's own socket."""
        res = self.run(
            "psql",
            "-h",
            str(self.base),
            "-p",
            str(self.port),
            "-U",
            "postgres",
            "-d",
            db,
            "-v",
            "ON_ERROR_STOP=1",
            "-X",
            "-q",
            "-t",
            "-A",
            "-F",
            "|",
            "-c",
            query,
        )
        return [line.split("|") for line in res.stdout.splitlines() if line]

    def stop(self) -> None:
        try:
            if (self.data / "postmaster.pid").exists():
                self.run("pg_ctl", "-D", str(self.data), "-m", "fast", "-w", "-t", "60", "stop")
        except (RuntimeError, subprocess.TimeoutExpired):
            pid_file = self.data / "postmaster.pid"
            with contextlib.suppress(OSError, ValueError, ProcessLookupError):
                os.kill(int(pid_file.read_text().split()[0]), signal.SIGKILL)  # our postmaster, by its id
        finally:
            shutil.rmtree(self.base, ignore_errors=True)


def postgres_bindir() -> Path | None:
    found = [p.parent for p in Path("/usr/lib/postgresql").glob("*/bin/pg_ctl")]
    found.sort(key=lambda p: int(p.parent.name) if p.parent.name.isdigit() else 0)
    return found[-1] if found else None


@pytest.fixture
def postgres() -> Iterator[Postgres]:
    if postgres_bindir() is None:
        if shutil.which("apt-get") is None:
            pytest.skip("PostgreSQL is not installed and this machine has no apt-get to install Debian's package")
        if os.geteuid() != 0:
            pytest.skip(f"PostgreSQL is not installed and apt-get needs root (running as uid {os.geteuid()})")
    make_or_skip("postgres", "PostgreSQL and psycopg2")
    bindir = postgres_bindir()
    if bindir is None:
        pytest.skip("`make postgres` succeeded but no /usr/lib/postgresql/*/bin/pg_ctl exists")
    if os.geteuid() == 0:
        try:
            pwd.getpwnam("postgres")
        except KeyError:
            pytest.skip("running as root and there is no 'postgres' system user to run PostgreSQL as")
    pg = Postgres(bindir)
    try:
        pg.start()
        yield pg
    finally:
        pg.stop()


def test_make_server_on_postgresql_records_a_twenty_job_sweep(tmp_path, postgres):
    with make_server(postgres.uri, tmp_path) as uri:
        res = sweep(
            tmp_path,
            "tracking=server",
            f"tracking.uri={uri}",
            *QUICK,
            "solver.seed=range(0,20)",
            "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2",
        )
        assert res.returncode == 0, res.stderr[-3000:]
        parent, kids = parent_and_children(uri)
        assert parent.info.status == "FINISHED"
        assert len(kids) == 20 and all(k.info.status == "FINISHED" for k in kids)
        assert sorted(int(k.data.params["solver.seed"]) for k in kids) == list(range(20))
        assert "instance.json" in {a.path for a in MlflowClient(uri).list_artifacts(kids[0].info.run_id)}

    # The same store read straight from PostgreSQL, once through MLflow and once in SQL.
    direct_parent, direct_kids = parent_and_children(postgres.uri)
    assert direct_parent.info.run_id == parent.info.run_id
    assert {k.info.run_id for k in direct_kids} == {k.info.run_id for k in kids}
    assert postgres.sql("mlflow", "SELECT status, count(*) FROM runs GROUP BY status") == [["FINISHED", "21"]]
    children = postgres.sql(
        "mlflow", f"SELECT count(*) FROM tags WHERE key = 'mlflow.parentRunId' AND value = '{parent.info.run_id}'"
    )
    assert children == [["20"]]


# ---------------------------------------------------------------- Ray


@pytest.fixture
def ray_cluster() -> Iterator[dict]:
    """A Ray head on 127.0.0.1 (``ray start --head --block``) with its own ports and temporary
    folder; yields its address and folder. Stopping it stops only this cluster."""
    make_or_skip("ray", "Ray")
    ray = Path(sys.executable).with_name("ray")
    probe = subprocess.run(
        [sys.executable, "-c", "import ray, hydra_plugins.hydra_ray_launcher"], capture_output=True, text=True
    )
    if probe.returncode != 0 or not ray.exists():
        pytest.skip(
            f"Ray is not importable by {sys.executable} after `make ray` (which installs into "
            f"{ROOT / '.venv'}): {probe.stderr.strip().splitlines()[-1:] or 'no ray script'}"
        )
    # Ray's socket paths must stay under 108 bytes: a short folder of its own in /tmp.
    temp = Path(tempfile.mkdtemp(prefix="atmexp-ray-", dir="/tmp"))
    port = free_port()
    ports = {
        flag: free_port()
        for flag in (
            "--ray-client-server-port",
            "--node-manager-port",
            "--object-manager-port",
            "--metrics-export-port",
            "--dashboard-agent-listen-port",
            "--dashboard-agent-grpc-port",
            "--runtime-env-agent-port",
        )
    }
    base = 20000 + secrets.randbelow(20000)
    log = temp / "ray-start.log"
    # Ray asks for a token by default (token authentication): one of this cluster's own, given
    # to the head and to the sweep that joins it. No usage stats leave the machine.
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "RAY_AUTH_TOKEN": secrets.token_hex(32)}
    with open(log, "w") as out:
        proc = subprocess.Popen(
            [
                str(ray),
                "start",
                "--head",
                "--block",
                "--node-ip-address=127.0.0.1",
                f"--port={port}",
                f"--temp-dir={temp}",
                "--num-cpus=2",
                "--include-dashboard=false",
                "--disable-usage-stats",
                f"--min-worker-port={base}",
                f"--max-worker-port={base + 200}",
                *(f"{flag}={p}" for flag, p in ports.items()),
            ],
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
            cwd=temp,
            env=env,
        )
    try:
        deadline = time.time() + 180
        while "Ray runtime started" not in log.read_text(errors="replace"):
            if proc.poll() is not None:
                pytest.fail(f"`ray start --head` exited with {proc.returncode}:\n{tail(log)}")
            if time.time() > deadline:
                pytest.fail(f"`ray start --head` did not start within 180 s:\n{tail(log)}")
            time.sleep(0.5)
        yield {"address": f"127.0.0.1:{port}", "temp": temp, "env": env}
    finally:
        stop_group(proc, grace=60)
        shutil.rmtree(temp, ignore_errors=True)


def test_ray_sweep_runs_every_job_on_the_cluster_as_a_child_run(tmp_path, ray_cluster):
    with make_server(f"sqlite:///{tmp_path / 'server.db'}", tmp_path) as uri:
        # Two jobs at a time on the head's two CPUs; RAY_ADDRESS is how `address: auto` finds it.
        res = sweep(
            tmp_path,
            "hydra/launcher=atmexp_ray",
            "hydra.launcher.ray.remote.num_cpus=1",
            "tracking=server",
            f"tracking.uri={uri}",
            *QUICK,
            "solver.seed=0,1,2,3",
            env={**ray_cluster["env"], "RAY_ADDRESS": ray_cluster["address"]},
        )
        assert res.returncode == 0, res.stderr[-3000:]
        parent, kids = parent_and_children(uri)
        assert parent.info.status == "FINISHED"
        assert len(kids) == 4 and all(k.info.status == "FINISHED" for k in kids)
        assert sorted(int(k.data.params["solver.seed"]) for k in kids) == [0, 1, 2, 3]
    # Each job ran in a worker of this cluster: its log there names its run.
    worker_logs = "".join(p.read_text(errors="replace") for p in ray_cluster["temp"].glob("session_*/logs/worker-*"))
    assert all(f"run {k.info.run_id} FINISHED" in worker_logs for k in kids), res.stdout[-3000:]
