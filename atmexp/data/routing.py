r"""Wind-optimal (minimum-time) routes on a latitude/longitude graph, and their timing.

The graph. Nodes are the points of a regular grid (``step_deg`` apart in latitude and longitude)
plus one node per airport. Each grid node links to the nodes at index offsets (Δi, Δj) with
max(|Δi|, |Δj|) ≤ 3 and gcd(|Δi|, |Δj|) = 1: 32 headings, so that a path can follow a
course to within a few degrees instead of zig-zagging on an 8-neighbour lattice. An airport links
both ways to the grid nodes within two cells.

The edge weight is the flying time at a fixed true airspeed V through the static wind w
(:mod:`atmexp.data.wind`), evaluated at the edge's midpoint m:

.. math::

    τ(a → b) = \frac{D(a, b)}{GS\bigl(V, θ_m, w(m)\bigr)}

where D is the great-circle length (Earth radius 6371.21 km) and θ_m the course at the midpoint.
τ(a → b) ≠ τ(b → a) (the graph is directed): eastbound edges in the jet are fast, westbound slow.
A minimum-time route is a shortest path (Dijkstra, :func:`scipy.sparse.csgraph.dijkstra`, once
per origin airport for all destinations).

Smoothing. The lattice path is resampled every ``resample_km`` along its arc and smoothed with a
Gaussian kernel of width ``smooth_km`` on the 3-D unit vectors (odd reflection at the ends keeps
the endpoints in place), then projected back onto the sphere. This removes the lattice's
staircase while keeping the path within a few km of the optimum.

Timing. A flight at true airspeed V flies segment k of the smoothed route in
D_k / GS(V, θ_k, w(m_k)); the cumulative times give its position at any elapsed time by linear
interpolation of the unit vectors (segments are a few km long, so the chord error is metres).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import gcd

import numpy as np
from scipy import sparse
from scipy.ndimage import correlate1d
from scipy.sparse.csgraph import dijkstra

from atmexp.data import geodesy, libm
from atmexp.data.wind import JetStream, ground_speed
from atmexp.standards import EARTH_RADIUS_KM


def _course_and_midpoint(lat1, lon1, lat2, lon2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Course (degrees clockwise from north) at the great-circle midpoint, and the midpoint."""
    a, b = geodesy.to_unit(lat1, lon1, ufuncs=libm), geodesy.to_unit(lat2, lon2, ufuncs=libm)
    m = a + b
    m /= np.linalg.norm(m, axis=-1, keepdims=True)
    mlat, mlon = geodesy.from_unit(m, ufuncs=libm)
    d = b - a  # chord direction, tangent at the midpoint
    la, lo = np.radians(mlat), np.radians(mlon)
    east = np.stack([-libm.sin(lo), libm.cos(lo), np.zeros_like(lo)], axis=-1)
    north = np.stack([-libm.sin(la) * libm.cos(lo), -libm.sin(la) * libm.sin(lo), libm.cos(la)], axis=-1)
    course = np.degrees(libm.arctan2((d * east).sum(-1), (d * north).sum(-1)))
    return course, mlat, mlon


def segment_times_xyz(a: np.ndarray, b: np.ndarray, *, tas_ms: float | np.ndarray, wind: JetStream) -> np.ndarray:
    """Time (s) to fly from unit vectors ``a`` to ``b`` (…, 3); the fast path of :func:`flight_time_s`.

    Same maths: great-circle length over the wind-triangle ground speed at the midpoint.
    """
    dot = np.clip((a * b).sum(-1), -1.0, 1.0)
    dist_m = libm.arccos(dot) * EARTH_RADIUS_KM * 1000.0
    m = a + b
    m = m / np.linalg.norm(m, axis=-1, keepdims=True)
    mlat = libm.arcsin(np.clip(m[..., 2], -1.0, 1.0))
    mlon = libm.arctan2(m[..., 1], m[..., 0])
    d = b - a
    sl, cl = libm.sin(mlon), libm.cos(mlon)
    d_east = -d[..., 0] * sl + d[..., 1] * cl
    d_north = -libm.sin(mlat) * (d[..., 0] * cl + d[..., 1] * sl) + libm.cos(mlat) * d[..., 2]
    course = np.degrees(libm.arctan2(d_east, d_north))
    u, v = wind.wind(np.degrees(mlat), np.degrees(mlon))
    return dist_m / ground_speed(tas_ms, course, u, v)


