r"""Manoeuvre delays d_{i,k} and the accumulated delays they build (the appendix's local models).

**Geometry.** Flight i flies around the other flight of conflict k by a symmetric lateral dog-leg:
it leaves its track at angle β (``model.angle_deg``, default 30°), flies out to the lateral offset
w (``model.offset_nm``, default Δ_x = 30 NM), parallel to the track for as long as needed, and back
at β. Each oblique leg is w / sin β long and advances w / tan β along the track, so the extra path
and the extra time at ground speed v_{i,k} (kt) are

.. math::  Δs = 2w\Big(\frac{1}{\sin β} - \frac{1}{\tan β}\Big) = 2w \tan\frac{β}{2}, \qquad
           t_{i,k} = 60\,Δs / v_{i,k}\ \text{min}, \qquad
           d_{i,k} = Δ_d \big\lceil t_{i,k} / Δ_d \big\rceil .

w = 30 NM, β = 30° give Δs = 16.08 NM: 2.01 min at 480 kt, so d_{i,k} = Δ_d for Δ_d ≥ 3.
Rounding *up* to the delay step keeps every accumulated delay D_{i,k} = d_i + Σ d_{i,k'} a multiple
of Δ_d, so every difference D_k = D_{i,k} − D_{j,k} lies on the lattice Δ_d ℤ that one bit per value
of D_k covers (1e-9 of a step is forgiven, so that 3.0000000001 min stays 3).

**Speed.** With the dataset's trajectories (``model.speed: trajectories`` and an instance that is a
component of ``dataset``): v_{i,k} is the mean great-circle distance per minute of flight i over
the minutes s − 5 … s + 5 of its trajectory, s the first minute of conflict k on its clock
(``instance.conflict_times``). Otherwise (random or HDF5 instances, or ``model.speed: constant``)
v_{i,k} = ``model.speed_kt`` (default 480 kt). :attr:`ManoeuvreDelays.source` says which
("trajectories" or e.g. "constant_480kt").

**Accumulation** (:class:`AccumulatedProblem`, shared by :mod:`.flexible_avoidance` and
:mod:`.exclusive_avoidance`): flight i reaches its conflicts K_i in path order
(:meth:`~atmexp.instances.Instance.conflicts_of`) and

.. math::  D_{i,k} = d_i + \sum_{k' \in K_{i,k}} d_{i,k'}\, x_{i,k'}

with x_{i,k'} the model's 0/1 "flight i flew its manoeuvre at k'" variable. D_{i,k} lies in
[0, d_max + M_{i,k}], M_{i,k} = Σ_{k' ∈ K_{i,k}} d_{i,k'}, so D_k takes its values in
R_k = Δ_d {−N_d − M_{j,k}/Δ_d, …, N_d + M_{i,k}/Δ_d}: |R_k| = 2N_d + (M_{i,k} + M_{j,k})/Δ_d + 1
values, every reachable difference and nothing else outside its hull. Accumulated delays are not
capped at d_max: a flight that manoeuvres may arrive at a later conflict more than d_max late,
where the instance's B_k (detected for |s − t| < d_max + Δ_t) still decides it, as the paper's
model assumes. The consistency relation D_k = D_{i,k} − D_{j,k} spans d_i, d_j, D_k and every earlier
x of both flights, so as nogoods it is exponential; the exact model therefore adds the accumulated
delays A_{i,k} as its own integer variables (A_{i,k_1} = d_i, A_{i,k_{t+1}} = A_{i,k_t} + d_{i,k_t}
x_{i,k_t}, D_k = A_{i,k} − A_{j,k}, each a clause per value combination: polynomial), and the decoding
and :meth:`AccumulatedProblem.is_feasible` evaluate the linear relation directly. The nogood list
(validity maps) enumerates it and is meant for small instances only.

>>> round(extra_path_nm(30.0, 30.0), 4)  # 2 · 30 · tan 15°
16.077
>>> round(manoeuvre_minutes(extra_path_nm(30.0, 30.0), 480.0), 4)
2.0096
>>> round_up_to_step(2.0096, 3), round_up_to_step(3.0000000001, 3), round_up_to_step(6.2, 3)
(3, 3, 9)
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from pysat.card import CardEnc, EncType

from atmexp.data.geodesy import great_circle_km
from atmexp.errors import UserError, check_choice
from atmexp.instances.instance import Instance
from atmexp.models.general import (
    GeneralProblem,
    GeneralQubo,
    IntVar,
    Nogood,
    add_square,
    plain_label,
    solve_value_wcnf,
    value_wcnf,
)
from atmexp.models.problem import Resolution
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_X_NM, NM_KM

#: Minutes either side of a conflict's first minute over which a flight's ground speed is averaged.
SPEED_WINDOW_MIN = 5
#: Consistency nogoods enumerated at most (the list is only for validity maps of small instances).
MAX_ENUMERATED_NOGOODS = 2_000_000


# ---------------------------------------------------------------------------------- geometry


def extra_path_nm(offset_nm: float = DELTA_X_NM, angle_deg: float = 30.0) -> float:
    """Δs = 2w tan(β/2): the dog-leg's path beyond the straight track, NM."""
    return 2.0 * offset_nm * math.tan(math.radians(angle_deg) / 2.0)


