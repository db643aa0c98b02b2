"""An X-Plane stand-in for end-to-end tests, written from Laminar's description of X-Plane's
UDP interface ("Exchanging Data with X-Plane") and its DataRefs list, with nothing but
``struct`` and ``socket``: it shares no code (and no dataref map) with the project's X-Plane
codec, so a mistake made on both sides of that codec cannot hide here.

What it does, as X-Plane 11 does it:

* it receives on one UDP port; an ``RREF`` request is ``"RREF\\0"``, int32 frequency (per
  second, 0 = stop), int32 index chosen by the client, and a 400-byte NUL-padded dataref
  name, 413 bytes in all, little-endian;
* it answers from that same port to the address the request came from, with
  ``"RREF,"`` and (int32 index, float32 value) pairs, at most 183 to a datagram (1472
  bytes of payload), every value a float32 whatever the dataref's type;
* a dataref it does not know is answered with 0.0 (and remembered, for the test to see).

The flight is set by the test (``fly``): level, a steady climb, or a level turn, at
constant true airspeed. Values are in X-Plane's own units and frames: the local velocity is
in the OpenGL frame (x east, y up, z south), ``true_airspeed`` in m/s, ``indicated_airspeed``
in knots, ``elevation`` in metres, the three load factors with ``g_nrml`` = +1 in level
flight; every other packet type is counted and ignored.
"""

from __future__ import annotations

import math
import socket
import struct
import threading
import time
from dataclasses import dataclass, field

G_MPS2 = 9.80665
EARTH_RADIUS_M = 6_371_000.0
KT_MPS = 1852.0 / 3600.0
MAX_PAIRS = 183  # (1472 - 5) // 8
REQUEST = struct.Struct("<4sxii400s")  # 413 bytes
PAIR = struct.Struct("<if")
VERSION = 115501  # X-Plane 11.55r1, as sim/version/xplane_internal_version reads
# The loaded aircraft's ICAO code: byte[40], read element by element, each byte's code
# as a float, NUL after the last character (X-Plane 11 has no acf_relative_path).
ICAO = b"C172"
AIRCRAFT = {
    **{f"sim/aircraft/view/acf_ICAO[{i}]": float((ICAO + bytes(40))[i]) for i in range(40)},
    "sim/aircraft/view/acf_Vne": 158.0,  # kias, as Plane Maker's C172 has them
    "sim/aircraft/view/acf_Vs": 48.0,
    "sim/aircraft/view/acf_Vso": 40.0,
    "sim/aircraft/view/acf_Vfe": 85.0,
    "sim/aircraft/view/acf_Gpos": 3.8,
    "sim/aircraft/view/acf_Gneg": 1.52,
}


@dataclass(frozen=True, slots=True)
class Flight:
    """What the aircraft does: climb angle and turn rate held constant."""

    gamma_deg: float = 0.0
    turn_dps: float = 0.0  # positive: turning right


