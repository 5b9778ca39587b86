"""task=validity_map: where the penalty weights are valid (the study's Fig. 11), per delay step.

For the configured instance and each Δ_d in ``task.delay_steps``: validity over the grid
``penalty.map_lambdas`` × ``penalty.map_lambdas`` (parallel over ``task.workers`` processes),
refined by bisection at the boundary and then exactly. Logs per Δ_d the map (JSON), the boundary,
the thresholds and exact switches, whether the region is box-shaped, the switches in units of
one delay step's energy λ_delay Δ_d / s (the study found them at multiples of Δ_d/d_max), and a PNG.
"""

from __future__ import annotations

import logging
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from atmexp.cache import DiskCache
from atmexp.errors import UserError
from atmexp.instances.sources import make_instance
from atmexp.models import config_model_name
from atmexp.penalties.from_map import MapSettings, cached_validity_map
from atmexp.qubo.model import DelayGrid, PenaltyWeights
from atmexp.tasks import TASKS
from atmexp.tasks.inputs import log_instance
from atmexp.tasks.stages import make_encoding, make_problem

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)


@dataclass
class ValidityMapConfig:
    """Validity of (λ_encoding, λ_conflict) over ``penalty.map_lambdas`` per Δ_d in ``delay_steps``
    (empty: ``discretization.delay_step``), in parallel over ``workers`` processes."""

    name: str = "validity_map"
    delay_steps: list[int] = field(default_factory=list)
    workers: int = 2
    timeout_s: float | None = 600.0


def check(cfg, root) -> None:
    for step in cfg.delay_steps:
        if step < 1 or root.discretization.max_delay % step:
            raise UserError(
                f"task.delay_steps: {step} does not divide discretization.max_delay={root.discretization.max_delay}"
            )
    if cfg.workers < 1:
        raise UserError(f"task.workers={cfg.workers} must be >= 1")


def _map_json(vm) -> dict:
    return {
        "status": vm.status,
        "lambdas_encoding": list(vm.lambdas_encoding),
        "lambdas_conflict": list(vm.lambdas_conflict),
        "valid": [list(r) for r in vm.valid],
        "boundary": [b.__dict__ for b in vm.boundary],
        "feasible_energy": vm.feasible_energy,
        "total_delay": vm.total_delay,
        "threshold_encoding": vm.threshold_encoding,
        "threshold_conflict": vm.threshold_conflict,
        "switch_encoding": vm.switch_encoding,
        "switch_conflict": vm.switch_conflict,
        "box_shaped": vm.box_shaped,
        "delay_step": vm.grid.delay_step,
        "max_delay": vm.grid.max_delay,
        "time_s": vm.time_s,
    }


@TASKS.register("validity_map", schema=ValidityMapConfig, check=check)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    from atmexp.plots.exact import validity_map_figure

    cache = DiskCache(cfg.cache_dir)
    task, pen = cfg.task, cfg.penalty
    encoding = make_encoding(cfg)
    instance = make_instance(cfg.instance, cfg.dataset, cache)
    log_instance(rec, cfg, instance)
    steps = list(task.delay_steps) or [cfg.discretization.delay_step]
    settings = MapSettings(
        lambdas=tuple(pen.map_lambdas),
        refine_steps=pen.map_refine_steps,
        workers=task.workers,
        timeout_s=task.timeout_s,
    )
    values: dict[str, float] = {"num_flights": instance.num_flights, "num_conflicts": instance.num_conflicts}
    on_multiples = []
    with tempfile.TemporaryDirectory(prefix="atmexp-validity-") as tmp:
        for step in steps:
            grid = DelayGrid(delay_step=step, max_delay=cfg.discretization.max_delay)
            vm = cached_validity_map(
                make_problem(instance, cfg, grid),
                grid=grid,
                encoding=encoding,
                delay_weight=pen.delay,
                delay_scale=pen.delay_scale,
                settings=settings,
                cache=cache,
                progress=True,
            )
            quantum = pen.delay * step / PenaltyWeights(delay_scale=pen.delay_scale).delay_unit(grid)
            sfx = f"_dd{step}"
            row = {
                "box_shaped": float(vm.box_shaped) if vm.box_shaped is not None else float("nan"),
                "feasible_energy": vm.feasible_energy,
                "time_map_s": vm.time_s,
            }
            for axis in ("encoding", "conflict"):
                for kind in ("threshold", "switch"):
                    v = getattr(vm, f"{kind}_{axis}")
                    row[f"{kind}_{axis}"] = float("nan") if v is None else v
                sw = getattr(vm, f"switch_{axis}")
                if sw is not None:
                    row[f"switch_{axis}_in_steps"] = sw / quantum
                    on_multiples.append(abs(sw / quantum - round(sw / quantum)) < 1e-6)
            values.update({k + sfx: v for k, v in row.items()})
            if len(steps) == 1:
                values.update(row)
            rec.log_json(_map_json(vm), f"validity_map{sfx}.json")
            png = validity_map_figure(
                vm,
                Path(tmp) / f"validity_map{sfx}.png",
                title=f"{instance.name} ({encoding.name}): N_f={instance.num_flights}, "
                f"N_c={instance.num_conflicts}, Δ_d={step}, d_max={grid.max_delay}",
            )
            rec.log_file(png, "figures")
            log.info(
                "Δ_d=%d: %s, switches (λ_e, λ_c) = (%s, %s), box-shaped %s",
                step,
                vm.status,
                vm.switch_encoding,
                vm.switch_conflict,
                vm.box_shaped,
            )
    rec.set_tags(
        {
            "thresholds_on_step_multiples": str(all(on_multiples)).lower() if on_multiples else "n/a",
            "instance_name": instance.name,
            "encoding": encoding.name,
            "model": config_model_name(cfg),
        }
    )
    rec.log_metrics(values)
    return values
