r"""Points on the sphere: latitude/longitude ↔ unit vectors, and the haversine distance.

.. math::

    x(φ, λ) = (\cos φ \cos λ,\ \cos φ \sin λ,\ \sin φ), \qquad
    \mathrm{gc} = 2R \arcsin\sqrt{\sin^2\tfrac{Δφ}{2} + \cos φ_1 \cos φ_2 \sin^2\tfrac{Δλ}{2}}

with R = 6371.21 km. Each function evaluates its sines, cosines and inverses with ``ufuncs``:
numpy (the default: fast, and what conflict detection and the lateral shapes are computed with)
or :mod:`atmexp.data.libm` (the C library's, the same bits on every CPU: the synthetic day's
generator passes it). The operations are the same either way, so a caller's numbers depend only
on the library it names.

>>> round(float(great_circle_km(0.0, 0.0, 0.0, 1.0)), 3)
111.199
>>> [round(float(c), 6) for c in from_unit(to_unit(50.0, -30.0))]
[50.0, -30.0]
"""

from __future__ import annotations

from types import ModuleType

import numpy as np

from atmexp.standards import EARTH_RADIUS_KM


def to_unit(lat_deg, lon_deg, *, ufuncs: ModuleType = np) -> np.ndarray:
    """Unit vectors (…, 3) for latitudes/longitudes in degrees."""
    phi, lam = np.radians(lat_deg), np.radians(lon_deg)
    cos_phi = ufuncs.cos(phi)
    return np.stack([cos_phi * ufuncs.cos(lam), cos_phi * ufuncs.sin(lam), ufuncs.sin(phi)], axis=-1)


def from_unit(xyz: np.ndarray, *, ufuncs: ModuleType = np) -> tuple[np.ndarray, np.ndarray]:
    """(latitude, longitude) in degrees of (…, 3) vectors, normalised first: φ = asin z, λ = atan2(y, x)."""
    n = xyz / np.linalg.norm(xyz, axis=-1, keepdims=True)
    return (np.degrees(ufuncs.arcsin(np.clip(n[..., 2], -1.0, 1.0))),
            np.degrees(ufuncs.arctan2(n[..., 1], n[..., 0])))


def great_circle_km(lat1, lon1, lat2, lon2, *, earth_radius_km: float = EARTH_RADIUS_KM,
                    ufuncs: ModuleType = np) -> np.ndarray:
    """Haversine great-circle distance in km between points given in degrees (module docstring)."""
    phi1, phi2 = np.radians(lat1), np.radians(lat2)
    dphi = phi2 - phi1
    dlam = np.radians(np.asarray(lon2) - np.asarray(lon1))
    h = ufuncs.sin(dphi / 2.0) ** 2 + ufuncs.cos(phi1) * ufuncs.cos(phi2) * ufuncs.sin(dlam / 2.0) ** 2
    return 2.0 * earth_radius_km * ufuncs.arcsin(np.sqrt(np.clip(h, 0.0, 1.0)))
