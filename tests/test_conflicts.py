"""Raw conflict detection against brute force, restriction, and both clustering rules."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from atmexp.conflicts import RawConflicts, cluster_conflicts, detect_raw_conflicts
from atmexp.data.trajectories import Trajectories
from atmexp.instances import dataset_summary

R_KM = 6371.21
DX_KM = 30 * 1.852


# ---------------------------------------------------------------- brute force, written apart


def _haversine_km(lat1, lon1, lat2, lon2):
    p1, p2 = np.radians(lat1), np.radians(lat2)
    h = np.sin((p2 - p1) / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(np.radians(lon2 - lon1) / 2) ** 2
    return 2 * R_KM * np.arcsin(np.sqrt(np.clip(h, 0, 1)))


def brute_force(traj: Trajectories, d_max: int) -> set[tuple[int, int, int, int]]:
    f, m = np.asarray(traj.flight), np.asarray(traj.minute)
    la, lo, al = np.asarray(traj.latitude), np.asarray(traj.longitude), np.asarray(traj.altitude)
    out = set()
    for u in range(len(f) - 1):
        v = np.arange(u + 1, len(f))
        d = _haversine_km(la[u], lo[u], la[v], lo[v])
        hit = (f[v] != f[u]) & (d < DX_KM) & (np.abs(al[v] - al[u]) < 1000) & (np.abs(m[v] - m[u]) < d_max + 3)
        for w in v[hit].tolist():
            a, b = (u, w) if f[u] < f[w] else (w, u)
            out.add((int(f[a]), int(f[b]), int(m[a]), int(m[b])))
    return out


# ---------------------------------------------------------------- small days


def _table(pts: list[tuple[int, int, float, float, float]], nf: int) -> Trajectories:
    pts = sorted(pts)
    a = np.array(pts, dtype=np.float64).reshape(-1, 5)
    return Trajectories(
        flight=a[:, 0].astype(np.int64),
        minute=a[:, 1].astype(np.int64),
        latitude=a[:, 2],
        longitude=a[:, 3],
        altitude=a[:, 4],
        names=tuple(f"F{k}" for k in range(nf)),
    )


def random_day(seed: int, *, d_max: int, lon0: float = -30.0, lat0: float = 52.0) -> Trajectories:
    """Random tracks plus planted pairs at each threshold (time, altitude and distance)."""
    rng = np.random.default_rng(seed)
    pts: list[tuple[int, int, float, float, float]] = []
    f = 0
    for _ in range(25):
        n = int(rng.integers(3, 40))
        t0 = int(rng.integers(0, 150))
        lat = lat0 + rng.normal(0, 0.4) + np.cumsum(rng.normal(0, 0.04, n))
        lon = lon0 + rng.normal(0, 0.6) + np.cumsum(rng.normal(0.12, 0.04, n))
        alt = float(rng.choice([34000, 34500, 35000, 35001, 35999, 36000, 36999.5, 37000]))
        pts += [(f, t0 + k, float(lat[k]), float(lon[k]), alt) for k in range(n)]
        f += 1
    base_t = 400
    dlat = math.degrees(DX_KM / R_KM)  # a meridian step of exactly Δ_x
    planted = [
        # (Δt, Δalt, Δlat): in, out, in, out, in, out
        (d_max + 2, 0.0, 0.0),
        (d_max + 3, 0.0, 0.0),
        (0, 999.0, 0.0),
        (0, 1000.0, 0.0),
        (1, 0.0, dlat * (1 - 1e-7)),
        (1, 0.0, dlat * (1 + 1e-7)),
        (-(d_max + 2), 0.0, 0.0),
        (0, -1000.0, 0.0),
    ]
    for k, (dt, dalt, dl) in enumerate(planted):
        lat, lon, t = lat0 + 3.0, lon0 + 2.0 * k, base_t + 10 * k
        pts.append((f, t, lat, lon, 35000.0))
        pts.append((f + 1, t + dt, lat + dl, lon, 35000.0 + dalt))
        f += 2
    return _table(pts, f)


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("d_max", [6, 18])
def test_detection_equals_brute_force(seed, d_max):
    traj = random_day(seed, d_max=d_max)
    expected = brute_force(traj, d_max)
    raw = detect_raw_conflicts(traj, max_delay=d_max)
    assert raw.as_set() == expected
    assert raw.num_rows == len(expected)  # no duplicates
    assert len(expected) > 100


def test_planted_thresholds():
    traj = random_day(7, d_max=12)
    got = detect_raw_conflicts(traj, max_delay=12).as_set()
    first = 25  # the planted pairs start after the 25 random flights
    pairs = {(i, j) for i, j, _, _ in got if i >= first}
    inside = {(first + 2 * k, first + 2 * k + 1) for k in (0, 2, 4, 6)}
    outside = {(first + 2 * k, first + 2 * k + 1) for k in (1, 3, 5, 7)}
    assert inside <= pairs
    assert not outside & pairs


def test_antimeridian_and_workers():
    traj = random_day(4, d_max=9, lon0=178.5, lat0=70.0)
    lon = np.where(traj.longitude > 180, traj.longitude - 360, traj.longitude)
    nf = traj.num_flights
    # plus one pair that straddles ±180° (about 7.6 km apart)
    traj = Trajectories(
        np.r_[traj.flight, nf, nf + 1],
        np.r_[traj.minute, 900, 900],
        np.r_[traj.latitude, 70.0, 70.0],
        np.r_[lon, 179.9, -179.9],
        np.r_[traj.altitude, 35000.0, 35000.0],
        traj.names + ("X", "Y"),
    )
    expected = brute_force(traj, 9)
    assert (nf, nf + 1, 900, 900) in expected
    assert detect_raw_conflicts(traj, max_delay=9, workers=1).as_set() == expected
    assert detect_raw_conflicts(traj, max_delay=9, workers=3).as_set() == expected


def test_rows_sorted_and_oriented():
    raw = detect_raw_conflicts(random_day(5, d_max=24), max_delay=24)
    assert np.all(raw.i < raw.j)
    keys = list(zip(raw.i.tolist(), raw.j.tolist(), raw.s.tolist(), raw.t.tolist()))
    assert keys == sorted(keys)


def test_restrict_equals_fresh_detection():
    traj = random_day(11, d_max=60)
    full = detect_raw_conflicts(traj, max_delay=60)
    for d in (0, 6, 9, 36, 59):
        sub = full.restrict(d)
        assert sub.max_delay == d
        assert sub.as_set() == detect_raw_conflicts(traj, max_delay=d).as_set() == brute_force(traj, d)
    with pytest.raises(ValueError):
        full.restrict(61)


def test_empty_and_single_flight():
    one = _table([(0, 0, 50.0, -30.0, 35000.0), (0, 1, 50.0, -30.0, 35000.0)], 1)
    assert detect_raw_conflicts(one, max_delay=60).num_rows == 0
    z = np.zeros(0)
    empty = Trajectories(z.astype(int), z.astype(int), z, z, z, ())
    assert detect_raw_conflicts(empty, max_delay=6).num_rows == 0


# ---------------------------------------------------------------- clustering


def _raw(rows, d_max=60):
    rows = sorted(rows)
    a = np.array(rows, dtype=np.int64).reshape(-1, 4)
    return RawConflicts(i=a[:, 0], j=a[:, 1], s=a[:, 2], t=a[:, 3], max_delay=d_max)


def _summary(c):
    return list(
        zip(
            c.i.tolist(), c.j.tolist(), c.delta_min.tolist(), c.delta_max.tolist(), c.rows.tolist(), c.parallel.tolist()
        )
    )


@pytest.mark.parametrize(
    "rows, expected",
    [
        # steps of 1 and exactly 2 in both minutes: one parallel conflict
        ([(10, 5), (11, 6), (13, 8)], [(5, 5, 3, True)]),
        # s steps by 3: two point conflicts
        ([(10, 5), (13, 6)], [(5, 5, 1, False), (7, 7, 1, False)]),
        # t steps by 3 (s by 1): split
        ([(10, 5), (11, 8)], [(5, 5, 1, False), (3, 3, 1, False)]),
        # a negative t step counts as "at most 2"
        ([(10, 8), (11, 5)], [(2, 6, 2, True)]),
        # several t at one s, then back down: one cluster
        ([(10, 5), (10, 6), (10, 7), (11, 5)], [(3, 6, 4, True)]),
        # exactly 2 then 3 in s
        ([(0, 0), (2, 2), (5, 5)], [(0, 0, 2, True), (0, 0, 1, False)]),
    ],
)
def test_study_rule_hand_made(rows, expected):
    c = cluster_conflicts(_raw([(0, 1, s, t) for s, t in rows]))
    assert _summary(c) == [(0, 1, *e) for e in expected]


def test_pairs_never_merge():
    c = cluster_conflicts(_raw([(0, 1, 10, 10), (0, 2, 11, 11), (1, 2, 12, 12)]))
    assert [(i, j) for i, j, *_ in _summary(c)] == [(0, 1), (0, 2), (1, 2)]
    assert c.num_point == 3 and c.num_parallel == 0


def _study_reference(rows):
    """Loop version of the study rule, for random row sets."""
    out = []
    for (i, j), grp in itertools.groupby(sorted(rows), key=lambda r: r[:2]):
        cur = []
        for _, _, s, t in grp:
            if cur and (s - cur[-1][0] > 2 or t - cur[-1][1] > 2):
                out.append((i, j, cur))
                cur = []
            cur.append((s, t))
        out.append((i, j, cur))
    return [(i, j, min(s - t for s, t in c), max(s - t for s, t in c), len(c), len(c) > 1) for i, j, c in out]


def test_study_rule_random_against_loop():
    rng = np.random.default_rng(3)
    rows = {
        (int(i), int(i) + int(rng.integers(1, 3)), int(s), int(s) + int(rng.integers(-4, 5)))
        for i, s in zip(rng.integers(0, 4, 600), rng.integers(0, 120, 600))
    }
    assert _summary(cluster_conflicts(_raw(rows))) == _study_reference(rows)


def _strict_ok(cluster: set[tuple[int, int]]) -> bool:
    """The paper's definition, checked literally."""
    for (s, t), (s2, t2) in itertools.product(cluster, cluster):
        ss, ts = range(min(s, s2), max(s, s2) + 1), range(min(t, t2), max(t, t2) + 1)
        if not all(any((a, b) in cluster for b in ts) for a in ss):
            return False
        if not all(any((a, b) in cluster for a in ss) for b in ts):
            return False
    return True


