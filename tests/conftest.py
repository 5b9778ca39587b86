"""Shared fixtures: Hydra composition in-process, and the real CLI in a temp dir with a real store."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from mlflow.tracking import MlflowClient

from atmexp.config import config_dir, register_configs, register_resolvers

ROOT = Path(__file__).resolve().parents[1]

# Fast settings for end-to-end runs: the pipeline is the same, only smaller.
FAST = [
    "solver.num_reads=200",
    "embedding.tries=2",
    "embedding.timeout_s=20",
    "metrics.bootstrap_resamples=200",
]


# Tests that start a process of their own (the CLI or the Solver API service), marked ``e2e``:
# by the fixtures they use, or by a module-level ``pytestmark`` where they build the command.
_E2E_FIXTURES = {"cli", "module_cli", "sapi"}


def pytest_collection_modifyitems(items):
    for item in items:
        if _E2E_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.e2e)


@pytest.fixture
def compose_cfg():
    register_configs()
    register_resolvers()

    def _compose(overrides: list[str] | None = None):
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            return compose(config_name="config", overrides=overrides or [])

    yield _compose
    GlobalHydra.instance().clear()


def one_line_error(res: subprocess.CompletedProcess, *needles: str) -> str:
    """The one ``atmexp: error:`` line of a user error (exit 2, no traceback), holding ``needles``."""
    assert res.returncode == 2, res.stderr[-3000:]
    errors = [line for line in (res.stdout + res.stderr).splitlines() if line.startswith("atmexp: error:")]
    assert len(errors) == 1 and "Traceback" not in res.stderr, res.stderr[-3000:]
    for needle in needles:
        assert needle in errors[0], errors[0]
    return errors[0]


class Cli:
    """Runs ``python -m atmexp`` with its own store and output folders under ``tmp``."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.uri = f"sqlite:///{tmp / 'mlflow.db'}"
        #: Extra environment variables of every command (e.g. a Solver API endpoint and token).
        self.env: dict[str, str] = {}

    def __call__(self, *args: str, multirun: bool = False, timeout: float = 600) -> subprocess.CompletedProcess:
        dirs = [f"hydra.sweep.dir={self.tmp / 'multirun'}"] if multirun else [f"hydra.run.dir={self.tmp / 'run'}"]
        cmd = [sys.executable, "-m", "atmexp", *(["-m"] if multirun else []), f"tracking.uri={self.uri}", *dirs, *args]
        env = {**os.environ, "PYTHONUNBUFFERED": "1", **self.env}
        return subprocess.run(cmd, cwd=self.tmp, capture_output=True, text=True, timeout=timeout, env=env)

    def client(self) -> MlflowClient:
        return MlflowClient(self.uri)

    def runs(self, experiment: str = "atmexp"):
        client = self.client()
        exp = client.get_experiment_by_name(experiment)
        return [] if exp is None else client.search_runs([exp.experiment_id], max_results=1000)


@pytest.fixture
def cli(tmp_path: Path) -> Cli:
    return Cli(tmp_path)


@pytest.fixture(scope="module")
def module_cli(tmp_path_factory) -> Cli:
    """One CLI and store for a module's tests that read the same expensive runs."""
    return Cli(tmp_path_factory.mktemp("cli"))


class SapiService:
    """``python -m atmexp.sapi`` on a free port, in its own process, as a user starts it."""

    def __init__(self, tmp: Path, *args: str, token: str = "test-token"):
        self.token = token
        self.log = tmp / f"sapi-{os.getpid()}-{id(self)}.log"
        cmd = [sys.executable, "-m", "atmexp.sapi", "--port", "0", "--token", token, "--log-level", "warning", *args]
        with open(self.log, "w") as out:
            self.proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 120
        while True:
            text = self.log.read_text()
            match = re.search(r"at (http://\S+/sapi/v2/)", text)
            if match:
                self.endpoint = match.group(1)
                break
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"the Solver API service did not start:\n{text}")
            time.sleep(0.1)

    def env(self, cache: Path) -> dict[str, str]:
        """The Ocean environment that points a client at this service."""
        return {
            "DWAVE_API_ENDPOINT": self.endpoint,
            "DWAVE_API_TOKEN": self.token,
            "DWAVE_CACHE_HOME": str(cache),
            "DWAVE_CONFIG_FILE": "",
            "DWAVE_API_SOLVER": "",
            "DWAVE_PROFILE": "",
        }

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


@pytest.fixture(scope="module")
def sapi(tmp_path_factory):
    """One service with every emulated solver for a module's tests."""
    service = SapiService(tmp_path_factory.mktemp("sapi"))
    yield service
    service.stop()
