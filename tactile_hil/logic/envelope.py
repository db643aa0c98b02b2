"""FlightData -> EnvelopeStatus: the flight-envelope limits of paper section 4.1. Pure.

Limits (LimitStatus names):

- ``gamma_lower`` / ``gamma_upper``: eq 11-14 read by the side of gamma they bound
  (docs/aircraft.md). With dV/dt = g n_x - g sin(gamma) (eq 11) and the speed-rate limit
  dV/dt_lim = k (V_lim - V) (eq 12): keeping dV/dt <= k (V_NE - V) needs
  gamma >= asin(n_x - k (V_NE - V) / g), the paper's "gamma_lim,U" (eq 13, from V_NE),
  which is the LOWER bound on gamma; keeping dV/dt >= k (V_stall - V) needs
  gamma <= asin(n_x - k (V_stall - V) / g), eq 14, the UPPER bound.
  Arcsin guards: a lower-bound argument below -1 (far below V_NE) or an upper-bound
  argument above 1 (far above stall) means that bound does not bind; an argument beyond
  the other end means no flight-path angle keeps the speed inside: the limit is then
  taken as +90 deg (lower) or -90 deg (upper), i.e. reached.
- ``bank_height``: eq 15, wings level at or below 2 m, then +20 deg per 13 m of height;
  ``bank``: the overall 60 deg. Both symmetric in the sign of bank; ``bank_height`` does not
  bind where eq 15 allows more than the overall limit (above 41 m with the paper's data).
- ``pitch_upper`` / ``pitch_lower``: +20 / -10 deg.
- ``nz_upper`` / ``nz_lower``: the V-n diagram, n_max(V) = min(n_pos, (V/V_s)^2) and
  n_min(V) = max(n_neg, -(V/V_s,inv)^2), V the indicated airspeed.

Ground guard: below ``min_flying_ias_kt`` or at or below ``ground_agl_m`` the aircraft is
on the ground (or its airspeed is not alive): gamma and V-n limits do not bind there, so
taxiing does not alert. Eq 15 keeps binding on the ground (wings level on the gear is
within the tolerance below), so the bank limit never decreases with height. A limit whose
inputs are not finite does not bind either (FlightData.valid already tells the display not
to cue from such data).

Proximity: clip(1 - margin / band, 0, 1), rising linearly through the aircraft's warning
band to 1 at the limit. For the bank limits the band is capped at the limit itself, and
eq 15's "wings level" is read as |bank| <= wings_level_tolerance_deg: an exact 0 deg limit
would otherwise alert during every flare.

Compiled: :func:`compile_envelope` reads an aircraft's numbers once and hands them to the
C extension ``_envelope``, whose ``evaluate(fd)`` is ``evaluate_envelope(fd, aircraft)``
bit for bit (tests/test_envelope_core.py); the pipeline runs that one, since a tick comes
after an idle wait with cold caches and the nine result objects cost most then. The
functions here stay the definition (``tactile-hil explain``, the paper and the tests read
them).
"""

from __future__ import annotations

import math
from dataclasses import fields
from operator import attrgetter

from tactile_hil.config.aircraft import AircraftConfig
from tactile_hil.errors import compiled
from tactile_hil.model import EnvelopeStatus, FlightData, LimitStatus
from tactile_hil.units import G_MPS2, KT_TO_MPS

with compiled("tactile_hil.logic._envelope"):
    from tactile_hil.logic._envelope import Envelope as Envelope  # re-exported: its type

_PROXIMITY = attrgetter("proximity")


def proximity(margin: float, band: float) -> float:
    """0 at ``band`` or more inside the limit, rising linearly to 1 at (and beyond) it."""
    if margin <= 0.0:
        return 1.0
    return max(0.0, 1.0 - margin / band)


def _status(
    name: str, unit: str, limit: float, value: float, margin: float, band: float
) -> LimitStatus:
    return LimitStatus(name, unit, limit, value, margin, proximity(margin, band))


def _unbound(name: str, unit: str, value: float) -> LimitStatus:
    return LimitStatus(name, unit, math.nan, value, math.inf, 0.0, binds=False)


