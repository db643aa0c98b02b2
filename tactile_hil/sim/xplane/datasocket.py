"""The X-Plane link's UDP socket: bound non-blocking, with the receive buffer asked for and
the kernel's overflow count switched on, and read one datagram at a time with that count.

``recvmsg_into`` on a non-blocking socket (the link reads it from ``loop.add_reader``),
since the kernel's overflow count (``SO_RXQ_OVFL``) comes as ancillary data that asyncio's
datagram endpoints do not pass on. Linux socket(7): SO_RXQ_OVFL attaches the socket's drop
count to each datagram, and SO_MEMINFO reads it (index 8, SK_MEMINFO_DROPS) between
datagrams; Python names neither.
"""

from __future__ import annotations

import contextlib
import socket
import struct
import sys

from tactile_hil.errors import TransportUnavailable

MAX_DATAGRAM = 65536  # any UDP payload fits, so none is cut short unseen
SO_RXQ_OVFL = 40
SO_MEMINFO = 55
_MEMINFO = struct.Struct("9I")
_DROPS = struct.Struct("I")
_ANCILLARY = socket.CMSG_SPACE(_DROPS.size)

Address = tuple[str, int]


def bind(host: str, port: int, receive_buffer_bytes: int) -> tuple[socket.socket, int]:
    """The bound socket and the receive buffer the kernel granted. Raises
    TransportUnavailable naming the address."""
    raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    raw.setblocking(False)
    try:
        raw.bind((host, port))
    except OSError as exc:
        raw.close()
        raise TransportUnavailable(f"cannot bind UDP {host}:{port}: {exc.strerror or exc}") from exc
    raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer_bytes)
    if sys.platform == "linux":
        raw.setsockopt(socket.SOL_SOCKET, SO_RXQ_OVFL, 1)
    return raw, raw.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)


def receive(raw: socket.socket, view: memoryview) -> tuple[int, Address, int | None]:
    """The next datagram into ``view``: (size, sender, the kernel's drop count if it came
    with it). Raises BlockingIOError when none is queued, OSError for an earlier send's
    ICMP error."""
    size, ancillary, _, addr = raw.recvmsg_into([view], _ANCILLARY)
    dropped = None
    for level, kind, payload in ancillary:
        if level == socket.SOL_SOCKET and kind == SO_RXQ_OVFL:
            dropped = _DROPS.unpack_from(payload)[0]
    return size, (addr[0], addr[1]), dropped


def kernel_drops(raw: socket.socket) -> int | None:
    """The kernel's count of datagrams ``raw`` dropped (its queue was full), read now; None
    where it cannot be read."""
    if sys.platform != "linux":
        return None
    with contextlib.suppress(OSError):
        info = raw.getsockopt(socket.SOL_SOCKET, SO_MEMINFO, _MEMINFO.size)
        return int(_MEMINFO.unpack(info)[8])
    return None
