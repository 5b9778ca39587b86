"""The Optuna study behind ``hydra/sweeper=optuna``: search space, ask/tell in batches, the best
trial on the sweep's parent run (``optuna_best.json``, ``best_<objective>``, ``best_<param>``)."""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import optuna
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Transformer
from hydra.core.utils import JobReturn, JobStatus
from omegaconf import DictConfig, OmegaConf
from optuna.distributions import BaseDistribution, CategoricalDistribution, FloatDistribution, IntDistribution
from optuna.trial import TrialState

from atmexp.errors import UserError

log = logging.getLogger(__name__)
SPACES = "interval(a, b), tag(log, interval(a, b)), choice(x, y, ...), range(a, b[, step]) or glob(...)"


def search_space(overrides: list[str], *, config_loader=None) -> tuple[dict[str, BaseDistribution], list[str]]:
    """({key: distribution} of the sweep overrides, the other overrides verbatim); a later
    override of a key replaces an earlier one (the command line wins over ``params``).
    ``config_loader`` expands ``glob(...)`` over a group's options."""
    entries: dict[str, BaseDistribution | str] = {}
    for o in OverridesParser.create(config_loader=config_loader).parse_overrides(overrides):
        key, value = o.get_key_element(), o.value()
        if not o.is_sweep_override():
            entries[key] = o.input_line
        elif o.is_interval_sweep():
            ints = isinstance(value.start, int) and isinstance(value.end, int)
            entries[key] = (IntDistribution if ints else FloatDistribution)(
                value.start, value.end, log="log" in value.tags
            )
        else:  # choice(...), range(...), glob(...): their values, unordered
            entries[key] = CategoricalDistribution(list(o.sweep_iterator(transformer=Transformer.encode)))
    space = {k: v for k, v in entries.items() if isinstance(v, BaseDistribution)}
    return space, [v for v in entries.values() if isinstance(v, str)]


def _override(key: str, value: Any) -> str:
    text = "null" if value is None else str(value).lower() if isinstance(value, bool) else str(value)
    return f"{key}={text}"


def trial_value(ret: JobReturn, objective: str) -> float | None:
    """The job's ``objective`` (its return value's entry, or the value itself when it is a number);
    None when the job failed or gave no number: Optuna records the trial FAILED."""
    if ret.status is JobStatus.FAILED:
        log.warning("job %s raised %r", ret.hydra_cfg.hydra.job.num if ret.hydra_cfg else "?", ret._return_value)
        return None
    out = ret.return_value
    if isinstance(out, Mapping):
        if objective not in out:
            log.warning(
                "the job returned no %r (hydra.sweeper.objective); it returned: %s",
                objective,
                ", ".join(sorted(out)) or "nothing",
            )
        out = out.get(objective)
    try:
        value = float(out)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(value) else value


def default_storage(config: DictConfig) -> str:
    """SQLite ``optuna.db`` beside a SQLite tracking store, else in the project's outputs/."""
    from atmexp.paths import project_root
    from atmexp.tracking.store import sqlite_path

    db = sqlite_path(str(OmegaConf.select(config, "tracking.uri", default="") or ""))
    return f"sqlite:///{(db.parent if db else project_root() / 'outputs') / 'optuna.db'}"


def default_study_name(config: DictConfig, **settings: Any) -> str:
    """The experiment and a fingerprint of the sweep (atmexp's parent-run key), the tracking store
    (two stores in one folder share ``optuna.db``) and the sampler's settings; ``n_trials`` stays
    out, so raising it extends the study."""
    from atmexp.callbacks import sweep_fingerprint
    from atmexp.fingerprint import fingerprint

    uri = OmegaConf.select(config, "tracking.uri", default=None)
    fp = fingerprint({"sweep": sweep_fingerprint(config), "tracking": uri, **settings})
    return f"{OmegaConf.select(config, 'tracking.experiment', default='atmexp')}-{fp[:12]}"


