"""Shared fixtures: Hydra composition in-process, and the real CLI in a temp dir with a real store."""

from __future__ import annotations

import os
import subprocess
import sys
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


class Cli:
    """Runs ``python -m atmexp`` with its own store and output folders under ``tmp``."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.uri = f"sqlite:///{tmp / 'mlflow.db'}"

    def __call__(self, *args: str, multirun: bool = False, timeout: float = 600) -> subprocess.CompletedProcess:
        dirs = [f"hydra.sweep.dir={self.tmp / 'multirun'}"] if multirun else [f"hydra.run.dir={self.tmp / 'run'}"]
        cmd = [sys.executable, "-m", "atmexp", *(["-m"] if multirun else []), f"tracking.uri={self.uri}", *dirs, *args]
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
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
