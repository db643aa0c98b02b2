"""TCU wire codec against the golden vectors, and the decoder's behaviour on a bad line."""

from __future__ import annotations

import json
import random
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_hil.model import Cue, TactileFrame, TactorCommand
from tactile_hil.tcu import cobs, protocol, values
from tactile_hil.tcu.crc import crc16_ccitt_false
from tactile_hil.tcu.protocol import (
    Arm,
    CmdAll,
    FrameDecoder,
    Heartbeat,
    Hello,
    Ident,
    Message,
    Params,
    Telem,
    encode,
)

VECTORS = json.loads((Path(__file__).parent / "vectors" / "tcu-frames.json").read_text())
TYPES: dict[str, Any] = {
    "HEARTBEAT": Heartbeat,
    "HELLO": Hello,
    "CMD_ALL": CmdAll,
    "ARM": Arm,
    "PARAMS": Params,
    "TELEM": Telem,
    "IDENT": Ident,
}


def _from_fields(kind: str, fields: dict[str, Any]) -> Message:
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
    if kind == "ARM":
        values["arm"] = bool(values["arm"])
    msg: Message = TYPES[kind](**values)
    return msg


def _frames() -> list[tuple[str, bytes, Message]]:
    return [
        (v["name"], bytes.fromhex(v["hex"]), _from_fields(v["type"], v["fields"]))
        for v in VECTORS["frames"]
    ]


FRAMES = _frames()


def test_crc_check_values() -> None:
    for v in VECTORS["crc"]:
        assert crc16_ccitt_false(v["ascii"].encode()) == v["crc"]


@pytest.mark.parametrize("v", VECTORS["cobs"], ids=lambda v: v["raw"][:12] or "empty")
def test_cobs_vectors(v: dict[str, str]) -> None:
    raw, enc = bytes.fromhex(v["raw"]), bytes.fromhex(v["encoded"])
    assert cobs.encode(raw) == enc
    assert cobs.decode(enc) == raw


def test_cobs_known_wikipedia_cases() -> None:
    # Cheshire & Baker examples as listed on Wikipedia's COBS page.
    tail = bytes(range(3, 256))
    assert (
        cobs.encode(bytes(range(2, 256)) + b"\x00") == b"\xff" + bytes(range(2, 256)) + b"\x01\x01"
    )
    assert cobs.encode(tail + b"\x00\x01") == b"\xfe" + tail + b"\x02\x01"


@given(st.binary(max_size=600))
def test_cobs_round_trip_has_no_zero(data: bytes) -> None:
    enc = cobs.encode(data)
    assert 0 not in enc
    assert cobs.decode(enc) == data


@pytest.mark.parametrize(("name", "wire", "msg"), FRAMES, ids=[f[0] for f in FRAMES])
def test_frame_vectors_encode_and_decode(name: str, wire: bytes, msg: Message) -> None:
    assert encode(msg) == wire
    decoder = FrameDecoder()
    assert decoder.feed(wire) == [msg]
    assert decoder.stats.frames == 1 and decoder.stats.errors == 0


def test_wire_sizes_match_spec() -> None:
    sizes = {type(m).__name__: len(w) for _, w, m in FRAMES}
    assert sizes == {
        "Heartbeat": 7,
        "Hello": 11,
        "CmdAll": 72,
        "Arm": 10,
        "Params": 20,
        "Telem": 70,
        "Ident": 18,
    }


@pytest.mark.parametrize("v", VECTORS["invalid"], ids=lambda v: v["name"])
def test_invalid_vectors_dropped_and_counted(v: dict[str, str]) -> None:
    decoder = FrameDecoder()
    assert decoder.feed(bytes.fromhex(v["hex"])) == []
    stats = asdict(decoder.stats)
    assert stats.pop(v["counter"]) == 1
    assert all(value == 0 for value in stats.values()), stats
    # ... and the next frame still gets through.
    _, wire, msg = FRAMES[3]
    assert decoder.feed(wire) == [msg]


