"""AircraftState -> FlightData: the flight-path quantities the display shows.

Pure: :func:`flight_data` takes the state, the daemon time and the previous memory and
returns the FlightData and the new memory; :class:`FlightDataTracker` holds the memory
for callers that want an object.

- gamma: the kinematic flight-path climb angle, atan2(-v_down, ground speed).
- turn rate: the rate of the ground track chi of the velocity vector, not derived from
  bank: chi_dot = (v_n a_e - v_e a_n) / (v_n^2 + v_e^2) when the source gives NED
  accelerations, else the low-passed difference of successive tracks.
- n_x: the specific force along the flight path in g, so that eq 11 holds:
  dV/dt = g n_x - g sin(gamma). From body load factors rotated into the wind axes when
  alpha and beta are fresh, else n_x = (a . v / |v|) / g + sin(gamma).

Compiled: the C extension ``_flightdata`` computes :func:`flight_data` bit for bit
(tests/test_flightdata_core.py) from the names, bounds and constants here and in model.py;
:class:`FlightDataTracker` runs that one, since a tick comes after an idle wait with cold
caches. :func:`flight_data` stays the definition.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tactile_hil.errors import compiled
from tactile_hil.model import PLAUSIBLE, AircraftState, FlightData
from tactile_hil.units import G_MPS2

with compiled("tactile_hil.logic._flightdata"):
    from tactile_hil.logic._flightdata import Core

MIN_GROUND_SPEED_MPS = 1.0  # below this the track (and so chi_dot) is undefined: 0 is shown
TURN_RATE_TAU_S = 0.25  # low-pass of the differenced turn rate: X-Plane's 20-50 Hz jitter

_V_NED = ("v_north_mps", "v_east_mps", "v_down_mps")
_CORE = (*_V_NED, "ias_kt", "tas_kt", "pitch_deg", "roll_deg", "alt_agl_m", "nz_g")
_NX_BODY = ("nx_g", "ny_g", "nz_g", "alpha_deg", "beta_deg")
_A_NED = ("a_north_mps2", "a_east_mps2", "a_down_mps2")
# Every field read, once per sample: the ones above, and those passed on as they are.
_READ = tuple(dict.fromkeys((*_CORE, *_NX_BODY, *_A_NED, "lat_deg", "lon_deg", "alt_msl_m")))


@dataclass(frozen=True, slots=True)
class TrackerMemory:
    """What :func:`flight_data` keeps between samples (for the differenced turn rate).

    Written only from a sample the display accepts (or the first one of a stream, whose
    track the second one needs), so a rejected sample leaves no trace in it.
    """

    t_s: float | None = None  # source time of the previous sample
    track_deg: float = 0.0
    turn_rate_dps: float = 0.0


# What a stream without NED accelerations lacks at its first sample (no track to difference).
_FIRST_SAMPLE = ("a_north_mps2", "a_east_mps2")


def _wrap180(angle_deg: float) -> float:
    return (angle_deg + 180.0) % 360.0 - 180.0


def nx_path_from_body(
    nx_g: float, ny_g: float, nz_g: float, alpha_deg: float, beta_deg: float
) -> float:
    """Body specific force (nz_g = +1 level, body z down so f_z = -nz_g) on the wind x axis,
    x_w = (cos a cos b, sin b, sin a cos b) in body axes."""
    a, b = math.radians(alpha_deg), math.radians(beta_deg)
    return nx_g * math.cos(a) * math.cos(b) + ny_g * math.sin(b) - nz_g * math.sin(a) * math.cos(b)


def _differenced(track_deg: float, t_s: float, memory: TrackerMemory) -> float:
    """The low-passed rate of the track since ``memory``'s sample (``t_s`` after it).

    m + (raw - m) * min(1, dt / tau) with raw = delta / dt, written so that a tiny dt
    cannot overflow raw.
    """
    assert memory.t_s is not None
    dt = t_s - memory.t_s
    delta = _wrap180(track_deg - memory.track_deg)
    if dt >= TURN_RATE_TAU_S:
        return delta / dt
    return memory.turn_rate_dps + (delta - memory.turn_rate_dps * dt) / TURN_RATE_TAU_S


def _turn_rate_without_acceleration(
    track_deg: float, t_s: float, moving: bool, memory: TrackerMemory
) -> tuple[float, tuple[str, ...]]:
    """The differenced turn rate, and what is missing for one (the first sample's case)."""
    if memory.t_s is not None and t_s > memory.t_s and moving:
        return _differenced(track_deg, t_s, memory), ()
    if memory.t_s is not None and t_s == memory.t_s:
        return memory.turn_rate_dps, ()  # the same sample again: nothing new
    return 0.0, _FIRST_SAMPLE if memory.t_s is None and moving else ()


def _nx(
    values: dict[str, float], old: set[str], gamma_rad: float, acc_ok: bool
) -> tuple[float, list[str]]:
    """n_x along the flight path, and the fields missing for it (none if it is known)."""
    body_stale = [n for n in _NX_BODY if n in old]
    if not body_stale:
        return nx_path_from_body(*[values[n] for n in _NX_BODY]), []
    vn, ve, vd = [values[n] for n in _V_NED]
    speed_mps = math.hypot(vn, ve, vd)
    if acc_ok and speed_mps >= MIN_GROUND_SPEED_MPS:
        an, ae, ad = [values[n] for n in _A_NED]
        along = vn * an + ve * ae + vd * ad
        return along / speed_mps / G_MPS2 + math.sin(gamma_rad), []
    return math.nan, body_stale


def flight_data(
    state: AircraftState, now_s: float, ttl_s: float, memory: TrackerMemory
) -> tuple[FlightData, TrackerMemory]:
    """Derive FlightData from ``state`` at daemon time ``now_s`` (s).

    ``ttl_s`` is the time-to-live of a state field; a field this output depends on that
    is OLD or BAD makes the result ``valid=False`` and is named in ``stale_fields``, as is
    ``t_s`` when not finite and ``turn_rate_dps`` when it cannot be computed. A BAD field
    is NaN in the result: no implausible number passes through. The memory comes back
    unchanged unless the sample is accepted.
    """
    v, old = state.read(_READ, now_s, ttl_s)
    stale = [n for n in _CORE if n in old]
    t_s = state.t_s
    if not math.isfinite(t_s):
        stale.append("t_s")
    vn, ve, vd = v["v_north_mps"], v["v_east_mps"], v["v_down_mps"]
    ground_mps = math.hypot(vn, ve)
    moving = ground_mps >= MIN_GROUND_SPEED_MPS
    moves = math.hypot(ground_mps, vd) >= MIN_GROUND_SPEED_MPS
    gamma_rad = math.atan2(-vd, ground_mps) if moves else 0.0
    track_deg = math.degrees(math.atan2(ve, vn)) % 360.0 if moving else memory.track_deg
    acc_stale = [n for n in _A_NED if n in old]
    first: tuple[str, ...] = ()
    if not acc_stale and moving:
        an, ae = v["a_north_mps2"], v["a_east_mps2"]
        turn_rate_dps = math.degrees((vn * ae - ve * an) / (ground_mps * ground_mps))
    else:
        turn_rate_dps, first = _turn_rate_without_acceleration(track_deg, t_s, moving, memory)
        first = tuple(n for n in first if n in acc_stale)
    stale += first
    if not math.isfinite(turn_rate_dps):
        stale.append("turn_rate_dps")
    nx_g, nx_missing = _nx(v, old, gamma_rad, not acc_stale)
    stale += [n for n in nx_missing if n not in stale]

    fd = FlightData(
        t_s=t_s,
        gamma_deg=math.degrees(gamma_rad),
        turn_rate_dps=turn_rate_dps,
        track_deg=track_deg,
        nx_g=nx_g,
        ground_speed_mps=ground_mps,
        nz_g=v["nz_g"],
        ias_kt=v["ias_kt"],
        tas_kt=v["tas_kt"],
        pitch_deg=v["pitch_deg"],
        bank_deg=v["roll_deg"],
        height_agl_m=v["alt_agl_m"],
        lat_deg=v["lat_deg"],
        lon_deg=v["lon_deg"],
        alt_msl_m=v["alt_msl_m"],
        valid=not stale,
        stale_fields=tuple(stale),
    )
    # The first sample of a stream is kept although it cannot show a turn rate yet, unless
    # something else is wrong with it too.
    if stale and not (first and all(n in _FIRST_SAMPLE for n in stale)):
        return fd, memory
    return fd, TrackerMemory(t_s=t_s, track_deg=track_deg, turn_rate_dps=turn_rate_dps)


# What the compiled flight_data is given, in the order of _flightdata.c's enums: the fields
# read (R_, then the state's other slots S_), the FlightData (F_) and memory (M_) fields.
_STATE_SLOTS = (*_READ, "t_s", "stamp_s", "bad")
_FD_FIELDS = (
    "t_s", "gamma_deg", "turn_rate_dps", "track_deg", "nx_g", "ground_speed_mps", "nz_g",
    "ias_kt", "tas_kt", "pitch_deg", "bank_deg", "height_agl_m", "lat_deg", "lon_deg",
    "alt_msl_m", "valid", "stale_fields",
)  # fmt: skip
_MEMORY_FIELDS = ("t_s", "track_deg", "turn_rate_dps")
COMPILED = Core(
    (MIN_GROUND_SPEED_MPS, TURN_RATE_TAU_S, G_MPS2, math.degrees(1.0), math.radians(1.0)),
    tuple(bound for name in _READ for bound in PLAUSIBLE[name]),
    AircraftState,
    _STATE_SLOTS,
    FlightData,
    _FD_FIELDS,
    TrackerMemory,
    _MEMORY_FIELDS,
    math.nan,
    math.hypot,
)


class FlightDataTracker:
    """Holds the memory of :func:`flight_data` between samples (still pure: time passed in)."""

    def __init__(self, ttl_s: float) -> None:
        self.ttl_s = ttl_s
        self.memory = TrackerMemory()

    def update(self, state: AircraftState, now_s: float) -> FlightData:
        fd, self.memory = COMPILED.flight_data(state, now_s, self.ttl_s, self.memory)
        return fd