@dataclass
class ManoeuvreConfig:
    """``offset_nm``, ``angle_deg``: the dog-leg (w, β); ``speed``: trajectories (the dataset's
    ground speed at each conflict, when the instance is one of its components) | constant;
    ``speed_kt``: the constant (and fallback) ground speed; ``consistency_weight``:
    λ_consistency / λ_conflict (≥ 1)."""

    name: str = ""
    offset_nm: float = DELTA_X_NM
    angle_deg: float = 30.0
    speed: str = "trajectories"
    speed_kt: float = 480.0
    consistency_weight: float = 1.0


def manoeuvre_minutes(extra_nm: float, speed_kt: float) -> float:
    """The time the extra path takes at ``speed_kt``, minutes."""
    return 60.0 * extra_nm / speed_kt


def round_up_to_step(minutes: float, step: int) -> int:
    """Δ_d ⌈minutes/Δ_d⌉ (integer minutes on the delay lattice)."""
    return step * max(0, math.ceil(minutes / step - 1e-9))


@dataclass(frozen=True)
class ManoeuvreDelays:
    """d_{i,k} (minutes, multiples of Δ_d) and the ground speed v_{i,k} (kt) it was computed at, by
    (flight, conflict index); ``source``: "trajectories" or "constant_<v>kt"."""

    delays: dict[tuple[int, int], int]
    speeds: dict[tuple[int, int], float] = field(default_factory=dict)
    source: str = ""

    def __getitem__(self, fk: tuple[int, int]) -> int:
        return self.delays[fk]

    def to_data(self) -> list:
        return [[f, k, d] for (f, k), d in sorted(self.delays.items())]

    @classmethod
    def constant(cls, instance: Instance, minutes: int) -> ManoeuvreDelays:
        """Every d_{i,k} = ``minutes`` (tests, and what a constant speed gives)."""
        return cls(
            {(f, k): int(minutes) for k, pair in enumerate(instance.conflicts) for f in pair},
            source=f"constant_{minutes}min",
        )


def check_geometry(cfg, root=None) -> None:
    """The manoeuvre models' config rules."""
    if not cfg.offset_nm > 0:
        raise UserError(f"model.offset_nm={cfg.offset_nm} must be > 0")
    if not 0 < cfg.angle_deg < 180:
        raise UserError(f"model.angle_deg={cfg.angle_deg} must be in (0, 180)")
    if not cfg.speed_kt > 0:
        raise UserError(f"model.speed_kt={cfg.speed_kt} must be > 0")
    check_choice("model.speed", cfg.speed, SPEED_SOURCES)
    if not cfg.consistency_weight >= 1:
        raise UserError(f"model.consistency_weight={cfg.consistency_weight} must be >= 1")


