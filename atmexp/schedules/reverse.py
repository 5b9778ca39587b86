"""``schedule=reverse``: start in a classical state at s = 1, anneal back at the standard rate
1/T to s*, hold s* for ``hold_us``, and return to s = 1 at the same rate (docs/qpu.md,
"Anneal schedules"):

    (0, 1), (r, s*), (r + hold, s*), (2r + hold, 1),     r = (1 − s*)·T,  T = solver.anneal_time_us,

(the hold's second point is left out when ``hold_us`` is 0). The initial state is the best read
of the source ``initial_state`` names: ``exact`` (the certified optimum), ``sa`` or
``steepest_descent`` (dwave-samplers on the logical QUBO, seeded by ``solver.seed``) or ``run``
(the samples of the MLflow run ``run_id``); the device gets it on every qubit of each variable's
chain. ``reinitialize_state``: each read starts from it (true) or from the previous read (false).

>>> from types import SimpleNamespace as NS
>>> ReverseSchedule.points(NS(s_star=0.45, hold_us=5.0), anneal_time_us=20.0)
[(0.0, 1.0), (11.0, 0.45), (16.0, 0.45), (27.0, 1.0)]
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.errors import UserError
from atmexp.schedules import SCHEDULES, Schedule, ScheduleConfig, at_least, unit_interval


@dataclass
class InitialStateConfig(ScheduleConfig):
    """The start of a schedule from s = 1 (``reverse``, and ``custom`` points that start there):
    ``reinitialize_state``; ``initial_state``: its source (exact, sa, steepest_descent, run);
    ``run_id``: the MLflow run of ``initial_state=run``."""

    reinitialize_state: bool = True
    initial_state: str = "exact"
    run_id: str | None = None


@dataclass
class ReverseConfig(InitialStateConfig):
    """``s_star``: the turning point s*, in (0, 1); ``hold_us``: the hold at s*, µs (≥ 0); and the
    initial state's keys (:class:`InitialStateConfig`)."""

    kind: str = "reverse"
    s_star: float = 0.5
    hold_us: float = 10.0


@SCHEDULES.register("reverse")
class ReverseSchedule(Schedule):
    Config = ReverseConfig
    blame = {"duration_range": "hold_us", "min_time_step": "hold_us", "max_slope": "s_star", "max_points": "kind"}
    default_key = "s_star"

    @classmethod
    def check(cls, cfg, root):
        unit_interval("s_star", cfg.s_star)
        at_least("hold_us", cfg.hold_us, 0.0, strict=False)
        check_source(cfg)

    @classmethod
    def points(cls, cfg, *, anneal_time_us):
        T, s, hold = float(anneal_time_us), float(cfg.s_star), float(cfg.hold_us)
        r = (1.0 - s) * T
        held = [(r + hold, s)] if hold > 0 else []
        return [(0.0, 1.0), (r, s), *held, (2 * r + hold, 1.0)]


def check_source(cfg) -> None:
    """``initial_state=run`` needs ``run_id``."""
    if getattr(cfg, "initial_state", None) == "run" and not getattr(cfg, "run_id", None):
        raise UserError("schedule.run_id is missing: schedule.initial_state=run takes the state of that MLflow run")
