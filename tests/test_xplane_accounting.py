"""Every datagram sent to the X-Plane socket is accounted for, over real loopback UDP:
sent = accepted + foreign + codec drops + unexpected + unsubscribed + kernel overflows,
exactly, with a burst that overflows the kernel's receive queue while the loop is busy.

The X-Plane here is two plain sockets, so that its send port differs from its receive
port as a real X-Plane's does (49001 vs 49000).
"""

from __future__ import annotations

import asyncio
import contextlib
import socket
from collections.abc import AsyncIterator

import pytest
from waiting import until

from tactile_hil.sim.xplane.codec import encode_data, encode_dref, encode_rref_reply
from tactile_hil.sim.xplane.flight import FIRST_FIELD_INDEX, XPlaneFlight
from tactile_hil.sim.xplane.link import XPlaneConfig

WAIT_S = 15.0
BURST = 3000  # far more than a 64 kB receive buffer holds


@contextlib.asynccontextmanager
async def xplane_sockets() -> AsyncIterator[tuple[socket.socket, socket.socket]]:
    listen = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    send = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    listen.bind(("127.0.0.1", 0))
    send.bind(("127.0.0.1", 0))
    listen.settimeout(WAIT_S)
    try:
        yield listen, send
    finally:
        listen.close()
        send.close()


async def test_sent_equals_accepted_plus_every_counted_drop() -> None:
    async with xplane_sockets() as (listen, send):
        cfg = XPlaneConfig(
            host="127.0.0.1", port=listen.getsockname()[1], version="12",
            receive_buffer_bytes=64 * 1024, silence_s=30.0, resubscribe_s=30.0,
        )  # fmt: skip
        source = XPlaneFlight(cfg)
        task = asyncio.create_task(source.run(lambda state: None))
        try:
            await asyncio.to_thread(listen.recvfrom, 2048)  # our subscription arrived
            daemon = source.link.local_address
            assert daemon is not None
            ours = encode_rref_reply([(FIRST_FIELD_INDEX, 50.0), (FIRST_FIELD_INDEX + 1, 3.0)])
            sent = 0

            def to_daemon(sock: socket.socket, pkt: bytes) -> None:
                nonlocal sent
                sock.sendto(pkt, daemon)
                sent += 1

            to_daemon(send, ours)  # locks X-Plane's send port
            await until(lambda: source.stats.accepted == 1)
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as other:
                to_daemon(other, ours)  # foreign: another port
            for pkt in (
                b"RREF,\x01",  # truncated
                b"JUNK\x00" + bytes(20),  # unknown
                encode_data([(3, [1.0] * 8)], marker=b"*"),  # unexpected in RREF mode
                encode_dref("sim/a[0]", 1.0, marker=b"+"),  # unexpected
                encode_rref_reply([(150, 1.0)]),  # unsubscribed index
                encode_rref_reply([(FIRST_FIELD_INDEX, 1e30)]),  # accepted, value rejected
            ):
                to_daemon(send, pkt)
            # A burst sent from the loop's own thread: nothing is read until it ends, so
            # the kernel's queue overflows however fast the daemon reads. (A burst from
            # another thread races the reader, and a lean reader can win it.)
            for _ in range(BURST):
                to_daemon(send, ours)
            # The count of drops comes with the next datagram queued after them (the
            # ancillary SO_RXQ_OVFL value): one more, once the queue has room again.
            await asyncio.sleep(0.6)
            to_daemon(send, ours)
            await until(lambda: source.stats.sent >= sent)
            await asyncio.sleep(0.2)  # nothing more arrives: the count is final
            ancillary = source.stats.kernel_dropped
            assert source.link.kernel_drops() == ancillary  # the socket's own count agrees
        finally:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task
    s = source.stats
    assert s.sent == sent == BURST + 9
    assert s.kernel_dropped > 0 and s.foreign == 1 and s.unexpected == 2
    assert s.codec.truncated == 1 and s.codec.unknown == 1 and s.unsubscribed == 1
    assert s.rejected_values == 1
    assert s.codec.decoded == s.accepted + s.unexpected + s.unsubscribed


@pytest.mark.parametrize("buffer_bytes", [8 << 20])
async def test_the_receive_buffer_granted_is_reported(buffer_bytes: int) -> None:
    async with xplane_sockets() as (listen, _):
        cfg = XPlaneConfig(host="127.0.0.1", port=listen.getsockname()[1],
                           receive_buffer_bytes=buffer_bytes)  # fmt: skip
        source = XPlaneFlight(cfg)
        await source.link.open()
        try:
            with open("/proc/sys/net/core/rmem_max") as f:
                cap = int(f.read())
            # Linux doubles what it grants, up to twice net.core.rmem_max.
            assert source.stats.receive_buffer_bytes == 2 * min(buffer_bytes, cap)
        finally:
            source.link.close()
