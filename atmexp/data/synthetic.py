r"""A synthetic day of wind-optimal North Atlantic flights, calibrated to the study's statistics.

The study's day (984 wind-optimal trans-Atlantic flights, 29 July 2012, cruise phase only,
constant altitude and speed per flight) is not public. This module builds a day with the same
physics, so that the conflict graph it produces has the same structure:

1. **Traffic.** Real city pairs between North American and European airports
   (:mod:`atmexp.data.airports`), each flown in both directions, the day's flights shared out
   among them in proportion to their daily frequencies (largest remainders, so no sampling noise).
2. **Schedule.** Two banks, as on the real North Atlantic: eastbound flights leave North America
   in the local evening (and land in Europe the next morning), westbound flights leave Europe in the
   local morning. A departure time is the bank's local time plus a Gaussian offset, turned into UTC
   with the origin's offset; a bank has a sharp peak (spread ``*_departure_spread_min``, as hub
   slots are), and a share ``off_bank_fraction`` of the airline flights leaves at any local time
   of the working day (daylight eastbound flights, afternoon westbound ones). The
   clock is integer minutes since 00:00 UTC of the day; eastbound departures fall around and after
   midnight UTC, so minutes beyond 1440 occur. A small share of business jets (``bizjet_*``) flies
   at any time of day, above the airline levels.
3. **Level and speed.** A constant flight level per flight, drawn from per-direction weights over
   1000 ft steps (a bell around FL340). The bank flights cross the ocean in the hours of their
   direction's organised track system, on which every level is used in the direction of the
   tracks, so they draw from all the weights. The off-bank flights cross outside those hours,
   where the ICAO semicircular rule holds: eastbound at odd levels (FL330, FL350, …), westbound at
   even ones (``off_bank_levels``). A constant Mach number per flight, from which the true
   airspeed follows at the level's ISA temperature: :math:`V = M \sqrt{γ R T(h)}`,
   :math:`T = 288.15 - 0.0065 h` K below 11 km and 216.65 K above.
4. **Wind-optimal routes.** The minimum-time path of each city pair and direction through a
   static meandering jet (:mod:`atmexp.data.wind`), found by Dijkstra on a wind-weighted
   latitude/longitude graph, then smoothed and relaxed to the continuous optimum
   (:mod:`atmexp.data.routing`). Eastbound routes ride the broad jet core; westbound routes dodge
   it to the north or south. Flights of one city pair share the route; each flies it at its own
   airspeed (the optimum moves little with V), and its ground speed follows from the wind triangle.
   Each flight flies the shared route shifted sideways by its own small offset (Gaussian,
   ``route_offset_sd_km``), rising smoothly from zero at the airports to its full value over the
   ocean (``route_offset_taper_km``): the flight-to-flight spread of real oceanic routes. It
   shortens the parallel overlaps of same-pair flights (fewer raw point conflicts per clustered
   conflict) and moves a few pairs apart altogether.
5. **Cruise phase.** Each flight's trajectory is the part of its route between the top of climb
   (``climb_km`` after the origin, reached ``climb_min`` minutes after departure) and the top of
   descent (``descent_km`` before the destination), sampled at every integer minute of the clock,
   at the flight's constant level. Climb and descent are left out as in the study's data set.

How its parameters were chosen, one mechanism at a time: ``docs/synthetic-day.md``.

Everything random comes from one ``numpy.random.Generator`` seeded by ``seed``: same parameters
and seed give bit-identical arrays, on any x86-64 CPU (the transcendentals are the C library's,
:mod:`atmexp.data.libm`, and the route relaxation uses no BLAS, :func:`atmexp.data.routing.relax_route`).

>>> traj = generate_day(SyntheticDayParams(num_flights=6), seed=1)
>>> traj.num_flights
6
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from atmexp.data import geodesy, libm
from atmexp.data.airports import AIRPORTS, CITY_PAIRS
from atmexp.data.routing import RouteGrid, WindGraph, cumulative_km, cumulative_times_s, positions_at
from atmexp.data.trajectories import Trajectories
from atmexp.data.wind import JetStream
from atmexp.errors import not_allowed
from atmexp.standards import EARTH_RADIUS_KM

FT_M = 0.3048


def gaussian_levels(centre: float, sd: float) -> tuple[tuple[int, float], ...]:
    """(flight level, weight) for FL300-FL400, weight exp(−½((FL − centre)/sd)²) to 4 decimals,
    levels below 0.01 left out.

    >>> gaussian_levels(340, 5)
    ((330, 0.1353), (340, 1.0), (350, 0.1353))
    """
    out = ((fl, round(float(np.exp(-0.5 * ((fl - centre) / sd) ** 2)), 4)) for fl in range(300, 410, 10))
    return tuple((fl, w) for fl, w in out if w > 0.01)

BIZJET_CARRIERS: tuple[str, ...] = ("EJA", "NJE", "VJT")
"""NetJets (US), NetJets Europe, VistaJet: names for the business-jet flights."""
DEFAULT_SEED = 20120729
"""The study's day, 29 July 2012, as a seed."""


