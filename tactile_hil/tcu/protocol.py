"""Host ↔ TCU wire protocol v2 (docs/protocol.md), sans-IO: bytes in, messages out.

Frame: ``0x00 | COBS(type u8 | seq u8 | body | crc u16 LE) | 0x00``. Messages are frozen
dataclasses holding the wire fields in wire units (the field names say which);
tactile_hil.tcu.values converts them to and from the project's values.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from dataclasses import dataclass, field
from itertools import starmap

from tactile_hil.model import NUM_TACTORS
from tactile_hil.tcu import cobs
from tactile_hil.tcu.crc import crc16_ccitt_false

PROTO_VERSION = 2
MAX_FRAME = 128  # encoded bytes between two delimiters; a longer run is oversize

T_HEARTBEAT = 0x01
T_HELLO = 0x02
T_CMD_ALL = 0x10
T_ARM = 0x20
T_PARAMS = 0x30
T_TELEM = 0x80
T_IDENT = 0x81

# IDENT board ids (docs/protocol.md §4)
BOARD_STM32F103 = 1
BOARD_QEMU_MPS2_AN385 = 2
BOARD_QEMU_LM3S6965 = 3
BOARD_FAKE_TCU = 16

# TELEM state bits
STATE_ARMED = 0x01
STATE_TRIPPED = 0x02
STATE_DISPLAY_LOST = 0x04

_CMD = struct.Struct("<B" + "HBB" * NUM_TACTORS)
_FLAGS = struct.Struct("<B")
_TACTOR = struct.Struct("<HBB")
_ARM = struct.Struct("<BH")
_PARAMS = struct.Struct("<BffHH")
_TELEM = struct.Struct("<BBBHIH" + "H" * NUM_TACTORS + "B" * NUM_TACTORS + "HH")
_DRIVES = 6 + NUM_TACTORS  # where TELEM's drives start among its unpacked fields
_RX = _DRIVES + NUM_TACTORS  # and its rx_frames, rx_errors
_HELLO = struct.Struct("<I")
_IDENT = struct.Struct("<BIBBI")
_HEADER = struct.Struct("<BB")
_CRC = struct.Struct("<H")

SPEED_UNIT_RAD_S = 0.1  # one TELEM speed count
DRIVE_UNIT_V = 0.02  # one TELEM drive count
RHYTHM_UNIT_MS = 10  # one on/off count
FREQ_UNIT_HZ = 0.1  # one freq_dhz count


def _zeros() -> tuple[int, ...]:
    return (0,) * NUM_TACTORS


@dataclass(frozen=True, slots=True)
class Heartbeat:
    """Feeds the TCU watchdog when there is no command to send."""

    seq: int


@dataclass(frozen=True, slots=True)
class Hello:
    """Asks whoever is on the port to answer as a TCU; the only frame before an IDENT (§4)."""

    seq: int
    nonce: int  # u32, new for every connection; the IDENT must carry it back


@dataclass(frozen=True, slots=True)
class CmdAll:
    """All 16 tactors; per-tactor tuples indexed by tactor number - 1."""

    seq: int
    freq_dhz: tuple[int, ...] = field(default_factory=_zeros)  # 0.1 Hz, 0 = off
    on_10ms: tuple[int, ...] = field(default_factory=_zeros)  # 10 ms, 0 = off
    off_10ms: tuple[int, ...] = field(default_factory=_zeros)  # 10 ms, 0 = continuous
    flags: int = 0  # reserved, 0


@dataclass(frozen=True, slots=True)
class Arm:
    """``arm`` True arms if ``token`` equals the TCU's trip_count; False always disarms."""

    seq: int
    arm: bool
    token: int


@dataclass(frozen=True, slots=True)
class Params:
    """Controller selection and gains; applies at once and survives disarm and trips."""

    seq: int
    controller: int  # 0 open loop, 1 eq 9, 2 eq 10, 3 improved
    kp_per_s: float
    ki_per_s2: float
    telem_period_ms: int = 20
    lost_warn_ms: int = 100  # 0 disables the "display lost" pattern


