"""XBee API-frame codec, parser resync, TX window (python-xbee as an independent oracle)."""

from __future__ import annotations

import random

import pytest
from hypothesis import given
from hypothesis import strategies as st
from xbee.frame import APIFrame

from tactile_hil.tcu import xbee
from tactile_hil.tcu.xbee_port import TxWindow

FRAMES: list[xbee.ApiFrame] = [
    xbee.Tx16(1, 0x0002, bytes(range(40))),  # holds 0x11 and 0x13: escaped in AP=2
    xbee.Tx64(255, 0x0013A20040000001, b"\x7e\x7d\x00", options=1),
    xbee.AtCommand(7, b"AP"),
    xbee.AtCommand(8, b"AP", b"\x02"),
    xbee.AtResponse(7, b"MY", 0, b"\x00\x01"),
    xbee.TxStatus(3, xbee.TX_NO_ACK),
    xbee.Rx16(0x0002, -40, b"\x00" + bytes(range(60))),
    xbee.Rx64(0x0013A20040000002, -92, b"hello", options=2),
]


@pytest.mark.parametrize("escaped", [True, False])
@pytest.mark.parametrize("frame", FRAMES, ids=lambda f: type(f).__name__)
def test_encode_matches_python_xbee_and_round_trips(frame: xbee.ApiFrame, escaped: bool) -> None:
    wire = xbee.encode(frame, escaped)
    assert wire == APIFrame(xbee.frame_data(frame), escaped=escaped).output()
    parser = xbee.ApiParser(escaped)
    assert parser.feed(wire) == [frame]


def test_known_bytes() -> None:
    # AT "AP" query as digi-xbee sends it (tcu-link.md §1.1 shows the 0x09 variant).
    assert xbee.encode(xbee.AtCommand(1, b"AP"), escaped=False).hex() == "7e00040801415065"
    assert 0x7E not in xbee.encode(FRAMES[1], escaped=True)[1:]


def _stream(escaped: bool) -> bytes:
    return b"".join(xbee.encode(f, escaped) for f in FRAMES)


@pytest.mark.parametrize("escaped", [True, False])
def test_byte_by_byte(escaped: bool) -> None:
    parser = xbee.ApiParser(escaped)
    wire = _stream(escaped)
    got = [f for i in range(len(wire)) for f in parser.feed(wire[i : i + 1])]
    assert got == FRAMES


@pytest.mark.parametrize("escaped", [True, False])
def test_resync_after_garbage_and_bad_checksum(escaped: bool) -> None:
    good = xbee.encode(FRAMES[0], escaped)
    bad = bytearray(good)
    bad[-1] ^= 0x01
    # Garbage that contains false starts: AP=1 must rescan, not skip the claimed length.
    garbage = b"\x7e\x00\x05\x01" + b"\x13\x37" + b"\x7e\xff\xff"
    parser = xbee.ApiParser(escaped)
    assert parser.feed(bytes(bad) + garbage + good + good) == [FRAMES[0], FRAMES[0]]
    s = parser.stats
    assert s.frames == 2 and s.checksum_errors + s.bad_length + s.resyncs >= 2


def test_ap2_frame_cut_by_new_start_is_dropped() -> None:
    good = xbee.encode(FRAMES[6], True)
    parser = xbee.ApiParser(True)
    assert parser.feed(good[:20] + good) == [FRAMES[6]]
    assert parser.stats.resyncs == 1


def test_unknown_api_id_counted() -> None:
    data = b"\x8a\x06"  # modem status: not a frame this link uses
    wire = b"\x7e\x00\x02" + data + bytes((0xFF - sum(data) & 0xFF,))
    parser = xbee.ApiParser(False)
    assert parser.feed(wire + xbee.encode(FRAMES[5], False)) == [FRAMES[5]]
    assert parser.stats.unknown_type == 1


@given(st.binary(max_size=400), st.booleans())
def test_random_bytes_never_raise_and_next_frame_parses(data: bytes, escaped: bool) -> None:
    parser = xbee.ApiParser(escaped)
    parser.feed(data)
    # A claimed length can swallow at most MAX_FRAME_DATA bytes; after that a frame parses.
    tail = xbee.encode(FRAMES[5], escaped) * (xbee.MAX_FRAME_DATA // 4 + 2)
    assert FRAMES[5] in parser.feed(tail)


def test_random_damage_never_false_accepts() -> None:
    rng = random.Random(3)
    wire = bytearray()
    for _ in range(2000):
        f = bytearray(xbee.encode(FRAMES[rng.randrange(len(FRAMES))], True))
        if rng.random() < 0.1:
            f[rng.randrange(1, len(f))] ^= 1 << rng.randrange(8)
        wire += f
    got = xbee.ApiParser(True).feed(bytes(wire))
    assert set(got) <= set(FRAMES) and len(got) >= 1700


def test_tx_window_limits_outstanding_and_never_uses_id_zero() -> None:
    w = TxWindow(limit=3, timeout_s=0.5)
    ids = [w.acquire(0.0) for _ in range(4)]
    assert ids == [1, 2, 3, None]
    assert w.complete(2) and not w.complete(2)
    assert w.acquire(0.1) == 4
    assert w.acquire(0.2) is None
    late = w.acquire(0.7)
    assert late == 5 and w.expired == 3  # 1, 3, 4 never got a status
    w.complete(late)
    seen = set()
    for _ in range(600):
        fid = w.acquire(1.0)
        assert fid is not None
        seen.add(fid)
        w.complete(fid)
    assert 0 not in seen and seen == set(range(1, 256))
