"""Benchmark: the QPU emulator against dwave-samplers' simulated annealing.

Usage::

    python bench/bench_emulator.py [--day PATH] [--target NAME ...] [--reads 10000]
                                   [--rate-reads 2000] [--repeat 3] [--no-reference] [--json]

The instance is the shipped day's component at d_max = 18 whose one-hot QUBO (Δd = 6, d_max = 18)
is closest to 200 logical qubits (the study's Table II instance is 50 flights, 104 conflicts, 200
logical qubits); without the day, a seeded random instance of 50 flights and 104 conflicts. It is
embedded (best of ``--tries`` minorminer tries, default 1) on the first ``--target`` it fits
(default: chimera_c16, else pegasus_p16) and coupled with J_F = −1.

1. **Spin updates per second**, same embedded model, same run, interleaved, best of ``--repeat``:

   - the emulator at its defaults (compiled kernel on every usable core; single-spin + cluster
     moves, δh per read and δJ per programming of 100 reads; one sweep is (qubits + clusters)
     updates), on one thread, with ``noise_refresh="read"``, with ``cluster_moves=False`` (qubits
     per sweep), the numpy reference kernel (``kernel="numpy"``) and the rotor dynamics
     (``dynamics="rotor"``, with its own sweeps: evenly in time, 400 at 20 µs);
   - dwave-samplers ``SimulatedAnnealingSampler`` (the named baseline: single-spin Metropolis in
     C++, one thread) with the same number of sweeps, qubits per sweep.

   ``ratio_to_sa`` is the default emulator's rate over SA's (goal ≥ 10). ``--rate-reads`` defaults
   to 2,000 reads, 20 programmings of 100: each thread then gets the same number of whole
   batches, so the rate is the sustained one (at 1,024 reads, 11 batches on 2 threads, one thread
   idles for a batch and the rate reads some 15 % lower).
2. **Wall time of ``--reads`` emulator reads** at the default 20 µs anneal, the emulator call alone
   (``wall_s``, the best of ``--repeat`` calls as for the rates, with every call's time in
   ``wall_s_calls``; goal ≤ ``qpu_access_time_s``, the emulated QPU's own time for those reads) and
   under ``FixedEmbeddingComposite`` with minimize-energy unembedding.
3. **Same physics** (unless ``--no-reference``): p of the ``--reads`` reads against the exact
   optimum, for the compiled kernel and the numpy reference kernel, with 95 % bootstrap intervals.

Prints the machine (CPU model, cores, Python, numpy, numba, dimod, dwave-samplers); ``--json``
prints one JSON object instead of the text.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dimod  # noqa: E402
import dwave.samplers  # noqa: E402
import scipy  # noqa: E402
from dwave.samplers import SimulatedAnnealingSampler  # noqa: E402
from dwave.system import FixedEmbeddingComposite  # noqa: E402

from atmexp.embedding import find_embedding, target_graph  # noqa: E402
from atmexp.embedding.chain_breaks import chain_break_method  # noqa: E402
from atmexp.embedding.chains import embedded_ising  # noqa: E402
from atmexp.embedding.minor import source_graph  # noqa: E402
from atmexp.exact import solve_delays  # noqa: E402
from atmexp.exact.reference import resolve_reference  # noqa: E402
from atmexp.instances.generator import random_instance  # noqa: E402
from atmexp.metrics.bootstrap import bootstrap_intervals  # noqa: E402
from atmexp.metrics.success import is_optimal  # noqa: E402
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo  # noqa: E402
from atmexp.solvers.base import usable_cores  # noqa: E402
from atmexp.solvers.emulator import QpuEmulatorSampler  # noqa: E402

DEFAULT_DAY = ROOT / "data" / "synthetic_nat_day.trajdata.gz"
GRID = DelayGrid(delay_step=6, max_delay=18)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def pick_instance(day: Path, say=print):
    if day.exists():
        import hashlib

        from atmexp.conflicts.cluster import cluster_conflicts
        from atmexp.conflicts.detect import detect_raw_conflicts
        from atmexp.data.trajdata import read_trajdata
        from atmexp.instances.graph import components

        say(f"day {day}: sha256 {hashlib.sha256(day.read_bytes()).hexdigest()}")
        traj, _ = read_trajdata(day)
        comps = components(
            cluster_conflicts(detect_raw_conflicts(traj, max_delay=GRID.max_delay)),
            num_flights=traj.num_flights,
            name_prefix="day_",
        )
        comp = min(comps, key=lambda c: (abs(c.num_flights * (GRID.num_steps + 1) - 200), c.index))
        return comp.instance, f"{day.name} component {comp.index} at d_max={GRID.max_delay}"
    inst = random_instance(num_flights=50, num_conflicts=104, seed=50)
    return inst, "random_instance(50, 104, seed=50) (no shipped day)"


def machine() -> dict:
    import numba

    return {
        "cpu": cpu_model(),
        "logical_cores": os.cpu_count(),
        "usable_cores": usable_cores(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "dimod": dimod.__version__,
        "dwave_samplers": dwave.samplers.__version__,
    }


def p_of(ss, reference_energy: float, reads: int, seed: int = 0) -> dict:
    hits = is_optimal(ss.record.energy, reference_energy)
    k = int(ss.record.num_occurrences[hits].sum())
    lo, hi = bootstrap_intervals(
        successes=k, num_reads=reads, level=0.95, resamples=2000, seed=seed, time_per_read_us=20.0
    )["success_probability"]
    return {"p": k / reads, "ci_low": lo, "ci_high": hi}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--day", type=Path, default=DEFAULT_DAY)
    ap.add_argument(
        "--target",
        action="append",
        default=None,
        help="hardware target(s) tried in order until one embeds (default: chimera_c16, pegasus_p16)",
    )
    ap.add_argument("--reads", type=int, default=10_000)
    ap.add_argument("--rate-reads", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tries", type=int, default=1, help="minorminer tries (the study kept the best of 5)")
    ap.add_argument("--no-reference", action="store_true", help="skip part 3 (the numpy kernel's 10^4 reads)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    say = (lambda *a, **k: None) if args.json else print

    facts = machine()
    say("machine: " + "; ".join(f"{k} {v}" for k, v in facts.items()))
    inst, source = pick_instance(args.day, say=say)
    q = build_qubo(inst, grid=GRID, weights=PenaltyWeights())
    for name in args.target or ["chimera_c16", "pegasus_p16"]:
        target = target_graph(name)
        t0 = time.perf_counter()
        emb = find_embedding(
            source_graph(q.bqm.quadratic, q.bqm.variables),
            target,
            target_name=name,
            tries=args.tries,
            timeout_s=120,
            seed=1,
        )
        if emb.ok:
            break
        say(f"no embedding of {source} on {name} in {time.perf_counter() - t0:.0f} s")
    else:
        return 1
    model = embedded_ising(q.bqm, emb.chains, target, chain_strength=1.0)
    say(
        f"instance: {source}: N_f={inst.num_flights}, N_c={inst.num_conflicts}, {q.num_logical_qubits} logical, "
        f"{emb.physical_qubits} physical qubits on {name} (max chain {emb.max_chain_length}), "
        f"{model.num_interactions} couplers; embedding {time.perf_counter() - t0:.1f} s"
    )

    variants = {
        "emulator, defaults (compiled, all usable cores)": {},
        "emulator, defaults on one thread": {"num_threads": 1},
        "emulator, noise_refresh=read": {"noise_refresh": "read"},
        "emulator, single-spin moves only": {"cluster_moves": False},
        "emulator, numpy reference kernel": {"kernel": "numpy"},
        "emulator, dynamics=rotor (its own sweeps)": {"dynamics": "rotor"},
    }
    samplers = {label: QpuEmulatorSampler.for_target(name, seed=1, **kw) for label, kw in variants.items()}
    default = next(iter(variants))
    emulator = samplers[default]
    emulator.sample(model, num_reads=8, annealing_time=20.0, seed=0)  # compiles (or loads) the kernel
    sa_label = "dwave-samplers SimulatedAnnealingSampler"
    sa = SimulatedAnnealingSampler()
    sweeps = emulator.num_sweeps(20.0)
    R = args.rate_reads
    best = {label: np.inf for label in [*samplers, sa_label]}
    per_read, info = {}, {}
    for rep in range(args.repeat):
        for label, sampler in samplers.items():
            t0 = time.perf_counter()
            ss = sampler.sample(model, num_reads=R, annealing_time=20.0, seed=rep)
            best[label] = min(best[label], time.perf_counter() - t0)
            per_read[label] = ss.info["emulator"]["spin_updates_per_read"]
            info.setdefault(label, ss.info["emulator"])
        t0 = time.perf_counter()
        sa.sample(model, num_reads=R, num_sweeps=sweeps, seed=rep)
        best[sa_label] = min(best[sa_label], time.perf_counter() - t0)
    per_read[sa_label] = sweeps * model.num_variables
    rate = {k: R * per_read[k] / best[k] for k in best}
    first = info[default]
    say(
        f"\n1. spin updates per second ({R} reads, {sweeps} sweeps: the 20 µs anneal at "
        f"{emulator.settings.sweeps_per_us}/µs, best of {args.repeat}; {first['num_clusters']} clusters "
        f"holding {first['clustered_qubits']} qubits, {first['sweep_order']} sweeps, {first['threads']} threads). "
        f"An update is one "
        f"Metropolis proposal: a qubit, or a whole cluster."
    )
    for label in best:
        say(
            f"   {label:<48} {rate[label] / 1e6:7.1f} M/s  ({per_read[label]} updates/read, {best[label]:.2f} s)"
            + ("" if label == sa_label else f"  ratio to SA {rate[label] / rate[sa_label]:.2f}")
        )

    calls = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        ss = emulator.sample(model, num_reads=args.reads, annealing_time=20.0, seed=7)
        calls.append(time.perf_counter() - t0)
    wall = min(calls)
    access = ss.info["timing"]["qpu_access_time"] / 1e6
    say(
        f"\n2. {args.reads} emulator reads, 20 µs anneal ({sweeps} sweeps): {wall:.2f} s wall "
        f"({wall / args.reads * 1e3:.3f} ms/read; best of {args.repeat}: "
        f"{', '.join(f'{c:.2f}' for c in calls)} s); emulated qpu_access_time {access:.3f} s "
        f"(wall / access = {wall / access:.2f})"
    )
    spin = q.bqm.spin
    t0 = time.perf_counter()
    FixedEmbeddingComposite(emulator, embedding=emb.chains).sample(
        spin,
        num_reads=args.reads,
        annealing_time=20.0,
        chain_strength=1.0,
        seed=7,
        chain_break_method=chain_break_method("minimize_energy", spin, emb.chains),
    )
    composite = time.perf_counter() - t0
    say(f"   under FixedEmbeddingComposite with minimize-energy unembedding: {composite:.2f} s wall")

    out = {
        "instance": source,
        "num_flights": inst.num_flights,
        "num_conflicts": inst.num_conflicts,
        "logical_qubits": q.num_logical_qubits,
        "physical_qubits": emb.physical_qubits,
        "target": name,
        "sweeps": sweeps,
        "threads": first["threads"],
        "updates_per_s_emulator": rate[default],
        "updates_per_s_sa": rate[sa_label],
        "ratio_to_sa": rate[default] / rate[sa_label],
        "updates_per_s": {label: rate[label] for label in best},
        "reads": args.reads,
        "wall_s": wall,
        "wall_s_calls": calls,
        "qpu_access_time_s": access,
        "composite_wall_s": composite,
        "machine": facts,
    }
    if not args.no_reference:
        # the exact optimum of the QUBO: the certified delay optimum, else the RC2 QUBO minimum
        ref = resolve_reference(
            q, solve_delays(inst, grid=GRID, timeout_s=300), max_qubo_variables=10_000, timeout_s=300
        )
        if ref.label in ("certified", "exact_qubo"):
            out["reference_energy"], out["reference"] = ref.energy, ref.label
            for label, kernel in (("numba", "numba"), ("numpy", "numpy")):
                sampler = QpuEmulatorSampler.for_target(name, seed=1, kernel=kernel)
                t0 = time.perf_counter()
                got = FixedEmbeddingComposite(sampler, embedding=emb.chains).sample(
                    spin,
                    num_reads=args.reads,
                    annealing_time=20.0,
                    chain_strength=1.0,
                    seed=11,
                    chain_break_method=chain_break_method("minimize_energy", spin, emb.chains),
                )
                out[f"p_{label}"] = {**p_of(got, ref.energy, args.reads), "wall_s": time.perf_counter() - t0}
            say(f"\n3. p against the exact optimum ({args.reads} reads, minimize-energy chain breaks, 95 % bootstrap):")
            for label in ("numba", "numpy"):
                r = out[f"p_{label}"]
                say(
                    f"   {label:<6} kernel: p = {r['p']:.4f} [{r['ci_low']:.4f}, {r['ci_high']:.4f}] ({r['wall_s']:.1f} s)"
                )
            a, b = out["p_numba"], out["p_numpy"]
            out["p_intervals_overlap"] = a["ci_low"] <= b["ci_high"] and b["ci_low"] <= a["ci_high"]
            say(f"   intervals overlap: {out['p_intervals_overlap']}")
        else:
            say(f"\n3. skipped: no exact optimum of the QUBO ({ref.label})")
    say(f"\nratio_to_sa {out['ratio_to_sa']:.2f} (goal >= 10); wall_s {wall:.2f} vs qpu_access_time_s {access:.2f}")
    if args.json:
        print(json.dumps(out, indent=2, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
