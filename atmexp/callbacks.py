"""Hydra callbacks: a sweep (``atmexp -m``) is one MLflow parent run.

``on_multirun_start`` runs once in the launching process, before any job: it checks the config's
``aggregate`` node (a figure that does not exist would fail only after the last job), creates the
store and the experiment (so parallel jobs never race to create a SQLite store) and opens the
parent run.
``on_multirun_end`` aggregates the children onto it (:mod:`atmexp.aggregation`: CSVs, the
experiment's figure, and the metrics every parent has), closes it and, when any job failed, says so
and exits with code 1 after every job has finished. The parent is named after the experiment or
the swept overrides (:mod:`atmexp.tracking.names`); the swept keys go to the jobs with the parent's
id, and name each child.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from atmexp.aggregation import check_aggregate, parent_metrics
from atmexp.errors import UserError
from atmexp.fingerprint import NON_RESULT_KEYS, fingerprint
from atmexp.tracking.names import DEFAULT_EXPERIMENT, sweep_run_name, swept_keys
from atmexp.tracking.sweep import close_parent, latest_children, open_parent, read_parent_ref, write_parent_ref

log = logging.getLogger("atmexp")


def _plain(node) -> dict:
    return OmegaConf.to_container(node, resolve=False) if OmegaConf.is_config(node) else dict(node or {})


def _experiment_spelling(override: str) -> str:
    """``experiment=NAME`` spelt ``+experiment=NAME``, as sweeps were recorded before ``experiment``
    became a declared group: the same sweep keeps its fingerprint, so it still resumes.

    >>> _experiment_spelling("experiment=fig14_jf_sweep"), _experiment_spelling("solver.seed=1")
    ('+experiment=fig14_jf_sweep', 'solver.seed=1')
    """
    return "+" + override if override.startswith("experiment=") else override


def sweep_fingerprint(config: DictConfig) -> str:
    """What makes two sweeps "the same command": the base config (minus recording keys), the
    command-line overrides, the sweeper's declared parameters and, for a sweeper other than Hydra's
    basic one, its settings other than n_trials, n_jobs and storage."""
    base = OmegaConf.to_container(config, resolve=False, enum_to_str=True)
    hydra_cfg = base.pop("hydra", {})
    overrides = [
        _experiment_spelling(o)
        for o in hydra_cfg.get("overrides", {}).get("task", [])
        if o.lstrip("+~").split("=", 1)[0].split(".", 1)[0] not in NON_RESULT_KEYS
    ]
    sweeper = dict(hydra_cfg.get("sweeper", {}))
    identity = {
        "config": {k: v for k, v in base.items() if k not in NON_RESULT_KEYS},
        "overrides": sorted(overrides),
        "sweeper_params": sweeper.get("params"),
    }
    if "BasicSweeper" not in str(sweeper.get("_target_", "BasicSweeper")):
        # a searching sweeper's objective and sampler make another sweep; how many trials, how many
        # at once and where the study is kept do not (a larger n_trials extends the same sweep)
        identity["sweeper"] = {k: v for k, v in sweeper.items() if k not in ("params", "n_trials", "n_jobs", "storage")}
    return fingerprint(identity)


class MlflowSweepCallback(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        try:
            check_aggregate(config.get("aggregate"))
        except UserError as exc:  # before the parent run opens: nothing of the sweep is recorded
            print(f"atmexp: error: {exc}", file=sys.stderr)
            sys.exit(2)
        sweep_dir = Path(config.hydra.sweep.dir)
        overrides = list(config.hydra.overrides.task)
        trk = config.tracking
        swept = swept_keys(overrides, _plain(config.hydra.sweeper.get("params")))
        experiment = trk.experiment if trk.experiment != DEFAULT_EXPERIMENT else None
        try:
            ref, resumed = self._open(config, sweep_dir, overrides, swept, experiment)
        except Exception as exc:
            # Hydra only warns about a callback's exception and would run every job unrecorded
            print(
                f"atmexp: error: cannot open the sweep's parent run in tracking.uri={trk.uri}: "
                f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}",
                file=sys.stderr,
            )
            sys.exit(2)
        write_parent_ref(sweep_dir, ref)
        log.info("sweep parent run %s in %s%s", ref.run_id, trk.uri, " (resumed)" if resumed else "")

    @staticmethod
    def _open(config: DictConfig, sweep_dir: Path, overrides: list[str], swept: list[str], experiment: str | None):
        trk = config.tracking
        return open_parent(
            trk.uri,
            trk.experiment,
            artifact_location=trk.get("artifact_location"),
            run_name=trk.get("run_name") or sweep_run_name(overrides, swept=swept, experiment=experiment),
            tags={"sweep_dir": str(sweep_dir)},
            params={"sweep.overrides": " ".join(overrides) or "(none)", "task.name": config.task.name},
            sweep_fingerprint=sweep_fingerprint(config),
            swept=tuple(swept),
            resume=not config.get("force", False),
        )

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        ref = read_parent_ref(Path(config.hydra.sweep.dir))
        if ref is None:
            return
        try:
            from atmexp.aggregation import aggregate_sweep

            agg = config.get("aggregate")
            aggregate_sweep(
                ref,
                aggregate=OmegaConf.to_container(agg, resolve=True) if agg is not None else None,
                overrides=list(config.hydra.overrides.task),
                sweeper_params=_plain(config.hydra.sweeper.get("params")),
            )
        except Exception:  # the sweep's runs are recorded; a failed aggregate must not hide them
            log.exception("aggregating the sweep on its parent run failed")
        latest = latest_children(ref)
        counts: dict[str, int] = {}
        for run in latest:
            counts[run.info.status] = counts.get(run.info.status, 0) + 1
        tags = {f"children_{s.lower()}": str(n) for s, n in counts.items()}
        tags["children"] = str(len(latest))
        close_parent(ref, tags=tags, metrics=parent_metrics(latest))
        summary = ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) or "no jobs"
        failed = counts.get("FAILED", 0) + counts.get("KILLED", 0)
        if failed:
            print(f"atmexp: sweep finished with failures: {summary} (parent run {ref.run_id})", file=sys.stderr)
            sys.exit(1)
        log.info("sweep finished: %s (parent run %s)", summary, ref.run_id)
