"""Which aircraft X-Plane flies: the byte-array datarefs over RREF.

The replies are built here with ``struct`` from Laminar's documented layout ("RREF," then
(int32 index, float32 value) pairs, little-endian; a byte array is one subscription per
element ``name[i]``, each byte's code as the float), not with the project's codec, then
decoded by it; and the fake X-Plane process serves them over real UDP."""

from __future__ import annotations

import asyncio
import math
import random
import struct

import pytest
from test_xplane_loopback import StartFake, running, start_fake
from waiting import until

from tactile_hil.sim.xplane.codec import DecodeStats, RrefReply, decode_from_xplane
from tactile_hil.sim.xplane.flight import XPlaneFlight
from tactile_hil.sim.xplane.identity import (
    ICAO_BYTES,
    PATH_BYTES,
    SETTLE_S,
    Identity,
    IdentityReader,
)
from tactile_hil.sim.xplane.link import XPlaneConfig

__all__ = ["start_fake"]  # the fixture, shared

FIRST = 1000
PATH = "Aircraft/Laminar Research/Cessna 172 SP/Cessna_172SP.acf"


def laminar_reply(pairs: list[tuple[int, float]]) -> bytes:
    """One RREF reply per X-Plane's UDP document: b"RREF," + <if per pair."""
    return b"RREF," + b"".join(struct.pack("<if", index, value) for index, value in pairs)


def byte_pairs(text: bytes, first: int, size: int) -> list[tuple[int, float]]:
    padded = text + bytes(size - len(text))
    return [(first + i, float(b)) for i, b in enumerate(padded)]


def xp12_reader() -> IdentityReader:
    reader = IdentityReader(FIRST)
    reader.path_expected = True  # the version said 12: acf_relative_path exists
    return reader


def feed(reader: IdentityReader, packets: list[bytes]) -> None:
    stats = DecodeStats()
    for pkt in packets:
        reply = decode_from_xplane(pkt, stats)
        assert isinstance(reply, RrefReply)
        lo, hi = reader.index_range
        for index, value in reply.values:
            assert lo <= index < hi
            reader.apply(index, value)
    assert stats.dropped == 0


def identity_pairs(icao: bytes, path: bytes) -> list[tuple[int, float]]:
    return byte_pairs(icao, FIRST, ICAO_BYTES) + byte_pairs(path, FIRST + ICAO_BYTES, PATH_BYTES)


def test_out_of_order_replies_over_several_packets_decode() -> None:
    pairs = identity_pairs(b"C172", PATH.encode())
    pairs.append((FIRST + ICAO_BYTES + PATH_BYTES, 158.0))  # acf_Vne
    random.Random(7).shuffle(pairs)
    reader = xp12_reader()
    packets = [laminar_reply(pairs[i : i + 60]) for i in range(0, len(pairs), 60)]
    feed(reader, packets)
    assert reader.settled(10.0) is None  # first seen now: not settled yet
    feed(reader, packets[::-1])  # X-Plane sends it again at the subscription's rate
    seen = reader.settled(10.0 + SETTLE_S)
    assert isinstance(seen, Identity)
    assert (seen.icao, seen.acf_path, seen.limits.vne_kt) == ("C172", PATH, 158.0)
    assert math.isnan(seen.limits.vs_kt)  # never answered


def test_a_missing_byte_before_the_nul_holds_the_string_back() -> None:
    pairs = identity_pairs(b"B738", b"")
    reader = xp12_reader()
    feed(reader, [laminar_reply([p for p in pairs if p[0] != FIRST + 2][:183])])
    assert reader.icao.text() is None and reader.settled(99.0) is None
    feed(reader, [laminar_reply([(FIRST + 2, float(ord("3")))])])
    assert reader.icao.text() == "B738"


def test_bytes_after_the_nul_are_not_waited_for() -> None:
    reader = xp12_reader()
    feed(reader, [laminar_reply([(FIRST, 70.0), (FIRST + 1, 0.0)])])
    assert reader.icao.text() == "F"


def test_non_ascii_and_signed_bytes_and_non_bytes() -> None:
    # "Flugzeugé" in UTF-8, then an invalid 0xFF; é's first byte 0xC3 sent signed (-61).
    text = "Flugzeugé".encode() + b"\xff"
    pairs = byte_pairs(text, FIRST, ICAO_BYTES)
    pairs[8] = (FIRST + 8, -61.0)
    reader = xp12_reader()
    feed(reader, [laminar_reply(pairs)])
    assert reader.icao.text() == "Flugzeugé\ufffd"
    feed(reader, [laminar_reply([(FIRST, 1.5), (FIRST + 1, 300.0), (FIRST + 2, math.nan)])])
    assert reader.rejected == 3 and reader.icao.text() == "Flugzeugé\ufffd"  # kept


