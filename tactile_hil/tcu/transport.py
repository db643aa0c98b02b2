"""Byte transports under the TCU link: a pyserial URL through pyserial-asyncio-fast.

A Port delivers received bytes to a callback and accepts writes without blocking; its
``lost`` future completes when the connection goes away (unplug, peer closed, EOF), with
the exception that ended it or None. Device paths, pty paths and ``socket://host:port``
all take the same code path (pyserial opens each from its URL).
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Protocol

import serial
import serial_asyncio_fast

from tactile_hil.errors import TransportUnavailable

DataCallback = Callable[[bytes], None]


class Port(Protocol):
    @property
    def lost(self) -> asyncio.Future[BaseException | None]: ...

    def write(self, data: bytes) -> None:
        """Queue ``data``; never blocks or raises (a dead port completes ``lost``)."""

    def pending_bytes(self) -> int:
        """Bytes written but not yet handed to the OS."""

    def close(self) -> None: ...


Connector = Callable[[DataCallback], Awaitable[Port]]


@dataclass(frozen=True, slots=True)
class Endpoint:
    """How the link reaches one TCU: ``url`` names it (logs, status), ``connector`` opens it.

    ``radio``: an XBee hop is in between (tactile_hil.tcu.specs), so a silent link is not
    reopened (the local module is fine, the RF is out) and changed frames are spaced wider.
    """

    url: str
    connector: Connector
    radio: bool = False


class _StreamProtocol(asyncio.Protocol):
    def __init__(self, on_data: DataCallback, lost: asyncio.Future[BaseException | None]):
        self._on_data = on_data
        self._lost = lost

    def data_received(self, data: bytes) -> None:
        self._on_data(data)

    def eof_received(self) -> bool:
        return False  # a socket peer closing is a disconnect: let the transport close

    def connection_lost(self, exc: Exception | None) -> None:
        if not self._lost.done():
            self._lost.set_result(exc)


class SerialPort:
    """A pyserial-asyncio-fast transport (serial device, pty or socket://)."""

    def __init__(self, transport: asyncio.Transport, lost: asyncio.Future[BaseException | None]):
        self._transport = transport
        self._lost = lost

    @property
    def lost(self) -> asyncio.Future[BaseException | None]:
        return self._lost

    def write(self, data: bytes) -> None:
        self._transport.write(data)  # ignored once the transport is closing

    def pending_bytes(self) -> int:
        return self._transport.get_write_buffer_size()

    def close(self) -> None:
        self._transport.close()


def serial_connector(url: str, baudrate: int = 115200) -> Connector:
    """Connector that opens the pyserial ``url``; raises TransportUnavailable when it cannot."""

    async def connect(on_data: DataCallback) -> Port:
        loop = asyncio.get_running_loop()
        lost: asyncio.Future[BaseException | None] = loop.create_future()
        try:
            transport, _ = await serial_asyncio_fast.create_serial_connection(
                loop, lambda: _StreamProtocol(on_data, lost), url, baudrate=baudrate
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise TransportUnavailable(f"cannot open {url}: {exc}") from exc
        return SerialPort(transport, lost)

    return connect
