"""``hydra/sweeper=optuna``: a Hydra sweeper that tunes a job's metric with a current Optuna.

Hydra's own ``hydra-optuna-sweeper`` pins ``optuna<3``, whose RDB storage fails on SQLAlchemy 2;
using it would hold all of atmexp (MLflow included) at SQLAlchemy 1.4 and optuna 2.10, so atmexp
ships this small one on a current Optuna (README, "Tuning with Optuna"). The search
itself is in :mod:`._study`, imported only when a sweep starts: Hydra imports this module at every
start-up to discover plugins, and importing Optuna there would slow down every ``atmexp`` command.
"""

# No `from __future__ import annotations`: Hydra's scanner runs this module before it is in
# sys.modules, where @dataclass then fails to resolve string annotations (AttributeError).
import os
import sys
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from hydra.core.config_store import ConfigStore
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig


class Direction(Enum):
    """A typed direction: a wrong one fails while Hydra composes, naming the key and the choices."""

    maximize = "maximize"
    minimize = "minimize"


@dataclass
class OptunaSweeperConf:
    """Ask Optuna's TPE sampler (seeded: the same config asks for the same trials) for ``n_trials``
    trials in batches of ``n_jobs`` and run each batch through Hydra's launcher; a trial's value is
    the metric ``objective`` of the dict its job returns (a failed job: a FAILED trial).

    ``params``: the search space as Hydra sweep overrides: ``interval(a, b)`` (float; int when both
    ends are; ``tag(log, interval(a, b))`` log-uniform), or the values of ``choice(x, y, ...)``,
    ``range(a, b[, step])`` or ``glob(...)`` (categorical); a plain value is fixed. The command
    line's sweeps join it.
    ``storage``: an Optuna RDB URL (``postgresql://...`` for a team); null: ``optuna.db`` beside a
    SQLite tracking store, else in outputs/. ``study_name``: null derives it from the sweep, so
    rerunning the command resumes the study (only the missing COMPLETE trials run) and
    ``+force=true`` starts a new one. ``n_jobs``: null takes ``hydra.launcher.n_jobs``, else 1.
    """

    _target_: str = "hydra_plugins.atmexp_optuna_sweeper.optuna_sweeper.OptunaSweeper"
    objective: str = "success_probability"
    direction: Direction = Direction.maximize
    n_trials: int = 20
    n_jobs: int | None = None
    seed: int = 0
    n_startup_trials: int = 10
    study_name: str | None = None
    storage: str | None = None
    params: dict[str, str] = field(default_factory=dict)


ConfigStore.instance().store(group="hydra/sweeper", name="optuna", node=OptunaSweeperConf, provider="atmexp")


def _fail(key: str, value: Any, allowed: str) -> None:
    from atmexp.errors import UserError

    raise UserError(f"hydra.sweeper.{key}={value!r} is not allowed; allowed values: {allowed}")


class OptunaSweeper(Sweeper):
    """The plugin Hydra instantiates from :class:`OptunaSweeperConf` (options documented there)."""

    def __init__(
        self,
        *,
        objective: str,
        direction: Direction | str,
        n_trials: int,
        n_jobs: int | None,
        seed: int,
        n_startup_trials: int,
        study_name: str | None,
        storage: str | None,
        params: dict[str, str] | None,
    ) -> None:
        direction = getattr(direction, "name", direction)
        if direction not in Direction.__members__:
            _fail("direction", direction, ", ".join(Direction.__members__))
        for key, value, least in (
            ("n_trials", n_trials, 1),
            ("n_jobs", 1 if n_jobs is None else n_jobs, 1),
            ("n_startup_trials", n_startup_trials, 0),
        ):
            if value < least:
                _fail(key, value, f"integers >= {least}")
        self.settings = dict(
            objective=objective,
            direction=direction,
            n_trials=n_trials,
            seed=seed,
            n_startup_trials=n_startup_trials,
            study_name=study_name,
            storage=storage,
        )
        self.n_jobs = n_jobs
        self.params = {str(k): str(v) for k, v in (params or {}).items()}

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config, self.config_loader = config, hydra_context.config_loader
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config
        )

    def sweep(self, arguments: list[str]) -> Any:
        from atmexp.errors import UserError

        from ._study import run_study

        n_jobs = self.n_jobs or int(self.config.hydra.launcher.get("n_jobs") or 1)
        if n_jobs < 1:  # joblib's -1: every core
            n_jobs = os.cpu_count() or 1
        overrides = [f"{k}={v}" for k, v in self.params.items()] + list(arguments)
        try:
            return run_study(
                self.launcher,
                self.config,
                config_loader=self.config_loader,
                overrides=overrides,
                n_jobs=n_jobs,
                **self.settings,
            )
        except UserError as exc:  # like atmexp's own config errors: one line, exit code 2
            print(f"atmexp: error: {exc}", file=sys.stderr)
            sys.exit(2)