def run_study(
    launcher,
    config: DictConfig,
    *,
    config_loader,
    overrides: list[str],
    objective: str,
    direction: str,
    n_trials: int,
    n_jobs: int,
    seed: int,
    n_startup_trials: int,
    study_name: str | None,
    storage: str | None,
) -> list:
    sweep_dir = Path(config.hydra.sweep.dir)
    sweep_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(config, sweep_dir / "multirun.yaml")
    space, fixed = search_space(overrides, config_loader=config_loader)
    if not space:
        raise UserError(f"hydra.sweeper.params has no search space; give a key one of: {SPACES}")
    name = study_name or default_study_name(
        config, objective=objective, direction=direction, seed=seed, n_startup_trials=n_startup_trials
    )
    if config.get("force", False):  # like the parent run: a forced sweep starts afresh
        name += datetime.now(UTC).strftime("-%Y%m%dT%H%M%S")
    storage = storage or default_storage(config)
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=n_startup_trials)
    study = optuna.create_study(
        storage=storage, study_name=name, direction=direction, sampler=sampler, load_if_exists=True
    )
    todo = n_trials - len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
    log.info("Optuna study %r: %d trial(s) to run of %d, %s %s", name, max(todo, 0), n_trials, direction, objective)
    returns = []
    while todo > 0:
        trials = [study.ask(space) for _ in range(min(n_jobs, todo))]
        for k, trial in enumerate(trials):
            trial.set_user_attr("hydra_job_num", trials[0].number + k)
        batch = [[*fixed, *(_override(k, v) for k, v in t.params.items())] for t in trials]
        results = launcher.launch(batch, initial_job_idx=trials[0].number)
        for trial, ret in zip(trials, results):
            value = trial_value(ret, objective)
            study.tell(trial, value, state=TrialState.FAIL if value is None else TrialState.COMPLETE)
        returns.append(results)
        todo -= len(trials)
        publish(study, config, objective=objective, storage=storage, final=todo <= 0)
    if not returns:  # the study was complete already
        publish(study, config, objective=objective, storage=storage, final=True)
    return returns


def _short(keys: list[str]) -> dict[str, str]:
    last = [k.lstrip("+~").rsplit(".", 1)[-1] for k in keys]
    return {k: s if last.count(s) == 1 else k.lstrip("+~").replace(".", "_") for k, s in zip(keys, last)}


def _row(trial: optuna.trial.FrozenTrial) -> dict:
    return {
        "number": trial.number,
        "state": trial.state.name,
        "value": trial.value,
        "params": trial.params,
        "hydra_job_num": trial.user_attrs.get("hydra_job_num"),
    }


def publish(study: optuna.Study, config: DictConfig, *, objective: str, storage: str, final: bool) -> None:
    """The best so far as metrics of the parent run (step: trials run, so the UI charts the search);
    at the end also ``optuna_best.json`` with every trial, and the log line."""
    from mlflow.tracking import MlflowClient
    from sqlalchemy.engine import make_url

    from atmexp.tracking.run import RunRecorder, finite_or_nan
    from atmexp.tracking.sweep import children, read_parent_ref

    trials = study.get_trials(deepcopy=False)
    done = [t for t in trials if t.state is TrialState.COMPLETE]
    best = study.best_trial if done else None
    if final and best is None:
        log.error("Optuna study %r: no trial COMPLETE of %d", study.study_name, len(trials))
    elif final:
        log.info(
            "Optuna best %s = %.6g at %s (trial %d; %d of %d trials COMPLETE)",
            objective,
            best.value,
            " ".join(_override(k, v) for k, v in best.params.items()),
            best.number,
            len(done),
            len(trials),
        )
    ref = read_parent_ref(Path(config.hydra.sweep.dir))
    if ref is None:  # no atmexp sweep callback: the study and the log are all there is
        return
    rec = RunRecorder(MlflowClient(ref.tracking_uri), ref.run_id)
    if best is not None:
        metrics = {f"best_{objective}": best.value}
        metrics.update(
            {
                f"best_{s}": best.params[k]
                for k, s in _short(list(best.params)).items()
                if isinstance(best.params[k], (int, float)) and not isinstance(best.params[k], bool)
            }
        )
        ran = sum(t.state.is_finished() for t in trials)
        rec.log_metrics({k: finite_or_nan(float(v)) for k, v in metrics.items()}, step=ran)
    if not final:
        return
    summary = {
        "study_name": study.study_name,
        "storage": make_url(storage).render_as_string(hide_password=True),
        "direction": study.direction.name.lower(),
        "objective": objective,
        "best": None,
        "trials": [_row(t) for t in trials],
    }
    if best is not None:
        job = best.user_attrs.get("hydra_job_num")
        runs = children(ref, where=f"tags.`hydra_job_num` = '{job}'", max_results=1)
        summary["best"] = {**_row(best), "run_id": runs[0].info.run_id if runs else None}
    rec.log_json(summary, "optuna_best.json")
    rec.set_tags({"optuna.study_name": study.study_name, "optuna.best_trial": best.number if best else "none"})
