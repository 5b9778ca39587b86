r"""Global trajectory modifications (the paper's appendix): a departure delay and a lateral path shape.

Flight i takes a delay d_i = Δ_d α, α ∈ {0, …, N_d}, and a shape θ_i = θ_φ from the configured set
``thetas_nm`` (φ its index): the sinusoidal lateral offset θ sin(π u / L_i) of its cruise path
(:mod:`atmexp.models.lateral`, after Rodionova et al. 2016; θ = 0 is the wind-optimal path). For
every pair i < j of the instance's flights, B_{ij} is the set of (α, φ, β, ψ) for which the shaped,
delayed trajectories conflict, found by running the same conflict detection and clustering on the
shaped trajectories (:func:`~atmexp.models.lateral_conflicts.global_conflict_table`); pairs that had no
conflict can gain one. The problem:

.. math::  \min \sum_i \big(Δ_d α_i + τ_i(θ_i)\big) \quad\text{s.t.}\quad (α_i, φ_i, α_j, φ_j) \notin B_{ij}

with τ_i(θ) the extra flight time of the shape: the even part (τ(θ) + τ(−θ))/2 of the shaped
trajectory's extra time, floored at 0 and rounded to 1/1000 min. (The odd part comes from holding
the ground speed along a curved wind-optimal track; under the real wind that path is time-optimal,
so a shape should never save time. The conflict detection flies the shaped trajectory itself.)

**QUBO (the appendix's).** Bits d_{i,α} and θ_{i,φ} in the configured encoding; for each pair
with forbidden tuples, auxiliary pair bits d_{(i,α),(j,β)} = [d_i = α][d_j = β] and
θ_{(i,φ),(j,ψ)} = [θ_i = φ][θ_j = ψ], one per value pair that occurs in B_{ij}, each held to its
product by s(x, y, z) = 3z + xy − 2xz − 2yz (in f_consistency, weight ``consistency_weight`` ·
λ_conflict); and

.. math::  f_{conflict} = \sum_{i<j} \sum_{(α,φ,β,ψ) \in B_{ij}} d_{(i,α),(j,β)}\, θ_{(i,φ),(j,ψ)},
           \qquad f_{delay} = \frac{1}{s}\sum_i \Big(\sum_α Δ_d α\, d_{i,α} + \sum_φ τ_i(θ_φ) θ_{i,φ}\Big).

Every term is 0/1-valued and ≥ 0 in one-hot and binary, so λ_e, λ_c > E* certifies the weights
(:mod:`atmexp.models.general`); in domain wall the exact QUBO minimum checks them.

**Qubits.** N_f (N_d + 1 + N_θ) one-hot bits plus the pair bits: at most
Σ_{pairs} ((N_d + 1)² + N_θ²), only those occurring in B_{ij} (reported as ``ancilla_qubits``).

**Contains departure delays** when 0 ∈ ``thetas_nm``: θ = 0 for every flight gives the original
trajectories (bitwise), hence the same conflicts and cost; the optimum is never above the
departure-delay optimum on the same instance and grid.

Needs the flights' trajectories, so the instance must be a component of the configured dataset
(``instance=component``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from atmexp.errors import UserError, check_choice
from atmexp.fingerprint import fingerprint
from atmexp.instances.instance import Instance
from atmexp.models import MODELS
from atmexp.models.departure_delay import off_grid
from atmexp.models.general import GeneralProblem, IntVar, round_cost
from atmexp.models.lateral import SPEEDS
from atmexp.models.lateral_conflicts import check_conflict_free, global_conflict_table
from atmexp.models.problem import Resolution
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN


@dataclass
class GlobalLateralConfig:
    """``thetas_nm``: the shapes' amplitudes θ (NM, signed, right of the track positive; include 0
    for the wind-optimal path); ``speed``: profile (each minute segment at its own ground speed) |
    constant; ``consistency_weight``: λ_consistency / λ_conflict (≥ 1)."""

    name: str = "global_lateral"
    thetas_nm: list[float] = field(default_factory=lambda: [-60.0, 0.0, 60.0])
    speed: str = "profile"
    consistency_weight: float = 1.0


def check(cfg, root) -> None:
    thetas = list(cfg.thetas_nm)
    if not thetas or len(set(thetas)) != len(thetas):
        raise UserError(f"model.thetas_nm={thetas} must be a non-empty list of distinct amplitudes (NM)")
    check_choice("model.speed", cfg.speed, SPEEDS)
    if not cfg.consistency_weight >= 1:
        raise UserError(f"model.consistency_weight={cfg.consistency_weight} must be >= 1")
    kind = root.instance.kind
    if kind != "component":
        raise UserError(
            f"model=global_lateral shapes the flights' trajectories, which instance={kind} does not have; "
            f"allowed values of instance: component"
        )


@dataclass(frozen=True, eq=False)
class GlobalProblem(GeneralProblem):
    """The global model's problem; ``table`` holds B_{ij} and τ, ``traj`` the day's trajectories
    (for the independent re-check)."""

    table: Any = field(default=None, compare=False, repr=False)
    traj: Any = field(default=None, compare=False, repr=False)

    def penalties(self, forms) -> None:
        table = self.table
        for i, j in table.pairs:
            pairs_d: dict[tuple[int, int], dict] = {}
            for phi in range(len(table.thetas)):
                for psi in range(len(table.thetas)):
                    ab = table.forbidden.get((i, j, phi, psi))
                    if not ab:
                        continue
                    t = forms.and_bit(f"T[{i},{j},{phi},{psi}]", (f"t{i}", phi), (f"t{j}", psi))
                    for a, b in ab:
                        if (a, b) not in pairs_d:
                            pairs_d[(a, b)] = forms.and_bit(f"P[{i},{j},{a},{b}]", (f"d{i}", a), (f"d{j}", b))
                        forms.conflict.add_product(pairs_d[(a, b)], t)

    def nogoods(self):
        table = self.table
        for (i, j, phi, psi), ab in sorted(table.forbidden.items()):
            for a, b in ab:
                yield ((f"d{i}", a), (f"t{i}", phi), (f"d{j}", b), (f"t{j}", psi))

    def resolution(self, values: dict[str, int]) -> Resolution:
        step, thetas = self.grid.delay_step, self.table.thetas
        dep = {f: step * values[f"d{f}"] for f in self.base.flights}
        shapes = {f: thetas[values[f"t{f}"]] for f in self.base.flights}
        return Resolution(
            departure=dep,
            at_conflict={},
            arrival_delay=dict(dep),
            manoeuvres=sum(1 for th in shapes.values() if th != 0.0),
            total_delay=self.cost(values),
            shapes=shapes,
        )


@MODELS.register("global_lateral", check=check)
class GlobalLateral:
    Config = GlobalLateralConfig

    def build(
        self, instance: Instance, grid: DelayGrid, cfg, *, delta_t: int = DELTA_T_MIN, dataset=None, cache=None
    ) -> GlobalProblem:
        from atmexp.data.datasets import file_sha256, load_dataset

        if dataset is None:
            raise UserError("model=global_lateral needs the dataset's trajectories (instance=component)")
        thetas = tuple(float(x) for x in cfg.thetas_nm)
        traj, _ = load_dataset(dataset)
        for f in instance.flights:
            if not 0 <= f < traj.num_flights:
                raise UserError(f"model=global_lateral: flight {f} of {instance.name} is not in {dataset.path}")

        rule = getattr(dataset, "cluster_rule", "study")  # the rule the instance's conflicts were clustered by

        def compute():
            return global_conflict_table(
                traj,
                instance.flights,
                thetas,
                grid,
                max_delay=grid.max_delay,
                delta_t=delta_t,
                speed=cfg.speed,
                rule=rule,
            )

        key = {
            "dataset": file_sha256(dataset.path),
            "flights": list(instance.flights),
            "thetas": list(thetas),
            "grid": [grid.delay_step, grid.max_delay],
            "delta_t": delta_t,
            "speed": cfg.speed,
            "rule": rule,
        }
        table = cache.get_or_compute("global_conflict_table", key, compute)[0] if cache is not None else compute()
        nd, step = grid.num_steps, grid.delay_step
        variables = []
        for f in instance.flights:
            variables.append(
                IntVar(f"d{f}", nd + 1, tuple(float(step * a) for a in range(nd + 1)), flight=f, role="departure")
            )
            tau = tuple(round_cost(max(0.0, table.tau_even[(f, phi)])) for phi in range(len(thetas)))
            variables.append(IntVar(f"t{f}", len(thetas), tau, flight=f, role="shape"))
        nogoods = sorted((i, j, phi, psi, list(map(list, ab))) for (i, j, phi, psi), ab in table.forbidden.items())
        data = {"thetas": list(thetas), "speed": cfg.speed, "rule": rule, "forbidden": fingerprint(nogoods)}
        return GlobalProblem(
            model="global_lateral",
            base=instance,
            grid=grid,
            variables=tuple(variables),
            consistency_weight=float(cfg.consistency_weight),
            delta_t=delta_t,
            data=data,
            table=table,
            traj=traj,
        )

    def resolution(self, problem: GlobalProblem, values: dict[str, int]) -> Resolution:
        return problem.resolution(values)

    def check_resolution(
        self,
        instance: Instance,
        grid: DelayGrid,
        res: Resolution,
        cfg,
        *,
        delta_t: int = DELTA_T_MIN,
        problem: GlobalProblem | None = None,
    ) -> list[str]:
        """Conflict detection re-run on the shaped, delayed trajectories of the instance's flights."""
        wrong = off_grid(res.departure, grid)
        wrong += [
            f"flight {f}: shape {th} NM is not in model.thetas_nm"
            for f, th in res.shapes.items()
            if th not in [float(x) for x in cfg.thetas_nm]
        ]
        left = check_conflict_free(
            problem.traj, res.departure, res.shapes, instance.flights, delta_t=delta_t, speed=cfg.speed
        )
        wrong += [f"flights {c.i} and {c.j} conflict at minutes {c.s_min}/{c.t_min}" for c in left]
        return wrong