def flight_time_s(lat1, lon1, lat2, lon2, *, tas_ms: float | np.ndarray, wind: JetStream) -> np.ndarray:
    """Time (s) to fly the great-circle segment(s) at airspeed ``tas_ms`` through ``wind``."""
    dist_m = geodesy.great_circle_km(lat1, lon1, lat2, lon2, ufuncs=libm) * 1000.0
    course, mlat, mlon = _course_and_midpoint(lat1, lon1, lat2, lon2)
    u, v = wind.wind(mlat, mlon)
    return dist_m / ground_speed(tas_ms, course, u, v)


@dataclass(frozen=True)
class RouteGrid:
    """The routing lattice. The default box covers the contiguous US, Canada and Europe."""

    lat_min_deg: float = 20.0
    lat_max_deg: float = 72.0
    lon_min_deg: float = -130.0
    lon_max_deg: float = 26.0
    step_deg: float = 1.0
    max_offset: int = 3
    """Neighbour offsets up to this many cells (coprime pairs): 3 gives 32 headings."""
    resample_km: float = 10.0
    smooth_km: float = 250.0
    relax_spacing_km: float = 100.0
    """Node spacing of the continuous relaxation (0 switches it off)."""
    relax_max_shift_km: float = 600.0

    @property
    def lats(self) -> np.ndarray:
        n = int(round((self.lat_max_deg - self.lat_min_deg) / self.step_deg)) + 1
        return self.lat_min_deg + self.step_deg * np.arange(n)

    @property
    def lons(self) -> np.ndarray:
        n = int(round((self.lon_max_deg - self.lon_min_deg) / self.step_deg)) + 1
        return self.lon_min_deg + self.step_deg * np.arange(n)


