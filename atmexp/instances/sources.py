"""The ``instance`` config group: where the instance comes from, one option per ``instance.kind``.

- ``component`` (the default): a connected component of the dataset's conflict graph at d_max =
  ``max_delay``, by ``index``, by ``rank`` or nearest to a size (:mod:`atmexp.instances.select`);
- ``random``: a seeded random instance (:mod:`atmexp.instances.generator`);
- ``file``: a file in the study's HDF5 layout (``Instance`` or ``atm-instance``) or atmexp JSON.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from pathlib import Path

from omegaconf import MISSING, OmegaConf

from atmexp.cache import DiskCache
from atmexp.errors import UserError, check_choice
from atmexp.instances.instance import Instance
from atmexp.registry import Registry

log = logging.getLogger(__name__)

INSTANCE_KINDS = Registry("instance kind", key="instance.kind")


def _at_least(key: str, value, low) -> None:
    if value < low:
        raise UserError(f"{key}={value} must be >= {low}")


@dataclass
class RandomInstanceConfig:
    """A seeded random instance: N_f flights, N_c conflicts between random pairs.

    Each conflict gets Δ_min uniform in [−time_window, time_window]; a parallel conflict (with
    probability ``parallel_fraction``) spans Δ_max − Δ_min uniform in [1, max_spread].
    """

    kind: str = "random"
    num_flights: int = 8
    num_conflicts: int = 12
    time_window: int = 12
    max_spread: int = 6
    parallel_fraction: float = 0.3
    connected: bool = True
    seed: int = 0


@INSTANCE_KINDS.register("random")
class RandomSource:
    Config = RandomInstanceConfig

    @staticmethod
    def check(cfg, root) -> None:
        _at_least("instance.num_flights", cfg.num_flights, 2)
        _at_least("instance.num_conflicts", cfg.num_conflicts, 1)
        _at_least("instance.time_window", cfg.time_window, 0)
        _at_least("instance.max_spread", cfg.max_spread, 1)
        if not 0.0 <= cfg.parallel_fraction <= 1.0:
            raise UserError(f"instance.parallel_fraction={cfg.parallel_fraction} must be in [0, 1]")
        # Several conflicts may join one pair, so N_c is not bounded by the number of pairs.
        if cfg.connected and cfg.num_conflicts < cfg.num_flights - 1:
            raise UserError(
                f"instance.num_conflicts={cfg.num_conflicts} is too few for a connected instance of "
                f"instance.num_flights={cfg.num_flights}; give at least {cfg.num_flights - 1} "
                "or instance.connected=false"
            )

    @staticmethod
    def make(cfg, dataset, cache: DiskCache | None) -> Instance:
        from atmexp.instances.generator import random_instance

        return random_instance(
            num_flights=cfg.num_flights,
            num_conflicts=cfg.num_conflicts,
            time_window=cfg.time_window,
            max_spread=cfg.max_spread,
            parallel_fraction=cfg.parallel_fraction,
            connected=cfg.connected,
            seed=cfg.seed,
        )


@dataclass
class FileInstanceConfig:
    """An instance file: the study's HDF5 layout (``Instance`` or ``atm-instance``) or JSON."""

    kind: str = "file"
    path: str = MISSING
    format: str = "auto"


@INSTANCE_KINDS.register("file")
class FileSource:
    Config = FileInstanceConfig

    @staticmethod
    def check(cfg, root) -> None:
        from atmexp.instances.load import FILE_FORMATS

        if OmegaConf.is_missing(cfg, "path"):
            raise UserError("instance.path is required: give instance.path=/path/to/instance.h5 (or .json)")
        check_choice("instance.format", cfg.format, FILE_FORMATS)
        if not Path(cfg.path).is_file():
            raise UserError(f"instance.path={cfg.path!r}: no such file")

    @staticmethod
    def make(cfg, dataset, cache: DiskCache | None) -> Instance:
        from atmexp.instances.load import load_instance

        return load_instance(cfg.path, format=cfg.format)


@dataclass
class ComponentInstanceConfig:
    """A connected component of the dataset's conflict graph at d_max = ``max_delay``.

    Chosen by ``index`` (components numbered by ascending (size, sorted flights)); or by ``rank``,
    the rank-th non-trivial component with at most ``max_flights`` flights and ``max_conflicts``
    conflicts (what a sweep over "the instances of I_18" uses); or, when both are null, as the
    non-trivial component nearest to (``num_flights``, ``num_conflicts``).
    """

    kind: str = "component"
    max_delay: int = 18
    index: int | None = None
    rank: int | None = None
    max_flights: int | None = None
    max_conflicts: int | None = None
    num_flights: int | None = None
    num_conflicts: int | None = None


def component_instance(dataset_cfg, instance_cfg, *, cache: DiskCache | None = None):
    """The component of the dataset's conflict graph that ``instance_cfg`` selects."""
    from atmexp.conflicts.dataset import dataset_conflicts
    from atmexp.instances.graph import components
    from atmexp.instances.select import select_component

    num_flights, conflicts = dataset_conflicts(dataset_cfg, instance_cfg.max_delay, cache=cache)
    comps = components(conflicts, num_flights=num_flights, name_prefix=f"{dataset_cfg.name}_")
    comp = select_component(
        comps,
        index=instance_cfg.index,
        rank=getattr(instance_cfg, "rank", None),
        max_flights=getattr(instance_cfg, "max_flights", None),
        max_conflicts=getattr(instance_cfg, "max_conflicts", None),
        num_flights=instance_cfg.num_flights,
        num_conflicts=instance_cfg.num_conflicts,
    )
    log.info(
        "component %d of %d at d_max=%d: %d flights, %d conflicts%s",
        comp.index,
        len(comps),
        comp.max_delay,
        comp.num_flights,
        comp.num_conflicts,
        " (trivial)" if comp.trivial else "",
    )
    return comp


@INSTANCE_KINDS.register("component")
class ComponentSource:
    Config = ComponentInstanceConfig

    @staticmethod
    def check(cfg, root) -> None:
        from atmexp.data.datasets import require_file

        _at_least("instance.max_delay", cfg.max_delay, 0)
        if cfg.index is None and cfg.rank is None and cfg.num_flights is None and cfg.num_conflicts is None:
            raise UserError(
                "instance=component needs instance.index, instance.rank, or instance.num_flights and/or "
                "instance.num_conflicts"
            )
        if cfg.index is not None:
            _at_least("instance.index", cfg.index, 0)
        require_file(root.dataset)

    @staticmethod
    def make(cfg, dataset, cache: DiskCache | None) -> Instance:
        comp = component_instance(dataset, cfg, cache=cache)
        return replace(comp.instance, source=f"{dataset.path} d_max={comp.max_delay} component {comp.index}")


def make_instance(cfg, dataset, cache: DiskCache | None) -> Instance:
    """The instance ``cfg`` (the ``instance`` group) describes."""
    return INSTANCE_KINDS.get(cfg.kind).make(cfg, dataset, cache)