def _strict_sweep_reference(cells: list[tuple[int, int]]) -> list[set[tuple[int, int]]]:
    """The documented sweep with the literal definition as the joining test."""
    runs: list[list[tuple[int, int]]] = []
    for p in sorted(cells):
        if runs and runs[-1][-1] == (p[0], p[1] - 1):
            runs[-1].append(p)
        else:
            runs.append([p])
    clusters: list[tuple[set, int]] = []
    for run in runs:
        s = run[0][0]
        for k, (c, last) in enumerate(clusters):
            if last == s - 1 and _strict_ok(c | set(run)):
                clusters[k] = (c | set(run), s)
                break
        else:
            clusters.append((set(run), s))
    return [c for c, _ in clusters]


def test_strict_rule_hand_made():
    # A "V": (0,0) (1,1) (2,0). Row 1 lacks t = 0, so (2,0) cannot join.
    c = cluster_conflicts(_raw([(0, 1, 0, 0), (0, 1, 1, 1), (0, 1, 2, 0)]), rule="strict")
    assert _summary(c) == [(0, 1, 0, 0, 2, True), (0, 1, 2, 2, 1, False)]
    assert len(cluster_conflicts(_raw([(0, 1, 0, 0), (0, 1, 1, 1), (0, 1, 2, 0)]))) == 1
    # A step of 2 in s leaves row s+1 empty: the study rule joins, the strict one does not.
    rows = [(0, 1, 0, 0), (0, 1, 2, 2)]
    assert len(cluster_conflicts(_raw(rows))) == 1
    assert len(cluster_conflicts(_raw(rows), rule="strict")) == 2
    # A band |s − t| <= 3 over 20 minutes is one strict conflict.
    band = [(0, 1, s, t) for s in range(20) for t in range(s - 3, s + 4)]
    c = cluster_conflicts(_raw(band), rule="strict")
    assert _summary(c) == [(0, 1, -3, 3, len(band), True)]


