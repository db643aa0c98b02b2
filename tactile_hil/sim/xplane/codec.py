"""Sans-IO codec for X-Plane's native UDP messages: bytes in, values out, no sockets.

Layouts are those of X-Plane's UDP documentation (docs/xplane.md). Every message starts with a
5-byte prologue: four ASCII letters and one byte that X-Plane itself sets to anything
(`DATA*`, `DATA@`, `RREF,`, `RREFO`, `DREF+`), so incoming packets are matched on the
first four bytes only and the fifth is never checked. We send the fifth byte as NUL.
All fields are tightly packed and little-endian; denormals and negative zero are values.

Two decoders, because one tag means two layouts depending on direction (an `RREF`
request and a 51-pair `RREF` reply are both 413 bytes):

* :func:`decode_from_xplane` reads what X-Plane sends (DATA, RREF replies, DREF+, BECN);
* :func:`decode_to_xplane` reads what a client sends (DATA input, RREF requests, DREF,
  VEHX/VEHS, CMND); the test-harness X-Plane uses it.

Neither raises: a truncated, oversized, unknown or inconsistent packet gives ``None`` and
is counted in the :class:`DecodeStats` passed in.
"""

from __future__ import annotations

import enum
import math
import re
import struct
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

PROLOGUE_LEN = 5
NOT_SENT = -999.0  # DATA: "not sent" on output, "leave alone" on input (spec)
DATA_ROW_LEN = 36  # int32 index + 8 float32
DATA_MAX_INDEX = 199  # sim/network/dataout/data_to_internet is int[200]
RREF_REQUEST_LEN = 413
RREF_MAX_PAIRS = 183  # X-Plane fills at most a 1472-byte payload (Münzel, §2)
DREF_LEN = 509
DREF_NAME_LEN = 500
RREF_NAME_LEN = 400
VEHX_LEN = 45
BECN_MAX_LEN = 21 + 500 + 2  # the spec's computer_name[500] plus the RakNet port
CMND_MAX_LEN = PROLOGUE_LEN + 500
AIRCRAFT_SLOTS = 20  # override_planepath is int[20]: aircraft 0 (user) .. 19

_ROW = struct.Struct("<i8f")
_PAIR = struct.Struct("<if")
_RREF_REQ = struct.Struct("<ii400s")
_DREF = struct.Struct("<f500s")
_VEHX = struct.Struct("<idddfff")
_BECN_HEAD = struct.Struct("<BBiiIH")
_USHORT = struct.Struct("<H")
# Dataref and command names: printable ASCII without spaces (DataRefs.txt and Commands.txt).
_NAME = re.compile(rb"[!-~]+")


class Drop(enum.Enum):
    """Why a packet was dropped."""

    TRUNCATED = "truncated"  # shorter than its layout, or a partial row/pair
    OVERSIZED = "oversized"  # longer than its layout or than X-Plane ever sends
    UNKNOWN = "unknown"  # tag this decoder does not read
    INCONSISTENT = "inconsistent"  # right size, impossible content


@dataclass(slots=True)
class DecodeStats:
    """Counters of one decoder's input; mutated in place, never raises."""

    decoded: int = 0
    truncated: int = 0
    oversized: int = 0
    unknown: int = 0
    inconsistent: int = 0

    @property
    def dropped(self) -> int:
        return self.truncated + self.oversized + self.unknown + self.inconsistent

    def count(self, drop: Drop) -> None:
        setattr(self, drop.value, getattr(self, drop.value) + 1)


@dataclass(frozen=True, slots=True)
class DataRow:
    """One DATA row: group ``index`` and its 8 float32 slots, -999 for "not sent"."""

    index: int
    values: tuple[float, ...]

    def slot(self, i: int) -> float | None:
        """Slot ``i`` (0-based), or None when X-Plane marked it not sent."""
        value = self.values[i]
        return None if value == NOT_SENT else value


@dataclass(frozen=True, slots=True)
class DataPacket:
    rows: tuple[DataRow, ...]


