"""``penalty=from_map``: the smallest valid weights of the instance's validity map in its encoding
(:func:`~atmexp.exact.validity.validity_map`, shared through the stage cache with
``task=validity_map``): the exact switches (λ valid iff above the switch) plus the margin when the
region is a box, checked exactly at that corner; otherwise the valid map point with the smallest
λ_encoding + λ_conflict. With no feasible assignment on the grid no weights are valid, and the
configured ones are kept (said in ``penalty_source``)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from atmexp.errors import UserError
from atmexp.penalties import PENALTY_STRATEGIES


@dataclass(frozen=True)
class MapSettings:
    lambdas: tuple[float, ...]
    refine_steps: int = 6
    workers: int = 1
    timeout_s: float | None = None


def cached_validity_map(
    instance,
    *,
    grid,
    encoding,
    delay_weight: float,
    delay_scale: str,
    settings: MapSettings,
    cache=None,
    progress: bool = False,
):
    """The validity map of ``instance`` in ``encoding``, from the cache when any run computed it."""
    # imported on use: validating a config loads every strategy module, and needs no exact solver
    from atmexp.exact.validity import validity_map

    def compute():
        return validity_map(
            instance,
            grid=grid,
            encoding=encoding,
            lambdas_encoding=settings.lambdas,
            lambdas_conflict=settings.lambdas,
            delay_weight=delay_weight,
            delay_scale=delay_scale,
            refine_steps=settings.refine_steps,
            workers=settings.workers,
            timeout_s=settings.timeout_s,
            progress=progress,
        )

    if cache is None:
        return compute()
    key = {
        "instance": instance.fingerprint,
        "grid": [grid.delay_step, grid.max_delay],
        "delay_weight": delay_weight,
        "delay_scale": delay_scale,
        "lambdas": list(settings.lambdas),
        "refine_steps": settings.refine_steps,
        "encoding": encoding.name,
    }
    return cache.get_or_compute("validity_map", key, compute)[0]


def _valid_at(instance, grid, encoding, weights, e_feas: float, timeout_s) -> bool:
    from atmexp.exact.infeasible import infeasible_minimum
    from atmexp.qubo.model import build_qubo

    m = infeasible_minimum(build_qubo(instance, grid=grid, weights=weights, encoding=encoding), timeout_s=timeout_s)
    return m.status == "optimal" and m.energy > e_feas + 1e-9 * max(1.0, abs(e_feas))


@PENALTY_STRATEGIES.register("from_map")
def from_map(instance, *, grid, encoding, configured, cfg, cache=None):
    settings = MapSettings(lambdas=tuple(cfg.map_lambdas), refine_steps=cfg.map_refine_steps, workers=1)
    vm = cached_validity_map(
        instance,
        grid=grid,
        encoding=encoding,
        delay_weight=configured.delay,
        delay_scale=configured.delay_scale,
        settings=settings,
        cache=cache,
    )
    if vm.status == "infeasible":
        return configured, {"penalty_source": "configured (no feasible assignment on this grid: no valid weights)"}
    step = configured.delay * grid.delay_step / configured.delay_unit(grid)
    if vm.box_shaped and vm.switch_encoding is not None and vm.switch_conflict is not None:
        w = replace(
            configured, encoding=vm.switch_encoding + cfg.margin * step, conflict=vm.switch_conflict + cfg.margin * step
        )
        if _valid_at(instance, grid, encoding, w, vm.feasible_energy, settings.timeout_s):
            return w, {"penalty_source": "validity map: exact switches + margin (box-shaped)"}
    valid = [p for p in vm.points if p.valid]
    if not valid:
        raise UserError("penalty=from_map: the validity map found no valid weights; widen penalty.map_lambdas")
    best = min(valid, key=lambda p: (p.encoding + p.conflict, p.encoding))
    return replace(configured, encoding=best.encoding, conflict=best.conflict), {
        "penalty_source": "validity map: smallest valid point"
    }
