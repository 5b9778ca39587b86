"""The ``schedule`` config group: the anneal schedule of a QPU-shaped solver, one
:class:`Schedule` per kind, registered in :data:`SCHEDULES` (docs/qpu.md, "Anneal schedules").

A kind builds the points (t µs, s) of the piecewise-linear s(t) from its config and the solver's
anneal time T (``solver.anneal_time_us``, the time of a full 0 → 1 ramp): ``linear`` is
(0, 0), (T, 1), sent as ``annealing_time`` alone; ``pause``, ``quench``, ``reverse`` and
``custom`` are sent as ``anneal_schedule``. :func:`check_on` applies the validator
(:mod:`atmexp.schedules.validate`) with a solver's limits and names the config key a broken rule
points at. A schedule that starts at s = 1 is a reverse anneal: it needs an initial state, from the
source ``initial_state`` names (the pipeline's ``exact``, ``sa``, ``steepest_descent`` or ``run``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from atmexp.errors import UserError
from atmexp.registry import Registry
from atmexp.schedules.validate import ScheduleError, check_schedule, schedule_duration

SCHEDULES = Registry("schedule", key="schedule.kind", packages=("atmexp.schedules",))

Points = list[tuple[float, float]]


@dataclass
class ScheduleConfig:
    """``kind``: the schedule's name in :data:`SCHEDULES`."""

    kind: str = "linear"


class Schedule:
    """One kind of schedule. Subclasses set ``Config`` and :meth:`points`; ``blame`` maps a
    validator rule to the config key it points at (default: ``default_key``)."""

    name: ClassVar[str]
    Config: ClassVar[type] = ScheduleConfig
    blame: ClassVar[dict[str, str]] = {}
    default_key: ClassVar[str] = "kind"

    @classmethod
    def check(cls, cfg, root) -> None:
        """The kind's own rules on its keys; raise :class:`UserError` naming the key."""

    @classmethod
    def points(cls, cfg, *, anneal_time_us: float) -> Points:
        raise NotImplementedError

    @classmethod
    def sends_schedule(cls, cfg) -> bool:
        """Whether the device gets ``anneal_schedule`` (else ``annealing_time`` alone)."""
        return True


def kind_of(cfg) -> type[Schedule]:
    return SCHEDULES.get(getattr(cfg, "kind", "linear"))


def build(cfg, *, anneal_time_us: float) -> Points:
    """The points of the schedule ``cfg`` for an anneal time of ``anneal_time_us``."""
    return [
        (round(float(t), 9), round(float(s), 9)) for t, s in kind_of(cfg).points(cfg, anneal_time_us=anneal_time_us)
    ]


def is_reverse(points: Points) -> bool:
    """A schedule that starts at s = 1 anneals in reverse (docs/qpu.md)."""
    return bool(points) and points[0][1] == 1


def is_linear(cfg) -> bool:
    """True for no schedule or one sent as ``annealing_time`` alone."""
    return cfg is None or not kind_of(cfg).sends_schedule(cfg)


def check_on(cfg, *, anneal_time_us: float, properties: Mapping[str, Any], solver: str) -> Points:
    """The schedule's points, validated against ``properties`` (the solver's); a broken rule is a
    one-line :class:`UserError` naming ``schedule.<key>``, the rule and the solver."""
    kind = kind_of(cfg)
    pts = build(cfg, anneal_time_us=anneal_time_us)
    try:
        check_schedule(pts, properties=properties, initial_state=is_reverse(pts))
    except ScheduleError as exc:
        key = kind.blame.get(exc.rule, kind.default_key)
        value = getattr(cfg, key, None)
        shown = f"{key}={_show(value)}" if value is not None else key
        raise UserError(
            f"schedule.{shown}: the {kind.name} schedule {_show(pts)} (solver.anneal_time_us={anneal_time_us:g}) "
            f"breaks the rule {exc.rule} on {solver}: {exc.detail}"
        ) from None
    return pts


def describe(points: Points) -> dict[str, Any]:
    """What a run records of its schedule: the points and the total time (µs)."""
    return {"points": [[t, s] for t, s in points], "duration_us": schedule_duration(points)}


def unit_interval(key: str, value: float) -> None:
    """0 < ``value`` < 1, else a :class:`UserError` naming ``schedule.<key>``."""
    if not 0 < value < 1:
        raise UserError(f"schedule.{key}={value} must be in (0, 1)")


def at_least(key: str, value: float, low: float, *, strict: bool) -> None:
    """``value`` > ``low`` (``strict``) or ≥ ``low``, else a :class:`UserError` naming ``schedule.<key>``."""
    if (value <= low) if strict else (value < low):
        raise UserError(f"schedule.{key}={value} must be {'>' if strict else '>='} {low:g}")


def _show(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)
