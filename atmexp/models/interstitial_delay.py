r"""Interstitial delays (the paper's appendix, "Interstitial delays"): delays between conflicts.

Flight i reaches its conflicts K_i = (k_1, k_2, …) in this order along its own path (by the
first minute of each conflict on its clock, :meth:`~atmexp.instances.Instance.conflicts_of`;
by conflict index, the study's assumption, when the instance does not carry the minutes). Its
variables are the departure delay d_i and the accumulated delay D_{i,k} on reaching each k ∈ K_i,
all on the delay grid {0, Δ_d, …, d_max}; the delay added between consecutive points,
δ_{i,k} = D_{i,k} − D_{i,κ_{i,k}} (κ the previous conflict, or the departure for k_1), is an
*interstitial delay*: allowed when 0 ≤ δ ≤ δ_max (``max_interstitial``, default d_max) and on
the grid. Only accumulated delays resolve conflicts:

.. math::

    \min \sum_i D_{i,\max K_i} \quad\text{s.t.}\quad
    D_{i,k} - D_{i,κ_{i,k}} \in [0, δ_{max}] \;\;(k ∈ K_i), \qquad
    D_{i,k} - D_{j,k} \notin B_k \;\;(k = (i, j)).

The cost is the delay at each flight's last conflict (docs/model.md slip 7: the printed f_delay lacks
its "=" and reads Σ_i Σ_γ γ D_{i, max K_i, γ}). Every D stays within d_max, the largest delay the
conflicts were detected for, so no conflict outside the instance can appear.

**QUBO (the appendix's).** Each variable is one integer written in the configured encoding; the
consistency term Σ_{i,k} Σ_{(γ,γ') ∈ B_{i,k}} [D_{i,k} = γ][D_{i,κ} = γ'] forbids the pairs whose
difference is not an allowed interstitial delay, written as the two bands γ − γ' ≤ −Δ_d and
γ − γ' ≥ δ_max + Δ_d (so every constraint is a band of differences, as a conflict is); the
conflict term is the departure-delay one on (D_{i,k}, D_{j,k}). The consistency term gets its own
weight λ_consistency = ``consistency_weight`` · λ_conflict (≥ 1, so that each broken constraint
still costs at least λ_conflict and the certified weights of every encoding stay valid).

**Qubits.** (N_f + Σ_i |K_i|) = N_f + 2 N_c integers: (N_f + 2 N_c)(N_d + 1) one-hot bits,
(N_f + 2 N_c) N_d domain-wall bits, (N_f + 2 N_c) ⌈log2(N_d + 1)⌉ binary bits plus ancillas.

**Contains departure delays.** δ = 0 everywhere gives D_{i,k} = d_i and the same cost, so the
optimum is never above the departure-delay optimum on the same instance and grid. d_i itself is
kept as the appendix has it; it costs nothing and only bounds D_{i,k_1} − d_i by δ_max.

>>> from atmexp.instances import Instance
>>> from atmexp.qubo.grid import DelayGrid
>>> inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
>>> p = InterstitialDelay().build(inst, DelayGrid(delay_step=3, max_delay=6), InterstitialConfig())
>>> p.variables  # d_0, D_{0,k0}, d_1, D_{1,k0}
((0, None), (0, 0), (1, None), (1, 0))
>>> p.costs, p.kinds
((0, 1, 0, 1), ('consistency', 'conflict', 'consistency'))
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.errors import UserError
from atmexp.instances.instance import Instance
from atmexp.models import MODELS
from atmexp.models.departure_delay import off_grid
from atmexp.models.problem import ModelInstance, Resolution, remaining_conflicts
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN


@dataclass
class InterstitialConfig:
    """``max_interstitial``: the largest delay δ_max added between two consecutive points of a
    flight, minutes (null: d_max); ``consistency_weight``: λ_consistency / λ_conflict (≥ 1)."""

    name: str = "interstitial_delay"
    max_interstitial: int | None = None
    consistency_weight: float = 1.0


def check(cfg, root) -> None:
    if cfg.max_interstitial is not None and cfg.max_interstitial < 0:
        raise UserError(f"model.max_interstitial={cfg.max_interstitial} must be >= 0 (or null for d_max)")
    if not cfg.consistency_weight >= 1:
        raise UserError(f"model.consistency_weight={cfg.consistency_weight} must be >= 1")


def _max_interstitial(cfg, grid: DelayGrid) -> int:
    m = getattr(cfg, "max_interstitial", None)
    return grid.max_delay if m is None else int(m)


@MODELS.register("interstitial_delay", check=check)
class InterstitialDelay:
    Config = InterstitialConfig

    def build(
        self, instance: Instance, grid: DelayGrid, cfg, *, delta_t: int = DELTA_T_MIN, dataset=None, cache=None
    ) -> ModelInstance:
        d_max, m = grid.max_delay, _max_interstitial(cfg, grid)
        variables, costs = [], []
        index: dict[tuple[int, int | None], int] = {}
        chains = []
        for f in sorted(instance.flights):  # numbered flight by flight, so u < v below
            ks = instance.conflicts_of(f)
            chain = [(f, None), *((f, k) for k in ks)]
            for key in chain:
                index[key] = len(variables)
                variables.append(key)
                costs.append(0)
            costs[index[chain[-1]]] = 1
            chains.append(chain)
        bands, weights, kinds = [], [], []
        w = float(getattr(cfg, "consistency_weight", 1.0))

        def consistency(prev: int, nxt: int) -> None:
            # X_prev − X_next must lie in [−δ_max, 0]: forbid a decrease, and an increase above δ_max.
            for lo, hi in ((1, d_max), (-d_max, -(m + 1))):
                if lo <= hi:
                    bands.append((prev, nxt, lo, hi))
                    weights.append(w)
                    kinds.append("consistency")

        conflict_rows = {}
        for chain in chains:
            for a, b in zip(chain, chain[1:]):
                consistency(index[a], index[b])
        for k, ((i, j), (lo, hi)) in enumerate(zip(instance.conflicts, instance.forbidden_differences(delta_t))):
            conflict_rows[k] = (index[(i, k)], index[(j, k)], lo, hi)
        # Constraints sorted by variable pair, as the instances' conflicts are (u < v always holds:
        # variables are numbered flight by flight and i < j).
        rows = sorted(
            [(b, wt, kd) for b, wt, kd in zip(bands, weights, kinds)]
            + [(r, 1.0, "conflict") for r in conflict_rows.values()],
            key=lambda t: (t[0][0], t[0][1]),
        )
        return ModelInstance.of(
            instance,
            model="interstitial_delay",
            variables=variables,
            costs=costs,
            bands=[r[0] for r in rows],
            weights=[r[1] for r in rows],
            kinds=[r[2] for r in rows],
        )

    def resolution(self, problem: ModelInstance, values: dict[int, int]) -> Resolution:
        """``departure`` is the delay a flight has on reaching its first conflict (d_i plus the
        first δ: the same for every conflict, and free of d_i's arbitrary split), and
        ``manoeuvres`` counts the positive interstitial delays after it."""
        departure, at, arrival, used = {}, {}, {}, 0
        for u, (f, k) in enumerate(problem.variables):
            if k is None:
                arrival[f] = values[u]
                continue
            if f not in departure:
                departure[f] = values[u]
            else:
                used += values[u] != arrival[f]
            at[(f, k)] = values[u]
            arrival[f] = values[u]
        for f in arrival:
            departure.setdefault(f, arrival[f])
        return Resolution(
            departure=departure,
            at_conflict=at,
            arrival_delay=arrival,
            manoeuvres=used,
            total_delay=float(sum(arrival.values())),
        )

    def check_resolution(
        self, instance: Instance, grid: DelayGrid, res: Resolution, cfg, *, delta_t: int = DELTA_T_MIN, problem=None
    ) -> list[str]:
        m = _max_interstitial(cfg, grid)
        wrong = off_grid(res.departure, grid) + off_grid(res.at_conflict, grid)
        for f in instance.flights:
            prev = res.departure[f]
            for k in instance.conflicts_of(f):
                delta = res.at_conflict[(f, k)] - prev
                if not 0 <= delta <= m:
                    wrong.append(f"flight {f}: interstitial delay {delta} min before conflict {k} is outside [0, {m}]")
                prev = res.at_conflict[(f, k)]
        wrong += [
            f"conflict {k} {instance.conflicts[k]} is real"
            for k in remaining_conflicts(instance, res.at_conflict, delta_t=delta_t)
        ]
        return wrong
