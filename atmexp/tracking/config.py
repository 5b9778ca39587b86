"""The ``tracking`` config group: the MLflow store every run is recorded in."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING, OmegaConf

from atmexp.errors import UserError
from atmexp.tracking.names import DEFAULT_EXPERIMENT


@dataclass
class TrackingConfig:
    """MLflow tracking store. ``uri`` defaults to SQLite under ``<project root>/outputs``.
    ``run_name``: the run's name in the UI, instead of one made of its overrides."""

    uri: str = MISSING
    experiment: str = DEFAULT_EXPERIMENT
    artifact_location: str | None = None
    run_name: str | None = None


def check(cfg, root) -> None:
    if OmegaConf.is_missing(cfg, "uri"):
        raise UserError("tracking.uri is required: give tracking.uri=sqlite:////abs/path/mlflow.db or http://host:port")
    if not cfg.experiment:
        raise UserError("tracking.experiment must be a non-empty name")
