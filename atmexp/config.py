"""The root config, its groups, and the validation that runs before any work.

Each config group in ``conf/`` mirrors a pipeline stage. Its schema (a dataclass) and its rules
live with the stage it configures, and its option names come from that stage's registry
(:mod:`atmexp.registry`): :data:`GROUPS` below only says which stage each group belongs to.

Schemas are stored in Hydra's ConfigStore as root-level configs named ``schema.<group>.<option>``
(``schema.<group>`` for a group whose options share one), and each option's YAML extends its own
(``defaults: [/schema.solver.sa]``). A wrong type or an unknown key therefore fails while Hydra
composes the config; root-level names are not config groups, so schemas appear neither in
``atmexp --help`` nor among Hydra's "Available options". :func:`validate` then checks what types
cannot say (``delay_step`` divides ``max_delay``, names are among those registered, ...) and raises
:class:`~atmexp.errors.UserError` with a one-line message naming the key and the allowed values.

Only this module and ``cli.py`` / ``callbacks.py`` know about Hydra; stages take plain arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from atmexp import penalties
from atmexp.aggregation import check_aggregate
from atmexp.conflicts import cluster
from atmexp.data.datasets import DATASETS
from atmexp.embedding.strategies import EMBEDDING_STRATEGIES, EmbeddingConfig
from atmexp.errors import UserError
from atmexp.instances.sources import INSTANCE_KINDS
from atmexp.metrics import config as metrics_config
from atmexp.models import MODELS, ModelConfig
from atmexp.paths import config_dir, project_root  # noqa: F401  (re-exported)
from atmexp.qubo import encodings, grid
from atmexp.registry import Registry
from atmexp.schedules import SCHEDULES, ScheduleConfig
from atmexp.solvers.base import SOLVERS
from atmexp.tasks import TASKS
from atmexp.tracking import config as tracking_config


@dataclass(frozen=True)
class Group:
    """A config group. Its YAML options choose an entry of ``options`` by the key ``selector``; an
    option's schema is the one it registered, else ``schema``. ``check(cfg, root)`` holds the
    group's own rules; an option's rules run after them."""

    name: str
    selector: str | None = None
    options: Registry | None = None
    schema: type | None = None
    check: Callable | None = None

    def schema_of(self, option: str | None) -> type:
        own = self.options.schema(option) if self.options is not None and option is not None else None
        return own or self.schema

    def schema_name(self, option: str | None) -> str:
        return f"schema.{self.name}" if self.options is None else f"schema.{self.name}.{option}"


GROUPS: tuple[Group, ...] = (
    Group("task", "name", TASKS),
    Group("dataset", "name", DATASETS, check=cluster.check_dataset),
    Group("instance", "kind", INSTANCE_KINDS),
    Group("model", "name", MODELS, schema=ModelConfig),
    Group("discretization", schema=grid.DiscretizationConfig, check=grid.check),
    Group("encoding", "name", encodings.ENCODINGS, schema=encodings.EncodingConfig),
    Group("penalty", "strategy", penalties.PENALTY_STRATEGIES, schema=penalties.PenaltyConfig, check=penalties.check),
    Group("embedding", "strategy", EMBEDDING_STRATEGIES, schema=EmbeddingConfig),
    Group("schedule", "kind", SCHEDULES, schema=ScheduleConfig),
    Group("solver", "name", SOLVERS),
    Group("metrics", schema=metrics_config.MetricsConfig, check=metrics_config.check),
    Group("tracking", schema=tracking_config.TrackingConfig, check=tracking_config.check),
)


@dataclass
class AggregateConfig:
    """How a sweep's parent run aggregates its children (see ``atmexp.aggregation``)."""

    group_by: list[str] = field(default_factory=list)
    metrics: list[str] = field(default_factory=list)
    figure: str | None = None
    options: dict[str, Any] = field(default_factory=dict)


@dataclass
class Config:
    task: Any = MISSING
    dataset: Any = MISSING
    instance: Any = MISSING
    model: Any = MISSING
    discretization: Any = MISSING
    encoding: Any = MISSING
    penalty: Any = MISSING
    embedding: Any = MISSING
    schedule: Any = MISSING
    solver: Any = MISSING
    metrics: Any = MISSING
    tracking: Any = MISSING
    cache_dir: str | None = None
    aggregate: AggregateConfig | None = None


def register_configs() -> None:
    """Store the root schema and every option's schema in Hydra's ConfigStore (idempotent)."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    for group in GROUPS:
        names = group.options.names() if group.options is not None else (None,)
        for option in names:
            cs.store(name=group.schema_name(option), node=group.schema_of(option))


def register_resolvers() -> None:
    if not OmegaConf.has_resolver("project_root"):
        OmegaConf.register_new_resolver("project_root", lambda: str(project_root()))


def validate(cfg: DictConfig) -> None:
    """Semantic checks on a composed config; raises :class:`UserError` on the first violation."""
    for group in GROUPS:
        if group.name not in cfg or OmegaConf.is_missing(cfg, group.name):
            choices = f"; options: {', '.join(group.options.names())}" if group.options is not None else ""
            raise UserError(f"config group {group.name!r} is missing{choices}")
    for group in GROUPS:
        node = cfg[group.name]
        rules = None
        if group.options is not None:
            key = f"{group.name}.{group.selector}"
            option = node[group.selector]
            group.options.check(option, key=key)
            expected = group.schema_of(option)
            composed = OmegaConf.get_type(node)
            if composed is not expected and not (isinstance(composed, type) and issubclass(composed, expected)):
                raise UserError(
                    f"{key}={option!r} does not match the {group.name} options composed; "
                    f"choose it with {group.name}={option}"
                )
            rules = group.options.rules(option)
        if group.check is not None:
            group.check(node, cfg)
        if rules is not None:
            rules(node, cfg)
    check_aggregate(cfg.get("aggregate"))
