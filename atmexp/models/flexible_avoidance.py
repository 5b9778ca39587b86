r"""Flexible avoidance (the paper's appendix, "Local trajectory modifications"; docs/model.md §8).

Flight i takes a departure delay d_i ∈ {0, Δ_d, …, d_max} and, at each of its conflicts k, may fly
the dog-leg manoeuvre of :mod:`.manoeuvre` (bit a_{i,k}, cost d_{i,k} minutes, a multiple of Δ_d).
Manoeuvre delays accumulate along the flight's path (K_{i,k}: its conflicts before k):

.. math::  D_{i,k} = d_i + \sum_{k' \in K_{i,k}} d_{i,k'} a_{i,k'}, \qquad D_k = D_{i,k} - D_{j,k},

and conflict k is real when D_k ∈ B_k. Rules: a real conflict needs exactly one of its flights
manoeuvring; both never manoeuvre at one conflict; a manoeuvre may be flown where it is not needed
(it then only adds delay). With ``both_may_move``: a real conflict needs at least one.

.. math::  \min\ \sum_i d_i + \sum_k \big(d_{i,k} a_{i,k} + d_{j,k} a_{j,k}\big).

**QUBO (the appendix's).** d_i and D_k in the configured encoding (D_k over R_k, the Δ_d lattice
between −d_max − M_{j,k} and d_max + M_{i,k}, M_{i,k} = Σ_{k'∈K_{i,k}} d_{i,k'}: every reachable
difference, :mod:`.manoeuvre`), a_{i,k} plain bits, r_k = Σ_{γ∈B_k} D_{k,γ}, n_k = |B_k ∩ R_k|:

.. math::

    f_{consistency} &= \sum_k \Big(\big(D_{i,k} - D_{j,k} - \textstyle\sum_γ γ D_{k,γ}\big)/Δ_d\Big)^2, \\
    f_{conflict} &= \sum_k \sum_{γ∈B_k} \big[D_{k,γ}(1 - a_{i,k} - a_{j,k}) + 2 a_{i,k} a_{j,k}\big]
                  = \sum_k \big[r_k (1 - a_{i,k} - a_{j,k}) + 2 n_k a_{i,k} a_{j,k}\big]

(docs/model.md slip 8: B_k is the set of forbidden values of D_k), f_delay from the costs above.
The square is taken in units of Δ_d so that it is an integer ≥ 1 when broken. A conflict with
n_k = 0 (no value of R_k in B_k) cannot be real; it keeps a_{i,k} a_{j,k} alone, so that both
manoeuvring is still forbidden. With ``both_may_move`` an auxiliary bit a_k = a_{i,k} ∨ a_{j,k}
joins f_consistency with the OR penalty

.. math::  a_{i,k} a_{j,k} + (a_{i,k} + a_{j,k})(1 - 2a_k) + a_k

(the appendix prints it without the last "+ a_k", which makes a_{i,k} = 1, a_k = 1 cost −1: a slip),
and f_conflict becomes Σ_k r_k (1 − a_k). Every term is an integer, 0 exactly on the feasible
values, ≥ 1 otherwise and ≥ 0 on every one-hot and binary state (per γ, D_{k,γ}(1 − a − a') + 2aa'
≥ 0 for any 0/1 values), so λ_e, λ_c > E* certifies (:mod:`atmexp.models.general`); domain wall's
indicators reach −1 off its valid states, so there the exact QUBO minimum checks the weights.

**Qubits.** N_f (N_d + 1) + 2 N_c + Σ_k |R_k| one-hot (+ N_c with ``both_may_move``),
|R_k| = 2 N_d + (M_{i,k} + M_{j,k})/Δ_d + 1; binary: N_f ⌈log2(N_d + 1)⌉ + 2 N_c + Σ_k ⌈log2 |R_k|⌉
plus its product ancillas.

**Contains departure delays.** All a = 0 gives D_k = d_i − d_j and the departure-delay problem
with the same cost, so the optimum is never above the departure-delay optimum (same instance and
grid); and it is never above :mod:`.exclusive_avoidance`'s, whose schedules are all allowed here.

>>> from atmexp.instances import Instance
>>> from atmexp.qubo.grid import DelayGrid
>>> from atmexp.models.manoeuvre import ManoeuvreDelays
>>> inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
>>> p = flexible_problem(inst, DelayGrid(3, 6), ManoeuvreDelays.constant(inst, 3))
>>> [(v.key, v.size) for v in p.variables], p.D_values(0)
([('d0', 3), ('d1', 3), ('a0_0', 2), ('a1_0', 2), ('D0', 5)], (-6, -3, 0, 3, 6))
>>> sol = p.solve_exact()
>>> sol.status, sol.total_delay  # a 3-min manoeuvre or a 3-min departure delay
('optimal', 3.0)
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from atmexp.instances.instance import Instance
from atmexp.models import MODELS
from atmexp.models.general import IntVar, Nogood, plain_label
from atmexp.models.manoeuvre import (
    AccumulatedProblem,
    ManoeuvreConfig,
    ManoeuvreDelays,
    accumulation,
    check_accumulated,
    check_geometry,
    departure_vars,
    manoeuvre_delays,
)
from atmexp.models.problem import Resolution
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN


@dataclass
class FlexibleConfig(ManoeuvreConfig):
    """The dog-leg and its speed (:class:`~atmexp.models.manoeuvre.ManoeuvreConfig`), and
    ``both_may_move``: allow both flights of a conflict to manoeuvre."""

    name: str = "flexible_avoidance"
    both_may_move: bool = False


def a_key(f: int, k: int) -> str:
    return f"a{f}_{k}"


def or_key(k: int) -> str:
    return f"o{k}"


@dataclass(frozen=True, eq=False)
class FlexibleProblem(AccumulatedProblem):
    both_may_move: bool = False

    def local_nogoods(self) -> Iterable[Nogood]:
        for k, (i, j) in enumerate(self.base.conflicts):
            ai, aj, D, band = a_key(i, k), a_key(j, k), self.D_key(k), self.forbidden_D(k)
            real = range(band[0], band[1] + 1) if band else ()
            if self.both_may_move:
                ak = or_key(k)
                yield ((ai, 1), (ak, 0))
                yield ((aj, 1), (ak, 0))
                yield ((ai, 0), (aj, 0), (ak, 1))
                for l in real:
                    yield ((D, l), (ak, 0))
            else:
                yield ((ai, 1), (aj, 1))
                for l in real:
                    yield ((D, l), (ai, 0), (aj, 0))

    def penalties(self, forms) -> None:
        self.add_consistency(forms)
        for k, (i, j) in enumerate(self.base.conflicts):
            ai, aj = plain_label(a_key(i, k)), plain_label(a_key(j, k))
            band = self.forbidden_D(k)
            r = forms.ind(self.D_key(k), *band) if band else {}
            if self.both_may_move:
                ak = plain_label(or_key(k))
                part = forms.consistency
                part.add_quadratic(ai, aj, 1.0)
                part.add_linear({ai: 1.0, aj: 1.0, ak: 1.0})
                part.add_quadratic(ai, ak, -2.0)
                part.add_quadratic(aj, ak, -2.0)
                forms.conflict.add_product(r, {None: 1.0, ak: -1.0})
            else:
                forms.conflict.add_product(r, {None: 1.0, ai: -1.0, aj: -1.0})
                n = band[1] - band[0] + 1 if band else 0
                forms.conflict.add_quadratic(ai, aj, 2.0 * n if n else 1.0)


def flexible_problem(
    instance: Instance,
    grid: DelayGrid,
    delays: ManoeuvreDelays,
    *,
    both_may_move: bool = False,
    consistency_weight: float = 1.0,
    delta_t: int = DELTA_T_MIN,
) -> FlexibleProblem:
    """The flexible-avoidance problem for given manoeuvre delays d_{i,k} (minutes)."""
    paths, rows, sizes = accumulation(instance, grid, delays, a_key)
    variables = departure_vars(instance, grid)
    for k, (i, j) in enumerate(instance.conflicts):
        for f in (i, j):
            variables.append(
                IntVar(a_key(f, k), 2, (0.0, float(delays[(f, k)])), flight=f, role="manoeuvre", plain=True)
            )
        if both_may_move:
            variables.append(IntVar(or_key(k), 2, role="aux", plain=True))
        variables.append(IntVar(AccumulatedProblem.D_key(k), sizes[k], role="difference"))
    data = {"manoeuvre_delays": delays.to_data(), "speed": delays.source, "both_may_move": bool(both_may_move)}
    return FlexibleProblem(
        model="flexible_avoidance",
        base=instance,
        grid=grid,
        variables=tuple(variables),
        consistency_weight=float(consistency_weight),
        delta_t=delta_t,
        data=data,
        paths=paths,
        rows=tuple(rows),
        delays=delays,
        both_may_move=bool(both_may_move),
    )


@MODELS.register("flexible_avoidance", check=check_geometry)
class FlexibleAvoidance:
    Config = FlexibleConfig

    def build(
        self, instance: Instance, grid: DelayGrid, cfg, *, delta_t: int = DELTA_T_MIN, dataset=None, cache=None, **_
    ) -> FlexibleProblem:
        delays = manoeuvre_delays(instance, grid, cfg, dataset=dataset, cache=cache)
        return flexible_problem(
            instance,
            grid,
            delays,
            both_may_move=bool(cfg.both_may_move),
            consistency_weight=float(cfg.consistency_weight),
            delta_t=delta_t,
        )

    def resolution(self, problem: FlexibleProblem, values: dict[str, int]) -> Resolution:
        return problem.resolution(values)

    def check_resolution(
        self,
        instance: Instance,
        grid: DelayGrid,
        res: Resolution,
        cfg,
        *,
        delta_t: int = DELTA_T_MIN,
        problem: FlexibleProblem | None = None,
        **_,
    ) -> list[str]:
        """From the instance's conflicts: accumulated delays re-propagated, each real conflict with
        one manoeuvring flight (at least one with ``both_may_move``), never both otherwise."""
        delays = problem.delays.delays if problem is not None else manoeuvre_delays(instance, grid, cfg).delays
        return check_accumulated(
            instance, grid, res, delays, delta_t=delta_t, both_may_move=bool(cfg.both_may_move), only_if_real=False
        )
