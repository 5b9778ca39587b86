r"""A static jet-stream wind field and the wind triangle.

The field is a zonal jet whose axis meanders in latitude, plus a weak uniform westerly:

.. math::

    φ_a(λ) = φ_0 + A \sin\bigl(2π (λ - λ_0) / L\bigr),
    \qquad
    |w|(φ, λ) = U_b + U_{max} \exp\!\bigl(-|(φ - φ_a(λ)) / σ|^p\bigr)

with φ latitude, λ longitude (degrees), A the meander amplitude, L its wavelength, σ the jet's
half-width and p its profile exponent (p = 2 a Gaussian; p > 2 the flat-topped core of a real jet,
several hundred km of near-maximum wind with sharp flanks, over which wind-optimal routes of
different city pairs can keep their own latitude instead of all collapsing onto one line). The wind blows *along* the axis: its direction is the axis tangent, at angle
α = atan(dφ_a/dλ · 1/cos φ) north of east (the 1/cos φ turns degrees of longitude into the same
ground distance as degrees of latitude), so ``u = |w| cos α`` (east) and ``v = |w| sin α`` (north).
Only the horizontal wind at cruise matters; it does not change with altitude or time here (the
study's trajectories were optimised against one forecast field, and with a static field flights
on one city pair share one wind-optimal route, which is what makes their conflicts parallel).

The wind triangle. An aircraft flying at true airspeed V through wind w, wanting to make good the
course ĉ (unit vector along the track), points its heading so that the crosswind is cancelled:

.. math::

    w_∥ = w · ĉ,\qquad w_⊥ = w × ĉ,\qquad
    GS = w_∥ + \sqrt{V^2 - w_⊥^2}

and the course is infeasible when |w_⊥| ≥ V. A path's flying time is ∑ (segment length / GS).

>>> jet = JetStream(max_speed_ms=60.0, background_ms=0.0, meander_amplitude_deg=0.0)
>>> u, v = jet.wind(jet.axis_lat_deg, -30.0)
>>> round(float(u), 6), abs(round(float(v), 6))
(60.0, 0.0)
>>> float(ground_speed(250.0, 90.0, 60.0, 0.0))   # tailwind, course due east
310.0
>>> float(ground_speed(250.0, 270.0, 60.0, 0.0))  # headwind, course due west
190.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from atmexp.data import libm


@dataclass(frozen=True)
class JetStream:
    """A meandering zonal jet (see the module docstring). Speeds in m/s, angles in degrees."""

    max_speed_ms: float = 60.0
    """U_max: the core speed on top of the background."""
    axis_lat_deg: float = 51.0
    """φ_0: the axis' mean latitude (late July: a summer jet, well north)."""
    half_width_deg: float = 9.0
    """σ: the e-folding half-width in latitude."""
    profile_exponent: float = 8.0
    """p: 2 for a Gaussian cross-section, larger for a flatter core."""
    meander_amplitude_deg: float = 4.0
    """A: the axis' north-south excursion."""
    meander_wavelength_deg: float = 90.0
    """L: one trough-ridge cycle in longitude (a long wave of wavenumber ~4)."""
    meander_phase_lon_deg: float = -60.0
    """λ_0: the longitude where the axis crosses φ_0 heading north."""
    background_ms: float = 8.0
    """U_b: the mid-latitude mean westerly that the jet sits on."""

    def axis_lat(self, lon_deg: np.ndarray | float) -> np.ndarray:
        """φ_a(λ): latitude of the jet axis at the given longitudes."""
        k = 2.0 * np.pi / self.meander_wavelength_deg
        return self.axis_lat_deg + self.meander_amplitude_deg * libm.sin(
            k * (np.asarray(lon_deg, dtype=float) - self.meander_phase_lon_deg)
        )

    def wind(self, lat_deg: np.ndarray | float, lon_deg: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(u, v): the eastward and northward wind components in m/s."""
        lat = np.asarray(lat_deg, dtype=float)
        lon = np.asarray(lon_deg, dtype=float)
        k = 2.0 * np.pi / self.meander_wavelength_deg
        axis = self.axis_lat(lon)
        # Slope of the axis in degrees of latitude per degree of longitude, turned into an angle
        # over the ground: a degree of longitude is cos φ shorter than a degree of latitude.
        slope = self.meander_amplitude_deg * k * libm.cos(k * (lon - self.meander_phase_lon_deg))
        alpha = libm.arctan2(slope, libm.cos(np.radians(lat)))
        speed = self.background_ms + self.max_speed_ms * libm.exp(-libm.power(np.abs((lat - axis) / self.half_width_deg), self.profile_exponent))
        return speed * libm.cos(alpha), speed * libm.sin(alpha)


def ground_speed(
    tas_ms: np.ndarray | float,
    course_deg: np.ndarray | float,
    u_ms: np.ndarray | float,
    v_ms: np.ndarray | float,
) -> np.ndarray:
    """Ground speed (m/s) along ``course_deg`` (clockwise from north) by the wind triangle.

    NaN where the crosswind reaches the airspeed (the course cannot be held).
    """
    c = np.radians(np.asarray(course_deg, dtype=float))
    ce, cn = libm.sin(c), libm.cos(c)  # course unit vector (east, north)
    u = np.asarray(u_ms, dtype=float)
    v = np.asarray(v_ms, dtype=float)
    along = u * ce + v * cn
    cross = u * cn - v * ce
    tas = np.asarray(tas_ms, dtype=float)
    rad = tas * tas - cross * cross
    with np.errstate(invalid="ignore"):
        gs = along + np.sqrt(np.where(rad > 0.0, rad, np.nan))
    return np.where(gs > 0.0, gs, np.nan)