def isa_speed_of_sound_ms(altitude_ft: float | np.ndarray) -> np.ndarray:
    """Speed of sound (m/s) in the ISA atmosphere; the tropopause is at 11 km."""
    h = np.asarray(altitude_ft, dtype=float) * FT_M
    t = np.where(h < 11000.0, 288.15 - 0.0065 * h, 216.65)
    return np.sqrt(1.4 * 287.053 * t)


@dataclass(frozen=True)
class SyntheticDayParams:
    """All the knobs of the synthetic day. Times in minutes or local hours, levels in hundreds of ft."""

    num_flights: int = 984
    eastbound_fraction: float = 0.5
    # Schedule banks (local time at the origin airport).
    east_departure_local_h: float = 20.57
    """Eastbound bank centre: evening departures from North America."""
    east_departure_spread_min: float = 52.9
    west_departure_local_h: float = 9.11
    """Westbound bank centre: morning departures from Europe."""
    west_departure_spread_min: float = 38.9
    spread_clip_sigma: float = 2.5
    """Departure offsets are clipped at this many spreads (a bank has an end)."""
    off_bank_fraction: float = 0.277
    """Share of airline flights outside the banks (daylight eastbound flights, afternoon and
    evening westbound ones), with local departure times uniform in ``off_bank_local_h``."""
    off_bank_local_h: tuple[float, float] = (8.0, 23.0)
    """Local departure window of the off-bank flights: the airports' day, from the end of the
    morning's long-haul arrivals' peak to the night curfews."""
    off_bank_levels: str = "semicircular"
    """Levels of the off-bank flights: ``"any"`` (their direction's weights, as the bank
    flights), or ``"semicircular"``: they cross the ocean outside the hours of their direction's
    organised tracks, where the ICAO semicircular rule holds, eastbound at odd levels (FL330,
    FL350, …) and westbound at even ones, drawn by the same weights restricted to those levels."""
    pair_weight_exponent: float = 1.048
    """Traffic share ∝ weight**exponent: >1 concentrates traffic on the trunk routes."""
    # Levels: (flight level, weight) per direction, a bell over the cruise levels of long-haul
    # twins at trans-Atlantic weights, its centre and spread fitted to the calibration targets
    # (docs/calibration.md): eastbound mostly FL330-FL340, westbound spread wider. The bank flights
    # use every level, the off-bank ones only their direction's (``off_bank_levels``).
    east_levels: tuple[tuple[int, float], ...] = gaussian_levels(337.6, 10.2)
    west_levels: tuple[tuple[int, float], ...] = gaussian_levels(339.8, 15.0)
    # Business aviation: unscheduled, any time of day, above the airline levels.
    bizjet_fraction: float = 0.01
    """Share of the day's flights that are business jets (both directions, equally)."""
    bizjet_levels: tuple[tuple[int, float], ...] = ((410, 1.0), (430, 1.0), (450, 1.0))
    bizjet_departure_window_h: tuple[float, float] = (0.0, 24.0)
    """Business-jet departures are uniform in this UTC window."""
    # Speed: Mach per flight.
    mach_mean: float = 0.84
    mach_sd: float = 0.0346
    """The spread of the fleet mix (767/A330 near M 0.80, 777/787 at 0.84-0.85, 747/A380 at 0.85-0.86)
    and of the airlines' cost indices."""
    mach_min: float = 0.76
    mach_max: float = 0.92
    # Cruise phase.
    climb_km: float = 180.0
    climb_min: int = 20
    descent_km: float = 200.0
    # Per-flight route diversity.
    route_offset_sd_km: float = 25.7
    """Standard deviation of each flight's lateral offset from its city pair's wind-optimal route
    (positive to the left of the track), reached ``route_offset_taper_km`` after the origin and
    kept until as far before the destination. Flights of one city pair are not all planned on one
    line: each is optimised against its own forecast, weight and cost index, and oceanic
    clearances put them on tracks about 1° (60 NM) apart; 15 km is a small share of that spacing,
    so most same-pair, same-level flights still share their airspace, but for a shorter stretch."""
    route_offset_taper_km: float = 1500.0
    """The offset grows (sin²) over this distance from each end: flights out of one airport share
    the departure and arrival structure over land and spread out over the ocean."""
    # Wind and routing.
    jet: JetStream = field(default_factory=JetStream)
    """A broad, flat-topped summer jet belt: 60 m/s (+8 background) across 44-58 N at its axis."""
    grid: RouteGrid = field(default_factory=RouteGrid)
    route_tas_ms: float = 250.0
    """Airspeed the routes are optimised for (M 0.84 at FL350)."""

    def replace(self, **changes) -> SyntheticDayParams:
        return replace(self, **changes)


