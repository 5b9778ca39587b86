"""Benchmark: the classical baselines on the logical one-hot QUBO at the same wall time per read.

Usage::

    python bench/bench_solvers.py [--day PATH] [--reads 200] [--budget-ms MS] [--seed 1] [--repeat 3]
                                  [--json]

The instance is that of ``bench/bench_emulator.py``: the shipped day's component at d_max = 18
whose one-hot QUBO (Δd = 6, d_max = 18, λ = 1) is closest to 200 logical qubits; without the day,
``random_instance(50, 104, seed=50)``. The reference is the exact optimum of the QUBO
(:func:`atmexp.exact.reference.resolve_reference`: the RC2 delay optimum, certified, else the RC2
QUBO minimum).

Solvers, each on one thread, each read from a fresh random state:

- ``pt_icm``: :class:`atmexp.solvers.pt_icm.PtIcmSampler` at its defaults (``num_sweeps`` tuned
  when ``--budget-ms`` is given);
- ``sa``: dwave-samplers ``SimulatedAnnealingSampler`` (its default β schedule), ``num_sweeps``
  tuned;
- ``tabu``: dwave-samplers ``TabuSampler``, ``timeout`` (ms per read) tuned.

The budget is pt_icm's measured wall time per read at its defaults, or ``--budget-ms``. Each knob
is tuned by a few probe runs (``--probe-reads`` reads, rescaled in proportion to the measured time)
until its wall time per read is within 5 % of the budget; then ``--reads`` reads are timed. Every
timing is the fastest of ``--repeat`` identical calls (same seed), whose samples are the ones scored.
Reported per solver: the knob, wall time per read (whole call / reads), best energy, the share of
reads at the exact optimum (relative tolerance 1e-9) and TTS99 on wall clock,
t_read · max(1, ln 0.01 / ln(1 − p)) (infinite for p = 0). The machine (CPU model, cores, versions)
and pt_icm's first-call JIT time in this process (compile, or load from numba's cache) come first.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

sys.path.insert(0, str(ROOT / "bench"))

import dimod  # noqa: E402
import dwave.samplers  # noqa: E402
import scipy  # noqa: E402
from bench_emulator import cpu_model  # noqa: E402  (the same instance)
from bench_emulator import pick_instance as _pick  # noqa: E402
from dwave.samplers import SimulatedAnnealingSampler, TabuSampler  # noqa: E402

from atmexp._numba import numba  # noqa: E402
from atmexp.exact import solve_delays  # noqa: E402
from atmexp.exact.reference import resolve_reference  # noqa: E402
from atmexp.qubo import DelayGrid, PenaltyWeights, build_qubo  # noqa: E402
from atmexp.solvers.pt_icm import DEFAULTS, PtIcmSampler, compile_kernels  # noqa: E402

DEFAULT_DAY = ROOT / "data" / "synthetic_nat_day.trajdata.gz"
GRID = DelayGrid(delay_step=6, max_delay=18)


def pick_instance(day: Path):
    """bench/bench_emulator.py's instance."""
    return _pick(day, say=lambda *a, **k: None)


RTOL = 1e-9  # atmexp.metrics.success.ENERGY_RTOL


def tts99(p: float, t_read: float) -> float:
    if p <= 0:
        return math.inf
    if p >= 1:
        return t_read
    return t_read * max(1.0, math.log(0.01) / math.log(1.0 - p))