def gamma_limit_args(nx_g: float, ias_kt: float, aircraft: AircraftConfig) -> tuple[float, float]:
    """The arcsin arguments of eq 13 (V_NE, lower bound) and eq 14 (V_stall, upper bound)."""
    v = ias_kt * KT_TO_MPS
    k = aircraft.k_per_s
    lower = nx_g - k * (aircraft.vne_kt * KT_TO_MPS - v) / G_MPS2
    upper = nx_g - k * (aircraft.vs_kt * KT_TO_MPS - v) / G_MPS2
    return lower, upper


def gamma_limits(
    fd: FlightData, aircraft: AircraftConfig, airborne: bool
) -> tuple[LimitStatus, LimitStatus]:
    band = aircraft.bands.gamma_deg
    g = fd.gamma_deg
    if not (airborne and math.isfinite(fd.nx_g) and math.isfinite(g)):
        return _unbound("gamma_lower", "deg", g), _unbound("gamma_upper", "deg", g)
    arg_l, arg_u = gamma_limit_args(fd.nx_g, fd.ias_kt, aircraft)
    if arg_l < -1.0:
        lower = _unbound("gamma_lower", "deg", g)  # any descent stays below V_NE
    else:
        lim = 90.0 if arg_l > 1.0 else math.degrees(math.asin(arg_l))
        lower = _status("gamma_lower", "deg", lim, g, g - lim, band)
    if arg_u > 1.0:
        upper = _unbound("gamma_upper", "deg", g)  # any climb stays above V_stall
    else:
        lim = -90.0 if arg_u < -1.0 else math.degrees(math.asin(arg_u))
        upper = _status("gamma_upper", "deg", lim, g, lim - g, band)
    return lower, upper


def bank_height_limit_deg(height_agl_m: float, aircraft: AircraftConfig) -> float:
    """Eq 15 (before the overall cap): 0 at or below 2 m, then linear, 20 deg at 15 m."""
    bh = aircraft.bank_height
    if height_agl_m <= bh.wings_level_at_or_below_m:
        return 0.0
    return bh.ramp_bank_deg * (height_agl_m - bh.wings_level_at_or_below_m) / bh.ramp_height_m


def bank_limits(fd: FlightData, aircraft: AircraftConfig) -> tuple[LimitStatus, LimitStatus]:
    band = aircraft.bands.bank_deg
    phi = abs(fd.bank_deg)
    if not math.isfinite(phi):
        return _unbound("bank_height", "deg", fd.bank_deg), _unbound("bank", "deg", fd.bank_deg)
    overall = aircraft.bank_max_deg
    total = _status("bank", "deg", overall, fd.bank_deg, overall - phi, min(band, overall))
    if not math.isfinite(fd.height_agl_m):
        return _unbound("bank_height", "deg", fd.bank_deg), total
    by_height = bank_height_limit_deg(fd.height_agl_m, aircraft)
    if by_height >= overall:  # high enough: only the overall limit applies
        return _unbound("bank_height", "deg", fd.bank_deg), total
    lim = max(aircraft.bank_height.wings_level_tolerance_deg, by_height)
    return _status("bank_height", "deg", lim, fd.bank_deg, lim - phi, min(band, lim)), total


def pitch_limits(fd: FlightData, aircraft: AircraftConfig) -> tuple[LimitStatus, LimitStatus]:
    band = aircraft.bands.pitch_deg
    th = fd.pitch_deg
    if not math.isfinite(th):
        return _unbound("pitch_upper", "deg", th), _unbound("pitch_lower", "deg", th)
    up, lo = aircraft.pitch_max_deg, aircraft.pitch_min_deg
    return (
        _status("pitch_upper", "deg", up, th, up - th, band),
        _status("pitch_lower", "deg", lo, th, th - lo, band),
    )


def load_factor_limits_g(ias_kt: float, aircraft: AircraftConfig) -> tuple[float, float]:
    """V-n diagram: (n_min, n_max) at indicated airspeed ``ias_kt``."""
    n_max = min(aircraft.n_pos_g, (ias_kt / aircraft.vs_kt) ** 2)
    n_min = max(aircraft.n_neg_g, -((ias_kt / aircraft.vs_inverted_kt) ** 2))
    return n_min, n_max


