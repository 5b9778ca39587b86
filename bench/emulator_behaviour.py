"""Behaviour of ``solver=qpu_emulator`` on I_18 instances, in the parts listed below.

Usage::

    python bench/emulator_behaviour.py [--day PATH] [--reads 10000] [--parts abcdon] [--jobs 2]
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
  classical thermal annealing does not. Needs no day (``--parts h`` runs it alone).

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
from atmexp.metrics.success import is_optimal  # noqa: E402
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo, c_max  # noqa: E402
from atmexp.solvers.emulator import EmulatorSettings, QpuEmulatorSampler  # noqa: E402

DEFAULT_DAY = ROOT / "data" / "synthetic_nat_day.trajdata.gz"
TARGET = "chimera_c16"
GRID = DelayGrid(delay_step=6, max_delay=18)
WEIGHTS = PenaltyWeights()
SWEEP = (1.25, 1.0, 0.875, 0.75, 0.625, 0.5, 0.375, 0.25, 0.125)
OPT_GRID = (1.0, 0.5, 0.25)
C_BINS = (0, 6, 10, 14, 20, 30, 45, math.inf)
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


def success(prep: Prepared, *, chain_strength: float, mode: str, reads: int, settings: dict, seed: int) -> dict:
    """p and companions for one instance and chain strength (absolute, or relative to max|c|)."""
    q = build_qubo(prep.instance, grid=GRID, weights=WEIGHTS)
    target = target_graph(TARGET)
    cs = resolve_chain_strength(q.bqm, prep.chains, target, mode=mode, value=chain_strength)
    spin = q.bqm.spin
    qpu = QpuEmulatorSampler.for_target(TARGET, **settings)
    t0 = time.perf_counter()
    ss = FixedEmbeddingComposite(qpu, embedding=prep.chains).sample(
        spin,
        num_reads=reads,
        annealing_time=20.0,
        chain_strength=cs,
        seed=seed,
        chain_break_method=chain_break_method("minimize_energy", spin, prep.chains),
        chain_break_fraction=True,
    )
    wall = time.perf_counter() - t0
    occ = ss.record.num_occurrences
    hits = is_optimal(ss.record.energy, prep.reference)
    return {
        "p": float(occ[hits].sum()) / reads,
        "c_max": c_max(embedded_ising(q.bqm, prep.chains, target, chain_strength=cs)),
        "chain_strength": cs,
        "chain_break_fraction": float(np.average(ss.record.chain_break_fraction, weights=occ)),
        "wall_s": wall,
    }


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
    qpu = QpuEmulatorSampler(graph, seed=seed, **settings)
    out["thermal, geometric ramp"] = signature_ratio(qpu.sample(bqm, num_reads=reads))
    sa = SimulatedAnnealingSampler().sample(bqm, num_reads=reads, seed=seed)
    out["dwave-samplers SA"] = signature_ratio(sa)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--day", type=Path, default=DEFAULT_DAY)
    ap.add_argument("--reads", type=int, default=10_000)
    ap.add_argument("--parts", default="abcd")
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
        if not parts - {"h"}:
            print(f"\n# total {time.perf_counter() - t_all:.0f} s")
            if args.json:
                args.json.write_text(json.dumps(report, indent=1, default=str))
            return 0
    source, insts = instances(args.day)
    big = [i for i in insts if i.num_flights > args.max_flights]
    insts = [i for i in insts if i.num_flights <= args.max_flights]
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

    def job(kind, key, prep, x, mode, extra=None):
        kw = dict(chain_strength=x, mode=mode, reads=args.reads, settings={**settings, **(extra or {})}, seed=args.seed)
        return kind, key, prep, kw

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
    print(f"\n# total {time.perf_counter() - t_all:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
