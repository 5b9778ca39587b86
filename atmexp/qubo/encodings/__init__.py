r"""How one flight's delay index a ∈ {0, …, N_d} is written in qubits (docs/model.md §8): the interface.

An :class:`Encoding` says, for flight i,

- its *variables*: the bits a read is decoded from (:meth:`~Encoding.bits`), then any auxiliary
  product variables it needs (:attr:`Terms.products`);
- its *penalty* f_{encoding,i}, a quadratic function of its variables that is 0 exactly on the
  valid states (:meth:`~Encoding.penalty`);
- the *band indicator* [lo ≤ a_i ≤ hi] on valid states as a **linear** form in its variables
  (:meth:`~Encoding.band`; the value indicator [a_i = l] is the band [l, l]), and the index a_i
  itself as a linear form (:meth:`~Encoding.index`, for f_delay);
- how bits decode to (valid, a_i) and what bits a valid index has (:meth:`~Encoding.decode`,
  :meth:`~Encoding.state`);
- what the exact solvers need: a conjunction of literals meaning a_i = l on valid states
  (:meth:`~Encoding.value_literals`), and conjunctions whose disjunction is "flight i's bits are
  not valid" (:meth:`~Encoding.invalid_patterns`);
- which penalty weights it proves valid (:meth:`~Encoding.certifies`, :meth:`~Encoding.certified`).

Because both indicators are linear, the conflict term of conflict k between flights i < j,

.. math::  f_{conflict,k} = \sum_{l=0}^{N_d} [a_i = l]\,[a_j \in F_k(l)],
           \qquad F_k(l) = \{m : Δ_d (l - m) \in B_k\},

is a sum of products of two linear forms, hence quadratic, in every encoding (F_k(l) is an interval
of indices, :meth:`~atmexp.qubo.grid.DelayGrid.forbidden_band`). On valid states it counts whether
conflict k is real, exactly as the one-hot f_conflict of docs/model.md §4 does.
:meth:`Encoding.terms` builds f_delay, f_encoding and f_conflict from these pieces (unit weights,
so that f = λ_delay f_delay + λ_encoding f_encoding + λ_conflict f_conflict is linear in the
weights); the QUBO builder, the exact solvers, validity maps and decoding use nothing else.

Options are registered in :data:`ENCODINGS` by the modules of this package (``encoding=<name>``).

>>> ENCODINGS.names()
('binary', 'domain_wall', 'one_hot')
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from atmexp.instances.instance import Instance
from atmexp.qubo.grid import DelayGrid
from atmexp.registry import Registry

ENCODINGS = Registry("encoding", key="encoding.name", packages=("atmexp.qubo.encodings",))

# A linear form: label → coefficient, the key None holding the constant.
Linear = dict
# A literal: (label, value), the bit ``label`` equal to ``value``; a pattern is a conjunction of them.
Literal = tuple[str, bool]


@dataclass
class EncodingConfig:
    """``name``: one_hot (the study's) | domain_wall | binary."""

    name: str = "one_hot"


@dataclass
class Part:
    """One unweighted part of f (f_delay, f_encoding or f_conflict) as linear and quadratic terms."""

    linear: dict[str, float] = field(default_factory=dict)
    quadratic: dict[tuple[str, str], float] = field(default_factory=dict)
    offset: float = 0.0

    def add_linear(self, form: Mapping, scale: float = 1.0) -> None:
        for v, c in form.items():
            if v is None:
                self.offset += scale * c
            else:
                self.linear[v] = self.linear.get(v, 0.0) + scale * c

    def add_quadratic(self, u: str, v: str, c: float) -> None:
        key = (u, v)
        self.quadratic[key] = self.quadratic.get(key, 0.0) + c

    def add_product(self, f: Mapping, g: Mapping) -> None:
        """Add f·g for linear forms f, g over disjoint variables (two different flights)."""
        for u, a in f.items():
            for v, b in g.items():
                if u is None and v is None:
                    self.offset += a * b
                elif u is None:
                    self.linear[v] = self.linear.get(v, 0.0) + a * b
                elif v is None:
                    self.linear[u] = self.linear.get(u, 0.0) + a * b
                else:
                    self.add_quadratic(u, v, a * b)

    def variables(self) -> Iterable[str]:
        yield from self.linear
        for u, v in self.quadratic:
            yield u
            yield v


@dataclass(frozen=True)
class Terms:
    """f_delay, f_encoding and f_conflict at unit weights, over ``variables`` (the flights' bits,
    flight-major, then the auxiliary variables); ``products`` lists each auxiliary p = u·v as
    (p, u, v), in an order where u and v are defined before p."""

    delay: Part
    encoding: Part
    conflict: Part
    variables: tuple[str, ...]
    products: tuple[tuple[str, str, str], ...] = ()


class Encoding:
    """One way of writing a flight's index in bits; subclasses register in :data:`ENCODINGS`.

    Every method takes the flight ``i`` and N_d = ``nd``; labels are strings (they survive JSON).
    """

    name: ClassVar[str]
    #: The weights along which validity is monotone: those whose part is ≥ 0 on every state.
    monotone_axes: ClassVar[frozenset[str]] = frozenset({"encoding", "conflict"})

    def num_bits(self, nd: int) -> int:
        raise NotImplementedError

    def bits(self, i: int, nd: int) -> tuple[str, ...]:
        """Labels of flight i's bits, in the order :meth:`decode` and :meth:`state` use."""
        raise NotImplementedError

    def index(self, i: int, nd: int) -> Linear:
        """a_i as a linear form in flight i's variables (on valid states)."""
        raise NotImplementedError

    def band(self, i: int, lo: int, hi: int, nd: int) -> Linear:
        """[lo ≤ a_i ≤ hi] as a linear form in flight i's variables (on valid states), 0 ≤ lo ≤ hi ≤ N_d."""
        raise NotImplementedError

    def penalty(self, i: int, nd: int) -> Part:
        """f_{encoding,i}: ≥ 0, and 0 exactly on flight i's valid states."""
        raise NotImplementedError

    def penalty_weights(self, instance: Instance, grid: DelayGrid, delta_t: int) -> dict[int, float]:
        """w_i in f_encoding = Σ_i w_i f_{encoding,i} (default 1; see :mod:`.domain_wall`)."""
        return {}

    def state(self, a: int, nd: int) -> tuple[int, ...]:
        """The bits (in :meth:`bits` order) of index ``a``."""
        raise NotImplementedError

    def decode(self, bits: np.ndarray, nd: int) -> tuple[np.ndarray, np.ndarray]:
        """(valid, a) for a (reads × num_bits) block of one flight's bits; a is −1 where invalid."""
        raise NotImplementedError

    def value_literals(self, i: int, l: int, nd: int) -> tuple[Literal, ...]:
        """A conjunction that holds on a valid state of flight i exactly when a_i = l."""
        raise NotImplementedError

    def invalid_patterns(self, i: int, nd: int) -> list[tuple[Literal, ...]]:
        """Conjunctions whose disjunction holds exactly on flight i's invalid states."""
        raise NotImplementedError

    # ------------------------------------------------------------------ validity of the weights

    def certifies(self, weights, optimum_energy: float, instance: Instance, grid: DelayGrid, delta_t: int) -> bool:
        """The encoding's sufficient test that (λ_encoding, λ_conflict) are valid, given E* = λ_delay
        f_delay(d*) (module docstring of each encoding). Default: every infeasible state has
        f_encoding ≥ 1 or f_conflict ≥ 1 and no negative part, so λ_e, λ_c > E* suffices."""
        return weights.encoding > optimum_energy and weights.conflict > optimum_energy

    def certified(
        self, optimum_energy: float, margin_energy: float, instance: Instance, grid: DelayGrid, delta_t: int
    ) -> tuple[float, float]:
        """The smallest (λ_encoding, λ_conflict) :meth:`certifies` accepts, plus ``margin_energy``."""
        lam = optimum_energy + margin_energy
        return lam, lam

    def infeasible_floor(self, weights) -> float | None:
        """A lower bound on f over infeasible states that cheap candidates may attain (None: none)."""
        return None

    def infeasible_candidates(self, qubo) -> list[dict[str, int]]:
        """Cheap infeasible states that may attain :meth:`infeasible_floor`."""
        return []

    # ------------------------------------------------------------------ building

    def products(self, used: set[str], nd: int) -> list[tuple[str, str, str]]:
        """Auxiliary product variables among ``used`` (and those they are built from)."""
        return []

    def reinforce(self, terms: Terms, instance: Instance, nd: int) -> Terms:
        """Add what makes the auxiliary variables equal their products (default: nothing)."""
        return terms

    def terms(self, instance: Instance, grid: DelayGrid, *, delay_unit: float, delta_t: int) -> Terms:
        r"""f_delay = (Δ_d/s) Σ_i c_i a_i, f_encoding = Σ_i w_i f_{encoding,i}, f_conflict = Σ_k w_k f_{conflict,k}
        (c_i, w_k: the instance's cost and constraint weights, all 1 for the departure-delay model)."""
        nd, step = grid.num_steps, grid.delay_step
        delay, encoding, conflict = Part(), Part(), Part()
        bits = [v for i in instance.flights for v in self.bits(i, nd)]
        for i, cost in zip(instance.flights, instance.cost_weights):
            if cost:
                for v, c in self.index(i, nd).items():
                    delay.linear[v] = cost * step * c / delay_unit
        weight = self.penalty_weights(instance, grid, delta_t)
        for i in instance.flights:
            pen, w = self.penalty(i, nd), weight.get(i, 1.0)
            encoding.add_linear(pen.linear, w)
            for (u, v), c in pen.quadratic.items():
                encoding.add_quadratic(u, v, w * c)
            encoding.offset += w * pen.offset
        for (i, j), (lo, hi), w in zip(
            instance.conflicts, instance.forbidden_differences(delta_t), instance.constraint_weights
        ):
            for l in range(nd + 1):
                band = grid.forbidden_band(l, lo, hi)
                if band is not None:
                    f = self.band(i, l, l, nd)
                    conflict.add_product(
                        f if w == 1 else {v: w * c for v, c in f.items()}, self.band(j, band[0], band[1], nd)
                    )
        known = set(bits)
        used = {v for part in (delay, encoding, conflict) for v in part.variables()} - known
        products = tuple(self.products(used, nd))
        extra = [p for p, _, _ in products]
        terms = Terms(delay, encoding, conflict, tuple(bits) + tuple(extra), products)
        return self.reinforce(terms, instance, nd)


def bit_width(nd: int) -> int:
    """⌈log2(N_d + 1)⌉, the bits of a binary index in {0, …, N_d} (N_d ≥ 1).

    >>> [bit_width(nd) for nd in (1, 2, 3, 6, 7, 8, 18)]
    [1, 2, 2, 3, 3, 4, 5]
    """
    return int(nd).bit_length()


def conflict_degrees(instance: Instance, grid: DelayGrid, delta_t: int) -> dict[int, float]:
    """Per flight, its conflicts that forbid some pair of grid values (those with a term in f),
    each counted with its weight w_k (:attr:`~atmexp.instances.Instance.constraint_weights`, 1 for
    every conflict of a plain instance)."""
    deg = {f: 0 for f in instance.flights}
    for (i, j), (lo, hi), w in zip(
        instance.conflicts, instance.forbidden_differences(delta_t), instance.constraint_weights
    ):
        if any(grid.forbidden_band(l, lo, hi) is not None for l in range(grid.num_steps + 1)):
            deg[i] += 1 if w == 1 else w  # ints for plain instances (exact certified weights)
            deg[j] += 1 if w == 1 else w
    return deg
