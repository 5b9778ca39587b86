"""The ``dataset`` config group: a day of trajectories in TrajDataV2 format (plain or .gz).

- ``synthetic_nat`` (the default): the shipped synthetic North Atlantic day and the generator
  settings that made it (``atmexp task=generate_day`` regenerates it bit for bit);
- ``trajdata``: any file in the study's format, e.g. the real NASA day: ``dataset.path=…``.

``on_error``: raise (stop at the first bad row, naming file, line and field) or skip (drop bad
rows and flights, log and record how many). ``cluster_rule``: study | strict (docs/model.md §2), the
clustering's own choice, checked by :func:`atmexp.conflicts.cluster.check_dataset`.
"""

from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass, field
from pathlib import Path

from omegaconf import MISSING, OmegaConf

from atmexp.data.trajdata import ON_ERROR
from atmexp.errors import UserError, check_choice
from atmexp.registry import Registry

log = logging.getLogger(__name__)

DATASETS = Registry("dataset", key="dataset.name")


@dataclass
class DatasetConfig:
    """A TrajDataV2 file at ``path``, read with ``on_error``, clustered with ``cluster_rule``."""

    name: str = "trajdata"
    path: str = MISSING
    on_error: str = "raise"
    cluster_rule: str = "study"


@dataclass
class GeneratorConfig:
    seed: int = 20120729
    num_flights: int = 984


@dataclass
class SyntheticDatasetConfig(DatasetConfig):
    """The shipped synthetic day and the generator settings that made it."""

    name: str = "synthetic_nat"
    generator: GeneratorConfig = field(default_factory=GeneratorConfig)


def _check(cfg, root) -> None:
    check_choice("dataset.on_error", cfg.on_error, ON_ERROR)
    if OmegaConf.is_missing(cfg, "path"):
        raise UserError("dataset.path is required: give dataset.path=/path/to/day.trajdata(.gz)")


@DATASETS.register("trajdata", schema=DatasetConfig, check=_check)
class TrajData:
    """Any TrajDataV2 day."""


@DATASETS.register("synthetic_nat", schema=SyntheticDatasetConfig, check=_check)
class SyntheticNat:
    """The shipped synthetic day."""


def require_file(cfg) -> None:
    """A one-line :class:`UserError` unless ``dataset.path`` is a file (for tasks that read it)."""
    if not Path(cfg.path).is_file():
        hint = " (regenerate it with: atmexp task=generate_day task.output=...)" if cfg.name == "synthetic_nat" else ""
        raise UserError(f"dataset.path={cfg.path!r}: no such file{hint}")


def load_dataset(cfg):
    """The dataset's trajectories and read report; skipped rows are logged, not hidden."""
    from atmexp.data.trajdata import read_trajdata

    traj, report = read_trajdata(cfg.path, on_error=cfg.on_error)
    if report.rows_skipped or report.flights_skipped:
        log.warning("%s: skipped %d rows and %d flights (dataset.on_error=skip)", cfg.path,
                    report.rows_skipped, report.flights_skipped)
    return traj, report


def file_sha256(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