class WindGraph:
    """The directed, wind-weighted routing graph for one (grid, wind, airspeed).

    Build once (about a second), then :meth:`route` any number of airport pairs; Dijkstra runs
    once per origin and is cached.
    """

    def __init__(self, grid: RouteGrid, wind: JetStream, *, tas_ms: float,
                 airports: dict[str, tuple[float, float]]) -> None:
        self.grid, self.wind, self.tas_ms = grid, wind, tas_ms
        lats, lons = grid.lats, grid.lons
        nlat, nlon = len(lats), len(lons)
        glat, glon = np.meshgrid(lats, lons, indexing="ij")
        self.codes = tuple(sorted(airports))
        n_grid = nlat * nlon
        self.node_lat = np.concatenate([glat.ravel(), [airports[c][0] for c in self.codes]])
        self.node_lon = np.concatenate([glon.ravel(), [airports[c][1] for c in self.codes]])
        self.airport_node = {c: n_grid + k for k, c in enumerate(self.codes)}

        offsets = [(di, dj) for di in range(-grid.max_offset, grid.max_offset + 1)
                   for dj in range(-grid.max_offset, grid.max_offset + 1)
                   if (di, dj) != (0, 0) and gcd(abs(di), abs(dj)) == 1]
        src, dst = [], []
        ii, jj = np.meshgrid(np.arange(nlat), np.arange(nlon), indexing="ij")
        for di, dj in offsets:
            ok = (ii + di >= 0) & (ii + di < nlat) & (jj + dj >= 0) & (jj + dj < nlon)
            src.append((ii[ok] * nlon + jj[ok]))
            dst.append(((ii[ok] + di) * nlon + jj[ok] + dj))
        # Airports: both ways to the grid nodes within two cells.
        for c in self.codes:
            a = self.airport_node[c]
            la, lo = airports[c]
            i0 = int(round((la - grid.lat_min_deg) / grid.step_deg))
            j0 = int(round((lo - grid.lon_min_deg) / grid.step_deg))
            near = [(i, j) for i in range(i0 - 2, i0 + 3) for j in range(j0 - 2, j0 + 3)
                    if 0 <= i < nlat and 0 <= j < nlon]
            if not near:
                raise ValueError(f"airport {c} lies outside the routing grid")
            g = np.array([i * nlon + j for i, j in near])
            src += [np.full(len(g), a), g]
            dst += [g, np.full(len(g), a)]
        src, dst = np.concatenate(src), np.concatenate(dst)
        t = flight_time_s(self.node_lat[src], self.node_lon[src], self.node_lat[dst], self.node_lon[dst],
                          tas_ms=tas_ms, wind=wind)
        keep = np.isfinite(t)  # a course the crosswind forbids is no edge at all
        n = len(self.node_lat)
        self.matrix = sparse.csr_matrix((t[keep], (src[keep], dst[keep])), shape=(n, n))
        self._pred: dict[str, np.ndarray] = {}
        self._routes: dict[tuple[str, str], np.ndarray] = {}

    def _predecessors(self, origins: list[str]) -> None:
        todo = [o for o in origins if o not in self._pred]
        if not todo:
            return
        idx = [self.airport_node[o] for o in todo]
        _, pred = dijkstra(self.matrix, directed=True, indices=idx, return_predecessors=True)
        for o, p in zip(todo, np.atleast_2d(pred)):
            self._pred[o] = p

    def lattice_path(self, origin: str, dest: str) -> tuple[np.ndarray, np.ndarray]:
        """The minimum-time node sequence (lat, lon arrays) from ``origin`` to ``dest``."""
        self._predecessors([origin])
        pred = self._pred[origin]
        node, start = self.airport_node[dest], self.airport_node[origin]
        path = [node]
        while node != start:
            node = pred[node]
            if node < 0:
                raise ValueError(f"no route from {origin} to {dest} on the grid")
            path.append(node)
        path = np.array(path[::-1])
        return self.node_lat[path], self.node_lon[path]

    def route(self, origin: str, dest: str) -> np.ndarray:
        """The minimum-time route as (n, 3) unit vectors, ``resample_km`` apart.

        The lattice path is smoothed, then relaxed to the continuous minimum-time path nearby
        (:func:`relax_route`), then resampled.
        """
        key = (origin, dest)
        if key in self._routes:
            return self._routes[key]
        lat, lon = self.lattice_path(origin, dest)
        g = self.grid
        xyz = smooth_path(geodesy.to_unit(lat, lon, ufuncs=libm), resample_km=g.resample_km, smooth_km=g.smooth_km)
        if g.relax_spacing_km > 0:
            xyz = relax_route(xyz, wind=self.wind, tas_ms=self.tas_ms, spacing_km=g.relax_spacing_km,
                              max_shift_km=g.relax_max_shift_km)
            xyz = resample_polyline(xyz, spacing_km=g.resample_km)
        xyz.setflags(write=False)
        self._routes[key] = xyz
        return xyz


