"""The global_lateral model's geometry: shapes, extra flight time, conflicts of shaped pairs."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from atmexp.conflicts.cluster import cluster_conflicts
from atmexp.conflicts.detect import detect_raw_conflicts
from atmexp.data.geodesy import great_circle_km
from atmexp.data.trajdata import read_trajdata
from atmexp.data.trajectories import Trajectories
from atmexp.instances.graph import components
from atmexp.models.lateral import even_extra_minutes, extra_minutes, shape_trajectory, shaped_trajectories
from atmexp.models.lateral_conflicts import check_conflict_free, global_conflict_table, pair_conflicts
from atmexp.qubo.grid import DelayGrid
from atmexp.standards import DELTA_T_MIN, DELTA_X_KM, EARTH_RADIUS_KM, NM_KM

DAY = Path(__file__).resolve().parents[1] / "data" / "synthetic_nat_day.trajdata.gz"
R = EARTH_RADIUS_KM
STEP_DEG = 0.15  # per minute: 16.68 km/min on a great circle
N = 100


def _traj(flights: list[tuple[np.ndarray, np.ndarray, np.ndarray]], alt: float = 35000.0) -> Trajectories:
    """Flights given as (minutes, lat, lon), numbered in order."""
    return Trajectories(
        flight=np.concatenate([np.full(len(m), k, dtype=np.int64) for k, (m, _, _) in enumerate(flights)]),
        minute=np.concatenate([m for m, _, _ in flights]).astype(np.int64),
        latitude=np.concatenate([la for _, la, _ in flights]).astype(float),
        longitude=np.concatenate([lo for _, _, lo in flights]).astype(float),
        altitude=np.full(sum(len(m) for m, _, _ in flights), alt),
        names=tuple(f"F{k}" for k in range(len(flights))),
    )


def _equator(n: int = N, start: int = 0):
    k = np.arange(n + 1)
    return start + k, np.zeros(n + 1), k * STEP_DEG


def _meridian(n: int = N, start: int = 0):
    k = np.arange(n + 1)
    return start + k, -7.5 + k * STEP_DEG, np.full(n + 1, 7.5)


def _near_miss(n: int = N):
    """Eastbound like the equator flight, 0.3° (33 km) north of it at mid-path, 2° at the ends."""
    k = np.arange(n + 1)
    x = k * STEP_DEG
    return k, 0.3 + 1.7 * ((x - 7.5) / 7.5) ** 2, x


def _tilted(n: int = 300):
    """A great circle from (50N, 10W) to (45N, 50W), one point per minute at constant speed."""
    a = np.array(
        [
            np.cos(np.radians(50)) * np.cos(np.radians(-10)),
            np.cos(np.radians(50)) * np.sin(np.radians(-10)),
            np.sin(np.radians(50)),
        ]
    )
    b = np.array(
        [
            np.cos(np.radians(45)) * np.cos(np.radians(-50)),
            np.cos(np.radians(45)) * np.sin(np.radians(-50)),
            np.sin(np.radians(45)),
        ]
    )
    om = np.arccos(a @ b)
    f = np.arange(n + 1) / n
    p = (np.sin((1 - f) * om)[:, None] * a + np.sin(f * om)[:, None] * b) / np.sin(om)
    return np.arange(n + 1), np.degrees(np.arcsin(p[:, 2])), np.degrees(np.arctan2(p[:, 1], p[:, 0])), a, b


@pytest.fixture(scope="module")
def day():
    traj, _ = read_trajdata(DAY)
    c = cluster_conflicts(detect_raw_conflicts(traj, max_delay=18))
    # a component of about six flights (the shipped day's own, whichever it is)
    comp = min(components(c, num_flights=traj.num_flights), key=lambda k: (abs(k.num_flights - 6), k.index))
    return traj, comp


def test_theta_zero_is_bitwise_identity(day):
    traj, comp = day
    for f in comp.flights[:3]:
        sf = shape_trajectory(traj, f, 0.0)
        rows = traj.flight == f
        for got, want in (
            (sf.minute, traj.minute),
            (sf.latitude, traj.latitude),
            (sf.longitude, traj.longitude),
            (sf.altitude, traj.altitude),
        ):
            assert got.tobytes() == want[rows].tobytes()
        assert extra_minutes(traj, f, 0.0) == 0.0
    same = shaped_trajectories(traj, {f: 0.0 for f in comp.flights})
    assert same.fingerprint == traj.fingerprint
    # A non-zero shape does change the trajectory.
    assert shaped_trajectories(traj, {comp.flights[0]: 5.0}).fingerprint != traj.fingerprint


def test_tau_positive_symmetric_and_small_amplitude():
    traj = _traj([_equator()])
    length = np.radians(N * STEP_DEG) * R
    v = length / N
    for theta in (10.0, 30.0, 60.0):
        tp, tm = extra_minutes(traj, 0, theta), extra_minutes(traj, 0, -theta)
        assert tp > 0 and tm > 0
        assert tp == pytest.approx(tm, rel=1e-9)
        # Exact on the sphere: the offset curve of a great circle has ds² = cos²(w/R) du² + dw².
        w = theta * NM_KM
        exact, _ = quad(
            lambda u, w=w: np.sqrt(
                np.cos(w * np.sin(np.pi * u / length) / R) ** 2 + (w * np.pi / length * np.cos(np.pi * u / length)) ** 2
            ),
            0,
            length,
        )
        assert tp == pytest.approx((exact - length) / v, rel=1e-4)
        assert extra_minutes(traj, 0, theta, speed="constant") == pytest.approx(tp, rel=1e-9)
        flat = (np.pi * w) ** 2 / (4 * length * v)
        assert tp == pytest.approx(flat, rel=0.03)
    # The cruise lasts round(N + τ) minutes: one more sample once τ ≥ 0.5 min.
    assert len(shape_trajectory(traj, 0, 60.0).minute) == N + 1 + round(extra_minutes(traj, 0, 60.0))


def test_tau_on_a_curved_track_has_a_first_order_part():
    # Eastbound along the parallel 50N (a small circle, turning left): the right is south, where
    # parallels are longer, so τ(θ) > τ(−θ). Exact: ds² = dw² + (cos(φ0 − w/R)/cos φ0)² du².
    phi0, n = np.radians(50.0), 150
    k = np.arange(n + 1)
    traj = _traj([(k, np.full(n + 1, 50.0), k * 0.2)])
    length = np.radians(n * 0.2) * np.cos(phi0) * R
    v = length / n
    for theta in (30.0, -30.0, 60.0, -60.0):
        w = theta * NM_KM

        def ds(u, w=w):
            off = w * np.sin(np.pi * u / length)
            return np.sqrt(
                (w * np.pi / length * np.cos(np.pi * u / length)) ** 2 + (np.cos(phi0 - off / R) / np.cos(phi0)) ** 2
            )

        exact = (quad(ds, 0, length, limit=200)[0] - length) / v
        assert extra_minutes(traj, 0, theta) == pytest.approx(exact, rel=2e-3, abs=2e-3)
    assert extra_minutes(traj, 0, 30.0) > 0 > extra_minutes(traj, 0, -30.0)
    even = even_extra_minutes(traj, 0, 30.0)
    assert even == pytest.approx(0.5 * (extra_minutes(traj, 0, 30.0) + extra_minutes(traj, 0, -30.0)))
    assert 0 < even < extra_minutes(traj, 0, 30.0)


def test_endpoints_fixed_offset_is_the_sine_and_signed():
    m, lat, lon, a, b = _tilted()
    traj = _traj([(m, lat, lon)])
    n = np.cross(a, b)
    n /= np.linalg.norm(n)
    length = np.arccos(a @ b) * R
    for theta in (40.0, -40.0):
        sf = shape_trajectory(traj, 0, theta)
        p = np.column_stack(
            (
                np.cos(np.radians(sf.latitude)) * np.cos(np.radians(sf.longitude)),
                np.cos(np.radians(sf.latitude)) * np.sin(np.radians(sf.longitude)),
                np.sin(np.radians(sf.latitude)),
            )
        )
        assert great_circle_km(sf.latitude[0], sf.longitude[0], lat[0], lon[0]) < 1e-6
        # The last sample is at minute round(T'), T' = N + τ: short of the fixed endpoint by
        # (T' − round(T')) minutes of flight at v (the offset is nil there).
        short = len(m) - 1 + extra_minutes(traj, 0, theta) - (len(sf.minute) - 1)
        assert 0 < short < 0.5
        assert great_circle_km(sf.latitude[-1], sf.longitude[-1], lat[-1], lon[-1]) == pytest.approx(
            short * length / (len(m) - 1), rel=1e-3
        )
        # Right of the direction a → b is −n; along-track position from the foot on the circle.
        right_km = -np.arcsin(p @ n) * R
        foot = p - (p @ n)[:, None] * n
        along = np.arctan2(np.linalg.norm(np.cross(a, foot), axis=1), foot @ a) * R
        np.testing.assert_allclose(right_km, theta * NM_KM * np.sin(np.pi * along / length), atol=1e-3)
        top = int(np.argmax(np.abs(right_km)))
        assert abs(along[top] - length / 2) < 10.0
        assert abs(right_km[top]) == pytest.approx(abs(theta) * NM_KM, rel=1e-3)
        mid = len(m) // 2
        assert great_circle_km(sf.latitude[mid], sf.longitude[mid], lat[mid], lon[mid]) == pytest.approx(
            abs(theta) * NM_KM, rel=2e-3
        )
    # Eastbound along the equator, the right is south.
    assert shape_trajectory(_traj([_equator()]), 0, 20.0).latitude[N // 2] < -0.3


def _brute_min_km(p: tuple, q: tuple, window: int) -> float:
    """Smallest distance between points of two (minute, lat, lon) flights less than `window` apart."""
    (ms, la, lo), (mt, lb, lb_lon) = p, q
    close = np.abs(ms[:, None] - mt[None, :]) < window
    d = great_circle_km(la[:, None], lo[:, None], lb[None, :], lb_lon[None, :])
    return float(d[close].min())


def test_pair_conflicts_crossing_and_near_miss():
    traj = _traj([_equator(), _meridian(), _near_miss()])
    c = cluster_conflicts(detect_raw_conflicts(traj, max_delay=6))
    for i, j in ((0, 1), (0, 2), (1, 2)):
        want = [
            (lo, hi)
            for a, b, lo, hi in zip(c.i.tolist(), c.j.tolist(), c.delta_min.tolist(), c.delta_max.tolist())
            if (a, b) == (i, j)
        ]
        assert pair_conflicts(traj, i, j, 0.0, 0.0, max_delay=6) == want
    # The crossing at minute 50 of both: a point conflict around Δ = 0.
    assert any(lo <= 0 <= hi for lo, hi in pair_conflicts(traj, 0, 1, 0.0, 0.0, max_delay=6))
    # Near miss: 33 km apart at mid-path. Moving flight 0 right (south) and flight 2 left (north)
    # opens the gap to 33 + 2·74 km; the same sign moves both south and keeps it.
    window = 18 + DELTA_T_MIN

    def shaped(f, th):
        sf = shape_trajectory(traj, f, th)
        return sf.minute, sf.latitude, sf.longitude

    assert _brute_min_km(shaped(0, 40.0), shaped(2, -40.0), window) > DELTA_X_KM
    assert _brute_min_km(shaped(0, 40.0), shaped(2, 40.0), window) < DELTA_X_KM
    assert pair_conflicts(traj, 0, 2, 0.0, 0.0, max_delay=18) != []
    assert pair_conflicts(traj, 0, 2, 40.0, -40.0, max_delay=18) == []
    assert pair_conflicts(traj, 0, 2, 40.0, 40.0, max_delay=18) != []
    with pytest.raises(ValueError):
        pair_conflicts(traj, 2, 0, 0.0, 0.0, max_delay=6)


def test_global_table_equals_pairwise_and_original_instance(day):
    traj, comp = day
    thetas = [-60.0, 0.0, 60.0]
    grid = DelayGrid(delay_step=6, max_delay=18)
    table = global_conflict_table(traj, comp.flights, thetas, grid, max_delay=18)
    want: dict = {}
    for i, j in itertools.combinations(comp.flights, 2):
        for phi, psi in itertools.product(range(3), repeat=2):
            cells = set()
            for lo, hi in pair_conflicts(traj, i, j, thetas[phi], thetas[psi], max_delay=18):
                cells.update(grid.forbidden_pairs(-DELTA_T_MIN - hi + 1, DELTA_T_MIN - lo - 1))
            if cells:
                want[(i, j, phi, psi)] = tuple(sorted(cells))
    assert table.forbidden == want
    assert table.pairs == tuple(sorted({(k[0], k[1]) for k in want}))
    # At θ = 0 for both, the table is the original instance on the grid.
    inst = comp.instance
    orig: dict = {}
    for (i, j), (lo, hi) in zip(inst.conflicts, inst.forbidden_differences()):
        orig.setdefault((i, j), set()).update(grid.forbidden_pairs(lo, hi))
    at_zero = {(k[0], k[1]): set(v) for k, v in table.forbidden.items() if k[2:] == (1, 1)}
    assert at_zero == {k: v for k, v in orig.items() if v}
    f = comp.flights[0]
    assert table.tau[(f, 1)] == 0.0
    assert table.tau[(f, 2)] == extra_minutes(traj, f, 60.0)
    assert table.tau_even[(f, 2)] == pytest.approx(even_extra_minutes(traj, f, 60.0))
    # A subset of pairs gives the subset of the table.
    some = table.pairs[:2]
    sub = global_conflict_table(traj, comp.flights, thetas, grid, max_delay=18, pairs=some)
    assert sub.forbidden == {k: v for k, v in want.items() if (k[0], k[1]) in some}
    with pytest.raises(ValueError):
        global_conflict_table(traj, comp.flights, thetas, grid, max_delay=12)


def test_check_conflict_free_agrees_with_instance_rule(day):
    traj, comp = day
    inst = comp.instance
    bands: dict = {}
    for (i, j), band in zip(inst.conflicts, inst.forbidden_differences()):
        bands.setdefault((i, j), []).append(band)
    for (i, j), bs in bands.items():
        for d in range(-18, 19):
            delays = {i: max(d, 0), j: max(-d, 0)}
            real = any(lo <= d <= hi for lo, hi in bs)
            assert bool(check_conflict_free(traj, delays, {}, [i, j])) == real, (i, j, d)
    rng = np.random.default_rng(7)
    for _ in range(8):
        delays = {f: int(x) for f, x in zip(comp.flights, rng.choice([0, 6, 12, 18], size=6))}
        assert (check_conflict_free(traj, delays, {}, comp.flights) == []) == inst.is_conflict_free(delays)


def test_check_conflict_free_with_shapes_agrees_with_table(day):
    traj, comp = day
    thetas = [-60.0, 0.0, 60.0]
    grid = DelayGrid(delay_step=6, max_delay=18)
    table = global_conflict_table(traj, comp.flights, thetas, grid, max_delay=18)
    rng = np.random.default_rng(3)
    picked: dict[bool, list] = {True: [], False: []}
    for _ in range(3000):
        a = {f: int(x) for f, x in zip(comp.flights, rng.integers(0, 4, size=6))}
        s = {f: int(x) for f, x in zip(comp.flights, rng.integers(0, 3, size=6))}
        by_table = any(
            table.is_forbidden(i, j, s[i], s[j], a[i], a[j]) for i, j in itertools.combinations(comp.flights, 2)
        )
        if len(picked[by_table]) < 6:
            picked[by_table].append((a, s))
    assert len(picked[False]) >= 3 and len(picked[True]) == 6
    for by_table, configs in picked.items():
        for a, s in configs:
            real = check_conflict_free(traj, {f: 6 * a[f] for f in a}, {f: thetas[s[f]] for f in s}, comp.flights)
            assert bool(real) == by_table, (a, s)


def test_near_miss_is_resolved_by_opposite_shapes():
    traj = _traj([_equator(), _near_miss()])
    assert check_conflict_free(traj, {}, {}, [0, 1]) != []
    assert check_conflict_free(traj, {}, {0: 40.0, 1: -40.0}, [0, 1]) == []
    # A delay far beyond the parallel stretch also separates them.
    assert check_conflict_free(traj, {1: 80}, {}, [0, 1]) == []
