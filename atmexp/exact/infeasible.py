r"""E_inf: the least energy of an assignment that breaks a constraint, by weighted MaxSAT.

For the QUBO f = λ_delay f_delay + λ_e f_encoding + λ_c f_conflict (:mod:`atmexp.qubo.model`), an
assignment x is *feasible* when every flight's bits are a valid state of the encoding, every
auxiliary equals its product and no conflict is real (f_encoding = f_conflict = 0), and
*infeasible* otherwise:

.. math::  E_{inf}(λ_e, λ_c) = \min_{x\ infeasible} f(x).

It is weighted MaxSAT on the QUBO (:func:`~atmexp.exact.qubo_maxsat.qubo_wcnf`) plus hard clauses
forcing a violation. The encoding supplies the violations as conjunctions of literals
(:meth:`~atmexp.qubo.encodings.Encoding.invalid_patterns`: in one-hot "no bit set" and "bits l and
m set"; in domain wall "y_l = 0, y_{l+1} = 1"; in binary "index above N_d"), an auxiliary p = u·v
is wrong in three patterns, and a conflict is real when the value literals of a forbidden pair hold
(:meth:`~atmexp.qubo.encodings.Encoding.value_literals`). Each pattern gets a selector implying its
literals, and one clause asks that some selector holds. A problem that states its own violations
(:class:`StatesViolations`) supplies them instead.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from atmexp.exact.qubo_maxsat import qubo_wcnf
from atmexp.exact.rc2 import TimedRC2Stratified, run_within
from atmexp.qubo.model import Qubo

TIE_RTOL = 1e-9  # relative tolerance of every energy comparison with E_feas


@runtime_checkable
class StatesViolations(Protocol):
    """A problem whose QUBO has its own constraints (a model's problem, :mod:`atmexp.models.general`):
    ``violation_patterns(qubo)`` yields conjunctions of (variable, value) literals whose disjunction
    holds exactly on the infeasible states of ``qubo`` (built from this problem)."""

    def violation_patterns(self, qubo: Qubo) -> Iterable[tuple[tuple[str, bool], ...]]: ...


@dataclass(frozen=True)
class InfeasibleMinimum:
    """E_inf at one weight pair; ``status`` optimal | timeout; ``sample`` one minimiser."""

    status: str
    energy: float | None
    sample: dict[str, int] | None
    encoding_violations: float | None  # f_encoding of the minimiser
    conflict_violations: float | None  # f_conflict of the minimiser
    time_s: float


def infeasible_minimum(qubo: Qubo, *, timeout_s: float | None = None) -> InfeasibleMinimum:
    """min f(x) over assignments that break at least one constraint (module docstring), by RC2.

    ``timeout`` when ``timeout_s`` elapses (the RC2 call is interrupted; energy None). RC2 runs
    stratified (weight levels, heaviest first; a complete algorithm with the same optimum): at
    large penalty weights plain RC2 climbs the heavy penalty cost in steps of the small delay
    weights, orders of magnitude slower. Before any solve, a cheap candidate that attains the encoding's lower bound on
    E_inf is returned as it is (:func:`_bound_attained`).
    """
    t0 = time.perf_counter()
    attained = _bound_attained(qubo, t0)
    if attained is not None:
        return attained
    wcnf, ids, constant, scale = qubo_wcnf(qubo.bqm)
    top = max([len(ids), wcnf.nv])
    selectors = []

    def pattern(literals) -> None:
        """A selector t with t → every literal: t true means the pattern holds."""
        nonlocal top
        top += 1
        for name, value in literals:
            wcnf.append([-top, ids[name] if value else -ids[name]])
        selectors.append(top)

    for pats in _violation_patterns(qubo):
        pattern(pats)
    wcnf.append(selectors)
    with TimedRC2Stratified(wcnf) as rc2:
        model = run_within(rc2, timeout_s)
    elapsed = time.perf_counter() - t0
    if model is None:
        # The hard part always has a model (every infeasible state satisfies it), so None means
        # the call was interrupted.
        return InfeasibleMinimum("timeout", None, None, None, None, elapsed)
    true = {lit for lit in model if lit > 0}
    sample = {v: int(k in true) for v, k in ids.items()}
    return InfeasibleMinimum("optimal", float(qubo.bqm.energy(sample)), sample, *qubo.violations(sample), elapsed)


def _violation_patterns(qubo: Qubo):
    """Conjunctions of literals whose disjunction holds exactly on the infeasible states: a flight's
    bits invalid, an auxiliary not equal to its product, or (valid) values in a real conflict."""
    if isinstance(qubo.instance, StatesViolations):
        yield from qubo.instance.violation_patterns(qubo)
        return
    enc, nd = qubo.encoding, qubo.grid.num_steps
    for i in qubo.instance.flights:
        yield from enc.invalid_patterns(i, nd)
    for p, u, v in qubo.terms.products:
        yield ((p, True), (u, False))
        yield ((p, True), (v, False))
        yield ((p, False), (u, True), (v, True))
    for (i, j), (lo, hi) in zip(qubo.instance.conflicts, qubo.instance.forbidden_differences(qubo.delta_t)):
        for a, b in qubo.grid.forbidden_pairs(lo, hi):
            yield enc.value_literals(i, a, nd) + enc.value_literals(j, b, nd)


def _bound_attained(qubo: Qubo, t0: float) -> InfeasibleMinimum | None:
    r"""The minimum without a solve, when a cheap candidate attains the encoding's lower bound.

    One-hot: with no negative weight, every infeasible x has f_encoding ≥ 1 or f_conflict ≥ 1 and
    every term is ≥ 0, so E_inf ≥ min(λ_e, λ_c). Candidates: all flights at zero delay (infeasible
    when some conflict is active there, f = λ_c · their number), and the same with one flight's
    bits cleared (f = λ_e + λ_c · the remaining active conflicts). At large weights the bound is
    often attained, and there the MaxSAT search is slowest (it must climb the heavy penalties)."""
    bound = qubo.encoding.infeasible_floor(qubo.weights)
    if bound is None:
        return None
    tol = TIE_RTOL * max(1.0, abs(bound))
    for x in qubo.encoding.infeasible_candidates(qubo):
        f_enc, f_conf = qubo.violations(x)
        if f_enc == 0 and f_conf == 0:
            continue  # feasible: not a candidate for E_inf
        energy = float(qubo.bqm.energy(x))
        if energy <= bound + tol:
            return InfeasibleMinimum("optimal", energy, x, f_enc, f_conf, time.perf_counter() - t0)
    return None
