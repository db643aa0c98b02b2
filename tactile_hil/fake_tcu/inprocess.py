"""A fake TCU inside the host's event loop: a TcuLink connector with kill and restart.

The bytes still go through the real codec both ways; only the wire is a pair of
``call_soon`` hops, so the contract suite runs the link's logic without a pty.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable
from typing import TextIO

from tactile_hil.errors import LinkLost, TransportUnavailable
from tactile_hil.fake_tcu.device import MotorBank, TcuDevice
from tactile_hil.fake_tcu.runner import DeviceRunner, Faults
from tactile_hil.tcu.transport import DataCallback, Port


class _Port:
    def __init__(self, runner: DeviceRunner) -> None:
        self._runner = runner
        self._loop = asyncio.get_running_loop()
        self._lost: asyncio.Future[BaseException | None] = self._loop.create_future()

    @property
    def lost(self) -> asyncio.Future[BaseException | None]:
        return self._lost

    def write(self, data: bytes) -> None:
        if not self._lost.done():
            self._loop.call_soon(self._runner.receive, data)

    def pending_bytes(self) -> int:
        return 0

    def close(self) -> None:
        self.drop(None)

    def drop(self, exc: BaseException | None) -> None:
        if not self._lost.done():
            self._lost.set_result(exc)


class InProcessTcu:
    """One fake TCU at a time; ``kill`` makes it vanish, ``start`` brings a fresh one (reset)."""

    def __init__(
        self,
        make_bank: Callable[[], MotorBank],
        *,
        faults: Faults | None = None,
        log: TextIO | None = None,
    ) -> None:
        self._make_bank = make_bank
        self._faults = faults
        self._log = log
        self.runner: DeviceRunner | None = None
        self._task: asyncio.Task[None] | None = None
        self._port: _Port | None = None

    async def start(self, faults: Faults | None = None) -> None:
        """Power on a fresh device (after ``kill``: a reset one), optionally with new faults."""
        if faults is not None:
            self._faults = faults
        loop = asyncio.get_running_loop()
        self.runner = DeviceRunner(
            TcuDevice(self._make_bank()), loop.time, faults=self._faults, log=self._log
        )
        self._task = asyncio.create_task(self.runner.run())

    async def kill(self) -> None:
        if self._port is not None:
            self._port.drop(LinkLost("in-process TCU killed"))
            self._port = None
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
        self._task = None
        self.runner = None

    async def connect(self, on_data: DataCallback) -> Port:
        """TcuLink connector; raises TransportUnavailable while the TCU is dead."""
        runner = self.runner
        if runner is None:
            raise TransportUnavailable("in-process TCU not running")
        if self._port is not None:
            self._port.drop(LinkLost("replaced by a new connection"))
        port = self._port = _Port(runner)
        loop = asyncio.get_running_loop()

        def send(data: bytes) -> None:
            loop.call_soon(_deliver, port, on_data, data)

        runner.attach(send)
        return port


def _deliver(port: _Port, on_data: DataCallback, data: bytes) -> None:
    if not port.lost.done():
        on_data(data)