@dataclass(frozen=True, slots=True)
class RrefReply:
    """(sender index, value) pairs; values are float32 whatever the dataref's type."""

    values: tuple[tuple[int, float], ...]


@dataclass(frozen=True, slots=True)
class RrefRequest:
    """Subscribe ``dataref`` at ``freq_hz`` (0 unsubscribes), replies tagged ``index``."""

    freq_hz: int
    index: int
    dataref: str


@dataclass(frozen=True, slots=True)
class DrefValue:
    """A DREF write (client to X-Plane) or a DREF+ "Dataref Read/Write" output row."""

    dataref: str
    value: float


@dataclass(frozen=True, slots=True)
class VehicleSet:
    """VEHX (``stop_physics``: X-Plane's flight model stops) or VEHS (moves it once)."""

    aircraft: int  # 0 = the user's aircraft
    lat_deg: float
    lon_deg: float
    ele_msl_m: float
    heading_true_deg: float
    pitch_deg: float
    roll_deg: float
    stop_physics: bool = True


@dataclass(frozen=True, slots=True)
class Beacon:
    """BECN discovery beacon (spec §"DISCOVER X-PLANE BY A BEACON")."""

    major: int  # beacon_major_version: 1 for 10.40 .. 12
    minor: int  # 2 from 11.50 on: adds raknet_port
    host_id: int  # 1 X-Plane, 2 PlaneMaker
    version: int  # e.g. 115501 = 11.55r1, 121400 = 12.1.4
    role: int  # 1 master, 2 external visual, 3 IOS
    port: int  # where X-Plane receives: send requests here
    computer_name: str
    raknet_port: int | None = None  # does not accept dataref requests


@dataclass(frozen=True, slots=True)
class Command:
    name: str


FromXPlane = DataPacket | RrefReply | DrefValue | Beacon
ToXPlane = DataPacket | RrefRequest | DrefValue | VehicleSet | Command


def _name(field: bytes, terminated: bool) -> str | None:
    """The NUL-terminated name at the start of ``field``, or None when it is not one."""
    end = field.find(b"\0")
    if end < 0:
        if terminated:
            return None
        end = len(field)
    raw = field[:end]
    return raw.decode("ascii") if _NAME.fullmatch(raw) else None


def _data(pkt: bytes) -> DataPacket | Drop:
    body = len(pkt) - PROLOGUE_LEN
    n, rest = divmod(body, DATA_ROW_LEN)
    if n == 0 or rest:
        return Drop.TRUNCATED
    if n > DATA_MAX_INDEX + 1:
        return Drop.OVERSIZED
    rows = []
    seen: set[int] = set()
    for fields in _ROW.iter_unpack(memoryview(pkt)[PROLOGUE_LEN:]):
        index = fields[0]
        if not 0 <= index <= DATA_MAX_INDEX or index in seen:
            return Drop.INCONSISTENT
        seen.add(index)
        rows.append(DataRow(index, fields[1:]))
    return DataPacket(tuple(rows))


def _rref_reply(pkt: bytes) -> RrefReply | Drop:
    n, rest = divmod(len(pkt) - PROLOGUE_LEN, _PAIR.size)
    if n == 0 or rest:
        return Drop.TRUNCATED
    if n > RREF_MAX_PAIRS:
        return Drop.OVERSIZED
    pairs = tuple(_PAIR.iter_unpack(memoryview(pkt)[PROLOGUE_LEN:]))
    if min(pairs)[0] < 0:  # tuples compare by index first: the smallest one, in C
        return Drop.INCONSISTENT
    return RrefReply(pairs)


def _fixed(pkt: bytes, size: int) -> Drop | None:
    if len(pkt) < size:
        return Drop.TRUNCATED
    return Drop.OVERSIZED if len(pkt) > size else None


def _dref(pkt: bytes) -> DrefValue | Drop:
    bad = _fixed(pkt, DREF_LEN)
    if bad:
        return bad
    value, raw = _DREF.unpack_from(pkt, PROLOGUE_LEN)
    name = _name(raw, terminated=True)
    return Drop.INCONSISTENT if name is None else DrefValue(name, value)


