"""The fake TCU's wires: a pty pair or a TCP listener, with unplug and replug.

Writes never block: a pty or socket nobody reads fills up, and then telemetry is dropped
(a UART with nobody listening loses its bytes too). A fake that blocked here would
deadlock against a host that writes without reading.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import tty
from collections.abc import Callable

MAX_PENDING_BYTES = 4096

DataCallback = Callable[[bytes], None]


class PtyWire:
    """A pty pair: the host opens the slave path; we own the master (and hold the slave
    open so the master never sees EIO when the host closes and reopens it)."""

    def __init__(self, on_data: DataCallback, link_path: str | None = None) -> None:
        self._on_data = on_data
        self._link_path = link_path
        self._master: int | None = None
        self._slave: int | None = None
        self._pending = bytearray()
        self.dropped_bytes = 0

    def open(self) -> str:
        """Create a pty pair; returns the slave path (and points ``link_path`` at it)."""
        master, slave = os.openpty()
        tty.setraw(slave)  # a default pty echoes and translates: not a UART
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        path = os.ttyname(slave)
        if self._link_path is not None:
            tmp = f"{self._link_path}.tmp{os.getpid()}"
            os.symlink(path, tmp)
            os.replace(tmp, self._link_path)  # atomic: a host never sees it missing
        loop = asyncio.get_running_loop()
        loop.add_reader(master, self._readable)
        return path

    def close(self) -> None:
        """Unplug: the host's reads fail with EIO / "returned no data"; the link goes."""
        loop = asyncio.get_running_loop()
        if self._link_path is not None and self._slave is not None:
            # As udev removes a by-id link with its device: left dangling, it would name a
            # pty number that the next process on the machine to open a pty may get.
            with contextlib.suppress(OSError):
                if os.readlink(self._link_path) == os.ttyname(self._slave):
                    os.unlink(self._link_path)  # not a later fake's link to its own pty
        if self._master is not None:
            loop.remove_reader(self._master)
            loop.remove_writer(self._master)
            os.close(self._master)
        if self._slave is not None:
            os.close(self._slave)
        self._master = self._slave = None
        self._pending.clear()

    def _readable(self) -> None:
        assert self._master is not None
        try:
            data = os.read(self._master, 4096)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            return  # EIO with no slave open: nothing to read
        self._on_data(data)

    def write(self, data: bytes) -> None:
        """Send to the host; dropped while unplugged or when the host does not read."""
        if self._master is None:
            return
        if len(self._pending) + len(data) > MAX_PENDING_BYTES:
            self.dropped_bytes += len(data)
            return
        self._pending += data
        self._flush()

    def _flush(self) -> None:
        if self._master is None:
            return
        loop = asyncio.get_running_loop()
        try:
            n = os.write(self._master, self._pending)
        except (BlockingIOError, InterruptedError):
            n = 0
        except OSError:
            self._pending.clear()
            return
        del self._pending[:n]
        if self._pending:
            loop.add_writer(self._master, self._flush)
        else:
            loop.remove_writer(self._master)


class TcpWire:
    """A TCP listener; one host at a time (a new connection replaces the old one)."""

    def __init__(self, on_data: DataCallback, host: str, port: int) -> None:
        self._on_data = on_data
        self._host = host
        self._port = port
        self._server: asyncio.Server | None = None
        self._client: asyncio.StreamWriter | None = None

    async def open(self) -> str:
        """Listen; returns "host:port" (the real port when 0 was asked for)."""
        self._server = await asyncio.start_server(self._serve, self._host, self._port)
        host, port = self._server.sockets[0].getsockname()[:2]
        self._port = port  # a replug listens on the same port
        return f"{host}:{port}"

    def write(self, data: bytes) -> None:
        """Send to the connected host, if any; dropped when it does not read."""
        client = self._client
        if client is not None and client.transport.get_write_buffer_size() <= MAX_PENDING_BYTES:
            client.transport.write(data)

    async def close(self) -> None:
        if self._client is not None:
            self._client.transport.abort()
            self._client = None
        if self._server is not None:
            self._server.close()
            await self._server.wait_closed()
            self._server = None

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        if self._client is not None:
            self._client.transport.abort()
        self._client = writer
        try:
            while data := await reader.read(4096):
                self._on_data(data)
        except ConnectionError:
            pass
        finally:
            if self._client is writer:
                self._client = None
            with contextlib.suppress(ConnectionError):
                writer.transport.abort()
