"""WGS84 kinematics of eq 1-2: geodetic latitude, longitude and height from the velocity.

Eq 1 with the velocity over ground V_K, track chi and flight-path angle gamma, written here
with its North-East-Down components (v_n = V cos(gamma) cos(chi), v_e = V cos(gamma)
sin(chi), v_d = -V sin(gamma))::

    d(lambda)/dt = v_e / ((N + h) cos(mu))      longitude
    d(mu)/dt     = v_n / (M + h)                latitude
    dh/dt        = -v_d

Eq 2 as printed drops the factor a from the meridian radius; the correct radii are
M = a (1 - e^2) / (1 - e^2 sin^2 mu)^(3/2) and N = a / sqrt(1 - e^2 sin^2 mu), with
e^2 = 2 f - f^2. Pure functions; angles in degrees at the interface, radians inside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

WGS84_A_M = 6378137.0  # semi-major axis
WGS84_F = 1.0 / 298.257223563  # flattening f = (a - b) / a
WGS84_E2 = 2.0 * WGS84_F - WGS84_F**2  # first eccentricity squared


@dataclass(frozen=True, slots=True)
class GeodeticPosition:
    lat_deg: float
    lon_deg: float
    alt_m: float  # height above the WGS84 ellipsoid


def meridian_radius_m(lat_rad: float) -> float:
    """M: radius of curvature of the meridian (north-south), eq 2 corrected."""
    s2 = math.sin(lat_rad) ** 2
    return WGS84_A_M * (1.0 - WGS84_E2) / math.pow(1.0 - WGS84_E2 * s2, 1.5)


def prime_vertical_radius_m(lat_rad: float) -> float:
    """N: radius of curvature in the prime vertical (east-west), eq 2."""
    return WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * math.sin(lat_rad) ** 2)


def geodetic_rates(
    lat_deg: float, alt_m: float, v_north_mps: float, v_east_mps: float, v_down_mps: float
) -> tuple[float, float, float]:
    """Eq 1: (d lat/dt, d lon/dt) in deg/s and dh/dt in m/s for a NED velocity over ground."""
    lat = math.radians(lat_deg)
    lat_dot = v_north_mps / (meridian_radius_m(lat) + alt_m)
    lon_dot = v_east_mps / ((prime_vertical_radius_m(lat) + alt_m) * math.cos(lat))
    return math.degrees(lat_dot), math.degrees(lon_dot), -v_down_mps


def advance(
    pos: GeodeticPosition,
    v0_ned_mps: tuple[float, float, float],
    v1_ned_mps: tuple[float, float, float],
    dt_s: float,
) -> GeodeticPosition:
    """Integrate eq 1 over ``dt_s`` with the velocity going linearly from v0 to v1.

    Second order (midpoint in position, trapezoid in velocity): the rates are evaluated at
    the mid-step position with the mean velocity, so the error per step is O(dt^3).
    """
    vm = tuple((a + b) / 2.0 for a, b in zip(v0_ned_mps, v1_ned_mps, strict=True))
    half = geodetic_rates(pos.lat_deg, pos.alt_m, *v0_ned_mps)
    mid_lat = pos.lat_deg + half[0] * dt_s / 2.0
    mid_alt = pos.alt_m + half[2] * dt_s / 2.0
    lat_dot, lon_dot, h_dot = geodetic_rates(mid_lat, mid_alt, vm[0], vm[1], vm[2])
    lon = (pos.lon_deg + lon_dot * dt_s + 180.0) % 360.0 - 180.0
    return GeodeticPosition(pos.lat_deg + lat_dot * dt_s, lon, pos.alt_m + h_dot * dt_s)


def distance_m(a: GeodeticPosition, b: GeodeticPosition) -> tuple[float, float]:
    """(horizontal, vertical) separation of two nearby positions, local flat-earth (m)."""
    lat = math.radians((a.lat_deg + b.lat_deg) / 2.0)
    dn = math.radians(b.lat_deg - a.lat_deg) * meridian_radius_m(lat)
    dlon = (b.lon_deg - a.lon_deg + 180.0) % 360.0 - 180.0
    de = math.radians(dlon) * prime_vertical_radius_m(lat) * math.cos(lat)
    return math.hypot(dn, de), abs(b.alt_m - a.alt_m)