def _rref_request(pkt: bytes) -> RrefRequest | Drop:
    bad = _fixed(pkt, RREF_REQUEST_LEN)
    if bad:
        return bad
    freq, index, raw = _RREF_REQ.unpack_from(pkt, PROLOGUE_LEN)
    name = _name(raw, terminated=True)
    if name is None or freq < 0 or index < 0:
        return Drop.INCONSISTENT
    return RrefRequest(freq, index, name)


def _vehicle(pkt: bytes) -> VehicleSet | Drop:
    bad = _fixed(pkt, VEHX_LEN)
    if bad:
        return bad
    p, lat, lon, ele, hdg, pitch, roll = _VEHX.unpack_from(pkt, PROLOGUE_LEN)
    # Comparisons are False for NaN, so NaN fails these ranges too.
    if not (
        0 <= p < AIRCRAFT_SLOTS
        and -90.0 <= lat <= 90.0
        and -180.0 <= lon <= 180.0
        and all(math.isfinite(v) for v in (ele, hdg, pitch, roll))
    ):
        return Drop.INCONSISTENT
    return VehicleSet(p, lat, lon, ele, hdg, pitch, roll, stop_physics=pkt[3:4] == b"X")


def _beacon(pkt: bytes) -> Beacon | Drop:
    head_end = PROLOGUE_LEN + _BECN_HEAD.size
    if len(pkt) < head_end + 1:
        return Drop.TRUNCATED
    if len(pkt) > BECN_MAX_LEN:
        return Drop.OVERSIZED
    major, minor, host_id, version, role, port = _BECN_HEAD.unpack_from(pkt, PROLOGUE_LEN)
    # Abort on another major version (spec); this also rejects the XPC plugin's beacon,
    # whose byte 5 reads as major 113.
    if major != 1 or minor < 1 or port == 0 or version <= 0:
        return Drop.INCONSISTENT
    end = pkt.find(b"\0", head_end)
    if end < 0:
        return Drop.TRUNCATED
    name = pkt[head_end:end].decode("utf-8", errors="replace")
    tail = pkt[end + 1 :]
    raknet: int | None = None
    if minor >= 2:
        # The name is NUL-terminated and the port follows it; tolerate the spec's
        # fixed name[500] too, where zero padding sits between (port = last 2 bytes).
        if len(tail) < 2:
            return Drop.TRUNCATED
        if tail[:-2].strip(b"\0"):
            return Drop.INCONSISTENT
        (raknet,) = _USHORT.unpack_from(tail, len(tail) - 2)
    elif tail.strip(b"\0"):
        return Drop.INCONSISTENT
    return Beacon(major, minor, host_id, version, role, port, name, raknet)


def _command(pkt: bytes) -> Command | Drop:
    if len(pkt) <= PROLOGUE_LEN:
        return Drop.TRUNCATED
    if len(pkt) > CMND_MAX_LEN:
        return Drop.OVERSIZED
    name = _name(pkt[PROLOGUE_LEN:], terminated=False)
    return Drop.INCONSISTENT if name is None else Command(name)


_Parser = Callable[[bytes], object]
_FROM_XPLANE: dict[bytes, _Parser] = {
    b"DATA": _data,
    b"RREF": _rref_reply,
    b"DREF": _dref,
    b"BECN": _beacon,
}
_TO_XPLANE: dict[bytes, _Parser] = {
    b"DATA": _data,
    b"RREF": _rref_request,
    b"DREF": _dref,
    b"VEHX": _vehicle,
    b"VEHS": _vehicle,
    b"CMND": _command,
}


def _decode(pkt: bytes, table: dict[bytes, _Parser], stats: DecodeStats) -> object | None:
    parser = table.get(bytes(pkt[:4])) if len(pkt) >= PROLOGUE_LEN else None
    if parser is None:
        stats.count(Drop.TRUNCATED if len(pkt) < PROLOGUE_LEN else Drop.UNKNOWN)
        return None
    result = parser(pkt)
    if isinstance(result, Drop):
        stats.count(result)
        return None
    stats.decoded += 1
    return result


