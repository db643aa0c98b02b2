"""The systemd notify protocol (sd_notify(3)), without a python-systemd dependency.

Under a ``Type=notify`` unit, systemd passes ``NOTIFY_SOCKET`` (a unix datagram socket:
a path, or an abstract name written with a leading ``@``) and, with ``WatchdogSec=``,
``WATCHDOG_USEC`` (and ``WATCHDOG_PID``, the process it is meant for). Each message is one
datagram of ``KEY=VALUE`` lines. Outside systemd every method is a no-op, so the daemon
calls them unconditionally. Sending never raises: a failure is counted and logged once.
"""

from __future__ import annotations

import asyncio
import os
import socket
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import structlog

log = structlog.get_logger(__name__)


@dataclass(frozen=True, slots=True)
class NotifyStats:
    sent: int
    errors: int
    last_error: str


class Notifier:
    """Sends state changes and watchdog pings to the service manager."""

    def __init__(self, address: str | None, watchdog_usec: int | None) -> None:
        """``address``: socket path, or abstract name starting with NUL; None disables."""
        self.address = address
        self.watchdog_usec = watchdog_usec
        self._sock: socket.socket | None = None
        self._sent = 0
        self._errors = 0
        self._last_error = ""

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None) -> Notifier:
        """Read NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID (default: os.environ).

        A watchdog meant for another process (WATCHDOG_PID not ours), or a malformed value,
        disables the watchdog; an unsupported socket kind (e.g. ``vsock:``) disables all.
        """
        env = os.environ if environ is None else environ
        raw = env.get("NOTIFY_SOCKET", "")
        address: str | None = None
        if raw.startswith("@"):
            address = "\0" + raw[1:]  # Linux abstract namespace
        elif raw.startswith("/"):
            address = raw
        elif raw:
            log.warning("notify.unsupported_socket", notify_socket=raw)
        usec: int | None = None
        try:
            usec = int(env.get("WATCHDOG_USEC", "")) or None
            pid = env.get("WATCHDOG_PID")
            if pid is not None and int(pid) != os.getpid():
                usec = None
        except ValueError:
            usec = None
        return cls(address, usec if address is not None else None)

    @property
    def enabled(self) -> bool:
        return self.address is not None

    @property
    def watchdog_period_s(self) -> float | None:
        """How often to ping: half the watchdog timeout, as sd_watchdog_enabled(3) advises."""
        return None if self.watchdog_usec is None else self.watchdog_usec / 2e6

    @property
    def stats(self) -> NotifyStats:
        return NotifyStats(self._sent, self._errors, self._last_error)

    def ready(self, status: str | None = None) -> bool:
        """Startup finished (configuration loaded, sources and link started)."""
        return self.send("READY=1", *self._status(status))

    def watchdog(self) -> bool:
        """Ping the watchdog; a no-op when the unit has no WatchdogSec."""
        if self.watchdog_usec is None:
            return False
        return self.send("WATCHDOG=1")

    def stopping(self, status: str | None = None) -> bool:
        return self.send("STOPPING=1", *self._status(status))

    def reloading(self, monotonic_usec: int | None = None) -> bool:
        """Reload started (``Type=notify-reload`` needs MONOTONIC_USEC); send ready() after."""
        if monotonic_usec is None:
            monotonic_usec = time.clock_gettime_ns(time.CLOCK_MONOTONIC) // 1000
        return self.send("RELOADING=1", f"MONOTONIC_USEC={monotonic_usec}")

    def status(self, text: str) -> bool:
        """A one-line status, shown by ``systemctl status``."""
        return self.send(*self._status(text))

    def send(self, *lines: str) -> bool:
        """Send one datagram of ``lines``. True if sent; never raises."""
        if self.address is None or not lines:
            return False
        try:
            if self._sock is None:
                self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM | socket.SOCK_CLOEXEC)
                self._sock.setblocking(False)  # a stuck manager must not stall the loop
            self._sock.sendto("\n".join(lines).encode(), self.address)
        except OSError as exc:
            self._errors += 1
            message = f"{type(exc).__name__}: {exc}"
            if message != self._last_error:
                log.warning("notify.send_failed", error=message)
            self._last_error = message
            return False
        self._sent += 1
        return True

    def close(self) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    @staticmethod
    def _status(text: str | None) -> tuple[str, ...]:
        # One datagram line per key: a newline in the text would start a bogus key.
        return () if text is None else ("STATUS=" + " ".join(text.splitlines()),)


async def watchdog_forever(notifier: Notifier, healthy: Callable[[], bool]) -> None:
    """Ping every ``watchdog_period_s`` while ``healthy()`` holds, until cancelled.

    A ping proves the event loop turns; ``healthy`` lets the daemon withhold it (e.g. the
    tick loop stopped), so that systemd restarts a wedged daemon. Returns at once when
    the unit has no watchdog.
    """
    period = notifier.watchdog_period_s
    if period is None:
        return
    while True:
        if healthy():
            notifier.watchdog()
        await asyncio.sleep(period)
