r"""Lateral path shapes of the ``global_lateral`` model: a sinusoidal offset θ_i of each flight's
path, from a finite set (docs/model.md §8, after Rodionova et al. 2016, whose formula is not in our
sources; this shape is ours), and the extra flight time it costs.

**Shape.** Flight i's cruise polyline P_i(u), with u ∈ [0, L_i] its along-track arc length
(L_i the great-circle length of the polyline), is displaced perpendicular to its local track,
along the Earth's surface, by the signed offset

.. math::  w_i(u) = θ_i \sin(π u / L_i), \qquad P'_i(u) = \cos(w_i/R)\, P_i(u) + \sin(w_i/R)\, r_i(u)

on the unit sphere, θ_i in NM (1 NM = 1.852 km), θ_i > 0 to the right of the direction of flight,
r_i(u) the unit vector to the right of the track, R = 6371.21 km. So the endpoints stay fixed and
the point at u moves by exactly |w_i(u)| of great-circle distance. θ = 0 is the original path.
The right vector is the bisector of the two adjacent segments' at each minute point and is
interpolated along each segment: a per-segment normal would tear the displaced path at every
vertex and add spurious length.

**Timing.** ``speed="profile"`` (default): the flight covers the displaced image of each original
minute segment k at that segment's own ground speed ℓ_k km/min, so it keeps the wind's speed
profile along the track. ``speed="constant"``: it flies the whole displaced path at
v_i = L_i / N_i (N_i its minutes of cruise). The two agree when the ground speed is constant.
The shaped trajectory is resampled at one point per minute from the flight's first minute,
n = 0, …, round(T'_i) (T'_i its new, fractional cruise time; a sample past T'_i is the
endpoint), altitude taken at the same along-track position. The extra
flight time is

.. math::  τ_i(θ) = T'_i(θ) - N_i \quad(\text{constant: } (L'_i(θ) - L_i) / v_i),

exactly 0 at θ = 0. Along a great circle at constant speed
:math:`L' = \int_0^L \sqrt{\cos^2(w/R) + w'^2}\,du`, so for small θ

.. math::  τ ≈ \frac{(π θ)^2}{4 L v}\Big(1 - \frac{L^2}{π^2 R^2}\Big)

(the last factor, 0.91 for a 6000 km path, is the sphere: a path held off a great circle is
shorter). On a curved track (geodesic curvature κ) L' ≈ L − ∫κ w du + …, first order in θ: τ is
then not symmetric in θ, and is negative for a shape towards the inside of a turn whose gain
exceeds the ½∫w'² du the bulge costs. τ is reported as computed, sign included (it is what the
resampled trajectory flies). A wind-optimal path is stationary for flight time under the real
wind, so the odd part of τ is an artefact of holding the ground speed; :func:`even_extra_minutes`
gives the even part (τ(θ) + τ(−θ))/2, ≥ 0 up to the small sphere term, as a cost candidate.

The conflicts of shaped flights are in :mod:`atmexp.models.lateral_conflicts`.

>>> import numpy as np
>>> from atmexp.data.trajectories import Trajectories
>>> n = np.arange(101)
>>> traj = Trajectories(flight=np.zeros(101, dtype=np.int64), minute=n, latitude=np.zeros(101),
...                     longitude=n * 0.15, altitude=np.full(101, 35000.0), names=("A",))
>>> extra_minutes(traj, 0, 0.0), round(extra_minutes(traj, 0, 60.0), 3)
(0.0, 1.079)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from atmexp.data.geodesy import to_unit
from atmexp.data.trajectories import Trajectories
from atmexp.errors import check_choice
from atmexp.standards import EARTH_RADIUS_KM, NM_KM

Speed = Literal["profile", "constant"]


def _profile_speeds(piece0: np.ndarray, substeps: int, length: float) -> np.ndarray:
    """Each dense piece at its minute segment's own ground speed ℓ_k (km/min)."""
    return np.repeat(np.add.reduceat(piece0, np.arange(0, len(piece0), substeps)), substeps)


