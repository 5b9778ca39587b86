"""The ``tracking`` config group: the MLflow store every run is recorded in."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from omegaconf import MISSING, OmegaConf

from atmexp.errors import UserError


@dataclass
class TrackingConfig:
    """MLflow tracking store. ``uri`` defaults to SQLite under ``<project root>/outputs``."""

    uri: str = MISSING
    experiment: str = "atmexp"
    artifact_location: Optional[str] = None
    run_name: Optional[str] = None


def check(cfg, root) -> None:
    if OmegaConf.is_missing(cfg, "uri"):
        raise UserError("tracking.uri is required: give tracking.uri=sqlite:////abs/path/mlflow.db or http://host:port")
    if not cfg.experiment:
        raise UserError("tracking.experiment must be a non-empty name")