@dataclass
class Aircraft:
    """The stand-in's aircraft, moved along by ``advance`` (flat earth near 47 N 8 E)."""

    tas_mps: float = 100.0 * KT_MPS
    alpha_deg: float = 4.0
    lat_deg: float = 47.0
    lon_deg: float = 8.0
    elevation_m: float = 1500.0
    heading_deg: float = 0.0
    flight: Flight = field(default_factory=Flight)

    def advance(self, dt_s: float) -> None:
        north, east, up = self.velocity_neu()
        self.lat_deg += math.degrees(north * dt_s / EARTH_RADIUS_M)
        self.lon_deg += math.degrees(
            east * dt_s / (EARTH_RADIUS_M * math.cos(math.radians(self.lat_deg)))
        )
        self.elevation_m += up * dt_s
        self.heading_deg = (self.heading_deg + self.flight.turn_dps * dt_s) % 360.0

    def velocity_neu(self) -> tuple[float, float, float]:
        gamma, psi = math.radians(self.flight.gamma_deg), math.radians(self.heading_deg)
        horizontal = self.tas_mps * math.cos(gamma)
        return (
            horizontal * math.cos(psi),
            horizontal * math.sin(psi),
            self.tas_mps * math.sin(gamma),
        )

    def datarefs(self) -> dict[str, float]:
        """Every dataref this stand-in serves, by its Laminar name, in X-Plane's units."""
        north, east, up = self.velocity_neu()
        gamma = math.radians(self.flight.gamma_deg)
        omega = math.radians(self.flight.turn_dps)
        # Coordinated level-ish turn: the lift tilts by the bank that gives V * omega sideways.
        bank = math.atan2(self.tas_mps * omega, G_MPS2)
        pitch = self.flight.gamma_deg + self.alpha_deg
        # Steady flight: the specific force is 1 g up (and V*omega towards the turn's centre),
        # seen in body axes: along x sin(pitch), normal cos(pitch) / cos(bank).
        theta = math.radians(pitch)
        return {
            **AIRCRAFT,
            "sim/version/xplane_internal_version": float(VERSION),
            "sim/flightmodel/position/latitude": self.lat_deg,
            "sim/flightmodel/position/longitude": self.lon_deg,
            "sim/flightmodel/position/elevation": self.elevation_m,
            "sim/flightmodel/position/y_agl": self.elevation_m - 400.0,
            "sim/flightmodel/position/local_vx": east,  # OpenGL x: east
            "sim/flightmodel/position/local_vy": up,  # y: up
            "sim/flightmodel/position/local_vz": -north,  # z: south
            "sim/flightmodel/position/indicated_airspeed": 90.0,  # knots
            "sim/flightmodel/position/true_airspeed": self.tas_mps,  # m/s
            "sim/flightmodel/position/true_theta": pitch,
            "sim/flightmodel/position/true_phi": math.degrees(bank),
            "sim/flightmodel/position/true_psi": self.heading_deg,
            "sim/flightmodel/position/alpha": self.alpha_deg,
            "sim/flightmodel/position/beta": 0.0,
            "sim/flightmodel/position/vpath": math.degrees(gamma),
            "sim/flightmodel/forces/g_axil": math.sin(theta),
            "sim/flightmodel/forces/g_side": 0.0,
            "sim/flightmodel/forces/g_nrml": math.cos(theta) / math.cos(bank),
        }


@dataclass
class Subscription:
    name: str
    freq_hz: int


class XPlaneStandIn:
    """A UDP X-Plane on 127.0.0.1 (any free port), served by a thread until ``close``."""

    def __init__(self, rate_hz: float = 50.0) -> None:
        self.aircraft = Aircraft()
        self.unknown: set[str] = set()
        self.ignored_packets = 0
        self.replies_sent = 0
        self.error: BaseException | None = None  # what ended the serving thread, if anything
        self._subs: dict[tuple[str, int], dict[int, Subscription]] = {}
        self._lock = threading.Lock()
        self._period_s = 1.0 / rate_hz
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind(("127.0.0.1", 0))
        self._sock.settimeout(self._period_s)
        self.port: int = self._sock.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="xplane-standin", daemon=True)
        self._thread.start()

    def fly(self, flight: Flight) -> None:
        with self._lock:
            self.aircraft.flight = flight

    def subscribed(self) -> set[str]:
        with self._lock:
            return {s.name for subs in self._subs.values() for s in subs.values()}

    def close(self) -> None:
        self._stop.set()
        self._thread.join(5.0)
        self._sock.close()

    def _serve(self) -> None:
        try:
            self._loop()
        except BaseException as exc:  # the test asserts there was none
            self.error = exc
            raise

    def _loop(self) -> None:
        last_s = time.monotonic()
        while not self._stop.is_set():
            try:
                data, addr = self._sock.recvfrom(2048)
                self._receive(data, addr)
            except TimeoutError:
                pass
            now = time.monotonic()
            if now - last_s >= self._period_s:
                with self._lock:
                    self.aircraft.advance(now - last_s)
                self._reply_all()
                last_s = now

    def _receive(self, data: bytes, addr: tuple[str, int]) -> None:
        if len(data) != REQUEST.size or data[:4] != b"RREF":
            self.ignored_packets += 1
            return
        _, freq_hz, index, raw = REQUEST.unpack(data)
        name = raw.split(b"\0", 1)[0].decode("ascii")
        with self._lock:
            subs = self._subs.setdefault(addr, {})
            if freq_hz == 0:
                subs.pop(index, None)
            else:
                subs[index] = Subscription(name, freq_hz)

    def _reply_all(self) -> None:
        with self._lock:
            values = self.aircraft.datarefs()
            wanted = {addr: dict(subs) for addr, subs in self._subs.items() if subs}
        for addr, subs in wanted.items():
            pairs = []
            for index, sub in subs.items():
                if sub.name not in values:
                    self.unknown.add(sub.name)
                pairs.append(PAIR.pack(index, values.get(sub.name, 0.0)))
            for at in range(0, len(pairs), MAX_PAIRS):
                self._sock.sendto(b"RREF," + b"".join(pairs[at : at + MAX_PAIRS]), addr)
                self.replies_sent += 1
