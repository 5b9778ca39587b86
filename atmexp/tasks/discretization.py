"""task=discretization: how the delay grid changes the optimum (the study's Figs. 8–10), exactly.

- ``grid``: the configured instance's minimum total delay for every (Δ_d, d_max) with Δ_d | d_max,
  beside its unbounded (continuous) optimum tdc_min and d0_max (Fig. 8, top);
- ``d0max``: tdc_min and d0_max of every non-trivial component at d_max = 18 (Fig. 8, bottom);
- ``i60``: every non-trivial component at d_max = 60 for the study's ICM grid of Δ_d (Figs. 9–10),
  where the study's heuristic stopped at 12 flights.

Every optimum is proven by RC2 (the status is in the tables); conflicts keep both Δ_min and
Δ_max, so the study's CP slip (Δ_min used for Δ_max) is not repeated.
"""

from __future__ import annotations

import logging
import tempfile
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from atmexp.cache import DiskCache
from atmexp.conflicts.dataset import dataset_conflicts
from atmexp.data.datasets import require_file
from atmexp.errors import UserError, check_choice, not_allowed
from atmexp.exact import d0_max, solve_delays, unbounded_optimum
from atmexp.instances.graph import components
from atmexp.instances.sources import make_instance
from atmexp.metrics.aggregate import to_csv
from atmexp.models import DEFAULT_MODEL, config_model_name
from atmexp.progress import progress
from atmexp.qubo.model import DelayGrid
from atmexp.tasks import TASKS
from atmexp.tasks.inputs import log_instance

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)

PARTS: tuple[str, ...] = ("grid", "d0max", "i60")


@dataclass
class DiscretizationTaskConfig:
    """The study's discretisation study (Figs. 8–10) with exact optima; ``parts`` ⊆ grid, d0max, i60.

    grid: minimum total delay of the configured instance for every Δ_d in ``delay_steps`` that
    divides a d_max in ``max_delays``; d0max: tdc_min and d0_max of every non-trivial component at
    d_max = ``d0max_instances_max_delay``; i60: every component at d_max = ``i60_max_delay`` for
    Δ_d in ``i60_delay_steps``. Exact solves run over ``workers`` processes, ``timeout_s`` each.
    ``study_slip``: solve the study's own model instead, Δ_min for Δ_max
    (:meth:`~atmexp.instances.instance.Instance.with_study_slip`; docs/model.md slip 6), tagged on the
    run as not the correct model: it tells whether a finding such as "d0_max ≤ 6" is the traffic's
    or the slip's.
    """

    name: str = "discretization"
    parts: list[str] = field(default_factory=lambda: list(PARTS))
    delay_steps: list[int] = field(default_factory=lambda: [1, 2, 3, 6, 9, 18])
    max_delays: list[int] = field(default_factory=lambda: [3, 6, 9, 12, 18, 24, 36])
    d0max_instances_max_delay: int = 18
    i60_max_delay: int = 60
    i60_delay_steps: list[int] = field(default_factory=lambda: [1, 4, 12, 20, 30, 60])
    workers: int = 2
    timeout_s: float = 600.0
    study_slip: bool = False


def check(cfg, root) -> None:
    model = config_model_name(root)
    if model != DEFAULT_MODEL:
        raise UserError(
            f"task=discretization studies departure delays (the study's Figs. 8–10); "
            f"{not_allowed('model', model, [DEFAULT_MODEL])}"
        )
    for part in cfg.parts:
        check_choice("task.parts[]", part, PARTS)
    for step in cfg.i60_delay_steps:
        if step < 1 or cfg.i60_max_delay % step:
            raise UserError(f"task.i60_delay_steps: {step} does not divide task.i60_max_delay={cfg.i60_max_delay}")
    if cfg.workers < 1:
        raise UserError(f"task.workers={cfg.workers} must be >= 1")
    if {"d0max", "i60"} & set(cfg.parts):
        require_file(root.dataset)


ICM_LIMIT_FLIGHTS = 12


