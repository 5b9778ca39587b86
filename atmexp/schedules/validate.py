"""One validator for an anneal schedule: D-Wave's documented rules, read against a solver's
properties (docs/qpu.md, "Anneal schedules").

A schedule is a list of points (t µs, s), the piecewise-linear s(t) through them. With
``t_min, t_max = annealing_time_range`` and ``P = max_anneal_schedule_points``, the rules, checked
in this order, each named by the :attr:`ScheduleError.rule` it raises:

- ``points``: every point is a pair of finite numbers, and s ∈ [0, 1];
- ``min_points``: at least 2 points;
- ``increasing_time``: t_i < t_{i+1};
- ``min_time_step``: t_{i+1} − t_i ≥ 0.01 µs (the QPU rounds times to 0.01 µs);
- ``forward_start``: a forward schedule (no initial state) starts at (0, 0);
- ``reverse_start``: a reverse schedule (an initial state) starts at (0, 1);
- ``initial_state``: a schedule that starts at s = 1 is reverse, and needs an initial state;
- ``final_s``: the last point has s = 1;
- ``duration_range``: the last point's t lies in [t_min, t_max];
- ``max_points``: at most P points, P + 1 for a reverse schedule;
- ``max_slope``: every |Δs / Δt| ≤ 1 / t_min, up to a relative 1e-9 for rounding (so that a
  slope exactly at the limit, computed in floating point, passes);
- ``fast_anneal``: with ``fast_anneal``, the solver has ``fast_anneal_time_range``, the anneal is
  forward (no initial state) and the schedule is exactly (0, 0), (t, 1) with t in that range; the
  0.01 µs step, ``annealing_time_range`` and the slope rule do not apply to it.

>>> props = {"annealing_time_range": [1.0, 2000.0], "max_anneal_schedule_points": 12}
>>> check_schedule([(0, 0), (10, 0.4), (60, 0.4), (70, 1)], properties=props)
>>> check_schedule([(0, 0), (0.5, 1)], properties=props)
Traceback (most recent call last):
...
atmexp.schedules.validate.ScheduleError: duration_range: the last point's time 0.5 µs is outside annealing_time_range [1.0, 2000.0]
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

#: D-Wave 2000Q's ``max_anneal_schedule_points``, for a solver whose properties lack it.
DEFAULT_MAX_POINTS = 12
#: The QPU's time granularity, µs.
MIN_TIME_STEP_US = 0.01
_STEP_TOLERANCE_US = 1e-9
_SLOPE_TOLERANCE = 1e-9


class ScheduleError(ValueError):
    """A schedule that breaks one rule; ``rule`` names it and the message starts with it."""

    def __init__(self, rule: str, message: str):
        super().__init__(f"{rule}: {message}")
        self.rule = rule
        self.detail = message


def check_schedule(
    schedule: Sequence[tuple[float, float]],
    *,
    properties: Mapping[str, Any],
    initial_state: bool = False,
    fast_anneal: bool = False,
) -> None:
    """Raise :class:`ScheduleError` for the first rule (module docstring) that ``schedule`` breaks
    on a solver with ``properties``; ``initial_state`` says the anneal is reverse."""
    points = _points(schedule)
    if len(points) < 2:
        raise ScheduleError("min_points", f"a schedule needs at least 2 points, it has {len(points)}")
    times = [t for t, _ in points]
    for i, (t0, t1) in enumerate(zip(times, times[1:]), start=1):
        if not t1 > t0:
            raise ScheduleError("increasing_time", f"time must increase, point {i} at t={t1:g} µs follows t={t0:g} µs")
    if fast_anneal:
        _check_fast_anneal(points, properties=properties, initial_state=initial_state)
        return
    for i, (t0, t1) in enumerate(zip(times, times[1:]), start=1):
        if t1 - t0 < MIN_TIME_STEP_US - _STEP_TOLERANCE_US:
            raise ScheduleError(
                "min_time_step", f"points {i - 1} and {i} are {t1 - t0:g} µs apart, less than {MIN_TIME_STEP_US} µs"
            )
    (t_first, s_first), (t_last, s_last) = points[0], points[-1]
    if initial_state:
        if s_first != 1 or t_first != 0:
            raise ScheduleError(
                "reverse_start", f"a reverse schedule starts at (0, 1), this one at ({t_first:g}, {s_first:g})"
            )
    elif s_first == 1:
        raise ScheduleError(
            "initial_state", "a schedule starting at s = 1 is a reverse anneal and needs an initial state"
        )
    elif (t_first, s_first) != (0, 0):
        raise ScheduleError(
            "forward_start", f"a forward schedule starts at (0, 0), this one at ({t_first:g}, {s_first:g})"
        )
    if s_last != 1:
        raise ScheduleError("final_s", f"the last point has s = 1, this one s = {s_last:g}")
    t_min, t_max = _range(properties, "annealing_time_range", "duration_range")
    if not t_min <= t_last <= t_max:
        raise ScheduleError(
            "duration_range",
            f"the last point's time {t_last:g} µs is outside annealing_time_range [{t_min}, {t_max}]",
        )
    max_points = int(properties.get("max_anneal_schedule_points", DEFAULT_MAX_POINTS)) + (1 if initial_state else 0)
    if len(points) > max_points:
        kind = "a reverse schedule" if initial_state else "a schedule"
        raise ScheduleError("max_points", f"{kind} has at most {max_points} points here, this one {len(points)}")
    max_slope = 1.0 / t_min
    for i, ((t0, s0), (t1, s1)) in enumerate(zip(points, points[1:]), start=1):
        slope = abs(s1 - s0) / (t1 - t0)
        if slope > max_slope * (1 + _SLOPE_TOLERANCE):
            raise ScheduleError(
                "max_slope",
                f"the slope {slope:g} /µs between points {i - 1} and {i} exceeds 1 / min(annealing_time_range) "
                f"= {max_slope:g} /µs",
            )


def schedule_duration(schedule: Sequence[tuple[float, float]]) -> float:
    """The schedule's total time, µs: its last point's t."""
    return float(schedule[-1][0])


def _check_fast_anneal(
    points: list[tuple[float, float]], *, properties: Mapping[str, Any], initial_state: bool
) -> None:
    if "fast_anneal_time_range" not in properties:
        raise ScheduleError("fast_anneal", "this solver has no fast_anneal_time_range: it does not fast-anneal")
    if initial_state:
        raise ScheduleError("fast_anneal", "a fast anneal is forward only: no initial state")
    if len(points) != 2 or points[0] != (0, 0) or points[1][1] != 1:
        raise ScheduleError("fast_anneal", f"a fast-anneal schedule is exactly (0, 0), (t, 1), not {points}")
    t_min, t_max = _range(properties, "fast_anneal_time_range", "fast_anneal")
    t = points[1][0]
    if not t_min <= t <= t_max:
        raise ScheduleError(
            "fast_anneal", f"the fast anneal's time {t:g} µs is outside fast_anneal_time_range [{t_min}, {t_max}]"
        )


def _points(schedule: Sequence[Any]) -> list[tuple[float, float]]:
    points = []
    for i, point in enumerate(schedule):
        try:
            t, s = point
            t, s = float(t), float(s)
        except (TypeError, ValueError):
            raise ScheduleError("points", f"point {i} is {point!r}, not a pair (t µs, s)") from None
        if not (math.isfinite(t) and math.isfinite(s)) or not 0 <= s <= 1:
            raise ScheduleError("points", f"point {i} is ({t:g}, {s:g}): t must be finite and s in [0, 1]")
        points.append((t, s))
    return points


def _range(properties: Mapping[str, Any], name: str, rule: str) -> tuple[float, float]:
    try:
        low, high = properties[name]
    except (KeyError, TypeError, ValueError):
        raise ScheduleError(rule, f"the solver's properties have no {name}") from None
    return float(low), float(high)
