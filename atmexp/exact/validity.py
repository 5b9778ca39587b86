r"""Penalty-weight validity maps (the study's Fig. 11) and the certified weights, in any encoding.

For an instance, a grid, an encoding and λ_delay, the QUBO is f = λ_delay f_delay + λ_e f_encoding
+ λ_c f_conflict (:mod:`atmexp.qubo.model`). Split the assignments x into *feasible* ones (every
flight's bits a valid state of the encoding, every auxiliary equal to its product, and no conflict
real: f_encoding = f_conflict = 0) and *infeasible* ones (at least one constraint broken):

.. math::

    E_{feas} = \min_{x\ feasible} f = λ_{delay} D^* / s, \qquad
    E_{inf}(λ_e, λ_c) = \min_{x\ infeasible} f(x),

with D* the exact delay optimum on the grid (:func:`~atmexp.exact.delay_maxsat.solve_delays`) and
s = d_max (normalized) or 1 (minutes); E_feas does not depend on the penalty weights.

**Validity, robust to ties.** The pair (λ_e, λ_c) is *valid* iff E_inf > E_feas (strictly, up to
a relative tolerance of 1e-9): then every minimiser of f is feasible, whichever one a solver
returns. At a tie (E_inf = E_feas) some minimiser breaks a constraint and the pair is *invalid*.
This is what is computed here, exactly, with two solves per point: E_feas once (delay MaxSAT), and
E_inf by weighted MaxSAT on the QUBO with hard clauses forcing a violation
(:func:`~atmexp.exact.infeasible.infeasible_minimum`).

**Monotone in a weight whose part is non-negative.** E_inf is a minimum of functions linear in
(λ_e, λ_c) with slopes (f_encoding(x), f_conflict(x)). Where a part is ≥ 0 on every state (both in
one-hot and binary; f_encoding only in domain wall, whose conflict part can be negative off the
valid states), E_inf is non-decreasing and concave in that weight; E_feas is constant. Hence
validity along such an axis switches at most once, from invalid to valid, and bisection between two
adjacent grid points of different validity converges to the boundary. In one-hot and binary the
valid region is an intersection of half-planes λ_e a + λ_c b > E_feas − λ_delay g (one per
infeasible x with f_encoding = a, f_conflict = b, f_delay = g): a *box* {λ_e > t_e} ∩ {λ_c > t_c}
exactly when the binding half-planes are those of assignments breaking only one kind of
constraint. On the grid: box-shaped iff valid(λ_e, λ_c) = valid(λ_e, λ_c^max) ∧ valid(λ_e^max, λ_c)
at every point. Along a non-monotone axis bisection still finds a switch inside each bracket, and
no exact switch is claimed.

**Certified weights** (:func:`certified_weights`): each encoding proves a sufficient bound
(:meth:`~atmexp.qubo.encodings.Encoding.certifies`, derived in its module). In one-hot and binary
every infeasible x has f_encoding ≥ 1 or f_conflict ≥ 1 with no negative part, so λ_e, λ_c > E_feas
suffices; domain wall, whose encoding penalty is weighted per flight by its conflicts, needs
λ_e ≥ λ_c as well (or a larger margin on λ_e when λ_e < λ_c).
The smallest weights a bound proves valid are taken with a margin, a fraction ``margin`` of one
delay step's energy λ_delay Δ_d / s (default 1 %), which keeps the weights exact small fractions.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from typing import Protocol, runtime_checkable

import numpy as np

from atmexp.exact.delay_maxsat import solve_delays
from atmexp.exact.infeasible import TIE_RTOL, infeasible_minimum
from atmexp.exact.reference import certify
from atmexp.instances.instance import Instance
from atmexp.progress import progress as progress_of
from atmexp.qubo.encodings import Encoding
from atmexp.qubo.encodings.one_hot import OneHot
from atmexp.qubo.model import DelayGrid, PenaltyWeights, build_qubo
from atmexp.standards import DELTA_T_MIN


@dataclass(frozen=True)
class PointResult:
    """One evaluated weight pair. ``valid`` None when undecided (timeout)."""

    encoding: float
    conflict: float
    valid: bool | None
    infeasible_energy: float | None
    encoding_violations: float | None
    conflict_violations: float | None


@dataclass(frozen=True)
class BoundaryPoint:
    """The validity switch along ``axis`` ("encoding" or "conflict") with the other weight fixed at
    ``fixed``: invalid at ``invalid``, valid at ``valid`` (after the bisection steps), and the exact
    switch point when the line search of :func:`validity_map` found it."""

    axis: str
    fixed: float
    invalid: float
    valid: float
    switch: float | None = None  # exact: invalid at switch, valid for every λ above it

    @property
    def midpoint(self) -> float:
        return 0.5 * (self.invalid + self.valid)


@dataclass(frozen=True)
class ValidityMap:
    """A validity map over ``lambdas_encoding`` × ``lambdas_conflict``.

    ``valid[a][b]`` is the validity at (lambdas_encoding[a], lambdas_conflict[b]); ``status``:
    ok | infeasible (no feasible assignment on the grid: nothing is valid) | timeout (some point
    undecided, its entry None). ``threshold_encoding`` is the smallest λ_encoding found valid (over
    the grid and the refined boundary; by monotonicity it is on the line λ_conflict = max) and
    ``threshold_encoding_invalid`` the largest invalid λ_encoding on that line, so the switch lies
    between; ``switch_encoding`` is that switch exactly when found (valid iff λ_encoding >
    switch_encoding on that line). Likewise for conflict, on the line λ_encoding = max. The
    monotonicity these statements rest on holds along the encoding's monotone axes only (both in
    one-hot and binary, λ_encoding in domain wall); along another axis no exact switch is claimed.
    """

    status: str
    lambdas_encoding: tuple[float, ...]
    lambdas_conflict: tuple[float, ...]
    valid: tuple[tuple[bool | None, ...], ...]
    points: tuple[PointResult, ...]
    boundary: tuple[BoundaryPoint, ...]
    feasible_energy: float
    total_delay: int | None
    threshold_encoding: float | None
    threshold_encoding_invalid: float | None
    threshold_conflict: float | None
    threshold_conflict_invalid: float | None
    switch_encoding: float | None
    switch_conflict: float | None
    box_shaped: bool | None
    delay_weight: float
    delay_scale: str
    grid: DelayGrid
    time_s: float

    def as_array(self) -> np.ndarray:
        """valid as a float array (1 valid, 0 invalid, NaN undecided), axis 0 = encoding."""
        return np.array([[np.nan if v is None else float(v) for v in row] for row in self.valid])


def _evaluate(args) -> PointResult:
    instance, grid, encoding, lam_e, lam_c, delay_weight, delay_scale, delta_t, e_feas, timeout_s = args
    weights = PenaltyWeights(encoding=lam_e, conflict=lam_c, delay=delay_weight, delay_scale=delay_scale)
    q = build_qubo(instance, grid=grid, weights=weights, encoding=encoding, delta_t=delta_t)
    m = infeasible_minimum(q, timeout_s=timeout_s)
    if m.status != "optimal":
        return PointResult(lam_e, lam_c, None, None, None, None)
    valid = m.energy > e_feas + TIE_RTOL * max(1.0, abs(e_feas))
    return PointResult(lam_e, lam_c, bool(valid), m.energy, m.encoding_violations, m.conflict_violations)


def _exact_switches(brackets, points, e_feas: float, run, steps: int, axes: frozenset[str]):
    """Exact switch points by a Newton (Dinkelbach) search from the invalid end of each bracket,
    along the ``axes`` in which validity is monotone (the encoding's
    :attr:`~atmexp.qubo.encodings.Encoding.monotone_axes`).

    At an invalid λ the minimiser x found has energy E_x(λ) = λ_e a + λ_c b + c (a = f_encoding,
    b = f_conflict of x), linear along the axis with slope a (or b) > 0. Its root t of E_x(t) =
    E_feas satisfies E_inf(t) ≤ E_feas, so t is invalid. If E_inf(t) = E_feas (a tie), every
    assignment has either E ≥ E_feas at t and a positive slope, or would contradict the valid end of
    the bracket, so every λ > t is valid: t is the switch. Otherwise the new minimiser gives the
    next step. Returns ({(axis, fixed): switch}, the points evaluated).
    """
    by_key = {(p.encoding, p.conflict): p for p in points}
    found: dict[tuple[str, float], float] = {}
    evaluated: list[PointResult] = []
    active = []
    for axis, fixed, inv, _val in brackets:
        if axis not in axes:
            continue
        p = by_key.get((inv, fixed) if axis == "encoding" else (fixed, inv))
        if p is not None and p.valid is False:
            active.append((axis, fixed, p))
    tol = TIE_RTOL * max(1.0, abs(e_feas))
    for _ in range(steps):
        tasks, keys = [], []
        for axis, fixed, p in active:
            slope = p.encoding_violations if axis == "encoding" else p.conflict_violations
            if not slope or slope < 0:
                continue
            lam = p.encoding if axis == "encoding" else p.conflict
            # Snap to a small-denominator fraction (the switches are rationals with denominators
            # dividing k·d_max) so that the QUBO stays exact for qubo_wcnf; a wrong snap only
            # fails the tie test below and never produces a false claim.
            t = float(Fraction(lam + (e_feas - p.infeasible_energy) / slope).limit_denominator(10**4))
            tasks.append((t, fixed) if axis == "encoding" else (fixed, t))
            keys.append((axis, fixed, t))
        if not tasks:
            break
        results = run(tasks, "exact")
        evaluated.extend(results)
        active = []
        for (axis, fixed, t), r in zip(keys, results):
            if r.valid is None or r.valid:
                continue  # undecided, or float noise: leave the bracket as bisection left it
            if abs(r.infeasible_energy - e_feas) <= tol:
                found[(axis, fixed)] = t
            else:
                active.append((axis, fixed, r))
    return found, evaluated


def _box_shaped(valid: list[list[bool | None]]) -> bool | None:
    if any(v is None for row in valid for v in row):
        return None
    last_e, last_c = len(valid) - 1, len(valid[0]) - 1
    return all(
        valid[a][b] == (valid[a][last_c] and valid[last_e][b]) for a in range(len(valid)) for b in range(len(valid[0]))
    )


class _Evaluator:
    """Evaluates weight pairs, over ``workers`` processes (1: in this process); a context manager
    that shuts its pool down."""

    def __init__(self, job, *, workers: int, progress: bool):
        self.job, self.workers, self.progress = job, workers, progress
        self.pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None

    def __enter__(self) -> _Evaluator:
        return self

    def __exit__(self, *exc) -> None:
        if self.pool:
            self.pool.shutdown()

    def __call__(self, tasks: list[tuple[float, float]], what: str) -> list[PointResult]:
        args = [self.job(a, b) for a, b in tasks]
        if self.pool:
            it = self.pool.map(_evaluate, args, chunksize=max(1, len(args) // (8 * self.workers)))
        else:
            it = map(_evaluate, args)
        if self.progress:
            it = progress_of(it, desc=f"validity_map {what}", total=len(args), unit="point")
        return list(it)


def _grid_brackets(grid_valid, lam_e, lam_c) -> list[list]:
    """[axis, fixed, invalid, valid] for each pair of adjacent grid points going invalid → valid:
    along encoding (fixed λ_c), then along conflict (fixed λ_e)."""
    brackets: list[list] = []
    for ib, c in enumerate(lam_c):
        for ia in range(len(lam_e) - 1):
            lo, hi = grid_valid[ia][ib], grid_valid[ia + 1][ib]
            if lo is False and hi is True:
                brackets.append(["encoding", c, lam_e[ia], lam_e[ia + 1]])
    for ia, a in enumerate(lam_e):
        for ib in range(len(lam_c) - 1):
            lo, hi = grid_valid[ia][ib], grid_valid[ia][ib + 1]
            if lo is False and hi is True:
                brackets.append(["conflict", a, lam_c[ib], lam_c[ib + 1]])
    return brackets


def _bisect(brackets: list[list], run, steps: int) -> list[PointResult]:
    """Halve each bracket ``steps`` times, in place; the points evaluated. A bracket whose midpoint
    is undecided stays as it is and is refined no further."""
    refined: list[PointResult] = []
    active = brackets[:]
    for _ in range(steps):
        if not active:
            break
        mids = [(0.5 * (br[2] + br[3]), br) for br in active]
        tasks = [(m, br[1]) if br[0] == "encoding" else (br[1], m) for m, br in mids]
        results = run(tasks, "refine")
        refined.extend(results)
        keep = []
        for (m, br), r in zip(mids, results):
            if r.valid is None:
                continue
            if r.valid:
                br[3] = m
            else:
                br[2] = m
            keep.append(br)
        active = keep
    return refined


def _along(axis: str):
    """(the weight along ``axis``, the fixed one) of a point."""
    if axis == "encoding":
        return lambda p: p.encoding, lambda p: p.conflict
    return lambda p: p.conflict, lambda p: p.encoding


def _boundary(points, lam_e, lam_c, switches) -> list[BoundaryPoint]:
    """The final bracket of each grid line, rebuilt from every evaluated point (grid + refinement)."""
    boundary = []
    for axis in ("encoding", "conflict"):
        key, fixed_of = _along(axis)
        lines: dict[float, list[PointResult]] = {}
        for p in points:
            lines.setdefault(fixed_of(p), []).append(p)
        for fixed in lam_c if axis == "encoding" else lam_e:
            line = lines.get(fixed, [])
            inval = [key(p) for p in line if p.valid is False]
            val = [key(p) for p in line if p.valid is True]
            if inval and val and max(inval) < min(val):
                boundary.append(BoundaryPoint(axis, fixed, max(inval), min(val), switches.get((axis, fixed))))
    return boundary


def _threshold(points, axis: str) -> tuple[float | None, float | None]:
    """(smallest valid weight along ``axis``, largest invalid one below it on the same line)."""
    key, fixed_of = _along(axis)
    valid_pts = [p for p in points if p.valid]
    if not valid_pts:
        return None, None
    best = min(valid_pts, key=key)
    same = [key(p) for p in points if p.valid is False and fixed_of(p) == fixed_of(best) and key(p) < key(best)]
    return key(best), (max(same) if same else None)


def validity_map(
    instance: Instance,
    *,
    grid: DelayGrid,
    lambdas_encoding,
    lambdas_conflict,
    encoding: Encoding | None = None,
    delay_weight: float = 1.0,
    delay_scale: str = "normalized",
    refine_steps: int = 6,
    exact_steps: int = 4,
    workers: int = 1,
    timeout_s: float | None = None,
    progress: bool = False,
    delta_t: int = DELTA_T_MIN,
) -> ValidityMap:
    """Evaluate validity on the grid, bisect each switch ``refine_steps`` times, then locate it
    exactly by at most ``exact_steps`` line-search steps (see :func:`_exact_switches`).

    Points run in parallel over ``workers`` processes (1: in this process). ``timeout_s`` bounds
    each exact solve (the delay optimum, and E_inf at each point); an undecided point is recorded
    as None and skipped by the refinement. With ``progress``, a bar or log lines (:mod:`atmexp.progress`). Cost: one
    weighted MaxSAT per point, (grid points + 2 · refine_steps · number of switches) in all;
    meant for QUBOs up to about 60 variables. Deterministic: no randomness enters. ``encoding``
    defaults to one-hot; exact switches are searched only along its monotone axes.
    """
    t0 = time.perf_counter()
    encoding = encoding if encoding is not None else OneHot()
    lam_e = tuple(float(v) for v in lambdas_encoding)
    lam_c = tuple(float(v) for v in lambdas_conflict)
    if not lam_e or not lam_c or list(lam_e) != sorted(set(lam_e)) or list(lam_c) != sorted(set(lam_c)):
        raise ValueError("lambdas_encoding and lambdas_conflict must be non-empty, strictly increasing")
    sol = solve_delays(instance, grid=grid, timeout_s=timeout_s, delta_t=delta_t)
    unit = PenaltyWeights(delay_scale=delay_scale).delay_unit(grid)
    common = dict(
        lambdas_encoding=lam_e, lambdas_conflict=lam_c, delay_weight=delay_weight, delay_scale=delay_scale, grid=grid
    )
    if sol.status != "optimal":
        status = "infeasible" if sol.status == "infeasible" else "timeout"
        fill = False if status == "infeasible" else None
        grid_valid = tuple(tuple(fill for _ in lam_c) for _ in lam_e)
        return ValidityMap(
            status,
            valid=grid_valid,
            points=(),
            boundary=(),
            feasible_energy=math.inf,
            total_delay=None,
            threshold_encoding=None,
            threshold_encoding_invalid=None,
            threshold_conflict=None,
            threshold_conflict_invalid=None,
            switch_encoding=None,
            switch_conflict=None,
            box_shaped=None,
            time_s=time.perf_counter() - t0,
            **common,
        )
    e_feas = delay_weight * sol.total_delay / unit
    job = lambda a, b: (instance, grid, encoding, a, b, delay_weight, delay_scale, delta_t, e_feas, timeout_s)  # noqa: E731

    with _Evaluator(job, workers=workers, progress=progress) as run:
        pts = run([(a, b) for a in lam_e for b in lam_c], "grid")
        grid_valid = [[pts[ia * len(lam_c) + ib].valid for ib in range(len(lam_c))] for ia in range(len(lam_e))]
        brackets = _grid_brackets(grid_valid, lam_e, lam_c)
        refined = _bisect(brackets, run, refine_steps)
        switches, exact_pts = _exact_switches(brackets, pts + refined, e_feas, run, exact_steps, encoding.monotone_axes)
    allpts = pts + refined + exact_pts
    status = "timeout" if any(p.valid is None for p in allpts) else "ok"
    te, te_inv = _threshold(allpts, "encoding")
    tc, tc_inv = _threshold(allpts, "conflict")
    return ValidityMap(
        status,
        valid=tuple(tuple(r) for r in grid_valid),
        points=tuple(allpts),
        boundary=tuple(_boundary(allpts, lam_e, lam_c, switches)),
        feasible_energy=e_feas,
        total_delay=sol.total_delay,
        threshold_encoding=te,
        threshold_encoding_invalid=te_inv,
        threshold_conflict=tc,
        threshold_conflict_invalid=tc_inv,
        switch_encoding=switches.get(("encoding", lam_c[-1])),
        switch_conflict=switches.get(("conflict", lam_e[-1])),
        box_shaped=_box_shaped(grid_valid),
        time_s=time.perf_counter() - t0,
        **common,
    )


@runtime_checkable
class CertifiesWeights(Protocol):
    """A problem whose own structure decides whether an encoding's sufficient bound holds (a model's
    problem, :mod:`atmexp.models.general`): ``certifies(encoding, weights, optimum_energy)`` is
    True when ``weights`` are proven valid in ``encoding`` given E* = ``optimum_energy``."""

    def certifies(self, encoding: Encoding, weights: PenaltyWeights, optimum_energy: float) -> bool: ...


@dataclass(frozen=True)
class CertifiedWeights:
    """The smallest weights the sufficient bound proves valid; ``weights`` None when infeasible."""

    status: str  # optimal | infeasible | timeout
    weights: PenaltyWeights | None
    optimum_energy: float | None  # E_feas = λ_delay D*/s
    total_delay: int | None
    margin: float


def certified_weights(
    instance: Instance,
    *,
    grid: DelayGrid,
    encoding: Encoding | None = None,
    delay_weight: float = 1.0,
    delay_scale: str = "normalized",
    margin: float = 0.01,
    timeout_s: float | None = None,
    delta_t: int = DELTA_T_MIN,
) -> CertifiedWeights:
    """The smallest weights the encoding's sufficient bound proves valid, plus ``margin`` of one
    delay step's energy λ_delay Δ_d / s (:meth:`~atmexp.qubo.encodings.Encoding.certified`). A
    :class:`CertifiesWeights` problem that proves no bound in ``encoding`` gets none.

    In all three encodings: λ_encoding = λ_conflict = E_feas + margin · λ_delay Δ_d / s.
    ``margin`` (> 0) is a fraction of one delay step's energy. Returns status ``infeasible`` or
    ``timeout`` (weights None) when the delay optimum is not known.

    >>> from atmexp.instances import Instance
    >>> inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
    >>> certified_weights(inst, grid=DelayGrid(delay_step=3, max_delay=6)).weights.encoding  # 3/6 + 0.01·3/6
    0.505
    >>> from atmexp.qubo.encodings.domain_wall import DomainWall
    >>> w = certified_weights(inst, grid=DelayGrid(delay_step=3, max_delay=6), encoding=DomainWall()).weights
    >>> w.encoding, w.conflict
    (0.505, 0.505)
    """
    if margin <= 0:
        raise ValueError("margin must be positive: the sufficient bound is strict")
    encoding = encoding if encoding is not None else OneHot()
    sol = solve_delays(instance, grid=grid, timeout_s=timeout_s, delta_t=delta_t)
    if sol.status != "optimal":
        return CertifiedWeights(sol.status, None, None, None, margin)
    # Exact fractions, so that the weights (and the QUBO's coefficients) stay small-denominator
    # rationals that the exact QUBO solvers read without rounding.
    unit = Fraction(PenaltyWeights(delay_scale=delay_scale).delay_unit(grid)).limit_denominator()
    lam_d = Fraction(repr(float(delay_weight)))
    e_star = lam_d * Fraction(sol.total_delay) / unit
    unbounded = PenaltyWeights(encoding=math.inf, conflict=math.inf)
    if isinstance(instance, CertifiesWeights) and not instance.certifies(encoding, unbounded, float(e_star)):
        return CertifiedWeights(f"no bound proven for {encoding.name} in this model", None, None, None, margin)
    lam_e, lam_c = encoding.certified(
        e_star, Fraction(repr(float(margin))) * lam_d * grid.delay_step / unit, instance, grid, delta_t
    )
    weights = PenaltyWeights(encoding=float(lam_e), conflict=float(lam_c), delay=delay_weight, delay_scale=delay_scale)
    e_star = float(e_star)
    q = build_qubo(instance, grid=grid, weights=weights, encoding=encoding, delta_t=delta_t)
    assert certify(q, float(q.bqm.energy(q.assignment(sol.delays))))  # the bound, as reference.py tests it
    return CertifiedWeights("optimal", weights, e_star, sol.total_delay, margin)