class Runner:
    """One solver with one integer knob; ``run(knob, reads, seed)`` → (sample set, wall per read)."""

    def __init__(self, bqm: dimod.BinaryQuadraticModel, name: str, knob_name: str, repeat: int):
        self.bqm, self.name, self.knob_name, self.repeat = bqm, name, knob_name, repeat

    def call(self, knob: int, reads: int, seed: int) -> dimod.SampleSet:
        if self.name == "pt_icm":
            return PtIcmSampler().sample(self.bqm, num_reads=reads, seed=seed, num_sweeps=knob, num_threads=1)
        if self.name == "sa":
            return SimulatedAnnealingSampler().sample(self.bqm, num_reads=reads, seed=seed, num_sweeps=knob)
        return TabuSampler().sample(self.bqm, num_reads=reads, seed=seed, timeout=knob)

    def run(self, knob: int, reads: int, seed: int) -> tuple[dimod.SampleSet, float]:
        """The fastest of ``self.repeat`` identical calls: its samples and wall time per read (the
        minimum, as in bench_emulator.py, because other load only ever adds time)."""
        best = None
        for _ in range(self.repeat):
            t0 = time.perf_counter()
            ss = self.call(knob, reads, seed)
            t = (time.perf_counter() - t0) / reads
            if best is None or t < best[1]:
                best = (ss, t)
        return best

    def match(self, knob: int, budget: float, reads: int, seed: int, tries: int = 5) -> tuple[int, list]:
        """Rescale ``knob`` until a probe's wall time per read is within 5 % of ``budget``."""
        probes = []
        for _ in range(tries):
            _, t = self.run(knob, reads, seed)
            probes.append((knob, t))
            if abs(t / budget - 1) < 0.05:
                break
            new = max(1, round(knob * budget / t))
            if new == knob or any(k == new for k, _ in probes):
                break
            knob = new
        # Not converged (timing noise): the probed knob that came closest.
        return min(probes, key=lambda kt: abs(kt[1] / budget - 1))[0], probes


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--day", type=Path, default=DEFAULT_DAY)
    ap.add_argument("--reads", type=int, default=200)
    ap.add_argument("--probe-reads", type=int, default=20)
    ap.add_argument(
        "--budget-ms", type=float, default=None, help="wall time per read to match (default: pt_icm's at its defaults)"
    )
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=3, help="each timing is the best of this many identical calls")
    ap.add_argument("--exact-timeout", type=float, default=120.0)
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of the text report")
    args = ap.parse_args()
    say = (lambda *a: None) if args.json else print

    machine = {
        "cpu": cpu_model(),
        "logical_cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "dimod": dimod.__version__,
        "dwave_samplers": dwave.samplers.__version__,
        "threads_per_solver": 1,
    }
    say(
        f"machine: {machine['cpu']}; {machine['logical_cores']} logical cores; Python {machine['python']}; "
        f"numpy {machine['numpy']}; scipy {machine['scipy']}; numba {machine['numba']}; dimod {machine['dimod']}; "
        f"dwave-samplers {machine['dwave_samplers']}; every solver on one thread"
    )
    jit = compile_kernels()
    say(f"pt_icm kernels: first call {jit:.2f} s (JIT compile, or load from numba's cache)")

    inst, source = pick_instance(args.day)
    q = build_qubo(inst, grid=GRID, weights=PenaltyWeights())
    bqm = q.bqm
    t0 = time.perf_counter()
    ref = resolve_reference(
        q,
        solve_delays(inst, grid=GRID, timeout_s=args.exact_timeout),
        max_qubo_variables=10_000,
        timeout_s=args.exact_timeout,
    )
    known = ref.label in ("certified", "exact_qubo")
    instance = {
        "source": source,
        "num_flights": inst.num_flights,
        "num_conflicts": inst.num_conflicts,
        "logical_qubits": q.num_logical_qubits,
        "couplers": bqm.num_interactions,
        "reference": ref.label,
        "reference_energy": ref.energy if known else None,
        "optimal_total_delay": ref.total_delay,
    }
    say(
        f"instance: {source}: N_f={inst.num_flights}, N_c={inst.num_conflicts}, {q.num_logical_qubits} logical "
        f"qubits, {bqm.num_interactions} couplers; reference {ref.label} E*={ref.energy} "
        f"(delay optimum {ref.status}, total delay {ref.total_delay}; {time.perf_counter() - t0:.1f} s)"
    )

    runners = {
        name: Runner(bqm, name, knob, args.repeat)
        for name, knob in (("pt_icm", "num_sweeps"), ("sa", "num_sweeps"), ("tabu", "timeout_ms"))
    }
    knobs = {"pt_icm": DEFAULTS["num_sweeps"], "sa": 1000, "tabu": 10}
    probes: dict[str, list] = {}
    if args.budget_ms is None:
        runners["pt_icm"].run(knobs["pt_icm"], args.probe_reads, args.seed)  # warm caches
        _, budget = runners["pt_icm"].run(knobs["pt_icm"], args.probe_reads, args.seed)
        probes["pt_icm"] = [(knobs["pt_icm"], budget)]
    else:
        budget = args.budget_ms / 1e3
    say(f"budget: {budget * 1e3:.2f} ms per read ({'--budget-ms' if args.budget_ms else 'pt_icm at its defaults'})")
    for name, runner in runners.items():
        if name == "pt_icm" and args.budget_ms is None:
            continue
        if name == "tabu":  # its timeout is the wall time per read, in whole ms, plus a constant
            knobs[name] = max(1, round(budget * 1e3))
        knobs[name], probes[name] = runner.match(knobs[name], budget, args.probe_reads, args.seed)

    results = {}
    for name, runner in runners.items():
        ss, t_read = runner.run(knobs[name], args.reads, args.seed)
        energies = ss.record.energy
        best = float(energies.min())
        if known:
            hits = np.isclose(energies, ref.energy, rtol=RTOL, atol=RTOL * max(1.0, abs(ref.energy)))
            p = float(ss.record.num_occurrences[hits].sum()) / args.reads
        else:
            p = None
        row = {
            runner.knob_name: knobs[name],
            "reads": args.reads,
            "wall_time_per_read_s": t_read,
            "best_energy": best,
            "success_share": p,
            "tts99_wall_s": None if p is None or p == 0 else tts99(p, t_read),
            "probes": [{runner.knob_name: k, "wall_time_per_read_s": t} for k, t in probes.get(name, [])],
        }
        if name == "pt_icm":
            info = ss.info["pt_icm"]
            row |= {
                key: info[key]
                for key in (
                    "num_temperatures",
                    "betas",
                    "icm_temperatures",
                    "icm_moves_per_read",
                    "icm_mean_cluster_size",
                    "swap_acceptance",
                    "energy_scale",
                )
                if key in info
            }
            row["mean_kernel_time_per_read_s"] = info["wall_time_per_read_s"]
        results[name] = row

    if args.json:
        print(
            json.dumps(
                {
                    "machine": machine,
                    "jit_first_call_s": jit,
                    "instance": instance,
                    "budget_s": budget,
                    "solvers": results,
                }
            )
        )
        return 0
    say(
        f"\n{args.reads} reads each, seed {args.seed}, best of {args.repeat} calls; p = share of reads at E*; TTS99 = t_read · R99 on wall clock\n"
    )
    say(f"{'solver':8} {'knob':>18} {'t_read ms':>10} {'best E':>10} {'p':>7} {'TTS99 ms':>10}")
    for name, row in results.items():
        knob = f"{runners[name].knob_name}={row[runners[name].knob_name]}"
        p = "n/a" if row["success_share"] is None else f"{row['success_share']:.3f}"
        tts = row["tts99_wall_s"]
        tts = "n/a" if row["success_share"] is None else "inf" if tts is None else f"{tts * 1e3:.2f}"
        say(
            f"{name:8} {knob:>18} {row['wall_time_per_read_s'] * 1e3:10.2f} {row['best_energy']:10.4f} {p:>7} {tts:>10}"
        )
    pt = results["pt_icm"]
    say(
        f"\npt_icm: betas {pt['betas'][0]:.3g}..{pt['betas'][-1]:.3g} ({len(pt['betas'])}, units of max|coef| = "
        f"{pt['energy_scale']:.4g}), ICM at the {pt['icm_temperatures']} coldest: {pt['icm_moves_per_read']:.0f} "
        f"moves per read, mean cluster {pt['icm_mean_cluster_size']:.1f} sites; exchange acceptance "
        f"{', '.join(f'{a:.2f}' for a in pt['swap_acceptance'])}"
    )
    for name, row in results.items():
        shown = ", ".join(
            f"{p[runners[name].knob_name]} → {p['wall_time_per_read_s'] * 1e3:.2f} ms" for p in row["probes"]
        )
        say(f"tuning {name}: {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
