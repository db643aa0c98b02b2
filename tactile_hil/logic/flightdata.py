"""AircraftState -> FlightData: the flight-path quantities the display shows (DESIGN.md 3.1).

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tactile_hil.model import AircraftState, FlightData

G_MPS2 = 9.80665
MIN_GROUND_SPEED_MPS = 1.0  # below this the track (and so chi_dot) is undefined: 0 is shown
TURN_RATE_TAU_S = 0.25  # low-pass of the differenced turn rate: X-Plane's 20-50 Hz jitter

_CORE = ("v_north_mps", "v_east_mps", "v_down_mps", "ias_kt", "tas_kt", "pitch_deg",
         "roll_deg", "alt_agl_m", "nz_g")  # fmt: skip
_NX_BODY = ("nx_g", "ny_g", "nz_g", "alpha_deg", "beta_deg")
_A_NED = ("a_north_mps2", "a_east_mps2", "a_down_mps2")


@dataclass(frozen=True, slots=True)
class TrackerMemory:
    """What :func:`flight_data` keeps between samples (for the differenced turn rate)."""

    t_s: float | None = None  # source time of the previous sample
    track_deg: float = 0.0
    turn_rate_dps: float = 0.0


def _stale(state: AircraftState, names: tuple[str, ...], now_s: float, ttl_s: float) -> list[str]:
    return state.not_fresh(names, now_s, ttl_s)


def _wrap180(angle_deg: float) -> float:
    return (angle_deg + 180.0) % 360.0 - 180.0


def nx_path_from_body(
    nx_g: float, ny_g: float, nz_g: float, alpha_deg: float, beta_deg: float
) -> float:
    """Body specific force (nz_g = +1 level, body z down so f_z = -nz_g) on the wind x axis,
    x_w = (cos a cos b, sin b, sin a cos b) in body axes."""
    a, b = math.radians(alpha_deg), math.radians(beta_deg)
    return nx_g * math.cos(a) * math.cos(b) + ny_g * math.sin(b) - nz_g * math.sin(a) * math.cos(b)


def flight_data(
    state: AircraftState, now_s: float, ttl_s: float, memory: TrackerMemory
) -> tuple[FlightData, TrackerMemory]:
    """Derive FlightData from ``state`` at daemon time ``now_s`` (s).

    ``ttl_s`` is the time-to-live of a state field; a field this output depends on that
    is OLD or BAD makes the result ``valid=False`` and is named in ``stale_fields``.
    """
    stale = _stale(state, _CORE, now_s, ttl_s)
    vn, ve, vd = state.v_north_mps, state.v_east_mps, state.v_down_mps
    ground_mps = math.hypot(vn, ve)
    speed_mps = math.hypot(ground_mps, vd)
    moving = ground_mps >= MIN_GROUND_SPEED_MPS
    gamma_rad = math.atan2(-vd, ground_mps) if speed_mps >= MIN_GROUND_SPEED_MPS else 0.0
    track_deg = math.degrees(math.atan2(ve, vn)) % 360.0 if moving else memory.track_deg

    acc_stale = _stale(state, _A_NED, now_s, ttl_s)
    if not acc_stale and moving:
        chi_dot = (vn * state.a_east_mps2 - ve * state.a_north_mps2) / (ground_mps * ground_mps)
        turn_rate_dps = math.degrees(chi_dot)
    elif memory.t_s is not None and state.t_s > memory.t_s and moving:
        dt = state.t_s - memory.t_s
        raw = _wrap180(track_deg - memory.track_deg) / dt
        turn_rate_dps = memory.turn_rate_dps + (raw - memory.turn_rate_dps) * min(
            1.0, dt / TURN_RATE_TAU_S
        )
    elif memory.t_s is not None and state.t_s == memory.t_s:
        turn_rate_dps = memory.turn_rate_dps  # the same sample again: nothing new
    else:
        turn_rate_dps = 0.0
        if memory.t_s is None and moving:
            stale += [n for n in ("a_north_mps2", "a_east_mps2") if n in acc_stale]

    body_stale = _stale(state, _NX_BODY, now_s, ttl_s)
    if not body_stale:
        nx_g = nx_path_from_body(state.nx_g, state.ny_g, state.nz_g, state.alpha_deg,
                                 state.beta_deg)  # fmt: skip
    elif not acc_stale and speed_mps >= MIN_GROUND_SPEED_MPS:
        along = vn * state.a_north_mps2 + ve * state.a_east_mps2 + vd * state.a_down_mps2
        nx_g = along / speed_mps / G_MPS2 + math.sin(gamma_rad)
    else:
        nx_g = math.nan
        stale += [n for n in body_stale if n not in stale]

    fd = FlightData(
        t_s=state.t_s,
        gamma_deg=math.degrees(gamma_rad),
        turn_rate_dps=turn_rate_dps,
        track_deg=track_deg,
        nz_g=state.nz_g,
        nx_g=nx_g,
        ias_kt=state.ias_kt,
        tas_kt=state.tas_kt,
        ground_speed_mps=ground_mps,
        pitch_deg=state.pitch_deg,
        bank_deg=state.roll_deg,
        height_agl_m=state.alt_agl_m,
        lat_deg=state.lat_deg,
        lon_deg=state.lon_deg,
        alt_msl_m=state.alt_msl_m,
        valid=not stale,
        stale_fields=tuple(stale),
    )
    return fd, TrackerMemory(t_s=state.t_s, track_deg=track_deg, turn_rate_dps=turn_rate_dps)


class FlightDataTracker:
    """Holds the memory of :func:`flight_data` between samples (still pure: time passed in)."""

    def __init__(self, ttl_s: float) -> None:
        self.ttl_s = ttl_s
        self.memory = TrackerMemory()

    def update(self, state: AircraftState, now_s: float) -> FlightData:
        fd, self.memory = flight_data(state, now_s, self.ttl_s, self.memory)
        return fd
