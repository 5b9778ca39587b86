r"""Models that are not difference-band problems: integer variables, their own penalty terms, their
own exact model (docs/model.md §8, the appendix's manoeuvre and global models).

A :class:`GeneralProblem` has integer variables X_u ∈ {0, …, size_u − 1} (:class:`IntVar`), each
with a cost c_u(l) in minutes for each value l, and three things a subclass writes:

- :meth:`~GeneralProblem.penalties`: the model's constraint terms, in the linear *indicator
  forms* of the configured encoding ([lo ≤ X_u ≤ hi], :meth:`Forms.ind`) and plain bits, with AND
  auxiliaries z = x·y for products of two indicators (:meth:`Forms.and_bit`, penalised by the
  appendix's s(x, y, z) = 3z + xy − 2xz − 2yz, 0 iff z = xy and ≥ 1 otherwise on 0/1 values);
- :meth:`~GeneralProblem.nogoods`: the forbidden combinations of values, as conjunctions of
  (key, value); a schedule is feasible iff none holds. One source for the exact model (each nogood
  is a hard clause), the decoding's feasibility and the validity maps' infeasible states;
- :meth:`~GeneralProblem.resolution`: what the values mean for the flights.

The QUBO is then

.. math::  f = λ_{delay} \sum_u c_u(X_u)/s + λ_{encoding} \sum_u f_{encoding,u}
              + λ_{conflict}\big(f_{conflict} + w_{cons} f_{consistency}\big),

and a model's penalty terms must be 0 exactly on the nogood-free values (with every auxiliary equal
to its product) and at least 1 otherwise, integer-valued and ≥ 0 on every state of the one-hot and
binary encodings; then λ_encoding, λ_conflict > E* certifies the weights as in
:mod:`atmexp.exact.reference` (``consistency_weight`` w_cons ≥ 1). Domain wall's indicators reach −1
off its valid states, so there the weights are checked by the exact QUBO minimum instead.

The exact optimum is weighted MaxSAT (RC2): one-hot value literals per variable (exactly one),
each nogood a hard clause, soft clauses ¬[X_u = l] of weight c_u(l) in units of 1/1000 minute
(models round their costs to that unit, so the optimum is exact), interruptible with the proven
lower bound as :mod:`atmexp.exact.delay_maxsat` does.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property

import dimod
import numpy as np
from pysat.formula import WCNF, IDPool

from atmexp.fingerprint import fingerprint
from atmexp.instances.instance import Instance
from atmexp.qubo.encodings import Encoding, Part, Terms
from atmexp.qubo.grid import DelayGrid
from atmexp.qubo.model import Decoded, PenaltyWeights, Qubo
from atmexp.standards import DELTA_T_MIN

#: Costs are whole multiples of this many minutes (the exact model's integer weights).
COST_UNIT = Fraction(1, 1000)

Nogood = tuple[tuple[str, int], ...]


def round_cost(minutes: float) -> float:
    """``minutes`` rounded to :data:`COST_UNIT`."""
    return float(Fraction(round(Fraction(minutes) / COST_UNIT)) * COST_UNIT)


@dataclass(frozen=True)
class IntVar:
    """X ∈ {0, …, size − 1}. ``cost[l]``: minutes when X = l (empty: none). ``plain``: a 0/1
    variable written as one bit "a[key]" in every encoding (the appendix's manoeuvre bits).
    ``key`` must not be all digits (those are the departure-delay model's flight labels)."""

    key: str
    size: int
    cost: tuple[float, ...] = ()
    flight: int | None = None
    role: str = ""
    plain: bool = False

    def __post_init__(self) -> None:
        if self.key.isdigit() or self.size < 1 or (self.plain and self.size != 2):
            raise ValueError(f"variable {self.key!r}: bad key or size {self.size}")
        if self.cost and len(self.cost) != self.size:
            raise ValueError(f"variable {self.key!r}: {len(self.cost)} costs for {self.size} values")

    @property
    def nd(self) -> int:
        return self.size - 1


def _linear(cost: tuple[float, ...]) -> bool:
    """c(l) = c(1)·l for every value l."""
    return len(cost) >= 2 and all(c == cost[1] * l for l, c in enumerate(cost))


def _any_costs(problem: GeneralProblem) -> bool:
    return True


def _linear_costs(problem: GeneralProblem) -> bool:
    """Every cost of a variable written in the encoding's bits is linear in the index: a value
    indicator in f_delay would bring product variables the AND-gate strengths do not cover."""
    return not any(v.cost and not v.plain and not _linear(v.cost) for v in problem.variables)


#: Encodings whose indicators are 0/1 on every state the certificate covers (module docstring),
#: with what each needs of the problem besides.
CERTIFIED_ENCODINGS = {"one_hot": _any_costs, "binary": _linear_costs}


def _prune(part: Part) -> None:
    for key in [k for k, c in part.linear.items() if c == 0]:
        del part.linear[key]
    for key in [k for k, c in part.quadratic.items() if c == 0]:
        del part.quadratic[key]


def plain_label(key: str) -> str:
    return f"a[{key}]"


class Forms:
    """Indicator forms of one encoding, and the parts a model's penalties are added to."""

    def __init__(self, problem: GeneralProblem, encoding: Encoding):
        self.encoding = encoding
        self.var = {v.key: v for v in problem.variables}
        self.conflict = Part()
        self.consistency = Part()
        self.aux: list[tuple[str, tuple[str, int], tuple[str, int]]] = []

    def ind(self, key: str, lo: int, hi: int | None = None) -> dict:
        """[lo ≤ X_key ≤ hi] (hi = lo when None) as a linear form; {} when the band is empty."""
        v = self.var[key]
        hi = lo if hi is None else hi
        lo, hi = max(lo, 0), min(hi, v.nd)
        if lo > hi:
            return {}
        if v.plain:
            bit = plain_label(key)
            return {None: 1.0} if (lo, hi) == (0, 1) else {bit: 1.0} if lo == 1 else {None: 1.0, bit: -1.0}
        return self.encoding.band(key, lo, hi, v.nd)

    def bit(self, key: str) -> dict:
        """X_key of a plain 0/1 variable."""
        return {plain_label(key): 1.0}

    def and_bit(self, name: str, x: tuple[str, int], y: tuple[str, int]) -> dict:
        """An auxiliary z = [X_u = α]·[X_v = β] for x = (u, α), y = (v, β) of two different
        variables, with s(x, y, z) added to f_consistency; returns z as a form."""
        z = {name: 1.0}
        self.aux.append((name, x, y))
        fx, fy = self.ind(*x), self.ind(*y)
        part = self.consistency
        part.add_linear(z, 3.0)
        part.add_product(fx, fy)
        part.add_product({k: -2.0 * c for k, c in fx.items()}, z)
        part.add_product({k: -2.0 * c for k, c in fy.items()}, z)
        return z


def add_square(part: Part, form: dict, scale: float = 1.0) -> None:
    """part += scale · form² for a linear form over 0/1 variables (x² = x)."""
    items = list(form.items())
    for a, (u, cu) in enumerate(items):
        for v, cv in items[a:]:
            c = scale * cu * cv * (1 if u == v else 2)
            if u is None and v is None:
                part.offset += c
            elif u is None or v is None:
                part.add_linear({v if u is None else u: c})
            elif u == v:
                part.add_linear({u: c})
            else:
                part.add_quadratic(u, v, c)


@dataclass(frozen=True, eq=False)
class GeneralProblem:
    """A model's problem (module docstring); subclasses add their data and the three hooks."""

    model: str
    base: Instance
    grid: DelayGrid
    variables: tuple[IntVar, ...]
    consistency_weight: float = 1.0
    delta_t: int = DELTA_T_MIN
    data: dict = field(default_factory=dict)

    # ---------------------------------------------------------------- what a model writes

    def penalties(self, forms: Forms) -> None:
        raise NotImplementedError

    def nogoods(self) -> Iterable[Nogood]:
        raise NotImplementedError

    def resolution(self, values: dict[str, int]):
        raise NotImplementedError

    # ---------------------------------------------------------------- shared

    @property
    def flights(self) -> tuple[str, ...]:
        """The variables' keys (what "flights" are to the stages that take an instance)."""
        return tuple(v.key for v in self.variables)

    @property
    def num_flights(self) -> int:
        return len(self.variables)

    @cached_property
    def var(self) -> dict[str, IntVar]:
        return {v.key: v for v in self.variables}

    @cached_property
    def nogood_list(self) -> tuple[Nogood, ...]:
        return tuple(self.nogoods())

    def cost(self, values: dict[str, int]) -> float:
        return float(sum(v.cost[values[v.key]] for v in self.variables if v.cost))

    def is_feasible(self, values: dict[str, int]) -> bool:
        return not any(all(values[k] == l for k, l in ng) for ng in self.nogood_list)

    @property
    def fingerprint(self) -> str:
        return fingerprint(
            {
                "model": self.model,
                "base": self.base.fingerprint,
                "grid": [self.grid.delay_step, self.grid.max_delay],
                "delta_t": self.delta_t,
                "consistency_weight": self.consistency_weight,
                "variables": [[v.key, v.size, list(v.cost), v.plain] for v in self.variables],
                # the path order the model's relations follow (not in the base fingerprint)
                "order": [self.base.conflicts_of(f) for f in self.base.flights],
                "data": self.data,
            }
        )

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "base": self.base.to_dict(),
            "data": self.data,
            "variables": [[v.key, v.size, list(v.cost), v.flight, v.role, v.plain] for v in self.variables],
        }

    def certifies(self, encoding: Encoding, weights: PenaltyWeights, optimum_energy: float) -> bool:
        """λ_e, λ_c > E* in an encoding of :data:`CERTIFIED_ENCODINGS` whose needs the problem meets
        (module docstring)."""
        covers = CERTIFIED_ENCODINGS.get(encoding.name)
        return (
            covers is not None
            and covers(self)
            and self.consistency_weight >= 1
            and weights.encoding > optimum_energy
            and weights.conflict > optimum_energy
        )

    # ---------------------------------------------------------------- the QUBO

    def build_qubo(self, *, weights: PenaltyWeights, encoding: Encoding, delta_t: int = DELTA_T_MIN) -> GeneralQubo:
        unit = weights.delay_unit(self.grid)
        forms = Forms(self, encoding)
        delay, enc_part = Part(), Part()
        bits: list[str] = []
        for v in self.variables:
            if v.plain:
                bits.append(plain_label(v.key))
                delay.linear.setdefault(plain_label(v.key), 0.0)
            else:
                bits.extend(encoding.bits(v.key, v.nd))
                pen = encoding.penalty(v.key, v.nd)
                enc_part.add_linear(pen.linear)
                for (a, b), c in pen.quadratic.items():
                    enc_part.add_quadratic(a, b, c)
                enc_part.offset += pen.offset
            if v.cost and _linear(v.cost) and not v.plain:
                # c(l) = c(1)·l: the index form, which needs no product variable in binary
                delay.add_linear(encoding.index(v.key, v.nd), v.cost[1] / unit)
            elif v.cost:
                for l, c in enumerate(v.cost):
                    if c:
                        delay.add_linear(forms.ind(v.key, l), c / unit)
        self.penalties(forms)
        conflict = forms.conflict
        w = self.consistency_weight
        conflict.add_linear(forms.consistency.linear, w)
        for (a, b), c in forms.consistency.quadratic.items():
            conflict.add_quadratic(a, b, w * c)
        conflict.offset += w * forms.consistency.offset
        aux = [name for name, _, _ in forms.aux]
        for part in (delay, enc_part, conflict):
            _prune(part)  # coefficients that cancelled would leave idle product qubits
        known = set(bits) | set(aux)
        used = {x for part in (delay, enc_part, conflict) for x in part.variables()} - known
        products = tuple(encoding.products(used, 0))
        terms = Terms(delay, enc_part, conflict, tuple(bits) + tuple(aux) + tuple(p for p, _, _ in products), products)
        terms = encoding.reinforce(terms, self, 0)
        linear = {
            x: weights.delay * delay.linear.get(x, 0.0)
            + weights.encoding * enc_part.linear.get(x, 0.0)
            + weights.conflict * conflict.linear.get(x, 0.0)
            for x in terms.variables
        }
        quadratic: dict[tuple[str, str], float] = {}
        for part, wt in ((terms.encoding, weights.encoding), (terms.conflict, weights.conflict)):
            for (a, b), c in part.quadratic.items():
                key = (b, a) if (b, a) in quadratic else (a, b)
                quadratic[key] = quadratic.get(key, 0.0) + wt * c
        offset = (
            weights.delay * delay.offset
            + weights.encoding * terms.encoding.offset
            + weights.conflict * terms.conflict.offset
        )
        bqm = dimod.BinaryQuadraticModel(linear, quadratic, offset, dimod.BINARY)
        return GeneralQubo(
            bqm=bqm,
            instance=self,
            grid=self.grid,
            weights=weights,
            encoding=encoding,
            terms=terms,
            delta_t=delta_t,
            aux=tuple(forms.aux),
        )

    def violation_patterns(self, qubo: GeneralQubo) -> Iterator[tuple[tuple[str, bool], ...]]:
        """Conjunctions of literals whose disjunction holds exactly on the infeasible states (for
        validity maps): a variable's bits invalid, an auxiliary wrong, or a nogood."""
        enc = qubo.encoding
        for v in self.variables:
            if not v.plain:
                yield from enc.invalid_patterns(v.key, v.nd)
        for p, u, w in qubo.terms.products:
            yield ((p, True), (u, False))
            yield ((p, True), (w, False))
            yield ((p, False), (u, True), (w, True))
        for name, x, y in qubo.aux:
            # z = 1 while a factor's value does not hold: on valid bits, some literal of it is false.
            for factor in (x, y):
                for lit, val in self._literals(enc, factor):
                    yield ((name, True), (lit, not val))
            yield ((name, False), *self._literals(enc, x), *self._literals(enc, y))
        for ng in self.nogood_list:
            yield tuple(lit for kv in ng for lit in self._literals(enc, kv))

    def _literals(self, enc: Encoding, kv: tuple[str, int]) -> tuple[tuple[str, bool], ...]:
        """A conjunction that holds, on valid bits, exactly when X_key = value."""
        key, l = kv
        v = self.var[key]
        if v.plain:
            return ((plain_label(key), bool(l)),)
        return enc.value_literals(key, l, v.nd)

    # ---------------------------------------------------------------- the exact optimum

    def solve_exact(self, *, timeout_s: float | None = None, solver: str = "rc2", num_workers: int = 1, seed: int = 0):
        """The exact optimum by RC2 (module docstring) or, with ``solver="cpsat"``, by CP-SAT
        (:mod:`atmexp.models.cpsat`; ``num_workers``, ``seed`` are its), as a
        :class:`~atmexp.exact.DelaySolution` whose ``delays`` are the variables' values (indices)."""
        t0 = time.perf_counter()
        if solver not in ("rc2", "cpsat"):
            raise ValueError(f"solver={solver!r} is not one of rc2, cpsat")
        if solver == "cpsat":
            from atmexp.models.cpsat import add_nogoods, solve_value_model, value_model

            model, b = value_model(self)
            add_nogoods(model, b, self.nogood_list)
            return solve_value_model(self, model, b, t0=t0, timeout_s=timeout_s, num_workers=num_workers, seed=seed)
        pool, wcnf, lit = value_wcnf(self.variables)
        for ng in self.nogood_list:
            wcnf.append([-lit[kv] for kv in ng])
        return solve_value_wcnf(self, wcnf, lit, t0=t0, timeout_s=timeout_s)


def value_wcnf(variables) -> tuple[IDPool, WCNF, dict[tuple[str, int], int]]:
    """(pool, WCNF, literal of [X = l] by (key, l)): exactly one value per variable, and a soft
    clause ¬[X = l] weighing c(l) in :data:`COST_UNIT`."""
    pool, wcnf = IDPool(), WCNF()
    lit = {(v.key, l): pool.id((v.key, l)) for v in variables for l in range(v.size)}
    for v in variables:
        xs = [lit[(v.key, l)] for l in range(v.size)]
        wcnf.append(xs)
        for a in range(v.size):
            for b in range(a + 1, v.size):
                wcnf.append([-xs[a], -xs[b]])
        for l, c in enumerate(v.cost):
            units = round(Fraction(c) / COST_UNIT)
            if units:
                wcnf.append([-xs[l]], weight=int(units))
    return pool, wcnf, lit


def solve_value_wcnf(problem: GeneralProblem, wcnf: WCNF, lit, *, t0: float, timeout_s: float | None):
    """RC2 on ``wcnf`` (built on :func:`value_wcnf`), interruptible with the bound proven so far."""
    from atmexp.exact.delay_maxsat import DelaySolution
    from atmexp.exact.rc2 import TimedRC2, run

    deadline = t0 + timeout_s if timeout_s else None
    with TimedRC2(wcnf, solver="g4", exhaust=True, minz=True) as rc2:
        model = run(rc2, deadline)
        res, cost = rc2.result, rc2.cost
    elapsed = time.perf_counter() - t0
    n = len(wcnf.hard) + len(wcnf.soft)
    if res is True:
        true = {x for x in model if x > 0}
        values = {v.key: next(l for l in range(v.size) if lit[(v.key, l)] in true) for v in problem.variables}
        total = problem.cost(values)
        return DelaySolution(
            "optimal", total, values, total, elapsed, "direct", n, upper_bound=total, best_delays=values
        )
    if res is False:
        return DelaySolution("infeasible", None, None, math.inf, elapsed, "direct", n)
    return DelaySolution("timeout", None, None, float(cost * COST_UNIT), elapsed, "direct", n)


@dataclass(frozen=True, eq=False)
class GeneralQubo(Qubo):
    """The QUBO of a :class:`GeneralProblem` (same interface as :class:`~atmexp.qubo.model.Qubo`):
    ``decode`` gives each variable's value (index) in ``delays`` and the cost in ``total_delay``."""

    aux: tuple[tuple[str, tuple[str, int], tuple[str, int]], ...] = ()

    @property
    def num_ancillas(self) -> int:
        return len(self.terms.products) + len(self.aux)

    @cached_property
    def flight_bits(self) -> tuple[tuple[str, ...], ...]:
        return tuple(
            (plain_label(v.key),) if v.plain else self.encoding.bits(v.key, v.nd) for v in self.instance.variables
        )

    def assignment(self, values: dict[str, int]) -> dict[str, int]:
        """The sample writing ``values`` (index per key), auxiliaries equal to their products."""
        out: dict[str, int] = {}
        for v, bits in zip(self.instance.variables, self.flight_bits):
            state = (values[v.key],) if v.plain else self.encoding.state(values[v.key], v.nd)
            out.update(zip(bits, state))

        for name, (u, a), (w, b) in self.aux:
            out[name] = int(values[u] == a and values[w] == b)
        for p, u, w in self.terms.products:
            out[p] = out[u] * out[w]
        return out

    def decode(self, samples: np.ndarray) -> Decoded:
        samples = np.asarray(samples, dtype=np.int8)
        reads = len(samples)
        values = np.empty((reads, len(self.instance.variables)), dtype=np.int64)
        ok = np.ones(reads, dtype=bool)
        start = 0
        for c, (v, bits) in enumerate(zip(self.instance.variables, self.flight_bits)):
            block = samples[:, start : start + len(bits)]
            start += len(bits)
            if v.plain:
                valid, a = np.ones(reads, dtype=bool), block[:, 0].astype(np.int64)
            else:
                valid, a = self.encoding.decode(block, v.nd)
            ok &= valid
            values[:, c] = np.where(valid, a, -1)
        feasible = ok & self.feasible_values(values)
        costs = np.zeros(reads)
        for c, v in enumerate(self.instance.variables):
            if v.cost:
                costs += np.where(ok, np.asarray(v.cost)[np.clip(values[:, c], 0, v.nd)], 0.0)
        return Decoded(encoding_ok=ok, feasible=feasible, delays=values, total_delay=np.where(feasible, costs, -1.0))

    def feasible_values(self, values: np.ndarray) -> np.ndarray:
        """Per row of decoded values (columns in variable order): no nogood holds."""
        return self.nogoods_clear(values, self.instance.nogood_list)

    def nogoods_clear(self, values: np.ndarray, nogoods) -> np.ndarray:
        clear = np.ones(len(values), dtype=bool)
        for ng in nogoods:
            hit = np.ones(len(values), dtype=bool)
            for key, l in ng:
                hit &= values[:, self._column[key]] == l
            clear &= ~hit
        return clear

    @cached_property
    def _column(self) -> dict[str, int]:
        return {v.key: c for c, v in enumerate(self.instance.variables)}

    def delay_energy(self, total_delay_minutes: float) -> float:
        return self.weights.delay * total_delay_minutes / self.weights.delay_unit(self.grid)

    def certifies(self, optimum_energy: float) -> bool:
        return self.instance.certifies(self.encoding, self.weights, optimum_energy)

    @property
    def fingerprint(self) -> str:
        return fingerprint(
            {
                "problem": self.instance.fingerprint,
                "weights": [self.weights.encoding, self.weights.conflict, self.weights.delay, self.weights.delay_scale],
                "delta_t": self.delta_t,
                "encoding": self.encoding.name,
            }
        )