def _constant_speeds(piece0: np.ndarray, substeps: int, length: float) -> np.ndarray:
    """Every piece at v_i = L_i / N_i (km/min)."""
    return np.full(len(piece0), length / (len(piece0) // substeps))


#: ``speed``: the ground speed of each dense piece, from the original pieces' lengths, the
#: substeps per minute and the path length L_i.
SEGMENT_SPEEDS = {"profile": _profile_speeds, "constant": _constant_speeds}
SPEEDS = tuple(SEGMENT_SPEEDS)

# Sub-points per minute segment of the dense polyline that carries the shape: the displaced path
# is smooth at this scale (segments ≈ 15 km, shape wavelength ≈ 2 L), so τ converges long before.
DEFAULT_SUBSTEPS = 8


@dataclass(frozen=True, eq=False)
class ShapedFlight:
    """One flight flown with shape ``theta_nm``: one point per minute (``minute`` absolute, from
    the flight's first minute), ``extra_minutes`` = τ (may be fractional, negative on a curved
    track's inside)."""

    flight: int
    theta_nm: float
    minute: np.ndarray
    latitude: np.ndarray
    longitude: np.ndarray
    altitude: np.ndarray
    extra_minutes: float

    def __post_init__(self) -> None:
        for arr in (self.minute, self.latitude, self.longitude, self.altitude):
            arr.setflags(write=False)


def _flight_rows(traj: Trajectories, flight: int) -> slice:
    if not 0 <= flight < traj.num_flights:
        raise ValueError(f"flight {flight} is not in 0..{traj.num_flights - 1}")
    f = np.asarray(traj.flight)
    a, b = np.searchsorted(f, flight, "left"), np.searchsorted(f, flight, "right")
    if a == b:
        raise ValueError(f"flight {flight} has no trajectory points")
    return slice(int(a), int(b))


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _arc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between unit vectors, rows of a and b; atan2 keeps full precision for short arcs."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ij,ij->i", a, b))


def _lerp(a: np.ndarray, b: np.ndarray, f: np.ndarray) -> np.ndarray:
    return _normalize(a + (b - a) * f[:, None])


def _right_vectors(p: np.ndarray) -> np.ndarray:
    """Unit right-of-track vector at each vertex: the bisector of the adjacent segments'."""
    cross = np.cross(p[:-1], p[1:])
    norm = np.linalg.norm(cross, axis=1)
    ok = norm > 1e-15
    if not ok.any():
        raise ValueError("flight does not move: its track direction is undefined")
    # A segment that does not move (repeated position) borrows the nearest moving one's track.
    idx = np.where(ok, np.arange(len(ok)), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.flatnonzero(ok)[0])
    idx[idx < 0] = first
    seg = -cross[idx] / norm[idx, None]  # right of a → b is −(a × b)/|a × b|
    r = np.empty_like(p)
    r[0], r[-1] = seg[0], seg[-1]
    r[1:-1] = seg[:-1] + seg[1:]
    r -= np.einsum("ij,ij->i", r, p)[:, None] * p
    return _normalize(r)


def _shape(traj: Trajectories, flight: int, theta_nm: float, *, speed: Speed, substeps: int) -> ShapedFlight:
    check_choice("speed", speed, SPEEDS, error=ValueError)
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    rows = _flight_rows(traj, flight)
    minute = np.asarray(traj.minute)[rows]
    lat = np.asarray(traj.latitude)[rows]
    lon = np.asarray(traj.longitude)[rows]
    alt = np.asarray(traj.altitude)[rows]
    theta_nm = float(theta_nm)
    if theta_nm == 0.0 or len(minute) < 2:
        # Bitwise the original, so θ = 0 reproduces the original conflicts exactly.
        return ShapedFlight(flight, theta_nm, minute.copy(), lat.copy(), lon.copy(), alt.copy(), 0.0)
    if not np.all(np.diff(minute) == 1):
        raise ValueError(f"flight {flight}: minutes must be consecutive (one point per minute)")
    if not math.isfinite(theta_nm):
        raise ValueError(f"theta_nm must be finite, got {theta_nm}")
    n_seg = len(minute) - 1
    s = int(substeps)

    p = to_unit(lat, lon)
    r = _right_vectors(p)
    frac = np.tile(np.arange(s) / s, n_seg)
    k = np.repeat(np.arange(n_seg), s)
    dense = np.vstack((_lerp(p[k], p[k + 1], frac), p[-1:]))
    right = r[k] * (1.0 - frac)[:, None] + r[k + 1] * frac[:, None]
    right = np.vstack((right, r[-1:]))
    right -= np.einsum("ij,ij->i", right, dense)[:, None] * dense
    right = _normalize(right)

    piece0 = _arc(dense[:-1], dense[1:]) * EARTH_RADIUS_KM
    u = np.r_[0.0, np.cumsum(piece0)]
    length = u[-1]
    # min(u, L − u) makes both endpoints exactly fixed (sin(π) is not 0 in floating point).
    w = theta_nm * NM_KM * np.sin(np.pi * np.minimum(u, length - u) / length)
    delta = w / EARTH_RADIUS_KM
    moved = np.cos(delta)[:, None] * dense + np.sin(delta)[:, None] * right
    moved[0], moved[-1] = dense[0], dense[-1]
    piece = _arc(moved[:-1], moved[1:]) * EARTH_RADIUS_KM

    seg_speed = SEGMENT_SPEEDS[speed](piece0, s, length)
    # A stationary minute keeps its minute (no distance, no speed to divide by).
    dt = np.where(seg_speed > 0, piece / np.where(seg_speed > 0, seg_speed, 1.0), 1.0 / s)
    extra = float(np.sum(np.where(seg_speed > 0, (piece - piece0) / np.where(seg_speed > 0, seg_speed, 1.0), 0.0)))
    t = np.r_[0.0, np.cumsum(dt)]
    total = t[-1]

    # The last sample is the minute nearest the arrival (clamped to the endpoint), so a tiny θ
    # changes the trajectory by a tiny amount instead of dropping or adding a point.
    n = np.arange(int(math.floor(total + 0.5)) + 1, dtype=np.float64)
    a = np.clip(np.searchsorted(t, n, "right") - 1, 0, len(t) - 2)
    span = t[a + 1] - t[a]
    f = np.clip(np.where(span > 0, (n - t[a]) / np.where(span > 0, span, 1.0), 0.0), 0.0, 1.0)
    pos = _lerp(moved[a], moved[a + 1], f)
    u_at = u[a] + f * (u[a + 1] - u[a])
    alt_out = np.interp(u_at, u[::s], alt)
    lat_out = np.degrees(np.arctan2(pos[:, 2], np.hypot(pos[:, 0], pos[:, 1])))
    lon_out = np.degrees(np.arctan2(pos[:, 1], pos[:, 0]))
    minute_out = minute[0] + n.astype(np.int64)
    return ShapedFlight(flight, theta_nm, minute_out, lat_out, lon_out, alt_out, extra)


