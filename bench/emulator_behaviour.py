"""Behaviour of ``solver=qpu_emulator`` on I_18 instances, in the parts listed below.

Usage::

    python bench/emulator_behaviour.py [--day PATH] [--reads 10000] [--parts abcdefghno] [--jobs 2]
                                       [--max-flights 50] [--noise-scales 0,0.5,2]
                                       [--set beta_range=0.1,5 ...] [--json out.json]

Instances: the components of the shipped day at d_max = 18 (``data/synthetic_nat_day.trajdata.gz``
by default, or ``--day``); without a day, a seeded stand-in set of random instances with a long
tail of sizes (the output says which). Each instance: QUBO with Δd = 6, d_max = 18, λ = 1
(normalized); reference = the exact optimum of the QUBO (RC2 delay optimum, certified, else the
RC2 QUBO minimum, :func:`atmexp.exact.reference.resolve_reference`; instances whose optimum is not
proven in ``--exact-timeout`` are left out and listed); best of 3 minorminer embeddings on
chimera_c16; the emulator under ``FixedEmbeddingComposite``, minimize-energy chain-break
resolution; p = share of reads whose logical energy equals the reference (counting
num_occurrences). C_max is that of the embedded Ising model with its chain couplings.

Parts (``--parts``):

- ``a``: p > 0 for every instance of at most 40 logical qubits (J_F = −1 absolute);
- ``b``: the median p (35 %, 65 % percentiles) by N_f, J_F = −1;
- ``c``: p against C_max, binned, J_F = −1;
- ``d``: the J_F sweep relative to the largest embedded coefficient, −1.25 … −0.125, on the
  instance with N_f = 5, N_c = 5 (the nearest one when there is none), then on every instance
  with 5–10 flights, counting those whose optimum is interior;
- ``o``: the study's Fig. 16 protocol: per instance the best p over J_F ∈ {−1, −0.5, −0.25} ×
  max|c|, against the C_max at that J_F;
- ``n``: the precision mechanism: (c) again with both σ multiplied by each ``--noise-scales``
  factor, for the instances with more than 40 logical qubits;
- ``h``: the quantum signature of Boixo et al., "Experimental signature of programmable quantum
  annealing" (Nat. Commun. 4, 2067, 2013), on their 8-qubit instance (:func:`signature_instance`),
  native on one Chimera cell of the 2000Q (no chains), 20 µs on the 2000Q schedule: the ratio
  P(isolated) / mean P(clustered) of the emulator under each ``dynamics`` beside dwave-samplers'
  SimulatedAnnealingSampler's. Hardware, SQA and SVMC suppress the isolated state (ratio < 1);
  classical thermal annealing does not. Needs no day (``--parts h`` runs it alone);
- ``e``: pauses (``schedule=pause``: t_p ∈ :data:`PAUSE_T` µs at each s_p of :data:`PAUSE_S`
  during a 20 µs ramp), J_F = −1, on every instance with 5–10 flights, against the unpaused
  anneal of the same ramp sent as ``anneal_schedule`` [(0, 0), (20, 1)], so that both follow the
  device's A(s), B(s); also against a linear anneal as long as the paused one. Counts the
  instances where a pause after the A = B crossing and before s = 0.8 raises p with its
  bootstrap interval above the unpaused one, the largest |Δp| of early (s_p ≤ 0.2) and late
  (s_p ≥ 0.8) pauses, and where the longer pause gave the higher p;
- ``f``: reverse anneals (``schedule=reverse``: down to each s* of :data:`REVERSE_S`, 10 µs
  there, back; every read from the initial state) from the lowest-energy non-optimal local
  minimum of 200 seeded steepest-descent runs on the logical model (``FixedEmbeddingComposite``
  gives each qubit of a chain its variable's value), against a forward linear anneal of the same
  total duration, on the same instances: the s* where the reverse interval lies above the
  forward one;
- ``g``: the best pause point (t_p = 40 µs, s_p ∈ :data:`G_S`) at each relative |J_F| of
  :data:`G_JF`, on the same instances: a report, with the direction of
  the shift from the weakest to the strongest chains (Gonzalez Izquierdo et al., arXiv
  2006.08526, find it earlier with stronger chains). ``--parts efg`` prepares only the
  instances with 5–10 flights.

The default ``--parts`` is every part.

``--set key=value`` overrides an emulator setting (e.g. ``--set sweeps_per_us=20``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dwave.system import FixedEmbeddingComposite  # noqa: E402

from atmexp.embedding import find_embedding, target_graph  # noqa: E402
from atmexp.embedding.chain_breaks import chain_break_method  # noqa: E402
from atmexp.embedding.chains import embedded_ising, resolve_chain_strength  # noqa: E402
from atmexp.embedding.minor import source_graph  # noqa: E402
from atmexp.exact import solve_delays  # noqa: E402
from atmexp.exact.reference import resolve_reference  # noqa: E402
from atmexp.instances.generator import random_instance  # noqa: E402
from atmexp.instances.instance import Instance  # noqa: E402
from atmexp.metrics.bootstrap import bootstrap_intervals  # noqa: E402
from atmexp.metrics.success import is_optimal  # noqa: E402
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo, c_max  # noqa: E402
from atmexp.schedules import build  # noqa: E402
from atmexp.schedules.functions import annealing_functions  # noqa: E402
from atmexp.schedules.pause import PauseConfig  # noqa: E402
from atmexp.schedules.reverse import ReverseConfig  # noqa: E402
from atmexp.solvers.emulator import EmulatorSettings, QpuEmulatorSampler  # noqa: E402

DEFAULT_DAY = ROOT / "data" / "synthetic_nat_day.trajdata.gz"
ALL_PARTS = "abcdefghno"
TARGET = "chimera_c16"
GRID = DelayGrid(delay_step=6, max_delay=18)
WEIGHTS = PenaltyWeights()
SWEEP = (1.25, 1.0, 0.875, 0.75, 0.625, 0.5, 0.375, 0.25, 0.125)
OPT_GRID = (1.0, 0.5, 0.25)
C_BINS = (0, 6, 10, 14, 20, 30, 45, math.inf)
#: Parts (e)-(g): the ramp time T (µs, a full 0 -> 1 ramp), the pause points s_p and lengths t_p
#: of (e), the turning points s* and hold of (f), the relative |J_F| and s_p of (g), and where
#: (e) calls a pause early, late, or in the window after the A = B crossing.
T_ANNEAL = 20.0
PAUSE_S = (0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.55, 0.6, 0.7, 0.8, 0.9)
PAUSE_T = (10.0, 40.0)
EARLY, LATE = 0.2, 0.8
REVERSE_S = (0.3, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8)
REVERSE_HOLD = 10.0
G_JF = (1.25, 1.0, 0.75, 0.5, 0.375)
G_S = (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7)
G_TP = 40.0
#: (e)-(g) run on the instances with this many flights (those of (d)'s sweep).
EFG_FLIGHTS = (5, 10)
DESCENT_STARTS = 200
CI_LEVEL, CI_RESAMPLES = 0.95, 2000
# Without a day: many small components and a long tail, up to the 50-flight / 104-conflict
# instance of the study's Table II.
STANDIN_SIZES = (
    [(2, 1)] * 12
    + [(2, 2)] * 4
    + [(3, 2)] * 6
    + [(3, 3)] * 3
    + [(4, 4)] * 3
    + [(4, 5)] * 2
    + [(5, 5)] * 2
    + [(6, 8)] * 2
    + [(7, 10)] * 2
    + [(8, 12), (9, 14), (10, 16), (12, 22), (14, 27), (16, 33), (19, 47), (24, 55), (30, 70), (50, 104)]
)


def instances(day: Path) -> tuple[str, list[Instance]]:
    if day.exists():
        import hashlib

        from atmexp.conflicts.cluster import cluster_conflicts
        from atmexp.conflicts.detect import detect_raw_conflicts
        from atmexp.data.trajdata import read_trajdata
        from atmexp.instances.graph import components

        print(f"# day {day}: sha256 {hashlib.sha256(day.read_bytes()).hexdigest()}")
        traj, _ = read_trajdata(day)
        raw = detect_raw_conflicts(traj, max_delay=GRID.max_delay)
        comps = components(cluster_conflicts(raw, rule="study"), num_flights=traj.num_flights, name_prefix="day_")
        return f"{day.name}, components at d_max={GRID.max_delay}", [c.instance for c in comps]
    insts = [
        random_instance(num_flights=nf, num_conflicts=nc, seed=100 + k) for k, (nf, nc) in enumerate(STANDIN_SIZES)
    ]
    return "stand-in random instances (no shipped day found)", insts


@dataclass
class Prepared:
    instance: Instance
    logical: int
    physical: int
    max_chain: int
    reference: float | None
    reference_label: str
    chains: dict


def prepare(args: tuple[Instance, float]) -> Prepared:
    inst, exact_timeout = args
    q = build_qubo(inst, grid=GRID, weights=WEIGHTS)
    ref = resolve_reference(
        q, solve_delays(inst, grid=GRID, timeout_s=exact_timeout), max_qubo_variables=10_000, timeout_s=exact_timeout
    )
    known = ref.label in ("certified", "exact_qubo")
    emb = find_embedding(
        source_graph(q.bqm.quadratic, q.bqm.variables),
        target_graph(TARGET),
        target_name=TARGET,
        tries=3,
        timeout_s=30,
        seed=7,
    )
    return Prepared(
        inst,
        q.num_logical_qubits,
        emb.physical_qubits,
        emb.max_chain_length,
        ref.energy if known else None,
        ref.label,
        dict(emb.chains) if emb.ok else {},
    )


def success(
    prep: Prepared,
    *,
    chain_strength: float,
    mode: str,
    reads: int,
    settings: dict,
    seed: int,
    schedule: list | None = None,
    initial_state: dict | None = None,
    initial_energy: float | None = None,
) -> dict:
    """p and companions for one instance and chain strength (absolute, or relative to max|c|).

    Without ``schedule`` the anneal is ``annealing_time=20`` (the geometric ramp); with it, the
    points go to the emulator as ``anneal_schedule`` (the device's A(s), B(s)). ``initial_state``
    (logical variable → ±1) starts a reverse anneal: ``FixedEmbeddingComposite`` gives every qubit
    of a variable's chain that variable's value, and every read starts from it. ``share_initial``
    is the share of reads at ``initial_energy`` (the initial state's logical energy).
    """
    q = build_qubo(prep.instance, grid=GRID, weights=WEIGHTS)
    target = target_graph(TARGET)
    cs = resolve_chain_strength(q.bqm, prep.chains, target, mode=mode, value=chain_strength)
    spin = q.bqm.spin
    qpu = QpuEmulatorSampler.for_target(TARGET, **settings)
    timing = {"annealing_time": T_ANNEAL} if schedule is None else {"anneal_schedule": [list(pt) for pt in schedule]}
    if initial_state is not None:
        timing |= {"initial_state": initial_state, "reinitialize_state": True}
    t0 = time.perf_counter()
    ss = FixedEmbeddingComposite(qpu, embedding=prep.chains).sample(
        spin,
        num_reads=reads,
        chain_strength=cs,
        seed=seed,
        chain_break_method=chain_break_method("minimize_energy", spin, prep.chains),
        chain_break_fraction=True,
        **timing,
    )
    wall = time.perf_counter() - t0
    occ = ss.record.num_occurrences
    hits = is_optimal(ss.record.energy, prep.reference)
    successes = int(occ[hits].sum())
    lo, hi = bootstrap_intervals(
        successes=successes,
        num_reads=reads,
        level=CI_LEVEL,
        resamples=CI_RESAMPLES,
        seed=seed,
        time_per_read_us=1.0,
    )["success_probability"]
    share_initial = (
        float(occ[is_optimal(ss.record.energy, initial_energy)].sum()) / reads if initial_energy is not None else None
    )
    return {
        "p": successes / reads,
        "successes": successes,
        "ci": (lo, hi),
        "share_initial": share_initial,
        "duration_us": T_ANNEAL if schedule is None else float(schedule[-1][0]),
        "sweeps": None if schedule is None else num_sweeps(schedule, settings),
        "c_max": c_max(embedded_ising(q.bqm, prep.chains, target, chain_strength=cs)),
        "chain_strength": cs,
        "chain_break_fraction": float(np.average(ss.record.chain_break_fraction, weights=occ)),
        "wall_s": wall,
    }


def linear_schedule(duration_us: float) -> list[tuple[float, float]]:
    """The linear anneal as explicit points, (0, 0), (T, 1): sent as ``anneal_schedule``, it runs
    through the device's A(s), B(s) like the paused and reverse schedules it is compared with."""
    return [(0.0, 0.0), (float(duration_us), 1.0)]


def pause_schedule(s_p: float, t_p: float, anneal_time_us: float = T_ANNEAL) -> list[tuple[float, float]]:
    """``schedule=pause``'s points: the ramp at 1/T to s_p, t_p µs there, on to 1 (T + t_p in all)."""
    return build(PauseConfig(s_p=s_p, t_p=t_p), anneal_time_us=anneal_time_us)


def reverse_schedule(
    s_star: float, hold_us: float = REVERSE_HOLD, anneal_time_us: float = T_ANNEAL
) -> list[tuple[float, float]]:
    """``schedule=reverse``'s points: from s = 1 down to s* at 1/T, ``hold_us`` there, back to 1."""
    return build(ReverseConfig(s_star=s_star, hold_us=hold_us), anneal_time_us=anneal_time_us)


def num_sweeps(schedule, settings: dict) -> int:
    """The sweeps per read the emulator runs for ``schedule`` under ``settings``."""
    import networkx as nx

    return QpuEmulatorSampler(nx.Graph(), **settings).num_sweeps(anneal_schedule=[list(pt) for pt in schedule])


def crossing(settings: dict) -> float:
    """The s where A(s) = B(s) on the emulator's device (0.405 on the 2000Q)."""
    return annealing_functions(EmulatorSettings(**settings).annealing_functions).s_where_ratio(1.0)


def local_minimum(prep: Prepared, *, starts: int = DESCENT_STARTS, seed: int) -> dict | None:
    """The lowest-energy non-optimal local minimum of the logical model among ``starts``
    steepest-descent runs (dwave-samplers' ``SteepestDescentSolver``) from seeded random states.

    Returns the state (logical variable → ±1 of the SPIN model), its energy, its gap to the
    reference, and how many of the starts ended optimal; None when every start ended optimal.
    """
    from dwave.samplers import SteepestDescentSolver

    spin = build_qubo(prep.instance, grid=GRID, weights=WEIGHTS).bqm.spin
    ss = SteepestDescentSolver().sample(spin, num_reads=starts, seed=seed).aggregate()
    energies = ss.record.energy
    optimal = is_optimal(energies, prep.reference)
    if optimal.all():
        return None
    k = int(np.flatnonzero(~optimal)[np.argmin(energies[~optimal])])
    return {
        "state": {v: int(x) for v, x in zip(ss.variables, ss.record.sample[k])},
        "energy": float(energies[k]),
        "gap": float(energies[k] - prep.reference),
        "optimal_starts": int(ss.record.num_occurrences[optimal].sum()),
        "starts": starts,
    }


def pause_points(s_grid=PAUSE_S, t_grid=PAUSE_T) -> list[tuple]:
    """Part (e)'s runs as (key, chain strength, mode, schedule keywords): the explicit linear
    anneal of T (key ("linear", T)), one as long as each paused one (("linear", T + t_p)), and
    each pause ((s_p, t_p)); J_F = −1 absolute."""
    out = [(("linear", T_ANNEAL), 1.0, "absolute", {"schedule": linear_schedule(T_ANNEAL)})]
    for t_p in t_grid:
        out.append((("linear", T_ANNEAL + t_p), 1.0, "absolute", {"schedule": linear_schedule(T_ANNEAL + t_p)}))
        out += [((s_p, t_p), 1.0, "absolute", {"schedule": pause_schedule(s_p, t_p)}) for s_p in s_grid]
    return out


def reverse_points(initial: dict, s_grid=REVERSE_S) -> list[tuple]:
    """Part (f)'s runs: each reverse anneal from ``initial`` (a :func:`local_minimum`; key s*)
    and the forward linear anneal of each reverse schedule's duration (key ("linear", duration))."""
    start = {"initial_state": initial["state"], "initial_energy": initial["energy"]}
    out, durations = [], set()
    for s_star in s_grid:
        rev = reverse_schedule(s_star)
        durations.add(rev[-1][0])
        out.append((s_star, 1.0, "absolute", {"schedule": rev, **start}))
    out += [(("linear", d), 1.0, "absolute", {"schedule": linear_schedule(d)}) for d in sorted(durations)]
    return out


def jf_points(jf_grid=G_JF, s_grid=G_S) -> list[tuple]:
    """Part (g)'s runs: at each relative |J_F|, the explicit linear anneal (key (|J_F|, "linear"))
    and a pause of G_TP µs at each s_p (key (|J_F|, s_p))."""
    out = []
    for x in jf_grid:
        out.append(((x, "linear"), x, "relative", {"schedule": linear_schedule(T_ANNEAL)}))
        out += [((x, s_p), x, "relative", {"schedule": pause_schedule(s_p, G_TP)}) for s_p in s_grid]
    return out


def outside(high: dict, low: dict) -> bool:
    """``high``'s bootstrap interval lies wholly above ``low``'s."""
    return high["ci"][0] > low["ci"][1]


def pause_effects(base: dict, paused: dict, *, s_cross: float) -> dict:
    """Part (e) on one instance: ``base`` the linear anneal of T, ``paused`` {(s_p, t_p): result}.

    ``window``: the points with s_cross < s_p < LATE, each with Δp and whether the paused interval
    lies above the unpaused one; ``early``/``late``: the largest |Δp| at s_p ≤ EARLY / ≥ LATE and
    whether any of those intervals is disjoint from the unpaused one; ``longer``: per s_p of the
    window, whether the longest pause gave a higher p than the shortest.
    """
    dp = {k: r["p"] - base["p"] for k, r in paused.items()}
    window = {k: (dp[k], outside(r, base)) for k, r in paused.items() if s_cross < k[0] < LATE}
    early = [k for k in paused if k[0] <= EARLY]
    late = [k for k in paused if k[0] >= LATE]

    def disjoint(k):
        r = paused[k]
        return r["ci"][0] > base["ci"][1] or r["ci"][1] < base["ci"][0]

    lengths = sorted({t for _, t in paused})
    longer = {
        s: paused[(s, lengths[-1])]["p"] > paused[(s, lengths[0])]["p"]
        for s in sorted({s for s, _ in window})
        if (s, lengths[0]) in paused and (s, lengths[-1]) in paused and len(lengths) > 1
    }
    return {
        "window": window,
        "window_raised": sum(ok for _, ok in window.values()),
        "early_max_abs_dp": max((abs(dp[k]) for k in early), default=math.nan),
        "early_disjoint": any(disjoint(k) for k in early),
        "late_max_abs_dp": max((abs(dp[k]) for k in late), default=math.nan),
        "late_disjoint": any(disjoint(k) for k in late),
        "longer": longer,
        "best": max(paused, key=lambda k: paused[k]["p"]),
    }


def best_pause_point(curve: dict) -> float:
    """Part (g): the s_p of the highest p in {s_p: result} (the earliest on a tie)."""
    return max(sorted(curve), key=lambda s: curve[s]["p"])


def _job(job):
    kind, key, prep, kw = job
    return kind, key, prep, kw, success(prep, **kw)


def quantiles(v) -> str:
    v = np.asarray(v, float)
    return f"median {np.median(v):.4g} [35% {np.percentile(v, 35):.4g}, 65% {np.percentile(v, 65):.4g}]"


def print_bins(rows: list[tuple[float, float]], indent: str = "    ") -> list[dict]:
    out = []
    for lo, hi in zip(C_BINS[:-1], C_BINS[1:]):
        ps = [p for c, p in rows if lo <= c < hi]
        if ps:
            print(
                f"{indent}C_max in [{lo}, {hi}): n={len(ps):>3} {quantiles(ps)} max {max(ps):.4g} "
                f"share p=0: {np.mean(np.asarray(ps) == 0):.2f}"
            )
            out.append({"lo": lo, "hi": hi, "n": len(ps), "median": float(np.median(ps)), "max": max(ps)})
    return out


def parse_settings(pairs: list[str]) -> dict:
    settings: dict = {}
    defaults = EmulatorSettings()
    for kv in pairs:
        k, v = kv.split("=", 1)
        if k not in EmulatorSettings.__dataclass_fields__:
            raise SystemExit(f"unknown emulator setting {k!r}")
        default = getattr(defaults, k)
        if isinstance(default, tuple):
            settings[k] = tuple(float(x) for x in v.split(","))
        elif isinstance(default, bool):
            settings[k] = v.lower() in ("1", "true", "yes")
        else:
            settings[k] = type(default)(v)
    return settings


#: Boixo et al.'s instance on one Chimera cell (qubits 0–3 one side, 4–7 the other): the core
#: ring 0–4–1–5–0 and each core qubit's outer qubit across the cell.
SIGNATURE_CORE = (0, 4, 1, 5)
SIGNATURE_OUTER = {0: 6, 4: 2, 1: 7, 5: 3}


def signature_instance():
    """Boixo et al.'s 8-qubit instance in dimod's convention E = Σ h s + Σ J s s.

    Theirs is H = −Σ J_ij σ_i σ_j − Σ h_i σ_i with every J = 1 (ferromagnetic: the core ring and
    each core–outer pair), h = +1 on the outer and h = −1 on the core qubits; in dimod's signs
    J = −1, h = −1 (outer), +1 (core). Its 17 ground states (E = −8): the core all −1 with any
    outer spins (16, "clustered"), and every spin +1 (the "isolated" one).
    """
    import dimod

    h = {q: 1.0 for q in SIGNATURE_CORE} | {q: -1.0 for q in SIGNATURE_OUTER.values()}
    ring = list(zip(SIGNATURE_CORE, SIGNATURE_CORE[1:] + SIGNATURE_CORE[:1]))
    J = {tuple(sorted(e)): -1.0 for e in ring} | {tuple(sorted((c, o))): -1.0 for c, o in SIGNATURE_OUTER.items()}
    return dimod.BinaryQuadraticModel(h, J, 0.0, dimod.SPIN)


def signature_ratio(ss) -> dict:
    """P(isolated), mean P(clustered) and their ratio from a sample set of :func:`signature_instance`."""
    rec, order = ss.record, list(ss.variables)
    total = float(rec.num_occurrences.sum())
    core = [order.index(q) for q in SIGNATURE_CORE]
    isolated = float(rec.num_occurrences[np.all(rec.sample == 1, axis=1)].sum()) / total
    clustered = float(rec.num_occurrences[np.all(rec.sample[:, core] == -1, axis=1)].sum()) / total / 16
    return {
        "p_isolated": isolated,
        "p_clustered_mean": clustered,
        "ratio": isolated / clustered if clustered else float("inf"),
    }


def signature(reads: int, seed: int, settings: dict) -> dict:
    """Part (h): the ratio under each of the emulator's dynamics and under dwave-samplers' SA."""
    import dwave_networkx as dnx
    from dwave.samplers import SimulatedAnnealingSampler

    from atmexp.solvers.emulator import QpuEmulatorSampler
    from atmexp.solvers.emulator.settings import DYNAMICS

    bqm = signature_instance()
    graph = dnx.chimera_graph(1)
    out = {}
    for dynamics in DYNAMICS:
        qpu = QpuEmulatorSampler(graph, seed=seed, **{**settings, "dynamics": dynamics})
        ss = qpu.sample(bqm, num_reads=reads, anneal_schedule=[[0.0, 0.0], [20.0, 1.0]])
        out[dynamics] = signature_ratio(ss)
    qpu = QpuEmulatorSampler(graph, seed=seed, **{**settings, "beta_schedule": "geometric"})
    out["thermal, geometric ramp"] = signature_ratio(qpu.sample(bqm, num_reads=reads))
    sa = SimulatedAnnealingSampler().sample(bqm, num_reads=reads, seed=seed)
    out["dwave-samplers SA"] = signature_ratio(sa)
    return out


#: (h): a ratio below this is the isolated state suppressed (hardware's is well below 1)
SUPPRESSED = 0.5


def signature_verdict(ratios: dict) -> str:
    """(h)'s verdict: which of the emulator's dynamics suppress the isolated state, beside SA."""
    from atmexp.solvers.emulator.settings import DYNAMICS

    yes = [d for d in DYNAMICS if ratios[d]["ratio"] < SUPPRESSED]
    no = [d for d in ratios if d not in yes and d != "dwave-samplers SA"]
    holds = "rotor" in yes
    return (
        f"(h) {'holds' if holds else 'does not hold'} under dynamics=rotor (the emulator's transverse-field "
        f"dynamics): ratio < {SUPPRESSED} under {', '.join(yes) or 'none'}; not under {', '.join(no) or 'none'}; "
        f"dwave-samplers SA {ratios['dwave-samplers SA']['ratio']:.2f}"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--day", type=Path, default=DEFAULT_DAY)
    ap.add_argument("--reads", type=int, default=10_000)
    ap.add_argument("--parts", default=ALL_PARTS)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument(
        "--max-flights",
        type=int,
        default=50,
        help="leave out larger components (the study's largest I_18 instance had 50 flights)",
    )
    ap.add_argument("--exact-timeout", type=float, default=300.0)
    ap.add_argument("--noise-scales", default="0,0.5,2")
    ap.add_argument("--seed", type=int, default=2024)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()

    settings = parse_settings(args.set)
    shown = {**EmulatorSettings().to_dict(), **settings}
    print(f"# emulator settings: {json.dumps(shown)}")
    print(
        f"# machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
        f"reads {args.reads}, seed {args.seed}"
    )

    t_all = time.perf_counter()
    report: dict = {"settings": shown, "reads": args.reads, "seed": args.seed}
    parts = set(args.parts)
    if "h" in parts:
        print("\n(h) Boixo et al.'s signature: P(isolated) / mean P(clustered), 20 µs on the 2000Q schedule")
        report["signature"] = signature(args.reads, args.seed, settings)
        for name, r in report["signature"].items():
            print(
                f"    {name:>24}: P(isolated) {r['p_isolated']:.4f}  mean P(clustered) "
                f"{r['p_clustered_mean']:.4f}  ratio {r['ratio']:.2f}"
            )
        report["signature_verdict"] = signature_verdict(report["signature"])
        print(f"    {report['signature_verdict']}")
        if not parts - {"h"}:
            print(f"\n# total {time.perf_counter() - t_all:.0f} s")
            if args.json:
                args.json.write_text(json.dumps(jsonable(report), indent=1, default=str))
            return 0
    source, insts = instances(args.day)
    big = [i for i in insts if i.num_flights > args.max_flights]
    insts = [i for i in insts if i.num_flights <= args.max_flights]
    if not parts - set("efgh"):
        # (e)-(g) use the instances with 5-10 flights only: prepare no others
        source += f", those with {EFG_FLIGHTS[0]}-{EFG_FLIGHTS[1]} flights (parts e-g)"
        insts = [i for i in insts if EFG_FLIGHTS[0] <= i.num_flights <= EFG_FLIGHTS[1]]
    print(
        f"# instances: {source}: {len(insts)}"
        + (
            f"; left out {len(big)} with more than {args.max_flights} flights "
            f"({', '.join(str(i.num_flights) for i in big)})"
            if big
            else ""
        )
    )
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.jobs) as pool:
        prepared = list(pool.map(prepare, [(i, args.exact_timeout) for i in insts]))
    preps = [p for p in prepared if p.chains and p.reference is not None]
    for p in prepared:
        if not (p.chains and p.reference is not None):
            why = "no embedding" if not p.chains else f"reference {p.reference_label}"
            print(f"# left out {p.instance.name} (N_f={p.instance.num_flights}, N_c={p.instance.num_conflicts}): {why}")
    labels = {lab: sum(p.reference_label == lab for p in preps) for lab in ("certified", "exact_qubo")}
    print(
        f"# prepared {len(preps)} embeddable instances with an exact optimum ({labels}) "
        f"in {time.perf_counter() - t0:.0f} s"
    )

    def job(kind, key, prep, x, mode, extra=None, **schedule):
        kw = dict(chain_strength=x, mode=mode, reads=args.reads, settings={**settings, **(extra or {})}, seed=args.seed)
        return kind, key, prep, kw | schedule

    jobs = []
    if parts & set("abc"):
        jobs += [job("abc", None, p, 1.0, "absolute") for p in preps]
    sweep_prep = None
    if "d" in parts and preps:
        sweep_prep = min(
            preps,
            key=lambda p: (
                abs(p.instance.num_flights - 5) + abs(p.instance.num_conflicts - 5),
                p.logical,
                p.instance.name,
            ),
        )
        # The study showed one instance and said the shape is instance independent: check that
        # on every small instance too.
        swept = [sweep_prep] + [p for p in preps if 5 <= p.instance.num_flights <= 10 and p is not sweep_prep]
        jobs += [job("d", x, p, x, "relative") for p in swept for x in SWEEP]
    if "o" in parts:
        jobs += [job("o", x, p, x, "relative") for p in preps for x in OPT_GRID]
    scales = [float(s) for s in args.noise_scales.split(",")] if "n" in parts else []
    for scale in scales:
        noisy = {k: scale * shown[k] for k in ("noise_h_sigma", "noise_j_sigma")}
        jobs += [job("n", scale, p, 1.0, "absolute", noisy) for p in preps if p.logical > 40]
    efg = sorted(
        (p for p in preps if EFG_FLIGHTS[0] <= p.instance.num_flights <= EFG_FLIGHTS[1]),
        key=lambda p: (p.logical, p.physical, p.instance.name),
    )
    if "e" in parts:
        jobs += [job("e", key, p, x, mode, **kw) for p in efg for key, x, mode, kw in pause_points()]
    starts: dict[str, dict | None] = {}
    if "f" in parts:
        for p in efg:
            starts[p.instance.name] = lm = local_minimum(p, seed=args.seed)
            if lm is not None:
                jobs += [job("f", key, p, x, mode, **kw) for key, x, mode, kw in reverse_points(lm)]
    if "g" in parts:
        jobs += [job("g", key, p, x, mode, **kw) for p in efg for key, x, mode, kw in jf_points()]
    # Big instances first, so that the pool ends with short jobs.
    jobs.sort(key=lambda j: -j[2].physical)
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(_job, jobs))

    report["source"] = source
    by_kind: dict[str, list] = {}
    for kind, key, p, kw, r in results:
        by_kind.setdefault(kind, []).append((key, p, kw, r))

    rows = sorted(
        ((p, r) for _, p, _, r in by_kind.get("abc", [])), key=lambda pr: (pr[0].logical, pr[0].instance.name)
    )
    if rows:
        print("\n## per instance (J_F = -1 absolute)")
        print(
            f"{'instance':>14} {'N_f':>4} {'N_c':>4} {'log':>4} {'phys':>5} {'chain':>5} {'ref':>10} {'C_max':>6} "
            f"{'p':>8} {'cbf':>6} {'s':>6}"
        )
        for p, r in rows:
            inst = p.instance
            print(
                f"{inst.name[-14:]:>14} {inst.num_flights:>4} {inst.num_conflicts:>4} {p.logical:>4} {p.physical:>5}"
                f" {p.max_chain:>5} {p.reference_label:>10} {r['c_max']:>6.1f} {r['p']:>8.4f} "
                f"{r['chain_break_fraction']:>6.3f} {r['wall_s']:>6.1f}"
            )
        report["instances"] = [
            {
                "name": p.instance.name,
                "N_f": p.instance.num_flights,
                "N_c": p.instance.num_conflicts,
                "logical": p.logical,
                "physical": p.physical,
                "max_chain": p.max_chain,
                "reference": p.reference_label,
                **r,
            }
            for p, r in rows
        ]
        small = [r["p"] for p, r in rows if p.logical <= 40]
        print(
            f"\n(a) instances with <= 40 logical qubits: {len(small)}; min p = {min(small, default=math.nan):.4g}; "
            f"all p > 0: {all(x > 0 for x in small)}"
        )
        print("(b) p by N_f (J_F = -1):")
        by_nf: dict[int, list[float]] = {}
        for p, r in rows:
            by_nf.setdefault(p.instance.num_flights, []).append(r["p"])
        for nf in sorted(by_nf):
            print(f"    N_f={nf:>3}: n={len(by_nf[nf]):>3} {quantiles(by_nf[nf])}")
        report["by_nf"] = {nf: float(np.median(v)) for nf, v in by_nf.items()}
        nf_sorted = sorted(by_nf)
        med = [float(np.median(by_nf[nf])) for nf in nf_sorted]
        rho = (
            float(np.corrcoef(np.argsort(np.argsort(nf_sorted)), np.argsort(np.argsort(med)))[0, 1])
            if len(med) > 2
            else math.nan
        )
        print(f"    Spearman correlation of median p with N_f: {rho:.2f}")
        print("(c) p by C_max (J_F = -1):")
        report["by_c_max"] = print_bins([(r["c_max"], r["p"]) for _, r in rows])

    if "d" in by_kind:
        curves: dict[str, list] = {}
        for x, p, _, r in by_kind["d"]:
            curves.setdefault(p.instance.name, []).append((x, p, r))
        report["jf_sweep"] = []
        interior_count = 0
        for name, pts in sorted(curves.items(), key=lambda kv: kv[0] != sweep_prep.instance.name):
            p = pts[0][1]
            d = sorted(pts, key=lambda e: -e[0])
            ps = [r["p"] for *_, r in d]
            k = int(np.argmax(ps))
            interior = 0 < k < len(ps) - 1 and ps[k] > ps[0] and ps[k] > ps[-1]
            interior_count += interior
            head = (
                f"{p.instance.name} (N_f={p.instance.num_flights}, N_c={p.instance.num_conflicts}, "
                f"{p.logical} logical, {p.physical} physical qubits, max chain {p.max_chain})"
            )
            if p is sweep_prep:
                print(f"\n(d) J_F sweep on {head}, the instance nearest the study's N_f = 5, N_c = 5")
                print(f"{'J_F/max|c|':>11} {'J_F':>7} {'C_max':>6} {'cbf':>6} {'p':>8}")
                for x, _, r in d:
                    print(
                        f"{-x:>11.3f} {-r['chain_strength']:>7.3f} {r['c_max']:>6.1f} "
                        f"{r['chain_break_fraction']:>6.3f} {r['p']:>8.4f}"
                    )
                print(
                    "    every instance with 5-10 flights (p at J_F/max|c| = "
                    + ", ".join(f"-{x}" for x, *_ in d)
                    + "):"
                )
            print(
                f"    {head}: optimum at -{d[k][0]} (p = {ps[k]:.4f}; ends {ps[0]:.4f}, {ps[-1]:.4f}); "
                f"interior: {interior}; " + " ".join(f"{v:.4f}" for v in ps)
            )
            report["jf_sweep"].append(
                {"instance": name, "interior": interior, "points": [{"relative": x, **r} for x, _, r in d]}
            )
        print(f"    interior optimum on {interior_count} of {len(curves)} instances")

    if "o" in by_kind:
        best: dict[str, tuple[float, dict]] = {}
        for x, p, _, r in by_kind["o"]:
            if p.instance.name not in best or r["p"] > best[p.instance.name][1]["p"]:
                best[p.instance.name] = (x, r)
        print(
            "\n(o) best p over J_F in {-1, -0.5, -0.25} x max|c| (the study's Fig. 16 protocol), by C_max at that J_F:"
        )
        report["optimal_jf_by_c_max"] = print_bins([(r["c_max"], r["p"]) for _, r in best.values()])
        counts = {x: sum(1 for bx, _ in best.values() if bx == x) for x in OPT_GRID}
        print(f"    J_F_opt counts: {counts}")

    if "n" in by_kind:
        print("\n(n) precision: p by C_max (J_F = -1) for the instances with > 40 logical qubits, σ scaled:")
        base = [(r["c_max"], r["p"]) for p, r in rows if p.logical > 40] if rows else []
        report["noise_scales"] = {}
        for scale in [1.0] + scales:
            pts = base if scale == 1.0 else [(r["c_max"], r["p"]) for key, p, _, r in by_kind["n"] if key == scale]
            if not pts:
                continue
            print(f"  σ x {scale:g} (σ = {scale * shown['noise_h_sigma']:.4g}):")
            report["noise_scales"][scale] = print_bins(pts, indent="    ")
    if "e" in by_kind:
        report["pause"] = print_pause(by_kind["e"], settings)
    if "f" in by_kind or "f" in parts:
        report["reverse"] = print_reverse(by_kind.get("f", []), starts)
    if "g" in by_kind:
        report["pause_by_jf"] = print_pause_by_jf(by_kind["g"])
    print(f"\n# total {time.perf_counter() - t_all:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(jsonable(report), indent=1, default=str))
    return 0


def jsonable(x):
    """``x`` with every dict key a string (the (s_p, t_p) keys of parts e-g) and tuples as lists."""
    if isinstance(x, dict):
        return {
            k if isinstance(k, str) else "/".join(map(str, k)) if isinstance(k, tuple) else str(k): jsonable(v)
            for k, v in x.items()
        }
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    return x


def _head(p: Prepared) -> str:
    return (
        f"{p.instance.name} (N_f={p.instance.num_flights}, N_c={p.instance.num_conflicts}, "
        f"{p.logical} logical, {p.physical} physical, max chain {p.max_chain})"
    )


def _by_instance(results) -> dict[str, tuple[Prepared, dict]]:
    out: dict[str, tuple[Prepared, dict]] = {}
    for key, p, _, r in results:
        out.setdefault(p.instance.name, (p, {}))[1][key] = r
    return dict(sorted(out.items(), key=lambda kv: (kv[1][0].logical, kv[1][0].physical, kv[0])))


def _ci(r: dict) -> str:
    return f"{r['p']:.4f} [{r['ci'][0]:.4f}, {r['ci'][1]:.4f}]"


def print_pause(results, settings: dict) -> dict:
    """Part (e)'s table and verdict."""
    s_cross = crossing(settings)
    print(
        f"\n(e) pauses of t_p in {PAUSE_T} us at s_p during a {T_ANNEAL:g} us ramp (schedule=pause), J_F = -1 "
        f"absolute, against the unpaused anneal of the same ramp given explicitly as anneal_schedule "
        f"[(0,0),({T_ANNEAL:g},1)], so that both follow the device's A(s), B(s); A = B at s = {s_cross:.3f}. "
        f"p [95% bootstrap interval]; '*' = paused interval above the unpaused one; 'lin' = a linear "
        f"anneal as long as the paused one (T + t_p)."
    )
    out = {}
    effects = []
    for name, (p, res) in _by_instance(results).items():
        base = res[("linear", T_ANNEAL)]
        paused = {k: r for k, r in res.items() if k[0] != "linear"}
        eff = pause_effects(base, paused, s_cross=s_cross)
        eff["raised_below"] = [k for k, r in paused.items() if k[0] <= s_cross and outside(r, base)]
        eff["beats_same_duration"] = outside(paused[eff["best"]], res[("linear", T_ANNEAL + eff["best"][1])])
        effects.append(eff)
        print(f"  {_head(p)}: unpaused {_ci(base)} ({base['sweeps']} sweeps)")
        for t_p in PAUSE_T:
            lin = res[("linear", T_ANNEAL + t_p)]
            cells = " ".join(
                f"{s_p:g}:{paused[(s_p, t_p)]['p']:.4f}{'*' if outside(paused[(s_p, t_p)], base) else ''}"
                for s_p in PAUSE_S
            )
            print(f"    t_p={t_p:g}: {cells} | lin {T_ANNEAL + t_p:g} us: {_ci(lin)}")
        bs = eff["best"]
        print(
            f"    best s_p={bs[0]:g}, t_p={bs[1]:g}: {_ci(paused[bs])} ({paused[bs]['sweeps']} sweeps); "
            f"window points raised outside the intervals: {eff['window_raised']} of {len(eff['window'])}; "
            f"early |dp| <= {eff['early_max_abs_dp']:.4f}, late |dp| <= {eff['late_max_abs_dp']:.4f}; "
            f"longer pause higher in the window at {sum(eff['longer'].values())} of {len(eff['longer'])} s_p"
        )
        out[name] = {"unpaused": base, "points": {f"{k[0]}/{k[1]}": r for k, r in res.items()}, "effects": eff}
    n = len(effects)
    raised = sum(e["window_raised"] > 0 for e in effects)
    all_raised = sum(e["window_raised"] == len(e["window"]) for e in effects)
    longer = sum(sum(e["longer"].values()) for e in effects), sum(len(e["longer"]) for e in effects)
    early = max((e["early_max_abs_dp"] for e in effects), default=math.nan)
    late = max((e["late_max_abs_dp"] for e in effects), default=math.nan)
    early_dis = sum(e["early_disjoint"] for e in effects)
    late_dis = sum(e["late_disjoint"] for e in effects)
    best_s = [e["best"][0] for e in effects]
    raising = sorted({k[0] for e in effects for k, (_, ok) in e["window"].items() if ok})
    below = sorted({k[0] for e in effects for k in e.get("raised_below", [])})
    beats_same = sum(e["beats_same_duration"] for e in effects)
    print(
        f"(e) a pause in ({s_cross:.3f}, {LATE:g}) raises p outside the intervals on {raised} of {n} instances "
        f"(at every window point on {all_raised}); early (s_p <= {EARLY:g}) max |dp| {early:.4f} "
        f"(interval disjoint from the unpaused one on {early_dis}), late (s_p >= {LATE:g}) max |dp| {late:.4f} "
        f"(disjoint on {late_dis}); longer pause higher at {longer[0]} of {longer[1]} window points; "
        f"best s_p: {quantiles(best_s) if best_s else 'none'}; s_p of the window that raised p on some "
        f"instance: {', '.join(f'{x:g}' for x in raising) or 'none'}; at or below the crossing: "
        f"{', '.join(f'{x:g}' for x in below) or 'none'}; the best pause's interval above that of the "
        f"linear anneal of the same total duration on {beats_same} of {n}"
    )
    return out


def print_reverse(results, starts: dict) -> dict:
    """Part (f)'s table and verdict."""
    print(
        f"\n(f) reverse anneals (schedule=reverse: s = 1 down to s* at 1/{T_ANNEAL:g} us, {REVERSE_HOLD:g} us "
        f"at s*, back; reinitialize_state=True), J_F = -1 absolute, from the lowest-energy non-optimal "
        f"local minimum of {DESCENT_STARTS} steepest-descent runs (seeded random starts) on the logical "
        f"model, every qubit of a chain set to its variable's value (FixedEmbeddingComposite), against a "
        f"forward linear anneal (explicit anneal_schedule) of the same total duration. "
        f"p [95% interval]; 'init' = share of reads at the initial state's energy; '*' = reverse interval "
        f"above the forward one."
    )
    out = {}
    wins = []
    for name, lm in starts.items():
        if lm is None:
            print(f"  {name}: every steepest-descent start ended optimal; left out")
    for name, (p, res) in _by_instance(results).items():
        lm = starts[name]
        print(
            f"  {_head(p)}: initial energy {lm['energy']:.4f} (gap {lm['gap']:.4f} above the optimum; "
            f"{lm['optimal_starts']} of {lm['starts']} starts ended optimal)"
        )
        rows = []
        for s_star in REVERSE_S:
            r = res[s_star]
            fwd = res[("linear", r["duration_us"])]
            win = outside(r, fwd)
            rows.append((s_star, r, fwd, win))
            print(
                f"    s*={s_star:<5g} {r['duration_us']:>5g} us {r['sweeps']:>4} sweeps: reverse {_ci(r)} "
                f"init {r['share_initial']:.4f} | forward {_ci(fwd)} ({fwd['sweeps']} sweeps){' *' if win else ''}"
            )
        window = [s for s, *_, w in rows if w]
        wins.append(window)
        best = max(rows, key=lambda row: row[1]["p"] - row[2]["p"])
        print(
            f"    s* with reverse above forward: {', '.join(f'{s:g}' for s in window) or 'none'}; "
            f"largest dp at s*={best[0]:g}: {best[1]['p'] - best[2]['p']:+.4f}"
        )
        out[name] = {
            "initial": {k: v for k, v in lm.items() if k != "state"},
            "points": [{"s_star": s, "reverse": r, "forward": f, "above": w} for s, r, f, w in rows],
        }
    n = len(wins)
    some = sum(bool(w) for w in wins)
    counts = {s: sum(s in w for w in wins) for s in REVERSE_S}
    print(
        f"(f) a window of s* where reverse annealing from a non-optimal local minimum beats the forward "
        f"anneal of the same duration (outside the intervals) on {some} of {n} instances; instances per s*: "
        + ", ".join(f"{s:g}: {c}" for s, c in counts.items())
    )
    return out


def print_pause_by_jf(results, jf_grid=G_JF, s_grid=G_S) -> dict:
    """Part (g)'s table and verdict (a report: the literature's shift is the reference)."""
    from scipy.stats import spearmanr

    print(
        f"\n(g) the best pause point s_p (t_p = {G_TP:g} us, {T_ANNEAL:g} us ramp) by |J_F| relative to max|c|, "
        f"s_p in {s_grid}; p [95% interval] at the best s_p, the s_p whose intervals overlap the best one's, and "
        f"the unpaused (explicit linear) p. Reference: Gonzalez Izquierdo et al. (arXiv 2006.08526) find the "
        f"best pause earlier with stronger chains."
    )
    out = {}
    rhos = []
    for name, (p, res) in _by_instance(results).items():
        best = {}
        print(f"  {_head(p)}:")
        for x in jf_grid:
            curve = {s: res[(x, s)] for s in s_grid}
            b = best[x] = best_pause_point(curve)
            ties = [s for s in s_grid if curve[s]["ci"][1] >= curve[b]["ci"][0]]
            print(
                f"    |J_F|={x:<5g} (J_F={-curve[b]['chain_strength']:.3f}) best s_p={b:g}: {_ci(curve[b])}; "
                f"overlapping {min(ties):g}-{max(ties):g}; unpaused {_ci(res[(x, 'linear')])}; "
                + " ".join(f"{s:g}:{curve[s]['p']:.4f}" for s in s_grid)
            )
        xs = sorted(jf_grid)
        rho = float(spearmanr(xs, [best[x] for x in xs]).statistic) if len(set(best.values())) > 1 else 0.0
        rhos.append(rho)
        print(
            f"    best s_p from the weakest to the strongest |J_F|: {' -> '.join(f'{best[x]:g}' for x in xs)} "
            f"(Spearman with |J_F| {rho:+.2f})"
        )
        out[name] = {"best_s_p": best, "spearman": rho}
    later, earlier = sum(r > 0 for r in rhos), sum(r < 0 for r in rhos)
    medians = {x: float(np.median([o["best_s_p"][x] for o in out.values()])) for x in jf_grid} if out else {}
    print(
        f"(g) the best pause point moves later with stronger chains (Spearman > 0) on {later}, earlier on "
        f"{earlier}, neither on {len(rhos) - later - earlier} of {len(rhos)} instances; median best s_p by |J_F|: "
        + ", ".join(f"{x:g}: {m:g}" for x, m in sorted(medians.items()))
        + " (the literature: earlier with stronger chains)"
    )
    return out


if __name__ == "__main__":
    raise SystemExit(main())
