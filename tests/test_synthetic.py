"""The synthetic North Atlantic day: physics, schedule, format conventions, determinism."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from atmexp.data.airports import AIRPORTS, CITY_PAIRS
from atmexp.data.geodesy import from_unit, great_circle_km, to_unit
from atmexp.data.routing import RouteGrid, WindGraph, cumulative_times_s, resample_polyline
from atmexp.data.synthetic import (
    DEFAULT_SEED,
    SyntheticDayParams,
    allocate,
    generate_day,
    isa_speed_of_sound_ms,
    offset_route,
    route_graph,
    schedule,
)
from atmexp.data.wind import JetStream, ground_speed

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "data" / "synthetic_nat_day.trajdata.gz"
NA = {c for c, a in AIRPORTS.items() if a.region == "NA"}


@pytest.fixture(scope="module")
def default_graph() -> WindGraph:
    """One routing graph for the module: routes are cached in it, so each is relaxed once."""
    return route_graph(SyntheticDayParams())


@pytest.fixture(scope="module")
def small_params() -> SyntheticDayParams:
    return SyntheticDayParams(num_flights=30)


@pytest.fixture(scope="module")
def small_day(small_params):
    # A fresh graph here, a shared one below: the route cache must not change a single bit.
    return generate_day(small_params, seed=7)


def test_airports_are_sane():
    codes = [a.code for a in AIRPORTS.values()]
    assert len(codes) == len(set(codes)) >= 40
    for a in AIRPORTS.values():
        assert len(a.code) == 3 and a.code.isupper()
        if a.region == "NA":
            assert 24 < a.latitude < 55 and -125 < a.longitude < -60 and -8 <= a.utc_offset_h <= -3
        else:
            assert a.region == "EU"
            assert 36 < a.latitude < 66 and -25 < a.longitude < 20 and 0 <= a.utc_offset_h <= 2
    # A spot check against published coordinates (JFK 40.64 N 73.78 W, LHR 51.47 N 0.45 W).
    assert great_circle_km(
        AIRPORTS["JFK"].latitude, AIRPORTS["JFK"].longitude, AIRPORTS["LHR"].latitude, AIRPORTS["LHR"].longitude
    ) == pytest.approx(5540, abs=20)
    pairs = [(a, b) for a, b, _ in CITY_PAIRS]
    assert len(pairs) == len(set(pairs))
    assert all(w > 0 for _, _, w in CITY_PAIRS)


def test_allocate_sums_and_is_proportional():
    w = np.array([12.0, 5.0, 3.0, 1.0])
    n = allocate(w, 100)
    assert n.sum() == 100
    assert np.all(np.abs(n - w / w.sum() * 100) < 1)


def test_same_seed_same_bits_other_seed_other_day(small_params, small_day, default_graph):
    again = generate_day(small_params, seed=7, graph=default_graph)
    assert again.fingerprint == small_day.fingerprint
    assert again.names == small_day.names
    other = generate_day(small_params, seed=8, graph=default_graph)
    assert other.fingerprint != small_day.fingerprint


def test_flights_numbered_in_order_with_unique_readable_names(small_day):
    f = small_day.flight
    assert small_day.num_flights == 30
    assert np.all(np.diff(f) >= 0) and f[0] == 0 and f[-1] == 29
    assert len(set(small_day.names)) == 30
    for name in small_day.names:
        callsign, route = name.split("_")
        o, d = route.split("-")
        assert o in AIRPORTS and d in AIRPORTS and callsign[:3].isalpha() and callsign[3:].isdigit()


def test_one_point_per_minute_constant_level(small_day):
    for k in range(small_day.num_flights):
        m = small_day.flight == k
        minutes = small_day.minute[m]
        assert np.all(np.diff(minutes) == 1), "one point per integer minute, no gaps"
        assert len(minutes) > 120, "a trans-Atlantic cruise lasts hours"
        alt = small_day.altitude[m]
        assert np.all(alt == alt[0])
        assert alt[0] % 1000 == 0 and 30000 <= alt[0] <= 45000
    assert np.all(np.abs(small_day.latitude) <= 90) and np.all(np.abs(small_day.longitude) <= 180)


def test_schedule_has_the_two_banks():
    plans = schedule(SyntheticDayParams(), seed=DEFAULT_SEED)
    assert len(plans) == 984
    airline = [p for p in plans if p.flight_level < 410]
    east = [p for p in airline if p.eastbound]
    west = [p for p in airline if not p.eastbound]
    assert abs(len(east) - len(west)) <= 1
    assert all(p.origin in NA for p in east) and all(p.origin not in NA for p in west)

    def local_h(p):
        return (p.departure_min / 60.0 + AIRPORTS[p.origin].utc_offset_h) % 24.0

    east_h = np.array([local_h(p) for p in east])
    west_h = np.array([local_h(p) for p in west])
    # Eastbound: the evening bank out of North America (most flights within three hours of the
    # peak; the shoulders reach into the afternoon and the night).
    assert 18.0 < np.median(east_h) < 22.0 and np.mean((east_h > 17) & (east_h < 23)) > 0.6
    # Westbound: the morning / midday bank out of Europe.
    assert 8.0 < np.median(west_h) < 13.0 and np.mean((west_h > 6) & (west_h < 14)) > 0.6
    # The banks are sharp: far more departures in the peak hour than in an hour three hours off.
    peak = np.median(east_h)
    assert np.sum(np.abs(east_h - peak) < 0.5) > 3 * np.sum(np.abs(east_h - peak - 3) < 0.5)
    # On the day's UTC clock the eastbound bank runs across midnight, after the westbound one.
    assert np.median([p.departure_min for p in east]) > np.median([p.departure_min for p in west]) + 360
    assert max(p.departure_min for p in east) > 1440


def test_ground_speed_follows_the_wind_triangle(default_graph):
    """Each flight flies at one true airspeed; its minute-by-minute ground speed is what the wind
    triangle gives for that airspeed along its track."""
    params = SyntheticDayParams(num_flights=8)
    day = generate_day(params, seed=3, graph=default_graph)
    plans = schedule(params, seed=3)
    for k, plan in enumerate(plans):
        m = day.flight == k
        lat, lon = day.latitude[m], day.longitude[m]
        a, b = to_unit(lat[:-1], lon[:-1]), to_unit(lat[1:], lon[1:])
        gs_obs = np.arccos(np.clip((a * b).sum(1), -1, 1)) * 6371.21e3 / 60.0
        tas = plan.mach * float(isa_speed_of_sound_ms(100.0 * plan.flight_level))
        mid_lat, mid_lon = from_unit(a + b)
        d = b - a
        lo = np.radians(mid_lon)
        la = np.radians(mid_lat)
        east = -d[:, 0] * np.sin(lo) + d[:, 1] * np.cos(lo)
        north = -np.sin(la) * (d[:, 0] * np.cos(lo) + d[:, 1] * np.sin(lo)) + np.cos(la) * d[:, 2]
        course = np.degrees(np.arctan2(east, north))
        u, v = params.jet.wind(mid_lat, mid_lon)
        gs = ground_speed(tas, course, u, v)
        assert np.median(np.abs(gs_obs / gs - 1)) < 0.01


def _great_circle_route(o: str, d: str) -> np.ndarray:
    a, b = AIRPORTS[o], AIRPORTS[d]
    pts = to_unit(np.array([a.latitude, b.latitude]), np.array([a.longitude, b.longitude]))
    # Slerp: many points on the great circle.
    w = np.arccos(np.clip(pts[0] @ pts[1], -1, 1))
    f = np.linspace(0, 1, 600)[:, None]
    gc = (np.sin((1 - f) * w) * pts[0] + np.sin(f * w) * pts[1]) / np.sin(w)
    return resample_polyline(gc, spacing_km=10.0)


@pytest.fixture(scope="module")
def narrow_jet_graph() -> WindGraph:
    """A classic narrow winter-like jet (80 m/s Gaussian, σ = 4°), where the optimum must visibly
    leave the great circle to ride it."""
    jet = JetStream(max_speed_ms=80.0, half_width_deg=4.0, profile_exponent=2.0, axis_lat_deg=47.0)
    codes = ("JFK", "LHR", "ORD", "FRA", "YYZ", "CDG")
    coords = {c: (AIRPORTS[c].latitude, AIRPORTS[c].longitude) for c in codes}
    return WindGraph(RouteGrid(), jet, tas_ms=250.0, airports=coords)


def _axis_distance(jet: JetStream, xyz: np.ndarray) -> float:
    lat, lon = from_unit(xyz)
    ocean = (lon > -60) & (lon < -15)
    return float(np.mean(np.abs(lat[ocean] - jet.axis_lat(lon[ocean]))))


@pytest.mark.parametrize("o, d", [("JFK", "LHR"), ("ORD", "FRA"), ("YYZ", "CDG")])
def test_wind_optimal_routes_beat_the_great_circle_and_ride_the_jet(narrow_jet_graph, default_graph, o, d):
    for graph, gain in ((narrow_jet_graph, 0.99), (default_graph, 1.0)):
        jet, tas = graph.wind, graph.tas_ms
        east = graph.route(o, d)
        gc = _great_circle_route(o, d)
        t_east = cumulative_times_s(east, tas_ms=tas, wind=jet)[-1]
        t_gc = cumulative_times_s(gc, tas_ms=tas, wind=jet)[-1]
        # Under the narrow jet the optimum is clearly faster; under the default broad jet belt
        # the great circle already lies in it, and the optimum is still never slower.
        assert t_east < t_gc * gain
        west = graph.route(d, o)
        t_west = cumulative_times_s(west, tas_ms=tas, wind=jet)[-1]
        t_gc_w = cumulative_times_s(gc[::-1], tas_ms=tas, wind=jet)[-1]
        assert t_west <= t_gc_w * 1.001
        assert t_west > t_east, "headwinds make the westbound crossing longer"
    # Eastbound rides the narrow jet: nearer its axis over the ocean than the great circle is;
    # westbound keeps away from it.
    jet = narrow_jet_graph.wind
    assert _axis_distance(jet, narrow_jet_graph.route(o, d)) < _axis_distance(jet, _great_circle_route(o, d))
    assert _axis_distance(jet, narrow_jet_graph.route(d, o)) > _axis_distance(jet, narrow_jet_graph.route(o, d))


def test_no_wind_route_is_the_great_circle():
    calm = JetStream(max_speed_ms=0.0, background_ms=0.0)
    coords = {c: (AIRPORTS[c].latitude, AIRPORTS[c].longitude) for c in ("JFK", "LHR")}
    g = WindGraph(RouteGrid(), calm, tas_ms=250.0, airports=coords)
    r = g.route("JFK", "LHR")
    length = np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1)) * 6371.21
    assert length == pytest.approx(great_circle_km(40.6413, -73.7781, 51.47, -0.4543), rel=0.003)


def test_wind_field_is_a_jet():
    jet = JetStream()
    lon = np.linspace(-80, 0, 9)
    u_core, _ = jet.wind(jet.axis_lat(lon), lon)
    u_far, _ = jet.wind(jet.axis_lat(lon) + 3 * jet.half_width_deg, lon)
    assert np.all(u_core > jet.max_speed_ms * 0.9) and np.all(u_far < jet.background_ms + 1.0)
    assert float(ground_speed(250.0, 0.0, 0.0, 260.0)) > 0  # tailwind from the south
    assert np.isnan(ground_speed(250.0, 0.0, 260.0, 0.0))  # crosswind beyond the airspeed


def test_route_offset_is_lateral_and_tapers_to_the_airports(default_graph):
    xyz = default_graph.route("JFK", "LHR")
    moved = offset_route(xyz, 20.0, taper_km=1500.0)
    # Same endpoints; full 20 km sideways shift in the middle (to the left of an eastbound track:
    # north); the route length barely changes.
    assert np.allclose(moved[0], xyz[0]) and np.allclose(moved[-1], xyz[-1])
    mid = len(xyz) // 2
    lat0, _ = from_unit(xyz[mid])
    lat1, _ = from_unit(moved[mid])
    assert np.arccos(np.clip(moved[mid] @ xyz[mid], -1, 1)) * 6371.21 == pytest.approx(20.0, rel=1e-3)
    assert lat1 > lat0
    length = lambda r: np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1)) * 6371.21  # noqa: E731
    assert length(moved) == pytest.approx(length(xyz), rel=0.002)
    plans = schedule(SyntheticDayParams(), seed=DEFAULT_SEED)
    offs = np.array([p.route_offset_km for p in plans])
    sd = SyntheticDayParams().route_offset_sd_km
    assert 0.8 * sd < offs.std() < 1.2 * sd and np.all(np.abs(offs) < 6 * sd)
    no_offsets = schedule(SyntheticDayParams(route_offset_sd_km=0.0), seed=DEFAULT_SEED)
    assert all(p.route_offset_km == 0.0 for p in no_offsets)


@pytest.mark.slow
def test_shipped_day_regenerates_bit_for_bit(tmp_path):
    from atmexp.data.trajdata import write_trajdata

    assert SHIPPED.exists(), "data/synthetic_nat_day.trajdata.gz is shipped"
    assert SHIPPED.stat().st_size < 20 * 2**20
    day = generate_day(SyntheticDayParams(), seed=DEFAULT_SEED)
    assert day.num_flights == 984
    out = tmp_path / "day.trajdata.gz"
    write_trajdata(day, out)
    sha = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()  # noqa: E731
    assert sha(out) == sha(SHIPPED)