def _stream() -> tuple[bytes, list[Message]]:
    # Fresh seq numbers so that the decoder's duplicate check does not drop any.
    msgs = [replace(m, seq=i) for i, (_, _, m) in enumerate(FRAMES)]
    return b"".join(encode(m) for m in msgs), msgs


def test_byte_by_byte_and_concatenated() -> None:
    wire, msgs = _stream()
    decoder = FrameDecoder()
    got = [m for i in range(len(wire)) for m in decoder.feed(wire[i : i + 1])]
    assert got == msgs
    assert FrameDecoder().feed(wire) == msgs


@given(st.lists(st.integers(1, 80), min_size=1, max_size=200))
def test_arbitrary_chunking(cuts: list[int]) -> None:
    wire, msgs = _stream()
    decoder = FrameDecoder()
    got: list[Message] = []
    pos = 0
    for c in cuts * (len(wire) // sum(cuts) + 1):
        got += decoder.feed(wire[pos : pos + c])
        pos += c
        if pos >= len(wire):
            break
    assert got == msgs


@given(st.lists(st.binary(max_size=40), min_size=len(FRAMES), max_size=len(FRAMES)))
def test_garbage_between_frames_costs_nothing(garbage: list[bytes]) -> None:
    wire_msgs = [replace(m, seq=i) for i, (_, _, m) in enumerate(FRAMES)]
    wire = b"".join(g + encode(m) for g, m in zip(garbage, wire_msgs, strict=True))
    decoder = FrameDecoder()
    assert decoder.feed(wire) == wire_msgs


@settings(max_examples=200)
@given(st.binary(max_size=2000))
def test_random_bytes_never_raise_or_grow(data: bytes) -> None:
    decoder = FrameDecoder()
    decoder.feed(data)
    assert len(decoder._buf) <= protocol.MAX_FRAME
    # Whatever came before, a delimited frame is decoded.
    assert decoder.feed(encode(Heartbeat(7))) in ([Heartbeat(7)], [])
    assert decoder.feed(encode(Heartbeat(9))) == [Heartbeat(9)]


def test_dropped_bytes_and_bit_flips_never_false_accept() -> None:
    rng = random.Random(1)
    sent = [
        CmdAll(i % 256, tuple(rng.randrange(4000) for _ in range(16)), (5,) * 16, (15,) * 16)
        for i in range(3000)
    ]
    wire = bytearray()
    damaged = 0
    for m in sent:
        frame = bytearray(encode(m))
        kind = rng.random()
        if kind < 0.05:
            del frame[rng.randrange(1, len(frame) - 1)]
            damaged += 1
        elif kind < 0.10:
            frame[rng.randrange(1, len(frame) - 1)] ^= 1 << rng.randrange(8)
            damaged += 1
        wire += frame
    decoder = FrameDecoder()
    got = decoder.feed(bytes(wire))
    assert set(got) <= set(sent)  # nothing invented
    # Thanks to the leading delimiter a damaged frame costs only itself.
    assert len(got) == len(sent) - damaged
    assert decoder.stats.errors >= damaged


def test_oversize_run_resyncs_at_next_delimiter() -> None:
    decoder = FrameDecoder()
    assert decoder.feed(b"\x41" * 1000) == []
    assert decoder.feed(b"\x41" * 5 + encode(Heartbeat(1))) == [Heartbeat(1)]
    assert decoder.stats.oversize == 1


def test_sequence_gaps_and_duplicates_counted() -> None:
    decoder = FrameDecoder()
    seqs = [254, 255, 0, 0, 3, 4, 4, 4, 5]
    got = [m.seq for s in seqs for m in decoder.feed(encode(Heartbeat(s)))]
    assert got == [254, 255, 0, 3, 4, 5]
    assert decoder.stats.duplicates == 3
    assert decoder.stats.seq_gaps == 1
    decoder.reset()
    assert decoder.feed(encode(Heartbeat(5))) == [Heartbeat(5)]  # new connection: no dup


def _frame(*cmds: TactorCommand) -> TactileFrame:
    tactors = list(cmds) + [TactorCommand()] * (16 - len(cmds))
    return TactileFrame(t_s=0.0, tactors=tuple(tactors), cue=Cue.DISPLAY)


def test_encode_command_units_and_rounding() -> None:
    frame = _frame(
        TactorCommand(250.0, 50, 150),
        TactorCommand(120.55, 3, 0),  # 3 ms would round to 0 (off): kept at one count
        TactorCommand(80.0, 0, 100),  # inactive: all zeros
        TactorCommand(0.0, 50, 50),
        TactorCommand(1e9, 10_000, 10_000),  # clamped, not wrapped
    )
    msg = values.command_message(frame, 300)
    assert msg.seq == 300 % 256
    assert msg.freq_dhz[:5] == (2500, 1206, 0, 0, 0xFFFF)
    assert msg.on_10ms[:5] == (5, 1, 0, 0, 255)
    assert msg.off_10ms[:5] == (15, 0, 0, 0, 255)
    assert values.encode_command(frame, 300) == encode(msg)


def test_telemetry_in_si_units() -> None:
    wire = next(w for n, w, _ in FRAMES if n == "telem_armed")
    (msg,) = FrameDecoder().feed(wire)
    assert isinstance(msg, Telem)
    t = values.telemetry_from_message(msg)
    assert t.armed and not t.watchdog_tripped
    assert t.speeds_rad_s[3] == pytest.approx(300.0)
    assert t.drive_v[15] == pytest.approx(4.8)
    assert (t.ack_seq, t.trip_count, t.device_ms, t.fault_mask) == (42, 2, 123456, 0x8001)
    assert values.speed_counts(300.04) == 3000 and values.drive_counts(9.0) == 250


def _crc_bitwise(data: bytes) -> int:
    """CRC-16/CCITT-FALSE by its definition, one bit at a time (the reference)."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


@given(st.binary(max_size=300))
def test_crc_matches_its_bitwise_definition(data: bytes) -> None:
    assert crc16_ccitt_false(data) == _crc_bitwise(data)
    half = len(data) // 2
    assert crc16_ccitt_false(data[half:], crc16_ccitt_false(data[:half])) == _crc_bitwise(data)


_u16, _u8 = st.integers(0, 0xFFFF), st.integers(0, 0xFF)
_telems = st.builds(
    Telem,
    seq=_u8,
    proto_version=_u8,
    ack_seq=_u8,
    state=_u8,
    trip_count=_u16,
    device_ms=st.integers(0, 0xFFFFFFFF),
    fault_mask=_u16,
    speed_drad_s=st.tuples(*[_u16] * 16),
    drive_20mv=st.tuples(*[_u8] * 16),
    rx_frames=_u16,
    rx_errors=_u16,
)


@given(_telems)
def test_telem_decodes_to_its_fields_and_si_values(msg: Telem) -> None:
    """Every TELEM field lands where it belongs (the decoder unpacks by position), and the
    SI values are each count times its unit, exactly."""
    (got,) = FrameDecoder().feed(encode(msg))
    assert got == msg
    t = values.telemetry_from_message(msg)
    assert t.speeds_rad_s == tuple(s * protocol.SPEED_UNIT_RAD_S for s in msg.speed_drad_s)
    assert t.drive_v == tuple(d * protocol.DRIVE_UNIT_V for d in msg.drive_20mv)
    assert (t.device_ms, t.ack_seq, t.trip_count, t.fault_mask) == (
        msg.device_ms, msg.ack_seq, msg.trip_count, msg.fault_mask)  # fmt: skip
    assert (t.rx_frames, t.rx_errors) == (msg.rx_frames, msg.rx_errors)
    assert (t.armed, t.watchdog_tripped) == (bool(msg.state & 1), bool(msg.state & 2))