def test_a_change_is_taken_once_it_has_settled() -> None:
    reader = xp12_reader()
    feed(reader, [laminar_reply(identity_pairs(b"C172", b"")[:183])])
    reader.settled(0.0)
    assert reader.settled(SETTLE_S) is not None
    # Half of a change (a lost datagram): the mix is not an aircraft until it holds.
    feed(reader, [laminar_reply(byte_pairs(b"F16", FIRST, ICAO_BYTES)[:2])])
    assert reader.settled(SETTLE_S + 0.1) is None
    feed(reader, [laminar_reply(byte_pairs(b"F16", FIRST, ICAO_BYTES))])
    assert reader.settled(SETTLE_S + 0.5) is None
    seen = reader.settled(2 * SETTLE_S + 0.6)
    assert seen is not None and seen.icao == "F16"


def test_a_limit_or_a_byte_that_arrives_after_settling_shows_in_the_identity() -> None:
    """settled() keeps what it built until a byte or a limit changes (it runs at every
    datagram): a later value is not hidden behind the kept one."""
    reader = xp12_reader()
    pairs = identity_pairs(b"C172", b"A/c.acf")
    feed(reader, [laminar_reply(pairs[:100]), laminar_reply(pairs[100:])])
    reader.settled(0.0)
    first = reader.settled(SETTLE_S)
    assert first is not None and math.isnan(first.limits.vne_kt)
    assert reader.settled(SETTLE_S + 0.1) is first  # nothing changed: the same object
    vne_index = FIRST + ICAO_BYTES + PATH_BYTES  # the first limit after the two strings
    reader.apply(vne_index, 163.0)
    later = reader.settled(SETTLE_S + 0.2)
    assert later is not None and later.limits.vne_kt == 163.0
    feed(reader, [laminar_reply(byte_pairs(b"A/d.acf", FIRST + ICAO_BYTES, PATH_BYTES))])
    reader.settled(SETTLE_S + 0.3)
    moved = reader.settled(2 * SETTLE_S + 0.4)
    assert moved is not None and moved.acf_path == "A/d.acf"


def test_xplane_11_has_no_path_and_nothing_settles_before_the_version() -> None:
    reader = IdentityReader(FIRST)
    assert not any("acf_relative_path" in d for _, d in reader.subscriptions())
    feed(reader, [laminar_reply(byte_pairs(b"C172", FIRST, ICAO_BYTES))])
    assert reader.settled(0.0) is None and reader.settled(10.0) is None  # version unknown
    reader.path_expected = False  # X-Plane 11
    reader.settled(10.0)
    seen = reader.settled(10.0 + SETTLE_S)
    assert seen is not None and (seen.icao, seen.acf_path) == ("C172", "")
    reader.path_expected = True
    assert sum("acf_relative_path" in d for _, d in reader.subscriptions()) == PATH_BYTES


async def test_the_fake_xplane_serves_the_identity_and_changes_aircraft(
    start_fake: StartFake,
) -> None:
    fake = await start_fake(
        "--identity", f"C172|{PATH}|158,48,40,85,3.8,-1.52",
        "--identity", "B738|Aircraft/Laminar Research/Boeing 737-800/b738.acf|340,,,250",
        "--change-after", "3",
    )  # fmt: skip
    loop = asyncio.get_running_loop()
    source = XPlaneFlight(
        XPlaneConfig(host="127.0.0.1", port=fake.port), clock=loop.time, identify=True
    )
    seen: list[Identity] = []
    source.on_aircraft = seen.append
    async with running(source.run(lambda _: None)):
        await until(lambda: len(seen) >= 2)
    first, second = seen[:2]
    assert (first.icao, first.acf_path) == ("C172", PATH)
    assert first.limits.vne_kt == 158.0
    assert first.limits.n_neg_g == pytest.approx(-1.52, rel=1e-6)  # float32
    assert second.icao == "B738" and second.acf_path.endswith("/b738.acf")
    assert second.limits.vfe_kt == 250.0 and math.isnan(second.limits.vs_kt)
    assert source.stats.codec.dropped == 0 and source.stats.unsubscribed == 0
