"""``schedule=custom``: the points (t µs, s) as given, ``schedule.points=[[0,0],[10,0.5],[20,1]]``
(docs/qpu.md, "Anneal schedules"). One that starts at s = 1 is a reverse anneal and takes its
initial state as ``schedule=reverse`` does (``initial_state``, ``run_id``, ``reinitialize_state``).

>>> from types import SimpleNamespace as NS
>>> CustomSchedule.points(NS(points=[[0, 0], [10, 0.5], [20, 1]]), anneal_time_us=20.0)
[(0.0, 0.0), (10.0, 0.5), (20.0, 1.0)]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from atmexp.errors import UserError
from atmexp.schedules import SCHEDULES, Schedule
from atmexp.schedules.reverse import InitialStateConfig, check_source


@dataclass
class CustomConfig(InitialStateConfig):
    """``points``: [[t µs, s], …]; the initial state's keys (as ``schedule=reverse``'s,
    :class:`~atmexp.schedules.reverse.InitialStateConfig`) for points that start at s = 1."""

    kind: str = "custom"
    points: list[Any] = field(default_factory=list)


@SCHEDULES.register("custom")
class CustomSchedule(Schedule):
    Config = CustomConfig
    default_key = "points"

    @classmethod
    def check(cls, cfg, root):
        try:
            pts = cls.points(cfg, anneal_time_us=0.0)
        except (TypeError, ValueError):
            raise UserError(
                f"schedule.points={list(cfg.points)} is not a list of pairs [t, s]; e.g. schedule.points=[[0,0],[10,0.5],[20,1]]"
            ) from None
        if pts and pts[0][1] == 1:
            check_source(cfg)

    @classmethod
    def points(cls, cfg, *, anneal_time_us):
        return [(float(t), float(s)) for t, s in cfg.points]