@dataclass(frozen=True)
class FlightPlan:
    """One scheduled flight before its trajectory is sampled."""

    name: str
    origin: str
    dest: str
    eastbound: bool
    departure_min: int
    flight_level: int
    mach: float
    route_offset_km: float = 0.0


def allocate(weights: np.ndarray, total: int) -> np.ndarray:
    """Integer counts summing to ``total`` in proportion to ``weights`` (largest remainders).

    >>> allocate(np.array([1.0, 1.0, 2.0]), 5).tolist()
    [1, 1, 3]
    """
    q = weights / weights.sum() * total
    n = np.floor(q).astype(int)
    rest = total - n.sum()
    # Ties go to the earlier entry (stable sort), which keeps the result deterministic.
    order = np.argsort(-(q - n), kind="stable")
    n[order[:rest]] += 1
    return n


def _levels(spec: tuple[tuple[int, float], ...], rng: np.random.Generator, n: int) -> np.ndarray:
    fl = np.array([f for f, _ in spec], dtype=int)
    w = np.array([w for _, w in spec], dtype=float)
    return fl[rng.choice(len(fl), size=n, p=w / w.sum())]


def schedule(params: SyntheticDayParams, *, seed: int) -> list[FlightPlan]:
    """The day's flight plans, sorted by (departure, name); flight numbers follow that order."""
    rng = np.random.default_rng(seed)
    w = libm.power(np.array([wt for _, _, wt in CITY_PAIRS], dtype=float), params.pair_weight_exponent)
    n_biz = int(round(params.num_flights * params.bizjet_fraction))
    n_airline = params.num_flights - n_biz
    n_east = int(round(n_airline * params.eastbound_fraction))
    counts = {True: allocate(w, n_east), False: allocate(w, n_airline - n_east)}
    plans, off_bank = [], []
    for eastbound in (True, False):
        legs = [(na, eu) if eastbound else (eu, na)
                for (na, eu, _), c in zip(CITY_PAIRS, counts[eastbound]) for _ in range(c)]
        n = len(legs)
        if eastbound:
            local_h, spread = params.east_departure_local_h, params.east_departure_spread_min
            levels = _levels(params.east_levels, rng, n)
        else:
            local_h, spread = params.west_departure_local_h, params.west_departure_spread_min
            levels = _levels(params.west_levels, rng, n)
        clip = params.spread_clip_sigma
        offset = np.clip(rng.standard_normal(n), -clip, clip) * spread
        # Fixed-size draws: the stream that follows (Mach, carriers, ...) does not depend on how
        # many flights fall off the bank, so a knob moves the day smoothly instead of reshuffling it.
        off = rng.random(n) < params.off_bank_fraction
        local = np.where(off, rng.uniform(*params.off_bank_local_h, size=n), local_h)
        offset[off] = 0.0
        mach = np.clip(params.mach_mean + params.mach_sd * rng.standard_normal(n), params.mach_min, params.mach_max)
        carrier_pick = rng.random(n)
        for k, (o, d) in enumerate(legs):
            utc = AIRPORTS[o].utc_offset_h
            dep = int(np.rint(60.0 * (local[k] - utc) + offset[k]))
            carriers = AIRPORTS[o].carriers + AIRPORTS[d].carriers
            carrier = carriers[int(carrier_pick[k] * len(carriers))]
            plans.append(FlightPlan(carrier, o, d, eastbound, dep, int(levels[k]), round(float(mach[k]), 4)))
            off_bank.append(bool(off[k]))
    # Business jets: a city pair drawn uniformly (their demand does not follow the airlines'),
    # a uniform departure time, a high level.
    pair = rng.integers(len(CITY_PAIRS), size=n_biz)
    east = rng.random(n_biz) < 0.5
    lo_h, hi_h = params.bizjet_departure_window_h
    dep = np.rint(60.0 * rng.uniform(lo_h, hi_h, size=n_biz)).astype(int)
    levels = _levels(params.bizjet_levels, rng, n_biz)
    mach = np.clip(params.mach_mean + params.mach_sd * rng.standard_normal(n_biz), params.mach_min, params.mach_max)
    carrier = rng.integers(len(BIZJET_CARRIERS), size=n_biz)
    for k in range(n_biz):
        na, eu, _ = CITY_PAIRS[pair[k]]
        o, d = (na, eu) if east[k] else (eu, na)
        plans.append(FlightPlan(BIZJET_CARRIERS[carrier[k]], o, d, bool(east[k]), int(dep[k]), int(levels[k]),
                                round(float(mach[k]), 4)))
    # Lateral route offsets: drawn last (one per flight, in the order built above), so a day
    # without them keeps every other draw.
    if params.route_offset_sd_km > 0:
        offs = params.route_offset_sd_km * rng.standard_normal(len(plans))
        plans = [replace(p, route_offset_km=round(float(o), 3)) for p, o in zip(plans, offs)]
    if params.off_bank_levels == "semicircular":
        # after every other draw, so that the rest of the day is the day with "any"
        pick = rng.random(len(off_bank))
        for k, off in enumerate(off_bank):
            if off:
                spec = params.east_levels if plans[k].eastbound else params.west_levels
                allowed = [(fl, w) for fl, w in spec if (fl // 10) % 2 == (1 if plans[k].eastbound else 0)]
                fl = np.array([f for f, _ in allowed])
                cum = np.cumsum([w for _, w in allowed])
                plans[k] = replace(plans[k], flight_level=int(fl[np.searchsorted(cum / cum[-1], pick[k], side="right")]))
    elif params.off_bank_levels != "any":
        raise ValueError(not_allowed("off_bank_levels", params.off_bank_levels, ("any", "semicircular")))
    plans.sort(key=lambda p: (p.departure_min, p.origin, p.dest, p.flight_level, p.mach))
    numbers: dict[str, int] = {}
    named = []
    for p in plans:
        num = numbers.get(p.name, 100)
        numbers[p.name] = num + 1
        named.append(replace(p, name=f"{p.name}{num}_{p.origin}-{p.dest}"))
    return named


def offset_route(xyz: np.ndarray, offset_km: float, *, taper_km: float) -> np.ndarray:
    """The route shifted sideways by ``offset_km`` (left of the track when positive), the shift
    rising smoothly (sin²) from zero at each end to its full value ``taper_km`` along the route."""
    s = cumulative_km(xyz)
    ramp = np.clip(np.minimum(s, s[-1] - s) / max(taper_km, 1e-9), 0.0, 1.0)
    shift = offset_km * libm.sin(0.5 * np.pi * ramp) ** 2
    tang = np.gradient(xyz, axis=0)
    normal = np.cross(xyz, tang)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    out = xyz + (shift / EARTH_RADIUS_KM)[:, None] * normal
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def route_graph(params: SyntheticDayParams) -> WindGraph:
    """The wind-weighted routing graph of the day (build once; about a second)."""
    coords = {c: (a.latitude, a.longitude) for c, a in AIRPORTS.items()}
    return WindGraph(params.grid, params.jet, tas_ms=params.route_tas_ms, airports=coords)


def generate_day(params: SyntheticDayParams, *, seed: int = DEFAULT_SEED,
                 graph: WindGraph | None = None) -> Trajectories:
    """Generate the synthetic day as a :class:`Trajectories` table.

    ``graph`` may pass a prebuilt :func:`route_graph` of the same params (calibration loops reuse
    it); it must match ``params.grid``, ``params.jet`` and ``params.route_tas_ms``.
    Deterministic: same params and seed give bit-identical arrays. Time: dominated by relaxing
    each city-pair route once (about 15 ms each); the 984-flight day (394 legs) takes 5-8 s of
    one core, a 30-flight day about a second.
    """
    plans = schedule(params, seed=seed)
    graph = graph if graph is not None else route_graph(params)
    routes: dict[tuple[str, str], np.ndarray] = {}
    cols: dict[str, list[np.ndarray]] = {k: [] for k in ("flight", "minute", "latitude", "longitude", "altitude")}
    for f, p in enumerate(plans):
        key = (p.origin, p.dest)
        if key not in routes:
            routes[key] = graph.route(p.origin, p.dest)
        xyz = routes[key]
        if p.route_offset_km != 0.0:
            xyz = offset_route(xyz, p.route_offset_km, taper_km=params.route_offset_taper_km)
        alt_ft = 100.0 * p.flight_level
        tas = p.mach * float(isa_speed_of_sound_ms(alt_ft))
        times_s = cumulative_times_s(xyz, tas_ms=tas, wind=params.jet)
        dist = cumulative_km(xyz)
        t_toc = float(np.interp(params.climb_km, dist, times_s))
        t_tod = float(np.interp(dist[-1] - params.descent_km, dist, times_s))
        # Minutes of the clock from top of climb (at departure + climb_min) to top of descent.
        n_min = int(np.floor((t_tod - t_toc) / 60.0)) + 1
        elapsed = t_toc + 60.0 * np.arange(n_min)
        lat, lon = geodesy.from_unit(positions_at(xyz, times_s, elapsed), ufuncs=libm)
        cols["flight"].append(np.full(n_min, f, dtype=np.int64))
        cols["minute"].append(p.departure_min + params.climb_min + np.arange(n_min, dtype=np.int64))
        cols["latitude"].append(lat)
        cols["longitude"].append(lon)
        cols["altitude"].append(np.full(n_min, alt_ft))
    return Trajectories(
        flight=np.concatenate(cols["flight"]),
        minute=np.concatenate(cols["minute"]),
        latitude=np.concatenate(cols["latitude"]),
        longitude=np.concatenate(cols["longitude"]),
        altitude=np.concatenate(cols["altitude"]),
        names=tuple(p.name for p in plans),
    )