def trajectory_speeds(traj, instance: Instance, window: int = SPEED_WINDOW_MIN) -> dict[tuple[int, int], float]:
    """v_{i,k} in kt from the trajectories (module docstring); flights with fewer than two
    consecutive minutes in the window are left out."""
    flight = np.asarray(traj.flight)
    out: dict[tuple[int, int], float] = {}
    for k, ((i, j), times) in enumerate(zip(instance.conflicts, instance.conflict_times)):
        for f, s in ((i, times[0]), (j, times[1])):
            lo, hi = np.searchsorted(flight, f, "left"), np.searchsorted(flight, f, "right")
            minute = np.asarray(traj.minute[lo:hi])
            sel = np.nonzero((minute >= s - window) & (minute <= s + window))[0] + lo
            if len(sel) < 2:
                continue
            a, b = sel[:-1], sel[1:]
            step = np.asarray(traj.minute[b]) - np.asarray(traj.minute[a])
            ok = step == 1
            if not ok.any():
                continue
            km = great_circle_km(
                np.asarray(traj.latitude[a][ok]),
                np.asarray(traj.longitude[a][ok]),
                np.asarray(traj.latitude[b][ok]),
                np.asarray(traj.longitude[b][ok]),
            )
            out[(f, k)] = float(np.mean(km)) * 60.0 / NM_KM
    return out


def _from_dataset(instance: Instance, dataset) -> bool:
    return (
        dataset is not None
        and instance.conflict_times is not None
        and str(instance.source).startswith(f"{dataset.path} ")
    )


def _dataset_speeds(instance: Instance, dataset, cache) -> dict[tuple[int, int], float] | None:
    """v_{i,k} from the dataset's trajectories (cached); None when the instance is not one of its
    components."""
    if not _from_dataset(instance, dataset):
        return None
    from atmexp.data.datasets import file_sha256, load_dataset

    def compute():
        traj, _ = load_dataset(dataset)
        return sorted((f, k, v) for (f, k), v in trajectory_speeds(traj, instance).items())

    key = {
        "dataset": file_sha256(dataset.path),
        "flights": list(instance.flights),
        "conflicts": [list(c) for c in instance.conflicts],
        "times": [list(t) for t in instance.conflict_times],
        "window": SPEED_WINDOW_MIN,
    }
    rows = cache.get_or_compute("manoeuvre_speeds", key, compute)[0] if cache is not None else compute()
    return {(f, k): v for f, k, v in rows}


def _no_speeds(instance: Instance, dataset, cache) -> None:
    return None


#: ``model.speed``: where v_{i,k} comes from (None: ``model.speed_kt`` for every one).
SPEED_SOURCES = {"trajectories": _dataset_speeds, "constant": _no_speeds}


def manoeuvre_delays(instance: Instance, grid: DelayGrid, cfg, *, dataset=None, cache=None) -> ManoeuvreDelays:
    """d_{i,k} for every conflict of ``instance`` and both its flights (module docstring)."""
    extra = extra_path_nm(float(cfg.offset_nm), float(cfg.angle_deg))
    v0 = float(cfg.speed_kt)
    speed = getattr(cfg, "speed", "trajectories")
    check_choice("model.speed", speed, SPEED_SOURCES, error=ValueError)
    speeds = SPEED_SOURCES[speed](instance, dataset, cache)
    source = f"constant_{v0:g}kt" if speeds is None else "trajectories"
    speeds = speeds if speeds is not None else {}
    delays, used = {}, {}
    for k, pair in enumerate(instance.conflicts):
        for f in pair:
            v = speeds.get((f, k), v0)
            v = v if v > 0 else v0  # a flight holding position in the window has no ground speed to use
            used[(f, k)] = v
            delays[(f, k)] = round_up_to_step(manoeuvre_minutes(extra, v), grid.delay_step)
    return ManoeuvreDelays(delays, used, source)


# ---------------------------------------------------------------------------------- accumulation


@dataclass(frozen=True)
class Row:
    """Σ coef · X_key + const = 0 over variable indices: D_k's consistency relation."""

    k: int
    terms: tuple[tuple[str, int], ...]
    const: int


def index_form(forms, key: str) -> dict:
    """X_key (its index) as a linear form in the configured encoding."""
    v = forms.var[key]
    return {plain_label(key): 1.0} if v.plain else dict(forms.encoding.index(key, v.nd))