def resample_polyline(xyz: np.ndarray, *, spacing_km: float) -> np.ndarray:
    """Points every ``spacing_km`` (the last step shorter) along a polyline of unit vectors."""
    seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1) * EARTH_RADIUS_KM  # chord ≈ arc at this scale
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(int(np.ceil(s[-1] / spacing_km)), 1)
    q = np.linspace(0.0, s[-1], n + 1)
    out = np.stack([np.interp(q, s, xyz[:, k]) for k in range(3)], axis=1)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def gaussian_smooth(q: np.ndarray, sigma: float) -> np.ndarray:
    """``scipy.ndimage.gaussian_filter1d(q, sigma, axis=0, mode="nearest")`` (its kernel to 4σ,
    exp(−x²/2σ²) normalised, correlated), with the kernel's exp from the C library
    (:mod:`atmexp.data.libm`): scipy takes it from numpy, whose float64 exp is SIMD code with other
    last bits on an AVX-512 CPU, which moved a tenth of the day's positions in their fifth decimal."""
    radius = int(4.0 * float(sigma) + 0.5)
    x = np.arange(-radius, radius + 1)
    phi = libm.exp(-0.5 / (float(sigma) * float(sigma)) * x**2)
    phi = phi / phi.sum()
    return correlate1d(q, phi[::-1], axis=0, mode="nearest", cval=0.0, origin=0)


def smooth_path(xyz: np.ndarray, *, resample_km: float, smooth_km: float) -> np.ndarray:
    """Resample, Gaussian-smooth with fixed endpoints, resample again; unit vectors in and out."""
    p = resample_polyline(xyz, spacing_km=resample_km)
    sigma = smooth_km / resample_km
    pad = min(int(3 * sigma) + 1, len(p) - 1)
    if pad >= 1 and len(p) > 2:
        # Odd reflection about each endpoint: a straight track stays straight and the ends stay put.
        head = 2 * p[0] - p[pad:0:-1]
        tail = 2 * p[-1] - p[-2:-pad - 2:-1]
        q = np.concatenate([head, p, tail])
        q = gaussian_smooth(q, sigma)[pad:pad + len(p)]
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        p = q
    return resample_polyline(p, spacing_km=resample_km)


def cumulative_times_s(xyz: np.ndarray, *, tas_ms: float, wind: JetStream) -> np.ndarray:
    """Elapsed time (s) at each route point for a flight at airspeed ``tas_ms``."""
    dt = segment_times_xyz(xyz[:-1], xyz[1:], tas_ms=tas_ms, wind=wind)
    if not np.all(np.isfinite(dt)):
        raise ValueError("route has a segment whose crosswind exceeds the airspeed")
    return np.concatenate([[0.0], np.cumsum(dt)])


def cumulative_km(xyz: np.ndarray) -> np.ndarray:
    """Distance flown (km) at each route point."""
    seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1) * EARTH_RADIUS_KM
    return np.concatenate([[0.0], np.cumsum(seg)])


