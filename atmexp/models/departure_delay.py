r"""The study's model: one departure delay d_i ∈ {0, Δ_d, …, d_max} per flight (docs/model.md §2–4).

.. math::  \min \sum_i d_i \quad\text{s.t.}\quad d_i - d_j \notin B_k \text{ for every conflict } k = (i, j).

The problem is the instance itself, so its QUBO, exact optimum and numbers are the study's (and
atmexp's before models existed). Every flight keeps its delay along its path: D_{i,k} = d_i.
"""

from __future__ import annotations

from atmexp.instances.instance import Instance
from atmexp.models import MODELS, ModelConfig
from atmexp.models.problem import Resolution, remaining_conflicts
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN


def off_grid(values: dict, grid: DelayGrid) -> list[str]:
    """What in ``values`` (minutes by key) is not on the delay grid."""
    return [f"{key}: {v} min is not on the grid" for key, v in values.items() if v not in set(grid.values)]


@MODELS.register("departure_delay")
class DepartureDelay:
    Config = ModelConfig

    def build(
        self, instance: Instance, grid: DelayGrid, cfg, *, delta_t: int = DELTA_T_MIN, dataset=None, cache=None
    ) -> Instance:
        return instance

    def resolution(self, problem: Instance, values: dict[int, int]) -> Resolution:
        at = {(f, k): values[f] for k, pair in enumerate(problem.conflicts) for f in pair}
        return Resolution(
            departure=dict(values),
            at_conflict=at,
            arrival_delay=dict(values),
            manoeuvres=0,
            total_delay=float(sum(values.values())),
        )

    def check_resolution(
        self, instance: Instance, grid: DelayGrid, res: Resolution, cfg, *, delta_t: int = DELTA_T_MIN, problem=None
    ) -> list[str]:
        wrong = off_grid(res.departure, grid)
        wrong += [
            f"conflict {k} {instance.conflicts[k]} is real"
            for k in remaining_conflicts(instance, res.at_conflict, delta_t=delta_t)
        ]
        return wrong
