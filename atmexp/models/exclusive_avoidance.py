r"""Exclusive avoidance (the paper's appendix, "Local trajectory modifications"; docs/model.md §8).

As printed the model is separable (every a_k independent, zero departure delay optimal). The
decision here: a manoeuvre is flown exactly where it is needed. Flight i takes a departure delay
d_i; conflict k = (i, j) carries one designation bit a_k (1: flight i manoeuvres, 0: flight j);
at a conflict that is *real* under the accumulated delays the designated flight flies the dog-leg
of :mod:`.manoeuvre` and pays d_{m,k}, at a conflict that is not real nobody manoeuvres:

.. math::

    f_{i,k} = [D_k ∈ B_k]\, a_k, \qquad f_{j,k} = [D_k ∈ B_k]\,(1 - a_k), \qquad
    D_{i,k} = d_i + \sum_{k' \in K_{i,k}} d_{i,k'} f_{i,k'}, \qquad D_k = D_{i,k} - D_{j,k},

    \min\ \sum_i d_i + \sum_k \big(d_{i,k} f_{i,k} + d_{j,k} f_{j,k}\big).

A manoeuvre delay thus moves the later conflicts of the same flight into or out of their bands:
these are the interaction terms the paper names (a_{i,k} a_{j,k'}, d_{i,α} a_{j,k}), built here from
the conflict data through D_k. Where the conflicts of a flight are not ordered consistently across
flights the relations may have several solutions (d, a) ↦ D, or none; the model asks for any
consistent one, as its QUBO does.

**QUBO.** d_i and D_k in the configured encoding (D_k over R_k, :mod:`.manoeuvre`), a_k plain,
r_k = Σ_{γ∈B_k} D_{k,γ}, and the flown bits f_{i,k}, f_{j,k} as auxiliaries held to their products
by the AND penalty s(x, y, z) = 3z + xy − 2xz − 2yz on linear forms (:func:`and_form`):

.. math::

    f_{consistency} &= \sum_k \Big[\Big(\big(D_{i,k} - D_{j,k} - \textstyle\sum_γ γ D_{k,γ}\big)/Δ_d\Big)^2
        + s(r_k, a_k, f_{i,k}) + s(r_k, 1 - a_k, f_{j,k}) + 2 f_{encoding}(D_k)\Big],

with f_delay from the costs above and no separate f_conflict (a real conflict's manoeuvre is forced
by the gates). The last term is 0 on valid states; it is there because r_k reaches 2 or more on
invalid one-hot states, where s alone goes negative: s(r, y, z) + (r + q − 1)² ≥ 0 for all
integers r, q ≥ 0 (q the other bits of D_k; (r − 2)² at y = 0, (r − 1)(r − 2) at y = 1), so every
term is an integer ≥ 0 on every one-hot and binary state, 0 exactly on the feasible values and ≥ 1
otherwise: λ_e, λ_c > E* certifies (:mod:`atmexp.models.general`); domain wall's
indicators reach −1 off its valid states, so there the exact QUBO minimum checks the weights.

**Qubits.** N_f (N_d + 1) + 3 N_c + Σ_k |R_k| one-hot (2 N_c of them ancillas: the flown bits),
|R_k| = 2 N_d + (M_{i,k} + M_{j,k})/Δ_d + 1; binary: N_f ⌈log2(N_d + 1)⌉ + 3 N_c + Σ_k ⌈log2 |R_k|⌉
plus its product ancillas.

**Contains departure delays.** A conflict-free departure schedule with every f = 0 satisfies every
relation at the same cost, so the optimum is never above the departure-delay optimum; and
:mod:`.flexible_avoidance` (a_{i,k} = f_{i,k}) allows every schedule allowed here, so its optimum is
never above this one.

>>> from atmexp.instances import Instance
>>> from atmexp.qubo.grid import DelayGrid
>>> from atmexp.models.manoeuvre import ManoeuvreDelays
>>> inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
>>> p = exclusive_problem(inst, DelayGrid(3, 6), ManoeuvreDelays.constant(inst, 3))
>>> [v.key for v in p.variables]
['d0', 'd1', 'a0', 'f0_0', 'f1_0', 'D0']
>>> p.solve_exact().total_delay
3.0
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
from atmexp.qubo.encodings import Part
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN


@dataclass
class ExclusiveConfig(ManoeuvreConfig):
    """The dog-leg and its speed (:class:`~atmexp.models.manoeuvre.ManoeuvreConfig`)."""

    name: str = "exclusive_avoidance"


def designation_key(k: int) -> str:
    return f"a{k}"


def flown_key(f: int, k: int) -> str:
    return f"f{f}_{k}"


def and_form(part: Part, x: dict, y: dict, z: str) -> None:
    """part += s(x, y, z) = 3z + xy − 2xz − 2yz for linear forms x, y over disjoint variables that
    are 0/1 on valid states and a bit z (0 iff z = xy there, ≥ 1 otherwise)."""
    zf = {z: 1.0}
    part.add_linear(zf, 3.0)
    part.add_product(x, y)
    part.add_product({k: -2.0 * c for k, c in x.items()}, zf)
    part.add_product({k: -2.0 * c for k, c in y.items()}, zf)


@dataclass(frozen=True, eq=False)
class ExclusiveProblem(AccumulatedProblem):
    def local_nogoods(self) -> Iterable[Nogood]:
        for k, (i, j) in enumerate(self.base.conflicts):
            a, fi, fj, D = designation_key(k), flown_key(i, k), flown_key(j, k), self.D_key(k)
            band = self.forbidden_D(k)
            for l in range(self.var[D].size):
                if band and band[0] <= l <= band[1]:
                    yield ((D, l), (a, 1), (fi, 0))
                    yield ((D, l), (a, 0), (fi, 1))
                    yield ((D, l), (a, 0), (fj, 0))
                    yield ((D, l), (a, 1), (fj, 1))
                else:
                    yield ((D, l), (fi, 1))
                    yield ((D, l), (fj, 1))

    def penalties(self, forms) -> None:
        self.add_consistency(forms)
        part = forms.consistency
        for k, (i, j) in enumerate(self.base.conflicts):
            D, band = self.D_key(k), self.forbidden_D(k)
            r = forms.ind(D, *band) if band else {}
            a = plain_label(designation_key(k))
            and_form(part, r, {a: 1.0}, plain_label(flown_key(i, k)))
            and_form(part, r, {None: 1.0, a: -1.0}, plain_label(flown_key(j, k)))
            # 0 on valid states; keeps the gates ≥ 0 where several of D_k's bits are set.
            pen = forms.encoding.penalty(D, self.var[D].nd)
            part.add_linear(pen.linear, 2.0)
            for (u, v), c in pen.quadratic.items():
                part.add_quadratic(u, v, 2.0 * c)
            part.offset += 2.0 * pen.offset


def exclusive_problem(
    instance: Instance,
    grid: DelayGrid,
    delays: ManoeuvreDelays,
    *,
    consistency_weight: float = 1.0,
    delta_t: int = DELTA_T_MIN,
) -> ExclusiveProblem:
    """The exclusive-avoidance problem for given manoeuvre delays d_{i,k} (minutes)."""
    paths, rows, sizes = accumulation(instance, grid, delays, flown_key)
    variables = departure_vars(instance, grid)
    for k, (i, j) in enumerate(instance.conflicts):
        variables.append(IntVar(designation_key(k), 2, role="designation", plain=True))
        for f in (i, j):
            variables.append(IntVar(flown_key(f, k), 2, (0.0, float(delays[(f, k)])), flight=f, role="aux", plain=True))
        variables.append(IntVar(AccumulatedProblem.D_key(k), sizes[k], role="difference"))
    data = {"manoeuvre_delays": delays.to_data(), "speed": delays.source}
    return ExclusiveProblem(
        model="exclusive_avoidance",
        base=instance,
        grid=grid,
        variables=tuple(variables),
        consistency_weight=float(consistency_weight),
        delta_t=delta_t,
        data=data,
        paths=paths,
        rows=tuple(rows),
        delays=delays,
    )


@MODELS.register("exclusive_avoidance", check=check_geometry)
class ExclusiveAvoidance:
    Config = ExclusiveConfig

    def build(
        self, instance: Instance, grid: DelayGrid, cfg, *, delta_t: int = DELTA_T_MIN, dataset=None, cache=None, **_
    ) -> ExclusiveProblem:
        delays = manoeuvre_delays(instance, grid, cfg, dataset=dataset, cache=cache)
        return exclusive_problem(
            instance, grid, delays, consistency_weight=float(cfg.consistency_weight), delta_t=delta_t
        )

    def resolution(self, problem: ExclusiveProblem, values: dict[str, int]) -> Resolution:
        return problem.resolution(values)

    def check_resolution(
        self,
        instance: Instance,
        grid: DelayGrid,
        res: Resolution,
        cfg,
        *,
        delta_t: int = DELTA_T_MIN,
        problem: ExclusiveProblem | None = None,
        **_,
    ) -> list[str]:
        """From the instance's conflicts: accumulated delays re-propagated, exactly one flight
        manoeuvring at each real conflict and none at the others."""
        delays = problem.delays.delays if problem is not None else manoeuvre_delays(instance, grid, cfg).delays
        return check_accumulated(instance, grid, res, delays, delta_t=delta_t, both_may_move=False, only_if_real=True)
