"""Values that flow between the three sides of the daemon.

Every value is a frozen, slotted dataclass with units in its field names. They are
separate from any wire struct: codecs turn bytes into these, never the other way round.

Data flow (docs/design.md)::

    AircraftState -> FlightData -> EnvelopeStatus -> FlcInputs -> FlcOutput -> TactileFrame
                                                                         TCU -> Telemetry
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

NUM_TACTORS = 16


class Quality(enum.Enum):
    """Quality of one field of the aircraft state, as FIX-Gateway flags its items."""

    FRESH = "fresh"  # received within its time-to-live
    OLD = "old"  # past its time-to-live: not shown as if current
    BAD = "bad"  # never received, not plausible (PLAUSIBLE), or flagged by the source


# What an aircraft this display serves can report, per AircraftState field (closed
# ranges). A value outside, or not a number, is not data: each source marks such a field
# BAD for that sample (:func:`screen`) and the logic reads it as missing. Generous on
# purpose (an F-16 stays far inside); a value beyond one is a broken or hostile sender.
PLAUSIBLE: Mapping[str, tuple[float, float]] = {
    "lat_deg": (-90.0, 90.0),
    "lon_deg": (-360.0, 360.0),
    "alt_msl_m": (-1000.0, 100_000.0),
    "alt_agl_m": (-1000.0, 100_000.0),
    "v_north_mps": (-2000.0, 2000.0),
    "v_east_mps": (-2000.0, 2000.0),
    "v_down_mps": (-2000.0, 2000.0),
    "ias_kt": (-1000.0, 4000.0),
    "tas_kt": (-1000.0, 4000.0),
    "pitch_deg": (-90.0, 90.0),
    "roll_deg": (-180.0, 180.0),
    "heading_true_deg": (-360.0, 360.0),
    "alpha_deg": (-180.0, 180.0),
    "beta_deg": (-180.0, 180.0),
    "nx_g": (-50.0, 50.0),
    "ny_g": (-50.0, 50.0),
    "nz_g": (-50.0, 50.0),
    "a_north_mps2": (-500.0, 500.0),
    "a_east_mps2": (-500.0, 500.0),
    "a_down_mps2": (-500.0, 500.0),
}


def plausible(name: str, value: float) -> bool:
    """True if ``value`` is a number inside field ``name``'s :data:`PLAUSIBLE` range."""
    lo, hi = PLAUSIBLE[name]
    return lo <= value <= hi  # False for NaN, and for +-inf since the bounds are finite


def screen(values: Mapping[str, float]) -> tuple[dict[str, float], frozenset[str]]:
    """``values`` with every implausible one replaced by NaN, and the names replaced.

    What every source runs on its fields before they become an AircraftState, so that no
    non-finite or impossible number is ever stored as a sample.
    """
    clean: dict[str, float] = {}
    bad: list[str] = []
    for name, value in values.items():
        if plausible(name, value):
            clean[name] = value
        else:
            clean[name] = math.nan
            bad.append(name)
    return clean, frozenset(bad)


