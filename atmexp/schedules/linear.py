"""``schedule=linear`` (the default): s(t) = t / T for t ∈ [0, T], T = ``solver.anneal_time_us``;
the device gets ``annealing_time`` alone, as without a schedule (docs/qpu.md, "Anneal schedules").

>>> LinearSchedule.points(None, anneal_time_us=20.0)
[(0.0, 0.0), (20.0, 1.0)]
"""

from __future__ import annotations

from atmexp.schedules import SCHEDULES, Schedule, ScheduleConfig


@SCHEDULES.register("linear")
class LinearSchedule(Schedule):
    Config = ScheduleConfig

    @classmethod
    def points(cls, cfg, *, anneal_time_us):
        return [(0.0, 0.0), (float(anneal_time_us), 1.0)]

    @classmethod
    def sends_schedule(cls, cfg):
        return False