def nz_limits(
    fd: FlightData, aircraft: AircraftConfig, airborne: bool
) -> tuple[LimitStatus, LimitStatus]:
    band = aircraft.bands.nz_g
    nz = fd.nz_g
    if not (airborne and math.isfinite(nz)):
        return _unbound("nz_upper", "g", nz), _unbound("nz_lower", "g", nz)
    n_min, n_max = load_factor_limits_g(fd.ias_kt, aircraft)
    return (
        _status("nz_upper", "g", n_max, nz, n_max - nz, band),
        _status("nz_lower", "g", n_min, nz, nz - n_min, band),
    )


def is_airborne(fd: FlightData, aircraft: AircraftConfig) -> bool:
    """The ground guard: airspeed alive and above the ground height (NaN counts as not)."""
    return fd.ias_kt >= aircraft.min_flying_ias_kt and fd.height_agl_m > aircraft.ground_agl_m


def evaluate_envelope(fd: FlightData, aircraft: AircraftConfig) -> EnvelopeStatus:
    """All limits of section 4.1 for one FlightData sample, and the FLC's four proximities."""
    airborne = is_airborne(fd, aircraft)
    g_lo, g_up = gamma_limits(fd, aircraft, airborne)
    b_h, b_all = bank_limits(fd, aircraft)
    p_up, p_lo = pitch_limits(fd, aircraft)
    n_up, n_lo = nz_limits(fd, aircraft, airborne)
    limits = (g_up, g_lo, b_h, b_all, p_up, p_lo, n_up, n_lo)
    top = max(limits, key=_PROXIMITY)
    return EnvelopeStatus(
        limits=limits,
        gamma_prox=max(g_up.proximity, g_lo.proximity),
        pitch_prox=max(p_up.proximity, p_lo.proximity),
        bank_prox=max(b_h.proximity, b_all.proximity),
        envelope_prox=max(n_up.proximity, n_lo.proximity),
        binding=top.name if top.proximity > 0.0 else "none",
    )


# What the compiled evaluation reads of an AircraftConfig, in the order of _envelope.c's
# N_ enum; the units' factors follow (so the C file holds no number of its own).
NUMBERS = (
    "k_per_s", "vne_kt", "vs_kt", "vs_inverted_kt", "n_pos_g", "n_neg_g",
    "pitch_max_deg", "pitch_min_deg", "bank_max_deg", "min_flying_ias_kt", "ground_agl_m",
    "bank_height.wings_level_at_or_below_m", "bank_height.ramp_height_m",
    "bank_height.ramp_bank_deg", "bank_height.wings_level_tolerance_deg",
    "bands.gamma_deg", "bands.pitch_deg", "bands.bank_deg", "bands.nz_g",
)  # fmt: skip
# EnvelopeStatus.limits' names and units, in its order (_envelope.c's L_ enum).
LIMITS = (
    ("gamma_upper", "deg"), ("gamma_lower", "deg"), ("bank_height", "deg"), ("bank", "deg"),
    ("pitch_upper", "deg"), ("pitch_lower", "deg"), ("nz_upper", "g"), ("nz_lower", "g"),
)  # fmt: skip
# The FlightData fields it reads (_envelope.c's F_ enum).
READ = ("gamma_deg", "nx_g", "ias_kt", "bank_deg", "height_agl_m", "pitch_deg", "nz_g")


def compile_envelope(aircraft: AircraftConfig) -> Envelope:
    """``evaluate_envelope(fd, aircraft)`` as ``compile_envelope(aircraft).evaluate(fd)``:
    the aircraft's numbers read here, once (a reload builds a new one)."""
    numbers = [float(attrgetter(name)(aircraft)) for name in NUMBERS]
    return Envelope(
        (*numbers, KT_TO_MPS, G_MPS2, math.degrees(1.0)),
        tuple(name for name, _ in LIMITS),
        tuple(unit for _, unit in LIMITS),
        "none",
        FlightData,
        READ,
        LimitStatus,
        tuple(f.name for f in fields(LimitStatus)),
        EnvelopeStatus,
        tuple(f.name for f in fields(EnvelopeStatus)),
    )