def shape_trajectory(
    traj: Trajectories,
    flight: int,
    theta_nm: float,
    *,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> ShapedFlight:
    """Flight ``flight`` of ``traj`` flown with lateral shape ``theta_nm`` (module docstring).

    θ = 0 returns the original points bitwise. Raises ``ValueError`` for an unknown flight, a
    flight whose minutes are not consecutive, or an unknown ``speed``.
    """
    return _shape(traj, flight, theta_nm, speed=speed, substeps=substeps)


def extra_minutes(
    traj: Trajectories,
    flight: int,
    theta_nm: float,
    *,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> float:
    """τ_i(θ): the extra cruise minutes of the shaped path (0.0 exactly at θ = 0)."""
    return _shape(traj, flight, theta_nm, speed=speed, substeps=substeps).extra_minutes


def even_extra_minutes(
    traj: Trajectories,
    flight: int,
    theta_nm: float,
    *,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> float:
    """(τ(θ) + τ(−θ)) / 2: τ without its first-order (track-curvature) part; see the module."""
    kw = dict(speed=speed, substeps=substeps)
    return 0.5 * (extra_minutes(traj, flight, theta_nm, **kw) + extra_minutes(traj, flight, -theta_nm, **kw))


def trajectories_of(
    traj: Trajectories, parts: list[tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]], names: tuple[str, ...]
) -> Trajectories:
    """A Trajectories from (flight, minute, lat, lon, alt) parts given in increasing flight order."""
    if not parts:
        z = np.zeros(0)
        return Trajectories(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), z, z.copy(), z.copy(), names)
    return Trajectories(
        flight=np.concatenate([np.full(len(m), f, dtype=np.asarray(traj.flight).dtype) for f, m, *_ in parts]),
        minute=np.concatenate([m for _, m, *_ in parts]).astype(np.asarray(traj.minute).dtype, copy=False),
        latitude=np.concatenate([x[2] for x in parts]),
        longitude=np.concatenate([x[3] for x in parts]),
        altitude=np.concatenate([x[4] for x in parts]),
        names=names,
    )


def shaped_trajectories(
    traj: Trajectories,
    shapes: dict[int, float],
    *,
    keep_others: bool = True,
    speed: Speed = "profile",
    substeps: int = DEFAULT_SUBSTEPS,
) -> Trajectories:
    """``traj`` with each flight f in ``shapes`` flown at shape ``shapes[f]`` (NM).

    Flight numbering and ``names`` are kept, so conflicts refer to the same global indices. Other
    flights are kept untouched (``keep_others=True``) or dropped (their index then has no points).
    """
    wanted = set(shapes) | (set(range(traj.num_flights)) if keep_others else set())
    parts = []
    for f in sorted(wanted):
        if f in shapes:
            sf = _shape(traj, f, shapes[f], speed=speed, substeps=substeps)
            parts.append((f, sf.minute, sf.latitude, sf.longitude, sf.altitude))
        else:
            rows = _flight_rows(traj, f)
            parts.append(
                (
                    f,
                    np.asarray(traj.minute)[rows],
                    np.asarray(traj.latitude)[rows],
                    np.asarray(traj.longitude)[rows],
                    np.asarray(traj.altitude)[rows],
                )
            )
    return trajectories_of(traj, parts, traj.names)