@dataclass(frozen=True, slots=True)
class Telem:
    """TCU → host telemetry, wire units."""

    seq: int
    proto_version: int
    ack_seq: int
    state: int  # STATE_* bits
    trip_count: int
    device_ms: int
    fault_mask: int
    speed_drad_s: tuple[int, ...]  # 0.1 rad/s
    drive_20mv: tuple[int, ...]  # 0.02 V
    rx_frames: int
    rx_errors: int


@dataclass(frozen=True, slots=True)
class Ident:
    """TCU → host answer to a HELLO: who is there, speaking which protocol version."""

    seq: int
    proto_version: int
    nonce: int  # the nonce of the HELLO answered
    tactors: int  # number of tactors driven, 16
    board: int  # BOARD_* id
    device_id: int  # u32 identity of the unit (STM32: its unique ID folded)


Message = Heartbeat | Hello | CmdAll | Arm | Params | Telem | Ident

_BODY_LEN = {
    T_HEARTBEAT: 0,
    T_HELLO: _HELLO.size,
    T_CMD_ALL: _CMD.size,
    T_ARM: _ARM.size,
    T_PARAMS: _PARAMS.size,
    T_TELEM: _TELEM.size,
    T_IDENT: _IDENT.size,
}


def pack_tactor(freq_dhz: int, on_10ms: int, off_10ms: int) -> bytes:
    """One tactor's part of a CMD_ALL body."""
    return _TACTOR.pack(freq_dhz, on_10ms, off_10ms)


def command_body(tactors: Iterable[bytes], flags: int = 0) -> bytes:
    """CMD_ALL's body: ``flags``, then each tactor's part (``pack_tactor``) in order."""
    body = _FLAGS.pack(flags) + b"".join(tactors)
    if len(body) != _CMD.size:
        raise struct.error(f"a CMD_ALL body has {_CMD.size} bytes, not {len(body)}")
    return body


def message_body(msg: Message) -> tuple[int, bytes]:
    """The type byte and the body of ``msg``: all of its frame but the seq (see ``frame``)."""
    if isinstance(msg, Heartbeat):
        return T_HEARTBEAT, b""
    if isinstance(msg, CmdAll):
        parts = starmap(_TACTOR.pack, zip(msg.freq_dhz, msg.on_10ms, msg.off_10ms, strict=True))
        return T_CMD_ALL, command_body(parts, msg.flags)
    if isinstance(msg, Arm):
        return T_ARM, _ARM.pack(1 if msg.arm else 0, msg.token)
    if isinstance(msg, Params):
        return T_PARAMS, _PARAMS.pack(
            msg.controller, msg.kp_per_s, msg.ki_per_s2, msg.telem_period_ms, msg.lost_warn_ms
        )
    if isinstance(msg, Hello):
        return T_HELLO, _HELLO.pack(msg.nonce)
    if isinstance(msg, Ident):
        return T_IDENT, _IDENT.pack(
            msg.proto_version, msg.nonce, msg.tactors, msg.board, msg.device_id
        )
    return T_TELEM, _TELEM.pack(
        msg.proto_version,
        msg.ack_seq,
        msg.state,
        msg.trip_count,
        msg.device_ms,
        msg.fault_mask,
        *msg.speed_drad_s,
        *msg.drive_20mv,
        msg.rx_frames,
        msg.rx_errors,
    )


def encode(msg: Message) -> bytes:
    """The full wire frame of ``msg``, both 0x00 delimiters included.

    Raises struct.error if a field does not fit its wire type (a programming error: the
    converters below clamp every value they produce).
    """
    mtype, body = message_body(msg)
    return frame(mtype, msg.seq, body)


def frame(mtype: int, seq: int, body: bytes) -> bytes:
    """The wire frame of a message of type ``mtype`` with ``body``, numbered ``seq``:
    what ``encode`` gives. A writer that keeps a body (a command repeated unchanged)
    gives each frame of it only its new seq and CRC (§3)."""
    payload = _HEADER.pack(mtype, seq) + body
    payload += _CRC.pack(crc16_ccitt_false(payload))
    return b"\x00" + cobs.encode(payload) + b"\x00"


