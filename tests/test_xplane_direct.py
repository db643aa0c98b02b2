"""The direct read of a datagram (XPlaneLink's ``direct``, _assemble.c's ``read_rref``)
says nothing other than the long way (the codec, the intake, ``on_packet``) would.

Two XPlaneFlights read the same scripted X-Plane over real loopback UDP: one as it runs,
one with its direct read always declining. The script has what a flight brings: the
version's reply, the aircraft's bytes at 2 Hz among the fields, replies of fields only at
100 Hz (with NaN and values beyond the bounds), replies with an index nobody asked for,
a truncated one and one from another port. Both publish the same states, settle on the
same aircraft at the same datagram and end with the same counters.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import math
import socket
import struct

from waiting import until

from tactile_hil.model import AircraftState
from tactile_hil.sim.xplane.codec import RREF_MAX_PAIRS, encode_rref_reply
from tactile_hil.sim.xplane.flight import FIRST_FIELD_INDEX, VERSION_INDEX, XPlaneFlight
from tactile_hil.sim.xplane.identity import DEFAULT_IDENTITY, Identity, identity_values
from tactile_hil.sim.xplane.link import XPlaneConfig
from tactile_hil.sim.xplane.versions import load_version_map

WAIT_S = 15.0
FIELDS = len(load_version_map("xp12").fields)
ODD = (math.nan, 1e30, -math.inf)  # rejected values: stored as NaN, the field BAD


def script(identity: list[tuple[int, float]]) -> list[tuple[bytes, float]]:
    """(datagram, receive time) as a flight of 3.5 s brings them."""
    out: list[tuple[bytes, float]] = []
    for k in range(350):
        t = 100.0 + 0.01 * k
        pairs = [(FIRST_FIELD_INDEX + i, 10.0 + 0.1 * k + i) for i in range(FIELDS)]
        if k % 37 == 5:
            pairs[k % FIELDS] = (pairs[k % FIELDS][0], ODD[k % 3])
        if k == 0:
            pairs.append((VERSION_INDEX, 121400.0))  # not asked for: the version is set
        if k % 45 == 1:  # the aircraft's bytes, about as often as asked for (2 Hz)
            pairs += identity
        if k % 61 == 7:
            pairs.append((150, 1.0))  # nobody's index, among ours
        for at in range(0, len(pairs), RREF_MAX_PAIRS):  # as X-Plane splits a long reply
            out.append((encode_rref_reply(pairs[at : at + RREF_MAX_PAIRS]), t))
        if k % 97 == 3:
            out.append((encode_rref_reply([(150, 2.0)]), t))  # nobody's index alone
            out.append((b"RREF," + bytes(7), t))  # truncated
            out.append((encode_rref_reply(pairs[:1] * (RREF_MAX_PAIRS + 1)), t))  # oversized
    return out


def fingerprint(state: AircraftState) -> tuple[object, ...]:
    out: list[object] = []
    for f in dataclasses.fields(AircraftState):
        value = getattr(state, f.name)
        if isinstance(value, float):
            out.append(struct.pack("<d", value))
        elif isinstance(value, dict):
            out.append(sorted(value.items()))
        else:
            out.append(value)
    return tuple(out)


async def fly(direct: bool) -> tuple[list[tuple[object, ...]], list[tuple[int, Identity]], dict]:
    """Fly the script; (states published, (state count, aircraft) settled, counters)."""
    listen = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    send = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for sock in (listen, send, other):
        sock.bind(("127.0.0.1", 0))
    listen.settimeout(WAIT_S)
    now = [0.0]
    cfg = XPlaneConfig(host="127.0.0.1", port=listen.getsockname()[1], version="12",
                       silence_s=30.0, resubscribe_s=30.0)  # fmt: skip
    source = XPlaneFlight(cfg, clock=lambda: now[0], identify=True)
    if not direct:
        source.link._direct = lambda *_: -1
    states: list[tuple[object, ...]] = []
    aircraft: list[tuple[int, Identity]] = []
    source.on_aircraft = lambda seen: aircraft.append((len(states), seen))
    task = asyncio.create_task(source.run(lambda state: states.append(fingerprint(state))))
    try:
        await asyncio.to_thread(listen.recvfrom, 2048)  # our subscriptions are going out
        await until(lambda: source.stats.subscribe_rounds == 1)
        assert source.reader is not None
        wanted = identity_values(DEFAULT_IDENTITY)
        identity = [(i, wanted[d]) for i, d in source.reader.subscriptions() if d in wanted]
        daemon = source.link.local_address
        assert daemon is not None
        sent = 0
        for pkt, t in script(identity):
            now[0] = t
            send.sendto(pkt, daemon)
            sent += 1
            await until(
                lambda n=sent: source.stats.sent == n, what=f"datagram {sent}", step_s=0.001
            )
            if sent == 40:
                other.sendto(pkt, daemon)  # foreign: another port
                sent += 1
                await until(
                    lambda n=sent: source.stats.sent == n, what="the foreign one", step_s=0.001
                )
    finally:
        task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await task
        for sock in (listen, send, other):
            sock.close()
    counters = dataclasses.asdict(source.stats)
    for key in ("xplane", "source", "subscribe_rounds", "receive_buffer_bytes"):
        counters.pop(key)
    return states, aircraft, counters


async def test_the_direct_read_and_the_long_way_say_the_same() -> None:
    direct = await fly(direct=True)
    long_way = await fly(direct=False)
    states, aircraft, counters = direct
    assert len(states) > 300 and counters["rejected_values"] >= 9
    assert counters["unsubscribed"] > 0 and counters["unsubscribed_values"] > 0
    assert counters["codec"]["truncated"] == counters["codec"]["oversized"] == 4
    assert counters["foreign"] == 1
    assert [seen.icao for _, seen in aircraft] == ["C172"]
    assert direct == long_way
