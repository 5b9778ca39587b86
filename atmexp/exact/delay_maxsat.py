r"""The exact delay problem as weighted MaxSAT, solved by python-sat's RC2.

Problem: minimise D = Σ_i c_i d_i over d_i ∈ {0, Δ_d, …, d_max} subject to d_i − d_j ∉ B_k for every
conflict k = (i, j); c_i = 1 for every flight in the study's model (:attr:`Instance.cost_weights`;
other models, :mod:`atmexp.models`, solve through here with some c_i = 0). Write a_i = d_i / Δ_d ∈ {0, …, N_d}.

The pieces, one module each: the reduction into independent parts (:mod:`atmexp.exact.delay_parts`),
the three MaxSAT encodings of a part (:mod:`atmexp.exact.delay_encodings`), the feasible start of
each part (:mod:`atmexp.exact.delay_start`), the LNS (:mod:`atmexp.exact.delay_lns`), and RC2 under
a deadline (:mod:`atmexp.exact.rc2`). This module solves the parts and adds them up.

**Solver.** RC2 (OLL core-guided MaxSAT) with core exhaustion and core minimisation by default:
measured on the synthetic day's largest d_max = 60 components they are what makes RC2 finish at
all (plain RC2 stalls on the long chains of unit cores that a total delay of hundreds of steps
needs). RC2's cost after each processed core is a proven lower bound (every increment follows an
UNSAT answer), and :class:`~atmexp.exact.rc2.TimedRC2` interrupts it soundly, so a timed-out solve
returns a valid lower bound.

**Feasibility first.** Every part gets a feasible assignment or a proof that none exists before any
optimisation (:func:`~atmexp.exact.delay_start.feasible_start`); one infeasible part makes the
instance infeasible, so it is reported without optimising the others.

**Upper bound.** The feasible assignment is lowered flight by flight to a local minimum
(:func:`~atmexp.exact.delay_start.descend`). If RC2 has not finished after
``RC2_PROBE_S`` seconds, a large-neighbourhood search (:mod:`atmexp.exact.delay_lns`: free a
connected set of 10–22 flights, fix the rest, re-optimise the freed ones exactly) tightens it, and
RC2 resumes with its cores and cost intact. Every assignment the LNS accepts is feasible, so its
total D_ub ≥ D*; it is returned as ``upper_bound`` with the assignment in ``best_delays`` whatever
the status, and RC2 stops as soon as its proven lower bound reaches D_ub (the assignment is then
optimal). Neither step can change the optimum: they only supply feasible assignments, and the
proof of optimality is always RC2's lower bound.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from atmexp.errors import check_choice
from atmexp.exact.delay_encodings import DELAY_ENCODINGS, ENCODINGS
from atmexp.exact.delay_lns import improve
from atmexp.exact.delay_parts import DelayPart, reduce_instance
from atmexp.exact.delay_start import descend, feasible_start
from atmexp.exact.rc2 import SOLVERS, TimedRC2, run
from atmexp.instances.instance import Instance
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN

__all__ = ["DEFAULT_SOLVER", "ENCODINGS", "SOLVERS", "DelaySolution", "SolvesExactly", "solve_delays"]

# Glucose 3. Glucose 4.1 gave higher bounds on the day's hardest part in single runs of RC2 alone,
# but worse ones after the probe interrupt and resume of the full solve; one noisy sample each.
DEFAULT_SOLVER = "g3"
RC2_PROBE_S = 5.0  # RC2 alone first; a part still open after this gets an LNS upper bound
LNS_MAX_S, LNS_SHARE = 60.0, 0.1  # LNS time: at most this, and this share of the time left


@dataclass(frozen=True)
class DelaySolution:
    """Outcome of an exact solve. ``status``: optimal | infeasible | timeout.

    ``total_delay`` and ``delays`` (minutes per flight) are set only when optimal. ``lower_bound``
    is a proven lower bound on the optimum in minutes (equal to ``total_delay`` when optimal, ∞
    when infeasible). ``upper_bound`` is the total of the best feasible assignment known,
    ``best_delays`` (∞ and None when none was found); when optimal it equals ``total_delay``.
    """

    status: str
    total_delay: int | None
    delays: dict[int, int] | None
    lower_bound: float
    time_s: float
    encoding: str
    num_clauses: int = 0
    solver: str = field(default="pysat-rc2")
    upper_bound: float = math.inf
    best_delays: dict[int, int] | None = None
    num_parts: int = 1

    @property
    def gap(self) -> float:
        """upper_bound − lower_bound in minutes (0 when optimal)."""
        return self.upper_bound - self.lower_bound


@runtime_checkable
class SolvesExactly(Protocol):
    """A problem with its own exact optimum (a model's problem, :mod:`atmexp.models.general`):
    ``solve_exact`` returns a :class:`DelaySolution` of the problem's own variables, with a proven
    lower bound when ``timeout_s`` elapses first, by RC2 or (``solver="cpsat"``; ``num_workers``,
    ``seed``) CP-SAT. :func:`solve_delays` and the CP-SAT path hand such a problem over."""

    def solve_exact(
        self, *, timeout_s: float | None = None, solver: str = "rc2", num_workers: int = 1, seed: int = 0
    ) -> DelaySolution: ...


@dataclass(frozen=True)
class PartResult:
    status: str
    values: list[int] | None  # optimal a (steps) when optimal
    lower: float  # steps
    upper: float  # steps
    best: list[int] | None
    num_clauses: int


def _solve_part(
    part: DelayPart,
    *,
    encoding: str,
    solver: str,
    exhaust: bool,
    minz: bool,
    deadline: float | None,
    start: list[int] | None,
) -> PartResult:
    """RC2 on one part from the feasible ``start`` (None: no upper bound); the module docstring."""
    nbr = part.neighbours()
    enc = DELAY_ENCODINGS[encoding]
    wcnf, var = enc.build(part)
    n_clauses = len(wcnf.hard) + len(wcnf.soft)
    best = descend(start, nbr, part.nd) if start is not None else None
    upper = float(part.cost(best)) if best is not None else math.inf
    with TimedRC2(wcnf, solver=solver, exhaust=exhaust, minz=minz) as rc2:
        # stop_at is in RC2 cost units: steps (order) or weighted steps (direct); both equal Σ c_u a_u.
        rc2.stop_at = int(upper) if best is not None else None
        probe = None if best is None else time.perf_counter() + RC2_PROBE_S
        model = run(rc2, probe if deadline is None or probe is None else min(probe, deadline))
        # The LNS minimises Σ a_u, so it serves only the study's unit costs.
        if (
            rc2.result is None
            and probe is not None
            and part.costs is None
            and (deadline is None or time.perf_counter() < deadline)
        ):
            # RC2 did not finish quickly: tighten the upper bound by LNS, then resume RC2 (its
            # lower bound and cores are kept) with the better stopping bound.
            now = time.perf_counter()
            budget = LNS_MAX_S if deadline is None else min(LNS_MAX_S, LNS_SHARE * (deadline - now))
            best = improve(part.nd, nbr, best, deadline=now + budget, solver=solver, forbid_form=enc.forbid_form)
            upper = float(part.cost(best))
            rc2.stop_at = int(upper)
            if deadline is None or time.perf_counter() < deadline:
                model = run(rc2, deadline)
        res, cost = rc2.result, rc2.cost
    if res is True:
        values = enc.values(model, part, var)
        return PartResult("optimal", values, float(part.cost(values)), float(part.cost(values)), values, n_clauses)
    if res == "bound":
        return PartResult("optimal", best, upper, upper, best, n_clauses)
    if res is False:
        return PartResult("infeasible", None, math.inf, math.inf, None, n_clauses)
    return PartResult("timeout", None, float(cost), upper, best, n_clauses)


def _feasible_starts(parts: list[DelayPart], *, solver: str, deadline: float | None) -> list[list[int] | None] | None:
    """The feasible start of every part (None where undecided by ``deadline``); None when some part
    is infeasible. Deciding that is cheap next to optimising the other parts, so it comes first."""
    starts: list[list[int] | None] = [None] * len(parts)
    for k, part in enumerate(parts):
        if deadline is not None and time.perf_counter() >= deadline:
            break
        start = feasible_start(part, solver=solver, deadline=deadline)
        if start is False:
            return None
        starts[k] = start
    return starts


def solve_delays(
    instance: Instance,
    *,
    grid: DelayGrid,
    encoding: str = "order",
    timeout_s: float | None = None,
    delta_t: int = DELTA_T_MIN,
    solver: str = DEFAULT_SOLVER,
    exhaust: bool = True,
    minz: bool = True,
    heuristic: bool = True,
) -> DelaySolution:
    """Minimise the total delay of ``instance`` on ``grid`` exactly.

    Returns status ``optimal`` (with an optimal assignment), ``infeasible`` when no conflict-free
    assignment exists on the grid, or ``timeout`` when ``timeout_s`` elapses first, with the proven
    lower bound and the best feasible assignment found (``upper_bound``, ``best_delays``; ∞ and
    None when none was). The parts of the reduced problem are solved smallest first under one
    deadline; a call takes about ``timeout_s`` at most (the model is built before the clock can
    interrupt anything, which is seconds for thousands of conflicts at N_d = 60). A
    :class:`SolvesExactly` problem solves itself.

    ``solver`` is the SAT back-end of RC2 (one of ``SOLVERS``); ``exhaust`` and ``minz`` are RC2's
    core exhaustion and minimisation; ``heuristic`` enables the feasible start and the upper bound
    described above.

    >>> from atmexp.instances import Instance
    >>> inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    >>> sol = solve_delays(inst, grid=DelayGrid(delay_step=3, max_delay=6))
    >>> sol.status, sol.total_delay, sorted(sol.delays.values())
    ('optimal', 9, [0, 3, 6])
    """
    if isinstance(instance, SolvesExactly):
        return instance.solve_exact(timeout_s=timeout_s)
    check_choice("encoding", encoding, ENCODINGS, error=ValueError)
    check_choice("solver", solver, SOLVERS, error=ValueError)
    t0 = time.perf_counter()
    deadline = t0 + timeout_s if timeout_s else None
    step = grid.delay_step
    parts, free = reduce_instance(instance, grid, delta_t)
    starts = _feasible_starts(parts, solver=solver, deadline=deadline) if heuristic else [None] * len(parts)
    if starts is None:
        return DelaySolution(
            "infeasible", None, None, math.inf, time.perf_counter() - t0, encoding, 0, num_parts=len(parts)
        )

    def solve(part: DelayPart, index: int) -> PartResult:
        return _solve_part(
            part, encoding=encoding, solver=solver, exhaust=exhaust, minz=minz, deadline=deadline, start=starts[index]
        )

    return solve_parts(instance, parts, free, step=step, t0=t0, deadline=deadline, solve=solve, encoding=encoding)


def solve_parts(
    instance: Instance,
    parts: list[DelayPart],
    free: list[int],
    *,
    step: int,
    t0: float,
    deadline: float | None,
    solve: Callable[[DelayPart, int], PartResult],
    encoding: str,
    solver: str = "pysat-rc2",
    num_clauses: int | None = None,
) -> DelaySolution:
    """The instance's solution from its parts', solved in turn by ``solve(part, index)`` under one
    ``deadline`` (a part reached after it is a timeout): the bounds add up, one infeasible part
    makes the instance infeasible, one timeout makes it a timeout; ``free`` flights (in no part)
    take delay 0. ``num_clauses``: the count to report, else the parts' clauses summed."""
    lower = upper = 0.0
    opt: dict[int, int] = {f: 0 for f in free}
    best: dict[int, int] | None = {f: 0 for f in free}
    status, n_clauses = "optimal", 0
    for index, part in enumerate(parts):
        if deadline is not None and time.perf_counter() >= deadline:
            r = PartResult("timeout", None, 0.0, math.inf, None, 0)
        else:
            r = solve(part, index)
        n_clauses += r.num_clauses
        if r.status == "infeasible":
            elapsed = time.perf_counter() - t0
            reported = n_clauses if num_clauses is None else num_clauses
            return DelaySolution(
                "infeasible", None, None, math.inf, elapsed, encoding, reported, solver, num_parts=len(parts)
            )
        if r.status == "timeout":
            status = "timeout"
        lower += r.lower
        upper += r.upper
        if r.values is not None:
            opt.update(zip(part.flights, r.values))
        if best is not None and r.best is not None:
            best.update(zip(part.flights, r.best))
        else:
            best = None
    elapsed = time.perf_counter() - t0
    n_clauses = n_clauses if num_clauses is None else num_clauses
    to_minutes = lambda a: {f: step * a[f] for f in instance.flights}  # noqa: E731
    if status == "optimal":
        delays = to_minutes(opt)
        total = sum(c * delays[f] for f, c in zip(instance.flights, instance.cost_weights))
        return DelaySolution(
            "optimal",
            total,
            delays,
            float(total),
            elapsed,
            encoding,
            n_clauses,
            solver,
            upper_bound=float(total),
            best_delays=delays,
            num_parts=len(parts),
        )
    best_delays = to_minutes(best) if best is not None else None
    return DelaySolution(
        "timeout",
        None,
        None,
        float(lower * step),
        elapsed,
        encoding,
        n_clauses,
        solver,
        upper_bound=float(upper * step) if best is not None else math.inf,
        best_delays=best_delays,
        num_parts=len(parts),
    )
