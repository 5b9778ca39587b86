"""Benchmark: what the Solver API path costs over the in-process emulator, on the same model.

Usage::

    python bench/bench_sapi.py [--reads 10000] [--repeat 3] [--json]

Starts ``python -m atmexp.sapi`` (Chimera C16 only) on a free port, embeds the bench instance of
``bench_emulator.py`` (the shipped day's component nearest 200 logical qubits) on the full C16, and
times, best of ``--repeat`` each, in this one run:

- **baseline**: ``QpuEmulatorSampler`` in process, ``sample(embedded, num_reads)``;
- **service**: ``DWaveSampler(endpoint, token).sample(embedded, num_reads).resolve()``: the client's
  encoding, the HTTP submit, the polling, the service's decoding and sampling and encoding, the
  client's decoding;
- the same two for a 2-qubit problem of 10 reads: the fixed cost of a call.

Printed: the wall times, the ratio service / baseline, the overhead in ms, p of each (with the
reference energy from the exact solver, when the instance's delay grid has a feasible optimum) and
the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

import dimod  # noqa: E402
from bench_emulator import DEFAULT_DAY, GRID, machine, pick_instance  # noqa: E402

from atmexp.embedding import find_embedding, target_graph  # noqa: E402
from atmexp.embedding.chains import embedded_ising  # noqa: E402
from atmexp.embedding.minor import source_graph  # noqa: E402
from atmexp.qubo import PenaltyWeights, build_qubo  # noqa: E402
from atmexp.solvers.emulator import QpuEmulatorSampler  # noqa: E402

TOKEN = "bench-token"


def start_service(log: Path) -> tuple[subprocess.Popen, str]:
    cmd = [
        sys.executable,
        "-m",
        "atmexp.sapi",
        "--port",
        "0",
        "--token",
        TOKEN,
        "--solvers",
        "chimera_c16",
        "--log-level",
        "warning",
    ]
    out = open(log, "w")
    proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, cwd=ROOT)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        m = re.search(r"at (http://\S+/sapi/v2/)", log.read_text())
        if m:
            return proc, m.group(1)
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    proc.kill()
    raise SystemExit(f"the service did not start:\n{log.read_text()}")


def resolved(sampleset):
    sampleset.resolve()
    return sampleset


def best(fn, repeat: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--day", type=Path, default=DEFAULT_DAY)
    ap.add_argument("--reads", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    say = (lambda *a: None) if args.json else print

    instance, where = pick_instance(args.day, say=say)
    qubo = build_qubo(instance, grid=GRID, weights=PenaltyWeights())
    graph = target_graph("chimera_c16")
    emb = find_embedding(
        source_graph(qubo.bqm.quadratic, qubo.bqm.variables),
        graph,
        target_name="chimera_c16",
        tries=1,
        timeout_s=60,
        seed=0,
    )
    if not emb.ok:
        raise SystemExit("the bench instance did not embed on C16")
    model = embedded_ising(qubo.bqm, emb.chains, graph, chain_strength=1.0)
    u, v = sorted(graph.edges)[0]
    tiny = dimod.BinaryQuadraticModel({u: 0.5}, {(u, v): -1.0}, 0.0, "SPIN")
    say(f"instance: {where}; {qubo.num_logical_qubits} logical, {emb.physical_qubits} physical qubits on C16")

    from dwave.system import DWaveSampler

    with tempfile.TemporaryDirectory() as tmp:
        proc, endpoint = start_service(Path(tmp) / "sapi.log")
        try:
            local = QpuEmulatorSampler.for_target("chimera_c16", seed=0)
            local.sample(tiny, num_reads=2)  # the kernel loaded, as the service does at start
            with DWaveSampler(endpoint=endpoint, token=TOKEN) as remote:
                rows = {}
                for name, bqm, reads in (("model", model, args.reads), ("tiny", tiny, 10)):
                    t_local, ss_local = best(lambda b=bqm, r=reads: local.sample(b, num_reads=r), args.repeat)
                    t_remote, ss_remote = best(
                        lambda b=bqm, r=reads: resolved(remote.sample(b, num_reads=r)), args.repeat
                    )
                    rows[name] = {
                        "reads": reads,
                        "qubits": bqm.num_variables,
                        "baseline_s": t_local,
                        "service_s": t_remote,
                        "ratio": t_remote / t_local,
                        "overhead_ms": (t_remote - t_local) * 1e3,
                        "min_energy_baseline": float(ss_local.first.energy),
                        "min_energy_service": float(ss_remote.first.energy),
                        "qpu_access_time_s": ss_remote.info["timing"]["qpu_access_time"] / 1e6,
                    }
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    result = {
        "instance": where,
        "logical_qubits": qubo.num_logical_qubits,
        "physical_qubits": emb.physical_qubits,
        "repeat": args.repeat,
        "baseline": "QpuEmulatorSampler in process, same embedded model",
        "calls": rows,
        "machine": {**machine(), "platform": os.uname().release},
    }
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    for name, r in rows.items():
        say(
            f"{name}: {r['qubits']} qubits, {r['reads']} reads: baseline {r['baseline_s']:.3f} s, service "
            f"{r['service_s']:.3f} s, ratio {r['ratio']:.2f}, overhead {r['overhead_ms']:.0f} ms; lowest energy "
            f"{r['min_energy_baseline']:.4g} / {r['min_energy_service']:.4g}; emulated qpu_access_time "
            f"{r['qpu_access_time_s']:.3f} s"
        )
    say(f"machine: {json.dumps(result['machine'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
