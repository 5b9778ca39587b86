r"""The departure-delay QUBO of the study (docs/model.md §4) in a chosen encoding, as a dimod BQM.

Flight i takes delay d_i = Δ_d·a_i, a_i ∈ {0, …, N_d}, written in bits by an
:class:`~atmexp.qubo.encodings.Encoding` (one-hot by default: x_{i,l}, "d[i,l]" in the paper).

.. math::

    f = λ_{delay} f_{delay} + λ_{encoding} f_{encoding} + λ_{conflict} f_{conflict}

    f_{delay} = \frac{Δ_d}{s} \sum_i a_i \qquad s = d_{max} \text{ (normalized) or } 1 \text{ (minutes)}

    f_{encoding} = \sum_i f_{encoding,i}, \qquad
    f_{conflict} = \sum_k \sum_l [a_{i_k} = l]\,[a_{j_k} \in F_k(l)]

where conflict k joins flights i_k < j_k, B_k is its interval of forbidden differences and
F_k(l) = {m : Δ_d (l − m) ∈ B_k}; several conflicts of one pair add up. In one-hot this is
f_encoding = Σ_i (Σ_l x_{i,l} − 1)² and f_conflict = Σ_k Σ_{Δ_d(l−m) ∈ B_k} x_{i_k,l} x_{j_k,m}.
Variables are labelled with strings, so that the model, the embedding and the samples all survive
JSON unchanged.

>>> from atmexp.instances import Instance
>>> inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
>>> q = build_qubo(inst, grid=DelayGrid(delay_step=3, max_delay=3), weights=PenaltyWeights())
>>> q.bqm.num_variables
4
>>> float(q.bqm.energy({"d[0,0]": 1, "d[0,1]": 0, "d[1,0]": 0, "d[1,1]": 1}))  # d = (0, 3): cost 3/3
1.0
>>> float(q.bqm.energy({"d[0,0]": 1, "d[0,1]": 0, "d[1,0]": 1, "d[1,1]": 0}))  # d = (0, 0): in conflict
1.0
>>> from atmexp.qubo.encodings.domain_wall import DomainWall
>>> dw = build_qubo(inst, grid=DelayGrid(delay_step=3, max_delay=3), weights=PenaltyWeights(), encoding=DomainWall())
>>> dw.variables, float(dw.bqm.energy(dw.assignment({0: 0, 1: 3})))
(('y[0,1]', 'y[1,1]'), 1.0)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import dimod
import numpy as np

from atmexp.errors import check_choice
from atmexp.fingerprint import fingerprint
from atmexp.instances.instance import Instance
from atmexp.qubo.encodings import Encoding, Part, Terms
from atmexp.qubo.encodings.one_hot import OneHot, label
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN

__all__ = ["BuildsOwnQubo", "DelayGrid", "PenaltyWeights", "Qubo", "Decoded", "build_qubo", "label"]

DELAY_SCALES: tuple[str, ...] = ("normalized", "minutes")


@dataclass(frozen=True)
class PenaltyWeights:
    encoding: float = 1.0
    conflict: float = 1.0
    delay: float = 1.0
    delay_scale: str = "normalized"

    def __post_init__(self) -> None:
        check_choice("delay_scale", self.delay_scale, DELAY_SCALES, error=ValueError)

    def delay_unit(self, grid: DelayGrid) -> float:
        """Minutes per unit of f_delay: d_max when normalized, 1 otherwise."""
        return float(grid.max_delay) if self.delay_scale == "normalized" else 1.0


@dataclass(frozen=True, eq=False)
class Qubo:
    """The model and what it was built from. ``variables``: the flights' bits (flight-major), then
    the encoding's auxiliary variables."""

    bqm: dimod.BinaryQuadraticModel
    instance: Instance
    grid: DelayGrid
    weights: PenaltyWeights
    encoding: Encoding
    terms: Terms
    delta_t: int = DELTA_T_MIN

    @property
    def num_logical_qubits(self) -> int:
        return self.bqm.num_variables

    @property
    def num_ancillas(self) -> int:
        """Auxiliary variables (the binary encoding's products; 0 in one-hot and domain wall)."""
        return len(self.terms.products)

    @property
    def num_couplers(self) -> int:
        return self.bqm.num_interactions

    @property
    def variables(self) -> tuple[str, ...]:
        return self.terms.variables

    @cached_property
    def flight_bits(self) -> tuple[tuple[str, ...], ...]:
        nd = self.grid.num_steps
        return tuple(self.encoding.bits(i, nd) for i in self.instance.flights)

    def delay_energy(self, total_delay_minutes: float) -> float:
        """λ_delay·f_delay of a valid assignment with the given total delay."""
        return self.weights.delay * total_delay_minutes / self.weights.delay_unit(self.grid)

    def assignment(self, delays: dict[int, int]) -> dict[str, int]:
        """The sample encoding ``delays`` (minutes, on the grid), auxiliaries equal to their products."""
        nd, step = self.grid.num_steps, self.grid.delay_step
        out: dict[str, int] = {}
        for i, bits in zip(self.instance.flights, self.flight_bits):
            out.update(zip(bits, self.encoding.state(delays[i] // step, nd)))
        for p, u, v in self.terms.products:
            out[p] = out[u] * out[v]
        return out

    def decode(self, samples: np.ndarray) -> Decoded:
        """Decode binary samples whose columns follow :attr:`variables` (vectorised).

        A read is *encoding-valid* when every flight's bits are a valid state of the encoding, and
        *feasible* when it is also conflict-free; ``delays`` holds d_i in minutes (−1 where the
        encoding is broken). Auxiliary variables are not read: a read whose bits give valid,
        conflict-free delays is a feasible schedule whatever they hold (its energy, not its delays,
        shows a wrong auxiliary; validity maps count such states as infeasible).
        """
        samples = np.asarray(samples, dtype=np.int8)
        nd, step = self.grid.num_steps, self.grid.delay_step
        reads = len(samples)
        delays = np.empty((reads, self.instance.num_flights), dtype=np.int64)
        encoding_ok = np.ones(reads, dtype=bool)
        start = 0
        for c, bits in enumerate(self.flight_bits):
            valid, a = self.encoding.decode(samples[:, start : start + len(bits)], nd)
            start += len(bits)
            encoding_ok &= valid
            delays[:, c] = np.where(valid, a * step, -1)
        col = {f: c for c, f in enumerate(self.instance.flights)}
        conflict_free = np.ones(reads, dtype=bool)
        for (i, j), (lo, hi) in zip(self.instance.conflicts, self.instance.forbidden_differences(self.delta_t)):
            diff = delays[:, col[i]] - delays[:, col[j]]
            conflict_free &= ~((diff >= lo) & (diff <= hi))
        feasible = encoding_ok & conflict_free
        costs = np.asarray(self.instance.cost_weights, dtype=np.int64)
        total = np.where(feasible, delays @ costs, -1)
        return Decoded(encoding_ok=encoding_ok, feasible=feasible, delays=delays, total_delay=total)

    def certifies(self, optimum_energy: float) -> bool:
        """The encoding's sufficient test that the weights are valid, given E* (:mod:`atmexp.exact.reference`)."""
        return self.encoding.certifies(self.weights, optimum_energy, self.instance, self.grid, self.delta_t)

    @cached_property
    def _unit_parts(self) -> tuple[dimod.BinaryQuadraticModel, dimod.BinaryQuadraticModel]:
        return _part_bqm(self.terms.encoding, self.variables), _part_bqm(self.terms.conflict, self.variables)

    def violations(self, sample: dict[str, int]) -> tuple[float, float]:
        """(f_encoding, f_conflict) of ``sample``: the slopes of f in λ_encoding and λ_conflict."""
        enc, conf = self._unit_parts
        return float(enc.energy(sample)), float(conf.energy(sample))

    @property
    def fingerprint(self) -> str:
        """sha256 of the instance, grid, weights and encoding (which fully define the model)."""
        return fingerprint(
            {
                "instance": self.instance.fingerprint,
                "grid": [self.grid.delay_step, self.grid.max_delay],
                "weights": [self.weights.encoding, self.weights.conflict, self.weights.delay, self.weights.delay_scale],
                "delta_t": self.delta_t,
                "encoding": self.encoding.name,
            }
        )


@dataclass(frozen=True, eq=False)
class Decoded:
    encoding_ok: np.ndarray
    feasible: np.ndarray
    delays: np.ndarray
    total_delay: np.ndarray


@runtime_checkable
class BuildsOwnQubo(Protocol):
    """A problem that states its own f (a model's problem, :mod:`atmexp.models.general`): its own
    variables, grid and parts, with the weights and the encoding given here. :func:`build_qubo`
    hands such a problem over whole; the :class:`Qubo` it returns has ``instance`` = the problem."""

    def build_qubo(self, *, weights: PenaltyWeights, encoding: Encoding, delta_t: int = DELTA_T_MIN) -> Qubo: ...


def _part_bqm(part: Part, variables) -> dimod.BinaryQuadraticModel:
    linear = {v: part.linear.get(v, 0.0) for v in variables}
    return dimod.BinaryQuadraticModel(linear, part.quadratic, part.offset, dimod.BINARY)


def build_qubo(
    instance: Instance,
    *,
    grid: DelayGrid,
    weights: PenaltyWeights,
    encoding: Encoding | None = None,
    delta_t: int = DELTA_T_MIN,
) -> Qubo:
    """Build f for ``instance`` on ``grid`` with penalty ``weights`` in ``encoding`` (one-hot); a
    :class:`BuildsOwnQubo` problem builds its own (on its own grid)."""
    encoding = encoding if encoding is not None else OneHot()
    if isinstance(instance, BuildsOwnQubo):
        return instance.build_qubo(weights=weights, encoding=encoding, delta_t=delta_t)
    terms = encoding.terms(instance, grid, delay_unit=weights.delay_unit(grid), delta_t=delta_t)
    d, e, c = terms.delay, terms.encoding, terms.conflict
    linear = {
        v: weights.delay * d.linear.get(v, 0.0)
        + weights.encoding * e.linear.get(v, 0.0)
        + weights.conflict * c.linear.get(v, 0.0)
        for v in terms.variables
    }
    quadratic: dict[tuple[str, str], float] = {}
    for part, w in ((e, weights.encoding), (c, weights.conflict)):
        for key, coef in part.quadratic.items():
            if key in quadratic or key[::-1] in quadratic:
                key = key if key in quadratic else key[::-1]
                quadratic[key] += w * coef
            else:
                quadratic[key] = w * coef
    offset = weights.delay * d.offset + weights.encoding * e.offset + weights.conflict * c.offset
    bqm = dimod.BinaryQuadraticModel(linear, quadratic, offset, dimod.BINARY)
    return Qubo(bqm=bqm, instance=instance, grid=grid, weights=weights, encoding=encoding, terms=terms, delta_t=delta_t)
