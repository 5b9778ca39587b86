"""Benchmark: conflict detection, clustering, graph and components at all nine d_max values.

Usage::

    python bench/bench_conflicts.py [--trajdata PATH] [--repeat N] [--workers W] [--no-reference]

The day is ``--trajdata PATH`` (any TrajDataV2 file, plain or gzip); by default the shipped
``data/synthetic_nat_day.trajdata.gz`` when present, else a random day generated here (984
great-circle flights between North America and Europe along a few tracks, one point per minute,
constant speed, flight levels FL300–FL400 in 1000 ft steps; seeded).

Two pipelines run on the same day:

- **atmexp**: detect once at the largest d_max (KD-trees per altitude bin and time slab), then
  for every d_max restrict, cluster, build the networkx conflict graph and the components with
  their instances;
- **reference**: a straightforward detection, one scipy ``cKDTree`` over the unit vectors of all
  points, ``query_pairs`` at the chord of 30 NM, then altitude, time and haversine filtering, once
  at the largest d_max; then the same downstream stages.

It checks that both give the identical set of raw conflicts (and that restrict() at every d_max
matches a filter of the reference), then prints per-stage times, the ratio reference / atmexp,
the per-d_max counts and the machine (CPU model, cores, Python, numpy, scipy). Times are the
minimum over ``--repeat`` runs. Exit status 1 when the two raw conflict sets differ.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atmexp.conflicts import RawConflicts, cluster_conflicts, detect_raw_conflicts  # noqa: E402
from atmexp.data.geodesy import great_circle_km  # noqa: E402
from atmexp.data.trajdata import read_trajdata  # noqa: E402
from atmexp.data.trajectories import Trajectories  # noqa: E402
from atmexp.instances import components, conflict_graph, summarize_conflicts  # noqa: E402
from atmexp.standards import (  # noqa: E402
    DELTA_ALT_FT,
    DELTA_T_MIN,
    DELTA_X_KM,
    EARTH_RADIUS_KM,
    STUDY_MAX_DELAYS,
)

DEFAULT_DAY = ROOT / "data" / "synthetic_nat_day.trajdata.gz"


# ---------------------------------------------------------------- a stand-in day


def random_nat_day(
    *, seed: int = 2012, num_flights: int = 984, num_tracks: int = 4, jitter_deg: float = 0.4
) -> Trajectories:
    """Great-circle flights between jittered ends of a few North Atlantic tracks.

    Half eastbound (cruise starting around 01:00 UTC), half westbound (around 12:00 UTC);
    speeds 820–920 km/h, about 440 one-minute points per flight.
    """
    rng = np.random.default_rng(seed)
    west = np.array([[40.0 + 2.0 * k, -78.0 + 1.0 * k] for k in range(num_tracks)])
    east = np.array([[47.0 + 1.5 * k, 12.0 - 1.0 * k] for k in range(num_tracks)])
    cols: list[list[np.ndarray]] = [[], [], [], [], []]

    def unit(p: np.ndarray) -> np.ndarray:
        la, lo = np.radians(p)
        return np.array([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)])

    for f in range(num_flights):
        k = rng.integers(num_tracks)
        eastbound = rng.random() < 0.5
        a = west[k] + rng.normal(0.0, jitter_deg, 2)
        b = east[k] + rng.normal(0.0, jitter_deg, 2)
        if not eastbound:
            a, b = b, a
        start = int(round(rng.normal(60.0 if eastbound else 720.0, 90.0)))
        speed = rng.uniform(820.0, 920.0)
        alt = 1000.0 * rng.integers(30, 41)
        u, v = unit(a), unit(b)
        omega = float(np.arccos(np.clip(u @ v, -1.0, 1.0)))
        n = int(omega * EARTH_RADIUS_KM / (speed / 60.0))
        s = np.linspace(0.0, 1.0, n + 1)[:, None]
        p = (np.sin((1 - s) * omega) * u + np.sin(s * omega) * v) / np.sin(omega)
        cols[0].append(np.full(n + 1, f))
        cols[1].append(start + np.arange(n + 1))
        cols[2].append(np.round(np.degrees(np.arcsin(np.clip(p[:, 2], -1, 1))), 5))
        cols[3].append(np.round(np.degrees(np.arctan2(p[:, 1], p[:, 0])), 5))
        cols[4].append(np.full(n + 1, alt))
    flight, minute, lat, lon, alt = (np.concatenate(c) for c in cols)
    return Trajectories(
        flight=flight,
        minute=minute,
        latitude=lat,
        longitude=lon,
        altitude=alt,
        names=tuple(f"SYN{f:04d}" for f in range(num_flights)),
    )


# ---------------------------------------------------------------- the reference detection


def reference_detect(traj: Trajectories, *, max_delay: int, chunk: int = 10_000_000) -> RawConflicts:
    """One KD-tree over all points, query_pairs at the 30 NM chord, then filter."""
    lat, lon = np.asarray(traj.latitude), np.asarray(traj.longitude)
    phi, lam = np.radians(lat), np.radians(lon)
    xyz = np.column_stack((np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)))
    radius = 2.0 * np.sin(DELTA_X_KM / EARTH_RADIUS_KM / 2.0) * (1.0 + 1e-6)
    pairs = cKDTree(xyz).query_pairs(radius, output_type="ndarray")
    f, m, alt = np.asarray(traj.flight), np.asarray(traj.minute), np.asarray(traj.altitude)
    out = []
    for c in range(0, len(pairs), chunk):  # bounded temporaries over ~10^8 candidate pairs
        u, v = pairs[c : c + chunk, 0], pairs[c : c + chunk, 1]
        keep = (f[u] != f[v]) & (np.abs(alt[u] - alt[v]) < DELTA_ALT_FT)
        keep &= np.abs(m[u] - m[v]) < max_delay + DELTA_T_MIN
        u, v = u[keep], v[keep]
        keep = great_circle_km(lat[u], lon[u], lat[v], lon[v]) < DELTA_X_KM
        u, v = u[keep], v[keep]
        swap = f[u] > f[v]
        out.append(
            (
                np.where(swap, f[v], f[u]),
                np.where(swap, f[u], f[v]),
                np.where(swap, m[v], m[u]),
                np.where(swap, m[u], m[v]),
            )
        )
    del pairs
    i, j, s, t = (np.concatenate([o[k] for o in out]) for k in range(4))
    order = np.lexsort((t, s, j, i))
    return RawConflicts(i=i[order], j=j[order], s=s[order], t=t[order], max_delay=max_delay)


# ---------------------------------------------------------------- timing


def downstream(full: RawConflicts, traj: Trajectories, max_delays: list[int]) -> tuple[dict, list]:
    """restrict → cluster → graph → components per d_max; stage times and summaries."""
    times = {"restrict": 0.0, "cluster": 0.0, "graph": 0.0, "components": 0.0}
    rows = []
    for d in max_delays:
        t0 = time.perf_counter()
        raw = full.restrict(d)
        t1 = time.perf_counter()
        conf = cluster_conflicts(raw)
        t2 = time.perf_counter()
        conflict_graph(conf)
        t3 = time.perf_counter()
        comps = components(conf, num_flights=traj.num_flights)
        t4 = time.perf_counter()
        times["restrict"] += t1 - t0
        times["cluster"] += t2 - t1
        times["graph"] += t3 - t2
        times["components"] += t4 - t3
        rows.append(
            (
                summarize_conflicts(conf, raw_conflicts=raw.num_rows, num_flights=traj.num_flights),
                sum(c.trivial for c in comps),
            )
        )
    return times, rows


def machine() -> str:
    model = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (
        f"{model}; {os.cpu_count()} logical cores ({usable} usable); Python {platform.python_version()}; "
        f"numpy {np.__version__}; scipy {scipy.__version__}; {platform.system()} {platform.machine()}"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trajdata", type=Path, default=None, help="TrajDataV2 day (plain or .gz)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per pipeline; the minimum is kept")
    ap.add_argument("--workers", type=int, default=None, help="threads for atmexp detection")
    ap.add_argument("--no-reference", action="store_true", help="skip the reference pipeline")
    args = ap.parse_args(argv)
    max_delays = sorted(STUDY_MAX_DELAYS)

    t0 = time.perf_counter()
    path = args.trajdata or (DEFAULT_DAY if DEFAULT_DAY.exists() else None)
    if path is not None:
        traj, _ = read_trajdata(path)
        source = str(path)
    else:
        traj = random_nat_day()
        source = "random_nat_day(seed=2012) (no shipped day found)"
    load = time.perf_counter() - t0
    print(f"day: {source}: {traj.num_flights} flights, {traj.num_points} points (loaded in {load:.2f} s)")
    print(f"machine: {machine()}")
    print(f"d_max: {max_delays}")

    best: dict[str, dict] = {}
    full = ref = None
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        full = detect_raw_conflicts(traj, max_delay=max_delays[-1], workers=args.workers)
        det = time.perf_counter() - t0
        times, rows = downstream(full, traj, max_delays)
        run = {"detect": det, **times}
        best["atmexp"] = {k: min(v, best.get("atmexp", {}).get(k, np.inf)) for k, v in run.items()}
    if not args.no_reference:
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            ref = reference_detect(traj, max_delay=max_delays[-1])
            det = time.perf_counter() - t0
            times, _ = downstream(ref, traj, max_delays)
            run = {"detect": det, **times}
            best["reference"] = {k: min(v, best.get("reference", {}).get(k, np.inf)) for k, v in run.items()}

    ok = True
    if ref is not None:
        same = all(np.array_equal(getattr(full, c), getattr(ref, c)) for c in ("i", "j", "s", "t"))
        print(
            f"raw conflicts at d_max={max_delays[-1]}: atmexp {full.num_rows}, reference {ref.num_rows}: "
            f"{'identical' if same else 'DIFFERENT'}"
        )
        for d in max_delays[:-1]:
            a, b = full.restrict(d), ref.restrict(d)
            same &= all(np.array_equal(getattr(a, c), getattr(b, c)) for c in ("i", "j", "s", "t"))
        print(f"restricted sets at every smaller d_max: {'identical' if same else 'DIFFERENT'}")
        ok = same

    stages = ["detect", "restrict", "cluster", "graph", "components"]
    print()
    print(f"{'stage':<12}" + "".join(f"{name:>12}" for name in best) + (f"{'ratio':>10}" if len(best) == 2 else ""))
    for st in stages + ["total"]:
        vals = {name: (sum(b.values()) if st == "total" else b[st]) for name, b in best.items()}
        line = f"{st:<12}" + "".join(f"{v:>11.3f}s" for v in vals.values())
        if len(vals) == 2 and vals["atmexp"] > 0:
            line += f"{vals['reference'] / vals['atmexp']:>9.1f}x"
        print(line)
    total = sum(best["atmexp"].values())
    print(f"\natmexp total for {len(max_delays)} d_max values: {total:.2f} s (target <= 30 s on 2 cores)")

    print()
    header = (
        "d_max",
        "raw",
        "clustered",
        "point",
        "parallel",
        "in_graph",
        "isolated",
        "components",
        "largest_f",
        "largest_c",
        "trivial",
    )
    print("".join(f"{h:>11}" for h in header))
    for s, trivial in rows:
        vals = (
            s.max_delay,
            s.raw_conflicts,
            s.clustered_conflicts,
            s.point_conflicts,
            s.parallel_conflicts,
            s.flights_in_graph,
            s.isolated_flights,
            s.components,
            s.largest_component_flights,
            s.largest_component_conflicts,
            trivial,
        )
        print("".join(f"{v:>11}" for v in vals))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
