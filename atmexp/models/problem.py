r"""A model's problem as a difference-band problem, and what an assignment means for the flights.

:class:`ModelInstance` is an :class:`~atmexp.instances.Instance` whose "flights" are the model's
variables X_u (numbered 0..V−1) and whose "conflicts" are its constraints X_u − X_v ∉ [lo_k, hi_k]
(u < v). It adds the cost weights c_u (the cost is Σ_u c_u X_u minutes) and the constraint weights
w_k (f_conflict = Σ_k w_k f_{conflict,k}), and says which flight (and which of its conflicts) each
variable belongs to. Everything that takes an instance (the QUBO builder and encodings, the exact
solver, validity maps, decoding) takes it unchanged; metrics that count flights use ``base``.

>>> from atmexp.instances import Instance
>>> base = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
>>> p = ModelInstance.of(base, model="demo", variables=((0, None), (1, None)), costs=(1, 0),
...                      bands=((0, 1, -2, 2),), weights=(1.0,))
>>> p.flights, p.conflicts, p.forbidden_differences(), p.cost_weights
((0, 1), ((0, 1),), ((-2, 2),), (1, 0))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from atmexp.fingerprint import fingerprint
from atmexp.instances.instance import Instance
from atmexp.standards import DELTA_T_MIN


@dataclass(frozen=True)
class ModelInstance(Instance):
    """A model's variables and constraints, in the instance's shape (module docstring).

    ``variables[u]`` = (flight, conflict index k or None) that X_u belongs to; ``bands[k]`` =
    (u, v, lo, hi) in minutes; ``costs[u]`` = c_u; ``weights[k]`` = w_k ≥ 1.
    """

    model: str = ""
    variables: tuple[tuple[int, int | None], ...] = ()
    costs: tuple[int, ...] = ()
    weights: tuple[float, ...] = ()
    bands: tuple[tuple[int, int], ...] = ()
    kinds: tuple[str, ...] = ()
    base: Instance | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        n = len(self.variables)
        if not (len(self.conflicts) == len(self.bands) == len(self.weights) == len(self.kinds)) or len(self.costs) != n:
            raise ValueError("one band, weight and kind per constraint, one cost per variable")
        for (u, v), (lo, hi), w in zip(self.conflicts, self.bands, self.weights):
            if not 0 <= u < v < n or lo > hi or w < 1:
                raise ValueError(f"constraint ({u}, {v}) [{lo}, {hi}] weight {w}: need u < v < {n}, lo ≤ hi, w ≥ 1")

    @classmethod
    def of(cls, base: Instance, *, model: str, variables, costs, bands, weights, kinds=None) -> ModelInstance:
        """Build from constraints ``bands`` = (u, v, lo, hi) with u < v (minutes)."""
        return cls(
            flights=tuple(range(len(variables))),
            conflicts=tuple((u, v) for u, v, _, _ in bands),
            # A band narrower than 2Δ_t − 1 has no (Δ_min, Δ_max), so time_limits holds the bands.
            time_limits=tuple((int(lo), int(hi)) for _, _, lo, hi in bands),
            name=f"{base.name}/{model}" if base.name else model,
            source=base.source,
            model=model,
            variables=tuple(variables),
            costs=tuple(int(c) for c in costs),
            weights=tuple(float(w) for w in weights),
            bands=tuple((int(lo), int(hi)) for _, _, lo, hi in bands),
            kinds=tuple(kinds) if kinds is not None else ("conflict",) * len(bands),
            base=base,
        )

    def forbidden_differences(self, delta_t: int = DELTA_T_MIN) -> tuple[tuple[int, int], ...]:
        """The constraints' bands [lo_k, hi_k] (already in minutes of X_u − X_v)."""
        return self.bands

    @property
    def cost_weights(self) -> tuple[int, ...]:
        return self.costs

    @property
    def constraint_weights(self) -> tuple[float, ...]:
        return self.weights

    def to_dict(self) -> dict[str, Any]:
        out = super().to_dict()
        out.update(
            model=self.model,
            variables=[list(v) for v in self.variables],
            costs=list(self.costs),
            weights=list(self.weights),
            bands=[list(b) for b in self.bands],
            kinds=list(self.kinds),
            base=self.base.to_dict() if self.base is not None else None,
        )
        return out

    @property
    def fingerprint(self) -> str:
        """sha256 of the base instance and everything the model derived from it."""
        return fingerprint(
            {
                "model": self.model,
                "base": self.base.fingerprint if self.base else None,
                "variables": [list(v) for v in self.variables],
                "costs": list(self.costs),
                "weights": list(self.weights),
                "conflicts": [list(c) for c in self.conflicts],
                "bands": [list(b) for b in self.bands],
            }
        )


@dataclass(frozen=True)
class Resolution:
    """What an assignment means for the flights: ``departure`` d_i and ``arrival_delay`` (the
    delay each flight has accumulated after its last conflict), minutes; ``at_conflict[(i, k)]``
    the accumulated delay D_{i,k} of flight i on reaching its conflict k; ``manoeuvres`` the number
    of modifications used (0 for departure delays alone); ``total_delay`` the cost; ``shapes`` the
    lateral shape θ_i (NM) of each flight where a model changes paths."""

    departure: dict[int, int]
    at_conflict: dict[tuple[int, int], int]
    arrival_delay: dict[int, int]
    manoeuvres: int
    total_delay: float
    shapes: dict[int, float] = field(default_factory=dict)


def remaining_conflicts(
    instance: Instance, at_conflict: dict[tuple[int, int], int], *, delta_t: int = DELTA_T_MIN
) -> list[int]:
    """The conflicts k of ``instance`` that are real when flight i reaches k with accumulated delay
    D_{i,k}: D_{i,k} − D_{j,k} ∈ B_k (docs/model.md §2, the paper's accumulated-delay condition)."""
    out = []
    for k, ((i, j), (lo, hi)) in enumerate(zip(instance.conflicts, instance.forbidden_differences(delta_t))):
        if lo <= at_conflict[(i, k)] - at_conflict[(j, k)] <= hi:
            out.append(k)
    return out