@dataclass(frozen=True, slots=True)
class AircraftState:
    """One sample of the aircraft, from JSBSim or X-Plane.

    Angles in degrees, velocities in the local North-East-Down frame relative to the
    ground. A value the source does not provide is NaN; its quality is BAD.
    ``stamp_s`` holds, per field name, the daemon's monotonic time at which the field was
    last received (the JSBSim source stamps every field at every step). ``bad`` names
    fields the source itself flagged as invalid.
    """

    t_s: float  # source time: sim time for JSBSim, receive time for X-Plane
    lat_deg: float
    lon_deg: float
    alt_msl_m: float
    alt_agl_m: float
    v_north_mps: float
    v_east_mps: float
    v_down_mps: float
    ias_kt: float
    tas_kt: float
    pitch_deg: float
    roll_deg: float
    heading_true_deg: float
    alpha_deg: float = math.nan
    beta_deg: float = math.nan
    # Body-axis load factors (specific force / g): nz_g = +1 in level unaccelerated flight.
    nx_g: float = math.nan
    ny_g: float = math.nan
    nz_g: float = math.nan
    # NED acceleration relative to the ground; NaN when the source gives none.
    a_north_mps2: float = math.nan
    a_east_mps2: float = math.nan
    a_down_mps2: float = math.nan
    stamp_s: Mapping[str, float] = field(default_factory=dict)
    bad: frozenset[str] = frozenset()

    def read(
        self, names: tuple[str, ...], now_s: float, ttl_s: float
    ) -> tuple[dict[str, float], set[str]]:
        """The fields ``names`` in one pass: each one's value (NaN if the source flagged it
        or it is not plausible), and the names of those whose quality is not FRESH.

        Same rule as :meth:`quality`; the flight data reads 19 fields at every tick.
        """
        # hot path: one loop, not a call per field.
        stamps, bad = self.stamp_s, self.bad
        values: dict[str, float] = {}
        old: set[str] = set()
        for name in names:
            value = getattr(self, name)
            lo, hi = PLAUSIBLE[name]
            if lo <= value <= hi and name not in bad:  # plausible(), inline
                values[name] = value
                stamp = stamps.get(name)
                if stamp is None or not now_s - stamp <= ttl_s:  # "not <=": NaN is not fresh
                    old.add(name)
            else:
                values[name] = math.nan
                old.add(name)
        return values, old

    def quality(self, name: str, now_s: float, ttl_s: float) -> Quality:
        """Quality of field ``name`` at daemon time ``now_s`` with time-to-live ``ttl_s``."""
        if name in self.bad or not plausible(name, getattr(self, name)):
            return Quality.BAD
        stamp = self.stamp_s.get(name)
        if stamp is None:
            return Quality.BAD
        return Quality.FRESH if now_s - stamp <= ttl_s else Quality.OLD


# How a sim side hands each new state on (to the daemon's latest-value slot).
Publish = Callable[[AircraftState], None]


@dataclass(frozen=True, slots=True)
class PilotInput:
    """Cockpit controls, normalised: stick and rudder in [-1, 1], throttle in [0, 1]."""

    elevator: float  # +1 = stick fully back (nose up)
    aileron: float  # +1 = stick fully right
    rudder: float  # +1 = right pedal
    throttle: float


@dataclass(frozen=True, slots=True)
class FlightData:
    """What the display shows, derived from one AircraftState."""

    t_s: float
    gamma_deg: float  # flight-path climb angle, positive climbing
    turn_rate_dps: float  # heading rate of the velocity vector, positive turning right
    track_deg: float
    nz_g: float  # normal load factor
    nx_g: float  # load factor along the flight path (eq 11)
    ias_kt: float
    tas_kt: float
    ground_speed_mps: float
    pitch_deg: float
    bank_deg: float  # positive right wing down
    height_agl_m: float
    lat_deg: float
    lon_deg: float
    alt_msl_m: float
    valid: bool  # False when a field it depends on is OLD or BAD: no cue from stale data
    stale_fields: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class LimitStatus:
    """One flight-envelope limit (paper section 4.1).

    ``margin`` is in the limit's own unit and is positive inside the envelope.
    ``proximity`` is in [0, 1]: 0 far from the limit, 1 at or beyond it.
    ``binds`` is False when the limit does not apply (e.g. an arcsin argument outside
    [-1, 1] in eq 13-14): its margin is then +inf and its proximity 0.
    """

    name: str
    unit: str
    limit: float
    value: float
    margin: float
    proximity: float
    binds: bool = True

    @property
    def reached(self) -> bool:
        return self.binds and self.proximity >= 1.0


