"""Exact delay optima of every component of a day, per (d_max, Δ_d): counts, proofs and times.

    python bench/bench_exact.py                                  # the study grids at 18 and 60
    python bench/bench_exact.py --dmax 60 --steps 1,4 --timeout 600 --encoding order
    python bench/bench_exact.py --dmax 18 --steps 3 --cross-check  # order vs direct, same optima
    python bench/bench_exact.py --dmax 60 --encoding order_side --baseline order:g3
    python bench/bench_exact.py --dmax 18 --baseline cpsat:1     # CP-SAT (1 worker) beside RC2

``--baseline ENCODING:SOLVER`` also solves every component that way in the same run and prints, per
Δ_d, its counts, the ratio of total times (baseline / this) and the bounds of both on every
component either leaves open; their optima must agree (counted as mismatches). ``--baseline
cpsat:W`` solves the baseline with CP-SAT on W workers instead (atmexp.exact.cpsat_model).

For each (d_max, Δ_d) it prints the number of components solved, proven optimal, proven
infeasible and timed out, the time of the largest component (with its status and bounds), the slowest
component and the total time, then the machine facts. Components come from ``detect_raw_conflicts`` →
``cluster_conflicts`` → ``components`` on the day (default: the shipped synthetic day).
``--json PATH`` also writes every per-component result.

    python bench/bench_exact.py --validity --dmax 18 --steps 3,6,9   # the study's Fig. 11 check

``--validity`` instead maps penalty-weight validity (atmexp.exact.validity) on every component
with at most ``--max-flights`` flights and ``--max-conflicts`` conflicts, on the λ grid
``--lambdas`` (both axes), and prints per Δ_d how many maps are box-shaped and how many exact
switches are integer multiples of Δ_d/d_max, or (p/k)·Δ_d/d_max (k ≤ 9: the binding assignment
breaks k penalty terms at once, e.g. two conflicts of one pair).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import pysat  # noqa: E402

from atmexp.conflicts.cluster import cluster_conflicts  # noqa: E402
from atmexp.conflicts.detect import detect_raw_conflicts  # noqa: E402
from atmexp.data.trajdata import read_trajdata  # noqa: E402
from atmexp.exact.cpsat_model import solve_delays_cpsat  # noqa: E402
from atmexp.exact.delay_maxsat import DEFAULT_SOLVER, ENCODINGS, solve_delays  # noqa: E402
from atmexp.instances.graph import components  # noqa: E402
from atmexp.qubo.model import DelayGrid  # noqa: E402

STUDY_STEPS = {18: (1, 2, 3, 6, 9, 18), 60: (1, 4, 12, 20, 30, 60)}


def machine_facts() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"machine: {cpu}, {os.cpu_count()} CPUs, python {platform.python_version()}, "
        f"python-sat {pysat.__version__}, one core per solve"
    )


def disagree(a, b) -> bool:
    """Both solves decided the component, but differently (status or optimum)."""
    decided = a.status != "timeout" and b.status != "timeout"
    return decided and (a.status != b.status or a.total_delay != b.total_delay)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--day", default=str(ROOT / "data" / "synthetic_nat_day.trajdata.gz"))
    ap.add_argument("--dmax", default="18,60", help="comma-separated d_max values")
    ap.add_argument("--steps", default=None, help="comma-separated Δ_d (default: the study's grid per d_max)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per component")
    ap.add_argument("--encoding", default="order", choices=ENCODINGS)
    ap.add_argument("--solver", default=DEFAULT_SOLVER)
    ap.add_argument(
        "--baseline",
        default=None,
        metavar="ENCODING:SOLVER",
        help="also solve with this encoding and SAT back-end and compare (e.g. order:g3)",
    )
    ap.add_argument("--no-exhaust", action="store_true")
    ap.add_argument("--no-minz", action="store_true")
    ap.add_argument("--largest", type=int, default=0, help="only the N largest components (0: all)")
    ap.add_argument("--cross-check", action="store_true", help="also solve with the other encoding and compare")
    ap.add_argument("--json", default=None)
    ap.add_argument("--validity", action="store_true", help="validity maps of the small components instead")
    ap.add_argument("--max-flights", type=int, default=7)
    ap.add_argument("--max-conflicts", type=int, default=9)
    ap.add_argument("--lambdas", default="0.25:2.0:0.25", help="start:stop:step of both λ axes")
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    if args.baseline:
        base_enc, _, base_solver = args.baseline.partition(":")
        if base_enc == "cpsat":
            base_solver = int(base_solver or 1)  # CP-SAT's workers
        elif base_enc not in ENCODINGS:
            ap.error(f"--baseline: encoding must be one of {', '.join(ENCODINGS)} or cpsat, not {base_enc!r}")
        else:
            base_solver = base_solver or DEFAULT_SOLVER
    if args.validity:
        return validity_main(args)

    t0 = time.perf_counter()
    traj, _ = read_trajdata(args.day)
    print(f"day: {args.day} ({traj.num_flights} flights), read in {time.perf_counter() - t0:.1f} s")
    rows = []
    for dmax in (int(d) for d in args.dmax.split(",")):
        comps = components(cluster_conflicts(detect_raw_conflicts(traj, max_delay=dmax)), num_flights=traj.num_flights)
        comps = sorted(comps, key=lambda c: (c.num_flights, c.num_conflicts))
        if args.largest:
            comps = comps[-args.largest :]
        big = comps[-1]
        print(
            f"d_max={dmax}: {len(comps)} components, largest {big.num_flights} flights / {big.num_conflicts} conflicts"
        )
        steps = [int(s) for s in args.steps.split(",")] if args.steps else STUDY_STEPS.get(dmax, (1,))
        for step in steps:
            if dmax % step:
                print(f"  Δd={step}: skipped (does not divide {dmax})")
                continue
            grid = DelayGrid(delay_step=step, max_delay=dmax)
            counts = {"optimal": 0, "infeasible": 0, "timeout": 0}
            total_t, mismatches = 0.0, 0
            last = None
            for c in comps:
                sol = solve_delays(
                    c.instance,
                    grid=grid,
                    encoding=args.encoding,
                    timeout_s=args.timeout,
                    solver=args.solver,
                    exhaust=not args.no_exhaust,
                    minz=not args.no_minz,
                )
                counts[sol.status] += 1
                total_t += sol.time_s
                row = {
                    "d_max": dmax,
                    "step": step,
                    "component": c.index,
                    "flights": c.num_flights,
                    "conflicts": c.num_conflicts,
                    "status": sol.status,
                    "total_delay": sol.total_delay,
                    "lower_bound": sol.lower_bound,
                    "upper_bound": sol.upper_bound,
                    "time_s": sol.time_s,
                }
                if args.cross_check:
                    other = "direct" if args.encoding == "order" else "order"
                    alt = solve_delays(c.instance, grid=grid, encoding=other, timeout_s=args.timeout)
                    row["cross_check"] = alt.status
                    mismatches += disagree(sol, alt)
                if args.baseline and base_enc == "cpsat":
                    alt = solve_delays_cpsat(c.instance, grid=grid, timeout_s=args.timeout, num_workers=base_solver)
                elif args.baseline:
                    alt = solve_delays(
                        c.instance,
                        grid=grid,
                        encoding=base_enc,
                        timeout_s=args.timeout,
                        solver=base_solver,
                        exhaust=not args.no_exhaust,
                        minz=not args.no_minz,
                    )
                if args.baseline:
                    row.update(
                        baseline_status=alt.status,
                        baseline_lower_bound=alt.lower_bound,
                        baseline_upper_bound=alt.upper_bound,
                        baseline_time_s=alt.time_s,
                    )
                    mismatches += disagree(sol, alt)
                rows.append(row)
                last = row
            line = (
                f"  Δd={step:>2}: {len(comps)} solved, {counts['optimal']} optimal, {counts['infeasible']} infeasible,"
                f" {counts['timeout']} timeouts; largest ({last['flights']} fl / {last['conflicts']} cf):"
                f" {last['status']} in {last['time_s']:.2f} s"
            )
            if last["status"] == "optimal":
                line += f" (D*={last['total_delay']})"
            elif last["status"] == "timeout":
                line += f" (bounds [{last['lower_bound']:g}, {last['upper_bound']:g}])"
            slow = max((r for r in rows if r["d_max"] == dmax and r["step"] == step), key=lambda r: r["time_s"])
            line += (
                f"; slowest ({slow['flights']} fl / {slow['conflicts']} cf): {slow['status']} in"
                f" {slow['time_s']:.2f} s; total {total_t:.1f} s"
            )
            if args.cross_check or args.baseline:
                line += f"; mismatches {mismatches}"
            print(line, flush=True)
            if args.baseline:
                cell = [r for r in rows if r["d_max"] == dmax and r["step"] == step]
                b_open = sum(r["baseline_status"] == "timeout" for r in cell)
                b_t = sum(r["baseline_time_s"] for r in cell)
                print(
                    f"      baseline {args.baseline}: {len(cell) - b_open} decided, {b_open} timeouts, total"
                    f" {b_t:.1f} s; time ratio baseline/this {b_t / max(total_t, 1e-9):.2f}"
                )
                for r in cell:
                    if "timeout" in (r["status"], r["baseline_status"]):
                        print(
                            f"      component {r['component']} ({r['flights']} fl / {r['conflicts']} cf): bounds"
                            f" [{r['lower_bound']:g}, {r['upper_bound']:g}] ({r['status']}, {r['time_s']:.0f} s) vs"
                            f" baseline [{r['baseline_lower_bound']:g}, {r['baseline_upper_bound']:g}]"
                            f" ({r['baseline_status']}, {r['baseline_time_s']:.0f} s)"
                        )
            for r in rows:
                if r["d_max"] == dmax and r["step"] == step and r["status"] == "timeout" and r is not last:
                    print(
                        f"      timeout: component {r['component']} ({r['flights']} fl / {r['conflicts']} cf)"
                        f" bounds [{r['lower_bound']:g}, {r['upper_bound']:g}]"
                    )
    print(machine_facts())
    print(f"wall time {time.perf_counter() - t0:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


def validity_main(args) -> int:
    from fractions import Fraction

    import numpy as np

    from atmexp.exact.validity import validity_map

    t0 = time.perf_counter()
    traj, _ = read_trajdata(args.day)
    a, b, c = (float(v) for v in args.lambdas.split(":"))
    lams = tuple(float(v) for v in np.round(np.arange(a, b + c / 2, c), 6))
    print(f"day: {args.day}; λ grid {lams[0]}..{lams[-1]} step {c} on both axes")
    rows = []
    for dmax in (int(d) for d in args.dmax.split(",")):
        comps = components(cluster_conflicts(detect_raw_conflicts(traj, max_delay=dmax)), num_flights=traj.num_flights)
        small = [k for k in comps if k.num_flights <= args.max_flights and k.num_conflicts <= args.max_conflicts]
        steps = [int(s) for s in args.steps.split(",")] if args.steps else (3, 6, 9)
        print(
            f"d_max={dmax}: {len(small)} components with ≤ {args.max_flights} flights and ≤ {args.max_conflicts} conflicts"
        )
        for step in steps:
            grid = DelayGrid(delay_step=step, max_delay=dmax)
            unit = Fraction(step, dmax)
            t1 = time.perf_counter()
            box = nonbox = undecided = 0
            mult = {"encoding": [0, 0, 0], "conflict": [0, 0, 0]}  # k·u, (p/k)·u with k ≤ 9, other; u = Δd/d_max
            for k in small:
                vm = validity_map(
                    k.instance,
                    grid=grid,
                    lambdas_encoding=lams,
                    lambdas_conflict=lams,
                    refine_steps=2,
                    workers=args.workers,
                    timeout_s=args.timeout,
                )
                if vm.box_shaped is None:
                    undecided += 1
                elif vm.box_shaped:
                    box += 1
                else:
                    nonbox += 1
                row = {
                    "d_max": dmax,
                    "step": step,
                    "component": k.index,
                    "flights": k.num_flights,
                    "conflicts": k.num_conflicts,
                    "status": vm.status,
                    "total_delay": vm.total_delay,
                    "box_shaped": vm.box_shaped,
                }
                for axis, sw in (("encoding", vm.switch_encoding), ("conflict", vm.switch_conflict)):
                    row[f"switch_{axis}"] = sw
                    if sw is None:
                        continue
                    r = Fraction(sw).limit_denominator(10000) / unit
                    mult[axis][0 if r.denominator == 1 else 1 if r.denominator <= 9 else 2] += 1
                rows.append(row)
            print(
                f"  Δd={step}: {len(small)} maps, box-shaped {box}, not box-shaped {nonbox}, undecided {undecided};"
                f" exact switches (integer multiple of Δd/d_max | (p/k)·Δd/d_max, k ≤ 9 | other):"
                f" encoding {mult['encoding']}, conflict {mult['conflict']}; {time.perf_counter() - t1:.1f} s",
                flush=True,
            )
    print(machine_facts())
    print(f"wall time {time.perf_counter() - t0:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
