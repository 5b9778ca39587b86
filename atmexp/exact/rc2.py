r"""RC2 and SAT calls under a deadline: the one driver of python-sat in :mod:`atmexp.exact`.

**Sound interruption.** A timer calls :meth:`TimedRC2.halt` at the deadline: it interrupts the SAT
call in flight and refuses any further one. Every oracle call is interruptible (the GIL is released,
so the timer fires promptly), and an interrupted call reads as "unknown", never as UNSAT: stock
RC2 counts an interrupted core-exhaustion call as UNSAT and raises its cost, which would report a
wrong bound. RC2's cost after each processed core is a proven lower bound (every increment follows
an UNSAT answer), so a halted solve keeps a valid lower bound, and :func:`run` resumes it later with
its cores and cost intact. Uninterrupted, a timed solve makes the same oracle calls as stock RC2,
so it returns the same model and cost.

``stop_at`` ends the search (result ``"bound"``) as soon as the proven lower bound reaches a known
upper bound: the assignment that gave the upper bound is then optimal.

**SAT with a deadline** (:func:`sat_within`): CaDiCaL in budgeted slices of conflicts (it cannot be
interrupted; each slice resumes with its learnt clauses), else an interruptible back-end with a
timer.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence

from pysat.examples.rc2 import RC2, RC2Stratified
from pysat.solvers import Solver

# SAT back-ends that support interruption (CaDiCaL, Kissat and Lingeling do not, so they cannot
# honour a deadline) and use RC2's totalizer sums (Minicard and Gluecard use native cardinality).
SOLVERS = ("g3", "g4", "g42", "m22", "mgh", "mep", "mcb", "mcm", "mpl", "mg3")


class _Halting:
    """The interruption of :class:`TimedRC2`, over RC2 or its stratified variant."""

    stop_at: int | None = None
    halted: bool = False
    result: bool | str | None = None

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
        """True (optimum found), False (the hard part is unsatisfiable), ``"bound"`` (cost reached
        ``stop_at``) or None (halted: ``cost`` is the lower bound proven so far)."""
        if self.adapt:
            self.adapt_am1()
        while True:
            if self.stop_at is not None and self.cost >= self.stop_at:
                return "bound"
            res = self._call_oracle(assumptions=self.active_assumps())
            if res is None:
                return None
            if res:
                return True
            self.get_core()
            if not self.core:
                return False
            self.process_core()


class TimedRC2(_Halting, RC2):
    """RC2 with sound interruption and ``stop_at`` (module docstring); ``result`` holds the last
    :meth:`compute_` outcome."""

    def compute(self, expect_interrupt=False):
        res = self.compute_()
        self.result = res
        if res is not True:
            return None
        model = self.oracle.get_model()
        if model is None and self.pool.top == 0:
            model = []  # an empty formula (as stock RC2)
        if self.processor:
            model = self.processor.restore(model)
        model = [l for l in model if abs(l) in self.vmap.i2e]
        self.model = sorted((int(math.copysign(self.vmap.i2e[abs(l)], l)) for l in model), key=abs)
        return self.model


class TimedRC2Stratified(_Halting, RC2Stratified):
    """RC2Stratified (weight levels, heaviest first) with sound interruption; its ``compute``
    returns None unless every level was solved."""


def start_timer(deadline: float | None, action: Callable[[], None]) -> threading.Timer | None:
    """A daemon timer calling ``action`` at ``deadline`` (``time.perf_counter`` clock); None: none."""
    if deadline is None:
        return None
    timer = threading.Timer(max(deadline - time.perf_counter(), 0.0), action)
    timer.daemon = True
    timer.start()
    return timer


def run(rc2: _Halting, deadline: float | None) -> list[int] | None:
    """(Re)start ``rc2`` until it ends or ``deadline``; the model, or None. For a
    :class:`TimedRC2`, ``rc2.result`` tells a halt from an unsatisfiable hard part (a stratified
    one does not record it). A halted RC2 keeps its proven state, so a later call resumes it."""
    rc2.halted = False
    rc2.oracle.clear_interrupt()
    timer = start_timer(deadline, rc2.halt)
    try:
        return rc2.compute()
    finally:
        if timer:
            timer.cancel()


def run_within(rc2: _Halting, timeout_s: float | None) -> list[int] | None:
    """:func:`run` with ``timeout_s`` seconds from now (None or 0: no limit)."""
    return run(rc2, time.perf_counter() + timeout_s if timeout_s else None)


def sat_within(
    clauses, *, phases: Sequence[int], deadline: float | None, solver: str, slice_conflicts: int
) -> list[int] | bool | None:
    """A model of ``clauses`` (deciding free choices by ``phases`` first), False if UNSAT, None when
    undecided at ``deadline``.

    CaDiCaL 1.9.5, in slices of ``slice_conflicts`` conflicts until an answer or the deadline (it
    always runs one slice); ``solver`` (interruptible) with a timer when python-sat lacks CaDiCaL.
    """
    try:
        sat = Solver(name="cd19", bootstrap_with=clauses)
    except Exception:  # pragma: no cover - python-sat built without CaDiCaL 1.9.5
        sat = None
    if sat is not None:
        with sat:
            sat.set_phases(phases)
            while True:
                sat.conf_budget(slice_conflicts)
                res = sat.solve_limited()
                if res is not None:
                    break
                if deadline is not None and time.perf_counter() >= deadline:
                    return None
            return sat.get_model() if res else False
    with Solver(name=solver, bootstrap_with=clauses) as sat:
        sat.set_phases(phases)
        timer = start_timer(deadline, sat.interrupt)
        try:
            res = sat.solve_limited(expect_interrupt=True)
        finally:
            if timer:
                timer.cancel()
        if res is None:
            return None
        if res is False:
            return False
        return sat.get_model()