@dataclass(frozen=True, slots=True)
class EnvelopeStatus:
    """All limits of section 4.1 and the four proximities the FLC reads."""

    limits: tuple[LimitStatus, ...]
    gamma_prox: float  # max over the two gamma limits (eq 13-14)
    pitch_prox: float  # max over the two pitch limits
    bank_prox: float  # max over the height-dependent (eq 15) and the overall bank limit
    envelope_prox: float  # max over the load-factor limits (V-n diagram)
    binding: str  # name of the limit with the highest proximity

    def limit(self, name: str) -> LimitStatus:
        for item in self.limits:
            if item.name == name:
                return item
        raise KeyError(name)


@dataclass(frozen=True, slots=True)
class FlcInputs:
    """The six inputs of the paper's Mamdani controller (section 4.2)."""

    gamma_deg: float
    turn_rate_dps: float
    envelope_prox: float
    pitch_prox: float
    bank_prox: float
    gamma_prox: float


@dataclass(frozen=True, slots=True)
class FlcOutput:
    """Defuzzified outputs.

    ``vertical`` and ``side`` are positions on the output universes (term centres at
    0.5, 1.5, ... 9.5 for VBT8 .. VLT and RST8 .. SLT); ``frequency_hz`` in [25, 320].
    ``fallback`` is True when no rule fired and the safe value was substituted.
    """

    vertical: float
    side: float
    frequency_hz: float
    fallback: bool = False


class Cue(enum.Enum):
    """What the display is telling the pilot, most urgent last."""

    OFF = "off"
    DISPLAY = "display"  # flight path shown, no limit near
    ALERT_VERTICAL = "alert_vertical"  # gamma or pitch limit: the 8 vertical tactors
    ALERT_SIDE = "alert_side"  # bank limit: the 8 side tactors
    ALERT_ENVELOPE = "alert_envelope"  # load-factor limit: all 16
    NO_DATA = "no_data"  # the sim stream is stale: distinct pattern, no flight path


@dataclass(frozen=True, slots=True)
class TactorCommand:
    """What one motor does: spin at ``frequency_hz`` for ``on_ms``, rest ``off_ms``, repeat.

    ``frequency_hz == 0`` means off. ``off_ms == 0`` with a frequency means continuous.
    """

    frequency_hz: float = 0.0
    on_ms: int = 0
    off_ms: int = 0

    @property
    def active(self) -> bool:
        return self.frequency_hz > 0.0 and self.on_ms > 0


OFF = TactorCommand()


@dataclass(frozen=True, slots=True)
class TactileFrame:
    """Commands for all 16 tactors at one tick, indexed by tactor number - 1."""

    t_s: float
    tactors: tuple[TactorCommand, ...]
    cue: Cue

    def __post_init__(self) -> None:
        if len(self.tactors) != NUM_TACTORS:
            raise ValueError(f"a frame has {NUM_TACTORS} tactors, got {len(self.tactors)}")

    @classmethod
    def all_off(cls, t_s: float) -> TactileFrame:
        return cls(t_s=t_s, tactors=(OFF,) * NUM_TACTORS, cue=Cue.OFF)


@dataclass(frozen=True, slots=True)
class Telemetry:
    """What the TCU reports back (decoded from its TELEM message)."""

    device_ms: int  # TCU's own clock, milliseconds, wraps at 2**32
    ack_seq: int  # sequence number of the last command frame it applied
    armed: bool
    watchdog_tripped: bool  # latched until the host re-arms
    trip_count: int  # increments at every watchdog trip; the host echoes it to re-arm
    speeds_rad_s: tuple[float, ...]  # measured speed per tactor
    drive_v: tuple[float, ...]  # drive voltage per tactor, 0..5 V
    fault_mask: int  # bit i set: tactor i+1 reports a fault
    rx_frames: int  # valid frames received
    rx_errors: int  # frames dropped for CRC, length or framing errors


@dataclass(frozen=True, slots=True)
class TickRecord:
    """Everything the logic side computed at one tick: what the recorder stores."""

    t_s: float  # sim time of the state
    wall_s: float  # daemon wall-clock time (time.time()) of the tick
    state: AircraftState
    flight: FlightData
    envelope: EnvelopeStatus
    flc_in: FlcInputs
    flc_out: FlcOutput
    frame: TactileFrame
