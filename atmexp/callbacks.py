"""Hydra callbacks: a sweep (``atmexp -m``) is one MLflow parent run.

``on_multirun_start`` runs once in the launching process, before any job: it creates the store and
the experiment (so parallel jobs never race to create a SQLite store) and opens the parent run.
``on_multirun_end`` closes it, counts the children by status and, when any job failed, says so
and exits with code 1 after every job has finished.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from atmexp.fingerprint import NON_RESULT_KEYS
from atmexp.fingerprint import fingerprint
from atmexp.tracking.sweep import close_parent, latest_children, open_parent, read_parent_ref, write_parent_ref

log = logging.getLogger("atmexp")


def _plain(node) -> dict:
    return OmegaConf.to_container(node, resolve=False) if OmegaConf.is_config(node) else dict(node or {})


def sweep_fingerprint(config: DictConfig) -> str:
    """What makes two sweeps "the same command": the base config (minus recording keys), the
    command-line overrides and the sweeper's declared parameters."""
    base = OmegaConf.to_container(config, resolve=False)
    hydra_cfg = base.pop("hydra", {})
    overrides = [
        o for o in hydra_cfg.get("overrides", {}).get("task", [])
        if o.lstrip("+~").split("=", 1)[0].split(".", 1)[0] not in NON_RESULT_KEYS
    ]
    return fingerprint(
        {
            "config": {k: v for k, v in base.items() if k not in NON_RESULT_KEYS},
            "overrides": sorted(overrides),
            "sweeper_params": hydra_cfg.get("sweeper", {}).get("params"),
        }
    )


class MlflowSweepCallback(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        overrides = list(config.hydra.overrides.task)
        trk = config.tracking
        ref, resumed = open_parent(
            trk.uri,
            trk.experiment,
            artifact_location=trk.get("artifact_location"),
            run_name=trk.get("run_name") or f"sweep {sweep_dir.name}",
            tags={"sweep_dir": str(sweep_dir)},
            params={"sweep.overrides": " ".join(overrides) or "(none)", "task.name": config.task.name},
            sweep_fingerprint=sweep_fingerprint(config),
            resume=not config.get("force", False),
        )
        write_parent_ref(sweep_dir, ref)
        log.info("sweep parent run %s in %s%s", ref.run_id, trk.uri, " (resumed)" if resumed else "")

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
        close_parent(ref, tags=tags)
        summary = ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) or "no jobs"
        failed = counts.get("FAILED", 0) + counts.get("KILLED", 0)
        if failed:
            print(f"atmexp: sweep finished with failures: {summary} (parent run {ref.run_id})", file=sys.stderr)
            sys.exit(1)
        log.info("sweep finished: %s (parent run %s)", summary, ref.run_id)