def _solve(args):
    instance, step, d_max, timeout_s = args
    sol = solve_delays(instance, grid=DelayGrid(delay_step=step, max_delay=d_max), timeout_s=timeout_s)
    return {
        "instance": instance.name,
        "flights": instance.num_flights,
        "conflicts": instance.num_conflicts,
        "delay_step": step,
        "d_max": d_max,
        "status": sol.status,
        "total_delay": sol.total_delay,
        "lower_bound": sol.lower_bound,
        "upper_bound": sol.upper_bound,
        "time_s": sol.time_s,
    }


def _continuous(args):
    instance, timeout_s = args
    d0 = d0_max(instance, timeout_s=timeout_s)
    return {
        "instance": instance.name,
        "flights": instance.num_flights,
        "conflicts": instance.num_conflicts,
        "tdc_min": d0.total_delay,
        "d0_max": d0.d0_max,
        "status": d0.status,
        "time_s": d0.time_s,
    }


def _map(fn, jobs: list, *, workers: int, desc: str) -> list:
    if workers <= 1:
        return [fn(j) for j in progress(jobs, desc=desc, unit="solve")]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(progress(pool.map(fn, jobs), desc=desc, total=len(jobs), unit="solve"))


def _modelled(instance, task):
    """The instance as the task solves it: with the study's slip when ``task.study_slip``."""
    return instance.with_study_slip() if task.study_slip else instance


def _nontrivial(cfg, d_max: int, cache: DiskCache):
    num_flights, conflicts = dataset_conflicts(cfg.dataset, d_max, cache=cache)
    return [
        _modelled(c.instance, cfg.task)
        for c in components(conflicts, num_flights=num_flights, name_prefix=f"{cfg.dataset.name}_")
        if not c.trivial
    ]


@TASKS.register("discretization", schema=DiscretizationTaskConfig, check=check)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    task = cfg.task
    cache = DiskCache(cfg.cache_dir)
    values: dict[str, float] = {}
    if task.study_slip:
        log.warning(
            "task.study_slip=true: solving the study's model (Δ_min for Δ_max, docs/model.md slip 6), "
            "not the correct one"
        )
        rec.set_tags(
            {
                "study_slip": "true",
                "model_note": "the study's Δ_min-for-Δ_max model (docs/model.md slip 6): not the correct model",
            }
        )
    with tempfile.TemporaryDirectory(prefix="atmexp-discretization-") as tmp:
        out = Path(tmp)
        if "grid" in task.parts:
            values.update(_grid_part(cfg, rec, out, cache))
        if "d0max" in task.parts:
            values.update(_d0max_part(cfg, rec, out, cache))
        if "i60" in task.parts:
            values.update(_i60_part(cfg, rec, out, cache))
    rec.log_metrics(values)
    return values


def _grid_part(cfg, rec, out, cache) -> dict[str, float]:
    from atmexp.plots.exact import delay_vs_step

    task = cfg.task
    instance = _modelled(make_instance(cfg.instance, cfg.dataset, cache), task)
    log_instance(rec, cfg, instance)
    jobs = [(instance, s, d, task.timeout_s) for d in task.max_delays for s in task.delay_steps if d % s == 0]
    rows = _map(_solve, jobs, workers=task.workers, desc="grid")
    cont = unbounded_optimum(instance, timeout_s=task.timeout_s)
    d0 = d0_max(instance, timeout_s=task.timeout_s)
    rec.log_text(to_csv(rows), "discretization_grid.csv")
    table: dict[int, dict[int, float]] = {}
    for r in rows:
        if r["status"] == "optimal":
            table.setdefault(r["d_max"], {})[r["delay_step"]] = r["total_delay"]
    png = delay_vs_step(
        table,
        out / "fig08_delay_vs_step.png",
        title=f"{instance.name}: N_f={instance.num_flights}, N_c={instance.num_conflicts} (Fig. 8)",
    )
    rec.log_file(png, "figures")
    log.info("grid: %d solves, tdc_min=%s, d0_max=%s", len(rows), cont.total_delay, d0.d0_max)
    return {
        "num_flights": instance.num_flights,
        "num_conflicts": instance.num_conflicts,
        "tdc_min": cont.total_delay if cont.total_delay is not None else float("nan"),
        "d0_max": d0.d0_max if d0.d0_max is not None else float("nan"),
        "grid_solves_optimal": sum(r["status"] == "optimal" for r in rows),
        "grid_solves_infeasible": sum(r["status"] == "infeasible" for r in rows),
    }