@dataclass(frozen=True, eq=False)
class AccumulatedProblem(GeneralProblem):
    """A GeneralProblem whose D_k are tied to departure delays and manoeuvre bits x_{i,k} by
    D_k = D_{i,k} − D_{j,k} (module docstring). ``paths[f]``: (k, key of x_{f,k}, d_{f,k}/Δ_d) in
    path order; ``rows``: one consistency relation per conflict; subclasses write
    :meth:`local_nogoods` (the model's rules, polynomial) and their penalty terms."""

    paths: dict = field(default_factory=dict, compare=False, repr=False)
    rows: tuple[Row, ...] = ()
    delays: ManoeuvreDelays | None = field(default=None, compare=False, repr=False)

    # ------------------------------------------------------------------ what a model writes

    def local_nogoods(self) -> Iterable[Nogood]:
        raise NotImplementedError

    # ------------------------------------------------------------------ shared

    @staticmethod
    def d_key(f: int) -> str:
        return f"d{f}"

    @staticmethod
    def D_key(k: int) -> str:
        return f"D{k}"

    def D_values(self, k: int) -> tuple[int, ...]:
        """D_k in minutes for each of its indices."""
        row = self.rows[k]
        return tuple(self.grid.delay_step * (l - row.const) for l in range(self.var[self.D_key(k)].size))

    def forbidden_D(self, k: int) -> tuple[int, int] | None:
        """The indices [lo, hi] of D_k whose value lies in B_k (None when none does)."""
        lo, hi = self.base.forbidden_differences(self.delta_t)[k]
        step, off, size = self.grid.delay_step, self.rows[k].const, self.var[self.D_key(k)].size
        a, b = max(0, off + -(-lo // step)), min(size - 1, off + hi // step)
        return (a, b) if a <= b else None

    @cached_property
    def local_nogood_list(self) -> tuple[Nogood, ...]:
        return tuple(self.local_nogoods())

    def consistency_nogoods(self) -> Iterator[Nogood]:
        """Every combination breaking a row (exponential in a flight's earlier conflicts)."""
        total = 0
        for row in self.rows:
            Dk = self.D_key(row.k)
            others = [(key, c) for key, c in row.terms if key != Dk]
            size = self.var[Dk].size
            n = math.prod(self.var[key].size for key, _ in others) * (size - 1)
            total += n
            if total > MAX_ENUMERATED_NOGOODS:
                raise UserError(
                    f"model={self.model}: a validity map (task=validity_map, penalty=from_map) of this "
                    f"instance needs over {MAX_ENUMERATED_NOGOODS:,} consistency nogoods; use "
                    "penalty=certified or penalty=unit, or a smaller instance"
                )
            for combo in itertools.product(*(range(self.var[key].size) for key, _ in others)):
                need = row.const + sum(c * l for (_, c), l in zip(others, combo))
                head = tuple((key, l) for (key, _), l in zip(others, combo))
                for l in range(size):
                    if l != need:
                        yield head + ((Dk, l),)

    def nogoods(self) -> Iterable[Nogood]:
        yield from self.local_nogoods()
        yield from self.consistency_nogoods()

    def is_feasible(self, values: dict[str, int]) -> bool:
        if any(all(values[k] == l for k, l in ng) for ng in self.local_nogood_list):
            return False
        return all(row.const + sum(c * values[key] for key, c in row.terms) == 0 for row in self.rows)

    def accumulated(self, values: dict[str, int]) -> tuple[dict, dict, int]:
        """(D_{f,k} by (f, k), arrival delay by f, manoeuvres flown), minutes."""
        step = self.grid.delay_step
        at, arrival, flown = {}, {}, 0
        for f, path in self.paths.items():
            acc = step * values[self.d_key(f)]
            for k, key, m in path:
                at[(f, k)] = acc
                if values[key]:
                    acc += step * m
                    flown += 1
            arrival[f] = acc
        return at, arrival, flown

    def resolution(self, values: dict[str, int]) -> Resolution:
        at, arrival, flown = self.accumulated(values)
        dep = {f: self.grid.delay_step * values[self.d_key(f)] for f in self.base.flights}
        return Resolution(
            departure=dep, at_conflict=at, arrival_delay=arrival, manoeuvres=flown, total_delay=self.cost(values)
        )

    def add_consistency(self, forms) -> None:
        """f_consistency += (D_{i,k} − D_{j,k} − D_k)² per conflict, in units of Δ_d (integers)."""
        for row in self.rows:
            form: dict = {None: float(row.const)}
            for key, c in row.terms:
                for lab, a in index_form(forms, key).items():
                    form[lab] = form.get(lab, 0.0) + c * a
            add_square(forms.consistency, form)

    def build_qubo(self, **kw) -> AccumulatedQubo:
        q = super().build_qubo(**kw)
        return AccumulatedQubo(**{name: getattr(q, name) for name in q.__dataclass_fields__})

    # ------------------------------------------------------------------ the exact optimum

    def solve_exact(self, *, timeout_s: float | None = None, solver: str = "rc2", num_workers: int = 1, seed: int = 0):
        """The exact optimum by RC2 over the QUBO variables plus the accumulated delays A_{f,k}
        (module docstring), or by CP-SAT with them as linear rows (``solver="cpsat"``,
        :mod:`atmexp.models.cpsat`), as a :class:`~atmexp.exact.DelaySolution` of variable indices."""
        t0 = time.perf_counter()
        if solver not in ("rc2", "cpsat"):
            raise ValueError(f"solver={solver!r} is not one of rc2, cpsat")
        if solver == "cpsat":
            from atmexp.models.cpsat import add_accumulated_rows, add_nogoods, solve_value_model, value_model

            model, b = value_model(self)
            add_nogoods(model, b, self.local_nogood_list)
            add_accumulated_rows(self, model, b)
            return solve_value_model(self, model, b, t0=t0, timeout_s=timeout_s, num_workers=num_workers, seed=seed)
        pool, wcnf, lit = value_wcnf(self.variables)
        for ng in self.local_nogood_list:
            wcnf.append([-lit[kv] for kv in ng])
        acc: dict[tuple[int, int], dict[int, int]] = {}
        for f, path in self.paths.items():
            cur = {l: lit[(self.d_key(f), l)] for l in range(self.grid.num_steps + 1)}
            for t, (k, key, m) in enumerate(path):
                acc[(f, k)] = cur
                if t + 1 == len(path):
                    break
                nxt = {v: pool.id(("A", f, path[t + 1][0], v)) for v in range(max(cur) + m + 1)}
                for v, x in cur.items():
                    for b in (0, 1):
                        wcnf.append([-x, -lit[(key, b)], nxt[v + m * b]])
                amo = CardEnc.atmost(list(nxt.values()), 1, vpool=pool, encoding=EncType.seqcounter)
                for cl in amo.clauses:
                    wcnf.append(cl)
                cur = nxt
        for row in self.rows:
            i, j = self.base.conflicts[row.k]
            Dk = self.D_key(row.k)
            for u, x in acc[(i, row.k)].items():
                for w, y in acc[(j, row.k)].items():
                    l = u - w + row.const
                    wcnf.append([-x, -y, lit[(Dk, l)]] if 0 <= l < self.var[Dk].size else [-x, -y])
        return solve_value_wcnf(self, wcnf, lit, t0=t0, timeout_s=timeout_s)


@dataclass(frozen=True, eq=False)
class AccumulatedQubo(GeneralQubo):
    """A GeneralQubo whose decoding evaluates the consistency rows directly (not the enumerated
    nogoods) and whose ancillas include the model's auxiliary variables (role "aux")."""

    @property
    def num_ancillas(self) -> int:
        return super().num_ancillas + sum(1 for v in self.instance.variables if v.role == "aux")

    def feasible_values(self, values: np.ndarray) -> np.ndarray:
        """No local nogood holds and every consistency row is exact (evaluated, not enumerated)."""
        problem, col = self.instance, self._column
        feasible = self.nogoods_clear(values, problem.local_nogood_list)
        for row in problem.rows:
            total = np.full(len(values), row.const, dtype=np.int64)
            for key, c in row.terms:
                total += c * values[:, col[key]]
            feasible &= total == 0
        return feasible


def accumulation(instance: Instance, grid: DelayGrid, delays: ManoeuvreDelays, bit_key) -> tuple[dict, list, list]:
    """(paths, rows, |R_k| per conflict) of :class:`AccumulatedProblem` for manoeuvre bits named
    ``bit_key(f, k)``."""
    step, nd = grid.delay_step, grid.num_steps
    paths = {}
    for f in instance.flights:
        path = []
        for k in instance.conflicts_of(f):
            d = delays[(f, k)]
            if d % step or d <= 0:
                raise ValueError(f"manoeuvre delay d_{f},{k} = {d} min is not a positive multiple of Δ_d = {step}")
            path.append((k, bit_key(f, k), d // step))
        paths[f] = tuple(path)
    before: dict[tuple[int, int], list[tuple[str, int]]] = {}
    for f, path in paths.items():
        for t, (k, _, _) in enumerate(path):
            before[(f, k)] = [(key, m) for _, key, m in path[:t]]
    rows, sizes = [], []
    for k, (i, j) in enumerate(instance.conflicts):
        bi, bj = before[(i, k)], before[(j, k)]
        off = nd + sum(m for _, m in bj)
        sizes.append(off + nd + sum(m for _, m in bi) + 1)
        terms = [
            (AccumulatedProblem.d_key(i), 1),
            *((key, m) for key, m in bi),
            (AccumulatedProblem.d_key(j), -1),
            *((key, -m) for key, m in bj),
            (AccumulatedProblem.D_key(k), -1),
        ]
        rows.append(Row(k, tuple(terms), off))
    return paths, rows, sizes


def departure_vars(instance: Instance, grid: DelayGrid) -> list[IntVar]:
    step, nd = grid.delay_step, grid.num_steps
    return [
        IntVar(
            AccumulatedProblem.d_key(f),
            nd + 1,
            tuple(float(step * a) for a in range(nd + 1)),
            flight=f,
            role="departure",
        )
        for f in instance.flights
    ]


def check_accumulated(
    instance: Instance,
    grid: DelayGrid,
    res: Resolution,
    delays: dict,
    *,
    delta_t: int,
    both_may_move: bool,
    only_if_real: bool,
) -> list[str]:
    """Independent check of a resolution of a manoeuvre model: departures on the grid; along each
    flight's conflicts (in path order) the accumulated delay grows only by that flight's own
    manoeuvre delays; at each conflict, real ⇒ at least one flew, never both unless
    ``both_may_move``, and not real ⇒ none flew when ``only_if_real``; and the total is Σ arrival
    delays."""
    from atmexp.models.departure_delay import off_grid

    wrong = off_grid(res.departure, grid)
    flew = {}
    for f in instance.flights:
        ks = instance.conflicts_of(f)
        acc = res.departure[f]
        for t, k in enumerate(ks):
            if res.at_conflict.get((f, k)) != acc:
                wrong.append(
                    f"flight {f}: accumulated delay {res.at_conflict.get((f, k))} at conflict {k}, expected {acc}"
                )
            acc = res.at_conflict.get((f, k), acc)
            nxt = res.at_conflict.get((f, ks[t + 1])) if t + 1 < len(ks) else res.arrival_delay.get(f)
            inc = (nxt if nxt is not None else acc) - acc
            if inc not in (0, delays[(f, k)]):
                wrong.append(f"flight {f}: {inc} min added at conflict {k}, not 0 or d_{f},{k} = {delays[(f, k)]}")
            flew[(f, k)] = inc != 0
            acc += inc
    for k, ((i, j), (lo, hi)) in enumerate(zip(instance.conflicts, instance.forbidden_differences(delta_t))):
        real = lo <= res.at_conflict.get((i, k), 0) - res.at_conflict.get((j, k), 0) <= hi
        n = flew.get((i, k), False) + flew.get((j, k), False)
        if not both_may_move and n == 2:
            wrong.append(f"conflict {k} {(i, j)}: both flights manoeuvre")
        if real and n == 0:
            wrong.append(f"conflict {k} {(i, j)} is real and nobody manoeuvres")
        if only_if_real and not real and n:
            wrong.append(f"conflict {k} {(i, j)} is not real, yet a flight manoeuvres")
    total = sum(res.arrival_delay.values())
    if abs(total - res.total_delay) > 1e-6:
        wrong.append(f"total delay {res.total_delay} is not the arrival delays' sum {total}")
    return wrong