def test_strict_rule_random_against_literal_definition():
    rng = np.random.default_rng(0)
    for _ in range(300):
        g = int(rng.integers(3, 7))
        cells = [(a, b) for a in range(g) for b in range(g) if rng.random() < rng.uniform(0.3, 0.9)]
        if not cells:
            continue
        expected = _strict_sweep_reference(cells)
        assert all(_strict_ok(c) for c in expected)
        got = cluster_conflicts(_raw([(0, 1, s, t) for s, t in cells]), rule="strict")
        # Conflicts come out ordered by their first row, as the reference creates them.
        order = sorted(range(len(expected)), key=lambda k: min(expected[k]))
        want = [
            (min(s - t for s, t in expected[k]), max(s - t for s, t in expected[k]), len(expected[k])) for k in order
        ]
        assert list(zip(got.delta_min.tolist(), got.delta_max.tolist(), got.rows.tolist())) == want


def test_unknown_rule():
    with pytest.raises(ValueError):
        cluster_conflicts(_raw([(0, 1, 0, 0)]), rule="nearest")


# ---------------------------------------------------------------- summary


def test_dataset_summary_against_independent_counts():
    import networkx as nx

    traj = random_day(21, d_max=36)
    summaries = dataset_summary(traj, max_delays=(36, 6, 12))
    assert [s.max_delay for s in summaries] == [6, 12, 36]
    for s in summaries:
        rows = brute_force(traj, s.max_delay)
        clusters = _study_reference(rows)
        g = nx.Graph()
        g.add_edges_from((i, j) for i, j, *_ in clusters)
        comps = sorted((len(c), sorted(c)) for c in nx.connected_components(g))
        largest = comps[-1][1]
        assert s.raw_conflicts == len(rows)
        assert s.clustered_conflicts == len(clusters)
        assert s.point_conflicts == sum(1 for c in clusters if not c[5])
        assert s.parallel_conflicts == sum(1 for c in clusters if c[5])
        assert s.flights_in_graph == g.number_of_nodes()
        assert s.isolated_flights == traj.num_flights - g.number_of_nodes()
        assert s.components == len(comps)
        assert s.largest_component_flights == len(largest)
        assert s.largest_component_conflicts == sum(1 for c in clusters if c[0] in largest)
        assert s.metrics()[f"components_dmax{s.max_delay}"] == len(comps)


def test_huge_minute_span_uses_the_unpacked_sort():
    # minutes 2**40 apart do not fit the packed int64 sort key; the lexsort path must agree
    day = random_day(8, d_max=6)
    late = Trajectories(
        day.flight + day.num_flights,
        day.minute + 2**40,
        day.latitude,
        day.longitude,
        day.altitude,
        tuple(f"L{k}" for k in range(day.num_flights)),
    )
    both = Trajectories(
        np.r_[day.flight, late.flight],
        np.r_[day.minute, late.minute],
        np.r_[day.latitude, late.latitude],
        np.r_[day.longitude, late.longitude],
        np.r_[day.altitude, late.altitude],
        day.names + late.names,
    )
    raw = detect_raw_conflicts(both, max_delay=6)
    base = brute_force(day, 6)
    nf = day.num_flights
    shifted = {(i + nf, j + nf, s + 2**40, t + 2**40) for i, j, s, t in base}
    assert raw.as_set() == base | shifted
    keys = list(zip(raw.i.tolist(), raw.j.tolist(), raw.s.tolist(), raw.t.tolist()))
    assert keys == sorted(keys)