def _d0max_part(cfg, rec, out, cache) -> dict[str, float]:
    from atmexp.plots.exact import d0max_heatmap

    task = cfg.task
    insts = _nontrivial(cfg, task.d0max_instances_max_delay, cache)
    rows = _map(_continuous, [(i, task.timeout_s) for i in insts], workers=task.workers, desc="d0_max")
    rec.log_text(to_csv(rows), "d0max.csv")
    ok = [r for r in rows if r["status"] == "optimal"]
    png = d0max_heatmap(
        [r["flights"] for r in ok],
        [r["conflicts"] for r in ok],
        [r["d0_max"] for r in ok],
        out / "fig08_d0max.png",
        title=f"$d^0_{{max}}$ of the non-trivial components at $d_{{max}}$={task.d0max_instances_max_delay}",
    )
    rec.log_file(png, "figures")
    at_most_6 = sum(r["d0_max"] <= 6 for r in ok)
    log.info("d0max: %d instances, %d proven, %d with d0_max <= 6", len(rows), len(ok), at_most_6)
    return {
        "d0max_instances": len(rows),
        "d0max_proven": len(ok),
        "d0max_le6": at_most_6,
        "d0max_max": max((r["d0_max"] for r in ok), default=float("nan")),
    }


def _i60_part(cfg, rec, out, cache) -> dict[str, float]:
    from atmexp.plots.exact import delay_counts_vs_step

    task = cfg.task
    insts = _nontrivial(cfg, task.i60_max_delay, cache)
    jobs = [(i, s, task.i60_max_delay, task.timeout_s) for i in insts for s in task.i60_delay_steps]
    # Largest first, so the long solves start while the small ones fill the other worker.
    jobs.sort(key=lambda j: -j[0].num_conflicts)
    rows = _map(_solve, jobs, workers=task.workers, desc=f"I_{task.i60_max_delay}")
    rows.sort(key=lambda r: (r["flights"], r["conflicts"], r["instance"], r["delay_step"]))
    rec.log_text(to_csv(rows), "i60.csv")
    ok = [r for r in rows if r["status"] == "optimal"]
    rec.log_file(
        delay_counts_vs_step(
            [(r["delay_step"], r["total_delay"]) for r in ok],
            out / "fig09_delay_vs_step.png",
            title=f"Optimal total delay vs $Δ_d$, $d_{{max}}$={task.i60_max_delay} (Fig. 9)",
            xlabel="$Δ_d$ [min]",
        ),
        "figures",
    )
    rec.log_file(
        delay_counts_vs_step(
            [(r["flights"], r["total_delay"]) for r in ok],
            out / "fig10_delay_vs_flights.png",
            title=f"Optimal total delay vs $N_f$, $d_{{max}}$={task.i60_max_delay} (Fig. 10; "
            f"ICM stopped at {ICM_LIMIT_FLIGHTS} flights)",
            xlabel="$N_f$",
        ),
        "figures",
    )
    largest = max(rows, key=lambda r: (r["flights"], r["conflicts"]), default=None)
    values = {
        "i60_instances": len(insts),
        "i60_solves": len(rows),
        "i60_proven_optimal": len(ok),
        "i60_infeasible": sum(r["status"] == "infeasible" for r in rows),
        "i60_timeouts": sum(r["status"] == "timeout" for r in rows),
        "i60_beyond_icm_limit_proven": sum(r["flights"] > ICM_LIMIT_FLIGHTS for r in ok),
        "i60_max_solve_time_s": max((r["time_s"] for r in rows), default=0.0),
    }
    if largest:
        values["i60_largest_flights"] = largest["flights"]
        values["i60_largest_time_s"] = max(r["time_s"] for r in rows if r["instance"] == largest["instance"])
    log.info(
        "I_%d: %d solves, %d proven optimal, %d timeouts",
        task.i60_max_delay,
        len(rows),
        len(ok),
        values["i60_timeouts"],
    )
    return values
