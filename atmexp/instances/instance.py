r"""The `Instance` type: one connected component of the conflict graph.

An instance holds N_f flights and N_c conflicts. Conflict k between flights i < j keeps
(Δ_min, Δ_max), the min and max of (s − t) over its trajectory-point pairs, where s is flight i's
minute and t flight j's. With departure delays d_i, d_j the conflict becomes real iff

.. math::  -Δ_t - Δ_{max} < d_i - d_j < Δ_t - Δ_{min}

so, for integer delays, the forbidden differences are the interval

.. math::  B_k = [-Δ_t - Δ_{max} + 1,\; Δ_t - Δ_{min} - 1].

An instance is *trivial* when all-zero delays are conflict-free, i.e. 0 ∉ B_k for every k.

>>> inst = Instance(flights=(3, 7), conflicts=((3, 7),), time_limits=((0, 0),))
>>> inst.forbidden_differences()
((-2, 2),)
>>> inst.is_trivial
False
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from atmexp.errors import UserError
from atmexp.fingerprint import fingerprint
from atmexp.standards import DELTA_T_MIN


@dataclass(frozen=True)
class Instance:
    """Flights, conflicts (i, j) with i < j, and (Δ_min, Δ_max) per conflict, in minutes.

    ``flights`` are global flight indices (sorted); conflicts refer to them. Several conflicts may
    join the same pair. ``name`` and ``source`` are descriptive only and do not enter the
    fingerprint.
    """

    flights: tuple[int, ...]
    conflicts: tuple[tuple[int, int], ...]
    time_limits: tuple[tuple[int, int], ...]
    name: str = ""
    source: str = field(default="", compare=False)
    #: Per conflict, the first minute of each of its flights on its own clock (s_min, t_min): the
    #: order of a flight's conflicts along its path. Not part of the fingerprint; None when the
    #: source does not say (the study's HDF5 files).
    conflict_times: tuple[tuple[int, int], ...] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if len(self.conflicts) != len(self.time_limits):
            raise ValueError("conflicts and time_limits must have the same length")
        fset = set(self.flights)
        if len(fset) != len(self.flights):
            raise ValueError("flights must be distinct")
        for (i, j), (lo, hi) in zip(self.conflicts, self.time_limits):
            if not i < j:
                raise ValueError(f"conflict ({i}, {j}) must have i < j")
            if i not in fset or j not in fset:
                raise ValueError(f"conflict ({i}, {j}) names a flight not in the instance")
            if lo > hi:
                raise ValueError(f"conflict ({i}, {j}) has Δ_min={lo} > Δ_max={hi}")

    @property
    def num_flights(self) -> int:
        return len(self.flights)

    @property
    def num_conflicts(self) -> int:
        return len(self.conflicts)

    def forbidden_differences(self, delta_t: int = DELTA_T_MIN) -> tuple[tuple[int, int], ...]:
        """B_k = [lo, hi] per conflict: the integer values of d_i − d_j that make it real."""
        return tuple((-delta_t - hi + 1, delta_t - lo - 1) for lo, hi in self.time_limits)

    def with_study_slip(self) -> Instance:
        """The study's constraint-programming model of this instance (docs/model.md, slip 6): Δ_min used
        for Δ_max, so conflict k is real iff −Δ_t − Δ_min < d_i − d_j < Δ_t − Δ_min. That forbids
        fewer differences than the correct band, which starts at −Δ_t − Δ_max: not the correct model,
        kept to tell the study's findings that come from the slip from those of the traffic."""
        from dataclasses import replace

        return replace(
            self,
            time_limits=tuple((lo, lo) for lo, _ in self.time_limits),
            name=f"{self.name} (study slip)" if self.name else "(study slip)",
        )

    def is_conflict_free(self, delays: dict[int, int], delta_t: int = DELTA_T_MIN) -> bool:
        """True when no conflict is real under ``delays`` (minutes per flight)."""
        for (i, j), (lo, hi) in zip(self.conflicts, self.forbidden_differences(delta_t)):
            if lo <= delays[i] - delays[j] <= hi:
                return False
        return True

    @property
    def cost_weights(self) -> tuple[int, ...]:
        """c_i in the cost Σ_i c_i d_i (1 for every flight; a model's variables may carry 0)."""
        return (1,) * len(self.flights)

    @property
    def constraint_weights(self) -> tuple[float, ...]:
        """w_k multiplying conflict k's term in f_conflict (1; a model may weight its consistency terms)."""
        return (1.0,) * len(self.conflicts)

    def conflicts_of(self, flight: int) -> list[int]:
        """Indices k of ``flight``'s conflicts in the order it reaches them (by ``conflict_times``,
        else by index, the order the study assumed)."""
        ks = [k for k, (i, j) in enumerate(self.conflicts) if flight in (i, j)]
        if self.conflict_times is None:
            return ks
        return sorted(ks, key=lambda k: (self.conflict_times[k][0 if self.conflicts[k][0] == flight else 1], k))

    @property
    def is_trivial(self) -> bool:
        return self.is_conflict_free({f: 0 for f in self.flights})

    def to_dict(self) -> dict[str, Any]:
        out = {
            "name": self.name,
            "source": self.source,
            "flights": list(self.flights),
            "conflicts": [list(c) for c in self.conflicts],
            "time_limits": [list(t) for t in self.time_limits],
        }
        if self.conflict_times is not None:
            out["conflict_times"] = [list(t) for t in self.conflict_times]
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Instance:
        return cls(
            flights=tuple(int(f) for f in data["flights"]),
            conflicts=tuple((int(i), int(j)) for i, j in data["conflicts"]),
            time_limits=tuple((int(lo), int(hi)) for lo, hi in data["time_limits"]),
            name=str(data.get("name", "")),
            source=str(data.get("source", "")),
            conflict_times=(
                tuple((int(s), int(t)) for s, t in data["conflict_times"])
                if data.get("conflict_times") is not None
                else None
            ),
        )

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_json(cls, text: str, *, where: str = "<json>") -> Instance:
        try:
            return cls.from_dict(json.loads(text))
        except (KeyError, TypeError, ValueError) as exc:
            raise UserError(f"{where}: not an atmexp instance JSON ({exc})") from None

    @property
    def fingerprint(self) -> str:
        """sha256 of what defines the instance: flights, conflicts and time limits."""
        d = self.to_dict()
        return fingerprint({k: d[k] for k in ("flights", "conflicts", "time_limits")})


def read_instance_json(path: str | Path) -> Instance:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise UserError(f"{path}: cannot read instance file ({exc.strerror})") from None
    return Instance.from_json(text, where=str(path))
