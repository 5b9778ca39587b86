r"""The unbounded (continuous) delay problem: tdc_min and d0_max (docs/model.md §7).

Continuous delays d_i ∈ [0, d_max] give the same optimum as Δ_d = 1: the conflict k is real iff
L_k < d_i − d_j < R_k with integers L_k = −Δ_t − Δ_max and R_k = Δ_t − Δ_min, and rounding every
delay down keeps a feasible solution feasible (x ≥ y + R ⇒ ⌊x⌋ ≥ ⌊y⌋ + R and x ≤ y + L ⇒
⌊x⌋ ≤ ⌊y⌋ + L for integers L, R) while not raising the total or leaving [0, d_max]. So this module
works on the 1-minute grid: D_H is the Δ_d = 1 optimum with d_max = H, and the unbounded optimum
is D_∞ = min_H D_H ("tdc_min", the study's continuous minimum).

**A finite horizon suffices.** Delays are non-negative, so any solution with some d_i > H has
total ≥ H + 1. Hence, for every H ≥ 0,

.. math::  D_∞ = \min(D_H,\; S_{>H}), \qquad S_{>H} ≥ H + 1,

where S_{>H} is the best total among solutions that use a delay above H. If a feasible solution of
total U is known and H ≥ U − 1, then S_{>H} ≥ U, so D_∞ = min(D_H, U). (This is the bound
"d_i ≤ D_∞ ≤ U for every i" made one step tighter.) A feasible unbounded solution always exists:
placing flights one by one, each at the smallest non-negative integer that none of the placed
neighbours forbids (finitely many bounded intervals), and then lowering flights one at a time to
their smallest compatible value, gives U.

:func:`unbounded_optimum` first solves at the small horizon H_0 = min(U − 1, ``first_horizon``):
if D_{H_0} ≤ H_0 + 1 it is D_∞ already; otherwise U ← min(U, D_{H_0}) and one more solve at
H = U − 1 settles it. A timed-out solve still bounds D_∞ from below by min(LB_H, H + 1).

**d0_max** is the smallest H with D_H = D_∞. D_H is non-increasing in H (a larger grid only adds
values) and never below D_∞, so "D_H = D_∞" is monotone in H and bisection applies, over
[0, max_i d*_i] for an unbounded optimum d* (which is feasible at its own largest delay);
H = 0 means all-zero delays (D_0 = 0 when the instance is trivial, else infeasible = +∞).
A timed-out solve still decides the test when its lower bound exceeds D_∞ (then D_H > D_∞) or its
best assignment reaches D_∞ (then D_H = D_∞).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from atmexp.exact.delay_maxsat import DelaySolution, solve_delays
from atmexp.instances.instance import Instance
from atmexp.qubo.model import DelayGrid
from atmexp.standards import DELTA_T_MIN


@dataclass(frozen=True)
class UnboundedOptimum:
    """The minimum total delay with unbounded non-negative (integer-minute) delays.

    ``total_delay`` is the study's continuous minimum, "tdc_min" (minutes), set when
    ``status == "optimal"``, with an optimal assignment ``delays``. ``lower_bound`` and
    ``upper_bound`` bracket it in every case (equal when optimal); ``horizons`` lists the
    (H, status, D_H or None) solves made.
    """

    status: str  # optimal | timeout
    total_delay: int | None
    delays: dict[int, int] | None
    lower_bound: float
    upper_bound: float
    horizons: tuple[tuple[int, str, int | None], ...]
    time_s: float


@dataclass(frozen=True)
class D0Max:
    """The smallest d_max (1-minute grid) whose optimum equals the unbounded one.

    When ``status == "optimal"``, ``d0_max`` is exact; on timeout it lies in
    [``lower``, ``upper``] (``d0_max`` None). ``total_delay`` is tdc_min; ``evaluations`` lists
    the bisection's (H, D_H), D_H None when infeasible or not solved to optimality.
    """

    status: str  # optimal | timeout
    d0_max: int | None
    lower: int
    upper: int | None
    total_delay: int | None
    evaluations: tuple[tuple[int, int | None], ...]
    time_s: float


def _neighbours(instance: Instance, delta_t: int) -> dict[int, list[tuple[int, int, int]]]:
    """Per flight i: (j, lo, hi) meaning d_i − d_j ∈ [lo, hi] is forbidden."""
    nbr: dict[int, list[tuple[int, int, int]]] = {f: [] for f in instance.flights}
    for (i, j), (lo, hi) in zip(instance.conflicts, instance.forbidden_differences(delta_t)):
        nbr[i].append((j, lo, hi))
        nbr[j].append((i, -hi, -lo))
    return nbr


def _smallest_free(i: int, d: dict[int, int], nbr, placed) -> int:
    """Smallest integer ≥ 0 that no placed neighbour forbids for d_i."""
    blocked = sorted((d[j] + lo, d[j] + hi) for j, lo, hi in nbr[i] if j in placed)
    v = 0
    for lo, hi in blocked:
        if lo > v:
            break
        v = max(v, hi + 1)
    return v


def unbounded_feasible(instance: Instance, *, delta_t: int = DELTA_T_MIN) -> dict[int, int]:
    """A feasible assignment with unbounded delays (greedy, then lowered to a local minimum)."""
    nbr = _neighbours(instance, delta_t)
    d: dict[int, int] = {}
    for f in sorted(instance.flights, key=lambda f: -len(nbr[f])):
        d[f] = _smallest_free(f, d, nbr, d)
    moved = True
    while moved:
        moved = False
        for f in instance.flights:
            others = {g for g in instance.flights if g != f}
            v = _smallest_free(f, d, nbr, others)
            if v < d[f]:
                d[f], moved = v, True
    return d


def _remaining(deadline: float | None) -> float | None:
    return None if deadline is None else max(deadline - time.perf_counter(), 1e-3)


def _solve_at(instance: Instance, horizon: int, deadline: float | None, delta_t: int) -> DelaySolution | None:
    """The Δ_d = 1 solve with d_max = horizon; None for horizon 0 (handled by the callers)."""
    if horizon < 1:
        return None
    return solve_delays(
        instance, grid=DelayGrid(delay_step=1, max_delay=horizon), timeout_s=_remaining(deadline), delta_t=delta_t
    )


def unbounded_optimum(
    instance: Instance,
    *,
    timeout_s: float | None = None,
    first_horizon: int = 18,
    delta_t: int = DELTA_T_MIN,
) -> UnboundedOptimum:
    """tdc_min, proven exact by the horizon argument in the module docstring.

    At most two exact solves (Δ_d = 1, d_max = H_0 then U − 1). On timeout returns the bracket
    [min(LB_H, H + 1), U] with the best assignment's total as the upper bound.

    >>> inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    >>> unbounded_optimum(inst).total_delay  # three flights at one point: 0, 3, 6
    9
    """
    t0 = time.perf_counter()
    deadline = t0 + timeout_s if timeout_s else None
    best = unbounded_feasible(instance, delta_t=delta_t)
    upper = sum(best.values())
    done = lambda: time.perf_counter() - t0  # noqa: E731
    if instance.is_conflict_free({f: 0 for f in instance.flights}, delta_t):
        zero = {f: 0 for f in instance.flights}
        return UnboundedOptimum("optimal", 0, zero, 0.0, 0.0, ((0, "optimal", 0),), done())
    if upper <= 1:  # not trivial, so D_∞ ≥ 1 = U
        return UnboundedOptimum("optimal", upper, best, float(upper), float(upper), (), done())
    horizons: list[tuple[int, str, int | None]] = []
    lower = 1.0
    h = min(upper - 1, first_horizon)
    while True:
        sol = _solve_at(instance, h, deadline, delta_t)
        horizons.append((h, sol.status, sol.total_delay))
        if sol.status == "timeout":
            if sol.best_delays is not None and sol.upper_bound < upper:
                best, upper = sol.best_delays, int(sol.upper_bound)
            lower = max(lower, min(sol.lower_bound, h + 1))
            return UnboundedOptimum("timeout", None, None, lower, float(upper), tuple(horizons), done())
        if sol.status == "optimal" and sol.total_delay < upper:
            best, upper = sol.delays, sol.total_delay
        # D_∞ = min(D_h, S_{>h}) with S_{>h} ≥ h + 1; and the known U is itself a candidate.
        if upper <= h + 1:
            return UnboundedOptimum("optimal", upper, best, float(upper), float(upper), tuple(horizons), done())
        lower = max(lower, float(h + 1) if sol.status == "infeasible" else min(sol.total_delay, h + 1))
        h = upper - 1


def d0_max(
    instance: Instance,
    *,
    timeout_s: float | None = None,
    delta_t: int = DELTA_T_MIN,
) -> D0Max:
    """The smallest d_max with D_{d_max} = tdc_min, by bisection (module docstring).

    >>> inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    >>> d0_max(inst).d0_max
    6
    """
    t0 = time.perf_counter()
    deadline = t0 + timeout_s if timeout_s else None
    opt = unbounded_optimum(instance, timeout_s=timeout_s, delta_t=delta_t)
    done = lambda: time.perf_counter() - t0  # noqa: E731
    if opt.status != "optimal":
        return D0Max("timeout", None, 0, None, None, (), done())
    target = opt.total_delay
    evals: list[tuple[int, int | None]] = []
    lo, hi = 0, max(opt.delays.values())  # D_hi = target; the answer is in [0, hi]
    if hi == 0:
        return D0Max("optimal", 0, 0, 0, target, ((0, 0),), done())
    # invariant: D_hi == target, and D_h > target for every h < lo
    while lo < hi:
        mid = (lo + hi) // 2
        if mid == 0:
            equal = False  # not trivial here (hi > 0 would be 0 otherwise), so D_0 = ∞
            evals.append((0, None))
        else:
            sol = _solve_at(instance, mid, deadline, delta_t)
            if sol.status == "optimal":
                equal = sol.total_delay == target
            elif sol.status == "infeasible":
                equal = False
            elif sol.lower_bound > target:
                equal = False
            elif sol.upper_bound <= target:
                equal = True
            else:
                evals.append((mid, None))
                return D0Max("timeout", None, lo, hi, target, tuple(evals), done())
            evals.append((mid, sol.total_delay if sol.status == "optimal" else None))
        if equal:
            hi = mid
        else:
            lo = mid + 1
    return D0Max("optimal", hi, hi, hi, target, tuple(evals), done())