def decode_from_xplane(pkt: bytes, stats: DecodeStats) -> FromXPlane | None:
    """Decode one datagram X-Plane sent; None (and a count in ``stats``) if dropped."""
    return _decode(pkt, _FROM_XPLANE, stats)  # type: ignore[return-value]


def decode_to_xplane(pkt: bytes, stats: DecodeStats) -> ToXPlane | None:
    """Decode one datagram a client sent to X-Plane; None (and a count) if dropped."""
    return _decode(pkt, _TO_XPLANE, stats)  # type: ignore[return-value]


# Encoders. They raise ValueError for arguments no X-Plane accepts (a configuration or
# programming error, never a hot-path condition).


def _name_field(name: str, size: int) -> bytes:
    raw = name.encode("ascii", errors="replace")
    if not _NAME.fullmatch(raw) or len(raw) >= size:
        raise ValueError(f"not a name X-Plane accepts in {size} bytes: {name!r}")
    return raw


def encode_data(rows: Iterable[tuple[int, Sequence[float | None]]], marker: bytes = b"\0") -> bytes:
    """DATA rows; a None slot is sent as -999 ("leave alone"). ``marker`` is byte 4.

    Raises ValueError for an index outside 0..199 or a row without 8 slots.
    """
    out = [b"DATA" + marker]
    for index, values in rows:
        if not 0 <= index <= DATA_MAX_INDEX or len(values) != 8:
            raise ValueError(f"DATA row {index} needs an index 0..199 and 8 slots")
        out.append(_ROW.pack(index, *(NOT_SENT if v is None else v for v in values)))
    return b"".join(out)


def encode_rref_request(freq_hz: int, index: int, dataref: str) -> bytes:
    """413-byte RREF subscription (``freq_hz`` 0 unsubscribes). Raises ValueError."""
    if freq_hz < 0 or index < 0:
        raise ValueError("RREF frequency and index must be >= 0")
    return b"RREF\0" + _RREF_REQ.pack(freq_hz, index, _name_field(dataref, RREF_NAME_LEN))


def encode_rref_reply(values: Iterable[tuple[int, float]]) -> bytes:
    """An RREF reply as X-Plane 11/12 send it (prologue `RREF,`)."""
    return b"RREF," + b"".join(_PAIR.pack(i, v) for i, v in values)


def encode_dref(dataref: str, value: float, marker: bytes = b"\0") -> bytes:
    """509-byte DREF write. The value is always float32, even for int datarefs:
    packing an int bit pattern would send a denormal (§2). Raises ValueError."""
    return b"DREF" + marker + _DREF.pack(value, _name_field(dataref, DREF_NAME_LEN))


def encode_vehicle(v: VehicleSet) -> bytes:
    """45-byte VEHX (or VEHS when ``v.stop_physics`` is False); lat comes before lon."""
    tag = b"VEHX\0" if v.stop_physics else b"VEHS\0"
    return tag + _VEHX.pack(
        v.aircraft, v.lat_deg, v.lon_deg, v.ele_msl_m, v.heading_true_deg, v.pitch_deg, v.roll_deg
    )


def encode_beacon(b: Beacon) -> bytes:
    """BECN as X-Plane sends it: variable-length name, RakNet port after its NUL."""
    head = _BECN_HEAD.pack(b.major, b.minor, b.host_id, b.version, b.role, b.port)
    name = b.computer_name.encode("utf-8")
    raknet = b"" if b.raknet_port is None else _USHORT.pack(b.raknet_port)
    return b"BECN\0" + head + name + b"\0" + raknet


def encode_command(name: str) -> bytes:
    """CMND, e.g. ``sim/operation/pause_toggle``. Raises ValueError for a bad name."""
    return b"CMND\0" + _name_field(name, CMND_MAX_LEN - PROLOGUE_LEN)