def positions_at(xyz: np.ndarray, times_s: np.ndarray, query_s: np.ndarray) -> np.ndarray:
    """Unit vectors at elapsed times ``query_s`` (linear in time within each segment)."""
    out = np.stack([np.interp(query_s, times_s, xyz[:, k]) for k in range(3)], axis=1)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def relax_route(xyz: np.ndarray, *, wind: JetStream, tas_ms: float, spacing_km: float,
                max_shift_km: float, max_iter: int = 100, tol_km: float = 1e-3) -> np.ndarray:
    r"""Relax a route to the nearby continuous minimum-time path.

    A shortest path on a lattice is optimal only among lattice paths: between two of its headings
    every staircase mix costs the same, so Dijkstra returns an arbitrary, boxy one. Here the
    route is resampled to nodes ``spacing_km`` apart, node k may move by x_k along the fixed
    normal n_k of the starting curve (P_k = normalise(Q_k + x_k n_k / R)), and the total time
    T(x) = Σ_k τ(P_k → P_{k+1}) is minimised, |x_k| ≤ ``max_shift_km``, endpoints fixed.

    x_k enters only the two segments next to node k, so the Hessian of T is tridiagonal: each
    step is a damped Newton step (Levenberg–Marquardt), (H + λI) s = −∇T, with ∇T and H from
    central differences (nine vectorised evaluations of the segment times) and the system solved
    by elimination along the route. λ falls after a step that lowers T and rises after one that
    does not; the iteration stops when no node moves by more than ``tol_km``. Why not a library
    optimiser: L-BFGS-B takes its inner products from the BLAS, whose kernels (and so whose
    rounding) differ per CPU, and its path amplifies that rounding: under another OpenBLAS kernel
    on the same machine the routes moved by 1 cm (median) to 32 m, enough to change a few
    conflicts of the day. Every operation here is elementwise or a fixed-order sum.
    """
    q = resample_polyline(xyz, spacing_km=spacing_km)
    if len(q) < 3:
        return xyz
    tang = np.zeros_like(q)
    tang[1:-1] = q[2:] - q[:-2]
    normal = np.cross(q, tang)
    nn = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.where(nn > 0, normal / np.where(nn > 0, nn, 1.0), 0.0)
    scale = 60.0  # objective in minutes: better conditioned than seconds

    def points(x: np.ndarray) -> np.ndarray:
        off = np.concatenate([[0.0], x, [0.0]]) / EARTH_RADIUS_KM
        p = q + off[:, None] * normal
        return p / np.linalg.norm(p, axis=1, keepdims=True)

    def seg_time(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        t = segment_times_xyz(a, b, tas_ms=tas_ms, wind=wind) / scale
        return np.where(np.isfinite(t), t, 1e6)

    h = 0.5  # km

    def newton_system(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """∇T, diag H and the off-diagonal H_{k,k+1} at x (interior nodes)."""
        p, up, dn = points(x), points(x + h), points(x - h)
        centre = seg_time(p[:-2], p[1:-1]) + seg_time(p[1:-1], p[2:])
        plus = seg_time(p[:-2], up[1:-1]) + seg_time(up[1:-1], p[2:])
        minus = seg_time(p[:-2], dn[1:-1]) + seg_time(dn[1:-1], p[2:])
        grad = (plus - minus) / (2 * h)
        diag = (plus - 2 * centre + minus) / (h * h)
        off = (seg_time(up[1:-2], up[2:-1]) - seg_time(up[1:-2], dn[2:-1]) - seg_time(dn[1:-2], up[2:-1])
               + seg_time(dn[1:-2], dn[2:-1])) / (4 * h * h)
        return grad, diag, off

    def solve(diag: np.ndarray, off: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
        """The symmetric tridiagonal system by elimination; None unless positive definite."""
        m = len(diag)
        d, r = np.empty(m), np.empty(m)
        d[0], r[0] = diag[0], rhs[0]
        for k in range(1, m):
            if not d[k - 1] > 0:
                return None
            w = off[k - 1] / d[k - 1]
            d[k] = diag[k] - w * off[k - 1]
            r[k] = rhs[k] - w * r[k - 1]
        if not d[-1] > 0:
            return None
        out = np.empty(m)
        out[-1] = r[-1] / d[-1]
        for k in range(m - 2, -1, -1):
            out[k] = (r[k] - off[k] * out[k + 1]) / d[k]
        return out

    def total(x: np.ndarray) -> float:
        p = points(x)
        return float(seg_time(p[:-1], p[1:]).sum())

    x = np.zeros(len(q) - 2)
    f = total(x)
    lam = 0.0
    for _ in range(max_iter):
        grad, diag, off = newton_system(x)
        # λ in units of the typical curvature, so the rule does not depend on the route's length
        unit = float(np.abs(diag).mean()) or 1.0
        while True:
            step = solve(diag + lam * unit, off, -grad)
            if step is not None:
                new = np.clip(x + step, -max_shift_km, max_shift_km)
                f_new = total(new)
                if f_new < f:
                    break
            lam = max(4.0 * lam, 1e-3)
            if lam > 1e12:
                return points(x)
        moved = float(np.abs(new - x).max())
        x, f, lam = new, f_new, lam / 4.0 if lam > 1e-3 else 0.0
        if moved < tol_km:
            break
    return points(x)
