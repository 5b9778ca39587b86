"""``schedule=quench``: anneal at the standard rate 1/T to s_q, then quench to s = 1 at
``slope`` (s per µs) (docs/qpu.md, "Anneal schedules"):

    (0, 0), (s_q·T, s_q), (s_q·T + (1 − s_q) / slope, 1),     T = solver.anneal_time_us.

The validator caps ``slope`` at 1 / min(``annealing_time_range``) (1 /µs on a 2000Q).

>>> from types import SimpleNamespace as NS
>>> QuenchSchedule.points(NS(s_q=0.6, slope=0.5), anneal_time_us=20.0)
[(0.0, 0.0), (12.0, 0.6), (12.8, 1.0)]
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.schedules import SCHEDULES, Schedule, ScheduleConfig, at_least, unit_interval


@dataclass
class QuenchConfig(ScheduleConfig):
    """``s_q``: where the quench starts, in (0, 1); ``slope``: its rate ds/dt, per µs (> 0)."""

    kind: str = "quench"
    s_q: float = 0.5
    slope: float = 1.0


@SCHEDULES.register("quench")
class QuenchSchedule(Schedule):
    Config = QuenchConfig
    blame = {"max_slope": "slope", "min_time_step": "slope", "duration_range": "s_q", "max_points": "kind"}
    default_key = "s_q"

    @classmethod
    def check(cls, cfg, root):
        unit_interval("s_q", cfg.s_q)
        at_least("slope", cfg.slope, 0.0, strict=True)

    @classmethod
    def points(cls, cfg, *, anneal_time_us):
        T, s_q, slope = float(anneal_time_us), float(cfg.s_q), float(cfg.slope)
        t_q = s_q * T
        return [(0.0, 0.0), (t_q, s_q), (t_q + (1.0 - s_q) / slope, 1.0)]
