"""``schedule=pause``: anneal at the standard rate 1/T to s_p, hold s_p for t_p µs, then on to
s = 1 at the same rate (docs/qpu.md, "Anneal schedules"):

    (0, 0), (s_p·T, s_p), (s_p·T + t_p, s_p), (T + t_p, 1),     T = solver.anneal_time_us,

4 points and a total time of T + t_p. With t_p = 0 the pause's second point is left out (as
``schedule=reverse`` leaves out its hold at ``hold_us`` = 0): the linear anneal, sent as an
explicit ``anneal_schedule``, the unpaused baseline of a pause sweep.

>>> from types import SimpleNamespace as NS
>>> PauseSchedule.points(NS(s_p=0.4, t_p=10.0), anneal_time_us=20.0)
[(0.0, 0.0), (8.0, 0.4), (18.0, 0.4), (30.0, 1.0)]
>>> PauseSchedule.points(NS(s_p=0.4, t_p=0.0), anneal_time_us=20.0)
[(0.0, 0.0), (8.0, 0.4), (20.0, 1.0)]
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.schedules import SCHEDULES, Schedule, ScheduleConfig, at_least, unit_interval


@dataclass
class PauseConfig(ScheduleConfig):
    """``s_p``: the anneal fraction of the pause, in (0, 1); ``t_p``: its length, µs (≥ 0; 0: no
    pause, the linear anneal as an explicit schedule)."""

    kind: str = "pause"
    s_p: float = 0.5
    t_p: float = 10.0


@SCHEDULES.register("pause")
class PauseSchedule(Schedule):
    Config = PauseConfig
    blame = {"duration_range": "t_p", "min_time_step": "t_p", "max_points": "kind", "max_slope": "s_p"}
    default_key = "s_p"

    @classmethod
    def check(cls, cfg, root):
        unit_interval("s_p", cfg.s_p)
        at_least("t_p", cfg.t_p, 0.0, strict=False)

    @classmethod
    def points(cls, cfg, *, anneal_time_us):
        T, s_p, t_p = float(anneal_time_us), float(cfg.s_p), float(cfg.t_p)
        held = [(s_p * T + t_p, s_p)] if t_p > 0 else []
        return [(0.0, 0.0), (s_p * T, s_p), *held, (T + t_p, 1.0)]
