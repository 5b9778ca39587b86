r"""The exact delay problem as weighted MaxSAT, solved by python-sat's RC2.

Problem: minimise D = Σ_i c_i d_i over d_i ∈ {0, Δ_d, …, d_max} subject to d_i − d_j ∉ B_k for every
conflict k = (i, j); c_i = 1 for every flight in the study's model (:attr:`Instance.cost_weights`;
other models, :mod:`atmexp.models`, solve through here with some c_i = 0). Write a_i = d_i / Δ_d ∈ {0, …, N_d}.

**Reduction (keeps every optimum).** Conflict k forbids a_i − a_j ∈ [⌈lo_k/Δ_d⌉, ⌊hi_k/Δ_d⌋]
∩ [−N_d, N_d]; when that is empty it can never become real on the grid and is dropped. The
intervals of one pair are merged when they overlap or touch (their union forbids the same
assignments). The remaining constraint graph splits into connected components; they share no
constraint, so D* is the sum of their optima, the problem is infeasible iff one of them is, and a
flight left without constraints takes a_i = 0.

Three encodings (each checks the others in the tests); the first two share the ladder of each a_i
(:mod:`atmexp.exact.ladder`):

- ``order`` (ladder, the default): Boolean y_{i,v} ⇔ a_i ≥ v for v = 1..N_d, with
  y_{i,v+1} → y_{i,v}. D/Δ_d = Σ_{i,v} y_{i,v}, so each y_{i,v} carries a unit soft clause ¬y_{i,v}.
  For a forbidden interval [p, q] of a_i − a_j and each value b of a_j, the forbidden values of a_i
  form the interval [p + b, q + b], excluded by the single clause
  ¬y_{j,b} ∨ y_{j,b+1} ∨ ¬y_{i,p+b} ∨ y_{i,q+b+1} (constant literals dropped): O(N_d) clauses per
  conflict.
- ``order_side``: the same ladder; the interval is a_i − a_j ≤ p − 1 ∨ a_i − a_j ≥ q + 1 with a
  side literal s: s → (y_{i,v} → y_{j,v−p+1}) and ¬s → (y_{j,v} → y_{i,v+q+1}) for each v,
  2(N_d + 1) ternary clauses per conflict, which propagate bounds before either value is fixed.
  Not the default: on the day's hardest d_max = 60 part (150 flights, Δ_d = 1) RC2 alone proves
  higher bounds with it after 150 s (1171 with Glucose 3, 1192 with Glucose 4, against 1134), but
  the full solve below (probe, LNS, resume) with Glucose 4 reached 1180 and 1193 in 600 s where
  ``order`` reached 1189, 1201 and 1212, and it stood at 1184 after 1800 s where ``order`` proves
  the optimum 1224 in 1430 s. Single runs: RC2's bound here moves by ±15 with the clause order.
- ``direct`` (one-hot): x_{i,l} with exactly-one per flight, a binary clause per forbidden value
  pair, and soft clauses ¬x_{i,l} of weight l.

**Solver.** RC2 (OLL core-guided MaxSAT) with core exhaustion and core minimisation by default:
measured on the synthetic day's largest d_max = 60 components they are what makes RC2 finish at
all (plain RC2 stalls on the long chains of unit cores that a total delay of hundreds of steps
needs). RC2's cost after each processed core is a proven lower bound (every increment follows an
UNSAT answer). ``_TimedRC2`` makes every SAT call interruptible and treats an interrupted call as
"unknown", never as UNSAT (stock RC2 counts an interrupted exhaustion call as UNSAT, which would
report a wrong bound), so a timed-out solve returns a valid lower bound.

**Feasibility first.** Before any optimisation, every part gets a feasible assignment or a proof
that none exists: a greedy pass (each flight, most constrained first, takes its smallest free
value), else a SAT call on the hard clauses with every y set false by preference. That call uses
CaDiCaL in budgeted slices (it cannot be interrupted; each slice resumes with its learnt clauses):
on the synthetic day's largest d_max = 60 component (389 flights) it proves infeasibility in
seconds, where the interruptible back-ends give no answer in minutes. One infeasible part makes the
instance infeasible, so it is reported without optimising the others.

**Upper bound.** The feasible assignment is lowered flight by flight to a local minimum (a flight
moves to its smallest value compatible with all others). If RC2 has not finished after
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
import threading
import time
from dataclasses import dataclass, field

import numpy as np
from pysat.examples.rc2 import RC2
from pysat.formula import WCNF, IDPool
from pysat.solvers import Solver

from atmexp.exact.delay_lns import improve
from atmexp.exact.ladder import forbid, integer, ladder, value
from atmexp.instances.instance import Instance
from atmexp.qubo.model import DelayGrid
from atmexp.standards import DELTA_T_MIN

ENCODINGS = ("order", "order_side", "direct")
# SAT back-ends that support interruption (CaDiCaL, Kissat and Lingeling do not, so they cannot
# honour timeout_s) and use RC2's totalizer sums (Minicard and Gluecard use native cardinality).
SOLVERS = ("g3", "g4", "g42", "m22", "mgh", "mep", "mcb", "mcm", "mpl", "mg3")
# Glucose 3. Glucose 4.1 gave higher bounds on the day's hardest part in single runs of RC2 alone,
# but worse ones after the probe interrupt and resume of the full solve; one noisy sample each.
DEFAULT_SOLVER = "g3"
FEASIBILITY_CONFLICTS = 20_000  # CaDiCaL conflicts per slice of the feasibility check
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


# --- reduction -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Part:
    """One connected part of the reduced problem, in step units: a_u − a_v ∉ [p, q] per interval."""

    flights: tuple[int, ...]  # global flight ids, index u = position
    pairs: tuple[tuple[int, int, tuple[tuple[int, int], ...]], ...]  # (u, v, merged intervals), u < v
    nd: int
    costs: tuple[int, ...] | None = None  # c_u in the cost Σ c_u a_u; None: all 1 (the study's)

    def cost(self, a: list[int]) -> int:
        return sum(a) if self.costs is None else sum(c * v for c, v in zip(self.costs, a))

    def neighbours(self) -> list[list[tuple[int, int, int]]]:
        """Per flight u: (w, p, q) meaning a_u − a_w ∈ [p, q] is forbidden."""
        nbr: list[list[tuple[int, int, int]]] = [[] for _ in self.flights]
        for u, v, ivs in self.pairs:
            for p, q in ivs:
                nbr[u].append((v, p, q))
                nbr[v].append((u, -q, -p))
        return nbr


def reduce_instance(
    instance: Instance, grid: DelayGrid, delta_t: int = DELTA_T_MIN
) -> tuple[list[_Part], tuple[int, ...]]:
    """(parts with constraints, flights without any); see "Reduction" in the module docstring."""
    nd, step = grid.num_steps, grid.delay_step
    raw: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for (i, j), (lo, hi) in zip(instance.conflicts, instance.forbidden_differences(delta_t)):
        p, q = max(math.ceil(lo / step), -nd), min(math.floor(hi / step), nd)
        if p <= q:
            raw.setdefault((i, j), []).append((p, q))
    merged: dict[tuple[int, int], tuple[tuple[int, int], ...]] = {}
    for key, ivs in raw.items():
        ivs.sort()
        out = [list(ivs[0])]
        for p, q in ivs[1:]:
            if p <= out[-1][1] + 1:
                out[-1][1] = max(out[-1][1], q)
            else:
                out.append([p, q])
        merged[key] = tuple((p, q) for p, q in out)
    parent = {f: f for f in instance.flights}

    def find(f: int) -> int:
        while parent[f] != f:
            parent[f] = parent[parent[f]]
            f = parent[f]
        return f

    for i, j in merged:
        parent[find(i)] = find(j)
    touched = {f for pair in merged for f in pair}
    groups: dict[int, list[int]] = {}
    for f in instance.flights:
        if f in touched:
            groups.setdefault(find(f), []).append(f)
    cost_of = dict(zip(instance.flights, instance.cost_weights))
    parts = []
    for flights in groups.values():
        idx = {f: u for u, f in enumerate(flights)}
        fset = set(flights)
        pairs = tuple(
            (idx[i], idx[j], ivs) for (i, j), ivs in sorted(merged.items()) if i in fset
        )
        costs = tuple(cost_of[f] for f in flights)
        parts.append(_Part(tuple(flights), pairs, nd, None if all(c == 1 for c in costs) else costs))
    parts.sort(key=lambda p: (len(p.flights), len(p.pairs)))
    free = tuple(f for f in instance.flights if f not in touched)
    return parts, free


# --- encodings -----------------------------------------------------------------------------------


# The conflict clauses of each encoding's ladder (direct has none; its LNS uses the default's).
_FORBID = {"order": "support", "order_side": "side", "direct": "support"}


def _order_wcnf(part: _Part, forbid_form: str = "support") -> tuple[WCNF, list[list[int]]]:
    pool = IDPool()
    y = [ladder(pool, ("y", u), part.nd) for u in range(len(part.flights))]
    wcnf = WCNF()
    for u, yu in enumerate(y):
        integer(wcnf, yu, 1 if part.costs is None else part.costs[u])
    for u, w, ivs in part.pairs:
        for p, q in ivs:
            side = pool.id(("s", u, w, p)) if forbid_form == "side" else None
            forbid(wcnf, y[u], y[w], p, q, side=side)
    return wcnf, y


def _order_decode(model: list[int], part: _Part, y: list[list[int]]) -> list[int]:
    true = {lit for lit in model if lit > 0}
    return [value(true, yu) for yu in y]


def _direct_wcnf(part: _Part) -> tuple[WCNF, list[list[int]]]:
    nd = part.nd
    pool = IDPool()
    x = [[pool.id(("x", u, l)) for l in range(nd + 1)] for u in range(len(part.flights))]
    wcnf = WCNF()
    for u in range(len(part.flights)):
        wcnf.append(list(x[u]))
        for l in range(nd + 1):
            for m in range(l + 1, nd + 1):
                wcnf.append([-x[u][l], -x[u][m]])
        c = 1 if part.costs is None else part.costs[u]
        for l in range(1, nd + 1) if c else ():
            wcnf.append([-x[u][l]], weight=c * l)
    for u, w, ivs in part.pairs:
        for p, q in ivs:
            for a in range(nd + 1):
                for b in range(max(a - q, 0), min(a - p, nd) + 1):
                    wcnf.append([-x[u][a], -x[w][b]])
    return wcnf, x


def _direct_decode(model: list[int], part: _Part, x: list[list[int]]) -> list[int]:
    true = {lit for lit in model if lit > 0}
    return [next(l for l in range(part.nd + 1) if x[u][l] in true) for u in range(len(part.flights))]


# --- heuristic upper bound -----------------------------------------------------------------------


def _free_values(u: int, a: list[int], nbr: list[list[tuple[int, int, int]]], nd: int, known) -> np.ndarray:
    """Values of a_u compatible with the flights w for which ``known(w)``."""
    ok = np.ones(nd + 1, dtype=bool)
    for w, p, q in nbr[u]:
        if known(w):
            lo, hi = max(a[w] + p, 0), min(a[w] + q, nd)
            if lo <= hi:
                ok[lo : hi + 1] = False
    return np.flatnonzero(ok)


def _descend(a: list[int], nbr, nd: int) -> list[int]:
    """Lower flights one at a time to their smallest compatible value until none moves."""
    a = list(a)
    moved = True
    while moved:
        moved = False
        for u in range(len(a)):
            v = int(_free_values(u, a, nbr, nd, lambda w: True)[0])  # a[u] itself is compatible
            if v < a[u]:
                a[u], moved = v, True
    return a


def _greedy(part: _Part, nbr) -> list[int] | None:
    nd, n = part.nd, len(part.flights)
    a = [0] * n
    placed = [False] * n
    for u in sorted(range(n), key=lambda u: -len(nbr[u])):
        free = _free_values(u, a, nbr, nd, lambda w: placed[w])
        if not len(free):
            return None
        a[u], placed[u] = int(free[0]), True
    return a


def _sat_feasible(part: _Part, wcnf: WCNF, y, solver: str, deadline: float | None) -> list[int] | None | bool:
    """A model of the hard clauses (order encoding), preferring small delays; False if UNSAT.

    CaDiCaL decides these far faster than the interruptible back-ends (the synthetic day's
    398-flight d_max = 60 component at Δ_d = 1: proven infeasible in under a second, where Glucose
    and MiniSat give no answer in minutes). It cannot be interrupted, so it runs in slices of
    ``FEASIBILITY_CONFLICTS`` conflicts (each resumes with the clauses learnt so far) until an
    answer or the deadline; None means no answer in time. ``solver`` is the fallback back-end when
    CaDiCaL is unavailable.
    """
    try:
        sat = Solver(name="cd19", bootstrap_with=wcnf.hard)
    except Exception:  # pragma: no cover - python-sat built without CaDiCaL 1.9.5
        sat = None
    if sat is not None:
        with sat:
            sat.set_phases([-y[u][v] for u in range(len(part.flights)) for v in range(1, part.nd + 1)])
            while True:
                sat.conf_budget(FEASIBILITY_CONFLICTS)
                res = sat.solve_limited()
                if res is not None:
                    break
                if deadline is not None and time.perf_counter() >= deadline:
                    return None
            return _order_decode(sat.get_model(), part, y) if res else False
    with Solver(name=solver, bootstrap_with=wcnf.hard) as sat:
        sat.set_phases([-y[u][v] for u in range(len(part.flights)) for v in range(1, part.nd + 1)])
        timer = _start_timer(deadline, sat.interrupt)
        try:
            res = sat.solve_limited(expect_interrupt=True)
        finally:
            if timer:
                timer.cancel()
        if res is None:
            return None
        if res is False:
            return False
        return _order_decode(sat.get_model(), part, y)


def _start_timer(deadline: float | None, action) -> threading.Timer | None:
    if deadline is None:
        return None
    timer = threading.Timer(max(deadline - time.perf_counter(), 0.0), action)
    timer.daemon = True
    timer.start()
    return timer


# --- RC2 with sound interruption -----------------------------------------------------------------


class _TimedRC2(RC2):
    """RC2 whose SAT calls are all interruptible, and an interrupted call is never read as UNSAT.

    ``stop_at``: stop (returning ``"bound"``) once the cost, a proven lower bound, reaches it.
    """

    stop_at: int | None = None
    halted: bool = False

    def halt(self) -> None:
        self.halted = True
        self.interrupt()

    def _call_oracle(self, assumptions=[], expect_interrupt=False):  # noqa: B006 (RC2's signature)
        if self.halted:
            return None
        # Always release the GIL (expect_interrupt=True) so the timer thread can fire promptly.
        return self.oracle.solve_limited(assumptions=assumptions, expect_interrupt=True)

    def exhaust_core(self, tobj):
        res = self._call_oracle(assumptions=self.filt + [-tobj.rhs[1]])
        if res is not False:
            return 1  # satisfiable, or unknown (interrupted): keep the bound proven so far
        self.cost += self.minw
        for i in range(2, len(self.rels)):
            self.tobj[-tobj.rhs[i - 1]] = tobj
            self.bnds[-tobj.rhs[i - 1]] = i - 1
            self.update_sum(-tobj.rhs[i - 1])
            if self._call_oracle(assumptions=self.filt + [-tobj.rhs[i]]) is not False:
                return i
            self.cost += self.minw
        return None

    def compute_(self):
        if self.adapt:
            self.adapt_am1()
        while True:
            if self.stop_at is not None and self.cost >= self.stop_at:
                return "bound"
            res = self._call_oracle(assumptions=self.active_assumps())
            if res is None:
                return None  # interrupted: self.cost is the lower bound proven so far
            if res:
                return True
            self.get_core()
            if not self.core:
                return False  # the hard part is unsatisfiable
            self.process_core()

    def compute(self, expect_interrupt=False):
        res = self.compute_()
        self.result = res
        if res is True:
            self.model = self.oracle.get_model()
            self.model = [l for l in self.model if abs(l) in self.vmap.i2e]
            self.model = sorted((int(math.copysign(self.vmap.i2e[abs(l)], l)) for l in self.model), key=abs)
            return self.model
        return None


# --- the solve -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class _PartResult:
    status: str
    values: list[int] | None  # optimal a (steps) when optimal
    lower: float  # steps
    upper: float  # steps
    best: list[int] | None
    num_clauses: int


def _run_rc2(rc2: _TimedRC2, deadline: float | None):
    """(Re)start RC2 until it ends or ``deadline``; an interrupted RC2 keeps its proven state."""
    rc2.halted = False
    rc2.oracle.clear_interrupt()
    timer = _start_timer(deadline, rc2.halt)
    try:
        return rc2.compute()
    finally:
        if timer:
            timer.cancel()


def _solve_part(
    part: _Part, *, encoding: str, solver: str, exhaust: bool, minz: bool, deadline: float | None,
    heuristic: bool, start: list[int] | None = None,
) -> _PartResult:
    nbr = part.neighbours()
    forbid_form = _FORBID[encoding]
    wcnf, var = _direct_wcnf(part) if encoding == "direct" else _order_wcnf(part, forbid_form)
    n_clauses = len(wcnf.hard) + len(wcnf.soft)
    best = None
    if heuristic:
        if start is None:
            start = _greedy(part, nbr)
        if start is None:
            ow, oy = (wcnf, var) if encoding != "direct" else _order_wcnf(part)
            start = _sat_feasible(part, ow, oy, solver, deadline)
            if start is False:
                return _PartResult("infeasible", None, math.inf, math.inf, None, n_clauses)
        if start is not None:
            best = _descend(start, nbr, part.nd)
    upper = float(part.cost(best)) if best is not None else math.inf
    with _TimedRC2(wcnf, solver=solver, exhaust=exhaust, minz=minz) as rc2:
        # stop_at is in RC2 cost units: steps (order) or weighted steps (direct); both equal Σ c_u a_u.
        rc2.stop_at = int(upper) if best is not None else None
        probe = None if not heuristic or best is None else time.perf_counter() + RC2_PROBE_S
        model = _run_rc2(rc2, probe if deadline is None or probe is None else min(probe, deadline))
        # The LNS minimises Σ a_u, so it serves only the study's unit costs.
        if (rc2.result is None and probe is not None and part.costs is None
                and (deadline is None or time.perf_counter() < deadline)):
            # RC2 did not finish quickly: tighten the upper bound by LNS, then resume RC2 (its
            # lower bound and cores are kept) with the better stopping bound.
            now = time.perf_counter()
            budget = LNS_MAX_S if deadline is None else min(LNS_MAX_S, LNS_SHARE * (deadline - now))
            best = improve(part.nd, nbr, best, deadline=now + budget, solver=solver, forbid_form=forbid_form)
            upper = float(part.cost(best))
            rc2.stop_at = int(upper)
            if deadline is None or time.perf_counter() < deadline:
                model = _run_rc2(rc2, deadline)
        res, cost = rc2.result, rc2.cost
    if res is True:
        values = (_direct_decode if encoding == "direct" else _order_decode)(model, part, var)
        return _PartResult("optimal", values, float(part.cost(values)), float(part.cost(values)), values, n_clauses)
    if res == "bound":
        return _PartResult("optimal", best, upper, upper, best, n_clauses)
    if res is False:
        return _PartResult("infeasible", None, math.inf, math.inf, None, n_clauses)
    return _PartResult("timeout", None, float(cost), upper, best, n_clauses)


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
    interrupt anything, which is seconds for thousands of conflicts at N_d = 60).

    ``solver`` is the SAT back-end of RC2 (one of ``SOLVERS``); ``exhaust`` and ``minz`` are RC2's
    core exhaustion and minimisation; ``heuristic`` enables the upper bound described above.

    >>> from atmexp.instances import Instance
    >>> inst = Instance(flights=(0, 1, 2), conflicts=((0, 1), (0, 2), (1, 2)), time_limits=((0, 0),) * 3)
    >>> sol = solve_delays(inst, grid=DelayGrid(delay_step=3, max_delay=6))
    >>> sol.status, sol.total_delay, sorted(sol.delays.values())
    ('optimal', 9, [0, 3, 6])
    """
    own = getattr(instance, "solve_exact", None)
    if own is not None:  # a model's own problem (atmexp.models.general)
        return own(timeout_s=timeout_s)
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, not {encoding!r}")
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS} (interruptible back-ends), not {solver!r}")
    t0 = time.perf_counter()
    deadline = t0 + timeout_s if timeout_s else None
    step = grid.delay_step
    parts, free = reduce_instance(instance, grid, delta_t)
    lower = upper = 0.0
    opt: dict[int, int] = {f: 0 for f in free}
    best: dict[int, int] | None = {f: 0 for f in free}
    status, n_clauses = "optimal", 0
    # Feasibility first, over all parts: one infeasible part makes the instance infeasible, and
    # deciding that (greedy, else CaDiCaL) is cheap next to optimising the other parts.
    starts: list[list[int] | None] = [None] * len(parts)
    if heuristic:
        for k, part in enumerate(parts):
            if deadline is not None and time.perf_counter() >= deadline:
                break
            start = _greedy(part, part.neighbours())
            if start is None:
                ow, oy = _order_wcnf(part)
                start = _sat_feasible(part, ow, oy, solver, deadline)
                if start is False:
                    elapsed = time.perf_counter() - t0
                    return DelaySolution("infeasible", None, None, math.inf, elapsed, encoding, 0,
                                         num_parts=len(parts))
            starts[k] = start
    for part, start in zip(parts, starts):
        if deadline is not None and time.perf_counter() >= deadline:
            r = _PartResult("timeout", None, 0.0, math.inf, None, 0)
        else:
            r = _solve_part(part, encoding=encoding, solver=solver, exhaust=exhaust, minz=minz,
                            deadline=deadline, heuristic=heuristic, start=start)
        n_clauses += r.num_clauses
        if r.status == "infeasible":
            elapsed = time.perf_counter() - t0
            return DelaySolution("infeasible", None, None, math.inf, elapsed, encoding, n_clauses,
                                 num_parts=len(parts))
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
    to_minutes = lambda a: {f: step * a[f] for f in instance.flights}  # noqa: E731
    if status == "optimal":
        delays = to_minutes(opt)
        total = sum(c * delays[f] for f, c in zip(instance.flights, instance.cost_weights))
        return DelaySolution("optimal", total, delays, float(total), elapsed, encoding, n_clauses,
                             upper_bound=float(total), best_delays=delays, num_parts=len(parts))
    best_delays = to_minutes(best) if best is not None else None
    return DelaySolution("timeout", None, None, float(lower * step), elapsed, encoding, n_clauses,
                         upper_bound=float(upper * step) if best is not None else math.inf,
                         best_delays=best_delays, num_parts=len(parts))