def _parse(mtype: int, seq: int, body: bytes) -> Message:
    """Message of a type whose body length has been checked."""
    if mtype == T_HEARTBEAT:
        return Heartbeat(seq)
    if mtype == T_CMD_ALL:
        v = _CMD.unpack(body)
        return CmdAll(seq, tuple(v[1::3]), tuple(v[2::3]), tuple(v[3::3]), flags=v[0])
    if mtype == T_ARM:
        arm, token = _ARM.unpack(body)
        return Arm(seq, arm == 1, token)
    if mtype == T_PARAMS:
        ctl, kp, ki, period, lost = _PARAMS.unpack(body)
        return Params(seq, ctl, kp, ki, period, lost)
    if mtype == T_HELLO:
        return Hello(seq, _HELLO.unpack(body)[0])
    if mtype == T_IDENT:
        return Ident(seq, *_IDENT.unpack(body))
    v = _TELEM.unpack(body)
    return Telem(seq, v[0], v[1], v[2], v[3], v[4], v[5], v[6:_DRIVES], v[_DRIVES:_RX], v[_RX],
                 v[_RX + 1])  # fmt: skip


@dataclass(frozen=True, slots=True)
class DecoderStats:
    """Counters of a FrameDecoder; every dropped run is counted in exactly one of them."""

    frames: int = 0  # valid frames delivered
    crc_errors: int = 0
    oversize: int = 0  # runs longer than MAX_FRAME encoded bytes
    bad_length: int = 0  # payload under 4 bytes or body length wrong for its type
    unknown_type: int = 0
    resyncs: int = 0  # runs that were not valid COBS (garbage, lost bytes)
    seq_gaps: int = 0  # valid frames whose seq jumped forward by more than 1
    duplicates: int = 0  # valid frames dropped because seq repeated the previous one

    @property
    def errors(self) -> int:
        """Runs dropped for framing, CRC, length or type (what TELEM calls rx_errors)."""
        return self.crc_errors + self.oversize + self.bad_length + self.unknown_type + self.resyncs


class FrameDecoder:
    """Incremental frame decoder: feed any chunks of the byte stream, get whole messages.

    Nothing on the line makes it raise or hold more than MAX_FRAME bytes: bad runs are
    dropped and counted, and it resynchronises at every 0x00.
    """

    def __init__(self) -> None:
        self._buf = bytearray()
        self._skipping = False  # inside an oversize run: discard until the next 0x00
        self._last_seq: int | None = None
        self._c = {name: 0 for name in DecoderStats.__slots__}

    @property
    def stats(self) -> DecoderStats:
        return DecoderStats(**self._c)

    def reset(self) -> None:
        """Forget buffered bytes and sequence state (new connection); counters persist."""
        self._buf.clear()
        self._skipping = False
        self._last_seq = None

    def feed(self, data: bytes | bytearray) -> list[Message]:
        """Messages completed by ``data``, in order. Never raises."""
        out: list[Message] = []
        start = 0
        n = len(data)
        while start < n:
            zero = data.find(0, start)
            end = n if zero < 0 else zero
            if not self._skipping:
                self._buf += data[start:end]
                if len(self._buf) > MAX_FRAME:
                    self._c["oversize"] += 1
                    self._buf.clear()
                    self._skipping = True
            if zero < 0:
                break
            if self._skipping:
                self._skipping = False
            elif self._buf:
                msg = self._decode_run(self._buf)
                self._buf.clear()
                if msg is not None:
                    out.append(msg)
            start = zero + 1
        return out

    def _decode_run(self, run: bytearray) -> Message | None:
        c = self._c
        payload = cobs.decode(run)
        if payload is None:
            c["resyncs"] += 1
            return None
        if len(payload) < 4:
            c["bad_length"] += 1
            return None
        if crc16_ccitt_false(payload[:-2]) != _CRC.unpack_from(payload, len(payload) - 2)[0]:
            c["crc_errors"] += 1
            return None
        mtype, seq = payload[0], payload[1]
        want = _BODY_LEN.get(mtype)
        if want is None:
            c["unknown_type"] += 1
            return None
        if len(payload) - 4 != want:
            c["bad_length"] += 1
            return None
        last = self._last_seq
        if last is not None:
            step = (seq - last) & 0xFF
            if step == 0:
                c["duplicates"] += 1
                return None
            if step > 1:
                c["seq_gaps"] += 1
        self._last_seq = seq
        c["frames"] += 1
        return _parse(mtype, seq, payload[2:-2])
